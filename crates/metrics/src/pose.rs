//! The per-frame pose descriptor the matching metrics compare (algorithms.md section 7; the
//! same pose as the distinctive windows of `mosum-analysis`): joint positions relative to the
//! frame's own root and heading, so it ignores where the character stands and faces.
//!
//! Frame t of a motion with J joints becomes, for every joint j (world position `p_tj`):
//! `rot(-heading_t) * plane(p_tj - root_t)` (2 values) and `height(p_tj) - floor` (1 value),
//! all divided by `body_height * sqrt(J)`. With this scale the Euclidean distance of two frames
//! is the root-mean-square joint distance in body heights, whatever the joint count. The
//! heading is the root rotation's twist about up ([`BodyFrame::heading`]); the up axis, floor
//! and body height are the source's, for both motions.

use mosum_features::BodyFrame;
use mosum_features::body::rotate_plane;
use mosum_motion::Motion;
use mosum_synth::cleanup::JointPositions;

/// Values per descriptor row are padded with zeros to a multiple of this (for vectorization).
const LANES: usize = 8;

/// Pose descriptors of every frame: (num_frames, dims) row-major f32, body heights / sqrt(J).
#[derive(Clone, Debug, PartialEq)]
pub struct PoseFeatures {
    num_frames: usize,
    dims: usize,
    values: Vec<f32>,
}

impl PoseFeatures {
    /// Describes every frame of `motion`, whose world positions are `positions`, in the body
    /// frame `body`.
    pub fn new(motion: &Motion, positions: &JointPositions, body: &BodyFrame) -> PoseFeatures {
        let num_frames = positions.num_frames();
        let num_joints = positions.num_joints();
        let dims = (3 * num_joints).div_ceil(LANES) * LANES;
        let scale = 1.0 / (body.body_height * (num_joints.max(1) as f64).sqrt());
        let mut values = vec![0.0f32; num_frames * dims];
        let mut heading = 0.0;
        for (frame, row) in values.chunks_exact_mut(dims.max(1)).enumerate().take(num_frames) {
            heading = body.heading(motion.rotation(frame, 0)).unwrap_or(heading);
            let root = body.plane(positions.at(frame, 0));
            for (joint, &p) in positions.frame(frame).iter().enumerate() {
                let plane = body.plane(p);
                let local = rotate_plane([plane[0] - root[0], plane[1] - root[1]], -heading);
                let height = body.height(p) - body.floor_height;
                row[3 * joint] = (local[0] * scale) as f32;
                row[3 * joint + 1] = (local[1] * scale) as f32;
                row[3 * joint + 2] = (height * scale) as f32;
            }
        }
        PoseFeatures { num_frames, dims, values }
    }

    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// Values per row (3 per joint, zero-padded to a multiple of 8).
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The descriptor of `frame`; (dims,).
    pub fn frame(&self, frame: usize) -> &[f32] {
        &self.values[frame * self.dims..(frame + 1) * self.dims]
    }
}

/// Euclidean distance of two descriptor rows of equal length (a multiple of 8): the RMS joint
/// distance of the two poses, body heights.
pub fn frame_distance(a: &[f32], b: &[f32]) -> f32 {
    let mut sums = [0.0f32; LANES];
    for (x, y) in a.chunks_exact(LANES).zip(b.chunks_exact(LANES)) {
        for lane in 0..LANES {
            let d = x[lane] - y[lane];
            sums[lane] += d * d;
        }
    }
    sums.iter().sum::<f32>().sqrt()
}

/// For tests: the demo motion and its body frame, whose frame selections give pose features.
#[cfg(test)]
pub(crate) struct DemoClips {
    pub(crate) motion: Motion,
    body: BodyFrame,
}

#[cfg(test)]
impl DemoClips {
    pub(crate) fn new() -> DemoClips {
        let motion = mosum_motion::demo::demo(&mosum_motion::demo::DemoConfig::default()).motion;
        let body = BodyFrame::detect(&motion, &mosum_features::BodyConfig::default()).unwrap();
        DemoClips { motion, body }
    }

    /// The pose features of the demo's `frames`, in that order.
    pub(crate) fn poses(&self, frames: &[usize]) -> PoseFeatures {
        let clip = self.motion.select_frames(frames);
        PoseFeatures::new(&clip, &JointPositions::compute(&clip), &self.body)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_features::BodyConfig;
    use mosum_motion::DVec3;
    use mosum_motion::demo::{DemoConfig, demo};

    /// Moving and turning the whole motion leaves the descriptor unchanged.
    #[test]
    fn ignores_position_and_facing() {
        let motion = demo(&DemoConfig::default()).motion;
        let frames: Vec<usize> = (0..60).collect();
        let clip = motion.select_frames(&frames);
        let turn = mosum_motion::DQuat::from_rotation_y(1.1);
        let moved = clip
            .from_fn(clip.num_frames(), |f, rotations, translations| {
                rotations.copy_from_slice(clip.frame_rotations(f));
                rotations[0] = turn * rotations[0];
                for (slot, t) in translations.iter_mut().enumerate() {
                    let joint = clip.translated_joints()[slot];
                    *t = clip.translation(f, joint);
                }
                translations[0] = turn * translations[0] + DVec3::new(300.0, 0.0, -120.0);
            })
            .unwrap();
        let body = BodyFrame::detect(&clip, &BodyConfig::default()).unwrap();
        let a = PoseFeatures::new(&clip, &JointPositions::compute(&clip), &body);
        let b = PoseFeatures::new(&moved, &JointPositions::compute(&moved), &body);
        assert_eq!(a.dims() % LANES, 0);
        for f in 0..a.num_frames() {
            let d = frame_distance(a.frame(f), b.frame(f));
            assert!(d < 1e-5, "frame {f}: {d}");
        }
        // Different frames are apart.
        assert!(frame_distance(a.frame(0), a.frame(45)) > 1e-3);
    }
}
