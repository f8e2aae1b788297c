//! The retiming pipeline shared by every front end: encode the motion, run the chosen method to
//! an exact [`TargetLength`], decode and clean the result, with timings for the report.
//!
//! Frame-level baselines ([`Method::Resample`], [`Method::Seam`]) pick source times and build
//! the result from the source frames directly. Synthesis ([`Method::Patch`]) runs on features at
//! about [`SYNTHESIS_FPS`] (inputs above [`MAX_NATIVE_FPS`] are resampled first), decodes, and is
//! resampled back to exactly the requested number of frames at the input's own frame time.
//!
//! - `post`: after synthesis, the result back at the input's frame time and cleaned up;
//! - `plans`: the plans and patch syntheses the patch method starts from or tries for speed;
//! - `checked`: the patch and content methods' speed checks over the finished candidates.

use std::time::Instant;

use mosum_analysis::{AnalysisError, Codebook};
use mosum_features::{
    ContactConfig, Contacts, EncodeConfig, FeatureError, FeatureMatrix, decode, decode_contacts,
    encode,
};
use mosum_motion::resample::resample_to_frame_time;
use mosum_motion::{Motion, MotionError};
use serde::{Deserialize, Serialize};

use crate::cleanup::{CleanupConfig, CleanupError, CleanupReport, SourceStats};
use crate::content::{ContentConfig, ContentReport, PolishConfig, retime_content};
use crate::ends;
use crate::matrix::MatrixRef;
use crate::patch::{self, PatchConfig, PatchError, PatchStats};
use crate::plan::{self, CostTables, PlanError};
use crate::reference;
use crate::resample;
use crate::seam::{self, SeamConfig};
use crate::speed_check::SpeedCheck;
use crate::target::{TargetError, TargetLength};
use crate::timemap::{TimeMap, apply_to_motion};

mod checked;
mod plans;
mod post;

use checked::{content_checked, speed_checked};
pub(crate) use plans::SPEED_PLAN_MAX_CELLS;
use plans::{planned_times, synthesize_patch};
use post::{Finished, Post};

/// Frame rate that synthesis runs at, frames per second.
pub const SYNTHESIS_FPS: f64 = 30.0;
/// Inputs at or below this frame rate are synthesized at their own rate.
pub const MAX_NATIVE_FPS: f64 = 40.0;

/// Which method retimes the motion, with its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Method {
    /// Frame removal / duplication spread evenly ([`resample`]).
    Resample,
    /// Seam carving along time ([`seam`]).
    Seam(SeamConfig),
    /// Multi-scale patch synthesis ([`patch`]).
    Patch(PatchConfig),
    /// Content-aware: analysis, exact-length plan, polish ([`crate::content`]); the default.
    Content(Box<ContentConfig>),
}

impl Default for Method {
    fn default() -> Self {
        Method::Content(Box::default())
    }
}

impl Method {
    /// Short name of the method, as the CLI spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Resample => "resample",
            Method::Seam(_) => "seam",
            Method::Patch(_) => "patch",
            Method::Content(_) => "content",
        }
    }
}

/// Everything a retiming needs besides the motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetimeConfig {
    /// The requested length.
    pub target: TargetLength,
    /// The method and its settings.
    pub method: Method,
    /// How the motion is turned into features.
    #[serde(default)]
    pub features: EncodeConfig,
    /// The clean-up after synthesis (feet, floor, translation); frame-level baselines skip it.
    #[serde(default)]
    pub cleanup: CleanupConfig,
    /// Seed of the method's randomness (noisy initializations); reported with every result.
    #[serde(default)]
    pub seed: u64,
    /// The patch polish of an external method's result ([`retime_external`]): its frames are
    /// matched to the clip's patches and blended, as the content method polishes its seams, so
    /// that a learned model's noise does not reach the output (`enabled: false` keeps the raw
    /// result). Not used by the built-in methods.
    #[serde(default)]
    pub external_polish: PolishConfig,
}

impl RetimeConfig {
    /// A configuration with default feature settings and seed 0.
    pub fn new(target: TargetLength, method: Method) -> RetimeConfig {
        RetimeConfig {
            target,
            method,
            features: EncodeConfig::default(),
            cleanup: CleanupConfig::default(),
            seed: 0,
            external_polish: PolishConfig::default(),
        }
    }
}

/// Why a retiming failed.
#[derive(Debug, thiserror::Error)]
pub enum RetimeError {
    /// The target length cannot be met.
    #[error(transparent)]
    Target(#[from] TargetError),
    /// The motion could not be encoded or the result decoded.
    #[error("features")]
    Features(#[from] FeatureError),
    /// Patch synthesis failed.
    #[error("patch synthesis")]
    Patch(#[from] PatchError),
    /// The content analysis failed.
    #[error("analysis")]
    Analysis(#[from] AnalysisError),
    /// The exact-length plan failed.
    #[error("plan")]
    Plan(#[from] PlanError),
    /// The clean-up failed.
    #[error("clean-up")]
    Cleanup(#[from] CleanupError),
    /// The result is not a valid motion.
    #[error("building the result failed")]
    Motion(#[from] MotionError),
    /// No exact-length plan exists for this clip (its cut points allow none).
    #[error("no plan: {0}")]
    NoPlan(String),
    /// An impossible shape (a bug, reported rather than panicking).
    #[error("internal error: {0}")]
    Internal(&'static str),
    /// A synthesizing method from another crate ([`retime_external`]) failed.
    #[error("{method}")]
    External {
        /// The method's name.
        method: String,
        /// What went wrong.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// Wall time of one stage, in seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageTime {
    /// Stage name.
    pub stage: String,
    /// Seconds spent.
    pub secs: f64,
}

/// Where a long retiming stands, for progress bars.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// What is running.
    pub stage: &'static str,
    /// Share of the method's work done, 0..=1.
    pub fraction: f64,
}

/// A retimed motion and how it was made.
#[derive(Clone, Debug)]
pub struct Retimed {
    /// The result: the input's skeleton and frame time, exactly the requested number of frames.
    pub motion: Motion,
    /// For each output frame, the source frame it copies unchanged, if it does.
    pub copies: Vec<Option<usize>>,
    /// For each output frame, the (fractional) source frame it shows or came from.
    pub time_map: TimeMap,
    /// Wall time per stage.
    pub timings: Vec<StageTime>,
    /// Sizes and timings of patch synthesis, when it ran.
    pub patch_stats: Option<PatchStats>,
    /// Frame rate the method ran at.
    pub synthesis_fps: f64,
    /// What the clean-up did, when it ran.
    pub cleanup: Option<CleanupReport>,
    /// The analysis and the plan, for the content-aware method.
    pub content: Option<ContentReport>,
    /// When the chosen method could not run and another was used instead: which, and why.
    pub fallback: Option<String>,
    /// What the patch method's speed check measured and chose, when it ran.
    pub speed_check: Option<SpeedCheck>,
    /// What became of a reference pose the input started with (a T-pose frame before the
    /// motion): `None` when it had none.
    pub reference_pose: Option<ReferencePose>,
}

/// A leading reference pose ([`reference`]): the method worked on the clip with that frame
/// and the settle after it ([`reference::lead_in`]) replaced by the frame after them, and the
/// result got them back as its first frames when it starts with the clip's start (the file then
/// starts as the input does), else left them out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ReferencePose {
    /// How many of the input's first frames are the pose and its settle.
    pub frames: usize,
    /// Whether the result's first frames are the input's.
    pub kept: bool,
}

/// Measures consecutive stages.
struct Stopwatch {
    clock: Instant,
    timings: Vec<StageTime>,
}

impl Stopwatch {
    fn new() -> Stopwatch {
        Stopwatch { clock: Instant::now(), timings: Vec::new() }
    }
    fn lap(&mut self, stage: &str) {
        self.timings
            .push(StageTime { stage: stage.into(), secs: self.clock.elapsed().as_secs_f64() });
        self.clock = Instant::now();
    }
}

/// Retimes `motion` as `config` says, reporting progress through `progress`. `codebook`, when
/// given, weights the content analysis by tf-idf against a corpus. A leading reference pose is
/// set aside on a copy of the clip ([`retime_in_place`] does without the copy).
pub fn retime(
    motion: &Motion,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Retimed, RetimeError> {
    let target = config.target.resolve(motion.num_frames(), motion.frame_time_secs())?;
    around_lead_in(motion, |working| retime_working(working, target, config, codebook, progress))
}

/// Runs `run` on `motion`, or on a copy of it with its lead-in set aside ([`reference::LeadIn`])
/// when it has one, and puts the lead-in back into the result ([`with_reference_pose`]).
fn around_lead_in(
    motion: &Motion,
    run: impl FnOnce(&Motion) -> Result<Retimed, RetimeError>,
) -> Result<Retimed, RetimeError> {
    let Some(lead) = reference::LeadIn::of(motion) else {
        return run(motion);
    };
    let mut working = motion.clone();
    lead.set_aside(&mut working);
    let retimed = run(&working)?;
    Ok(with_reference_pose(retimed, motion, &lead))
}

/// [`retime`] with the clip borrowed mutably: a leading reference pose is set aside in
/// `motion` itself and put back before this returns, instead of on a copy of the whole clip
/// (*measured here*: the copy raised the peak memory of a 100,000-frame summary at 30 fps from
/// 740 to 874 MiB). `motion` is as it was afterwards, whatever the result.
pub fn retime_in_place(
    motion: &mut Motion,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Retimed, RetimeError> {
    let target = config.target.resolve(motion.num_frames(), motion.frame_time_secs())?;
    let Some(lead) = reference::LeadIn::of(motion) else {
        return retime_working(motion, target, config, codebook, progress);
    };
    lead.set_aside(motion);
    let retimed = retime_working(motion, target, config, codebook, progress);
    lead.put_back(motion);
    Ok(with_reference_pose(retimed?, motion, &lead))
}

/// The method of `config` on `motion` (a clip with its lead-in set aside, or none) to `target`
/// frames.
fn retime_working(
    motion: &Motion,
    target: usize,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Retimed, RetimeError> {
    match &config.method {
        Method::Resample => {
            let mut watch = Stopwatch::new();
            let map = resample::frame_map(motion.num_frames(), target);
            watch.lap("method");
            from_time_map(motion, map, target, watch)
        }
        Method::Seam(seam_config) => {
            let mut watch = Stopwatch::new();
            let features = encode(motion, &config.features)?;
            watch.lap("encode");
            let map = seam::frame_map(view(&features)?, target, seam_config);
            watch.lap("method");
            from_time_map(motion, map, target, watch)
        }
        Method::Patch(_) | Method::Content(_) => {
            synthesize(motion, target, config, codebook, progress, None)
        }
    }
}

/// Largest joint rotation difference, radians, at which an output frame counts as a copy of the
/// input's frame for putting a reference pose back: small beside the lead-in's own steps (0.4
/// to 2.8 rad out of the pose), large enough for the clean-up's slowing of a kept foot that
/// slides (*measured here*: cmu_martial_04 at 2x, 6e-3 rad on a foot over its first frames).
const COPY_ANGLE: f64 = 0.01;

/// A result of `motion` retimed with its lead-in `lead` set aside: those frames go back as the
/// result's first frames when the result plays the clip's start, placed as the method placed
/// the frame after them; an output frame counts as a copy of one of them only where it is that
/// input frame exactly (a frame-level method's first frames).
fn with_reference_pose(mut retimed: Retimed, motion: &Motion, lead: &reference::LeadIn) -> Retimed {
    let lead_in = lead.frames;
    for copy in retimed.copies.iter_mut().filter(|c| c.is_some_and(|f| f < lead_in)) {
        *copy = None;
    }
    // The frames go back only where the result holds the working clip's first frames and
    // copies the input's after them, so that the steps from them to the result's next frames
    // are the input's own (put back before any start, a patch expansion's first step grew to
    // 1.2-1.6 times the input's largest).
    let frames = lead_in + (motion.fps() / SYNTHESIS_FPS).ceil().max(1.0) as usize + 1;
    let out = &retimed.motion;
    let copied = |k: usize| {
        k < out.num_frames()
            && k < motion.num_frames()
            && (1..motion.num_joints()).all(|j| {
                out.rotation(k, j).angle_between(lead.working_rotation(motion, k, j)) < COPY_ANGLE
            })
    };
    let starts =
        retimed.time_map.times().first().is_some_and(|&t| t < 0.5) && (0..frames).all(copied);
    if starts {
        let out = &mut retimed.motion;
        for frame in 0..lead_in {
            let (rotation, translation) = (
                lead.working_rotation(motion, frame, 0),
                lead.working_translation(motion, frame, 0),
            );
            // A root the method left where the working clip has it: the input's frame exactly
            // (a frame-level method's first frames), marked as its copy.
            let exact =
                out.rotation(frame, 0) == rotation && out.translation(frame, 0) == translation;
            if exact {
                out.overwrite_frames(frame, &motion.select_frames(&[frame]));
            } else {
                let turn = out.rotation(frame, 0) * rotation.inverse();
                out.set_rotation(frame, 0, turn * motion.rotation(frame, 0));
                let offset = motion.translation(frame, 0) - translation;
                out.set_translation(frame, 0, out.translation(frame, 0) + turn * offset);
                for joint in 1..motion.num_joints() {
                    out.set_rotation(frame, joint, motion.rotation(frame, joint));
                }
                for &joint in motion.translated_joints().iter().skip(1) {
                    out.set_translation(frame, joint, motion.translation(frame, joint));
                }
            }
            if let Some(slot) = retimed.copies.get_mut(frame) {
                *slot = exact.then_some(frame);
            }
        }
    }
    retimed.reference_pose = Some(ReferencePose { frames: lead_in, kept: starts });
    retimed
}

fn view(features: &FeatureMatrix) -> Result<MatrixRef<'_>, RetimeError> {
    MatrixRef::new(features.data(), features.num_channels())
        .ok_or(RetimeError::Internal("feature matrix shape"))
}

/// Builds the result of a frame-level method from its time map.
fn from_time_map(
    motion: &Motion,
    time_map: TimeMap,
    target: usize,
    mut watch: Stopwatch,
) -> Result<Retimed, RetimeError> {
    if time_map.len() != target {
        return Err(RetimeError::Internal("the method missed the target length"));
    }
    let result = apply_to_motion(&time_map, motion)?;
    let copies = time_map
        .times()
        .iter()
        .map(|&t| (t.fract() == 0.0 && (t as usize) < motion.num_frames()).then_some(t as usize))
        .collect();
    watch.lap("build");
    Ok(Retimed {
        motion: result,
        copies,
        time_map,
        timings: watch.timings,
        patch_stats: None,
        synthesis_fps: motion.fps(),
        cleanup: None,
        content: None,
        fallback: None,
        speed_check: None,
        reference_pose: None,
    })
}

/// `count` evenly spaced times over `0..=last` (the first and last included).
fn even_times(count: usize, last: f64) -> TimeMap {
    let step = if count > 1 { last / (count - 1) as f64 } else { 0.0 };
    TimeMap::new((0..count).map(|i| i as f64 * step).collect())
}

/// What a synthesizing method hands back, at the synthesis rate.
#[derive(Clone)]
struct Synthesized {
    motion: Motion,
    contacts: Contacts,
    /// Source time (synthesis-rate frames) of every synthesized frame.
    times: TimeMap,
    /// Per synthesized frame, whether [`ends::Ends::output_times`] may play it faster (see
    /// [`ends::free_frames`]); `None` for results that play no plan.
    free: Option<Vec<bool>>,
    patch_stats: Option<PatchStats>,
    content: Option<ContentReport>,
    fallback: Option<String>,
    speed_check: Option<SpeedCheck>,
}

impl Synthesized {
    /// The patch synthesis `matrix` decoded, played from `times`, with its `stats`.
    fn patched(
        matrix: &FeatureMatrix,
        times: TimeMap,
        stats: PatchStats,
    ) -> Result<Synthesized, RetimeError> {
        Ok(Synthesized {
            motion: decode(matrix)?,
            contacts: decode_contacts(matrix),
            times,
            free: None,
            patch_stats: Some(stats),
            content: None,
            fallback: None,
            speed_check: None,
        })
    }

    /// `motion` and `contacts` played from `plan`'s source times, with `patch_stats` of the
    /// polish that made them, if any.
    fn of_plan(
        motion: Motion,
        contacts: Contacts,
        plan: &plan::Plan,
        patch_stats: Option<PatchStats>,
    ) -> Synthesized {
        Synthesized {
            motion,
            contacts,
            times: plan.time_map(),
            free: Some(ends::free_frames(plan)),
            patch_stats,
            content: None,
            fallback: None,
            speed_check: None,
        }
    }
}

/// The synthesizing methods: resample to the synthesis rate, encode, run the method, bring the
/// result back to exactly `target` frames at the input's frame time, and clean it up.
fn synthesize(
    motion: &Motion,
    target: usize,
    config: &RetimeConfig,
    codebook: Option<&Codebook>,
    progress: &mut dyn FnMut(Progress),
    mut external: Option<(&str, &mut ExternalSynthesis<'_>)>,
) -> Result<Retimed, RetimeError> {
    let mut watch = Stopwatch::new();
    // At or below MAX_NATIVE_FPS the input itself is the synthesis-rate motion: borrowed, not
    // copied (a 100,000-frame clip's rotations are 140 MB).
    let resampled;
    let internal: &Motion = if motion.fps() > MAX_NATIVE_FPS {
        resampled = resample_to_frame_time(motion, 1.0 / SYNTHESIS_FPS)?;
        &resampled
    } else {
        motion
    };
    // Input frames per internal frame.
    let stride = internal.frame_time_secs() / motion.frame_time_secs();
    // Output frame j sits at internal time j / stride, so the result plays at the input's speed
    // exactly (kept stretches are exact copies); enough internal frames to cover the last one.
    let internal_target =
        (target.saturating_sub(1) as f64 / stride - 1e-6).ceil().max(0.0) as usize + 1;
    watch.lap("resample input");
    let features = encode(internal, &config.features)?;
    watch.lap("encode");
    let meta = features.meta();
    let source_contacts =
        Contacts::compute(motion, &meta.body, &meta.feet, &ContactConfig::default())?;
    let stats = SourceStats::measure(motion, &meta.body, &meta.feet, &source_contacts);
    // Every plan drawn below outside the content method is of `internal` and its body.
    let costs = CostTables::default();
    let post = Post {
        motion,
        internal,
        stride,
        target,
        internal_target,
        features: &features,
        stats: &stats,
        config,
        costs: &costs,
    };
    let mut checked: Option<Finished> = None;
    let synthesized = match &config.method {
        _ if external.is_some() => {
            let (name, run) = external.take().ok_or(RetimeError::Internal("external method"))?;
            let polish = &config.external_polish;
            synthesize_external(&features, internal_target, name, run, polish)?
        }
        Method::Patch(patch_config) => {
            let planned = (patch_config.init == patch::PatchInit::Planned)
                .then(|| {
                    planned_times(internal, &features.meta().body, internal_target, false, &costs)
                })
                .flatten();
            let first = synthesize_patch(
                &features,
                internal_target,
                patch_config,
                config.seed,
                planned.as_deref(),
                progress,
            )?;
            watch.lap("synthesize");
            let (kept, finished) = speed_checked(
                first,
                &post,
                patch_config,
                planned.as_deref(),
                &mut watch,
                progress,
            )?;
            checked = Some(finished);
            kept
        }
        Method::Content(content_config) => {
            match retime_content(
                internal,
                &features,
                internal_target,
                motion.fps(),
                content_config,
                codebook,
                progress,
            ) {
                Ok(result) => {
                    let others = result.other_plans;
                    let first = Synthesized {
                        motion: result.motion,
                        contacts: result.contacts,
                        times: result.time_map,
                        free: Some(ends::free_frames(&result.report.plan)),
                        patch_stats: None,
                        content: Some(result.report),
                        fallback: None,
                        speed_check: None,
                    };
                    watch.lap("synthesize");
                    let (kept, finished) =
                        content_checked(first, others, &post, content_config, &mut watch)?;
                    checked = Some(finished);
                    kept
                }
                // A clip without usable cut points (too short, or one long gesture), or too long
                // for the planner's table, is retimed by patch synthesis instead (summaries from
                // the order-keeping resample, expansions from a plan or a loop chain at speed
                // 1), and the report says why.
                Err(RetimeError::NoPlan(reason)) => {
                    let body = &features.meta().body;
                    let planned = planned_times(internal, body, internal_target, false, &costs);
                    let patch_config = PatchConfig::default();
                    let first = synthesize_patch(
                        &features,
                        internal_target,
                        &patch_config,
                        config.seed,
                        planned.as_deref(),
                        progress,
                    )?;
                    watch.lap("synthesize");
                    // Checked for speed like the patch method's own results.
                    let (mut kept, finished) = speed_checked(
                        first,
                        &post,
                        &patch_config,
                        planned.as_deref(),
                        &mut watch,
                        progress,
                    )?;
                    kept.fallback = Some(format!("patch synthesis, because {reason}"));
                    checked = Some(finished);
                    kept
                }
                Err(error) => return Err(error),
            }
        }
        Method::Resample | Method::Seam(_) => {
            return Err(RetimeError::Internal("not a synthesizing method"));
        }
    };
    let Finished { output, time_map, cleanup } = match checked {
        Some(finished) => finished,
        None => {
            watch.lap("synthesize");
            post.finish(&synthesized, Some(&mut watch))?
        }
    };
    Ok(Retimed {
        motion: output,
        copies: vec![None; target],
        time_map,
        timings: watch.timings,
        patch_stats: synthesized.patch_stats,
        synthesis_fps: internal.fps(),
        cleanup: Some(cleanup),
        content: synthesized.content,
        fallback: synthesized.fallback,
        speed_check: synthesized.speed_check,
        reference_pose: None,
    })
}

/// A synthesizing method from another crate (for example a learned model of `mosum-neural`):
/// given the features of the input at the synthesis rate and a length in frames at that rate,
/// it answers with exactly that many rows in the same layout and normalization.
pub type ExternalSynthesis<'a> = dyn FnMut(&FeatureMatrix, usize) -> Result<FeatureMatrix, Box<dyn std::error::Error + Send + Sync>>
    + 'a;

/// Retimes `motion` with an external synthesizing method `run` named `method`, through the
/// same steps as [`Method::Patch`]: resample to about [`SYNTHESIS_FPS`], encode with
/// `config.features`, synthesize, decode, bring back to exactly `config.target` frames at the
/// input's frame time, and clean up with `config.cleanup` (feet, floor, translation).
/// `config.method` is not used. The result's time map is the even map over the source (an
/// external method reports no source times).
pub fn retime_external(
    motion: &Motion,
    config: &RetimeConfig,
    method: &str,
    run: &mut ExternalSynthesis<'_>,
) -> Result<Retimed, RetimeError> {
    let target = config.target.resolve(motion.num_frames(), motion.frame_time_secs())?;
    let external = Some((method, run));
    around_lead_in(motion, |working| {
        synthesize(working, target, config, None, &mut |_| {}, external)
    })
}

fn synthesize_external(
    features: &FeatureMatrix,
    target: usize,
    method: &str,
    run: &mut ExternalSynthesis<'_>,
    polish: &PolishConfig,
) -> Result<Synthesized, RetimeError> {
    let rows = run(features, target)
        .map_err(|source| RetimeError::External { method: method.to_string(), source })?;
    if rows.num_frames() != target || rows.num_channels() != features.num_channels() {
        return Err(RetimeError::Internal("the external method returned another shape"));
    }
    let even = even_times(target, features.num_frames().saturating_sub(1) as f64);
    if !polish.enabled || polish.iterations == 0 {
        return Ok(Synthesized {
            motion: decode(&rows)?,
            contacts: decode_contacts(&rows),
            times: even,
            free: None,
            patch_stats: None,
            content: None,
            fallback: None,
            speed_check: None,
        });
    }
    let initial = MatrixRef::new(rows.data(), rows.num_channels())
        .ok_or(RetimeError::Internal("external result shape"))?;
    let polish_config = PatchConfig {
        patch_size: polish.patch_size,
        alpha: polish.alpha,
        iterations_per_level: polish.iterations,
        keep_ends: false,
        ..PatchConfig::default()
    };
    let refined =
        patch::refine(view(features)?, initial, even.times(), &polish_config, &mut |_| {})?;
    let polished = features.with_data(target, refined.data)?;
    Synthesized::patched(&polished, refined.source_times, refined.stats)
}
