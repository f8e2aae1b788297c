//! Body frame of a clip: which world axis is up, how tall the body is, where the floor is, and
//! the heading (rotation about up) of a rotation by swing-twist decomposition.

use glam::{DQuat, DVec3};
use mosum_motion::{Axis, Motion, Skeleton};
use serde::{Deserialize, Serialize};

use crate::error::FeatureError;
use crate::feet::{self, FootJoints};
use crate::fk::{WorldPositions, quantile};

/// A signed world axis used as "up".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpAxis {
    /// The axis.
    pub axis: Axis,
    /// Whether up points along the negative axis.
    pub negative: bool,
}

impl UpAxis {
    /// +Y, the usual BVH convention.
    pub const Y: UpAxis = UpAxis { axis: Axis::Y, negative: false };
    /// +Z, as in some capture systems (e.g. the DIEM-A clips).
    pub const Z: UpAxis = UpAxis { axis: Axis::Z, negative: false };

    /// Unit vector pointing up.
    pub fn unit(self) -> DVec3 {
        if self.negative { -self.axis.unit() } else { self.axis.unit() }
    }

    /// The floor-plane basis `(a, b)`: `a` is the axis after `up` in cyclic order (Y -> Z,
    /// Z -> X, X -> Y) and `b = up x a`, so a rotation by `yaw` about up maps `a` to
    /// `cos(yaw) a + sin(yaw) b`.
    pub fn plane_axes(self) -> (DVec3, DVec3) {
        let a = match self.axis {
            Axis::X => DVec3::Y,
            Axis::Y => DVec3::Z,
            Axis::Z => DVec3::X,
        };
        (a, self.unit().cross(a))
    }
}

/// How to choose the up axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpChoice {
    /// From the geometry of the clip, over sampled frames: the feet-to-head direction when the
    /// joint names give feet and a head (or neck), else the root-to-head direction, else the
    /// positive direction of whichever of Y and Z the body extends along most.
    #[default]
    Auto,
    /// A fixed axis.
    Fixed(UpAxis),
}

/// How the body frame is detected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyConfig {
    /// The up axis.
    pub up: UpChoice,
    /// At most this many frames (spread over the clip) are examined for the up axis and the
    /// body height.
    pub max_sample_frames: usize,
    /// The floor is this quantile (0..1) of the foot joints' heights over all frames.
    pub floor_quantile: f64,
}

impl Default for BodyConfig {
    fn default() -> Self {
        BodyConfig { up: UpChoice::Auto, max_sample_frames: 240, floor_quantile: 0.05 }
    }
}

impl BodyConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), FeatureError> {
        if self.max_sample_frames == 0 {
            return Err(FeatureError::Config {
                field: "body.max_sample_frames",
                reason: "must be at least 1".into(),
            });
        }
        if !(0.0..=1.0).contains(&self.floor_quantile) {
            return Err(FeatureError::Config {
                field: "body.floor_quantile",
                reason: format!("must lie in [0, 1], got {}", self.floor_quantile),
            });
        }
        Ok(())
    }
}

/// Up axis, body size and floor of a clip (all lengths in file units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFrame {
    /// The world up axis.
    pub up: UpAxis,
    /// Body height, file units: the largest extent of the rest pose (joints and End Sites),
    /// or the median extent along up of the clip's frames when the rest pose disagrees with
    /// them by more than a factor 2; 1 when both are degenerate. Always positive.
    pub body_height: f64,
    /// Height of the floor along up, file units.
    pub floor_height: f64,
}

impl BodyFrame {
    /// Detects the body frame of `motion` (runs forward kinematics and foot detection).
    pub fn detect(motion: &Motion, config: &BodyConfig) -> Result<BodyFrame, FeatureError> {
        config.validate()?;
        let world = WorldPositions::compute_or_rest(motion);
        let (up, body_height) = up_and_height(motion.skeleton(), &world, config);
        let feet = feet::detect(motion.skeleton(), &world, up, body_height, &Default::default())?;
        Ok(BodyFrame::with_floor(up, body_height, &world, &feet, config))
    }

    /// Completes a body frame with the floor height from the feet (or the lowest joints).
    pub(crate) fn with_floor(
        up: UpAxis,
        body_height: f64,
        world: &WorldPositions,
        feet: &FootJoints,
        config: &BodyConfig,
    ) -> BodyFrame {
        let u = up.unit();
        let mut heights: Vec<f64> = if feet.joints.is_empty() {
            (0..world.num_frames)
                .map(|f| world.frame_tips(f).iter().map(|p| p.dot(u)).fold(f64::INFINITY, f64::min))
                .collect()
        } else {
            (0..world.num_frames)
                .flat_map(|f| feet.joints.iter().map(move |foot| world.at(f, foot.joint).dot(u)))
                .collect()
        };
        heights.retain(|h| h.is_finite());
        let floor_height = quantile(&mut heights, config.floor_quantile).unwrap_or(0.0);
        BodyFrame { up, body_height, floor_height }
    }

    /// Height of a world point along up, file units (not relative to the floor).
    pub fn height(&self, point: DVec3) -> f64 {
        point.dot(self.up.unit())
    }

    /// Coordinates of a world point on the floor plane, in the basis of
    /// [`UpAxis::plane_axes`].
    pub fn plane(&self, point: DVec3) -> [f64; 2] {
        let (a, b) = self.up.plane_axes();
        [point.dot(a), point.dot(b)]
    }

    /// The world point with floor-plane coordinates `plane` and height `height` along up.
    pub fn point(&self, plane: [f64; 2], height: f64) -> DVec3 {
        let (a, b) = self.up.plane_axes();
        a * plane[0] + b * plane[1] + self.up.unit() * height
    }

    /// Heading (yaw, radians in (-2 pi, 2 pi]) of a world rotation: the angle of its twist about
    /// up in the swing-twist decomposition `q = twist * swing`, with the swing axis
    /// perpendicular to up. `None` when the twist is undefined (a half turn about a horizontal
    /// axis). Unlike projecting a forward vector, this stays well defined when the forward
    /// vector is vertical.
    pub fn heading(&self, rotation: DQuat) -> Option<f64> {
        let along = DVec3::new(rotation.x, rotation.y, rotation.z).dot(self.up.unit());
        let w = rotation.w;
        (along * along + w * w > 1e-12).then(|| 2.0 * along.atan2(w))
    }

    /// The rotation by `yaw` radians about up.
    pub fn yaw_rotation(&self, yaw: f64) -> DQuat {
        DQuat::from_axis_angle(self.up.unit(), yaw)
    }
}

/// Rotates a floor-plane vector by `angle` radians (counter-clockwise from `a` towards `b`).
pub fn rotate_plane(v: [f64; 2], angle: f64) -> [f64; 2] {
    let (sin, cos) = angle.sin_cos();
    [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]]
}

/// The angle wrapped into (-pi, pi].
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = angle - TAU * (angle / TAU).round();
    if wrapped <= -PI { wrapped + TAU } else { wrapped }
}

/// Up axis and body height from the sampled frames.
pub(crate) fn up_and_height(
    skeleton: &Skeleton,
    world: &WorldPositions,
    config: &BodyConfig,
) -> (UpAxis, f64) {
    let frames: Vec<usize> = world.sample_frames(config.max_sample_frames).collect();
    let up = match config.up {
        UpChoice::Fixed(up) => up,
        UpChoice::Auto => detect_up(skeleton, world, &frames),
    };
    (up, body_height(skeleton, world, &frames, up))
}

/// How many times larger than its Y component the feet-to-head direction's Z component must be
/// for Z to be up.
const Z_UP_DOMINANCE: f64 = 2.0;

/// Feet-to-head direction when the names allow (Y unless Z clearly dominates), else the axis
/// the leaf tips hang along ([`hanging_axis`]), else the larger extent of Y and Z.
fn detect_up(skeleton: &Skeleton, world: &WorldPositions, frames: &[usize]) -> UpAxis {
    let feet = feet::name_matches(skeleton);
    let heads: Vec<usize> = (0..skeleton.num_joints())
        .filter(|&j| {
            let name = skeleton.joint(j).name.to_lowercase();
            name.contains("head") || name.contains("neck")
        })
        .collect();
    // Z only when it clearly dominates: a quadruped's head lies further ahead of its feet than
    // above them, and most BVH files are Y-up.
    let pick = |v: DVec3| {
        let axis = if v.z.abs() > Z_UP_DOMINANCE * v.y.abs() { Axis::Z } else { Axis::Y };
        UpAxis { axis, negative: v[axis.index()] < 0.0 }
    };
    if !feet.is_empty() && !heads.is_empty() {
        let mut direction = DVec3::ZERO;
        for &frame in frames {
            let mean = |joints: &[usize]| {
                joints.iter().map(|&j| world.at(frame, j)).sum::<DVec3>() / joints.len() as f64
            };
            direction += mean(&heads) - mean(&feet);
        }
        if direction.y.abs().max(direction.z.abs()) > 0.0 {
            return pick(direction);
        }
    }
    let root_to_head = |frame: usize| {
        heads.iter().map(|&j| world.at(frame, j)).sum::<DVec3>() / heads.len() as f64
            - world.at(frame, 0)
    };
    if !heads.is_empty() {
        let direction: DVec3 = frames.iter().map(|&frame| root_to_head(frame)).sum();
        if direction.y.abs().max(direction.z.abs()) > 0.0 {
            return pick(direction);
        }
    }
    if let Some(up) = hanging_axis(skeleton, world, frames) {
        return up;
    }
    // No names to go by: the larger extent of Y and Z, pointing the usual (positive) way.
    let extent: DVec3 = frames.iter().map(|&frame| frame_extent(world, frame)).sum();
    let axis = if extent.z > extent.y { Axis::Z } else { Axis::Y };
    UpAxis { axis, negative: false }
}

/// Size of the box around every joint and tip of `frame` (and the root), per axis.
fn frame_extent(world: &WorldPositions, frame: usize) -> DVec3 {
    let root = world.at(frame, 0);
    let (mut low, mut high) = (root, root);
    for &p in world.frame(frame).iter().chain(world.frame_tips(frame)) {
        low = low.min(p);
        high = high.max(p);
    }
    high - low
}

/// Share of its extent along an axis that the leaf tips must hang below the root, on average,
/// for [`hanging_axis`] to call that axis up.
const HANG_MIN: f64 = 0.1;

/// Without names to go by: the axis (+Y or +Z) along which the leaf tips hang below the root
/// the most, as legs do, measured as the mean drop over the mean extent along that axis, when it
/// is at least [`HANG_MIN`] and twice the other axis's; else `None`. A crab or a spider is
/// wider and longer than it is tall, so the larger extent would lay it on its side; its legs
/// hang below its body whichever way it faces.
fn hanging_axis(skeleton: &Skeleton, world: &WorldPositions, frames: &[usize]) -> Option<UpAxis> {
    let leaves: Vec<usize> = (1..skeleton.num_joints()).filter(|&j| skeleton.is_leaf(j)).collect();
    if leaves.len() < 2 || frames.is_empty() {
        return None;
    }
    let (mut drop, mut extent) = (DVec3::ZERO, DVec3::ZERO);
    for &frame in frames {
        let root = world.at(frame, 0);
        extent += frame_extent(world, frame);
        let tips = world.frame_tips(frame);
        drop += leaves.iter().map(|&j| root - tips[j]).sum::<DVec3>() / leaves.len() as f64;
    }
    let share = |axis: Axis| {
        let e = extent[axis.index()];
        if e > 0.0 { drop[axis.index()] / e } else { 0.0 }
    };
    let (y, z) = (share(Axis::Y), share(Axis::Z));
    let (axis, best, other) = if y >= z { (Axis::Y, y, z) } else { (Axis::Z, z, y) };
    (best >= HANG_MIN && best >= 2.0 * other.max(0.0)).then_some(UpAxis { axis, negative: false })
}

/// Largest extent of the rest pose, unless the frames disagree by more than a factor of 2.
fn body_height(skeleton: &Skeleton, world: &WorldPositions, frames: &[usize], up: UpAxis) -> f64 {
    let rest = skeleton.rest_positions();
    let (mut low, mut high) = (DVec3::ZERO, DVec3::ZERO);
    for (joint, &p) in rest.iter().enumerate() {
        let tip = skeleton.joint(joint).end_site.map_or(p, |offset| p + offset);
        low = low.min(p).min(tip);
        high = high.max(p).max(tip);
    }
    let rest_extent = (high - low).max_element();
    let u = up.unit();
    let mut extents: Vec<f64> = frames
        .iter()
        .map(|&frame| {
            let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in world.frame(frame).iter().chain(world.frame_tips(frame)) {
                low = low.min(p.dot(u));
                high = high.max(p.dot(u));
            }
            high - low
        })
        .filter(|e| e.is_finite())
        .collect();
    let frame_extent = quantile(&mut extents, 0.5).unwrap_or(0.0);
    let height = if frame_extent > 1e-9 && !(0.5..=2.0).contains(&(rest_extent / frame_extent)) {
        frame_extent
    } else {
        rest_extent
    };
    if height.is_finite() && height > 1e-9 { height } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_is_the_twist_about_up() {
        let body = BodyFrame { up: UpAxis::Y, body_height: 1.0, floor_height: 0.0 };
        let twist = DQuat::from_rotation_y(0.7);
        let swing = DQuat::from_rotation_x(0.4);
        let yaw = body.heading(twist * swing).unwrap();
        assert!((yaw - 0.7).abs() < 1e-12, "{yaw}");
        // Forward vector pointing straight up: still a well-defined heading.
        let tilted = twist * DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
        assert!((body.heading(tilted).unwrap() - 0.7).abs() < 1e-12);
        // A half turn about a horizontal axis has no twist.
        assert_eq!(body.heading(DQuat::from_rotation_x(std::f64::consts::PI)), None);
    }

    #[test]
    fn plane_and_point_are_inverse_for_both_up_axes() {
        for up in [UpAxis::Y, UpAxis::Z, UpAxis { axis: Axis::Y, negative: true }] {
            let body = BodyFrame { up, body_height: 1.0, floor_height: 0.0 };
            let p = DVec3::new(0.3, -1.2, 2.5);
            let back = body.point(body.plane(p), body.height(p));
            assert!((back - p).length() < 1e-12);
            // Yaw rotation turns a towards b, like rotate_plane.
            let (a, b) = up.plane_axes();
            let turned = body.yaw_rotation(0.5) * a;
            let expect = rotate_plane([1.0, 0.0], 0.5);
            assert!((turned - (a * expect[0] + b * expect[1])).length() < 1e-12);
        }
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.25 - 4.0 * PI) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_config() {
        let config = BodyConfig { floor_quantile: 1.5, ..BodyConfig::default() };
        assert!(config.validate().is_err());
    }
}
