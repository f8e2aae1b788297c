//! A leading reference pose: many captures start with one frame of the skeleton's rest or
//! calibration pose (a T-pose) before the motion itself, as the CMU conversions do (ten of the
//! shared clips: cmu/01_01, 01_03, 12_01, the martial, daz, salsa and pirouette clips,
//! formats/A_test and two hand clips). It is no part of the motion: a loop back to the clip's
//! start blended it in (the demo with a rest frame at 2x: a joint turned 0.35 rad in one frame
//! where the clip's largest step is smaller), the 30 fps resample smeared it over the first
//! synthesized frame, and the input-rate detail read near it turned pirouette's root by 90
//! degrees over three frames after its first seam at 2x. The methods work on the clip with that
//! frame replaced by the next one (a one-frame hold); the pipeline puts it back as the result's
//! first frame where the result starts with a copy of the clip's start
//! ([`crate::pipeline::ReferencePose`]).
//!
//! A first frame counts as a reference pose when its largest joint turn to the next frame is
//! more than [`STEP_RATIO`] times the median of that step over the next second, and more than
//! [`MIN_TURN`]. *Measured here* on the shared clips: the ten above turn by 0.41 to 2.9 rad, 12
//! to 2,800 times the median; every other clip's first step is at most 3.4 times its median,
//! but for formats/bvh_test3's (18 times, a turn of 0.026 rad).

use mosum_motion::Motion;

/// How many times the median step of the following second the first step must be.
pub const STEP_RATIO: f64 = 8.0;
/// Smallest largest-joint turn from the first frame to the second, radians, for a reference
/// pose (a still clip's first step is not one however small its median).
pub const MIN_TURN: f64 = 0.1;

/// The largest local rotation change (radians, root included) of any joint from `frame` to
/// `frame + 1`.
pub fn largest_turn(motion: &Motion, frame: usize) -> f64 {
    (0..motion.num_joints())
        .map(|j| motion.rotation(frame, j).angle_between(motion.rotation(frame + 1, j)))
        .fold(0.0, f64::max)
}

/// Whether `motion` starts with a reference pose (see the module's doc).
pub fn starts_with_reference_pose(motion: &Motion) -> bool {
    let frames = motion.num_frames();
    // Three steps after the first at least, for a median.
    if frames < 5 {
        return false;
    }
    let second = (motion.fps().round() as usize).clamp(3, frames - 2);
    let mut steps: Vec<f64> = (1..=second).map(|f| largest_turn(motion, f)).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    let first = largest_turn(motion, 0);
    first > MIN_TURN && first > STEP_RATIO * median
}

/// `motion` with its first frame replaced by its second when it starts with a reference pose;
/// `None` when it does not.
pub fn without_reference_pose(motion: &Motion) -> Option<Motion> {
    if !starts_with_reference_pose(motion) {
        return None;
    }
    let mut working = motion.clone();
    for joint in 0..motion.num_joints() {
        working.set_rotation(0, joint, motion.rotation(1, joint));
    }
    for &joint in motion.translated_joints() {
        working.set_translation(0, joint, motion.translation(1, joint));
    }
    Some(working)
}

#[cfg(test)]
mod tests {
    use mosum_motion::DQuat;
    use mosum_motion::demo::{DemoConfig, demo};

    use super::*;

    #[test]
    fn a_rest_frame_before_the_motion_is_found_and_replaced() {
        let clip = demo(&DemoConfig::default()).motion;
        assert!(!starts_with_reference_pose(&clip), "the demo has no reference pose");
        assert!(without_reference_pose(&clip).is_none());
        // Its first frame set to the rest pose (every joint unrotated), as CMU conversions have.
        let mut with_rest = clip.clone();
        for joint in 0..clip.num_joints() {
            with_rest.set_rotation(0, joint, DQuat::IDENTITY);
        }
        assert!(starts_with_reference_pose(&with_rest));
        let working = without_reference_pose(&with_rest).unwrap();
        for joint in 0..clip.num_joints() {
            assert!(working.rotation(0, joint).angle_between(clip.rotation(1, joint)) < 1e-9);
            for frame in 1..clip.num_frames() {
                assert_eq!(working.rotation(frame, joint), clip.rotation(frame, joint));
            }
        }
        assert_eq!(working.root_position(0), clip.root_position(1));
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
            assert!(!starts_with_reference_pose(&short), "{frames} frames");
            assert_eq!(starts_with_reference_pose(&rest), frames >= 5, "{frames} frames");
        }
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
        assert!(!starts_with_reference_pose(&turned(0.05)));
        assert!(starts_with_reference_pose(&turned(0.5)));
    }
}
