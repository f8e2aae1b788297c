//! A leading reference pose (a T-pose frame before the motion): the methods work without it,
//! and the result starts with it again when it starts with a copy of the clip's start.

use mosum_bvh::{ReadOptions, parse};
use mosum_motion::demo::{DemoConfig, demo};
use mosum_motion::{DQuat, Motion};
use mosum_synth::pipeline::ReferencePose;
use mosum_synth::reference::largest_turn as turn;
use mosum_synth::{Method, RetimeConfig, TargetLength, retime};

/// The demo with its first frame set to the rest pose (every joint unrotated).
fn demo_with_rest_frame() -> Motion {
    let mut motion = demo(&DemoConfig::default()).motion;
    for joint in 0..motion.num_joints() {
        motion.set_rotation(0, joint, DQuat::IDENTITY);
    }
    motion
}

fn fit(motion: &Motion, scale: f64, method: Method) -> mosum_synth::Retimed {
    let config = RetimeConfig::new(TargetLength::Scale(scale), method);
    retime(motion, &config, None, &mut |_| {}).unwrap()
}

#[test]
fn a_result_that_starts_with_the_clips_start_starts_with_its_reference_pose() {
    let motion = demo_with_rest_frame();
    let result = fit(&motion, 2.0, Method::default());
    assert_eq!(result.reference_pose, Some(ReferencePose { frames: 1, kept: true }));
    let out = &result.motion;
    for joint in 1..motion.num_joints() {
        assert!(out.rotation(0, joint).angle_between(DQuat::IDENTITY) < 1e-9, "joint {joint}");
    }
    // The first step is the input's own, and no later frame returns to the rest pose.
    assert!((turn(out, 0) - turn(&motion, 0)).abs() < 1e-6);
    let largest_after = (1..motion.num_frames() - 1).map(|f| turn(&motion, f)).fold(0.0, f64::max);
    for frame in 1..out.num_frames() - 1 {
        assert!(turn(out, frame) <= largest_after + 1e-6, "frame {frame}: {}", turn(out, frame));
    }
}

#[test]
fn a_result_that_does_not_start_with_a_copy_leaves_the_reference_pose_out() {
    // Frame removal to half the length shows input frames 0, 2, 4...: its first step is no
    // copy of the input's, so the rest pose stays out and frame 0 is the working clip's (the
    // motion from frame 1 on, played back one frame).
    let motion = demo_with_rest_frame();
    let result = fit(&motion, 0.5, Method::Resample);
    assert_eq!(result.reference_pose, Some(ReferencePose { frames: 1, kept: false }));
    let (working, _) = mosum_synth::reference::without_reference_pose(&motion).unwrap();
    for joint in 0..motion.num_joints() {
        let off = result.motion.rotation(0, joint).angle_between(working.rotation(0, joint));
        assert!(off < 1e-9, "joint {joint}: {off}");
    }
    assert!(turn(&result.motion, 0) < 0.5 * turn(&motion, 0), "no rest pose at frame 0");
    assert_eq!(result.copies[0], None, "frame 0 is no copy of the input's frame 0");
    // A clip without one reports none.
    let plain = demo(&DemoConfig::default()).motion;
    assert_eq!(fit(&plain, 0.5, Method::Resample).reference_pose, None);
}

/// dance/pirouette.bvh (a CMU capture, 120 fps, that starts with a T-pose frame) at 2x: its
/// plan loops back to the clip's start, where the reference pose had been blended in and read
/// as texture, swinging the root by 90 degrees (1.6 rad) over three frames after the first
/// seam. No frame after the first turns any joint further than the input's largest step after
/// its own first (0.62 rad).
#[test]
fn a_loop_back_to_the_start_does_not_bring_in_the_reference_pose() {
    let test = "a_loop_back_to_the_start_does_not_bring_in_the_reference_pose";
    let Some(path) = mosum_testdata::bvh_file(test, "dance/pirouette.bvh") else { return };
    let bytes = std::fs::read(&path).unwrap();
    let motion = parse(&bytes, &ReadOptions::default()).unwrap().file.to_motion().unwrap();
    let result = fit(&motion, 2.0, Method::default());
    assert!(result.reference_pose.is_some());
    let out = &result.motion;
    let largest = (1..motion.num_frames() - 1).map(|f| turn(&motion, f)).fold(0.0, f64::max);
    let worst = (1..out.num_frames() - 1)
        .map(|f| (turn(out, f), f))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        worst.0 <= largest + 1e-6,
        "frame {}: {} against the input's {largest}",
        worst.1,
        worst.0
    );
}

/// cmu/cmu_martial_04.bvh (120 fps) starts with a T-pose frame and four frames that settle
/// after it: all five are the lead-in, and its 2x expansion, which starts with a copy of the
/// clip's start (its left foot slowed by the clean-up by up to 6e-3 rad, measured here), starts
/// with them again.
#[test]
fn a_settling_lead_in_comes_back_whole_before_a_copy_of_the_start() {
    let test = "a_settling_lead_in_comes_back_whole_before_a_copy_of_the_start";
    let Some(path) = mosum_testdata::bvh_file(test, "cmu/cmu_martial_04.bvh") else { return };
    let bytes = std::fs::read(&path).unwrap();
    let motion = parse(&bytes, &ReadOptions::default()).unwrap().file.to_motion().unwrap();
    assert_eq!(mosum_synth::reference::lead_in(&motion), 5);
    let result = fit(&motion, 2.0, Method::default());
    assert_eq!(result.reference_pose, Some(ReferencePose { frames: 5, kept: true }));
    let out = &result.motion;
    for frame in 0..5 {
        for joint in 1..motion.num_joints() {
            let off = out.rotation(frame, joint).angle_between(motion.rotation(frame, joint));
            assert!(off < 1e-9, "frame {frame} joint {joint}: {off}");
        }
    }
}

/// `retime_in_place` sets the lead-in aside in the clip itself (no copy of it) and puts it back
/// exactly: the same result as `retime`, and the clip as it was, bit for bit.
#[test]
fn retiming_in_place_gives_the_same_result_and_leaves_the_clip_as_it_was() {
    let motion = demo_with_rest_frame();
    for (scale, method) in [(2.0, Method::default()), (0.5, Method::Resample)] {
        let config = RetimeConfig::new(TargetLength::Scale(scale), method);
        let copied = retime(&motion, &config, None, &mut |_| {}).unwrap();
        let mut lent = motion.clone();
        let in_place = mosum_synth::retime_in_place(&mut lent, &config, None, &mut |_| {});
        let in_place = in_place.unwrap();
        assert_eq!(lent, motion, "the clip is as it was");
        assert_eq!(in_place.motion, copied.motion);
        assert_eq!(in_place.reference_pose, copied.reference_pose);
        assert_eq!(in_place.copies, copied.copies);
    }
    // A length it cannot reach is an error, and the clip is as it was then too.
    let config = RetimeConfig::new(TargetLength::Frames(0), Method::default());
    let mut lent = motion.clone();
    assert!(mosum_synth::retime_in_place(&mut lent, &config, None, &mut |_| {}).is_err());
    assert_eq!(lent, motion);
}

/// A frame-level method whose result starts with the working clip's first frames gets the
/// lead-in back as exact copies of the input's frames: the writer then writes the input's own
/// channel values for them, bit for bit (here a calibration pose, every joint turned 0.3 rad about a skew axis,
/// whose angles a conversion from quaternions would round).
#[test]
fn a_put_back_lead_in_is_written_as_the_inputs_own_values() {
    let mut posed = demo(&DemoConfig::default()).motion;
    let pose = DQuat::from_axis_angle(mosum_motion::DVec3::new(1.0, 2.0, -1.0).normalize(), 0.3);
    for joint in 0..posed.num_joints() {
        posed.set_rotation(0, joint, pose);
    }
    let file = mosum_bvh::BvhFile::from_motion(&posed);
    let motion = file.to_motion().unwrap();
    assert_eq!(mosum_synth::reference::lead_in(&motion), 1);
    // One frame longer by frame removal/duplication: output frame k shows input time
    // k (n - 1) / n, within a step's hundredth of frame k over the first frames.
    let frames = motion.num_frames() + 1;
    let config = RetimeConfig::new(TargetLength::Frames(frames), Method::Resample);
    let result = retime(&motion, &config, None, &mut |_| {}).unwrap();
    assert_eq!(result.reference_pose, Some(ReferencePose { frames: 1, kept: true }));
    assert_eq!(result.copies[0], Some(0), "frame 0 is the input's frame 0");
    let written = file.with_motion_copying(&result.motion, &result.copies).unwrap();
    assert_eq!(written.frame(0), file.frame(0));
}
