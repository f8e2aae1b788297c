//! Pop guard: where the clean-up left a frame-to-frame step of a joint or a foot's End Site larger
//! than both the source's largest such step and the step before clean-up (a knee snapping to an
//! out-of-reach pin, a foot turning at once to point its toe at a pin), its edit is faded back
//! out around that frame, trading a little foot sliding for no pop. End Sites count: a foot
//! that only turns moves its toe tip most (*measured here*: formats/Boxing_Toes at 0.5x, an
//! ankle turned by 20 degrees in one frame moved the toe's End Site 1.23 times the source's
//! largest step, its joints less than the source's).
//!
//! So do turns: a joint whose local rotation changes between two frames by more than its
//! allowance ([`measure::turn_allowance`]) and than before the clean-up pops too, however
//! little that moves the points (a thigh that twists about itself moves no joint).

use mosum_features::BodyFrame;
use mosum_motion::Motion;
use mosum_motion::rotation::Crossfade;

use crate::cleanup::even::MAX_RADIUS_SECS;
use crate::cleanup::measure::{self, JointPositions};

/// Largest joint move (file units) into each frame; shape (num_frames,), 0 for frame 0.
pub(super) fn steps(positions: &JointPositions) -> Vec<f64> {
    let mut out = vec![0.0; positions.num_frames()];
    for (frame, step) in out.iter_mut().enumerate().skip(1) {
        *step = positions
            .frame(frame - 1)
            .iter()
            .zip(positions.frame(frame))
            .map(|(a, b)| (*b - *a).length())
            .fold(0.0, f64::max);
    }
    out
}

/// Per frame (num_frames,), whether some joint's local rotation changes into it by more than
/// its allowance (from `largest`, the source's largest turns) and than in `original` there;
/// all false with no `largest`.
fn turn_pops(result: &Motion, original: &Motion, largest: &[f64]) -> Vec<bool> {
    let allowance = measure::turn_allowance(result, largest, measure::GUARD_TURN_MARGIN);
    (0..result.num_frames())
        .map(|frame| {
            frame > 0
                && allowance.iter().enumerate().any(|(joint, &allowed)| {
                    let allowed = allowed.max(measure::turn(original, frame, joint));
                    measure::turn(result, frame, joint) > allowed * (1.0 + 1e-6) + 1e-12
                })
        })
        .collect()
}

/// Fades `result` back towards `original` (the motion before the edits being guarded; same
/// skeleton and length) around every frame whose largest joint step exceeds
/// `max(limit_body_heights * body height, the original's largest step within
/// [`MAX_RADIUS_SECS`] of it)` (steps of the joints and
/// of the End Sites of `tips`), or where a joint turns further than `turns` allow (the
/// source's largest turns, one per joint, or empty; see [`turn_pops`]), over `radius` frames on
/// each side with a smooth weight; repeats up to five times, doubling the radius each time (a
/// large edit faded over a few frames can still step too far). Returns the number of frames
/// changed.
pub(crate) fn guard_pops(
    result: &mut Motion,
    original: &Motion,
    body: &BodyFrame,
    limit_body_heights: f64,
    radius: usize,
    tips: &[usize],
    turns: &[f64],
) -> usize {
    if result.num_frames() != original.num_frames() || result.num_frames() < 2 {
        return 0;
    }
    let limit = limit_body_heights * body.body_height;
    let original_steps = steps(&JointPositions::compute_with_end_sites(original, tips));
    let n = result.num_frames();
    // A step no larger than the original's largest within an evened region's reach is not a
    // new pop: the evening spread that one over its neighbours, and fading them back would put
    // it back (*measured here*: formats/sinusoidal at 4.5x, whose jumps the evening had brought
    // from 2.2 to 1.1 times the source's largest, went back to 3.7 times).
    // (A frame time too small or not finite saturates the reach: the whole clip.)
    let reach = (MAX_RADIUS_SECS / result.frame_time_secs()).round() as usize;
    let original_near: Vec<f64> = (0..n)
        .map(|frame| {
            let (start, end) = (frame.saturating_sub(reach), frame.saturating_add(reach));
            original_steps[start..=end.min(n - 1)].iter().copied().fold(0.0, f64::max)
        })
        .collect();
    let mut changed = vec![false; n];
    let mut radius = radius.max(1);
    for round in 0..5 {
        if round > 0 {
            radius = (radius * 2).min(n);
        }
        let result_steps = steps(&JointPositions::compute_with_end_sites(result, tips));
        let turned = turn_pops(result, original, turns);
        let mut weights = vec![0.0f64; n];
        let mut any = false;
        for frame in 1..n {
            let allowed = limit.max(original_near[frame]) * (1.0 + 1e-6);
            if result_steps[frame] <= allowed && !turned[frame] {
                continue;
            }
            any = true;
            let start = frame.saturating_sub(radius);
            let end = (frame + radius).min(n - 1);
            for (g, weight) in weights.iter_mut().enumerate().take(end + 1).skip(start) {
                let distance = g.abs_diff(frame) as f64 / (radius + 1) as f64;
                let x = (1.0 - distance).clamp(0.0, 1.0);
                *weight = weight.max(x * x * (3.0 - 2.0 * x));
            }
        }
        if !any {
            break;
        }
        // One crossfade per joint and run of faded frames, continuous over the run.
        let mut fades = vec![Crossfade::new(); result.num_joints()];
        for (frame, &w) in weights.iter().enumerate() {
            if w <= 0.0 {
                fades.fill(Crossfade::new());
                continue;
            }
            changed[frame] = true;
            for (joint, fade) in fades.iter_mut().enumerate() {
                let blended =
                    fade.blend(result.rotation(frame, joint), original.rotation(frame, joint), w);
                result.set_rotation(frame, joint, blended);
            }
            for &joint in original.translated_joints() {
                let t =
                    result.translation(frame, joint).lerp(original.translation(frame, joint), w);
                result.set_translation(frame, joint, t);
            }
        }
    }
    changed.iter().filter(|&&c| c).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mosum_features::{BodyConfig, BodyFrame};
    use mosum_motion::demo::{DemoConfig, demo};
    use mosum_motion::{DQuat, DVec3};

    fn largest_step(motion: &Motion) -> f64 {
        steps(&JointPositions::compute(motion)).into_iter().fold(0.0, f64::max)
    }

    #[test]
    fn a_pop_made_after_the_original_is_faded_out_and_nothing_else_changes() {
        let original = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&original, &BodyConfig::default()).unwrap();
        let knee = original.skeleton().find("LeftLeg").unwrap();
        let limit = largest_step(&original) / body.body_height;
        let mut result = original.clone();
        // A knee that snaps by 60 degrees for frames 400..410: two pops.
        for frame in 400..410 {
            let bent = result.rotation(frame, knee) * DQuat::from_rotation_x(1.0);
            result.set_rotation(frame, knee, bent);
        }
        assert!(largest_step(&result) > 2.0 * limit * body.body_height);
        let changed = guard_pops(&mut result, &original, &body, limit, 5, &[], &[]);
        assert!(changed > 0 && changed < 40, "{changed} frames changed");
        assert!(largest_step(&result) <= limit * body.body_height * (1.0 + 1e-3) + 1e-9);
        // Far from the pops the motion is untouched.
        assert_eq!(result.frame_rotations(100), original.frame_rotations(100));
        assert_eq!(result.frame_rotations(800), original.frame_rotations(800));
    }

    #[test]
    fn a_tip_that_pops_while_every_joint_stays_is_faded_out() {
        let original = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&original, &BodyConfig::default()).unwrap();
        let skeleton = original.skeleton();
        // A leaf joint with an End Site: turning it moves no joint, only its tip.
        let leaf = (0..original.num_joints())
            .filter(|&j| skeleton.joint(j).end_site.is_some_and(|e| e.length() > 0.0))
            .max_by(|&a, &b| {
                let length = |j: usize| skeleton.joint(j).end_site.map_or(0.0, |e| e.length());
                length(a).total_cmp(&length(b))
            })
            .expect("the demo has End Sites");
        let joints_only =
            |m: &Motion| super::steps(&JointPositions::compute(m)).into_iter().fold(0.0, f64::max);
        // The limit: the original's largest step of any point near the pop (the demo's
        // largest step elsewhere is larger than its short End Sites can move).
        let near = 390..420;
        let original_steps = steps(&JointPositions::compute_with_end_sites(&original, &[leaf]));
        let limit = 1.1 * near.clone().map(|f| original_steps[f]).fold(0.0, f64::max);
        let mut result = original.clone();
        for frame in 400..410 {
            let turned = result.rotation(frame, leaf) * DQuat::from_rotation_y(2.5);
            let turned = turned * DQuat::from_rotation_x(2.5);
            result.set_rotation(frame, leaf, turned);
        }
        let largest_near = |m: &Motion| {
            let steps = steps(&JointPositions::compute_with_end_sites(m, &[leaf]));
            near.clone().map(|f| steps[f]).fold(0.0, f64::max)
        };
        assert_eq!(joints_only(&result), joints_only(&original), "no joint moved");
        assert!(largest_near(&result) > 1.5 * limit, "the tip pops");
        let bh = body.body_height;
        assert_eq!(guard_pops(&mut result.clone(), &original, &body, limit / bh, 5, &[], &[]), 0);
        let changed = guard_pops(&mut result, &original, &body, limit / bh, 5, &[leaf], &[]);
        assert!(changed > 0, "the guard sees the tip");
        assert!(largest_near(&result) <= limit * (1.0 + 1e-3) + 1e-9);
    }

    /// The original (before the edits) pops at one frame; the result has that pop spread over
    /// ten frames (as the evening does), each step smaller than the pop but above the limit:
    /// the guard leaves it, since fading it back would bring the pop back.
    #[test]
    fn a_pop_the_edits_spread_out_is_not_faded_back() {
        let smooth = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&smooth, &BodyConfig::default()).unwrap();
        let bh = body.body_height;
        let limit = largest_step(&smooth) / bh;
        // The root jumps 20 limits at frame 400 in the original; the result moves it there over
        // frames 395..405, 2 limits a frame.
        let jump = DVec3::new(20.0 * limit * bh, 0.0, 0.0);
        let shifted = |offset: &dyn Fn(usize) -> f64| {
            let mut m = smooth.clone();
            for frame in 0..m.num_frames() {
                m.set_root_position(frame, smooth.root_position(frame) + jump * offset(frame));
            }
            m
        };
        let original = shifted(&|f| if f >= 400 { 1.0 } else { 0.0 });
        let spread = shifted(&|f| ((f as f64 - 395.0) / 10.0).clamp(0.0, 1.0));
        assert!(largest_step(&spread) > limit * bh, "the spread steps above the limit");
        assert!(largest_step(&spread) < 0.5 * largest_step(&original));
        let mut result = spread.clone();
        assert_eq!(guard_pops(&mut result, &original, &body, limit, 5, &[], &[]), 0);
        assert_eq!(result, spread);
        // Frame times far outside a clip's (the reach of a frame: the whole clip, or none)
        // neither panic nor leave a pop.
        for frame_time in [1e-300, 5.0, f64::MIN_POSITIVE] {
            let at = |m: &Motion| m.with_frame_time(frame_time).unwrap();
            let mut popped = at(&original);
            guard_pops(&mut popped, &at(&smooth), &body, limit, 5, &[], &[]);
            assert!(largest_step(&popped) <= limit * bh * (1.0 + 1e-3) + 1e-9, "{frame_time}");
        }
    }

    #[test]
    fn a_joint_that_snaps_round_is_faded_out_however_still_its_points() {
        let original = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&original, &BodyConfig::default()).unwrap();
        let skeleton = original.skeleton();
        let thigh = skeleton.find("LeftUpLeg").unwrap();
        let bone = skeleton.joint(skeleton.find("LeftLeg").unwrap()).offset.normalize();
        let largest = measure::largest_turns(&original);
        // The thigh twisted about its bone by 1.5 rad over frames 400..410 (a flipped pin):
        // no joint moves, so only the turn shows (the points' limit is huge).
        let mut result = original.clone();
        for frame in 400..410 {
            let twist = DQuat::from_axis_angle(bone, 1.5);
            result.set_rotation(frame, thigh, result.rotation(frame, thigh) * twist);
        }
        let allowed = measure::turn_allowance(&result, &largest, measure::GUARD_TURN_MARGIN)[thigh];
        assert!(measure::turn(&result, 400, thigh) > allowed);
        assert_eq!(guard_pops(&mut result.clone(), &original, &body, 10.0, 5, &[], &[]), 0);
        let changed = guard_pops(&mut result, &original, &body, 10.0, 5, &[], &largest);
        assert!(changed > 0);
        let worst = (1..result.num_frames()).map(|f| measure::turn(&result, f, thigh));
        let worst = worst.fold(0.0, f64::max);
        assert!(worst <= allowed * (1.0 + 1e-3), "{worst} against {allowed}");
        assert_eq!(result.frame_rotations(100), original.frame_rotations(100));
    }

    #[test]
    fn a_motion_without_pops_is_left_alone() {
        let original = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&original, &BodyConfig::default()).unwrap();
        let mut result = original.clone();
        assert_eq!(guard_pops(&mut result, &original, &body, 1.0, 5, &[], &[]), 0);
        assert_eq!(result, original);
    }
}
