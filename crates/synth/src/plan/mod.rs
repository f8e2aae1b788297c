//! The exact-length planner (section 5 of docs/algorithms.md): a plan of source pieces whose
//! played lengths sum to exactly N frames, keeping every unique segment intact and played once
//! and shortening or repeating only common material; then [`render`] plays and blends it.
//!
//! - [`cost`]: transition costs and good cut points (Kovar, Gleicher, Pighin, Motion Graphs,
//!   SIGGRAPH 2002);
//! - `summarize`: the summary DP over (source frame, output frames so far) with forward jumps
//!   (cf. Bennett and McMillan, Computational Time-Lapse Video, SIGGRAPH 2007);
//! - `expand`: loops over common material and how often each plays, a bounded knapsack (video
//!   textures, Schodl et al., SIGGRAPH 2000);
//! - `slack`: the at most +-5 % speed change of common stretches that lands exactly on N;
//! - `blend`: rendering, alignment at the seams and the blend across them;
//! - [`segments`] and [`user`]: protected segments, `--keep` / `--drop` overrides.
//!
//! Units: the planner works in the motion's own frames (the lead passes the same ~30 fps motion
//! that the analysis saw; every duration in [`PlanConfig`] is in seconds and converted at the
//! motion's rate). Lengths in costs are in body heights.

mod balance;
mod blend;
mod chain;
mod config;
pub mod cost;
mod excerpts;
mod expand;
mod phrases;
pub mod segments;
mod slack;
mod summarize;
#[cfg(test)]
mod tests;
pub mod user;

use std::ops::Range;

use mosum_features::body::{rotate_plane, wrap_angle};
use mosum_features::{BodyFrame, FeatureError};
use mosum_motion::{Motion, MotionError, world_positions_all};
use serde::{Deserialize, Serialize};

pub use blend::render;
pub use config::{PlanConfig, PlanConfigError, PlanWeights};
pub use cost::{Candidate, CostTables, TransitionCosts, aligned_distance};
pub use segments::{SegmentFate, SegmentOrigin, SegmentOutcome};
pub use user::{UserRange, UserRangeError};

use crate::cleanup::measure::{
    TRAVEL_SMOOTH_SECS, half_window, max_distance, mean_point, moving_average,
};
use crate::cleanup::stats::{MotionKind, classify};
use crate::timemap::TimeMap;
use config::FrameSettings;
use cost::PointClouds;
use segments::Protection;

/// A source range with a uniqueness score (higher = more unique).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScoredRange {
    /// Source frames.
    pub range: Range<usize>,
    /// Score; segments with lower scores are dropped first when the target is too short.
    pub score: f32,
}

/// What the planner needs besides the target length.
#[derive(Clone, Copy, Debug)]
pub struct PlanInput<'a> {
    /// The motion, at its own frame rate (the planner counts in its frames).
    pub motion: &'a Motion,
    /// Per-frame uniqueness, any scale (rescaled to 0..1 inside); shape (num_frames,), or empty
    /// for all zero.
    pub uniqueness: &'a [f32],
    /// Unique segments that must play intact and once (frames).
    pub protected: &'a [ScoredRange],
    /// User `--keep` ranges (frames): protected, never dropped for length.
    pub keep: &'a [Range<usize>],
    /// User `--drop` ranges (frames): never played, even inside a unique segment.
    pub drop: &'a [Range<usize>],
    /// Up axis and body height of the motion.
    pub body: &'a BodyFrame,
    /// Transition cost tables shared by the plans of this motion and body (never of another:
    /// they would plan with that clip's costs); `None` computes them for each plan.
    pub costs: Option<&'a CostTables>,
}

impl<'a> PlanInput<'a> {
    /// `motion` with nothing unique, protected, kept or dropped: a plan of its material alone.
    pub fn bare(motion: &'a Motion, body: &'a BodyFrame) -> PlanInput<'a> {
        PlanInput {
            motion,
            uniqueness: &[],
            protected: &[],
            keep: &[],
            drop: &[],
            body,
            costs: None,
        }
    }
}

/// Whether the plan shortens or lengthens the clip.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanKind {
    /// Order kept, common material cut.
    Summary,
    /// The whole clip once in order, common loops replayed.
    Expansion,
}

/// One stretch of the output: source frames played at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// Source frames it plays from.
    pub source: Range<usize>,
    /// Source time (fractional frame) of its first output frame.
    pub start_time: f64,
    /// Source frames per output frame: 1 on protected pieces, 1 +- slack on common ones.
    pub speed: f64,
    /// Output frames it plays.
    pub frames: usize,
    /// Output frame of its first frame.
    pub output_start: usize,
    /// Whether it lies in a protected segment.
    pub protected: bool,
    /// Output frames at its start blended from the previous piece (0 unless a cut precedes it).
    pub blend_in_frames: usize,
}

/// A jump in source time between two consecutive pieces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cut {
    /// Output frame where the later piece starts.
    pub output_frame: usize,
    /// Last source frame played before the cut.
    pub from: usize,
    /// First source frame played after it.
    pub to: usize,
    /// Transition cost between frames `from + 1` and `to`, body heights squared.
    pub cost: f64,
    /// The cost over the cut threshold (1 = as good as the threshold).
    pub normalized_cost: f64,
    /// Output frames blended after the cut.
    pub blend_frames: usize,
    /// Output frames blended before the cut, towards the lead-in of the later piece (source
    /// frames `to - blend_before_frames ..to`): used instead of `blend_frames` when the later
    /// piece is protected, or starts the last pass of a loop, so that its first frames play
    /// exactly as in the source.
    pub blend_before_frames: usize,
}

/// Settings that [`render`] takes from the plan, in frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderSettings {
    /// Sigma of the low-pass drift correction, output frames (0: off).
    pub drift_sigma_frames: f64,
    /// In-place threshold, body heights (see [`PlanConfig::in_place_range`]).
    pub in_place_range: f64,
}

/// An exact-length plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// Summary or expansion.
    pub kind: PlanKind,
    /// Frames of the source.
    pub source_frames: usize,
    /// Frames of the output; the pieces' `frames` sum to it.
    pub target_frames: usize,
    /// The pieces, in output order.
    pub pieces: Vec<Piece>,
    /// The cuts, in output order.
    pub cuts: Vec<Cut>,
    /// Every protected segment and whether it was kept.
    pub segments: Vec<SegmentOutcome>,
    /// Set when the target could not hold every protected segment.
    pub message: Option<String>,
    /// Speed of the common pieces (source frames per output frame).
    pub common_speed: f64,
    /// Expansions: the replay cap that was used (the config's, or higher for large factors).
    pub replay_cap: usize,
    /// Mean joint speed of the source frames the plan plays (each as often as it plays) over
    /// the whole source's: 1 when the speed balance (`PlanConfig::speed_tolerance`) succeeded.
    pub played_speed: f64,
    /// The cut threshold, body heights squared.
    pub cost_threshold: f64,
    /// Settings for [`render`].
    pub render: RenderSettings,
}

impl Plan {
    /// Source time of every output frame; length exactly `target_frames`. Times are fractional
    /// where the speed is not 1, and stay within each piece's source range.
    pub fn time_map(&self) -> TimeMap {
        let mut times = Vec::with_capacity(self.target_frames);
        for piece in &self.pieces {
            let last = piece.source.end.saturating_sub(1) as f64;
            times.extend(
                (0..piece.frames).map(|j| (piece.start_time + j as f64 * piece.speed).min(last)),
            );
        }
        TimeMap::new(times)
    }

    /// Output frames blended across each cut (before and after it).
    pub fn seams(&self) -> Vec<Range<usize>> {
        self.cuts
            .iter()
            .map(|c| c.output_frame - c.blend_before_frames..c.output_frame + c.blend_frames)
            .collect()
    }
}

/// Why no plan or rendering could be made.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A setting is out of range.
    #[error(transparent)]
    Config(#[from] PlanConfigError),
    /// An input has the wrong length.
    #[error("{what}: expected {expected} values, found {found}")]
    Shape {
        /// Which input.
        what: &'static str,
        /// Length expected.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// The motion is too short to plan (fewer than two runs of the minimum length).
    #[error("the motion has {frames} frames; planning needs at least {needed}")]
    TooShort {
        /// Frames of the motion.
        frames: usize,
        /// Frames needed.
        needed: usize,
    },
    /// A `--keep` range overlaps a `--drop` range.
    #[error("--keep {}-{} overlaps --drop {}-{}", keep.start, keep.end, drop.start, drop.end)]
    KeepDropOverlap {
        /// The keep range.
        keep: Range<usize>,
        /// The drop range.
        drop: Range<usize>,
    },
    /// No plan of this length exists under the constraints.
    #[error("no plan of {target} frames: {reason}")]
    Infeasible {
        /// Target frames.
        target: usize,
        /// Why.
        reason: String,
    },
    /// The summary DP table would be too large.
    #[error("summary table of {cells} cells exceeds the limit of {limit}")]
    TooLarge {
        /// Cells needed.
        cells: usize,
        /// `max_dp_cells`.
        limit: usize,
    },
    /// Rendering built an invalid motion.
    #[error("rendering")]
    Motion(#[from] MotionError),
    /// Foot detection failed while rendering.
    #[error("rendering")]
    Features(#[from] FeatureError),
}

/// Everything the summary and expansion steps share, per frame (num_frames,).
pub(crate) struct Context {
    pub(crate) num_frames: usize,
    pub(crate) fps: f64,
    pub(crate) frames: FrameSettings,
    pub(crate) costs: TransitionCosts,
    /// Uniqueness rescaled to 0..1.
    pub(crate) uniqueness: Vec<f64>,
    /// Root floor position, body heights.
    pub(crate) stage: Vec<[f64; 2]>,
    /// Root heading about up, radians (0 where the root has none).
    pub(crate) heading: Vec<f64>,
    /// The source's floor range (centre and furthest root distance, body heights) when the clip
    /// stays in place; `None` for locomotion.
    pub(crate) floor: Option<([f64; 2], f64)>,
    /// Mean joint speed over its clip mean, minus 1.
    pub(crate) energy: Vec<f64>,
    /// The joint point clouds the costs were computed from.
    pub(crate) clouds: PointClouds,
    /// Transition costs computed directly where the table is a coarse grid ([`Context::cut_cost`]),
    /// by (from, to) frame, up to [`MAX_CACHED_CUT_COSTS`]: the speed balance plans a long
    /// clip's summary up to 15 times over the same landings.
    cut_costs: std::sync::Mutex<std::collections::HashMap<(u32, u32), f32>>,
}

/// Most directly computed transition costs a [`Context`] remembers (about 30 MB).
const MAX_CACHED_CUT_COSTS: usize = 2_000_000;

impl Context {
    fn new(input: &PlanInput<'_>, config: &PlanConfig) -> Result<Context, PlanError> {
        let motion = input.motion;
        let num_frames = motion.num_frames();
        let frames = config.frames(motion.fps());
        let needed = 2 * frames.min_run;
        if num_frames < needed {
            return Err(PlanError::TooShort { frames: num_frames, needed });
        }
        if !input.uniqueness.is_empty() && input.uniqueness.len() != num_frames {
            return Err(PlanError::Shape {
                what: "uniqueness",
                expected: num_frames,
                found: input.uniqueness.len(),
            });
        }
        let world = world_positions_all(motion);
        let joints = motion.num_joints();
        let clouds = PointClouds::new(&world, joints, input.body);
        let window = frames.window;
        let costs = TransitionCosts::compute_shared(
            &clouds,
            window,
            config.max_cost_frames,
            config.cost_percentile,
            window,
            input.costs,
        );
        let scale = 1.0 / input.body.body_height;
        let stage: Vec<[f64; 2]> = (0..num_frames)
            .map(|f| input.body.plane(motion.root_position(f)).map(|x| x * scale))
            .collect();
        let heading =
            (0..num_frames).map(|f| input.body.heading(motion.rotation(f, 0)).unwrap_or(0.0));
        let energy = energy(&world, joints, num_frames);
        drop(world);
        Ok(Context {
            num_frames,
            fps: motion.fps(),
            frames,
            costs,
            uniqueness: rescale(input.uniqueness, num_frames),
            floor: floor_range(&stage, motion.frame_time_secs()),
            stage,
            heading: heading.collect(),
            energy,
            clouds,
            cut_costs: Default::default(),
        })
    }

    /// The same clip restricted to frames `range` (frame 0 of the result is `range.start`),
    /// with transition costs of its own: on a clip longer than `max_cost_frames` the costs of
    /// the whole clip lie on a coarse grid, those of a short span at every frame. Uniqueness,
    /// stage and energy keep the whole clip's scale.
    pub(crate) fn span(&self, range: Range<usize>, config: &PlanConfig) -> Context {
        let clouds = self.clouds.slice(range.clone());
        let costs = costs_from_clouds(&clouds, self.fps, config);
        Context {
            num_frames: clouds.num_frames(),
            fps: self.fps,
            frames: self.frames,
            costs,
            uniqueness: self.uniqueness[range.clone()].to_vec(),
            stage: self.stage[range.clone()].to_vec(),
            heading: self.heading[range.clone()].to_vec(),
            floor: self.floor,
            energy: self.energy[range].to_vec(),
            clouds,
            cut_costs: Default::default(),
        }
    }

    /// Transition cost between frames `a` and `b`, body heights squared: from the table where
    /// it has every frame, computed directly where the table is a coarse grid (long clips).
    pub(crate) fn cut_cost(&self, a: usize, b: usize) -> f32 {
        if self.costs.stride() == 1 {
            return self.costs.cost(a, b);
        }
        let key = (a as u32, b as u32);
        let mut cache = self.cut_costs.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(&cost) = cache.get(&key) {
            return cost;
        }
        let cost = self.clouds.window_distance(a, b, self.frames.window) as f32;
        if cache.len() < MAX_CACHED_CUT_COSTS {
            cache.insert(key, cost);
        }
        cost
    }

    /// How far, squared, a replay of `play` leaves the source's floor range when the seam puts
    /// frame `landing` where frame `continues` would have been (turned by their heading
    /// difference, moved onto its floor spot): the largest excess over the range's radius,
    /// body heights squared, over at most [`EXCURSION_SAMPLES`] frames of `play`. 0 for
    /// locomotion, whose range is its path.
    pub(crate) fn excursion(&self, landing: usize, continues: usize, play: Range<usize>) -> f64 {
        let Some((centre, radius)) = self.floor else { return 0.0 };
        let last = self.num_frames - 1;
        let (landing, continues) = (landing.min(last), continues.min(last));
        let turn = wrap_angle(self.heading[continues] - self.heading[landing]);
        let (from, to) = (self.stage[landing], self.stage[continues]);
        let play = play.start.min(last)..play.end.min(self.num_frames);
        let step = play.len().div_ceil(EXCURSION_SAMPLES).max(1);
        play.step_by(step)
            .map(|f| {
                let p = self.stage[f];
                let [u, v] = rotate_plane([p[0] - from[0], p[1] - from[1]], turn);
                let placed = [to[0] + u, to[1] + v];
                let out = (placed[0] - centre[0]).hypot(placed[1] - centre[1]) - radius;
                out.max(0.0).powi(2)
            })
            .fold(0.0, f64::max)
    }

    /// Squared floor distance, body heights squared, between the root at `a` and at `b`.
    pub(crate) fn stage_distance(&self, a: usize, b: usize) -> f64 {
        let (p, q) = (self.stage[a.min(self.num_frames - 1)], self.stage[b]);
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
    }
}

/// Frames of a replay that [`Context::excursion`] looks at.
const EXCURSION_SAMPLES: usize = 64;

/// Centre and furthest distance of the floor path `stage` (body heights) when it stays in
/// place by the clean-up's rule (see `cleanup::stats::classify`), else `None`.
fn floor_range(stage: &[[f64; 2]], frame_time_secs: f64) -> Option<([f64; 2], f64)> {
    let smooth = moving_average(stage, half_window(TRAVEL_SMOOTH_SECS, frame_time_secs));
    if classify(&smooth, frame_time_secs, 1.0) != MotionKind::InPlace || stage.is_empty() {
        return None;
    }
    let centre = mean_point(stage);
    Some((centre, max_distance(stage, centre)))
}

/// The transition costs of `motion` as [`plan`] computes them: windows of `window_secs`,
/// threshold at `cost_percentile`, candidates at least one window apart.
pub fn transition_costs(motion: &Motion, body: &BodyFrame, config: &PlanConfig) -> TransitionCosts {
    let world = world_positions_all(motion);
    let clouds = PointClouds::new(&world, motion.num_joints(), body);
    costs_from_clouds(&clouds, motion.fps(), config)
}

fn costs_from_clouds(clouds: &PointClouds, fps: f64, config: &PlanConfig) -> TransitionCosts {
    let window = config.frames(fps).window;
    TransitionCosts::compute(clouds, window, config.max_cost_frames, config.cost_percentile, window)
}

/// Scores rescaled to 0..1 (min to max; all zero when constant or empty).
fn rescale(scores: &[f32], num_frames: usize) -> Vec<f64> {
    let finite = scores.iter().copied().filter(|s| s.is_finite());
    let (low, high) =
        finite.fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), s| (l.min(s), h.max(s)));
    if scores.is_empty() || high - low <= 0.0 {
        return vec![0.0; num_frames];
    }
    let span = f64::from(high - low);
    scores.iter().map(|&s| if s.is_finite() { f64::from(s - low) / span } else { 0.0 }).collect()
}

/// Per frame, mean joint speed over the clip's mean joint speed, minus 1.
fn energy(world: &[mosum_motion::DVec3], joints: usize, num_frames: usize) -> Vec<f64> {
    let speed: Vec<f64> = (0..num_frames)
        .map(|f| {
            let g = (f + 1).min(num_frames - 1);
            let h = if g == f { f.saturating_sub(1) } else { f };
            let (a, b) =
                (&world[h * joints..(h + 1) * joints], &world[g * joints..(g + 1) * joints]);
            a.iter().zip(b).map(|(p, q)| (*p - *q).length()).sum::<f64>() / joints.max(1) as f64
        })
        .collect();
    let mean = speed.iter().sum::<f64>() / num_frames.max(1) as f64;
    speed.iter().map(|s| if mean > 0.0 { s / mean - 1.0 } else { 0.0 }).collect()
}

/// Plans `target_frames` output frames of `input.motion`: a summary when the target is below
/// the playable source length, else an expansion.
pub fn plan(
    input: &PlanInput<'_>,
    target_frames: usize,
    config: &PlanConfig,
) -> Result<Plan, PlanError> {
    let context = checked_context(input, target_frames, config)?;
    let mut protection =
        Protection::new(context.num_frames, input.protected, input.keep, input.drop)?;
    let playable = protection.user_drop.iter().filter(|d| !**d).count();
    let (kind, route, replay_cap) = if target_frames < playable {
        let route =
            summarize::summarize_dropping(&context, &mut protection, target_frames, config)?;
        (PlanKind::Summary, route, 0)
    } else {
        let (route, cap) = expand::expand(&context, &protection, target_frames, config)?;
        (PlanKind::Expansion, route, cap)
    };
    finish(&context, protection, kind, &route, replay_cap, target_frames, config)
}

/// An expansion of `input` (nothing protected, kept or dropped is honoured) to `target_frames`
/// that always exists for a clip of a few frames or more: the clip once, then one loop replayed
/// (see the `chain` module); for when [`plan`] finds none, as the start of patch synthesis.
pub fn loop_chain(
    input: &PlanInput<'_>,
    target_frames: usize,
    config: &PlanConfig,
) -> Result<Plan, PlanError> {
    let context = checked_context(input, target_frames, config)?;
    if target_frames < context.num_frames {
        return Err(PlanError::Infeasible {
            target: target_frames,
            reason: "a loop chain only lengthens".into(),
        });
    }
    let protection = Protection::new(context.num_frames, &[], &[], &[])?;
    let route = chain::chain(&context, target_frames, config.weights.excursion)?;
    finish(&context, protection, PlanKind::Expansion, &route, 0, target_frames, config)
}

/// An expansion of `input` to `target_frames` that plays every phrase of the clip (1-3 s)
/// the same whole number of times or once more, each phrase's replays in a row or, where a run
/// of phrases closes at a cheap jump, the run's replays in rounds (see the `phrases` module); a phrase with a protected or kept frame plays once, and `--drop` ranges
/// are not supported (an error). For the patch speed check, and for content expansions whose
/// loops all lie in calm material (or lively material): the result plays slower or faster
/// than the clip.
pub fn phrase_repeats(
    input: &PlanInput<'_>,
    target_frames: usize,
    config: &PlanConfig,
) -> Result<Plan, PlanError> {
    let (context, protection) = undropped(input, target_frames, config, "phrase repeats")?;
    let mask = protection.protected_mask();
    let route = phrases::phrases(&context, target_frames, config.weights.excursion, &mask)?;
    finish(&context, protection, PlanKind::Expansion, &route, 0, target_frames, config)
}

/// A summary of `input` to `target_frames`: one or two excerpts of the clip joined by one
/// cut, chosen for the played speed, that hold every protected and kept frame (see the
/// `excerpts` module; `--drop` ranges are not supported, an error); for the patch speed check
/// and content summaries, where the summary plan's speed balance cannot reach the clip's speed.
pub fn two_excerpts(
    input: &PlanInput<'_>,
    target_frames: usize,
    config: &PlanConfig,
) -> Result<Plan, PlanError> {
    let (context, protection) = undropped(input, target_frames, config, "excerpts")?;
    let mask = protection.protected_mask();
    let route = excerpts::two_excerpts(&context, target_frames, &mask)?;
    finish(&context, protection, PlanKind::Summary, &route, 0, target_frames, config)
}

/// The context and protection (protected and kept ranges) of a plan shape that cannot drop
/// ranges, `what`: an error when `input` has `--drop` ranges.
fn undropped(
    input: &PlanInput<'_>,
    target_frames: usize,
    config: &PlanConfig,
    what: &str,
) -> Result<(Context, Protection), PlanError> {
    let context = checked_context(input, target_frames, config)?;
    if !input.drop.is_empty() {
        return Err(PlanError::Infeasible {
            target: target_frames,
            reason: format!("{what} do not drop ranges"),
        });
    }
    let protection = Protection::new(context.num_frames, input.protected, input.keep, &[])?;
    Ok((context, protection))
}

/// The context of a plan of `target_frames` frames, after checking the settings and the target.
fn checked_context(
    input: &PlanInput<'_>,
    target_frames: usize,
    config: &PlanConfig,
) -> Result<Context, PlanError> {
    config.validate()?;
    if target_frames == 0 {
        return Err(PlanError::Infeasible { target: 0, reason: "the target is empty".into() });
    }
    Context::new(input, config)
}

/// The plan of `route`: its pieces at exact length, cuts, speed and what became of `protection`.
fn finish(
    context: &Context,
    protection: Protection,
    kind: PlanKind,
    route: &summarize::Route,
    replay_cap: usize,
    target_frames: usize,
    config: &PlanConfig,
) -> Result<Plan, PlanError> {
    let protected = protection.protected_mask();
    let played_speed = 1.0 + balance::played_energy(&context.energy, route);
    let built = slack::build(context, route, &protected, target_frames, config)?;
    Ok(Plan {
        kind,
        source_frames: context.num_frames,
        target_frames,
        pieces: built.pieces,
        cuts: built.cuts,
        message: protection.message(target_frames, context.fps),
        segments: protection.segments,
        common_speed: built.common_speed,
        replay_cap,
        played_speed,
        cost_threshold: f64::from(context.costs.threshold()),
        render: RenderSettings {
            drift_sigma_frames: config.drift_correction_secs * context.fps,
            in_place_range: config.in_place_range,
        },
    })
}
