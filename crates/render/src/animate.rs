//! Animated GIF of one or more clips side by side, in sync, as stick figures on a floor grid,
//! each panel with its label and a frame counter.

use mosum_motion::Motion;
use tiny_skia::Pixmap;

use crate::camera::{Extent, Screen, View};
use crate::config::RenderConfig;
use crate::error::RenderError;
use crate::figure::{draw_figure, draw_grid};
use crate::gif_encode::{GifWriter, Palette, delays_cs};
use crate::scene::{Scene, blit, check_motions, new_pixmap, truncate};
use crate::text::draw_text;

/// When the GIF's frames are: `count` frames `step_secs` apart from time 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TimePlan {
    /// Frames of the GIF.
    pub count: usize,
    /// Seconds between them.
    pub step_secs: f64,
}

impl TimePlan {
    /// At `config.fps` or the fastest clip's rate, whichever is lower, over the longest clip;
    /// slower still when that would exceed `config.max_frames`.
    pub(crate) fn new(motions: &[(&str, &Motion)], config: &RenderConfig) -> TimePlan {
        let last_time = motions
            .iter()
            .map(|(_, m)| (m.num_frames() - 1) as f64 * m.frame_time_secs())
            .fold(0.0, f64::max);
        let fps = motions.iter().map(|(_, m)| m.fps()).fold(0.0, f64::max).min(config.fps);
        let step_secs = 1.0 / fps;
        let count = (last_time / step_secs + 1e-6).floor() as usize + 1;
        if count > config.max_frames {
            let count = config.max_frames;
            TimePlan { count, step_secs: last_time / (count - 1) as f64 }
        } else {
            TimePlan { count, step_secs }
        }
    }

    /// The frame of `motion` shown at GIF frame `k`: the nearest, holding the last one.
    pub(crate) fn source_frame(&self, motion: &Motion, k: usize) -> usize {
        let frame = (k as f64 * self.step_secs / motion.frame_time_secs()).round() as usize;
        frame.min(motion.num_frames() - 1)
    }
}

/// One panel of the GIF: the clip and its view.
struct Panel {
    scene: Scene,
    view: View,
    /// For each GIF frame, the index into `scene.frames`.
    sample_of: Vec<usize>,
}

/// Renders `motions` (label, clip) side by side as an animated GIF that loops forever.
///
/// The GIF is `motions.len() * config.width` x `config.height` pixels. Clips play in sync in
/// real time (at most `config.fps` frames a second, at most `config.max_frames` frames; see
/// [`RenderConfig`]); a clip that ends earlier holds its last frame. Each panel shows the clip's
/// label at the top and `frame i/n` at the bottom (`i` the 0-based frame index as in a timeline,
/// `n` the clip's frame count), and is centred on the clip's mean root position, projected to
/// its floor; every panel uses the same scale in body heights, chosen so that every figure fits.
///
/// Errors when the list is empty, a clip has no frames or no finite positions, the config is
/// invalid, or the picture is too wide for a GIF (65535 pixels).
pub fn render_gif(
    motions: &[(&str, &Motion)],
    config: &RenderConfig,
) -> Result<Vec<u8>, RenderError> {
    config.validate()?;
    check_motions(motions)?;
    let total_width = config.width as u64 * motions.len() as u64;
    if total_width > u64::from(u16::MAX) {
        return Err(RenderError::TooLarge { width: total_width, height: config.height.into() });
    }
    let plan = TimePlan::new(motions, config);
    let mut panels = Vec::with_capacity(motions.len());
    for (label, motion) in motions {
        let shown: Vec<usize> = (0..plan.count).map(|k| plan.source_frame(motion, k)).collect();
        let mut frames = shown.clone();
        frames.dedup();
        let sample_of = shown.iter().map(|f| frames.partition_point(|g| g < f)).collect();
        let scene = Scene::new(label, motion, frames)?;
        let view = View::new(&config.camera, &scene.body, scene.facing, scene.mean_floor_point());
        panels.push(Panel { scene, view, sample_of });
    }
    let extent = panels
        .iter()
        .map(|p| p.scene.extent(&p.view, |_| p.view.origin))
        .fold(Extent::EMPTY, Extent::union);
    let band = f64::from(config.text_band_px());
    let screen = Screen::fit(
        extent,
        config.width,
        band,
        f64::from(config.height) - band,
        config.camera.margin,
    );
    let colors = &config.colors;
    let pad = 3 * config.text_scale as i32;
    let mut backgrounds: Vec<Pixmap> = Vec::with_capacity(panels.len());
    for panel in &panels {
        let mut background = new_pixmap(config.width, config.height, colors.background)?;
        draw_grid(&mut background, &panel.scene, &panel.view, &screen, config);
        let label = truncate(&panel.scene.label, config.chars_per_panel());
        draw_text(&mut background, pad, pad, &label, config.text_scale, colors.text);
        backgrounds.push(background);
    }
    let palette = Palette::ramps(
        colors.background,
        &[colors.grid, colors.left, colors.right, colors.center, colors.text],
    );
    let mut canvas = new_pixmap(total_width as u32, config.height, colors.background)?;
    let mut writer = GifWriter::new(canvas.width(), canvas.height(), palette)?;
    let mut image = new_pixmap(config.width, config.height, colors.background)?;
    let counter_y = (config.height - config.text_band_px() + 3 * config.text_scale) as i32;
    for (k, delay) in delays_cs(plan.count, plan.step_secs).into_iter().enumerate() {
        for (index, (panel, background)) in panels.iter().zip(&backgrounds).enumerate() {
            image.data_mut().copy_from_slice(background.data());
            let sample = panel.sample_of[k];
            draw_figure(&mut image, &panel.scene, sample, &panel.view, &screen, config);
            let counter =
                format!("frame {}/{}", panel.scene.frames[sample], panel.scene.num_frames);
            draw_text(&mut image, pad, counter_y, &counter, config.text_scale, colors.text);
            blit(&mut canvas, &image, index as u32 * config.width, 0);
        }
        writer.push(canvas.data(), delay)?;
    }
    writer.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_motion::demo::{DemoConfig, demo};

    #[test]
    fn plan_subsamples_fast_and_long_clips() {
        let motion = demo(&DemoConfig { fps: 120.0, ..DemoConfig::default() }).motion;
        let config = RenderConfig::default();
        let plan = TimePlan::new(&[("a", &motion)], &config);
        assert!((plan.step_secs - 1.0 / 30.0).abs() < 1e-12);
        let last = (motion.num_frames() - 1) as f64 / 120.0;
        assert_eq!(plan.count, (last * 30.0 + 1e-6).floor() as usize + 1);
        assert_eq!(plan.source_frame(&motion, 1), 4);
        let capped = TimePlan::new(&[("a", &motion)], &RenderConfig { max_frames: 10, ..config });
        assert_eq!(capped.count, 10);
        assert_eq!(capped.source_frame(&motion, 9), motion.num_frames() - 1);
    }
}
