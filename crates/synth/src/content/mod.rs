//! Content-aware retiming, the default of `mosum fit`: analysis (motion words, motifs,
//! uniqueness; Aristidou et al., Deep Motifs and Motion Signatures, 2018) -> protected ranges (the
//! unique segments and the clip's most distinctive 1 s windows) -> an exact-length plan that cuts
//! or repeats only common material (temporal seam carving with graph jumps, Bennett and McMillan
//! 2007; video textures, Schodl et al. 2000) -> the plan's features polished around its seams by
//! patch matching (GenMM, Li et al. 2023), protected frames left as they are -> decode.

use std::ops::{ControlFlow, Range};

use mosum_analysis::{
    AnalysisConfig, Codebook, DistinctiveConfig, SegmentLabel, SourceWindow, analyze,
    distinctive_windows,
};
use mosum_features::{BodyFrame, Contacts, FeatureMatrix, decode, decode_contacts};
use mosum_motion::Motion;
use serde::{Deserialize, Serialize};

use crate::cleanup::measure::{JointPositions, mean_joint_speed};
use crate::in_order::{pool_width, take_in_order};
use crate::matrix::MatrixRef;
use crate::patch::{self, PatchConfig, PatchStats, SearchMode};
use crate::pipeline::{Progress, RetimeError, SPEED_PLAN_MAX_CELLS};
use crate::plan::{self, CostTables, Plan, PlanConfig, PlanInput, ScoredRange, UserRange};
use crate::runs::distance_to_marked;
use crate::timemap::TimeMap;

mod protect;

use protect::{DISTINCTIVE_PRIORITY, Greedy, UNIQUE_PRIORITY, protected_ranges, windows_within};

/// How the plan is polished.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PolishConfig {
    /// Polish at all; without it the plan's own blended seams are kept.
    pub enabled: bool,
    /// Search-and-blend iterations at full resolution.
    pub iterations: usize,
    /// Completeness weight of the polish (large = plain nearest patch, which keeps the plan's
    /// arrangement; GenMM's 0.01 would pull cut material back in).
    pub alpha: f32,
    /// Frames within this many seconds of a seam take the polished features, crossfaded; the
    /// rest, and every protected frame, keep the plan's.
    pub seam_radius_secs: f64,
    /// Patch length in frames of the ~30 fps synthesis rate.
    pub patch_size: usize,
}

impl Default for PolishConfig {
    fn default() -> Self {
        PolishConfig {
            enabled: true,
            iterations: 2,
            alpha: 1.0,
            seam_radius_secs: 0.6,
            patch_size: 11,
        }
    }
}

/// Settings of content-aware retiming.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContentConfig {
    /// Motion words, motifs and uniqueness.
    pub analysis: AnalysisConfig,
    /// Seconds added after every unique segment (its follow-through).
    pub follow_through_secs: f64,
    /// Also protect the clip's most distinctive 1 s windows (those furthest from their nearest
    /// repeat), not only the unique segments.
    pub protect_distinctive: bool,
    /// Which windows count as distinctive.
    pub distinctive: DistinctiveConfig,
    /// The exact-length planner.
    pub plan: PlanConfig,
    /// The polish around seams.
    pub polish: PolishConfig,
    /// A plan whose played frames' mean joint speed lies further than this share from the
    /// source's is planned again with less protection: the unique segments outside the
    /// distinctive windows, then the spans between windows, are given up while that brings the
    /// played speed nearer 1 and keeps every distinctive window whole (see [`retime_content`]);
    /// and a finished result further off than this is also rendered from its plan in pose
    /// space without the polish, the nearer kept (the report's `speed_check`). 0 never gives
    /// protection up for speed and checks nothing.
    pub speed_goal: f64,
    /// User `--keep` ranges, in input frames or seconds: played, never cut.
    pub keep: Vec<UserRange>,
    /// User `--drop` ranges, in input frames or seconds: never played.
    pub drop: Vec<UserRange>,
}

/// Extra seconds kept after each unique segment for retiming: a figure's follow-through (a
/// landing, a recovery) belongs to it. *Measured here* on the demo: with the analysis's own
/// 0.25 s padding the jump's last 4 landing frames fell outside its segment and were cut or
/// repeated; padding 0.5 s on both sides fixed that but made the three figures (375 frames) too
/// long for the planner to fit in a 40% summary (456 frames) with its cut points.
pub const FOLLOW_THROUGH_SECS: f64 = 0.25;

impl Default for ContentConfig {
    fn default() -> Self {
        ContentConfig {
            analysis: AnalysisConfig::default(),
            follow_through_secs: FOLLOW_THROUGH_SECS,
            protect_distinctive: true,
            distinctive: DistinctiveConfig::default(),
            plan: PlanConfig::default(),
            polish: PolishConfig::default(),
            speed_goal: SPEED_GOAL,
            keep: Vec::new(),
            drop: Vec::new(),
        }
    }
}

/// A protected source range in input frames, and whether the plan kept it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProtectedOutcome {
    /// Input frames.
    pub frames: Range<usize>,
    /// Uniqueness score.
    pub score: f32,
    /// Every frame of it played (at least once) by the plan.
    pub kept: bool,
    /// Share of its frames that the plan plays (at least once), in [0, 1].
    pub played: f64,
}

/// What content-aware retiming decided, for the report.
#[derive(Clone, Debug, Serialize)]
pub struct ContentReport {
    /// The unique segments of the analysis, in input frames.
    pub unique_segments: Vec<ProtectedOutcome>,
    /// Number of distinctive 1 s windows found (protected unless relaxed).
    pub distinctive_windows: usize,
    /// Why stricter protections were given up, in order (empty when none was).
    pub relaxed: Vec<String>,
    /// The plan, in frames of the synthesis rate (`synthesis_fps` of the run).
    pub plan: Plan,
    /// Polish statistics, when it ran.
    pub polish: Option<PatchStats>,
    /// `unique_segments` in frames of the synthesis rate, the plan's frames.
    #[serde(skip)]
    pub(crate) unique_frames: Vec<Range<usize>>,
}

impl ContentReport {
    /// The report of another `plan` of the same analysis: its `relaxed` list and `polish`, and
    /// whether it keeps each unique segment.
    pub(crate) fn for_plan(
        &self,
        plan: Plan,
        relaxed: Vec<String>,
        polish: Option<PatchStats>,
    ) -> ContentReport {
        let unique_segments = kept_by(&self.unique_segments, &self.unique_frames, &plan);
        ContentReport { unique_segments, relaxed, plan, polish, ..self.clone() }
    }

    /// The unique segments that the result (`result_secs` long) does not play whole, as a
    /// sentence for the user (seconds of a clip at `input_fps`); `None` when it plays every one
    /// whole.
    pub fn shortfall(&self, input_fps: f64, result_secs: f64) -> Option<String> {
        let secs = |frame: usize| frame as f64 / input_fps;
        let cut: Vec<String> = self
            .unique_segments
            .iter()
            .filter(|s| !s.kept)
            .map(|s| {
                let (start, end) = (secs(s.frames.start), secs(s.frames.end));
                if s.played <= 0.0 {
                    return format!("{start:.2}-{end:.2} s (dropped)");
                }
                // Floored, so that a segment short of a frame or two never reads as 100%.
                let played = (s.played * 100.0).floor();
                format!("{start:.2}-{end:.2} s ({played:.0}% of it played)")
            })
            .collect();
        let total: f64 = self.unique_segments.iter().map(|s| secs(s.frames.len())).sum();
        // What was given up, and why, is the report's `relaxed` list.
        let why = if self.relaxed.is_empty() {
            ""
        } else {
            " (--report says why, under content.relaxed)"
        };
        (!cut.is_empty()).then(|| {
            format!(
                "{} of the {} unique segments ({total:.2} s together, the result {result_secs:.2} \
                 s) not played whole: {}{why}",
                cut.len(),
                self.unique_segments.len(),
                cut.join(", ")
            )
        })
    }
}

/// `outcomes` with `kept` set where `plan` plays every frame of the matching range of `frames`
/// (synthesis rate; a frame counts where an output frame's source time rounds to it), and
/// `played` to the share of those frames it plays.
fn kept_by(
    outcomes: &[ProtectedOutcome],
    frames: &[Range<usize>],
    plan: &Plan,
) -> Vec<ProtectedOutcome> {
    let mut played = vec![false; plan.source_frames];
    for t in plan.time_map().times() {
        if let Some(slot) = played.get_mut(t.round().max(0.0) as usize) {
            *slot = true;
        }
    }
    outcomes
        .iter()
        .zip(frames)
        .map(|(outcome, range)| {
            let count = range.clone().filter(|&f| played.get(f).copied().unwrap_or(false)).count();
            ProtectedOutcome {
                kept: count == range.len(),
                played: if range.is_empty() { 1.0 } else { count as f64 / range.len() as f64 },
                ..outcome.clone()
            }
        })
        .collect()
}

/// A content-aware result at the synthesis rate.
pub(crate) struct ContentResult {
    pub(crate) motion: Motion,
    pub(crate) contacts: Contacts,
    pub(crate) time_map: TimeMap,
    pub(crate) report: ContentReport,
    /// Plans drawn for speed but not adopted, for the speed check to finish and measure.
    pub(crate) other_plans: Vec<OtherPlan>,
}

/// A plan that the content method drew for speed but whose played speed it cannot estimate
/// well enough to adopt it (see [`LOOP_OVERLAP_SHARES`]).
pub(crate) struct OtherPlan {
    /// The plan, in frames of the synthesis rate.
    pub(crate) plan: Plan,
    /// Its protected ranges (the polish leaves them alone).
    pub(crate) protected: Vec<ScoredRange>,
    /// What it gave up, for the report's `relaxed` list when it is kept.
    pub(crate) relaxed: String,
    /// Its rank among the others: those of a lower stage give up less (loops less far into the
    /// windows) and are measured first.
    pub(crate) stage: usize,
}

/// Shares of the summary's length that the subsets of the distinctive windows may fill, when
/// all of them do not fit.
const WINDOW_BUDGETS: [f64; 2] = [1.0, 0.95];

/// Summary tables above this many cells (source frames x target frames) get three relaxation
/// attempts instead of all of them (and no subsets of the distinctive windows).
const LARGE_PLAN_CELLS: usize = 4_000_000;

/// How a plan ranks among the relaxation attempts: whether it plays the share [`INTACT_GOAL`]
/// of the distinctive windows whole, whether its played speed stays near the first plan's (see
/// [`calm_beside`]), distinctive windows played whole, then kept frames of the top tier,
/// then of the second.
type PlanRank = (bool, bool, usize, (usize, usize));

/// The best plan of the attempts so far: the plan, its protection, its rank and its settings.
type Best<'a> = (Plan, Vec<ScoredRange>, PlanRank, &'a PlanConfig);

/// A plan whose played speed (mean joint speed of its frames over the clip's) lies further from
/// 1 than the first plan found by more than this ranks below every plan that does not: the
/// subsets of the distinctive windows can fill a summary with the clip's liveliest stretch
/// alone. *Measured here*: pirouette at 0.5x, one such plan kept 17 of 24 windows instead of 14
/// but played at 1.38 instead of 0.85, and its feet slid 1.34 times the clip's.
const SPEED_RANK_MARGIN: f64 = 0.1;

/// Whether a plan played at `speed` (over the clip's) stays near the speed of the first plan
/// found, `reference`, in the sense of [`SPEED_RANK_MARGIN`]. Speeds are compared as factors
/// (`|ln speed|`), as the speed check does: half the clip's speed is as far off as twice it.
/// *Measured here*: cmu_05_20_daz at 0.33x (92 frames at 30 fps; the windows span 137): its
/// first plan, the lead-in and calm steps at 0.45 (by the plan's estimate), had ranked above
/// every plan holding 42 of its 49 windows (1.73-1.87) by the distance from 1 (0.55 against
/// 0.73 and more); the summary held no window (intact 0.00, coverage 0.07, joint speed 0.80)
/// and now holds 0.82 of them (coverage 0.20, joint speed 1.65). No result of the quality
/// bench (0.5x and 2x) changed.
///
/// A plan that plays a share `gained` of the distinctive windows whole more than the first plan
/// may stray [`WINDOWS_SPEED_ALLOWANCE`] times that share further.
fn calm_beside(speed: f64, reference: f64, gained: f64) -> bool {
    let allowance = SPEED_RANK_MARGIN + WINDOWS_SPEED_ALLOWANCE * gained.max(0.0);
    speed.ln().abs() <= reference.ln().abs() + allowance
}

/// How much further (in `|ln speed|`) than [`SPEED_RANK_MARGIN`] a plan's speed may stray from
/// the first plan's per share of the distinctive windows that it plays whole beyond the first
/// plan's: a summary far shorter than its windows must trade one for the other, and keeping the
/// figures is the method's promise. *Measured here*: cmu_salsa_10 at 0.25x (76 frames at 30
/// fps, windows spanning 142) had kept a plan of no window at 1.01 (by the plan's estimate) over
/// one of 40 of its 54 at 1.27 (finished: windows intact 0.00 -> 0.74, joint speed 1.09 ->
/// 1.23, largest step 2.83 -> 0.95 of the source's at 30 fps); the pirouette at 0.5x, whose
/// plan of 17 of 24 windows at 1.38 lost to one of 14 at 0.85 (see [`SPEED_RANK_MARGIN`]),
/// still does (3 windows allow 0.04 more). No 0.5x or 2x result of the quality bench changed.
const WINDOWS_SPEED_ALLOWANCE: f64 = 0.3;

/// Share of the distinctive windows played whole (issue 4's goal for summaries) that a plan
/// reaches to rank above every plan that does not, whatever its speed: keeping the figures is
/// the method's promise, and a summary that holds them and little else plays them at their own
/// speed but livelier on average than the clip. *Measured here* (the quality bench's short
/// pieces, 0.5x): the first 5 s of cmu_martial_04, whose windows fill 72 of the 76 frames, had
/// been summarized by a plan that kept one of its two window runs (windows intact 0.04, joint
/// speed 0.93) over one that kept both (0.96, 1.28); no other result changed.
const INTACT_GOAL: f64 = 0.95;

/// Default [`ContentConfig::speed_goal`]. *Measured here* (`mosum eval`, joint speed over the
/// source's, before -> after): at 2x cmu_martial_04 0.56 -> 0.68, test_mocapbank 0.62 -> 0.68,
/// Boxing_Toes 1.07 -> 1.01; at 0.5x cmu_05_20_daz 1.62 -> 1.53 (distinctive windows intact
/// 1.00 -> 0.98), Boxing_Toes 0.87 -> 0.97, test_mocapbank 1.74 -> 1.65; no other clip of the
/// test data moved by more than 0.03. Where the distinctive windows themselves cover half the
/// clip (ballet: 554 of 1,057 frames) nothing is left to give up.
pub const SPEED_GOAL: f64 = 0.05;

/// How far, as shares of the distinctive window length, an expansion's loops may run into the
/// distinctive windows' spans when no loop in common material keeps the speed (see
/// [`PlanConfig::loop_overlap_secs`]), one stage each, measured in this order until one plays
/// within the goal. Below 1, so no window replays whole; and a window whose replayed part is
/// followed, after the loop's seam, by frames like its own (a good cut matches about a
/// transition window, 1/3 s, on both sides) plays as a near-copy: the rest of the window must
/// be longer than that. *Measured here* (`mosum eval`, 2x, joint speed over the source's):
/// ballet 0.86 -> 1.04 (a quarter), cmu_05_20_daz 0.63 -> 0.77 (half), cmu_martial_04 0.91 ->
/// 1.00 and cmu_salsa_10 0-5 s 0.70 -> 0.93 (0.6), windows intact, coverage 1.00; at 0.6 one
/// of ballet's windows played twice (the first stage is kept there), and at three quarters
/// cmu_salsa_10 0-5 s played its windows 1.28 times each.
const LOOP_OVERLAP_SHARES: [f64; 3] = [0.25, 0.5, 0.6];

/// `plan` with four times its cut percentile, 0.6 of its shortest run and at least 4 replays.
fn looser_config(plan: &PlanConfig) -> PlanConfig {
    PlanConfig {
        cost_percentile: (plan.cost_percentile * 4.0).min(100.0),
        min_run_secs: plan.min_run_secs * 0.6,
        max_replays: plan.max_replays.max(4),
        ..plan.clone()
    }
}

/// `plan` with loops running `share` of a distinctive window into the protected segments'
/// edges, none shorter than a window (a window that holds a whole loop plays in no pass). With
/// `long_runs` every run is a window long too, which keeps a stretch without good cut points
/// from looping on less than twice a window (the fallback loop's rule, see `plan::expand`).
fn overlap_config(
    plan: &PlanConfig,
    config: &ContentConfig,
    share: f64,
    long_runs: bool,
) -> PlanConfig {
    let window = config.distinctive.window_secs;
    let min_run_secs = if long_runs { plan.min_run_secs.max(window) } else { plan.min_run_secs };
    PlanConfig {
        loop_overlap_secs: share * window,
        min_run_secs,
        min_loop_secs: window,
        ..plan.clone()
    }
}

/// A polished or rendered plan: the motion, its contacts and the polish's statistics.
type Finished = (Motion, Contacts, Option<PatchStats>);

/// Range of [`PlanConfig::speed_target`] that a plan is drawn again with when its seams moved
/// its played speed off its estimate (see `retime_content`).
const AIM_RANGE: (f64, f64) = (0.75, 1.33);

/// Mean joint speed of `result` over `source`'s ([`mean_joint_speed`], the plan's own measure
/// of played speed: world positions, frame to frame, averaged over the joints and frames); 1
/// where the source does not move.
fn played_speed(source: &Motion, result: &Motion, body: &BodyFrame) -> f64 {
    let speed =
        |m: &Motion| mean_joint_speed(&JointPositions::compute(m), body, m.frame_time_secs());
    match (speed(source), speed(result)) {
        (Some(s), Some(r)) if s > 0.0 => r / s,
        _ => 1.0,
    }
}

/// Least improvement of the played speed (distance from 1) for which a plan with less
/// protection replaces one with more.
const SPEED_STEP: f64 = 0.02;

/// How many of `windows` (frames of a `frames`-frame source) `plan` plays whole: every frame of
/// the window, in order, on consecutive output frames outside the blends of its seams (a cut
/// straight onto a protected piece blends over its first frames: *measured here*, cmu/002_05 at
/// 0.5x counted 83 of 87 windows by the time map alone, and 73 were intact).
fn windows_played_whole(plan: &Plan, windows: &[SourceWindow], frames: usize) -> usize {
    let times = plan.time_map();
    let mut blended = vec![false; times.len()];
    for seam in plan.seams() {
        blended[seam.start.min(times.len())..seam.end.min(times.len())].fill(true);
    }
    // run[f]: the longest run of consecutive source frames f, f + 1, ... played on consecutive
    // output frames.
    let mut run = vec![0usize; frames + 1];
    let times = times.times();
    let whole = |i: usize| {
        let t = times[i];
        (t.fract() == 0.0 && !blended[i]).then_some(t as usize).filter(|&f| f < frames)
    };
    let mut i = times.len();
    let mut length = 0usize;
    let mut next: Option<usize> = None;
    while i > 0 {
        i -= 1;
        match whole(i) {
            Some(f) => {
                length = if next == Some(f + 1) { length + 1 } else { 1 };
                run[f] = run[f].max(length);
                next = Some(f);
            }
            None => {
                length = 0;
                next = None;
            }
        }
    }
    windows
        .iter()
        .filter(|w| w.start_frame < frames && run[w.start_frame] >= w.end_frame - w.start_frame)
        .count()
}

/// [`plan::plan`] of `input` to `target` frames, `None` where no plan can be drawn (no cut
/// points, a target too short for the protection, a table too large).
fn feasible_plan(
    input: &PlanInput<'_>,
    target: usize,
    config: &PlanConfig,
) -> Result<Option<Plan>, RetimeError> {
    match plan::plan(input, target, config) {
        Ok(plan) => Ok(Some(plan)),
        Err(
            plan::PlanError::Infeasible { .. }
            | plan::PlanError::TooShort { .. }
            | plan::PlanError::TooLarge { .. },
        ) => Ok(None),
        Err(error) => Err(error.into()),
    }
}

/// Re-planning with less protection for speed (see [`ContentConfig::speed_goal`]).
struct SpeedRelax<'a> {
    input: PlanInput<'a>,
    target: usize,
    windows: &'a [SourceWindow],
    goal: f64,
}

impl SpeedRelax<'_> {
    /// Plans `target` with each of `tiers` (protections, most first) at each of `configs`, and
    /// moves from (`plan`, `protected`) to a plan whose played speed lies nearer 1 by at least
    /// [`SPEED_STEP`] and that plays at least as many distinctive windows whole as `plan`; stops
    /// once within the goal. Protection that fills the target with the clip's liveliest stretch
    /// (or leaves only calm material to repeat) plays faster or slower on average than the
    /// source: the parts outside the distinctive windows go first.
    fn run(
        &self,
        mut plan: Plan,
        mut protected: Vec<ScoredRange>,
        tiers: &[Vec<ScoredRange>],
        configs: &[&PlanConfig],
    ) -> Result<(Plan, Vec<ScoredRange>, Option<PlanConfig>), RetimeError> {
        let frames = self.input.motion.num_frames();
        let mut adopted = None;
        let whole = windows_played_whole(&plan, self.windows, frames);
        let first = configs.first().copied();
        let tries = tiers.iter().flat_map(|ranges| configs.iter().map(move |&c| (ranges, c)));
        for (ranges, plan_config) in tries {
            if ranges.is_empty() || (*ranges == protected && Some(plan_config) == first) {
                continue;
            }
            let input = PlanInput { protected: ranges, ..self.input };
            let Some(tried) = feasible_plan(&input, self.target, plan_config)? else { continue };
            if self.improves(&plan, &tried, whole) {
                plan = tried;
                protected = ranges.clone();
                adopted = Some(plan_config.clone());
                if self.reached(&plan) {
                    break;
                }
            }
        }
        Ok((plan, protected, adopted))
    }

    /// Moves from (`plan`, `protected`) to the plan that `make` draws for the target with each
    /// of `tiers` protected (another shape of plan: the common phrases replayed alike, or two
    /// excerpts), by the same rule as [`SpeedRelax::run`].
    fn alternative(
        &self,
        mut plan: Plan,
        mut protected: Vec<ScoredRange>,
        tiers: [Vec<ScoredRange>; 2],
        make: impl Fn(&PlanInput<'_>, usize) -> Result<Plan, plan::PlanError>,
    ) -> Result<(Plan, Vec<ScoredRange>), RetimeError> {
        let whole = windows_played_whole(&plan, self.windows, self.input.motion.num_frames());
        for ranges in tiers {
            let input = PlanInput { protected: &ranges, ..self.input };
            let tried = match make(&input, self.target) {
                Ok(tried) => tried,
                Err(plan::PlanError::Infeasible { .. } | plan::PlanError::TooShort { .. }) => {
                    continue;
                }
                Err(error) => return Err(error.into()),
            };
            if tried.time_map().len() == self.target && self.improves(&plan, &tried, whole) {
                plan = tried;
                protected = ranges;
                if self.reached(&plan) {
                    break;
                }
            }
        }
        Ok((plan, protected))
    }

    /// For an expansion that plays off the goal after [`SpeedRelax::run`]: plans with `tier`
    /// (the distinctive windows' spans) whose loops run into the edges of those spans
    /// (`PlanConfig::loop_overlap_secs`, at each of `configs`), where a figure's lead-in or
    /// follow-through is often livelier than the common material between figures; no window
    /// replays whole, and no loop is shorter than a window (a window that holds a whole loop
    /// plays in no pass). Those that [`SpeedRelax::improves`] on `plan` and are not in `others`
    /// yet join them, each a stage of the speed check's: with runs a window long first
    /// (session 11's plans), then with loops a window long only. The seams' blends move the
    /// played speed by up to 0.16 either way here, so these plans are not adopted by their
    /// estimate: the speed check finishes and measures them, a stage only while none before it
    /// plays within the goal.
    fn edge_plans(
        &self,
        plan: &Plan,
        tier: &[ScoredRange],
        configs: &[&PlanConfig],
        content: &ContentConfig,
        others: &mut Vec<OtherPlan>,
    ) -> Result<(), RetimeError> {
        let frames = self.input.motion.num_frames();
        let whole = windows_played_whole(plan, self.windows, frames);
        let stages = LOOP_OVERLAP_SHARES.len();
        let tried = [true, false].into_iter().flat_map(|long_runs| {
            LOOP_OVERLAP_SHARES.iter().enumerate().flat_map(move |(index, share)| {
                let stage = index + if long_runs { 0 } else { stages };
                configs.iter().map(move |c| (stage, overlap_config(c, content, *share, long_runs)))
            })
        });
        let input = PlanInput { protected: tier, ..self.input };
        for (stage, overlapping) in tried {
            let Some(other) = feasible_plan(&input, self.target, &overlapping)? else { continue };
            let times = other.time_map();
            let known = others.iter().any(|o| o.plan.time_map() == times);
            if !known && self.improves(plan, &other, whole) {
                let relaxed = format!(
                    "loops into the edges of the distinctive windows (up to {:.2} s): played \
                     speed {:.2} instead of {:.2}",
                    overlapping.loop_overlap_secs, other.played_speed, plan.played_speed
                );
                others.push(OtherPlan { plan: other, protected: tier.to_vec(), relaxed, stage });
            }
        }
        Ok(())
    }

    /// Whether `tried` plays nearer the source's speed than `plan` by at least [`SPEED_STEP`]
    /// and at least `whole` distinctive windows whole.
    fn improves(&self, plan: &Plan, tried: &Plan, whole: usize) -> bool {
        let frames = self.input.motion.num_frames();
        (tried.played_speed - 1.0).abs() + SPEED_STEP < (plan.played_speed - 1.0).abs()
            && windows_played_whole(tried, self.windows, frames) >= whole
    }

    /// Whether `plan` plays within the goal of the source's speed.
    fn reached(&self, plan: &Plan) -> bool {
        (plan.played_speed - 1.0).abs() <= self.goal
    }
}

/// Converts user ranges (input frames or seconds) to frames of the analysed motion.
fn user_ranges(ranges: &[UserRange], input_fps: f64, fps: f64, frames: usize) -> Vec<Range<usize>> {
    ranges
        .iter()
        .map(|r| {
            let input = r.to_frames(input_fps);
            let scale = fps / input_fps;
            let start = ((input.start as f64 * scale).floor() as usize).min(frames);
            let end = ((input.end as f64 * scale).ceil() as usize).min(frames);
            start..end
        })
        .filter(|r| r.start < r.end)
        .collect()
}

/// Per output frame, how much of the polished features to take: 1 within `radius` frames of a
/// seam, fading to 0 over another `radius`, and 0 on frames that show a protected source frame.
fn polish_weights(
    plan: &Plan,
    times: &TimeMap,
    protected: &[ScoredRange],
    radius: usize,
) -> Vec<f32> {
    let n = times.len();
    let mut weights = vec![0.0f32; n];
    for seam in plan.seams() {
        let (start, end) = (seam.start.saturating_sub(radius), (seam.end + radius).min(n));
        let fade = radius.max(1) as f32;
        for (frame, weight) in weights.iter_mut().enumerate() {
            let distance = if frame < start {
                start - frame
            } else if frame >= end {
                frame + 1 - end
            } else {
                0
            };
            let w = (1.0 - distance as f32 / fade).clamp(0.0, 1.0);
            let smooth = w * w * (3.0 - 2.0 * w);
            *weight = weight.max(smooth);
        }
    }
    // Fade to zero towards protected frames instead of stepping, so no frame pair jumps between
    // polished and unpolished features.
    let is_protected: Vec<bool> = times
        .times()
        .iter()
        .map(|&t| {
            let frame = t.round() as usize;
            protected.iter().any(|p| p.range.contains(&frame))
        })
        .collect();
    let fade = radius.max(1) as f32;
    for (weight, d) in weights.iter_mut().zip(distance_to_marked(&is_protected)) {
        // Whole frame counts (or infinity): exact in f32.
        let w = (d as f32 / fade).clamp(0.0, 1.0);
        *weight = weight.min(w * w * (3.0 - 2.0 * w));
    }
    weights
}

/// Blends each seam of the planned features (Kovar et al. 2002, section 4 of algorithms.md):
/// over the cut's `blend_frames` output frames, from the continuation of the piece before the cut
/// (source frames `from + 1, from + 2, ...`) to the piece after it, with weight
/// `2t^3 - 3t^2 + 1` on the continuation; or, for a cut into a protected piece or a loop's last
/// pass, over its `blend_before_frames` before it (see [`plan::Cut`]). `planned`: (output
/// frames, channels), row-major.
fn crossfade_seams(planned: &mut [f32], source: MatrixRef<'_>, plan: &Plan) {
    let cols = source.cols();
    if cols == 0 {
        return;
    }
    let frames = planned.len() / cols;
    let mut continuation = vec![0.0f32; cols];
    for cut in &plan.cuts {
        // Before the cut: from the piece before it to the lead-in of the (protected) piece
        // after it, source frames `to - length, ..., to - 1`, weight `3t^2 - 2t^3` on the lead-in.
        let before = cut.blend_before_frames;
        for k in 0..before {
            let frame = cut.output_frame - before + k;
            let t = (k + 1) as f32 / (before + 1) as f32;
            let weight = t * t * (3.0 - 2.0 * t);
            source.interpolate_into((cut.to + k) as f64 - before as f64, &mut continuation);
            let row = &mut planned[frame * cols..(frame + 1) * cols];
            for (value, &c) in row.iter_mut().zip(&continuation) {
                *value += (c - *value) * weight;
            }
        }
        if cut.blend_frames == 0 {
            continue;
        }
        let length = cut.blend_frames.max(1);
        for k in 0..length {
            let frame = cut.output_frame + k;
            if frame >= frames {
                break;
            }
            let t = k as f32 / length as f32;
            let weight = 2.0 * t * t * t - 3.0 * t * t + 1.0;
            source.interpolate_into((cut.from + 1 + k) as f64, &mut continuation);
            let row = &mut planned[frame * cols..(frame + 1) * cols];
            for (value, &c) in row.iter_mut().zip(&continuation) {
                *value += (c - *value) * weight;
            }
        }
    }
}

/// `plan` of `motion` (at the synthesis rate, `features` its encoding) rendered in pose space
/// ([`plan::render`]: seams blended, the root's path drift-corrected for in-place clips), with
/// the source's contacts at each output frame's source time.
pub(crate) fn rendered_plan(
    motion: &Motion,
    features: &FeatureMatrix,
    plan: &Plan,
) -> Result<(Motion, Contacts), RetimeError> {
    let rendered = plan::render(plan, motion, &features.meta().body)?;
    let source_contacts = decode_contacts(features);
    let times = plan.time_map();
    let frames = motion.num_frames();
    let mut labels = Vec::with_capacity(times.len() * source_contacts.num_feet());
    for &time in times.times() {
        let frame = (time.round() as usize).min(frames.saturating_sub(1));
        labels.extend_from_slice(source_contacts.frame(frame));
    }
    let contacts = Contacts::from_labels(times.len(), source_contacts.num_feet(), labels)
        .ok_or(RetimeError::Internal("contact labels shape"))?;
    Ok((rendered, contacts))
}

/// The features of `plan` (over `features`, the source's at the synthesis rate): its source
/// frames with every seam crossfaded ([`crossfade_seams`]), then polished by nearest-patch
/// search and blend with `polish` within its seam radius of every seam, fading out towards
/// frames that show a `protected` source frame (which keep the plan's features). Shape
/// (`plan.target_frames`, channels).
pub(crate) fn polished_plan(
    features: &FeatureMatrix,
    plan: &Plan,
    protected: &[ScoredRange],
    polish: &PolishConfig,
) -> Result<(FeatureMatrix, PatchStats), RetimeError> {
    let times = plan.time_map();
    let source = MatrixRef::new(features.data(), features.num_channels())
        .ok_or(RetimeError::Internal("feature matrix shape"))?;
    let mut planned = times.apply(source);
    crossfade_seams(&mut planned, source, plan);
    let initial = MatrixRef::new(&planned, features.num_channels())
        .ok_or(RetimeError::Internal("plan matrix shape"))?;
    let polish_config = PatchConfig {
        patch_size: polish.patch_size,
        alpha: polish.alpha,
        iterations_per_level: polish.iterations,
        search: SearchMode::default(),
        keep_ends: false,
        ..PatchConfig::default()
    };
    let refined = patch::refine(source, initial, times.times(), &polish_config, &mut |_| {})?;
    let radius = (polish.seam_radius_secs / features.meta().frame_time_secs).round() as usize;
    let weights = polish_weights(plan, &times, protected, radius);
    let cols = features.num_channels();
    for (frame, &w) in weights.iter().enumerate() {
        if w > 0.0 {
            let row = frame * cols..(frame + 1) * cols;
            for (m, &r) in planned[row.clone()].iter_mut().zip(&refined.data[row]) {
                *m += (r - *m) * w;
            }
        }
    }
    Ok((features.with_data(times.len(), planned)?, refined.stats))
}

/// The first content plan: `attempts` (protections, each with its plan settings, most
/// protected first) planned a few at a time and taken in order until one keeps every protected
/// frame, each ranked (see [`PlanRank`]) against the best so far; `protected` is the full
/// protection, whose frames above `top` (the highest tier's priority) and above
/// [`UNIQUE_PRIORITY`] a plan is counted against. Returns the best plan, its protection, its
/// settings, and the reasons the attempts before it fell short (each once), or
/// [`RetimeError::NoPlan`] with every reason when none planned.
fn first_plan(
    input: &PlanInput<'_>,
    attempts: &[(&[ScoredRange], &PlanConfig)],
    protected: &[ScoredRange],
    top: f32,
    windows: &[SourceWindow],
    target: usize,
    large: bool,
) -> Result<(Plan, Vec<ScoredRange>, PlanConfig, Vec<String>), RetimeError> {
    let frames = input.motion.num_frames();
    // A plan that had to drop protected frames is kept only if no looser protection does better:
    // kept frames of the top tier first, then of the unique segments.
    let kept_in = |plan: &Plan, low: f32, high: f32| -> usize {
        plan.segments
            .iter()
            .filter(|s| s.score >= low && s.score < high && s.fate == plan::SegmentFate::Kept)
            .map(|s| s.range.len())
            .sum()
    };
    let unique_kept = |plan: &Plan| -> (usize, usize) {
        (kept_in(plan, top, f32::INFINITY), kept_in(plan, UNIQUE_PRIORITY, top))
    };
    // Plans are ranked by the distinctive windows' goal, their speed, the windows they play
    // whole, then by protected frames (see `PlanRank`).
    let mut reference: Option<(f64, usize)> = None;
    let mut rank = |plan: &Plan| -> PlanRank {
        let whole = windows_played_whole(plan, windows, frames);
        let (first_speed, first_whole) = *reference.get_or_insert((plan.played_speed, whole));
        let gained = whole.saturating_sub(first_whole) as f64 / windows.len().max(1) as f64;
        let calm = calm_beside(plan.played_speed, first_speed, gained);
        let intact = whole as f64 >= INTACT_GOAL * windows.len() as f64;
        (intact, calm, whole, unique_kept(plan))
    };
    let total_in = |low: f32, high: f32| -> usize {
        protected.iter().filter(|r| r.score >= low && r.score < high).map(|r| r.range.len()).sum()
    };
    let unique_total = (total_in(top, f32::INFINITY), total_in(UNIQUE_PRIORITY, top));
    let mut best: Option<Best> = None;
    let mut failures = Vec::new();
    // The failures up to the kept plan's own: what later attempts, which it beat, fell short
    // of does not describe the result (cmu/01_03 0-12 s at 2x listed "0 of 218 protected
    // frames kept" of a last resort it beat, its plan keeping 179).
    let mut given_up = 0;
    // Each attempt is at least one summary table of (source frames x target) cells, and a
    // summary that drops and restores segments builds several: above LARGE_PLAN_CELLS only the
    // whole-run attempts at the default cut points and the last resort are tried (a 20,000-frame
    // clip at 120 fps, 5,000 x 2,500 cells, took 30 s with the nine attempts of that time).
    let last = attempts.len() - 1;
    // An expansion that none of them can plan (a clip of a few seconds whose loops cannot land
    // on the target within the speed slack) tries them again with loops chosen to fill it
    // (`PlanConfig::fill_loops`) before the clip goes to patch synthesis.
    let filled: Vec<PlanConfig> = if target > frames {
        attempts.iter().map(|(_, c)| PlanConfig { fill_loops: true, ..(*c).clone() }).collect()
    } else {
        Vec::new()
    };
    let filled_attempts: Vec<(&[ScoredRange], &PlanConfig)> =
        attempts.iter().zip(&filled).map(|(&(ranges, _), c)| (ranges, c)).collect();
    let phases = [attempts, filled_attempts.as_slice()];
    let attempts: Vec<(usize, &(&[ScoredRange], &PlanConfig))> = phases
        .iter()
        .enumerate()
        .flat_map(|(phase, list)| {
            list.iter()
                .enumerate()
                .filter(|&(index, _)| !large || [0, 2, last].contains(&index))
                .map(move |(_, attempt)| (phase, attempt))
        })
        .collect();
    // Each attempt is planned on its own, a few at a time (`take_in_order`), and taken in order;
    // one at a time above LARGE_PLAN_CELLS, where each holds a summary table of its own (the
    // 100,000-frame summary at 30 fps peaked at 818 MiB with two at a time, 741 MiB without).
    let at_once = if large { 1 } else { pool_width() };
    let make = |&(_, &(ranges, plan_config)): &(usize, &(&[ScoredRange], &PlanConfig))| {
        plan::plan(&PlanInput { protected: ranges, ..*input }, target, plan_config)
    };
    // The attempts with `fill_loops` only while no other found a plan.
    let wanted = |best: &Option<Best>, &(phase, _): &(usize, _)| phase == 0 || best.is_none();
    take_in_order(
        &attempts,
        at_once,
        &mut best,
        wanted,
        make,
        |best, &(_, &(ranges, config)), planned| {
            match planned {
                Ok(plan) => {
                    let kept = unique_kept(&plan);
                    let ranked = rank(&plan);
                    let better = best.as_ref().is_none_or(|(_, _, b, _)| ranked > *b);
                    if better {
                        *best = Some((plan, ranges.to_vec(), ranked, config));
                        given_up = failures.len();
                    }
                    if kept >= unique_total {
                        return Ok(ControlFlow::Break(()));
                    }
                    failures.push(format!(
                        "{} of {} protected frames kept",
                        kept.0 + kept.1,
                        unique_total.0 + unique_total.1
                    ));
                    if better {
                        given_up = failures.len();
                    }
                }
                Err(
                    error @ (plan::PlanError::Infeasible { .. }
                    | plan::PlanError::TooShort { .. }
                    | plan::PlanError::TooLarge { .. }),
                ) => {
                    failures.push(error.to_string());
                }
                Err(error) => return Err(RetimeError::from(error)),
            }
            Ok(ControlFlow::Continue(()))
        },
    )?;
    if best.is_some() {
        failures.truncate(given_up);
    }
    // The same reason from several attempts is said once.
    let mut reasons: Vec<String> = Vec::new();
    for failure in failures {
        if !reasons.contains(&failure) {
            reasons.push(failure);
        }
    }
    let Some((plan, protected, _, config)) = best else {
        return Err(RetimeError::NoPlan(reasons.join("; ")));
    };
    Ok((plan, protected, config.clone(), reasons))
}

/// Runs the content-aware method on `motion` (already at the synthesis rate) to `target`
/// frames. `input_fps` is the frame rate of the user's file, for `--keep`/`--drop` in frames.
pub(crate) fn retime_content(
    motion: &Motion,
    features: &FeatureMatrix,
    target: usize,
    input_fps: f64,
    config: &ContentConfig,
    codebook: Option<&Codebook>,
    progress: &mut dyn FnMut(Progress),
) -> Result<ContentResult, RetimeError> {
    let fps = motion.fps();
    let frames = motion.num_frames();
    progress(Progress { stage: "analysis", fraction: 0.0 });
    let timeline = analyze(motion, &config.analysis, codebook)?;
    let windows: Vec<SourceWindow> = if config.protect_distinctive {
        distinctive_windows(motion, &config.distinctive)?
    } else {
        Vec::new()
    };
    let follow_through = (config.follow_through_secs.max(0.0) * fps).round() as usize;
    let protected = protected_ranges(&timeline, &windows, follow_through, None);
    let chunked_protected =
        protected_ranges(&timeline, &windows, follow_through, Some(fps.round() as usize));
    let keep = user_ranges(&config.keep, input_fps, fps, frames);
    let drop = user_ranges(&config.drop, input_fps, fps, frames);
    progress(Progress { stage: "plan", fraction: 0.3 });
    let body = &features.meta().body;
    // Every plan below is of this motion and body: they share its transition cost tables.
    let costs = CostTables::default();
    let input = PlanInput {
        motion,
        uniqueness: &timeline.scores,
        protected: &protected,
        keep: &keep,
        drop: &drop,
        body,
        costs: Some(&costs),
    };
    // Relax step by step rather than fail: all protections, then only the highest tier (the
    // distinctive windows, or the unique segments when there are none), then subsets of the
    // distinctive windows that fit, each at the default and at looser cut points, then none; a
    // clip whose cut points allow no plan at all is synthesized by patches instead.
    let top = if protected.iter().any(|r| r.score >= DISTINCTIVE_PRIORITY) {
        DISTINCTIVE_PRIORITY
    } else {
        UNIQUE_PRIORITY
    };
    let unique_only: Vec<ScoredRange> =
        protected.iter().filter(|r| r.score >= top).cloned().collect();
    let chunked_unique_only: Vec<ScoredRange> =
        chunked_protected.iter().filter(|r| r.score >= top).cloned().collect();
    // Looser cut points (more candidates, shorter runs) before giving up a unique segment.
    let loose = PlanConfig {
        cost_percentile: (config.plan.cost_percentile * 2.0).min(100.0),
        min_run_secs: config.plan.min_run_secs * 0.6,
        ..config.plan.clone()
    };
    // Subsets of the distinctive windows that fit the summary with room to spare for the
    // transitions between them, for when the whole top tier does not fit.
    let large = frames.saturating_mul(target) > LARGE_PLAN_CELLS && target < frames;
    let gap = config.plan.frames(fps).blend_min;
    let mut budgeted: Vec<Vec<ScoredRange>> = Vec::new();
    if target < frames && !large {
        let budgets = WINDOW_BUDGETS.iter().map(|share| (target as f64 * share) as usize);
        let subsets = budgets
            .flat_map(|budget| {
                [(budget, Greedy::Alone), (budget, Greedy::Ratio), (budget, Greedy::Densest)]
            })
            .filter_map(|(budget, greedy)| windows_within(&windows, frames, budget, gap, greedy));
        // The greedy variants and budgets often agree: each subset is planned once.
        for subset in subsets {
            if !budgeted.contains(&subset) {
                budgeted.push(subset);
            }
        }
    }
    let mut attempts: Vec<(&[ScoredRange], &PlanConfig)> = vec![
        (&protected, &config.plan),
        (&chunked_protected, &config.plan),
        (&unique_only, &config.plan),
        (&chunked_unique_only, &config.plan),
    ];
    attempts.extend(budgeted.iter().map(|ranges| (ranges.as_slice(), &config.plan)));
    attempts.extend([
        (protected.as_slice(), &loose),
        (chunked_protected.as_slice(), &loose),
        (unique_only.as_slice(), &loose),
        (chunked_unique_only.as_slice(), &loose),
    ]);
    attempts.extend(budgeted.iter().map(|ranges| (ranges.as_slice(), &loose)));
    // An expansion whose common material holds no loop (the protection leaves too little of it)
    // may loop into the edges of the protected segments and then of the distinctive windows'
    // spans (see `LOOP_OVERLAP_SHARES`) before it gives up the protection: the plan without
    // any replays the windows with the rest. *Measured here*: the pirouette at 2x (common
    // material 0.47 s and 0.73 s at the ends) played each of its windows 1.67 times with the
    // last resort; see the README's *Speed of content fits*.
    let windows_tier = protect::windows_only(&windows, frames);
    let overlapping: Vec<PlanConfig> = if target > frames {
        let looser = looser_config(&config.plan);
        LOOP_OVERLAP_SHARES
            .iter()
            .flat_map(|share| {
                [&config.plan, &loose, &looser].map(|c| overlap_config(c, config, *share, false))
            })
            .collect()
    } else {
        Vec::new()
    };
    for overlap in &overlapping {
        attempts.extend([(protected.as_slice(), overlap), (windows_tier.as_slice(), overlap)]);
    }
    attempts.push((&[], &config.plan));
    let (mut plan, mut protected, first_config, mut failures) =
        first_plan(&input, &attempts, &protected, top, &windows, target, large)?;
    let mut other_plans = Vec::new();
    // The settings `plan` was drawn with by `plan::plan`; `None` once another shape replaced it.
    let mut drawn_with = Some(first_config.clone());
    if config.speed_goal > 0.0 && (plan.played_speed - 1.0).abs() > config.speed_goal && !large {
        let windows_only = windows_tier.clone();
        let chunked_windows_only = protect::chunked_windows_only(&windows, frames, fps);
        let tiers = [
            protected.clone(),
            unique_only,
            chunked_unique_only,
            windows_only,
            chunked_windows_only,
        ];
        // And, for a plan that plays too slowly, much looser ones (four times the cut
        // percentile, more replays), which can loop the livelier common material: *measured
        // here*, ballet's first 12 s at 2x played at 0.72 of its speed with the other two, 0.85
        // with these. Not for one that plays too fast: its seams' blends add motion that the
        // plan's played speed does not count (cmu/01_01's first 11 s at 2x: planned 1.12 ->
        // 1.03, played 1.12 -> 1.30, coverage 1.00 -> 0.94).
        let looser = looser_config(&config.plan);
        let configs: &[&PlanConfig] = if plan.played_speed < 1.0 {
            &[&config.plan, &loose, &looser]
        } else {
            &[&config.plan, &loose]
        };
        let before = plan.played_speed;
        let relaxed = SpeedRelax { input, target, windows: &windows, goal: config.speed_goal };
        let adopted;
        (plan, protected, adopted) = relaxed.run(plan, protected, &tiers, configs)?;
        if let Some(adopted) = adopted {
            drawn_with = Some(adopted);
        }
        if plan.played_speed != before {
            failures.push(format!(
                "protection outside the distinctive windows given up: played speed {:.2} \
                 instead of {before:.2}",
                plan.played_speed
            ));
        }
        // An expansion still off may loop into the edges of the distinctive windows' spans
        // (see `SpeedRelax::edge_plans`). Not where the speed check will not run (the plan
        // table exceeds `SPEED_PLAN_MAX_CELLS`): they would be drawn for nothing.
        let measured = frames.saturating_mul(target) <= SPEED_PLAN_MAX_CELLS;
        if target > frames && measured && (plan.played_speed - 1.0).abs() > config.speed_goal {
            relaxed.edge_plans(&plan, &windows_tier, configs, config, &mut other_plans)?;
        }
    }
    // A plan still off after the relax tries another shape, first with its protection, then
    // with the distinctive windows only. An expansion whose every loop lies in calm (or lively)
    // common material replays its common phrases, each alike (in a row, or in rounds of a run
    // that closes cheaply), the protected ones once
    // (`plan::phrase_repeats`); a summary tries two excerpts joined by one cut that hold the
    // protected frames (`plan::two_excerpts`: the summary's speed balance finds only plans on
    // the lower convex hull of cost against speed, a calm fill or a lively one). *Measured
    // here*: see the README's *Speed of content fits*.
    if config.speed_goal > 0.0
        && target != frames
        && !large
        && (plan.played_speed - 1.0).abs() > config.speed_goal
    {
        type Shape = fn(&PlanInput<'_>, usize, &PlanConfig) -> Result<Plan, plan::PlanError>;
        let (shape, what): (Shape, &str) = if target > frames {
            (plan::phrase_repeats, "common phrases replayed alike")
        } else {
            (plan::two_excerpts, "two excerpts holding the distinctive windows")
        };
        let before = plan.played_speed;
        let relaxed = SpeedRelax { input, target, windows: &windows, goal: config.speed_goal };
        let tiers = [protected.clone(), windows_tier.clone()];
        let make = |input: &PlanInput<'_>, target: usize| shape(input, target, &config.plan);
        (plan, protected) = relaxed.alternative(plan, protected, tiers, make)?;
        if plan.played_speed != before {
            drawn_with = None;
            failures.push(format!(
                "{what} for speed: played speed {:.2} instead of {before:.2}",
                plan.played_speed
            ));
        }
    }
    if plan.time_map().len() != target {
        return Err(RetimeError::Internal("the plan missed the target length"));
    }
    progress(Progress { stage: "polish", fraction: 0.5 });
    let finish = |plan: &Plan, protected: &[ScoredRange]| -> Result<Finished, RetimeError> {
        if config.polish.enabled {
            let (features, stats) = polished_plan(features, plan, protected, &config.polish)?;
            Ok((decode(&features)?, decode_contacts(&features), Some(stats)))
        } else {
            let (rendered, contacts) = rendered_plan(motion, features, plan)?;
            Ok((rendered, contacts, None))
        }
    };
    let (mut result, mut contacts, mut polish) = finish(&plan, &protected)?;
    // The seams' blends (and the polish) add motion to a plan, or take it away, that its
    // estimate does not count. A result still off is planned again aiming as far the other
    // way as its seams moved it, with the same protection and settings, and kept when it plays
    // nearer the source's speed with as many distinctive windows whole.
    let calibrate = config.speed_goal > 0.0
        && target != frames
        && frames.saturating_mul(target) <= SPEED_PLAN_MAX_CELLS;
    if let Some(drawn_with) = drawn_with.filter(|_| calibrate) {
        let played = played_speed(motion, &result, body);
        let factor = played / plan.played_speed;
        let aim = (drawn_with.speed_target / factor).clamp(AIM_RANGE.0, AIM_RANGE.1);
        if (played - 1.0).abs() > config.speed_goal
            && factor.is_finite()
            && (aim - drawn_with.speed_target).abs() > SPEED_STEP
        {
            let aimed = PlanConfig { speed_target: aim, ..drawn_with };
            let other =
                feasible_plan(&PlanInput { protected: &protected, ..input }, target, &aimed)?;
            let whole = windows_played_whole(&plan, &windows, frames);
            let other = other.filter(|o| {
                o.time_map() != plan.time_map()
                    && o.time_map().len() == target
                    && windows_played_whole(o, &windows, frames) >= whole
            });
            if let Some(other) = other {
                let (motion_2, contacts_2, polish_2) = finish(&other, &protected)?;
                let played_2 = played_speed(motion, &motion_2, body);
                if (played_2 - 1.0).abs() + SPEED_STEP < (played - 1.0).abs() {
                    failures.push(format!(
                        "planned again aiming at {aim:.2} of the source's speed (the seams \
                         played the plan at {factor:.2} of its estimate): played speed \
                         {played_2:.2} instead of {played:.2}"
                    ));
                    (plan, result, contacts, polish) = (other, motion_2, contacts_2, polish_2);
                }
            }
        }
    }
    let times = plan.time_map();
    progress(Progress { stage: "clean-up", fraction: 0.9 });
    let scale = input_fps / fps;
    let unique: Vec<_> =
        timeline.segments.iter().filter(|s| s.kind == SegmentLabel::Unique).collect();
    let outcomes: Vec<ProtectedOutcome> = unique
        .iter()
        .map(|s| ProtectedOutcome {
            frames: (s.start_frame as f64 * scale).round() as usize
                ..(s.end_frame as f64 * scale).round() as usize,
            score: s.score,
            kept: false,
            played: 0.0,
        })
        .collect();
    let unique_frames: Vec<Range<usize>> =
        unique.iter().map(|s| s.start_frame..s.end_frame).collect();
    let report = ContentReport {
        unique_segments: kept_by(&outcomes, &unique_frames, &plan),
        distinctive_windows: windows.len(),
        relaxed: failures,
        plan,
        polish,
        unique_frames,
    };
    Ok(ContentResult { motion: result, contacts, time_map: times, report, other_plans })
}

#[cfg(test)]
mod tests {
    use super::calm_beside;

    #[test]
    fn speeds_rank_as_factors_so_a_slow_first_plan_is_as_far_off_as_a_fast_one() {
        // cmu_05_20_daz at 0.33x: the windows' plans (1.73) beside a first plan at 0.45.
        assert!(calm_beside(1.73, 0.45, 0.0));
        assert!(!calm_beside(0.40, 0.45, 0.0), "slower still by more than the margin");
        // pirouette at 0.5x: 17 of 24 windows at 1.38 beside a first plan of 14 at 0.85.
        assert!(!calm_beside(1.38, 0.85, 3.0 / 24.0));
        assert!(calm_beside(0.95, 1.0, 0.0));
        assert!(!calm_beside(2.0, 1.0, 0.0));
    }

    #[test]
    fn a_plan_holding_many_more_windows_may_stray_further_in_speed() {
        // cmu_salsa_10 at 0.25x: 40 of 54 windows at 1.27 beside a first plan of none at 1.01.
        assert!(!calm_beside(1.27, 1.01, 0.0));
        assert!(calm_beside(1.27, 1.01, 40.0 / 54.0));
        // Fewer windows than the first plan buy nothing.
        assert!(!calm_beside(1.27, 1.01, -0.5));
    }
}
