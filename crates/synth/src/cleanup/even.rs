//! Evening out pops left by synthesis: where a joint moves further between two frames than any
//! joint ever does in the source (two blended patches from far-apart source moments, say), the
//! frames around it are re-timed along their own pose path so that the move is spread over
//! more frames. No new pose is made up: the region plays the same poses, in the same order and
//! the same total time, at an even pace (arc-length re-parametrization, the largest joint move
//! per frame standing in for the arc length). The region grows until the pace is below the
//! limit, up to [`MAX_RADIUS_SECS`] on each side. The End Sites count as points too: a wrist
//! that turns at once moves the hand's tip most (*measured here*: sub-clips of Boxing_Toes and
//! A_test expanded 2x stepped a hand's End Site 1.03-1.09 times the source's largest step of
//! any point, their joints below it).
//!
//! After the pins, turns count too ([`crate::cleanup::measure::turn_allowance`]): a joint the
//! pins turn in one frame by more than [`crate::cleanup::measure::EVEN_TURN_MARGIN`] times its
//! largest turn in the source (and than before the pins) is spread the same way, where that
//! brings it under the allowance; else the guard fades the pin there. *Measured here* with the
//! pins unwatched for turns, content results of the shared clips turned a leg or foot up to 5.5
//! times its source's largest turn (cmu_salsa_10 2x; formats/A_test 0-11 s patch 2x a knee
//! 10.8 times); now at most 2.7 times, with the same foot-sliding misses in the quality bench.
//!
//! A clip above 40 fps is watched at 30 fps too ([`crate::cleanup::measure::COARSE_FPS`]):
//! where a joint moves further over the frames of one 30 fps frame than it ever does in the
//! source, the region is paced at that limit over those frames. A source with a one-frame
//! capture glitch allows every step as large as the glitch, and a seam's blend could then
//! travel for four 120 fps frames at that pace. *Measured here* (largest step at 30 fps over
//! the source's, before -> after): the short pieces of the quality bench, cmu/01_03 0-12 s
//! patch 1.38 -> 1.00, 12-24 s content 0.5x 1.71 -> 0.94, formats/Boxing_Toes 20-30 s content
//! 2x 1.26 -> 1.00; cmu/01_03 at 0.25x 2.2 -> 1.0; cmu_12_01_walk at 2x 1.14 -> 1.00, whose
//! replays, smoother at their seams, then match its distinctive windows more often (mean
//! appearances 1.15 -> 1.22 at 120 fps).

use mosum_features::BodyFrame;
use mosum_motion::Motion;
use mosum_motion::resample::sample;

use crate::cleanup::measure::{
    EVEN_TURN_MARGIN, JointPositions, end_site_joints, turn, turn_allowance,
};

/// Largest half-width of an evened region, seconds.
pub(super) const MAX_RADIUS_SECS: f64 = 0.4;
/// Target pace as a share of the limit, so that the re-timed region is safely under it.
const PACE_SHARE: f64 = 0.9;
/// Passes over the motion (a pass may leave a smaller pop next to a region it evened).
const PASSES: usize = 3;

/// The region `[start, end]` around the step into `frame` whose mean step is at most `pace`,
/// growing one frame each side at a time up to `max_radius`, never into frames marked in
/// `keep`; the widest one tried when none is slow enough.
fn region(
    steps: &[f64],
    frame: usize,
    pace: f64,
    max_radius: usize,
    keep: &[bool],
) -> (usize, usize) {
    let n = steps.len();
    let kept = |f: usize| keep.get(f).copied().unwrap_or(false);
    let (mut start, mut end) = (frame - 1, frame);
    for _ in 0..max_radius {
        let total: f64 = steps[start + 1..=end].iter().sum();
        if total <= pace * (end - start) as f64 {
            break;
        }
        let grow_left = start > 0 && !kept(start - 1);
        let grow_right = end + 1 < n && !kept(end + 1);
        if !grow_left && !grow_right {
            break;
        }
        if grow_left {
            start -= 1;
        }
        if grow_right {
            end += 1;
        }
    }
    (start, end)
}

/// Re-times frames `start..=end` of `motion` (from `snapshot`, its copy before this pass) to an
/// even pace along the cumulative `steps`.
fn retime_region(motion: &mut Motion, snapshot: &Motion, steps: &[f64], start: usize, end: usize) {
    let mut cumulative = Vec::with_capacity(end - start + 1);
    let mut total = 0.0;
    cumulative.push(0.0);
    for step in &steps[start + 1..=end] {
        total += step;
        cumulative.push(total);
    }
    if total <= 0.0 {
        return;
    }
    let mut rotations = vec![mosum_motion::DQuat::IDENTITY; motion.num_joints()];
    let mut translations = vec![mosum_motion::DVec3::ZERO; motion.translated_joints().len()];
    let span = (end - start) as f64;
    let mut segment = 0;
    for frame in start + 1..end {
        let wanted = total * (frame - start) as f64 / span;
        while segment + 1 < cumulative.len() - 1 && cumulative[segment + 1] < wanted {
            segment += 1;
        }
        let (lo, hi) = (cumulative[segment], cumulative[segment + 1]);
        let fraction = if hi > lo { ((wanted - lo) / (hi - lo)).clamp(0.0, 1.0) } else { 0.0 };
        sample(snapshot, (start + segment) as f64 + fraction, &mut rotations, &mut translations);
        for (joint, &rotation) in rotations.iter().enumerate() {
            motion.set_rotation(frame, joint, rotation);
        }
        for (slot, &joint) in snapshot.translated_joints().iter().enumerate() {
            motion.set_translation(frame, joint, translations[slot]);
        }
    }
}

/// Steps into each frame as shares of their limits, as (all, the points' alone): the points'
/// share is the larger of the joints' largest move over `joint_limit` and the End Sites'
/// largest move over `site_limit` (file units); all of them also has, with `turns` (per joint
/// allowances, radians, and the motion before the edits being evened), each joint's turn over
/// its allowance raised to its turn before the edits. Shapes (num_frames,), 0 for frame 0.
///
/// With `coarse` (k frames and a limit, file units), also each joint's move over the k frames
/// up to each frame over that limit, the largest per frame (0 for the first k frames).
fn relative_steps(
    motion: &Motion,
    sites: &[usize],
    joint_limit: f64,
    site_limit: f64,
    turns: Option<(&[f64], &Motion)>,
    coarse: Option<(usize, f64)>,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let joints = motion.num_joints();
    let points = JointPositions::compute_with_end_sites(motion, sites);
    let mut coarse_steps = vec![0.0; points.num_frames()];
    if let Some((k, limit)) = coarse {
        for (frame, share) in coarse_steps.iter_mut().enumerate().skip(k) {
            let moves = points.frame(frame - k).iter().zip(points.frame(frame)).take(joints);
            *share = moves.map(|(a, b)| (*b - *a).length() / limit).fold(0.0, f64::max);
        }
    }
    let mut out = vec![0.0; points.num_frames()];
    let mut moves = vec![0.0; points.num_frames()];
    for (frame, (step, point_step)) in out.iter_mut().zip(&mut moves).enumerate().skip(1) {
        let moves = points.frame(frame - 1).iter().zip(points.frame(frame));
        let moved = moves
            .enumerate()
            .map(|(point, (a, b))| {
                (*b - *a).length() / if point < joints { joint_limit } else { site_limit }
            })
            .fold(0.0, f64::max);
        let turned = turns.map_or(0.0, |(allowance, before)| {
            let share = |(joint, &allowed): (usize, &f64)| {
                turn(motion, frame, joint) / allowed.max(turn(before, frame, joint))
            };
            allowance.iter().enumerate().map(share).fold(0.0, f64::max)
        });
        *point_step = moved;
        *step = moved.max(turned);
    }
    (out, moves, coarse_steps)
}

/// What [`even_out_jumps`] holds a motion to.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limits<'a> {
    /// Largest move of a joint in one frame, body heights.
    pub(crate) joint: f64,
    /// Largest move of an End Site in one frame, body heights.
    pub(crate) site: f64,
    /// The source's largest turns (one per joint, radians per frame) and the motion before the
    /// edits being evened: a joint may turn up to its [`turn_allowance`] or as far as before
    /// the edits; `None`: turns are not watched.
    pub(crate) turns: Option<(&'a [f64], &'a Motion)>,
    /// k frames and the largest move of a joint over them, body heights; `None`: no coarse
    /// watch.
    pub(crate) coarse: Option<(usize, f64)>,
}

impl Limits<'_> {
    /// Joint and End Site moves alone, both at most `limit` body heights.
    #[cfg(test)]
    fn moves(limit: f64) -> Limits<'static> {
        Limits { joint: limit, site: limit, turns: None, coarse: None }
    }
}

/// Evens out every frame step of `motion` where a joint moves further than `limits.joint` or an
/// End Site further than `limits.site` (see the module docs), or, with `limits.turns`, where a
/// joint turns further than both its [`turn_allowance`] and before the edits, or, with
/// `limits.coarse` (k frames and a limit), where a joint moves further than that limit over k
/// frames (the region then paces k frames at the limit), leaving frames marked in `keep` (one
/// per frame, or empty) alone. Returns the number of frames re-timed.
pub(crate) fn even_out_jumps(
    motion: &mut Motion,
    body: &BodyFrame,
    limits: &Limits<'_>,
    keep: &[bool],
) -> usize {
    let Limits { joint: joint_limit, site: site_limit, turns, coarse } = *limits;
    let n = motion.num_frames();
    let (joint_limit, site_limit) = (joint_limit * body.body_height, site_limit * body.body_height);
    let valid = |limit: f64| limit.is_finite() && limit > 0.0;
    if n < 3 || !valid(joint_limit) || !valid(site_limit) {
        return 0;
    }
    let coarse = coarse
        .map(|(k, limit)| (k, limit * body.body_height))
        .filter(|&(k, limit)| k >= 2 && k < n && valid(limit));
    // The pace (in shares of the joints' limit) of k frames that move the coarse limit.
    let coarse_pace = coarse.map(|(k, limit)| limit / (k as f64 * joint_limit));
    // Steps are shares of their limits from here on.
    let limit = 1.0;
    let max_radius = ((MAX_RADIUS_SECS / motion.frame_time_secs()).round() as usize).max(2);
    let mut changed = vec![false; n];
    let sites = end_site_joints(motion);
    let allowance =
        turns.map(|(largest, before)| (turn_allowance(motion, largest, EVEN_TURN_MARGIN), before));
    let turns = allowance
        .as_ref()
        .filter(|(allowed, before)| !allowed.is_empty() && before.num_frames() == n)
        .map(|(allowed, before)| (allowed.as_slice(), *before));
    for _ in 0..PASSES {
        // With the points' steps alone, where turns are watched too: a region evened for a turn
        // that stays too fast would only spread that turn onto the points' steps (*measured
        // here*: a demo expansion turned round in place then had 172 frames faded back by the
        // guard, sliding 1.08x its source instead of 0.18x).
        let (steps, moves, coarse_steps) =
            relative_steps(motion, &sites, joint_limit, site_limit, turns, coarse);
        let moves = turns.map(|_| moves);
        let snapshot = motion.clone();
        let mut any = false;
        let mut next_free = 1;
        for frame in 1..n {
            let too_far = coarse_steps[frame] > limit;
            if frame < next_free || (steps[frame] <= limit && !too_far) {
                continue;
            }
            // A coarse step ends at `frame`: its fastest frame step is the one to grow from.
            let frame = match coarse.filter(|_| steps[frame] <= limit) {
                Some((k, _)) => (frame + 1 - k..=frame)
                    .max_by(|&a, &b| steps[a].total_cmp(&steps[b]))
                    .unwrap_or(frame)
                    .max(next_free),
                None => frame,
            };
            let kept = |f: usize| keep.get(f).copied().unwrap_or(false);
            if kept(frame) && kept(frame - 1) {
                continue;
            }
            let pace = match coarse_pace.filter(|_| too_far) {
                Some(coarse) => coarse.min(1.0),
                None => 1.0,
            };
            let (start, end) = region(&steps, frame, PACE_SHARE * pace, max_radius, keep);
            if end <= start + 1 {
                continue;
            }
            let turn_only = !too_far && moves.as_ref().is_some_and(|moves| moves[frame] <= limit);
            let mean = steps[start + 1..=end].iter().sum::<f64>() / (end - start) as f64;
            if turn_only && mean > PACE_SHARE * limit {
                continue;
            }
            retime_region(motion, &snapshot, &steps, start, end);
            changed[start + 1..end].iter_mut().for_each(|c| *c = true);
            any = true;
            next_free = end + 1;
        }
        if !any {
            break;
        }
    }
    changed.iter().filter(|&&c| c).count()
}

#[cfg(test)]
mod tests {
    use mosum_features::BodyConfig;
    use mosum_motion::demo::{DemoConfig, demo};

    use super::*;
    use crate::cleanup::measure::{largest_jump, largest_jump_over, largest_turns};

    #[test]
    fn a_pop_is_spread_over_its_neighbours_without_new_poses() {
        let source = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&source, &BodyConfig::default()).unwrap();
        let limit = largest_jump(&JointPositions::compute(&source), &body);
        // Splice: frames 0..100, then 600..700 (a different pose): a pop at frame 100.
        let frames: Vec<usize> = (0..100).chain(600..700).collect();
        let mut popped = source.select_frames(&frames);
        let before = largest_jump(&JointPositions::compute(&popped), &body);
        assert!(before > 1.5 * limit, "the splice should pop: {before} vs {limit}");
        let untouched = popped.clone();
        let changed = even_out_jumps(&mut popped, &body, &Limits::moves(limit), &[]);
        let after = largest_jump(&JointPositions::compute(&popped), &body);
        assert!(changed > 0);
        assert!(after <= limit * 1.05, "after {after}, limit {limit}, before {before}");
        // Far from the pop nothing moved.
        for frame in (0..60).chain(140..200) {
            assert_eq!(popped.frame_rotations(frame), untouched.frame_rotations(frame));
        }
    }

    #[test]
    fn a_turn_the_edits_made_too_fast_is_spread_and_one_the_source_had_is_not() {
        let source = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&source, &BodyConfig::default()).unwrap();
        let (limit, largest) = (1e6, largest_turns(&source));
        let thigh = source.skeleton().find("LeftUpLeg").unwrap();
        let bone = source.skeleton().joint(source.skeleton().find("LeftLeg").unwrap()).offset;
        // The thigh twisted about its bone, at once, by four times what the evening allows it
        // from frame 100 on, as a flipped pin did: no joint moves (the limit on the points is
        // off), only the turn shows.
        let before = source.select_frames(&(0..200).collect::<Vec<_>>());
        let allowed = turn_allowance(&before, &largest, EVEN_TURN_MARGIN)[thigh];
        let mut edited = before.clone();
        let twist = mosum_motion::DQuat::from_axis_angle(bone.normalize(), 4.0 * allowed);
        for frame in 100..200 {
            edited.set_rotation(frame, thigh, edited.rotation(frame, thigh) * twist);
        }
        assert!(turn(&edited, 100, thigh) > 2.0 * allowed);
        let worst = |m: &Motion| (1..m.num_frames()).map(|f| turn(m, f, thigh)).fold(0.0, f64::max);
        fn watched<'a>(largest: &'a [f64], before: &'a Motion, limit: f64) -> Limits<'a> {
            Limits { turns: Some((largest, before)), ..Limits::moves(limit) }
        }
        let mut evened = edited.clone();
        let changed = even_out_jumps(&mut evened, &body, &watched(&largest, &before, limit), &[]);
        assert!(changed > 0);
        assert!(worst(&evened) <= allowed * 1.05, "{} against {allowed}", worst(&evened));
        // Where the motion before the edits turned as far, nothing is evened.
        let mut same = edited.clone();
        assert_eq!(even_out_jumps(&mut same, &body, &watched(&largest, &edited, limit), &[]), 0);
        assert_eq!(same, edited);
    }

    #[test]
    fn a_move_too_far_over_a_frame_at_30_fps_is_spread_though_each_own_step_is_within() {
        // The demo at 120 fps, spliced: every 120 fps step within a limit set at the splice's
        // own largest step, but the splice moves further over 4 frames (one frame at 30 fps)
        // than the source ever does.
        let demo = demo(&DemoConfig::default()).motion;
        let source = mosum_motion::resample::resample_to_frame_time(&demo, 1.0 / 120.0).unwrap();
        let body = BodyFrame::detect(&source, &BodyConfig::default()).unwrap();
        let positions = |m: &Motion| JointPositions::compute(m);
        let k = crate::cleanup::measure::coarse_frames(source.frame_time_secs()).unwrap();
        assert_eq!(k, 4);
        let coarse = largest_jump_over(&positions(&source), &body, k);
        let frames: Vec<usize> = (0..400).chain(2400..2800).collect();
        let spliced = source.select_frames(&frames);
        let own = largest_jump(&positions(&spliced), &body);
        let before = largest_jump_over(&positions(&spliced), &body, k);
        assert!(before > 1.5 * coarse, "the splice should pop at 30 fps: {before} vs {coarse}");
        // Without the coarse limit nothing is too far.
        let mut alone = spliced.clone();
        let alone_limits = Limits { joint: own, site: own * 10.0, turns: None, coarse: None };
        assert_eq!(even_out_jumps(&mut alone, &body, &alone_limits, &[]), 0);
        let mut evened = spliced.clone();
        let changed = even_out_jumps(
            &mut evened,
            &body,
            &Limits { coarse: Some((k, coarse)), ..alone_limits },
            &[],
        );
        assert!(changed > 0);
        let after = largest_jump_over(&positions(&evened), &body, k);
        assert!(after <= coarse * 1.05, "after {after}, limit {coarse}, before {before}");
        assert!(largest_jump(&positions(&evened), &body) <= own * 1.0001);
    }

    #[test]
    fn kept_frames_stay_as_they_are() {
        let source = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&source, &BodyConfig::default()).unwrap();
        let limit = largest_jump(&JointPositions::compute(&source), &body);
        let frames: Vec<usize> = (0..100).chain(600..700).collect();
        let mut popped = source.select_frames(&frames);
        let untouched = popped.clone();
        let mut keep = vec![false; 200];
        keep[100..].fill(true);
        even_out_jumps(&mut popped, &body, &Limits::moves(limit), &keep);
        for frame in 100..200 {
            assert_eq!(popped.frame_rotations(frame), untouched.frame_rotations(frame));
        }
    }

    #[test]
    fn a_tip_that_pops_while_every_joint_stays_is_spread_too() {
        let source = demo(&DemoConfig::default()).motion;
        let body = BodyFrame::detect(&source, &BodyConfig::default()).unwrap();
        let sites = end_site_joints(&source);
        let points = |m: &Motion| JointPositions::compute_with_end_sites(m, &sites);
        let limit = largest_jump(&points(&source), &body);
        let joint_limit = largest_jump(&JointPositions::compute(&source), &body);
        // A hand turned half a turn at once from frame 100 on: only its End Site moves.
        let hand = (0..source.num_joints())
            .find(|&j| source.skeleton().joint(j).name == "RightHand")
            .unwrap();
        assert!(sites.contains(&hand));
        let mut popped = source.select_frames(&(0..200).collect::<Vec<_>>());
        let turn = mosum_motion::DQuat::from_rotation_z(std::f64::consts::PI * 0.9);
        for frame in 100..200 {
            popped.set_rotation(frame, hand, popped.rotation(frame, hand) * turn);
        }
        let joints = largest_jump(&JointPositions::compute(&popped), &body);
        let before = largest_jump(&points(&popped), &body);
        assert!(joints <= joint_limit && before > 1.5 * limit, "{joints} {before} {limit}");
        let limits = Limits { joint: joint_limit, site: limit, turns: None, coarse: None };
        assert!(even_out_jumps(&mut popped, &body, &limits, &[]) > 0);
        let after = largest_jump(&points(&popped), &body);
        assert!(after <= limit * 1.05, "after {after}, limit {limit}, before {before}");
    }
}
