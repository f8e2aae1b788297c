//! Settings of the exact-length planner (section 5 of docs/algorithms.md): transition window,
//! cut-point threshold, run lengths, speed slack, replay caps, blend lengths and cost weights.
//!
//! Durations are in seconds and turned into frames at the motion's own rate, so the defaults
//! give the published values at 30 fps (window k = 10 frames, runs of at least 15 frames,
//! blends of 10..30 frames).

use serde::{Deserialize, Serialize};

/// Weights of the terms that the summary DP and the loop selection add up. Transition costs
/// enter divided by the cut threshold (the `cost_percentile` value), so 1 means "a cut as good
/// as the threshold".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanWeights {
    /// Weight of the normalized transition cost of a cut.
    pub transition: f64,
    /// Fixed cost of every cut (fewer seams are better).
    pub seam: f64,
    /// Cost per skipped frame of uniqueness 1 (the score is rescaled to 0..1 first).
    pub uniqueness: f64,
    /// Cost of one skip, times the skipped duration in seconds squared: spreads the cuts over
    /// the clip instead of removing one long stretch.
    pub skip_secs_squared: f64,
    /// Cost of a cut per squared body height that the root's floor position differs between
    /// the frame after the cut's start and its landing frame (the drift a seam introduces).
    pub stage: f64,
    /// In-place clips: cost of a loop per squared body height that its replay, turned and
    /// moved as the seam places it, leaves the source's floor range (the furthest root distance
    /// from the mean floor position). A loop whose ends differ in heading replays turned: a walk
    /// out and back, looped from the way back into the way out, replays walking off the stage.
    pub excursion: f64,
    /// Summaries: cost per played common frame of (joint speed / mean joint speed - 1), so the
    /// padding is calm common material rather than the most energetic.
    pub calm: f64,
    /// Cost per frame of speed slack used (|played source frames - output frames|).
    pub slack: f64,
}

impl Default for PlanWeights {
    fn default() -> Self {
        PlanWeights {
            transition: 1.0,
            seam: 2.0,
            uniqueness: 1.0,
            skip_secs_squared: 0.1,
            stage: 10.0,
            excursion: 20.0,
            calm: 0.05,
            slack: 0.1,
        }
    }
}

/// Settings of [`crate::plan::plan`] and [`crate::plan::render`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanConfig {
    /// Transition window k in seconds (Kovar et al.: k = fps / 3, i.e. 1/3 s).
    pub window_secs: f64,
    /// Good cut points are local minima of the cost below this percentile (0..=100) of all
    /// off-diagonal costs.
    pub cost_percentile: f64,
    /// Every played run, and every loop, lasts at least this long, seconds.
    pub min_run_secs: f64,
    /// Largest relative speed change of common stretches used to land on the exact length
    /// (0.05: speeds within 0.95..=1.05). Unique stretches always play at speed 1.
    pub max_speed_slack: f64,
    /// Expansions: every loop lasts at least this long too, seconds (below `min_run_secs` it
    /// changes nothing). A stretch of common material without a good cut point gets a loop of
    /// at least 1 s, twice `min_run_secs` and this. Default 1: a 1 s window (as the metrics
    /// and the distinctive windows count them) around a shorter loop plays whole in none of
    /// its passes. *Measured here* (2x content, before -> after): formats/Jackson coverage
    /// 0.971 -> 1.000; seconds 10-20 of formats/Boxing_Toes replayed a 0.57 s loop 17 times
    /// (coverage 0.996, joint speed 0.93) and now plays 1 s loops (1.000, 0.99); cmu/01_03
    /// 24-36 s largest step 1.29 -> 1.00 of the source's; formats/A_test 11-22 s speed 0.93 ->
    /// 1.00; cmu_salsa_10, whose shorter loops had cheap cuts, joint speed 1.00 -> 1.06 and
    /// jerk 1.7 -> 2.2x the source's.
    pub min_loop_secs: f64,
    /// Expansions: when the loops found cannot land on the target within the speed slack
    /// (a clip of a few seconds has one or two, and the cheapest one's length rarely fits),
    /// plan again with, in each stretch that no loop may leave, the cheapest loop whose replays
    /// alone can, whatever its cost. Off by default; the content method turns it on when no
    /// other plan of a clip exists.
    pub fill_loops: bool,
    /// Expansions: how often one loop may be replayed. Raised automatically (and reported) when
    /// the target cannot be reached otherwise, e.g. for 10x.
    pub max_replays: usize,
    /// Expansions: how far a loop may run into a protected segment of the analysis from either
    /// of its ends, seconds (0: loops lie in common material only; `--keep` ranges never
    /// replay). The segment's edge replays, never the segment whole: at most
    /// `loop_overlap_secs` of it and never all but its middle frame. For
    /// protected distinctive windows of w seconds, any overlap below w replays no window whole
    /// (a loop holds less than w seconds of the merged windows it touches).
    pub loop_overlap_secs: f64,
    /// Shortest blend across a seam, seconds.
    pub blend_min_secs: f64,
    /// Longest blend across a seam, seconds.
    pub blend_max_secs: f64,
    /// Blend length rule: a seam whose windows differ by an RMS distance of d body heights is
    /// blended over d / this many seconds (clamped to the min and max). Body heights per second.
    pub blend_mismatch_per_sec: f64,
    /// Width (Gaussian sigma, seconds) of the low-pass drift correction of the rendered root
    /// path; 0 turns it off. Only applied to in-place clips (see `in_place_range`).
    pub drift_correction_secs: f64,
    /// A clip whose root stays within this many body heights of its mean floor position is
    /// treated as in place: the rendered path is pulled back towards the source's. Clips that
    /// travel further keep the seams' continuous path (their travel per second).
    pub in_place_range: f64,
    /// The all-pairs cost is computed on a grid of at most this many frames (stride 1 below it);
    /// cut points of longer clips lie on the grid.
    pub max_cost_frames: usize,
    /// Largest summary DP table (source frames x output frames) allowed.
    pub max_dp_cells: usize,
    /// Speed balance (see `balance`): the replays of an expansion, or the common frames a
    /// summary plays, are chosen so that the mean joint speed of the frames played stays within
    /// this share of the source's (0.03: within 3 %) where the cut points allow; 0 turns the
    /// balance off. Summaries are balanced once their protection is settled and only when their
    /// table has at most 4 M cells: each balanced summary costs up to 15 tables (a 20,000-frame
    /// summary took 76 s).
    pub speed_tolerance: f64,
    /// The played speed, over the source's, that the speed balance aims at (1: the source's).
    /// The content method sets it off 1 to make up for what the seams' blends add or take away,
    /// which the plan's estimate does not count. Within 0.5..=2.
    pub speed_target: f64,
    /// Cost weights.
    pub weights: PlanWeights,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            window_secs: 1.0 / 3.0,
            cost_percentile: 15.0,
            min_run_secs: 0.5,
            max_speed_slack: 0.05,
            min_loop_secs: 1.0,
            fill_loops: false,
            max_replays: 2,
            loop_overlap_secs: 0.0,
            blend_min_secs: 1.0 / 3.0,
            blend_max_secs: 1.0,
            blend_mismatch_per_sec: 0.12,
            drift_correction_secs: 1.0,
            in_place_range: 1.0,
            max_cost_frames: 2000,
            max_dp_cells: 40_000_000,
            speed_tolerance: 0.03,
            speed_target: 1.0,
            weights: PlanWeights::default(),
        }
    }
}

/// A setting of [`PlanConfig`] out of its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("plan config: {field} {reason}")]
pub struct PlanConfigError {
    /// The setting.
    pub field: &'static str,
    /// What is wrong.
    pub reason: String,
}

impl PlanConfig {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), PlanConfigError> {
        let w = &self.weights;
        let positive: [(&'static str, f64); 4] = [
            ("window_secs", self.window_secs),
            ("min_run_secs", self.min_run_secs),
            ("blend_min_secs", self.blend_min_secs),
            ("blend_mismatch_per_sec", self.blend_mismatch_per_sec),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(bad(field, format!("must be positive, got {value}")));
            }
        }
        let non_negative: [(&'static str, f64); 13] = [
            ("speed_tolerance", self.speed_tolerance),
            ("loop_overlap_secs", self.loop_overlap_secs),
            ("drift_correction_secs", self.drift_correction_secs),
            ("in_place_range", self.in_place_range),
            ("weights.transition", w.transition),
            ("weights.seam", w.seam),
            ("weights.uniqueness", w.uniqueness),
            ("weights.skip_secs_squared", w.skip_secs_squared),
            ("weights.stage", w.stage),
            ("weights.excursion", w.excursion),
            ("weights.calm", w.calm),
            ("weights.slack", w.slack),
            ("blend_max_secs", self.blend_max_secs),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(field, format!("must be finite and >= 0, got {value}")));
            }
        }
        if self.blend_max_secs < self.blend_min_secs {
            return Err(bad("blend_max_secs", "must be at least blend_min_secs".into()));
        }
        if !(0.0..=100.0).contains(&self.cost_percentile) {
            return Err(bad(
                "cost_percentile",
                format!("must lie in 0..=100, got {}", self.cost_percentile),
            ));
        }
        if !(0.0..0.5).contains(&self.max_speed_slack) {
            return Err(bad(
                "max_speed_slack",
                format!("must lie in 0..0.5, got {}", self.max_speed_slack),
            ));
        }
        if !(0.5..=2.0).contains(&self.speed_target) {
            return Err(bad(
                "speed_target",
                format!("must lie in 0.5..=2, got {}", self.speed_target),
            ));
        }
        if self.max_replays == 0 {
            return Err(bad("max_replays", "must be at least 1".into()));
        }
        if !(self.min_loop_secs.is_finite() && self.min_loop_secs >= 0.0) {
            return Err(bad(
                "min_loop_secs",
                format!("must be 0 or more, got {}", self.min_loop_secs),
            ));
        }
        if self.max_cost_frames < 16 {
            return Err(bad("max_cost_frames", "must be at least 16".into()));
        }
        if self.max_dp_cells == 0 {
            return Err(bad("max_dp_cells", "must be at least 1".into()));
        }
        Ok(())
    }

    /// The settings in frames at `fps` frames per second.
    pub(crate) fn frames(&self, fps: f64) -> FrameSettings {
        let frames = |secs: f64| ((secs * fps).round() as usize).max(1);
        let blend_min = frames(self.blend_min_secs);
        let min_run = frames(self.min_run_secs).max(2);
        FrameSettings {
            window: frames(self.window_secs),
            min_run,
            min_loop: ((self.min_loop_secs * fps).round() as usize).max(min_run),
            blend_min,
            blend_max: frames(self.blend_max_secs).max(blend_min),
            loop_overlap: (self.loop_overlap_secs * fps).round() as usize,
        }
    }
}

/// Durations of [`PlanConfig`] in frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FrameSettings {
    /// Transition window k.
    pub(crate) window: usize,
    /// Shortest run.
    pub(crate) min_run: usize,
    /// Shortest loop (at least `min_run`).
    pub(crate) min_loop: usize,
    /// Shortest blend.
    pub(crate) blend_min: usize,
    /// Longest blend.
    pub(crate) blend_max: usize,
    /// How far a loop may run into a protected segment (0 allowed).
    pub(crate) loop_overlap: usize,
}

fn bad(field: &'static str, reason: String) -> PlanConfigError {
    PlanConfigError { field, reason }
}
