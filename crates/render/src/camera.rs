//! The fixed 3/4 view: an orthographic projection about a clip's up axis, looking at the figure
//! from its front-left and slightly above, in body heights.

use mosum_features::BodyFrame;
use mosum_motion::DVec3;
use serde::{Deserialize, Serialize};

use crate::config::check_range;
use crate::error::RenderError;

/// What the camera's azimuth is measured from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AzimuthFrom {
    /// The direction the figure faces in the clip's first frame (from its left and right joints;
    /// the floor axis below when the names give no sides).
    #[default]
    Facing,
    /// The first floor axis of the up axis ([`mosum_features::UpAxis::plane_axes`]): +Z for a
    /// Y-up clip, +X for a Z-up one.
    FloorAxis,
}

/// Where the camera looks from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Angle about up from the reference direction towards the figure's left, degrees
    /// (-180..=180); 0 looks at the figure's front.
    pub azimuth_deg: f64,
    /// Angle above the floor plane, degrees (-60..=89).
    pub elevation_deg: f64,
    /// What the azimuth is measured from.
    pub azimuth_from: AzimuthFrom,
    /// Empty border around the figures' extents, as a share of the panel size (0..=0.4).
    pub margin: f64,
}

impl Default for CameraConfig {
    fn default() -> CameraConfig {
        CameraConfig {
            azimuth_deg: 35.0,
            elevation_deg: 15.0,
            azimuth_from: AzimuthFrom::Facing,
            margin: 0.06,
        }
    }
}

impl CameraConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), RenderError> {
        check_range("camera.azimuth_deg", self.azimuth_deg, -180.0, 180.0)?;
        check_range("camera.elevation_deg", self.elevation_deg, -60.0, 89.0)?;
        check_range("camera.margin", self.margin, 0.0, 0.4)
    }
}

/// An orthographic view of one clip: screen axes in world space and the world point at the
/// panel's reference position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct View {
    right: DVec3,
    up: DVec3,
    toward_camera: DVec3,
    /// World point projected to (0, 0).
    pub origin: DVec3,
    /// File units per body height.
    body_height: f64,
}

impl View {
    /// The view of a clip with body frame `body` whose figure faces `facing` (horizontal unit
    /// vector, or zero when unknown), projecting `origin` to (0, 0).
    pub(crate) fn new(
        config: &CameraConfig,
        body: &BodyFrame,
        facing: DVec3,
        origin: DVec3,
    ) -> View {
        let up = body.up.unit();
        let reference = match config.azimuth_from {
            AzimuthFrom::Facing if facing.length_squared() > 0.5 => facing,
            _ => body.up.plane_axes().0,
        };
        let side = up.cross(reference);
        let (sin_az, cos_az) = config.azimuth_deg.to_radians().sin_cos();
        let (sin_el, cos_el) = config.elevation_deg.to_radians().sin_cos();
        let toward_camera = (reference * cos_az + side * sin_az) * cos_el + up * sin_el;
        let right = up.cross(toward_camera).normalize_or(side);
        let screen_up = toward_camera.cross(right);
        View { right, up: screen_up, toward_camera, origin, body_height: body.body_height }
    }

    /// The same view about another origin.
    pub(crate) fn with_origin(self, origin: DVec3) -> View {
        View { origin, ..self }
    }

    /// `(x right, y up, depth towards the camera)` of a world point relative to the origin,
    /// body heights; `None` when not finite.
    pub(crate) fn project(&self, point: DVec3) -> Option<[f64; 3]> {
        let d = (point - self.origin) / self.body_height;
        let projected = [d.dot(self.right), d.dot(self.up), d.dot(self.toward_camera)];
        projected.iter().all(|v| v.is_finite()).then_some(projected)
    }
}

/// Bounds of projected points, body heights: the largest `|x|` and the range of `y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Extent {
    pub half_width: f64,
    pub low: f64,
    pub high: f64,
}

impl Extent {
    /// No points yet.
    pub(crate) const EMPTY: Extent =
        Extent { half_width: 0.0, low: f64::INFINITY, high: f64::NEG_INFINITY };

    /// Grows to include `(x, y)`.
    pub(crate) fn include(&mut self, x: f64, y: f64) {
        self.half_width = self.half_width.max(x.abs());
        self.low = self.low.min(y);
        self.high = self.high.max(y);
    }

    /// The union of two extents.
    pub(crate) fn union(self, other: Extent) -> Extent {
        Extent {
            half_width: self.half_width.max(other.half_width),
            low: self.low.min(other.low),
            high: self.high.max(other.high),
        }
    }
}

/// Mapping from projected coordinates (body heights) to panel pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Screen {
    /// Pixels per body height.
    pub scale: f64,
    /// Pixel x of projected x = 0.
    pub center_x: f64,
    /// Pixel y of projected y = 0.
    pub center_y: f64,
}

impl Screen {
    /// Fits `extent` into the pixel box `[0, width) x [top, bottom)` less the margin, keeping
    /// x = 0 at the horizontal centre.
    pub(crate) fn fit(extent: Extent, width: u32, top: f64, bottom: f64, margin: f64) -> Screen {
        let width = f64::from(width);
        let pad = margin * width.min(bottom - top);
        let usable_width = (width - 2.0 * pad).max(1.0);
        let usable_height = (bottom - top - 2.0 * pad).max(1.0);
        let (low, high) =
            if extent.low <= extent.high { (extent.low, extent.high) } else { (0.0, 1.0) };
        let span_x = (2.0 * extent.half_width).max(0.1);
        let span_y = (high - low).max(0.1);
        let scale = (usable_width / span_x).min(usable_height / span_y);
        let center_y = top + pad + high * scale + (usable_height - (high - low) * scale) / 2.0;
        Screen { scale, center_x: width / 2.0, center_y }
    }

    /// Pixel position of projected `(x, y)`.
    pub(crate) fn pixel(&self, x: f64, y: f64) -> (f32, f32) {
        ((self.center_x + x * self.scale) as f32, (self.center_y - y * self.scale) as f32)
    }
}

#[cfg(test)]
mod tests {
    use mosum_features::UpAxis;

    use super::*;

    #[test]
    fn up_projects_to_screen_up_for_y_and_z_up() {
        for up in [UpAxis::Y, UpAxis::Z] {
            let body = BodyFrame { up, body_height: 2.0, floor_height: 0.0 };
            let view = View::new(&CameraConfig::default(), &body, DVec3::ZERO, DVec3::ZERO);
            let [x, y, _] = view.project(up.unit() * 2.0).unwrap();
            let expect = CameraConfig::default().elevation_deg.to_radians().cos();
            assert!(x.abs() < 1e-12 && (y - expect).abs() < 1e-12, "{up:?}: {x}, {y}");
        }
    }

    #[test]
    fn front_view_shows_the_figures_left_on_the_viewers_right() {
        // Y up, facing +Z: the figure's left is +X.
        let body = BodyFrame { up: UpAxis::Y, body_height: 1.0, floor_height: 0.0 };
        let config = CameraConfig { azimuth_deg: 0.0, elevation_deg: 0.0, ..Default::default() };
        let view = View::new(&config, &body, DVec3::Z, DVec3::ZERO);
        let [x, _, depth] = view.project(DVec3::X).unwrap();
        assert!((x - 1.0).abs() < 1e-12);
        assert!(view.project(DVec3::Z).unwrap()[2] > 0.9, "front is towards the camera");
        assert!(depth.abs() < 1e-12);
        assert!(view.project(DVec3::splat(f64::INFINITY)).is_none());
    }

    #[test]
    fn fit_keeps_the_extent_inside_the_box() {
        let extent = Extent { half_width: 0.5, low: -0.1, high: 1.0 };
        let screen = Screen::fit(extent, 200, 20.0, 180.0, 0.05);
        for (x, y) in [(-0.5, -0.1), (0.5, 1.0)] {
            let (px, py) = screen.pixel(x, y);
            assert!((0.0..=200.0).contains(&px) && (20.0..=180.0).contains(&py), "{px}, {py}");
        }
    }
}
