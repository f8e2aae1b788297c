//! The settings of the stick-figure pictures ([`render_gif`](crate::render_gif) and
//! [`render_sheet`](crate::render_sheet)), shared by every front end.

use serde::{Deserialize, Serialize};

use crate::camera::CameraConfig;
use crate::color::Rgb;
use crate::error::RenderError;

/// Colours of the stick-figure pictures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FigureColors {
    /// Panel background.
    pub background: Rgb,
    /// Floor grid lines.
    pub grid: Rgb,
    /// Bones and joints of left limbs (names with `Left`, `left` or an `l`/`L` prefix).
    pub left: Rgb,
    /// Bones and joints of right limbs.
    pub right: Rgb,
    /// Bones and joints of the spine, head and anything without a side.
    pub center: Rgb,
    /// Labels and frame counters.
    pub text: Rgb,
}

impl Default for FigureColors {
    fn default() -> FigureColors {
        FigureColors {
            background: Rgb::new(0xfa, 0xfa, 0xf7),
            grid: Rgb::new(0xc8, 0xcc, 0xd0),
            left: Rgb::new(0x1f, 0x6f, 0xc4),
            right: Rgb::new(0xd6, 0x4a, 0x1f),
            center: Rgb::new(0x33, 0x33, 0x33),
            text: Rgb::new(0x20, 0x20, 0x20),
        }
    }
}

/// How stick figures are drawn; see [`render_gif`](crate::render_gif) and
/// [`render_sheet`](crate::render_sheet).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderConfig {
    /// Width of one panel (one motion; one cell of a contact sheet), pixels (32..=2048).
    pub width: u32,
    /// Height of one panel, pixels (32..=2048).
    pub height: u32,
    /// Frames per second of the GIF, at most (1..=50). Clips with fewer frames per second play
    /// at their own rate; faster clips are subsampled. GIF delays are whole centiseconds, so they
    /// alternate (3, 3, 4 cs at 30 fps) to keep the clip's speed exact on average.
    pub fps: f64,
    /// Frames of the GIF, at most (2..=10000). Longer clips are subsampled further, evenly, so
    /// the GIF shows the whole clip faster than real time rather than taking minutes to make.
    pub max_frames: usize,
    /// The view.
    pub camera: CameraConfig,
    /// Spacing of the floor grid, body heights (0.05..=10).
    pub grid_spacing_body_heights: f64,
    /// Width of a bone, pixels (0.5..=20).
    pub line_width_px: f32,
    /// Radius of a joint dot, pixels (0..=20; 0 draws no dots).
    pub joint_radius_px: f32,
    /// Text size: each pixel of the 8x8 font becomes `text_scale` x `text_scale` pixels (1..=8).
    pub text_scale: u32,
    /// Colours.
    pub colors: FigureColors,
}

impl Default for RenderConfig {
    fn default() -> RenderConfig {
        RenderConfig {
            width: 360,
            height: 360,
            fps: 30.0,
            max_frames: 1200,
            camera: CameraConfig::default(),
            grid_spacing_body_heights: 0.5,
            line_width_px: 3.0,
            joint_radius_px: 2.5,
            text_scale: 1,
            colors: FigureColors::default(),
        }
    }
}

/// Checks that `value` lies in `range`, naming `field` otherwise.
pub(crate) fn check_range<T: PartialOrd + std::fmt::Display + Copy>(
    field: &'static str,
    value: T,
    min: T,
    max: T,
) -> Result<(), RenderError> {
    // Written so that NaN fails too.
    if value >= min && value <= max {
        Ok(())
    } else {
        Err(RenderError::config(field, format!("must be in {min}..={max}, got {value}")))
    }
}

impl RenderConfig {
    /// Checks every setting's range.
    pub fn validate(&self) -> Result<(), RenderError> {
        check_range("width", self.width, 32, 2048)?;
        check_range("height", self.height, 32, 2048)?;
        check_range("fps", self.fps, 1.0, 50.0)?;
        check_range("max_frames", self.max_frames, 2, 10_000)?;
        self.camera.validate()?;
        check_range("grid_spacing_body_heights", self.grid_spacing_body_heights, 0.05, 10.0)?;
        check_range("line_width_px", self.line_width_px, 0.5, 20.0)?;
        check_range("joint_radius_px", self.joint_radius_px, 0.0, 20.0)?;
        check_range("text_scale", self.text_scale, 1, 8)?;
        Ok(())
    }
}

impl RenderConfig {
    /// Height of the band above and below a panel's figure that holds one line of text, pixels.
    pub(crate) fn text_band_px(&self) -> u32 {
        crate::text::text_height(self.text_scale) + 6 * self.text_scale
    }

    /// Characters of text that fit across a panel.
    pub(crate) fn chars_per_panel(&self) -> usize {
        ((self.width.saturating_sub(6 * self.text_scale)) / (8 * self.text_scale)) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_json() {
        let config = RenderConfig::default();
        config.validate().unwrap();
        let json = serde_json::to_string(&config).unwrap();
        assert_eq!(serde_json::from_str::<RenderConfig>(&json).unwrap(), config);
        let partial: RenderConfig = serde_json::from_str(r#"{"width": 200}"#).unwrap();
        assert_eq!(partial.width, 200);
        assert!(serde_json::from_str::<RenderConfig>(r#"{"widht": 200}"#).is_err());
    }

    #[test]
    fn rejects_out_of_range_and_nan() {
        let bad = [
            RenderConfig { width: 0, ..RenderConfig::default() },
            RenderConfig { fps: f64::NAN, ..RenderConfig::default() },
            RenderConfig { max_frames: 1, ..RenderConfig::default() },
            RenderConfig { line_width_px: f32::NAN, ..RenderConfig::default() },
        ];
        for config in bad {
            assert!(matches!(config.validate(), Err(RenderError::Config { .. })), "{config:?}");
        }
    }
}
