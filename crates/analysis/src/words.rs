//! Motion words (Aristidou et al., Deep Motifs and Motion Signatures, SIGGRAPH Asia 2018):
//! short overlapping windows of a clip at ~30 fps, each described by the positions and velocities
//! of a set of joints relative to the window's centre frame (its root on the floor plane and its
//! heading), in body heights, flattened.
//!
//! Descriptor of a word starting at `s` with length `L`, centre `c = s + L / 2`: for every
//! `pose_step`-th frame `f` in `s..s + L` and every described joint `j`,
//! - position: `rot(-heading_c) * plane(p_fj - root_c)` (2 values) and the height of `p_fj` above
//!   the floor (1 value), divided by the body height;
//! - velocity: the central difference of the same quantities, body heights per second, times
//!   `velocity_weight_secs`.
//!
//! Dimension: `ceil(L / pose_step) * num_joints * 6`. The heading is the root's twist about up
//! (mosum-features' [`BodyFrame::heading`]); with landmarks it is offset by a per-clip constant
//! so that the heading frame's first axis is the body's facing (`across x up` from hips and
//! shoulders), which makes rigs with different rest orientations comparable.

use mosum_features::body::{rotate_plane, wrap_angle};
use mosum_features::{BodyConfig, BodyFrame};
use mosum_motion::resample::resample_to_frame_time;
use mosum_motion::{DVec3, Motion, world_positions_all};
use serde::{Deserialize, Serialize};

use crate::config::{DescriptorChoice, WordConfig};
use crate::error::AnalysisError;
use crate::landmarks::Landmarks;
use crate::matrix::Matrix;

/// Which joints the descriptor of an analysis used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DescriptorKind {
    /// The ten body landmarks (comparable across rigs).
    Landmarks,
    /// Every joint of the skeleton.
    AllJoints,
}

/// A clip prepared for description: at the analysis frame rate, with world positions of the
/// described joints, its body frame and per-frame heading.
#[derive(Debug)]
pub(crate) struct Prepared {
    /// Frames per second of the analysis.
    pub(crate) fps: f64,
    /// Frames at the analysis rate.
    pub(crate) num_frames: usize,
    /// Frames of the input clip.
    pub(crate) input_frames: usize,
    /// Frames per second of the input clip.
    pub(crate) input_fps: f64,
    /// Which joints are described.
    pub(crate) descriptor: DescriptorKind,
    /// Described joints per frame.
    pub(crate) num_joints: usize,
    /// World positions, (num_frames, num_joints), file units.
    pub(crate) positions: Vec<DVec3>,
    /// Up axis, floor and body height.
    pub(crate) body: BodyFrame,
    /// Heading per frame (radians, unwrapped); (num_frames,).
    pub(crate) heading: Vec<f64>,
}

impl Prepared {
    /// Resamples (above `max_fps`, or to `exact_fps` whenever given and different), picks the
    /// joints and runs forward kinematics.
    pub(crate) fn new(
        motion: &Motion,
        words: &WordConfig,
        choice: DescriptorChoice,
        exact_fps: Option<f64>,
    ) -> Result<Prepared, AnalysisError> {
        let input_fps = motion.fps();
        let rate = exact_fps.unwrap_or_else(|| words.rate_for(input_fps));
        let resampled;
        let clip = if (rate - input_fps).abs() > 1e-9 * input_fps && motion.num_frames() > 1 {
            resampled = resample_to_frame_time(motion, 1.0 / rate)?;
            &resampled
        } else {
            motion
        };
        let (joints, landmarks) = match choice {
            DescriptorChoice::AllJoints => ((0..motion.num_joints()).collect::<Vec<_>>(), None),
            DescriptorChoice::Landmarks => {
                let found = Landmarks::detect(motion)?;
                (found.joints.to_vec(), Some(found))
            }
            DescriptorChoice::Auto => match Landmarks::detect(motion) {
                Ok(found) => (found.joints.to_vec(), Some(found)),
                Err(_) => ((0..motion.num_joints()).collect(), None),
            },
        };
        let body = BodyFrame::detect(clip, &BodyConfig::default())?;
        let all = world_positions_all(clip);
        let n = clip.num_frames();
        let stride = clip.num_joints();
        let positions: Vec<DVec3> = (0..n)
            .flat_map(|f| joints.iter().map(move |&j| (f, j)))
            .map(|(f, j)| all[f * stride + j])
            .collect();
        let mut heading = Vec::with_capacity(n);
        let mut previous = 0.0;
        for f in 0..n {
            let yaw = body.heading(clip.rotation(f, 0)).unwrap_or(previous);
            let unwrapped = if f == 0 { yaw } else { previous + wrap_angle(yaw - previous) };
            heading.push(unwrapped);
            previous = unwrapped;
        }
        if let Some(landmarks) = &landmarks {
            let offset = facing_offset(&body, &all, stride, landmarks, &heading);
            heading.iter_mut().for_each(|h| *h += offset);
        }
        Ok(Prepared {
            fps: clip.fps(),
            num_frames: n,
            input_frames: motion.num_frames(),
            input_fps,
            descriptor: if landmarks.is_some() {
                DescriptorKind::Landmarks
            } else {
                DescriptorKind::AllJoints
            },
            num_joints: joints.len(),
            positions,
            body,
            heading,
        })
    }

    /// Position of described joint `j` at frame `f` (clamped to the clip).
    pub(crate) fn at(&self, f: usize, j: usize) -> DVec3 {
        self.positions[f.min(self.num_frames - 1) * self.num_joints + j]
    }

    /// Input frame nearest in time to analysis frame `a` (may equal `input_frames` for an
    /// exclusive end).
    pub(crate) fn to_input(&self, a: usize) -> usize {
        ((a as f64 * self.input_fps / self.fps).round() as usize).min(self.input_frames)
    }

    /// Analysis frame nearest in time to input frame `f`.
    pub(crate) fn to_analysis(&self, f: usize) -> usize {
        ((f as f64 * self.fps / self.input_fps).round() as usize)
            .min(self.num_frames.saturating_sub(1))
    }

    /// `(plane a, plane b, height)` of world point `p` relative to the root at `reference`,
    /// in the heading frame of `reference`, body heights.
    pub(crate) fn local(&self, p: DVec3, reference: usize) -> [f64; 3] {
        let inverse = 1.0 / self.body.body_height;
        let root = self.body.plane(self.at(reference, 0));
        let plane = self.body.plane(p);
        let turned =
            rotate_plane([plane[0] - root[0], plane[1] - root[1]], -self.heading[reference]);
        let height = self.body.height(p) - self.body.floor_height;
        [turned[0] * inverse, turned[1] * inverse, height * inverse]
    }

    /// Velocity of joint `j` at frame `f` (central difference) in the heading frame of
    /// `reference`, body heights per second.
    pub(crate) fn velocity(&self, f: usize, j: usize, reference: usize) -> [f64; 3] {
        let (lo, hi) = (f.saturating_sub(1), (f + 1).min(self.num_frames - 1));
        if hi == lo {
            return [0.0; 3];
        }
        let delta = (self.at(hi, j) - self.at(lo, j))
            * (self.fps / (hi - lo) as f64 / self.body.body_height);
        let plane = rotate_plane(self.body.plane(delta), -self.heading[reference]);
        [plane[0], plane[1], self.body.height(delta)]
    }
}

/// Circular mean of (facing from hips and shoulders) - (root heading), radians.
fn facing_offset(
    body: &BodyFrame,
    all: &[DVec3],
    stride: usize,
    landmarks: &Landmarks,
    heading: &[f64],
) -> f64 {
    let up = body.up.unit();
    let (mut sin, mut cos) = (0.0, 0.0);
    for (f, &h) in heading.iter().enumerate() {
        let p = |j: usize| all[f * stride + j];
        let [hl, hr, sl, sr] = landmarks.across;
        let across: DVec3 = (p(hl) - p(hr)) + (p(sl) - p(sr));
        let forward = body.plane(across.cross(up));
        if forward[0].hypot(forward[1]) < 1e-9 {
            continue;
        }
        let difference = forward[1].atan2(forward[0]) - h;
        sin += difference.sin();
        cos += difference.cos();
    }
    if sin == 0.0 && cos == 0.0 { 0.0 } else { sin.atan2(cos) }
}

/// Word start frames: every `stride` frames while a whole word fits, plus a last word ending at
/// the last frame; one word at 0 when the clip is shorter than a word; none for no frames.
pub(crate) fn word_starts(num_frames: usize, length: usize, stride: usize) -> Vec<usize> {
    if num_frames == 0 {
        return Vec::new();
    }
    if num_frames <= length {
        return vec![0];
    }
    let last = num_frames - length;
    let mut starts: Vec<usize> = (0..=last).step_by(stride.max(1)).collect();
    if starts.last() != Some(&last) {
        starts.push(last);
    }
    starts
}

/// Descriptors of the words at `starts` (length `length` frames; frames past the end repeat the
/// last frame): (starts.len(), ceil(length / pose_step) * num_joints * 6).
pub(crate) fn describe(
    prepared: &Prepared,
    starts: &[usize],
    length: usize,
    words: &WordConfig,
) -> Matrix {
    let poses = length.div_ceil(words.pose_step);
    let dims = poses * prepared.num_joints * 6;
    let mut out = Matrix::zeros(starts.len(), dims);
    for (w, &start) in starts.iter().enumerate() {
        let centre = (start + length / 2).min(prepared.num_frames - 1);
        let row = out.row_mut(w);
        let mut k = 0;
        for u in (0..length).step_by(words.pose_step) {
            let f = (start + u).min(prepared.num_frames - 1);
            for j in 0..prepared.num_joints {
                let position = prepared.local(prepared.at(f, j), centre);
                let velocity = prepared.velocity(f, j, centre);
                row[k..k + 3].copy_from_slice(&position);
                for (dst, v) in row[k + 3..k + 6].iter_mut().zip(velocity) {
                    *dst = v * words.velocity_weight_secs;
                }
                k += 6;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_cover_the_clip() {
        assert_eq!(word_starts(0, 20, 5), Vec::<usize>::new());
        assert_eq!(word_starts(7, 20, 5), vec![0]);
        assert_eq!(word_starts(20, 20, 5), vec![0]);
        assert_eq!(word_starts(32, 20, 5), vec![0, 5, 10, 12]);
        assert_eq!(word_starts(30, 20, 5), vec![0, 5, 10]);
    }
}
