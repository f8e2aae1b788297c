//! A leading reference pose: many captures start with one frame of the skeleton's rest or
//! calibration pose (a T-pose) before the motion itself, as the CMU conversions do (ten of the
//! shared clips: cmu/01_01, 01_03, 12_01, the martial, daz, salsa and pirouette clips,
//! formats/A_test and two hand clips). It is no part of the motion: a loop back to the clip's
//! start blended it in (the demo with a rest frame at 2x: a joint turned 0.35 rad in one frame
//! where the clip's largest step is smaller), the 30 fps resample smeared it over the first
//! synthesized frame, and the input-rate detail read near it turned pirouette's root by 90
//! degrees over three frames after its first seam at 2x. The methods work on the clip with its
//! lead-in (that frame and the settle after it, below) replaced by the motion after it played
//! back at its first velocity ([`without_reference_pose`]);
//! the pipeline puts it back as the result's first frames where the result starts with a copy
//! of the clip's start ([`crate::pipeline::ReferencePose`]).
//!
//! A first frame counts as a reference pose when its largest joint turn to the next frame is
//! more than [`STEP_RATIO`] times the median of that step over the next second, and more than
//! [`MIN_TURN`]. *Measured here* on the shared clips: the ten above turn by 0.41 to 2.9 rad, 12
//! to 2,800 times the median; every other clip's first step is at most 3.4 times its median,
//! but for formats/bvh_test3's (18 times, a turn of 0.026 rad).
//!
//! On four of them (cmu_martial_04, cmu_05_20_daz, cmu_salsa_10, pirouette) the motion then
//! settles over a few frames, as a filter run across the pose would leave it: their steps 1-3
//! turn 6 to 84 times the median, and move a joint up to 3.8 times as far as any step after the
//! first tenth of a second. Those frames belong to the lead-in too: the frames right after the
//! pose whose turn exceeds [`SETTLE_RATIO`] times the median, for at most [`MAX_SETTLE_SECS`]
//! ([`lead_in`]: 5 frames on martial and salsa, 4 on daz and pirouette, 1 on the other six).
//! Left in the clip, they set the largest step that the methods' jump guards allow.

use mosum_motion::{DQuat, DVec3, Motion};

/// How many times the median step of the following second the first step must be.
pub const STEP_RATIO: f64 = 8.0;
/// Smallest largest-joint turn from the first frame to the second, radians, for a reference
/// pose (a still clip's first step is not one however small its median).
pub const MIN_TURN: f64 = 0.1;
/// How many times the median step a step right after the reference pose must be to belong to
/// its settle.
pub const SETTLE_RATIO: f64 = 4.0;
/// Longest settle after a reference pose, seconds.
pub const MAX_SETTLE_SECS: f64 = 0.1;

/// The largest local rotation change (radians, root included) of any joint from `frame` to
/// `frame + 1`.
pub fn largest_turn(motion: &Motion, frame: usize) -> f64 {
    (0..motion.num_joints())
        .map(|j| motion.rotation(frame, j).angle_between(motion.rotation(frame + 1, j)))
        .fold(0.0, f64::max)
}

/// How many frames of `motion` are a leading reference pose and its settle (see the module's
/// doc): 0 when it starts with none, else the pose's frame and the settling frames after it.
pub fn lead_in(motion: &Motion) -> usize {
    let frames = motion.num_frames();
    // Three steps after the first at least, for a median.
    if frames < 5 {
        return 0;
    }
    let second = (motion.fps().round() as usize).clamp(3, frames - 2);
    let mut steps: Vec<f64> = (1..=second).map(|f| largest_turn(motion, f)).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    let first = largest_turn(motion, 0);
    if first <= MIN_TURN || first <= STEP_RATIO * median {
        return 0;
    }
    // Settling frames, leaving the median's second at least three steps.
    let settle = ((MAX_SETTLE_SECS * motion.fps()).ceil() as usize).min(second - 2);
    1 + (1..=settle).take_while(|&f| largest_turn(motion, f) > SETTLE_RATIO * median).count()
}

/// A clip's [`lead_in`] frames as the input has them and as the methods get them: the motion
/// after them played backwards at its first step's velocity (each joint's rotation and
/// translation from the first frame after the lead-in to the next, extrapolated). Not a hold:
/// a still start would be a cut point no loop lands on well (pirouette at 2x no longer looped
/// back to its start, where it plays at its speed).
#[derive(Clone, Debug)]
pub struct LeadIn {
    /// How many frames.
    pub frames: usize,
    /// The input's first `frames` frames.
    original: Motion,
    /// What the methods get in their place.
    replaced: Motion,
}

impl LeadIn {
    /// The lead-in of `motion`; `None` when it has none.
    pub fn of(motion: &Motion) -> Option<LeadIn> {
        let frames = lead_in(motion);
        if frames == 0 {
            return None;
        }
        // `lead_in` leaves at least three frames after the lead-in.
        let (first, next) = (frames, frames + 1);
        let original = motion.select_frames(&(0..frames).collect::<Vec<_>>());
        let mut replaced = original.clone();
        for frame in 0..frames {
            let back = (first - frame) as f64;
            for joint in 0..motion.num_joints() {
                let from = motion.rotation(first, joint);
                let step = from.inverse() * motion.rotation(next, joint);
                let step = if step.w < 0.0 { -step } else { step };
                let (axis, angle) = step.to_axis_angle();
                let rotation = if angle > 0.0 {
                    from * DQuat::from_axis_angle(axis, -back * angle)
                } else {
                    from
                };
                replaced.set_rotation(frame, joint, rotation.normalize());
            }
            for &joint in motion.translated_joints() {
                let from = motion.translation(first, joint);
                let step = motion.translation(next, joint) - from;
                replaced.set_translation(frame, joint, from - back * step);
            }
        }
        Some(LeadIn { frames, original, replaced })
    }

    /// Writes the replaced frames into `motion` (the clip this was found on).
    pub fn set_aside(&self, motion: &mut Motion) {
        copy_frames(&self.replaced, motion);
    }

    /// Writes the input's frames back into `motion`.
    pub fn put_back(&self, motion: &mut Motion) {
        copy_frames(&self.original, motion);
    }

    /// The working clip's rotation of `joint` at `frame`, given the input `motion`.
    pub fn working_rotation(&self, motion: &Motion, frame: usize, joint: usize) -> DQuat {
        let source = if frame < self.frames { &self.replaced } else { motion };
        source.rotation(frame, joint)
    }

    /// The working clip's translation of `joint` at `frame`, given the input `motion`.
    pub fn working_translation(&self, motion: &Motion, frame: usize, joint: usize) -> DVec3 {
        let source = if frame < self.frames { &self.replaced } else { motion };
        source.translation(frame, joint)
    }
}

/// Copies every frame of `head` over the first frames of `motion` (same skeleton), exactly.
fn copy_frames(head: &Motion, motion: &mut Motion) {
    motion.overwrite_frames(0, head);
}

/// `motion` with its lead-in set aside ([`LeadIn`]), and how many frames it was; `None` when it
/// has none.
pub fn without_reference_pose(motion: &Motion) -> Option<(Motion, usize)> {
    let lead = LeadIn::of(motion)?;
    let mut working = motion.clone();
    lead.set_aside(&mut working);
    Some((working, lead.frames))
}

#[cfg(test)]
mod tests {
    use mosum_motion::demo::{DemoConfig, demo};

    use super::*;

    #[test]
    fn a_rest_frame_before_the_motion_is_found_and_replaced() {
        let clip = demo(&DemoConfig::default()).motion;
        assert_eq!(lead_in(&clip), 0, "the demo has no reference pose");
        assert!(without_reference_pose(&clip).is_none());
        // Its first frame set to the rest pose (every joint unrotated), as CMU conversions have.
        let mut with_rest = clip.clone();
        for joint in 0..clip.num_joints() {
            with_rest.set_rotation(0, joint, DQuat::IDENTITY);
        }
        assert!(lead_in(&with_rest) > 0);
        let (working, frames) = without_reference_pose(&with_rest).unwrap();
        assert_eq!(frames, 1, "the demo does not settle after it");
        for joint in 0..clip.num_joints() {
            // Frame 0 steps to frame 1 as frame 1 does to frame 2.
            let step =
                |m: &Motion, f: usize| m.rotation(f, joint).angle_between(m.rotation(f + 1, joint));
            assert!((step(&working, 0) - step(&clip, 1)).abs() < 1e-6, "joint {joint}");
            let back = clip.rotation(1, joint)
                * clip.rotation(2, joint).inverse()
                * clip.rotation(1, joint);
            assert!(working.rotation(0, joint).angle_between(back) < 1e-6, "joint {joint}");
            for frame in 1..clip.num_frames() {
                assert_eq!(working.rotation(frame, joint), clip.rotation(frame, joint));
            }
        }
        let back = clip.root_position(1) * 2.0 - clip.root_position(2);
        assert!((working.root_position(0) - back).length() < 1e-9);
    }

    #[test]
    fn clips_of_a_few_frames_have_none() {
        let clip = demo(&DemoConfig::default()).motion;
        for frames in 0..8 {
            let short = clip.select_frames(&(0..frames).collect::<Vec<_>>());
            let mut rest = short.clone();
            for joint in (0..clip.num_joints()).filter(|_| frames > 0) {
                rest.set_rotation(0, joint, DQuat::IDENTITY);
            }
            assert_eq!(lead_in(&short), 0, "{frames} frames");
            assert_eq!(lead_in(&rest) > 0, frames >= 5, "{frames} frames");
        }
    }

    #[test]
    fn the_frames_that_settle_after_the_pose_belong_to_the_lead_in() {
        let clip = demo(&DemoConfig::default()).motion;
        // The rest pose, then two frames a third and two thirds of the way to frame 3's pose,
        // as a filter run across the pose leaves them.
        let mut settling = clip.clone();
        for joint in 0..clip.num_joints() {
            let pose = clip.rotation(3, joint);
            settling.set_rotation(0, joint, DQuat::IDENTITY);
            settling.set_rotation(1, joint, DQuat::IDENTITY.slerp(pose, 1.0 / 3.0));
            settling.set_rotation(2, joint, DQuat::IDENTITY.slerp(pose, 2.0 / 3.0));
        }
        assert_eq!(lead_in(&settling), 3);
        let (working, frames) = without_reference_pose(&settling).unwrap();
        assert_eq!(frames, 3);
        // The lead-in plays the motion's first step backwards, every step alike.
        for joint in 0..clip.num_joints() {
            let step =
                |f: usize| working.rotation(f, joint).angle_between(working.rotation(f + 1, joint));
            for frame in 0..3 {
                assert!((step(frame) - step(3)).abs() < 1e-6, "joint {joint} frame {frame}");
            }
        }
        // A settle longer than MAX_SETTLE_SECS (five frames, 0.17 s at the demo's 30 fps) is
        // cut at it: three frames after the pose.
        let mut long = clip.clone();
        for joint in 0..clip.num_joints() {
            let pose = clip.rotation(6, joint);
            // Swinging between the rest pose and frame 6's.
            for frame in 0..6 {
                let rotation = if frame % 2 == 0 { DQuat::IDENTITY } else { pose };
                long.set_rotation(frame, joint, rotation);
            }
        }
        assert_eq!(clip.fps(), 30.0);
        assert_eq!(lead_in(&long), 4);
    }

    #[test]
    fn a_small_first_turn_is_no_reference_pose_however_still_the_rest() {
        let clip = demo(&DemoConfig::default()).motion;
        let mut still = clip.clone();
        for frame in 0..clip.num_frames() {
            for joint in 0..clip.num_joints() {
                still.set_rotation(frame, joint, clip.rotation(0, joint));
            }
        }
        let turned = |angle: f64| {
            let mut m = still.clone();
            m.set_rotation(0, 1, DQuat::from_rotation_x(angle) * still.rotation(0, 1));
            m
        };
        assert_eq!(lead_in(&turned(0.05)), 0);
        assert!(lead_in(&turned(0.5)) > 0);
    }
}
