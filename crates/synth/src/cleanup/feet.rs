//! Foot pinning and the floor: each contact run pinned to its mean position with analytic
//! two-bone IK, eased in and out, and no foot joint left below its floor in the source.
//!
//! The idea follows Kovar, Schreiner and Gleicher, "Footskate Cleanup for Motion Capture
//! Editing", SCA 2002 (one fixed position per constraint, an analytic leg solve, the adjustment
//! blended in and out around the constraint), without their root and bone-length adjustments.
//!
//! # Legs
//! The foot joints are grouped: a foot joint that descends from another foot joint is that
//! one's *toe*; every other foot joint is an *ankle* with the IK chain grandparent -> parent ->
//! ankle (`UpLeg -> Leg -> Foot`). An ankle is skipped (with its toe) when it has no
//! grandparent, when its chain's upper joint is the skeleton root (moving it would move the
//! whole body), or when that upper joint is an ancestor of another ankle (the solve would move
//! that leg too). A second toe of one ankle is not pinned. Skipped feet still count for the
//! floor, which the root then keeps.
//!
//! # Targets and ease
//! Per foot joint and contact run, the target is the joint's mean world position over the run
//! (over a sliding window of 4 s for a run of at least that many synthesized frames whose one
//! place lies out of the leg's reach, see [`super::CleanupConfig::long_stance_secs`]), its
//! height raised to the joint's floor; inside the run the joint is put exactly there (when
//! reachable). In the `E` frames before (after) a run, the correction that the run's first
//! (last) frame needed is added with the weight `2x^3 - 3x^2 + 1`, `x = k / (E + 1)` at `k`
//! frames from the run, so the swing keeps its shape and nothing changes where the correction
//! is zero; where the eases of two runs overlap, their weighted corrections are averaged when
//! the weights add up to more than 1, so the goal stays continuous.
//!
//! # Ankle and toe
//! With the toe's goal `G` (its pinned or eased position) the ankle goes where the toe reaches
//! `G` with the foot's world orientation kept (`G - (toe - ankle)`); as the ankle's own ease
//! weight rises it turns about `G` (at the foot's length) towards the ankle's goal. Inside a
//! toe run the toe thus stands exactly at its target (and the ankle, inside its own run too,
//! stands still at the foot's length from it, towards its target); inside an ankle run without
//! the toe's, the ankle stands at its target. Where the body turns so far over the foot that
//! the foot would point more than [`MAX_FOOT_TWIST`] away from the direction the body gives
//! it, the ankle pivots about the toe's goal until it is within that. The foot then turns by
//! the smallest rotation that points the toe at `G`. So a foot flat on the floor keeps its
//! orientation and both joints stand still, a heel that lifts pivots about the planted toe, a
//! body that turns over its planted foot turns the foot about its toe, and outside contacts
//! nothing changes. The foot's world rotation is passed to the IK
//! ([`EndOrientation::World`]), so the toe does not turn with the shin.
//!
//! # Knees
//! A leg whose knee turns about one axis in its thigh's frame ([`Hinge`], read off the clip)
//! bends about that hinge where it is much straighter than the pin leaves it
//! ([`BendHint::Hinge`]), and keeps its own bend side and plane where it is about as bent;
//! other legs keep their own side, or the one they last had while straight.
//!
//! # Reach
//! A pin out of its leg's reach would leave the knee locked straight, and the knee's bend
//! changes ever faster as a leg nears straight, so it snapped bent again in a frame or two
//! when the pin came back within reach. Near such frames (the share fading in and out over
//! [`SOFT_REACH_RAMP_SECS`]) the reach past the leg's own extension, or past
//! [`SOFT_REACH_ZONE`] of its length short of straight, eases towards straight without
//! reaching it ([`soft_reach`]); elsewhere the pins hold exactly. The goals of every frame are
//! found first, from the pose before the pins, then the legs are solved.

use mosum_features::{BodyFrame, Contacts, FootJoints};
use mosum_motion::ik::{BendHint, apply_two_bone_ik_with_pose, soft_target};
use mosum_motion::{DQuat, DVec3, EndOrientation, Motion, Pose, Skeleton, TwoBoneChain, pose_into};

use super::measure::JointPositions;
use crate::runs::{distance_to_marked, runs_where};

/// One leg to pin: an ankle with its chain, and maybe a toe.
#[derive(Clone, Debug)]
pub(crate) struct Leg {
    pub(super) chain: TwoBoneChain,
    /// Index of the ankle in [`FootJoints::joints`].
    pub(super) ankle: usize,
    /// Index of the toe in [`FootJoints::joints`].
    pub(super) toe: Option<usize>,
}

/// The legs that can be pinned, and how many foot joints cannot.
pub(crate) fn legs(skeleton: &Skeleton, feet: &FootJoints) -> (Vec<Leg>, usize) {
    let joints: Vec<usize> = feet.indices();
    let is_ancestor = |ancestor: usize, mut joint: usize| {
        while let Some(parent) = skeleton.parent(joint) {
            if parent == ancestor {
                return true;
            }
            joint = parent;
        }
        false
    };
    // A foot joint with a foot ancestor is a toe of the shallowest such ancestor (an ankle).
    let mut ankles = Vec::new();
    let mut toes: Vec<(usize, usize)> = Vec::new();
    for (index, &joint) in joints.iter().enumerate() {
        let owner = joints
            .iter()
            .enumerate()
            .filter(|&(_, &other)| is_ancestor(other, joint))
            .min_by_key(|&(_, &other)| skeleton.depth(other));
        match owner {
            Some((owner, _)) => toes.push((owner, index)),
            None => ankles.push(index),
        }
    }
    let mut legs = Vec::new();
    for &ankle in &ankles {
        let joint = joints[ankle];
        let Some(mid) = skeleton.parent(joint) else { continue };
        let Some(upper) = skeleton.parent(mid) else { continue };
        let moves_other =
            ankles.iter().any(|&other| other != ankle && is_ancestor(upper, joints[other]));
        if upper == 0 || moves_other {
            continue;
        }
        let Ok(chain) = TwoBoneChain::new(skeleton, upper, mid, joint) else { continue };
        let toe = toes
            .iter()
            .filter(|&&(owner, _)| owner == ankle)
            .min_by_key(|&&(_, toe)| skeleton.depth(joints[toe]))
            .map(|&(_, toe)| toe);
        legs.push(Leg { chain, ankle, toe });
    }
    let pinned = legs.len() + legs.iter().filter(|leg| leg.toe.is_some()).count();
    (legs, joints.len() - pinned)
}

/// Share of the source's largest frame step that easing into or out of a pin may add in one
/// frame (longer eases for larger corrections, so that the pop guard need not undo them).
const PIN_STEP_SHARE: f64 = 0.5;

/// A long contact run's pin targets at its frames `start..end` (see
/// [`super::CleanupConfig::long_stance_secs`]): the mean of `joint`'s positions over the frames
/// within `half` of each (those of the run), its height raised to `floor`. The mean moves as the
/// window slides, so the foot creeps where the body drifts over it (and rises where its heel
/// does over seconds) instead of standing out of the leg's reach.
fn moving_mean(
    positions: &JointPositions,
    joint: usize,
    (start, end): (usize, usize),
    half: usize,
    body: &BodyFrame,
    floor: f64,
) -> Vec<DVec3> {
    let up = body.up.unit();
    let mut prefix = Vec::with_capacity(end - start + 1);
    prefix.push(DVec3::ZERO);
    for frame in start..end {
        prefix.push(prefix[frame - start] + positions.at(frame, joint));
    }
    (start..end)
        .map(|frame| {
            let (a, b) = (frame.saturating_sub(half).max(start), (frame + half + 1).min(end));
            let mean = (prefix[b - start] - prefix[a - start]) / (b - a) as f64;
            mean + up * (floor - body.height(mean)).max(0.0)
        })
        .collect()
}

/// What the pins may add to a foot in one frame, from the source: its largest frame step and
/// its joints' largest turns.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepLimits<'a> {
    /// The source's largest frame step of any joint, file units.
    pub(crate) step: f64,
    /// Per joint, the source's largest change of local rotation in one frame, radians (empty:
    /// no turn is watched).
    pub(crate) turns: &'a [f64],
    /// For a clip above 40 fps, per joint, the source's largest turn over the frames of one
    /// frame at 30 fps, and how many frames that is
    /// ([`super::SourceStats::largest_coarse_turns`]).
    pub(crate) coarse_turns: Option<(&'a [f64], usize)>,
    /// The least turn per frame a joint is allowed, radians
    /// ([`super::measure::turn_floor`]).
    pub(crate) turn_floor: f64,
}

impl StepLimits<'_> {
    /// How far the ankle `joint` may turn in one frame over several, radians: its source's
    /// largest one-frame turn, or, above 40 fps, its largest turn over a 30 fps frame shared
    /// out over that frame's frames where that is less (a capture's jitter inflates the
    /// one-frame turns, and a foot turned at that pace for several frames swivelled faster than
    /// the source ever does); infinite when not watched.
    fn turn(&self, joint: usize) -> f64 {
        let Some(&one) = self.turns.get(joint) else { return f64::INFINITY };
        let steady = self
            .coarse_turns
            .and_then(|(turns, frames)| Some(turns.get(joint)? / frames as f64))
            .unwrap_or(f64::INFINITY);
        one.min(steady).max(self.turn_floor)
    }
}

/// The other joint of a foot (the toe of an ankle, the ankle of a toe), whose move between two
/// kept frames of a run the foot's own move keeps pace with, and the foot's turn budget.
#[derive(Clone, Copy, Debug)]
struct Partner<'a> {
    /// The other joint's pinned positions ([`Pins::inside`] of its first pass): where it
    /// stands at its kept frames.
    inside: &'a [Option<DVec3>],
    /// How far the foot may turn in one frame (the ankle's [`StepLimits::turn`]), radians.
    turn: f64,
}

/// Per frame, the eased pin of one foot joint.
#[derive(Clone, Debug)]
struct Pins {
    /// (num_frames,): weight in [0, 1]; 1 inside a run.
    weight: Vec<f64>,
    /// (num_frames,): the run's target inside a run (world, file units).
    inside: Vec<Option<DVec3>>,
    /// (num_frames,): outside runs, the eased correction added to the joint's position.
    offset: Vec<DVec3>,
}

impl Pins {
    /// Where the joint should be at `frame`, given where it is.
    fn goal(&self, frame: usize, current: DVec3) -> DVec3 {
        self.inside[frame].unwrap_or(current + self.offset[frame])
    }
}

/// The cubic ease `2x^3 - 3x^2 + 1` (1 at 0, 0 at 1).
fn ease(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    2.0 * x * x * x - 3.0 * x * x + 1.0
}

/// Contact runs `[start, end)` of foot `foot`.
fn runs(contacts: &Contacts, foot: usize) -> Vec<(usize, usize)> {
    runs_where(contacts.num_frames(), |f| contacts.get(f, foot))
        .into_iter()
        .map(|r| (r.start, r.end))
        .collect()
}

/// Eased pins of foot joint `joint`, and how many runs they change. A run wholly inside frames
/// marked in `keep` (copies of the source) is left alone unless its foot slides faster than
/// `slide_cap` (file units per frame), then slowed to it; a run that overlaps kept frames leaves
/// those where they are and pins its other frames to where the foot is at the kept frame of
/// the run before them, or after them where none is before; between two, the foot moves from
/// the one place to the other about the middle, no faster than the source's largest frame step
/// (`limits.step`) where 2 to `ease_frames + 1` frames allow, and, with a `partner`, as slowly
/// as the larger move of the two joints needs and the foot's turn between the two places
/// allows (so both joints move together and the foot turns no faster than the source's
/// largest turn of its ankle). A run of `long_run` frames or more without kept frames follows
/// its foot's moving mean over a window that long ([`moving_mean`]; 0: none does); any other
/// run is pinned to its mean position. The ease into and
/// out of a run lasts `ease_frames`, longer for a correction that would otherwise step further
/// than [`PIN_STEP_SHARE`] of `limits.step` in one frame.
#[allow(clippy::too_many_arguments)]
fn pins(
    positions: &JointPositions,
    joint: usize,
    partner: Option<Partner<'_>>,
    runs: &[(usize, usize)],
    body: &BodyFrame,
    floor: f64,
    ease_frames: usize,
    keep: &[bool],
    slide_cap: Option<f64>,
    limits: &StepLimits<'_>,
    long_run: usize,
) -> (Pins, usize) {
    let largest_step = limits.step;
    let step_budget = PIN_STEP_SHARE * largest_step;
    let n = positions.num_frames();
    let mut weight = vec![0.0; n];
    let mut offset = vec![DVec3::ZERO; n];
    let mut inside: Vec<Option<DVec3>> = vec![None; n];
    let mut pinned = 0;
    let up = body.up.unit();
    for &(start, end) in runs {
        let mean = (start..end).map(|frame| positions.at(frame, joint)).sum::<DVec3>()
            / (end - start) as f64;
        let lift = (floor - body.height(mean)).max(0.0);
        let target = mean + up * lift;
        let is_kept = |f: usize| keep.get(f).copied().unwrap_or(false);
        let all_kept = (start..end).all(is_kept);
        // Kept frames (copies of the source) keep their foot path, unless it slides faster than
        // the source does on average (`slide_cap`); then its horizontal wander about its mean
        // is scaled down to that pace (the least change that meets it).
        let kept: Vec<usize> = (start..end).filter(|&f| is_kept(f)).collect();
        let capped = slide_cap
            .and_then(|cap| capped_stretches(positions, joint, &kept, body, cap, ease_frames));
        if all_kept {
            let Some(capped) = &capped else { continue };
            for (&frame, &p) in kept.iter().zip(capped) {
                inside[frame] = Some(p);
            }
        } else if kept.is_empty() && long_run > 0 && end - start >= long_run {
            let targets = moving_mean(positions, joint, (start, end), long_run / 2, body, floor);
            for (slot, target) in inside[start..end].iter_mut().zip(targets) {
                *slot = Some(target);
            }
        } else {
            inside[start..end].fill(Some(target));
        }
        pinned += 1;
        if !kept.is_empty() && !all_kept {
            // Kept frames stay (capped), the others are pinned to the foot at the kept frames of
            // the run around them: the last one before, the first one after, or between both.
            let at = |frame: usize| -> DVec3 {
                match &capped {
                    Some(c) => c[kept.binary_search(&frame).unwrap_or(0)],
                    None => positions.at(frame, joint),
                }
            };
            let mut previous = vec![None; end - start];
            let mut last = None;
            for frame in start..end {
                if is_kept(frame) {
                    last = Some(frame);
                }
                previous[frame - start] = last;
            }
            let mut next = None;
            for frame in (start..end).rev() {
                if is_kept(frame) {
                    next = Some(frame);
                }
                inside[frame] = Some(match (previous[frame - start], next) {
                    // Between two kept frames (copies from either side of a seam, whose feet
                    // may stand apart: cmu/002_05 at 0.5x, 0.13 body heights) the foot moves
                    // from the one to the other with the cubic ease about the gap's middle, in
                    // as few frames as keep its steps within the source's largest. Pinned to
                    // the nearer one, the leg snapped there (002_05: a foot turned 0.55 rad in
                    // one frame, 12 times its largest turn in the source); eased over the whole
                    // gap, the foot glided (formats/A_test's first 11 s at 0.5x: foot sliding
                    // 1.48 times the source's, from 1.09).
                    (Some(p), Some(n)) if n > p => {
                        let (from, to) = (at(p), at(n));
                        let other =
                            partner.and_then(|o| Some((o.inside[p]?, o.inside[n]?, o.turn)));
                        let width = gap_width(largest_step, (from, to), other)
                            .clamp(2.0, (ease_frames + 1).max(2) as f64)
                            .max(foot_turn_width((from, to), other))
                            .min((n - p) as f64);
                        let x = (frame as f64 - (p + n) as f64 / 2.0) / width + 0.5;
                        to + (from - to) * ease(x)
                    }
                    (Some(p), _) => at(p),
                    (None, Some(n)) => at(n),
                    (None, None) => positions.at(frame, joint),
                });
            }
        }
        // The correction at the run's first and last frame, faded out over the swing.
        let before = inside[start].unwrap_or(target) - positions.at(start, joint);
        let after = inside[end - 1].unwrap_or(target) - positions.at(end - 1, joint);
        // A large correction eases over more frames, so that the step it adds stays within
        // `step_budget` (the cubic ease's steepest step is 1.5 / (frames + 1) of it), up to four
        // times the configured ease.
        let longer = |correction: DVec3| -> usize {
            if step_budget <= 0.0 || ease_frames == 0 {
                return ease_frames;
            }
            let needed = (1.5 * correction.length() / step_budget).ceil() as usize;
            needed.saturating_sub(1).clamp(ease_frames, 4 * ease_frames)
        };
        let (ease_in, ease_out) = (longer(before), longer(after));
        for frame in start.saturating_sub(ease_in)..start {
            let w = ease((start - frame) as f64 / (ease_in + 1) as f64);
            weight[frame] += w;
            offset[frame] += w * before;
        }
        for frame in end..(end + ease_out).min(n) {
            let w = ease((frame + 1 - end) as f64 / (ease_out + 1) as f64);
            weight[frame] += w;
            offset[frame] += w * after;
        }
    }
    for frame in 0..n {
        if inside[frame].is_some() {
            weight[frame] = 1.0;
        } else if weight[frame] > 1.0 {
            offset[frame] /= weight[frame];
            weight[frame] = 1.0;
        }
    }
    (Pins { weight, inside, offset }, pinned)
}

/// Frames the move of a foot joint from `from` (at one kept frame) to `to` (at the next) needs so
/// that the cubic ease (steepest step 1.5 / width of the move) steps no further than the
/// source's largest frame step `largest_step`; with the `other` joint of the foot (where it
/// stands at the two kept frames, and the foot's turn budget), the larger of the two joints'
/// moves counts, so both take the same frames. Infinite without a step.
fn gap_width(
    largest_step: f64,
    (from, to): (DVec3, DVec3),
    other: Option<(DVec3, DVec3, f64)>,
) -> f64 {
    let other = other.map_or(0.0, |(a, b, _)| (b - a).length());
    if largest_step > 0.0 {
        (1.5 * (to - from).length().max(other) / largest_step).ceil()
    } else {
        f64::INFINITY
    }
}

/// Frames the foot needs to turn from its direction at one kept frame (from the joint at
/// `from` to the `other` joint there) to the one at the next with the cubic ease no faster
/// than the turn budget; 0 without the other joint.
fn foot_turn_width((from, to): (DVec3, DVec3), other: Option<(DVec3, DVec3, f64)>) -> f64 {
    let Some((other_from, other_to, turn)) = other else { return 0.0 };
    let angle = (other_from - from).angle_between(other_to - to);
    if angle.is_finite() && turn > 0.0 { (1.5 * angle / turn).ceil() } else { 0.0 }
}

/// [`capped_wander`] on each stretch of `frames` (the kept frames of one contact run, sorted)
/// on its own, a stretch ending where more than `max_gap` frames are not kept: stretches that
/// far apart are separate copies of the source, and shrinking them all toward one mean moved a
/// still foot by 7% of the body height (cmu/002_05, whose feet count as in contact throughout);
/// `None` when no stretch changes.
fn capped_stretches(
    positions: &JointPositions,
    joint: usize,
    frames: &[usize],
    body: &BodyFrame,
    cap: f64,
    max_gap: usize,
) -> Option<Vec<DVec3>> {
    let mut out = Vec::with_capacity(frames.len());
    let mut changed = false;
    let mut start = 0;
    while start < frames.len() {
        let mut end = start + 1;
        while end < frames.len() && frames[end] <= frames[end - 1] + 1 + max_gap {
            end += 1;
        }
        let stretch = &frames[start..end];
        match capped_wander(positions, joint, stretch, body, cap) {
            Some(capped) => {
                out.extend(capped);
                changed = true;
            }
            None => out.extend(stretch.iter().map(|&f| positions.at(f, joint))),
        }
        start = end;
    }
    changed.then_some(out)
}

/// The positions of foot joint `joint` at `frames` (consecutive frames of one contact run) with
/// their horizontal wander about their mean scaled down so that the foot's mean horizontal step
/// is `cap` (file units per frame); `None` when it is already at most `cap`.
fn capped_wander(
    positions: &JointPositions,
    joint: usize,
    frames: &[usize],
    body: &BodyFrame,
    cap: f64,
) -> Option<Vec<DVec3>> {
    if frames.len() < 2 {
        return None;
    }
    let (mut path, mut steps) = (0.0, 0usize);
    for pair in frames.windows(2).filter(|w| w[1] == w[0] + 1) {
        let a = body.plane(positions.at(pair[0], joint));
        let b = body.plane(positions.at(pair[1], joint));
        path += (b[0] - a[0]).hypot(b[1] - a[1]);
        steps += 1;
    }
    let pace = path / steps.max(1) as f64;
    if pace <= cap || pace <= 0.0 {
        return None;
    }
    let shrink = 1.0 - cap / pace;
    let up = body.up.unit();
    let mean = frames.iter().map(|&f| positions.at(f, joint)).sum::<DVec3>() / frames.len() as f64;
    Some(
        frames
            .iter()
            .map(|&f| {
                let p = positions.at(f, joint);
                let d = mean - p;
                p + (d - up * d.dot(up)) * shrink
            })
            .collect(),
    )
}

/// What [`pin`] did.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PinOutcome {
    /// Contact runs pinned (of ankles and toes of pinnable legs).
    pub(crate) runs: usize,
    /// (leg, frame) pairs whose foot missed its pin: out of reach, or eased short of it.
    pub(crate) unreached: usize,
}

/// Pins every contact run of the pinnable legs, except runs that lie wholly inside frames
/// marked in `keep` (one entry per frame, or empty); `limits` (the source's largest frame step
/// and turns) bound the steps and turns that the pins add.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pin(
    motion: &mut Motion,
    legs: &[Leg],
    feet: &FootJoints,
    contacts: &Contacts,
    body: &BodyFrame,
    floors: &[f64],
    ease_frames: usize,
    keep: &[bool],
    slide_cap: Option<f64>,
    limits: &StepLimits<'_>,
    long_run: usize,
) -> PinOutcome {
    let positions = JointPositions::compute(motion);
    let mut outcome = PinOutcome::default();
    // A leg's pins: a foot with a toe has each joint's pins again with the other's (where both
    // stand at their kept frames), so that they move together between kept stretches.
    let leg_pins_of = |leg: &Leg, long_run: usize| -> (LegPins, usize) {
        let turn = limits.turn(feet.joints[leg.ankle].joint);
        let make = |foot: usize, partner: Option<Partner<'_>>| {
            pins(
                &positions,
                feet.joints[foot].joint,
                partner,
                &runs(contacts, foot),
                body,
                floors[foot],
                ease_frames,
                keep,
                slide_cap,
                limits,
                long_run,
            )
        };
        let (mut ankle, mut pinned) = make(leg.ankle, None);
        let toe = leg.toe.map(|t| {
            let (first, toe_runs) = make(t, None);
            pinned += toe_runs;
            let toe = make(t, Some(Partner { inside: &ankle.inside, turn })).0;
            ankle = make(leg.ankle, Some(Partner { inside: &first.inside, turn })).0;
            toe
        });
        ((ankle, toe), pinned)
    };
    let mut leg_pins = Vec::with_capacity(legs.len());
    for leg in legs {
        let (pins, pinned) = leg_pins_of(leg, 0);
        outcome.runs += pinned;
        leg_pins.push(pins);
    }
    // Where each leg's foot goes, frame by frame (ankle goal and foot rotation), from the pose
    // before the pins: the legs' chains are disjoint, so pinning one leaves the others' alone.
    let n = motion.num_frames();
    let mut goals: Vec<Vec<Option<(DVec3, DQuat)>>> = vec![vec![None; n]; legs.len()];
    let mut beyond: Vec<Vec<bool>> = vec![vec![false; n]; legs.len()];
    let every = vec![true; legs.len()];
    let targets = FootTargets { legs, feet, tiny: 1e-9 * body.body_height };
    targets.find(motion, &leg_pins, &every, &mut goals, &mut beyond);
    // A leg with a long stance of synthesized frames whose one place lies out of its reach
    // follows the stance's moving mean instead (see `CleanupConfig::long_stance_secs`).
    if long_run > 0 {
        let redo: Vec<bool> = legs
            .iter()
            .zip(&beyond)
            .map(|(leg, beyond)| {
                let long_stances = |foot: usize| {
                    runs(contacts, foot).into_iter().filter(|&(start, end)| {
                        end - start >= long_run
                            && !(start..end).any(|f| keep.get(f).copied().unwrap_or(false))
                    })
                };
                let out_of_reach =
                    |(start, end): (usize, usize)| beyond[start..end].contains(&true);
                long_stances(leg.ankle).any(out_of_reach)
                    || leg.toe.is_some_and(|toe| long_stances(toe).any(out_of_reach))
            })
            .collect();
        if redo.contains(&true) {
            for (l, leg) in legs.iter().enumerate().filter(|&(l, _)| redo[l]) {
                leg_pins[l] = leg_pins_of(leg, long_run).0;
                goals[l].fill(None);
                beyond[l].fill(false);
            }
            targets.find(motion, &leg_pins, &redo, &mut goals, &mut beyond);
        }
    }
    let ramp = ((SOFT_REACH_RAMP_SECS / motion.frame_time_secs()).round() as usize).max(1);
    let softness: Vec<Vec<f64>> = beyond.iter().map(|b| near_share(b, ramp)).collect();
    let hinges: Vec<Option<Hinge>> = legs.iter().map(|leg| Hinge::of(motion, &leg.chain)).collect();
    let mut last_bend = vec![DVec3::ZERO; legs.len()];
    let mut world = Pose::empty();
    for frame in 0..n {
        if goals.iter().all(|g| g[frame].is_none()) {
            continue;
        }
        pose_into(motion, frame, &mut world);
        for (l, ((leg, last_bend), hinge)) in
            legs.iter().zip(&mut last_bend).zip(&hinges).enumerate()
        {
            let Some((goal, rotation)) = goals[l][frame] else { continue };
            if let Some(current) = bend(&world, &leg.chain) {
                *last_bend = current;
            }
            let hint = match hinge {
                Some(hinge) => BendHint::Hinge(hinge.axis(&world, &leg.chain)),
                None => BendHint::Pole(*last_bend),
            };
            let eased = soft_reach(&world, &leg.chain, goal, softness[l][frame]);
            // The legs' chains are disjoint subtrees, so one pose serves all of them.
            let solution = apply_two_bone_ik_with_pose(
                motion,
                frame,
                &world,
                &leg.chain,
                eased,
                hint,
                EndOrientation::World(rotation),
            );
            if (solution.end - goal).length() > 1e-4 * body.body_height {
                outcome.unreached += 1;
            }
        }
    }
    outcome
}

/// A leg's pins: its ankle's, and its toe's where it has one.
type LegPins = (Pins, Option<Pins>);

/// What [`FootTargets::find`] needs of the legs.
struct FootTargets<'a> {
    legs: &'a [Leg],
    feet: &'a FootJoints,
    /// A goal closer than this to the ankle (file units), with the foot's own rotation, is no
    /// change.
    tiny: f64,
}

impl FootTargets<'_> {
    /// For each leg marked in `which`, where its foot goes at each frame by its pins
    /// (`goals`, ankle goal and foot rotation; `None` where nothing changes) and whether that
    /// lies beyond the leg's reach (`beyond`), from the pose of `motion` before the pins.
    fn find(
        &self,
        motion: &Motion,
        leg_pins: &[LegPins],
        which: &[bool],
        goals: &mut [Vec<Option<(DVec3, DQuat)>>],
        beyond: &mut [Vec<bool>],
    ) {
        let mut world = Pose::empty();
        for frame in 0..motion.num_frames() {
            let pinned = |(a, t): &LegPins| {
                a.weight[frame] > 0.0 || t.as_ref().is_some_and(|t| t.weight[frame] > 0.0)
            };
            if !leg_pins.iter().zip(which).any(|(pins, &w)| w && pinned(pins)) {
                continue;
            }
            pose_into(motion, frame, &mut world);
            for (l, (leg, (ankle_pins, toe_pins))) in self.legs.iter().zip(leg_pins).enumerate() {
                if !which[l] {
                    continue;
                }
                let toe = leg.toe.map(|t| self.feet.joints[t].joint);
                let Some((goal, rotation)) =
                    foot_goal(&world, leg, toe, ankle_pins, toe_pins.as_ref(), frame)
                else {
                    continue;
                };
                let a = world.positions[leg.chain.joints()[2]];
                let foot_rotation = world.rotations[leg.chain.joints()[2]];
                if (goal - a).length() <= self.tiny
                    && rotation.angle_between(foot_rotation) <= 1e-12
                {
                    continue;
                }
                beyond[l][frame] = reach(&world, &leg.chain)
                    .is_some_and(|(hip, length)| (goal - hip).length() > length);
                goals[l][frame] = Some((goal, rotation));
            }
        }
    }
}

/// Where `leg`'s ankle goes at `frame` of the pose `world` and how its foot turns, by its
/// ankle's pins and, for a foot with a `toe` joint, its toe's; `None` where neither pins it.
fn foot_goal(
    world: &Pose,
    leg: &Leg,
    toe: Option<usize>,
    ankle_pins: &Pins,
    toe_pins: Option<&Pins>,
    frame: usize,
) -> Option<(DVec3, DQuat)> {
    let joint = leg.chain.joints()[2];
    let a = world.positions[joint];
    let w_a = ankle_pins.weight[frame];
    let a_goal = ankle_pins.goal(frame, a);
    let foot_rotation = world.rotations[joint];
    let toe_goal = match (toe, toe_pins) {
        (Some(toe), Some(pins)) if pins.weight[frame] > 0.0 => {
            let o = world.positions[toe];
            Some((o, pins.goal(frame, o)))
        }
        _ => None,
    };
    match toe_goal {
        None if w_a > 0.0 => Some((a_goal, foot_rotation)),
        None => None,
        Some((o, g)) => {
            let keep = g - (o - a);
            // Inside the toe's run the toe stands exactly at its target and the ankle turns
            // about it; else, inside the ankle's run, the ankle wins.
            let toe_inside = toe_pins.is_some_and(|t| t.inside[frame].is_some());
            let goal = if !toe_inside && ankle_pins.inside[frame].is_some() {
                a_goal
            } else if w_a > 0.0 {
                on_sphere(g, keep, a_goal, w_a)
            } else {
                keep
            };
            let goal = pivoted(g, goal, o - a);
            let turn = DQuat::from_rotation_arc_checked(o - a, g - goal);
            Some((goal, (turn * foot_rotation).normalize()))
        }
    }
}

/// Least turn of a knee, radians, for a frame to count towards its [`Hinge`].
const HINGE_MIN_TURN: f64 = 0.3;
/// Fewest frames bent that far for a [`Hinge`].
const HINGE_MIN_FRAMES: usize = 10;
/// How closely the turn axes of those frames must agree (the length of their mean, 1 when all
/// are one axis) for a [`Hinge`].
const HINGE_AGREEMENT: f64 = 0.9;
/// At most this many frames, spread over the clip, are read for a [`Hinge`].
const HINGE_SAMPLES: usize = 512;

/// A leg's knee hinge: the axis its mid joint turns about, in its upper joint's frame (the
/// mean of the knee's local turn axes over the frames it is well bent), signed so that the knee
/// bends towards `axis x (ankle - hip)`. The pins bend a leg about it ([`BendHint::Hinge`]):
/// where the leg is nearly straight, the side its knee sits on, and the plane it bends in, are
/// noise that swings round as it passes straight, and a pin that bends the leg further turned
/// the knee with them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hinge {
    /// Unit axis in the upper joint's frame, signed.
    pub(crate) local: DVec3,
}

impl Hinge {
    /// The hinge of `chain` in `motion`; `None` when the mid joint is not the upper joint's
    /// child, bends too seldom, or not about one axis.
    pub(crate) fn of(motion: &Motion, chain: &TwoBoneChain) -> Option<Hinge> {
        let [upper, mid, _] = chain.joints();
        if motion.skeleton().parent(mid) != Some(upper) {
            return None;
        }
        let n = motion.num_frames();
        let step = n.div_ceil(HINGE_SAMPLES).max(1);
        let mut axes = Vec::new();
        for frame in (0..n).step_by(step) {
            let turn = motion.rotation(frame, mid);
            let turn = if turn.w < 0.0 { -turn } else { turn };
            let (axis, angle) = turn.to_axis_angle();
            if angle > HINGE_MIN_TURN && axis.is_finite() {
                axes.push((frame, axis));
            }
        }
        if axes.len() < HINGE_MIN_FRAMES {
            return None;
        }
        let first = axes[0].1;
        let sum: DVec3 = axes.iter().map(|&(_, a)| if a.dot(first) < 0.0 { -a } else { a }).sum();
        if sum.length() < HINGE_AGREEMENT * axes.len() as f64 {
            return None;
        }
        let local = sum.normalize();
        // The sign: the side the knee sits on in those frames.
        let mut side = 0.0;
        let mut world = Pose::empty();
        for &(frame, _) in &axes {
            pose_into(motion, frame, &mut world);
            let (root, knee, foot) =
                (world.positions[upper], world.positions[mid], world.positions[chain.joints()[2]]);
            let Some(line) = (foot - root).try_normalize() else { continue };
            let offset = (knee - root) - line * line.dot(knee - root);
            side += (world.rotations[upper] * local).cross(line).dot(offset);
        }
        (side != 0.0).then(|| Hinge { local: if side > 0.0 { local } else { -local } })
    }

    /// The hinge's world axis in the pose `world`.
    fn axis(&self, world: &Pose, chain: &TwoBoneChain) -> DVec3 {
        world.rotations[chain.joints()[0]] * self.local
    }
}

/// The direction in which the chain's mid joint sits off the line from its root to its end
/// (the knee's bend), when the chain is bent by more than about 0.06 degrees.
fn bend(world: &Pose, chain: &TwoBoneChain) -> Option<DVec3> {
    let [upper, mid, end] = chain.joints();
    let (root, knee, foot) = (world.positions[upper], world.positions[mid], world.positions[end]);
    let line = (foot - root).try_normalize()?;
    let offset = (knee - root) - line * line.dot(knee - root);
    (offset.length() > 1e-3 * (knee - root).length()).then_some(offset)
}

/// Largest angle (radians) between a pinned foot's direction (ankle to toe) and the one the
/// result gives it before the pins: beyond it the foot pivots about its toe to stay within it.
/// A body that turns further over a planted foot than a hip can twist would otherwise be
/// held by the foot and twist the leg (*measured here*: formats/Boxing_Toes 0-10 s at 2x, a
/// foot held 1.8 rad off its own direction turned its ankle 0.98 rad in one frame and 4.5
/// rad back and forth over 0.2 s).
pub(crate) const MAX_FOOT_TWIST: f64 = 0.5;

/// The ankle goal `ankle` with the foot turned about the toe goal `toe` so that its direction
/// (ankle to toe) lies within [`MAX_FOOT_TWIST`] of `current` (the result's own, before the
/// pins); `ankle` where it already does.
fn pivoted(toe: DVec3, ankle: DVec3, current: DVec3) -> DVec3 {
    let pinned = toe - ankle;
    let angle = pinned.angle_between(current);
    if !(angle.is_finite() && angle > MAX_FOOT_TWIST) {
        return ankle;
    }
    // The direction `MAX_FOOT_TWIST` from `current` on the arc towards `pinned`.
    let axis = current.cross(pinned).normalize_or_zero();
    if axis == DVec3::ZERO {
        return ankle;
    }
    let direction = DQuat::from_axis_angle(axis, MAX_FOOT_TWIST) * current.normalize();
    toe - direction * pinned.length()
}

/// Share of a leg's length short of straight where its pins' reach eases ([`soft_reach`]),
/// near the frames where a pin lies out of the leg's reach. *Measured here* (`mosum eval`,
/// content fits at 0.5x and 2x of 16 clips, fastest joint turn over the source's, with the
/// zone on every pinned frame): mean 1.61 -> 1.41, largest 3.17 -> 2.29 (cmu/01_03 at 2x, a
/// knee pinned straight for 0.2 s that bent 12 degrees in one frame at 120 fps when its pin
/// came back within reach); a zone of 0.03 left 2.77, 0.1 2.17 and, on the quality bench's
/// short pieces, a forearm at 3.4x.
pub(crate) const SOFT_REACH_ZONE: f64 = 0.06;

/// Seconds over which the soft zone fades in before a pin leaves its leg's reach and out
/// after it returns: elsewhere the pins hold exactly (with the zone on every pinned frame, the
/// demo's pinned ankles moved in 868 of 3576 contact steps and slid 5.5 times the source's).
/// *Measured here* (as [`SOFT_REACH_ZONE`]): fastest turn mean 1.61 -> 1.46, largest 3.17 ->
/// 2.42; 0.25 s the same but for the knee test's 0.053 rad in one frame, 1 s the same.
pub(crate) const SOFT_REACH_RAMP_SECS: f64 = 0.5;

/// The hip of `chain` in the pose `world` and the leg's length (its two bones); `None` for a
/// leg of no length.
fn reach(world: &Pose, chain: &TwoBoneChain) -> Option<(DVec3, f64)> {
    let [upper, mid, end] = chain.joints();
    let (hip, knee, ankle) = (world.positions[upper], world.positions[mid], world.positions[end]);
    let length = (knee - hip).length() + (ankle - knee).length();
    (length > 0.0).then_some((hip, length))
}

/// For each frame, how near the nearest marked frame of `marked` lies: 1 on one, falling
/// linearly to 0 at `ramp` frames away (and beyond).
fn near_share(marked: &[bool], ramp: usize) -> Vec<f64> {
    let ramp = ramp.max(1) as f64;
    distance_to_marked(marked).iter().map(|&d| (1.0 - d / ramp).max(0.0)).collect()
}

/// `goal` for the ankle of `chain` in the pose `world`, eased short of the leg's full reach
/// ([`mosum_motion::soft_target`]) past the larger of its own hip-ankle distance in `world`
/// and `share` of [`SOFT_REACH_ZONE`] of its length short of straight: a leg straight of its
/// own keeps its pins exactly, and a bent one pulled out of reach stays a little bent instead
/// of snapping straight and back. `share` 0 keeps `goal`.
fn soft_reach(world: &Pose, chain: &TwoBoneChain, goal: DVec3, share: f64) -> DVec3 {
    let Some((hip, length)) = reach(world, chain) else { return goal };
    let ankle = world.positions[chain.joints()[2]];
    let zone = SOFT_REACH_ZONE * share.clamp(0.0, 1.0);
    let start = (ankle - hip).length().clamp((1.0 - zone) * length, length);
    soft_target(hip, goal, start, length)
}

/// The point at `from`'s distance from `center`, in the direction from `center` that turns
/// from `from`'s towards `to`'s by share `t` (normalized lerp).
fn on_sphere(center: DVec3, from: DVec3, to: DVec3, t: f64) -> DVec3 {
    let (u, v) = (from - center, to - center);
    let length = u.length();
    let direction =
        (u.normalize_or_zero() * (1.0 - t) + v.normalize_or_zero() * t).normalize_or_zero();
    if direction == DVec3::ZERO {
        return from + t * (to - from);
    }
    center + direction * length
}

/// Smallest rotation taking the direction of `from` to that of `to` (identity when either is
/// zero).
trait RotationArc {
    fn from_rotation_arc_checked(from: DVec3, to: DVec3) -> DQuat;
}

impl RotationArc for DQuat {
    fn from_rotation_arc_checked(from: DVec3, to: DVec3) -> DQuat {
        match (from.try_normalize(), to.try_normalize()) {
            (Some(f), Some(t)) => DQuat::from_rotation_arc(f, t),
            _ => DQuat::IDENTITY,
        }
    }
}

/// Raises every foot joint that is below its floor: the leg's ankle by IK when the leg is
/// pinnable, then the root by the smallest smooth lift for what is left. Returns the number of
/// frames whose root was lifted.
pub(crate) fn keep_above_floor(
    motion: &mut Motion,
    legs: &[Leg],
    feet: &FootJoints,
    body: &BodyFrame,
    floors: &[f64],
    ease_frames: usize,
) -> usize {
    let up = body.up.unit();
    let tiny = 1e-9 * body.body_height;
    let n = motion.num_frames();
    let hinges: Vec<Option<Hinge>> = legs.iter().map(|leg| Hinge::of(motion, &leg.chain)).collect();
    let mut deficits = vec![0.0f64; n];
    let mut world = Pose::empty();
    for (frame, deficit) in deficits.iter_mut().enumerate() {
        pose_into(motion, frame, &mut world);
        let below = |world: &Pose, foot: usize| {
            floors[foot] - body.height(world.positions[feet.joints[foot].joint])
        };
        let mut changed = false;
        for (leg, hinge) in legs.iter().zip(&hinges) {
            let lift = std::iter::once(leg.ankle)
                .chain(leg.toe)
                .map(|foot| below(&world, foot))
                .fold(0.0, f64::max);
            if lift > tiny {
                let joint = leg.chain.joints()[2];
                let hint = match hinge {
                    Some(hinge) => BendHint::Hinge(hinge.axis(&world, &leg.chain)),
                    None => BendHint::Pole(bend(&world, &leg.chain).unwrap_or(DVec3::ZERO)),
                };
                let goal = world.positions[joint] + up * lift;
                let keep = EndOrientation::KeepWorld;
                apply_two_bone_ik_with_pose(motion, frame, &world, &leg.chain, goal, hint, keep);
                changed = true;
            }
        }
        if changed {
            pose_into(motion, frame, &mut world);
        }
        *deficit = (0..feet.joints.len()).map(|foot| below(&world, foot)).fold(0.0, f64::max);
    }
    // The smallest lift >= every frame's deficit that eases in and out like the pins.
    let mut lifted = 0;
    for frame in 0..n {
        let first = frame.saturating_sub(ease_frames);
        let last = (frame + ease_frames + 1).min(n);
        let lift = (first..last)
            .map(|other| {
                let k = frame.abs_diff(other);
                deficits[other] * ease(k as f64 / (ease_frames + 1) as f64)
            })
            .fold(0.0, f64::max);
        if lift > tiny {
            let root = motion.root_position(frame);
            motion.set_root_position(frame, root + up * lift);
            lifted += 1;
        }
    }
    lifted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ankle_turns_at_its_steady_pace_where_jitter_inflates_its_one_frame_turn() {
        // One-frame turns up to 0.1 rad (jitter), but at most 0.2 rad over four frames.
        let (turns, coarse) = ([0.0, 0.1], [0.0, 0.2]);
        let limits =
            |coarse_turns| StepLimits { step: 1.0, turns: &turns, coarse_turns, turn_floor: 0.01 };
        assert_eq!(limits(None).turn(1), 0.1);
        assert_eq!(limits(Some((&coarse[..], 4))).turn(1), 0.05);
        // A steady pace above the one-frame turn does not raise it; the floor holds.
        assert_eq!(limits(Some((&[0.0, 0.8][..], 4))).turn(1), 0.1);
        assert_eq!(limits(Some((&coarse[..], 40))).turn(1), 0.01);
        // A joint not watched turns freely.
        assert_eq!(limits(None).turn(5), f64::INFINITY);
    }
}
