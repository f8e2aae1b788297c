//! The patch method's speed check: a retimed motion must not play faster or slower than its
//! source, yet which material patch synthesis settles on depends on its initialization and its
//! completeness weight in ways no setting controls. GenMM's completeness term (Li et al. 2023,
//! section 4) pulls every source patch into the result; a summary has room for only some, and
//! the calm ones, which resemble each other, are the ones left out: the result is livelier than
//! the clip (and an expansion, which must repeat something, tends to repeat the calm ones). So
//! the pipeline measures the finished result's mean joint speed (after the clean-up, at the
//! input's frame rate and, above 40 fps, at 30 fps too) and, when it is off by more than
//! [`TOLERANCE`], makes and finishes the alternatives and keeps the candidate nearest the
//! source's speed whose largest step is no larger, whose root stays in the source's range,
//! whose feet slide no more and whose joints turn no faster than the bounds below allow (not in
//! GenMM). A summary tries alpha 1, the other initialization, 1 s chunks and a
//! speed-balanced plan without synthesis (polished in feature space, and rendered in pose
//! space); an expansion only the chunks, the plan, the loop chain (the clip with one long
//! loop, chosen for speed) and the phrase repeats (every 1-3 s phrase of the clip replayed in
//! a row, as often as the others), which play every part of the clip, or nearly.
//!
//! *Measured here* (`mosum eval`, joint speed over the source's, 0.5x, first candidate ->
//! alpha 1): cmu_martial_04 1.11 -> 0.99, pirouette 1.09 -> 0.95, formats/A_test 1.24 -> 0.90,
//! test_mocapbank 1.61 -> 1.24; but 01_03 1.05 -> 1.14 and Jackson 0.91 -> 0.87: neither
//! setting is better everywhere, hence a check instead of a new default. From a speed-balanced
//! plan: dancing41-1 0.93 -> 1.01, Jackson 0.91 -> 0.95; from 1 s chunks: Boxing_Toes 0.86 ->
//! 0.92. The plan itself: test_mocapbank 1.24 -> 0.92 (every synthesis keeps both of its
//! bursts); by the check's own measure, seconds 15-27 of ballet 1.13 -> 0.96 and the first 12 s
//! of cmu/01_03 1.15 -> 0.97 (rendered in pose space; polished, 0.88). Phrase repeats, at 2x
//! (best candidate without -> with them): the first 5 s of cmu_05_20_daz 0.81 -> 1.02,
//! seconds 0-8 of test_mocapbank 0.85 -> 1.00, seconds 22-32 of A_test 0.94 -> 1.01.

use serde::Serialize;

use mosum_features::{BodyFrame, ContactConfig, Contacts, FootJoints};
use mosum_motion::Motion;
use mosum_motion::resample::resample_to_frame_time;

use crate::cleanup::measure::{
    foot_sliding, largest_jump, largest_turns, mean_joint_speed, turn_floor,
};
use crate::cleanup::{CleanupReport, JointPositions, SourceStats};
use crate::pipeline::{MAX_NATIVE_FPS, SYNTHESIS_FPS};

/// Default share by which a result's mean joint speed may differ from its source's before the
/// alternatives are tried ([`crate::patch::PatchConfig::speed_check`]).
pub const TOLERANCE: f64 = 0.05;

/// Least gain (in `|ln(speed ratio)|`) for which an alternative replaces the first candidate.
const MIN_GAIN: f64 = 0.02;

/// An alternative whose feet slide more than this many times the source's (as `mosum eval`
/// measures it), or than the first candidate's, is not taken: issue 3's bound. The clean-up's
/// own measure (the carried contacts, at the input's rate) does not rank results alike:
/// *measured here*, clean-up / eval, cmu_05_20_daz at 2x rendered from its content plan,
/// 0.72 / 1.19; seconds 12-24 of cmu/01_03, 1.16 / 0.58; the first 11 s of formats/A_test,
/// 5.3 / 1.52.
const SLIDING_LIMIT: f64 = 1.1;

/// Share by which an alternative's largest step may exceed the source's (or the first
/// candidate's): a step within it is the source's own largest step played again, moved by a
/// hair where a rendered plan's root drift correction or turn touches it, not a pop. *Measured
/// here*: the first 11 s of formats/A_test at 2x, a content plan rendered in pose space, 0.89
/// of the source's speed against 0.60 polished, steps 1.0004x the source's largest (its
/// capture glitch of 0.60 body heights in one frame).
const JUMP_SLACK: f64 = 1e-3;

/// Least gain (in `|ln(speed ratio)|`) for which a content plan looping into the edges of the
/// distinctive windows ([`Candidate::into_window_edges`]) replaces the first candidate, and
/// only when the first plays further than [`OVERLAP_BAND`] from the source's speed: such a loop
/// replays the edges of windows, and where a clip is nearly still those replay as near-copies
/// of the windows themselves. *Measured here* (`mosum eval`, content): the first 10 s of formats/A_test
/// at 4.5x (an idle) had kept one for a gain of 0.026 (joint speed 0.49 -> 0.50 by the
/// check's measure), and its distinctive windows appeared 1.73 times each on average, one of
/// them 7 times (now once each, at 0.44 of the source's speed by `mosum eval`). Seconds 7-15
/// of cmu/002_05 at 4.5x still keep one (1.10 -> 1.05 at 30 fps, a gain of 0.051; windows 1.12
/// times on average, one 3 times). The plans that loop into the edges for a large gain keep
/// each window once (pirouette at 2x: 0.58 -> 0.96; cmu_05_20_daz at 2x 0.63 -> 1.08); no
/// result of the quality bench changed.
const OVERLAP_MIN_GAIN: f64 = 0.05;

/// Share off the source's speed within which the first candidate is kept rather than a plan
/// looping into the windows' edges (issue 3's speed bound; see [`OVERLAP_MIN_GAIN`]).
const OVERLAP_BAND: f64 = 0.1;

/// Fastest joint turn (over the source's, [`Candidate::turn_ratio`]) that an alternative may
/// reach when the first candidate's is smaller: the pop guard's margin
/// ([`crate::cleanup::measure::GUARD_TURN_MARGIN`]). A turn is no step of a joint's point, so
/// a hand twisted round about its own bone passes the jump check. *Measured here*: seconds 4-9
/// of cmu_05_20_daz at 3x by the patch method kept a speed-balanced plan rendered in pose space
/// (0.98 of the source's speed, against 0.87 first) whose cut joined two poses of a hand
/// twisted about half a turn apart, where the crossfade's per-frame slerp changed side: the
/// hand turned 4.8 times its largest turn in the source in one frame (the crossfade is
/// continuous now, `mosum_motion::rotation::Crossfade`, 1.34x).
const TURN_LIMIT: f64 = 3.0;

/// Root drift (over the source's) that an alternative may reach when the first candidate's is
/// smaller; above it, an alternative may drift [`DRIFT_SLACK`] times further than the first.
/// *Measured here*: a plan of the middle of cmu_05_20_daz (4-9 s, a dancer who walks
/// forward, turns and walks back) cut the turn away and walked on out of the source's range
/// (1.64) at the source's speed (0.98).
const DRIFT_LIMIT: f64 = 1.2;

/// Share by which an alternative's root drift may exceed the first candidate's when that is
/// above [`DRIFT_LIMIT`] (a locomotion expansion walked out of the source's range before the
/// clean-up turned it round: *measured here*, the first 6 s of cmu_martial_04 at 2x, 2.56
/// from the first candidate and 2.57 from 1 s chunks, which played at 0.93 of the source's
/// speed instead of 0.89; or with `--walk-on`).
const DRIFT_SLACK: f64 = 1.05;

/// One synthesized candidate, measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// How it was made.
    pub name: String,
    /// Its mean joint speed over the source's, at the input's frame rate.
    pub speed_ratio: f64,
    /// The same at the synthesis rate (both resampled to it), for inputs above it: a 120 fps
    /// result can match its source's speed at 120 fps by its frame-to-frame jitter and still
    /// play slower at 30 fps (*measured here*: cmu/01_03 at 2x from the plain resample, 0.98
    /// at 120 fps, 0.82 at 30 fps). `None` when the input is synthesized at its own rate.
    pub speed_ratio_resampled: Option<f64>,
    /// Its largest frame-to-frame joint step over the source's.
    pub jump_ratio: f64,
    /// Its root's furthest planar distance from the source's mean root position over the
    /// source's (the clean-up's `root_drift_after`), when measured.
    pub drift_ratio: Option<f64>,
    /// Its foot sliding over the source's, as `mosum eval` measures it (at the synthesis rate,
    /// contacts detected on each motion), when both have contacts.
    pub sliding_ratio: Option<f64>,
    /// Its fastest joint turn over the source's (at the input's rate): the largest, over the
    /// joints below the root, of a joint's largest change of local rotation in one frame over
    /// its source's (at least [`crate::cleanup::measure::turn_floor`]).
    pub turn_ratio: f64,
    /// A content plan whose loops run into the edges of the distinctive windows (which replays
    /// parts of them; see [`OVERLAP_MIN_GAIN`]).
    pub into_window_edges: bool,
}

impl Candidate {
    /// The larger of `|ln(speed ratio)|` at both rates; infinite for a still result.
    pub(crate) fn error(&self) -> f64 {
        let ln = |r: f64| if r > 0.0 { r.ln().abs() } else { f64::INFINITY };
        ln(self.speed_ratio).max(self.speed_ratio_resampled.map_or(0.0, ln))
    }
}

/// What the speed check measured and chose, for the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpeedCheck {
    /// Every candidate synthesized, the first being the configured one.
    pub candidates: Vec<Candidate>,
    /// Index into `candidates` of the one kept.
    pub chosen: usize,
}

/// Which alternatives to synthesize after the first candidate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Alternative {
    /// The same initialization with the completeness weight alpha raised to 1 (close to a plain
    /// nearest-patch search).
    Alpha1,
    /// The other initialization: a speed-balanced plan for a summary (which starts from the
    /// plain resample), the plain resample for an expansion (which starts from a plan).
    OtherInit,
    /// One-second chunks played in order at their own speed, every other one skipped or each
    /// repeated as the length asks ([`crate::patch::PatchInit::SpeedKeeping`]).
    Chunks,
    /// No synthesis: a plan with nothing protected whose played speed the planner balanced
    /// ([`crate::plan::PlanConfig::speed_tolerance`]), its seams crossfaded and polished as the
    /// content method's are. Where every synthesis settles on the clip's liveliest material, the
    /// plan still chooses the material by its speed.
    Plan,
}

/// The report's name of [`Alternative::Plan`].
pub(crate) const PLAN_NAME: &str = "a speed-balanced plan, polished at its seams";

/// The report's name of the same plan rendered in pose space ([`crate::plan::render`]), also
/// tried: the feature-space seam crossfade blends root velocities, which shortens the root's
/// travel over each blend, and pose space keeps it.
pub(crate) const RENDERED_PLAN_NAME: &str = "a speed-balanced plan, rendered in pose space";

/// The report's names of the loop chain ([`crate::plan::loop_chain`]: the clip with one long
/// loop, chosen for speed), polished and rendered as the plan is, also tried for expansions.
pub(crate) const CHAIN_NAMES: [&str; 2] = [
    "the clip with one long loop, polished at its seams",
    "the clip with one long loop, rendered in pose space",
];

/// The report's names of the clip's phrases each repeated alike
/// ([`crate::plan::phrase_repeats`]: every part of the clip played about equally often),
/// polished and rendered as the plan is, also tried for expansions.
pub(crate) const PHRASE_NAMES: [&str; 2] = [
    "every phrase of the clip repeated, polished at its seams",
    "every phrase of the clip repeated, rendered in pose space",
];

/// Name suffix of a candidate finished again turning round at the edge of the source's range
/// (`CleanupConfig::turn_in_place`).
pub(crate) const TURNED_SUFFIX: &str = ", turned round at the edge of the range";

/// The report's name of a content plan rendered in pose space instead of polished, the
/// content method's one alternative.
pub(crate) const CONTENT_RENDERED_NAME: &str = "the plan rendered in pose space, not polished";

/// The report's name of a content expansion whose loops run into the edges of the distinctive
/// windows (`PlanConfig::loop_overlap_secs`), polished; the reason follows in brackets.
pub(crate) const CONTENT_OVERLAP_NAME: &str = "a plan looping into the distinctive windows' edges";

/// The report's names of two excerpts of the clip joined by one cut
/// ([`crate::plan::two_excerpts`], chosen for speed), also tried for summaries.
pub(crate) const EXCERPT_NAMES: [&str; 2] = [
    "two excerpts of the clip, polished at their seam",
    "two excerpts of the clip, rendered in pose space",
];

/// The alternatives, in the order they are synthesized.
pub(crate) const ALTERNATIVES: [Alternative; 4] =
    [Alternative::Alpha1, Alternative::OtherInit, Alternative::Chunks, Alternative::Plan];

/// Chunk length (frames of the ~30 fps synthesis rate) of [`Alternative::Chunks`].
pub(crate) const CHUNK_FRAMES: usize = 30;

/// Measures motions against one source: mean joint speed (at the input's rate and, above
/// [`MAX_NATIVE_FPS`], at [`SYNTHESIS_FPS`] too) and largest joint step.
pub(crate) struct SpeedMeter<'a> {
    body: &'a BodyFrame,
    feet: &'a FootJoints,
    frame_time: f64,
    speed: f64,
    resampled_speed: Option<f64>,
    jump: f64,
    /// The source's foot sliding as [`sliding_of`] measures it.
    sliding: Option<f64>,
    /// Per joint, the source's largest turn in one frame, at least the turn floor (radians).
    turns: Vec<f64>,
}

/// `motion` resampled to the synthesis rate when it is above [`MAX_NATIVE_FPS`] (as `mosum
/// eval` compares motions); `None` at or below it, or when resampling fails.
fn at_synthesis_rate(motion: &Motion) -> Option<Motion> {
    (motion.fps() > MAX_NATIVE_FPS)
        .then(|| resample_to_frame_time(motion, 1.0 / SYNTHESIS_FPS).ok())
        .flatten()
}

/// Foot sliding (body heights per second, [`foot_sliding`]) of `motion` (at the rate `mosum
/// eval` compares at, see [`at_synthesis_rate`]) with contacts detected on the motion itself:
/// the clean-up's own measure uses the contacts carried through synthesis, at the input's
/// rate, and reads differently (see [`SLIDING_LIMIT`]). `positions` are `motion`'s.
fn sliding_of(
    motion: &Motion,
    positions: &JointPositions,
    body: &BodyFrame,
    feet: &FootJoints,
) -> Option<f64> {
    let contacts = Contacts::compute(motion, body, feet, &ContactConfig::default()).ok()?;
    foot_sliding(positions, body, feet, &contacts, motion.frame_time_secs())
}

/// The mean joint speed at the synthesis rate (when `motion` is above [`MAX_NATIVE_FPS`]) and
/// the foot sliding of `motion`, resampled once for both; `positions` are `motion`'s own,
/// used when it is not resampled.
fn compared(
    motion: &Motion,
    positions: &JointPositions,
    body: &BodyFrame,
    feet: &FootJoints,
) -> (Option<f64>, Option<f64>) {
    let Some(resampled) = at_synthesis_rate(motion) else {
        return (None, sliding_of(motion, positions, body, feet));
    };
    let positions = JointPositions::compute(&resampled);
    let speed = mean_joint_speed(&positions, body, resampled.frame_time_secs());
    (speed, sliding_of(&resampled, &positions, body, feet))
}

impl<'a> SpeedMeter<'a> {
    /// A meter for results of `source` (at its frame rate) from the clean-up's measures of it
    /// (`stats`: its mean joint speed and largest step); `None` when the source has no
    /// measurable motion (fewer than 2 frames, or no joint moves).
    pub(crate) fn new(
        source: &Motion,
        body: &'a BodyFrame,
        feet: &'a FootJoints,
        stats: &SourceStats,
    ) -> Option<SpeedMeter<'a>> {
        let speed = stats.mean_joint_speed.filter(|s| *s > 0.0)?;
        let (resampled_speed, sliding) =
            compared(source, &JointPositions::compute(source), body, feet);
        let (resampled_speed, sliding) =
            (resampled_speed.filter(|s| *s > 0.0), sliding.filter(|s| *s > 0.0));
        let frame_time = source.frame_time_secs();
        let jump = stats.largest_jump;
        let floor = turn_floor(frame_time);
        let turns = stats.largest_turns.iter().map(|t| t.max(floor)).collect();
        Some(SpeedMeter { body, feet, frame_time, speed, resampled_speed, jump, sliding, turns })
    }

    /// `motion`'s (at the source's frame rate) speeds and largest step over the source's,
    /// named `name`.
    pub(crate) fn measure(
        &self,
        name: &str,
        motion: &Motion,
        cleanup: &CleanupReport,
    ) -> Candidate {
        let positions = JointPositions::compute(motion);
        let speed = mean_joint_speed(&positions, self.body, self.frame_time).unwrap_or(0.0);
        let (resampled_speed, sliding) = compared(motion, &positions, self.body, self.feet);
        let resampled = self.resampled_speed.map(|source| resampled_speed.unwrap_or(0.0) / source);
        let jump = largest_jump(&positions, self.body);
        let turns = largest_turns(motion);
        let turn_ratio = (1..turns.len().min(self.turns.len()))
            .map(|joint| turns[joint] / self.turns[joint])
            .fold(0.0, f64::max);
        Candidate {
            name: name.to_string(),
            speed_ratio: speed / self.speed,
            speed_ratio_resampled: resampled,
            jump_ratio: if self.jump > 0.0 { jump / self.jump } else { 1.0 },
            drift_ratio: cleanup.root_drift_after,
            sliding_ratio: self.sliding.and_then(|source| Some(sliding? / source)),
            turn_ratio,
            into_window_edges: false,
        }
    }
}

/// Whether `first` is within `tolerance` of the source's speed at every rate measured (no
/// alternative is needed).
pub(crate) fn within(first: &Candidate, tolerance: f64) -> bool {
    let near = |r: f64| (r - 1.0).abs() <= tolerance;
    near(first.speed_ratio) && first.speed_ratio_resampled.is_none_or(near)
}

/// The index of the candidate to keep: the one of least speed error (the larger
/// `|ln(speed ratio)|` of the two rates) among those whose largest step is no larger than the
/// first's (or the source's, if larger; within [`JUMP_SLACK`]), whose root drifts no further
/// than the first's (or [`DRIFT_LIMIT`], if further), whose feet slide no more than the
/// first's (or [`SLIDING_LIMIT`]) and whose joints turn no faster than the first's (or
/// [`TURN_LIMIT`]), when it gains at least [`MIN_GAIN`] over the first (a content plan looping
/// into the windows' edges: [`OVERLAP_MIN_GAIN`], and only past [`OVERLAP_BAND`]); else 0.
pub(crate) fn choose(candidates: &[Candidate]) -> usize {
    let Some(first) = candidates.first() else { return 0 };
    let jump_limit = first.jump_ratio.max(1.0) + JUMP_SLACK;
    let drift_limit = (first.drift_ratio.unwrap_or(0.0) * DRIFT_SLACK).max(DRIFT_LIMIT);
    let sliding_limit = first.sliding_ratio.unwrap_or(0.0).max(SLIDING_LIMIT);
    let turn_limit = first.turn_ratio.max(TURN_LIMIT);
    let steady = |c: &Candidate| {
        c.drift_ratio.is_none_or(|d| d <= drift_limit)
            && c.sliding_ratio.is_none_or(|s| s <= sliding_limit)
            && c.turn_ratio <= turn_limit
    };
    let off = !within(first, OVERLAP_BAND);
    let least_gain = |c: &Candidate| match c.into_window_edges {
        false => MIN_GAIN,
        true if off => OVERLAP_MIN_GAIN,
        true => f64::INFINITY,
    };
    let gains = |c: &Candidate| c.error() + least_gain(c) < first.error();
    (1..candidates.len())
        .filter(|&i| {
            let c = &candidates[i];
            c.jump_ratio <= jump_limit && steady(c) && gains(c)
        })
        .min_by(|&a, &b| candidates[a].error().total_cmp(&candidates[b].error()))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn candidate(speed_ratio: f64, jump_ratio: f64) -> Candidate {
        Candidate {
            name: String::new(),
            speed_ratio,
            speed_ratio_resampled: None,
            jump_ratio,
            drift_ratio: None,
            sliding_ratio: None,
            turn_ratio: 1.0,
            into_window_edges: false,
        }
    }

    #[test]
    fn keeps_the_candidate_nearest_the_source_speed_without_larger_steps() {
        // 1.24 -> 0.90 is nearer 1 in ratio terms (ln 1.24 = 0.215, ln 0.90 = -0.105).
        assert_eq!(choose(&[candidate(1.24, 0.9), candidate(0.90, 0.9), candidate(1.3, 0.9)]), 1);
        // The nearest one steps further than the source and the first: not taken.
        assert_eq!(choose(&[candidate(1.24, 0.9), candidate(1.0, 1.2), candidate(1.15, 1.0)]), 2);
        // The source's largest step played again, moved by a hair, is no pop; 0.2% more is.
        assert_eq!(choose(&[candidate(0.6, 1.0), candidate(0.89, 1.0004)]), 1);
        assert_eq!(choose(&[candidate(0.6, 1.0), candidate(0.89, 1.002)]), 0);
        // A gain below MIN_GAIN keeps the first.
        assert_eq!(choose(&[candidate(1.10, 0.9), candidate(1.09, 0.9)]), 0);
        assert_eq!(choose(&[candidate(0.0, 0.9), candidate(0.5, 0.9)]), 1);
        assert_eq!(choose(&[candidate(1.0, 0.9)]), 0);
        assert_eq!(choose(&[]), 0);
        assert!(within(&candidate(1.04, 2.0), 0.05) && !within(&candidate(0.94, 0.5), 0.05));
    }

    #[test]
    fn an_alternative_that_drifts_away_is_not_taken() {
        let drifting = |speed: f64, drift: f64| Candidate {
            drift_ratio: Some(drift),
            ..candidate(speed, 0.9)
        };
        // Nearest the source's speed, but its root leaves the source's range: the next one.
        let candidates = [drifting(1.24, 1.0), drifting(0.98, 1.64), drifting(1.1, 1.1)];
        assert_eq!(choose(&candidates), 2);
        // Up to the limit, or to the first's own drift, is allowed.
        assert_eq!(choose(&[drifting(1.24, 1.0), drifting(0.98, DRIFT_LIMIT)]), 1);
        assert_eq!(choose(&[drifting(1.24, 2.0), drifting(0.98, 1.9)]), 1);
        assert_eq!(choose(&[drifting(1.24, 2.0), drifting(0.98, 2.09)]), 1);
        assert_eq!(choose(&[drifting(1.24, 2.0), drifting(0.98, 2.2)]), 0);
    }

    #[test]
    fn an_alternative_whose_feet_slide_is_not_taken() {
        let sliding = |speed: f64, sliding: f64| Candidate {
            sliding_ratio: Some(sliding),
            ..candidate(speed, 0.9)
        };
        assert_eq!(choose(&[sliding(0.6, 0.58), sliding(0.89, 1.52)]), 0);
        assert_eq!(choose(&[sliding(0.62, 0.38), sliding(0.64, 1.19)]), 0);
        assert_eq!(choose(&[sliding(0.88, 0.37), sliding(1.03, 0.58)]), 1);
        // Up to the first's own sliding.
        assert_eq!(choose(&[sliding(0.6, 2.0), sliding(0.95, 1.9)]), 1);
        assert_eq!(choose(&[sliding(0.6, 2.0), sliding(0.95, 2.1)]), 0);
    }

    #[test]
    fn an_alternative_that_snaps_a_joint_round_is_not_taken() {
        let turning =
            |speed: f64, turn: f64| Candidate { turn_ratio: turn, ..candidate(speed, 0.9) };
        // The nearest the source's speed twists a hand round in a frame: the next one.
        let candidates = [turning(0.87, 1.5), turning(0.98, 4.8), turning(0.94, 1.3)];
        assert_eq!(choose(&candidates), 2);
        // Up to the limit, or to the first's own fastest turn, is allowed.
        assert_eq!(choose(&[turning(0.87, 1.5), turning(0.98, TURN_LIMIT)]), 1);
        assert_eq!(choose(&[turning(0.87, 5.0), turning(0.98, 4.9)]), 1);
        assert_eq!(choose(&[turning(0.87, 5.0), turning(0.98, 5.1)]), 0);
    }

    #[test]
    fn a_plan_looping_into_the_windows_edges_must_gain_more() {
        let overlapping = |speed: f64| Candidate {
            name: format!("{CONTENT_OVERLAP_NAME} (up to 0.60 s)"),
            into_window_edges: true,
            ..candidate(speed, 0.9)
        };
        // A gain of 0.026 (0.49 -> 0.50, an idle at 4.5x) keeps the first; 0.5 does not.
        assert_eq!(choose(&[candidate(0.488, 0.9), overlapping(0.501)]), 0);
        assert_eq!(choose(&[candidate(0.58, 0.9), overlapping(0.96)]), 1);
        // Within the band the first stays, however near the overlapping plan plays.
        assert_eq!(choose(&[candidate(1.09, 0.9), overlapping(1.0)]), 0);
        // Another candidate of a smaller gain may still be taken instead.
        let candidates = [candidate(0.488, 0.9), overlapping(0.501), candidate(0.499, 0.9)];
        assert_eq!(choose(&candidates), 2);
    }

    #[test]
    fn both_rates_count() {
        let at = |native: f64, resampled: f64| Candidate {
            speed_ratio_resampled: Some(resampled),
            ..candidate(native, 0.9)
        };
        // Near 1 at the input's rate but slow at the synthesis rate: not within, and a
        // candidate slightly off at both beats it.
        assert!(!within(&at(0.98, 0.82), 0.05));
        assert!(within(&at(0.97, 1.04), 0.05));
        assert_eq!(choose(&[at(0.94, 0.96), at(0.98, 0.82)]), 0);
        assert_eq!(choose(&[at(0.98, 0.82), at(0.94, 0.96)]), 1);
    }
}
