//! A clip prepared for drawing: world positions of its joints and End Sites at the frames to be
//! drawn, its bones with their limb side, its body frame and the direction it faces.

use mosum_features::{BodyConfig, BodyFrame};
use mosum_motion::kinematics::pose;
use mosum_motion::{DVec3, Motion};

use crate::camera::{Extent, View};
use crate::error::RenderError;
use crate::figure::{LimbSide, limb_sides};

/// One bone: a line between two points of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Bone {
    /// Index of the parent end among a frame's points.
    pub from: usize,
    /// Index of the child end.
    pub to: usize,
}

/// A clip sampled at the frames to be drawn.
#[derive(Clone, Debug)]
pub(crate) struct Scene {
    /// The clip's label.
    pub label: String,
    /// Frames of the whole clip.
    pub num_frames: usize,
    /// Its body frame.
    pub body: BodyFrame,
    /// Bones: one per non-root joint (parent -> joint) and one per End Site (joint -> tip).
    pub bones: Vec<Bone>,
    /// Side of each point (joints first, then End Sites in joint order).
    pub sides: Vec<LimbSide>,
    /// The sampled clip frames, increasing.
    pub frames: Vec<usize>,
    /// World positions, (frames.len(), sides.len()) row-major, file units.
    pub points: Vec<DVec3>,
    /// Horizontal unit vector the figure faces in the first sampled frame; zero when unknown.
    pub facing: DVec3,
}

impl Scene {
    /// Samples `motion` at `frames` (increasing, each below the frame count; not empty).
    pub(crate) fn new(
        label: &str,
        motion: &Motion,
        frames: Vec<usize>,
    ) -> Result<Scene, RenderError> {
        let skeleton = motion.skeleton();
        let body = BodyFrame::detect(motion, &BodyConfig::default())
            .map_err(|source| RenderError::Body { label: label.to_string(), source })?;
        let num_joints = skeleton.num_joints();
        let tips: Vec<usize> =
            (0..num_joints).filter(|&j| skeleton.joint(j).end_site.is_some()).collect();
        let mut bones: Vec<Bone> = (1..num_joints)
            .filter_map(|j| skeleton.parent(j).map(|p| Bone { from: p, to: j }))
            .collect();
        bones.extend(tips.iter().enumerate().map(|(i, &j)| Bone { from: j, to: num_joints + i }));
        let mut sides = limb_sides(skeleton);
        let tip_sides: Vec<LimbSide> = tips.iter().map(|&j| sides[j]).collect();
        sides.extend(tip_sides);
        let mut points = Vec::with_capacity(frames.len() * sides.len());
        for &frame in &frames {
            let pose = pose(motion, frame);
            points.extend_from_slice(&pose.positions);
            points.extend(tips.iter().map(|&j| pose.end_site(motion, j).unwrap_or(DVec3::NAN)));
        }
        let mut scene = Scene {
            label: label.to_string(),
            num_frames: motion.num_frames(),
            body,
            bones,
            sides,
            frames,
            points,
            facing: DVec3::ZERO,
        };
        if !scene.points.iter().any(|p| p.is_finite()) {
            return Err(RenderError::NoFinitePositions { label: label.to_string() });
        }
        scene.facing = scene.facing_at(0);
        Ok(scene)
    }

    /// Points per frame.
    pub(crate) fn points_per_frame(&self) -> usize {
        self.sides.len()
    }

    /// The points of sampled frame `k`.
    pub(crate) fn frame_points(&self, k: usize) -> &[DVec3] {
        let n = self.points_per_frame();
        &self.points[k * n..(k + 1) * n]
    }

    /// The root position at sampled frame `k`.
    pub(crate) fn root(&self, k: usize) -> DVec3 {
        self.frame_points(k)[0]
    }

    /// The point on the floor below the mean finite root position of the sampled frames.
    pub(crate) fn mean_floor_point(&self) -> DVec3 {
        let roots: Vec<DVec3> =
            (0..self.frames.len()).map(|k| self.root(k)).filter(|p| p.is_finite()).collect();
        let mean = roots.iter().sum::<DVec3>() / roots.len().max(1) as f64;
        self.floor_below(mean)
    }

    /// The point on the floor below `point`.
    pub(crate) fn floor_below(&self, point: DVec3) -> DVec3 {
        self.body.point(self.body.plane(point), self.body.floor_height)
    }

    /// Facing at sampled frame `k`: `(mean left - mean right) x up`, horizontal and normalized;
    /// zero when the names give no sides.
    fn facing_at(&self, k: usize) -> DVec3 {
        let up = self.body.up.unit();
        let mean = |side: LimbSide| {
            let chosen: Vec<DVec3> = self
                .frame_points(k)
                .iter()
                .zip(&self.sides)
                .filter(|(p, s)| **s == side && p.is_finite())
                .map(|(p, _)| *p)
                .collect();
            (!chosen.is_empty()).then(|| chosen.iter().sum::<DVec3>() / chosen.len() as f64)
        };
        let (Some(left), Some(right)) = (mean(LimbSide::Left), mean(LimbSide::Right)) else {
            return DVec3::ZERO;
        };
        let lateral = left - right;
        let facing = lateral.cross(up);
        let horizontal = facing - up * facing.dot(up);
        horizontal.try_normalize().unwrap_or(DVec3::ZERO)
    }

    /// Extent of every finite point of the sampled frames `ks` in `view`, with the view's
    /// origin moved by `origin_of(k)` per frame.
    pub(crate) fn extent(&self, view: &View, mut origin_of: impl FnMut(usize) -> DVec3) -> Extent {
        let mut extent = Extent::EMPTY;
        for k in 0..self.frames.len() {
            let view = view.with_origin(origin_of(k));
            for &point in self.frame_points(k) {
                if let Some([x, y, _]) = view.project(point) {
                    extent.include(x, y);
                }
            }
        }
        extent
    }

    /// Bounds `[low, high]` of the floor-plane coordinates of the finite sampled points.
    pub(crate) fn floor_bounds(&self) -> ([f64; 2], [f64; 2]) {
        let (mut low, mut high) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for point in self.points.iter().filter(|p| p.is_finite()) {
            let plane = self.body.plane(*point);
            for axis in 0..2 {
                low[axis] = low[axis].min(plane[axis]);
                high[axis] = high[axis].max(plane[axis]);
            }
        }
        (low, high)
    }
}

/// `count` frames spread evenly over `0..num_frames` (first and last included), increasing and
/// without repeats; `num_frames` must be positive.
pub(crate) fn spread_frames(num_frames: usize, count: usize) -> Vec<usize> {
    if count <= 1 || num_frames == 1 {
        return vec![0];
    }
    let last = (num_frames - 1) as f64;
    let mut frames: Vec<usize> =
        (0..count).map(|i| (i as f64 * last / (count - 1) as f64).round() as usize).collect();
    frames.dedup();
    frames
}

/// Checks that there is at least one motion and that none is empty.
pub(crate) fn check_motions(motions: &[(&str, &Motion)]) -> Result<(), RenderError> {
    if motions.is_empty() {
        return Err(RenderError::NoMotions);
    }
    if let Some((label, _)) = motions.iter().find(|(_, m)| m.num_frames() == 0) {
        return Err(RenderError::EmptyMotion { label: label.to_string() });
    }
    Ok(())
}

/// A new pixmap of `width` x `height` pixels filled with `background`.
pub(crate) fn new_pixmap(
    width: u32,
    height: u32,
    background: crate::color::Rgb,
) -> Result<tiny_skia::Pixmap, RenderError> {
    let mut pixmap = tiny_skia::Pixmap::new(width, height)
        .ok_or(RenderError::TooLarge { width: width.into(), height: height.into() })?;
    pixmap.fill(background.skia(1.0));
    Ok(pixmap)
}

/// Copies `panel` into `canvas` with its top-left corner at `(x, y)` (it must fit).
pub(crate) fn blit(canvas: &mut tiny_skia::Pixmap, panel: &tiny_skia::Pixmap, x: u32, y: u32) {
    let canvas_row = canvas.width() as usize * 4;
    let panel_row = panel.width() as usize * 4;
    let source = panel.data();
    let target = canvas.data_mut();
    for row in 0..panel.height() as usize {
        let at = (y as usize + row) * canvas_row + x as usize * 4;
        target[at..at + panel_row].copy_from_slice(&source[row * panel_row..(row + 1) * panel_row]);
    }
}

/// `text` cut to at most `max_chars` characters, ending in `..` when cut.
pub(crate) fn truncate(text: &str, max_chars: usize) -> String {
    if text.chars().count() <= max_chars {
        return text.to_string();
    }
    let kept: String = text.chars().take(max_chars.saturating_sub(2)).collect();
    format!("{kept}..")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::CameraConfig;

    /// Projected height of the head above the lowest foot at frame 0, body heights.
    fn head_above_feet(motion: &Motion) -> f64 {
        let scene = Scene::new("clip", motion, vec![0]).unwrap();
        let view = View::new(
            &CameraConfig::default(),
            &scene.body,
            scene.facing,
            scene.mean_floor_point(),
        );
        let skeleton = motion.skeleton();
        let named = |word: &'static str| {
            (0..skeleton.num_joints())
                .filter(move |&j| skeleton.joint(j).name.to_lowercase().contains(word))
        };
        let y = |j: usize| view.project(scene.frame_points(0)[j]).unwrap()[1];
        let head = named("head").map(y).fold(f64::NEG_INFINITY, f64::max);
        let foot = named("foot").map(y).fold(f64::INFINITY, f64::min);
        head - foot
    }

    fn load(relative: &str) -> Option<Motion> {
        let path = mosum_testdata::bvh_file("render upright", relative)?;
        let bytes = std::fs::read(path).unwrap();
        let parsed = mosum_bvh::parse(&bytes, &Default::default()).unwrap();
        Some(parsed.file.to_motion().unwrap())
    }

    #[test]
    fn y_up_and_z_up_clips_stand_upright() {
        let demo = mosum_motion::demo::demo(&Default::default()).motion;
        let height = head_above_feet(&demo);
        assert!(height > 0.7, "demo: head {height} body heights above the feet");
        // bvh_example is Z-up; CMU 05_20 is Y-up.
        for relative in ["formats/bvh_example.bvh", "dance/cmu_05_20_daz.bvh"] {
            if let Some(motion) = load(relative) {
                let height = head_above_feet(&motion);
                assert!(height > 0.7, "{relative}: head {height} body heights above the feet");
            }
        }
    }

    #[test]
    fn spread_frames_includes_both_ends_without_repeats() {
        assert_eq!(spread_frames(100, 5), vec![0, 25, 50, 74, 99]);
        assert_eq!(spread_frames(3, 6), vec![0, 1, 2]);
        assert_eq!(spread_frames(1, 4), vec![0]);
        assert_eq!(spread_frames(10, 1), vec![0]);
    }

    #[test]
    fn facing_of_the_demo_is_plus_z_and_end_sites_get_bones() {
        let demo = mosum_motion::demo::demo(&Default::default()).motion;
        let scene = Scene::new("demo", &demo, vec![0, 10]).unwrap();
        assert!(scene.facing.dot(DVec3::Z) > 0.9, "{}", scene.facing);
        let tips = demo.skeleton().joints().iter().filter(|j| j.end_site.is_some()).count();
        assert_eq!(scene.bones.len(), demo.num_joints() - 1 + tips);
        assert_eq!(scene.points.len(), 2 * (demo.num_joints() + tips));
    }
}
