//! The retiming pipeline shared by every front end: encode the motion, run the chosen method to
//! an exact [`TargetLength`], decode and clean the result, with timings for the report.
//!
//! Frame-level baselines ([`Method::Resample`], [`Method::Seam`]) pick source times and build
//! the result from the source frames directly. Synthesis ([`Method::Patch`]) runs on features at
//! about [`SYNTHESIS_FPS`] (inputs above [`MAX_NATIVE_FPS`] are resampled first), decodes, and is
//! resampled back to exactly the requested number of frames at the input's own frame time.

use std::ops::ControlFlow;
use std::time::Instant;

use mosum_analysis::{AnalysisError, Codebook};
use mosum_features::{
    BodyFrame, ContactConfig, Contacts, EncodeConfig, FeatureError, FeatureMatrix, decode,
    decode_contacts, encode,
};
use mosum_motion::resample::resample_to_frame_time;
use mosum_motion::{Motion, MotionError, world_positions};
use serde::{Deserialize, Serialize};

use crate::cleanup::{
    CleanupConfig, CleanupError, CleanupReport, SourceStats, TranslationMode, clean_up_keeping,
};
use crate::content::{
    ContentConfig, ContentReport, OtherPlan, PolishConfig, polished_plan, rendered_plan,
    retime_content,
};
use crate::detail;
use crate::ends;
use crate::in_order::take_in_order;
use crate::matrix::MatrixRef;
use crate::patch::{self, PatchConfig, PatchError, PatchStats};
use crate::plan::{self, CostTables, PlanConfig, PlanError, PlanInput};
use crate::reference;
use crate::resample;
use crate::seam::{self, SeamConfig};
use crate::speed_check::{self, Alternative, SpeedCheck, SpeedMeter};
use crate::target::{TargetError, TargetLength};
use crate::timemap::{TimeMap, apply_to_motion};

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

/// What the steps after synthesis need: the input, its synthesis-rate copy and the settings.
struct Post<'a> {
    motion: &'a Motion,
    internal: &'a Motion,
    /// Input frames per internal frame.
    stride: f64,
    target: usize,
    internal_target: usize,
    features: &'a FeatureMatrix,
    /// The clean-up's measures of the input, taken once for every candidate.
    stats: &'a SourceStats,
    config: &'a RetimeConfig,
    /// Transition cost tables of `internal`, shared by every plan the run draws of it.
    costs: &'a CostTables,
}

/// A synthesized result brought back to the input's frame time and cleaned up.
struct Finished {
    output: Motion,
    time_map: TimeMap,
    cleanup: CleanupReport,
}

impl Post<'_> {
    /// Brings `synthesized` back to exactly `target` frames at the input's frame time, restores
    /// the input's detail where frames are copies, and cleans it up; laps `watch` per stage.
    fn finish(
        &self,
        synthesized: &Synthesized,
        mut watch: Option<&mut Stopwatch>,
    ) -> Result<Finished, RetimeError> {
        let Post {
            motion, internal, stride, target, internal_target, features, stats, config, ..
        } = *self;
        // Back to exactly `target` frames at the input's frame time.
        let ends = ends::Ends {
            stride,
            target,
            internal_target,
            source_frames: internal.num_frames(),
            input_frames: motion.num_frames(),
        };
        // The synthesized motion's largest joint step from frame k to k + 1.
        let played = &synthesized.motion;
        let step = |k: usize| -> f64 {
            if k + 1 >= played.num_frames() {
                return 0.0;
            }
            let (a, b) = (world_positions(played, k), world_positions(played, k + 1));
            a.iter().zip(&b).map(|(p, q)| (*p - *q).length()).fold(0.0, f64::max)
        };
        let times = synthesized.times.times();
        let out_map = TimeMap::new(ends.output_times(times, synthesized.free.as_deref(), &step));
        let mut output = apply_to_motion(&out_map, &synthesized.motion)?
            .with_frame_time(motion.frame_time_secs())?;
        let nearest = |t: f64, len: usize| (t.round() as usize).min(len.saturating_sub(1));
        let meta = features.meta();
        let sources = detail::Sources {
            input: motion,
            internal,
            stride,
            synthesized: &synthesized.motion,
            synthesized_times: synthesized.times.times(),
            up: meta.body.up.unit(),
        };
        let restored = detail::restore(&mut output, sources, out_map.times());
        let time_map = restored.times;
        let num_feet = synthesized.contacts.num_feet();
        let mut labels = Vec::with_capacity(target * num_feet);
        for &t in out_map.times() {
            labels.extend_from_slice(
                synthesized.contacts.frame(nearest(t, synthesized.contacts.num_frames())),
            );
        }
        // Contacts as the synthesis carried them, and as the result's own feet show them (the
        // measure's labels): a kept copy's contacts are the source's, so its feet are handled where
        // a metric sees a contact too.
        let seen = Contacts::compute(&output, &meta.body, &meta.feet, &ContactConfig::default())?;
        if seen.num_feet() == num_feet && seen.num_frames() == target {
            for (label, &also) in labels.iter_mut().zip(seen.labels()) {
                *label |= also;
            }
        }
        let contacts = Contacts::from_labels(target, num_feet, labels)
            .ok_or(RetimeError::Internal("contact labels shape"))?;
        if let Some(watch) = watch.as_deref_mut() {
            watch.lap("resample output");
        }
        let cleanup = clean_up_keeping(
            &mut output,
            &contacts,
            &meta.body,
            &meta.feet,
            stats,
            &config.cleanup,
            // Content plans keep stretches of the source on purpose: the clean-up leaves them as
            // they are. A patch result's copies are incidental and its root needs the full
            // translation control (measured here: keeping them let ballet x2 drift to 2.0x the
            // source's range).
            if matches!(config.method, Method::Content(_)) { &restored.faithful } else { &[] },
        )?;
        if let Some(watch) = watch {
            watch.lap("clean-up");
        }
        Ok(Finished { output, time_map, cleanup })
    }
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
    Ok(Synthesized {
        motion: decode(&polished)?,
        contacts: decode_contacts(&polished),
        times: refined.source_times,
        free: None,
        patch_stats: Some(refined.stats),
        content: None,
        fallback: None,
        speed_check: None,
    })
}

/// Largest distance from 1 of the played speed of a plan that [`patch::PatchInit::Planned`]
/// starts from; a plan that the speed balance could not bring closer (its cut points allow
/// only calm loops, say) is not used.
const PLANNED_MAX_SPEED_ERROR: f64 = 0.06;

/// An exact-length plan of `target` frames of `motion` with nothing protected, its played speed
/// balanced towards the source's (`PlanConfig::speed_tolerance`), or a loop chain
/// ([`plan::loop_chain`], and then `true`) when the clip's cut points allow no plan; `None`
/// when neither exists.
/// `costs` are `motion`'s (see [`CostTables`]).
fn balanced_plan(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    costs: &CostTables,
) -> Option<(plan::Plan, bool)> {
    balanced_plan_with(motion, body, target, &PlanConfig::default(), costs)
}

/// [`balanced_plan`] with `config`.
fn balanced_plan_with(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    config: &PlanConfig,
    costs: &CostTables,
) -> Option<(plan::Plan, bool)> {
    let input = PlanInput { costs: Some(costs), ..PlanInput::bare(motion, body) };
    let (plan, chain) = match plan::plan(&input, target, config) {
        Ok(plan) => (plan, false),
        // No loop plan at all (a clip of a few seconds, no good cut points): the clip once and
        // one loop replayed at speed 1. *Measured here* at 2x, joint speed over the source's,
        // from the plain resample: formats/Brekel (4 s) 0.81 -> 0.98 and its coverage 0.40 ->
        // 0.98, formats/bvh_example (2.5 s) coverage 0.70 -> 1.00; on hand clips the synthesis
        // still drifts to calm poses (hands/leapmotion 0.65 -> 0.56).
        Err(_) => (plan::loop_chain(&input, target, config).ok()?, true),
    };
    (plan.time_map().len() == target).then_some((plan, chain))
}

/// Summaries whose plan table (synthesis-rate frames x target frames) exceeds this many cells
/// are checked without the speed-balanced plan ([`Alternative::OtherInit`] and
/// [`Alternative::Plan`]), as the content method relaxes them less: *measured here*, 20,000
/// frames of daz at 120 fps to 0.5x (5,000 x 2,500 cells) spent 7.8 s in the check with them,
/// the run 12 s.
pub(crate) const SPEED_PLAN_MAX_CELLS: usize = 4_000_000;

/// Looser cut points for [`Alternative::Plan`] (more and costlier cut points, shorter runs,
/// more replays): where the good cut points lie only in calm material, an expansion can loop
/// only that, and a plan of looser ones can loop the lively parts too.
fn loose_plan_configs() -> [PlanConfig; 2] {
    let default = PlanConfig::default();
    [
        PlanConfig { cost_percentile: 30.0, min_run_secs: 0.3, ..default.clone() },
        PlanConfig { cost_percentile: 60.0, min_run_secs: 0.3, max_replays: 4, ..default },
    ]
}

/// Of `first` (the default [`balanced_plan`]), the plans at [`loose_plan_configs`] and, for an
/// expansion, the loop chain, the one whose played speed lies nearest the source's (least
/// `|ln played_speed|`); the others are planned only when `first` is off by more than
/// [`speed_check::TOLERANCE`].
fn nearest_speed_plan(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    first: Option<&plan::Plan>,
    costs: &CostTables,
) -> Option<plan::Plan> {
    let error = |p: &plan::Plan| {
        if p.played_speed > 0.0 { p.played_speed.ln().abs() } else { f64::INFINITY }
    };
    let mut best = first.cloned();
    if best.as_ref().is_some_and(|p| (p.played_speed - 1.0).abs() <= speed_check::TOLERANCE) {
        return best;
    }
    for config in loose_plan_configs() {
        if let Some((plan, _)) = balanced_plan_with(motion, body, target, &config, costs) {
            if best.as_ref().is_none_or(|b| error(&plan) < error(b)) {
                best = Some(plan);
            }
        }
    }
    best
}

/// The plans of one loop or one cut for `motion` at `target` frames, chosen for speed, but
/// for one that `tried` (the plan already tried) is: for an expansion the loop chain
/// ([`plan::loop_chain`]: where every loop of the planner lies in calm, or lively, material,
/// the chain's one long loop can take in both) and the phrase repeats
/// ([`plan::phrase_repeats`]: every part of the clip played alike), for a summary two excerpts
/// ([`plan::two_excerpts`]: the summary planner's speed balance cannot keep half of a short
/// clip's one burst). Their blends over a costlier seam take more motion out than the plans'
/// estimate counts, so they are measured as more candidates, not ranked by that estimate.
fn one_seam_plans(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    tried: Option<&plan::Plan>,
    costs: &CostTables,
) -> Vec<(plan::Plan, [&'static str; 2])> {
    let input = PlanInput { costs: Some(costs), ..PlanInput::bare(motion, body) };
    let config = PlanConfig::default();
    let frames = motion.num_frames();
    let made = match target.cmp(&frames) {
        std::cmp::Ordering::Greater => vec![
            (plan::loop_chain(&input, target, &config), speed_check::CHAIN_NAMES),
            (plan::phrase_repeats(&input, target, &config), speed_check::PHRASE_NAMES),
        ],
        std::cmp::Ordering::Less => {
            vec![(plan::two_excerpts(&input, target, &config), speed_check::EXCERPT_NAMES)]
        }
        std::cmp::Ordering::Equal => return Vec::new(),
    };
    let times = |p: &plan::Plan| p.time_map().times().to_vec();
    made.into_iter()
        .filter_map(|(plan, names)| plan.ok().map(|plan| (plan, names)))
        .filter(|(plan, _)| {
            plan.time_map().len() == target && tried.is_none_or(|t| times(t) != times(plan))
        })
        .collect()
}

/// Source times (frames of `motion`) of [`balanced_plan`], for [`patch::PatchInit::Planned`];
/// `None` for a summary (unless `summaries`), or when the plan cannot play at the source's mean
/// joint speed (within [`PLANNED_MAX_SPEED_ERROR`]), and the synthesis then starts from the plain
/// resample.
fn planned_times(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    summaries: bool,
    costs: &CostTables,
) -> Option<Vec<f64>> {
    // Summaries start from the plain resample unless `summaries` (the speed check's other
    // initialization): from a balanced plan, 01_01 and cmu_salsa_10 at 0.5x came out at 0.89x
    // and 0.88x of the source's joint speed (1.03x and 0.90x from the resample), pirouette and
    // dancing41-1 at 0.95x and 1.01x (1.09x and 0.93x).
    if target < motion.num_frames() && !summaries {
        return None;
    }
    let (plan, chain) = balanced_plan(motion, body, target, costs)?;
    ((plan.played_speed - 1.0).abs() <= PLANNED_MAX_SPEED_ERROR || chain)
        .then(|| plan.time_map().times().to_vec())
}

fn synthesize_patch(
    features: &FeatureMatrix,
    target: usize,
    patch_config: &PatchConfig,
    seed: u64,
    planned: Option<&[f64]>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Synthesized, RetimeError> {
    let seed = match patch_config.init {
        patch::PatchInit::Noisy { .. } => Some(seed),
        _ => None,
    };
    let mut report = |p: &patch::Progress| {
        let done = p.level as f64 * p.iterations as f64 + p.iteration as f64;
        let total = (p.levels * p.iterations).max(1) as f64;
        progress(Progress { stage: "patch synthesis", fraction: done / total })
    };
    let result =
        patch::synthesize_from(view(features)?, target, patch_config, seed, planned, &mut report)?;
    let synthesized = features.with_data(target, result.data)?;
    Ok(Synthesized {
        motion: decode(&synthesized)?,
        contacts: decode_contacts(&synthesized),
        times: result.source_times,
        free: None,
        patch_stats: Some(result.stats),
        content: None,
        fallback: None,
        speed_check: None,
    })
}

/// `plan` of `features`: its source frames, seams crossfaded and polished with `polish`,
/// leaving `protected` alone ([`Alternative::Plan`] plays one with the default polish and
/// nothing protected; the content check its other plans with its own).
fn polished(
    features: &FeatureMatrix,
    plan: &plan::Plan,
    protected: &[plan::ScoredRange],
    polish: &PolishConfig,
) -> Result<Synthesized, RetimeError> {
    let (matrix, stats) = polished_plan(features, plan, protected, polish)?;
    let (motion, contacts) = (decode(&matrix)?, decode_contacts(&matrix));
    Ok(Synthesized::of_plan(motion, contacts, plan, Some(stats)))
}

/// The result of a speed check's `candidates` (measures of `results`, in the same order) that
/// [`speed_check::choose`] picks, with the check recorded on it.
fn keep_chosen(
    candidates: Vec<speed_check::Candidate>,
    mut results: Vec<(Synthesized, Finished)>,
) -> (Synthesized, Finished) {
    let chosen = speed_check::choose(&candidates);
    let (mut kept, finished) = results.swap_remove(chosen);
    kept.speed_check = Some(SpeedCheck { candidates, chosen });
    (kept, finished)
}

/// A candidate of a speed check: its measures, what was synthesized and its finished output.
type Made = (speed_check::Candidate, Synthesized, Finished);

/// The content speed check's candidates so far, their results and the stage of the last.
type Taken = (Vec<speed_check::Candidate>, Vec<(Synthesized, Finished)>, Option<usize>);

/// The content method's check of the finished result's speed: the plan's estimate counts
/// the source frames it plays, not what the seam polish and the clean-up take out (seconds
/// 11-22 of formats/A_test at 2x: planned 1.02, polished and cleaned up 0.83). When `first`
/// plays more than [`ContentConfig::speed_goal`] off the input's speed, its plan rendered in
/// pose space instead of polished (the same source frames, every distinctive window as
/// whole) is finished too, and so is each of `others` (plans drawn for speed whose seams move
/// the played speed too much for their estimate to be trusted), polished as `first` was; the
/// nearest candidate is kept as the patch check keeps one. Not for clips whose plan table
/// exceeds [`SPEED_PLAN_MAX_CELLS`].
fn content_checked(
    first: Synthesized,
    others: Vec<OtherPlan>,
    post: &Post<'_>,
    content_config: &ContentConfig,
    watch: &mut Stopwatch,
) -> Result<(Synthesized, Finished), RetimeError> {
    let finished = post.finish(&first, Some(&mut *watch))?;
    let tolerance = content_config.speed_goal;
    let body = &post.features.meta().body;
    // Not for clips whose plan table exceeds SPEED_PLAN_MAX_CELLS: a second finished output
    // of 50,000 frames took the 100,000-frame summary at 30 fps from 753 to 885 MiB.
    let long =
        post.internal.num_frames().saturating_mul(post.internal_target) > SPEED_PLAN_MAX_CELLS;
    let meter = (tolerance > 0.0 && content_config.polish.enabled && !long)
        .then(|| SpeedMeter::new(post.motion, body, &post.features.meta().feet, post.stats))
        .flatten();
    let (Some(meter), Some(report)) = (meter, first.content.clone()) else {
        return Ok((first, finished));
    };
    let mut candidates = vec![meter.measure("as configured", &finished.output, &finished.cleanup)];
    let mut results = vec![(first, finished)];
    if !speed_check::within(&candidates[0], tolerance) {
        // The plan rendered in pose space, then the others stage by stage, the least given up
        // first, until one plays within the goal; each is finished on its own, a few at a time
        // (`take_in_order`).
        let mut others = others;
        others.sort_by_key(|o| o.stage);
        let jobs: Vec<Option<&OtherPlan>> =
            std::iter::once(None).chain(others.iter().map(Some)).collect();
        let make = |job: &Option<&OtherPlan>| -> Result<Made, RetimeError> {
            let Some(other) = job else {
                let (motion, contacts) = rendered_plan(post.internal, post.features, &report.plan)?;
                let mut rendered = Synthesized::of_plan(motion, contacts, &report.plan, None);
                rendered.content = Some(ContentReport { polish: None, ..report.clone() });
                let finished = post.finish(&rendered, None)?;
                let name = speed_check::CONTENT_RENDERED_NAME;
                return Ok((
                    meter.measure(name, &finished.output, &finished.cleanup),
                    rendered,
                    finished,
                ));
            };
            let mut polished =
                polished(post.features, &other.plan, &other.protected, &content_config.polish)?;
            let mut relaxed = report.relaxed.clone();
            relaxed.push(other.relaxed.clone());
            let name = format!("{} ({})", speed_check::CONTENT_OVERLAP_NAME, other.relaxed);
            let polish = polished.patch_stats.clone();
            polished.content =
                Some(ContentReport { plan: other.plan.clone(), relaxed, polish, ..report.clone() });
            let finished = post.finish(&polished, None)?;
            Ok((meter.measure(&name, &finished.output, &finished.cleanup), polished, finished))
        };
        // Another stage only while no candidate plays within the goal.
        let wanted = |(candidates, _, stage): &Taken, job: &Option<&OtherPlan>| {
            job.is_none_or(|other| {
                *stage == Some(other.stage)
                    || !candidates.iter().any(|c| speed_check::within(c, tolerance))
            })
        };
        let mut taken: Taken = (candidates, results, None);
        take_in_order(&jobs, &mut taken, wanted, make, |taken, job, made| {
            let (candidate, synthesized, finished) = made?;
            taken.0.push(candidate);
            taken.1.push((synthesized, finished));
            if let Some(other) = job {
                taken.2 = Some(other.stage);
            }
            Ok::<_, RetimeError>(ControlFlow::Continue(()))
        })?;
        (candidates, results, _) = taken;
        watch.lap("speed check");
    }
    Ok(keep_chosen(candidates, results))
}

/// The patch method's speed check (see [`speed_check`]): `first` (synthesized with
/// `patch_config`, from the source times `first_planned` when given) is finished and kept when
/// its mean joint speed is within the tolerance of the input's; otherwise the alternatives are
/// synthesized and finished too, and the candidate nearest the input's speed is kept. `watch`
/// gets the first candidate's stages and one "speed check" lap for the alternatives.
fn speed_checked(
    first: Synthesized,
    post: &Post<'_>,
    patch_config: &PatchConfig,
    first_planned: Option<&[f64]>,
    watch: &mut Stopwatch,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Synthesized, Finished), RetimeError> {
    let finished = post.finish(&first, Some(&mut *watch))?;
    let tolerance = patch_config.speed_check;
    let noisy = matches!(patch_config.init, patch::PatchInit::Noisy { .. });
    let body = &post.features.meta().body;
    // Expansions try the plan alone: the other syntheses on hands/leapmotion at 2x traded the
    // share of the clip shown (0.96 -> 0.46) for speed (0.56 -> 0.67), and a plan of an
    // expansion plays every source frame.
    let summary = post.internal_target < post.internal.num_frames();
    let meter = (tolerance > 0.0 && !noisy)
        .then(|| SpeedMeter::new(post.motion, body, &post.features.meta().feet, post.stats))
        .flatten();
    let Some(meter) = meter else { return Ok((first, finished)) };
    let name = if first_planned.is_some() { "as configured, from a plan" } else { "as configured" };
    let mut candidates = vec![meter.measure(name, &finished.output, &finished.cleanup)];
    let mut results = vec![(first, finished)];
    if !speed_check::within(&candidates[0], tolerance) {
        let frames = post.internal.num_frames();
        let large = summary && frames.saturating_mul(post.internal_target) > SPEED_PLAN_MAX_CELLS;
        let balanced =
            (!large).then(|| balanced_plan(post.internal, body, post.internal_target, post.costs));
        let balanced = balanced.flatten();
        let balanced_times = balanced
            .as_ref()
            .filter(|(plan, _)| (plan.played_speed - 1.0).abs() <= PLANNED_MAX_SPEED_ERROR)
            .map(|(plan, _)| plan.time_map().times().to_vec());
        let alternatives = speed_check::ALTERNATIVES
            .iter()
            .filter(|&&a| summary || matches!(a, Alternative::Plan | Alternative::Chunks));
        for &alternative in alternatives {
            let (name, config, planned) = match alternative {
                Alternative::Alpha1 if patch_config.alpha < 1.0 => {
                    let config = PatchConfig { alpha: 1.0, ..patch_config.clone() };
                    ("alpha 1", config, first_planned.map(<[f64]>::to_vec))
                }
                Alternative::Alpha1 => continue,
                Alternative::OtherInit if first_planned.is_some() => {
                    let config = PatchConfig {
                        init: patch::PatchInit::OrderKeeping,
                        ..patch_config.clone()
                    };
                    ("plain resample", config, None)
                }
                Alternative::OtherInit => {
                    let Some(planned) = balanced_times.clone() else { continue };
                    let config =
                        PatchConfig { init: patch::PatchInit::Planned, ..patch_config.clone() };
                    ("from a speed-balanced plan", config, Some(planned))
                }
                Alternative::Chunks => {
                    let init =
                        patch::PatchInit::SpeedKeeping { chunk_frames: speed_check::CHUNK_FRAMES };
                    if patch_config.init == init {
                        continue;
                    }
                    ("from 1 s chunks", PatchConfig { init, ..patch_config.clone() }, None)
                }
                Alternative::Plan if large => continue,
                Alternative::Plan => {
                    let (internal, target) = (post.internal, post.internal_target);
                    let first = balanced.as_ref().map(|p| &p.0);
                    let nearest = nearest_speed_plan(internal, body, target, first, post.costs);
                    let others =
                        one_seam_plans(internal, body, target, nearest.as_ref(), post.costs);
                    let names = [speed_check::PLAN_NAME, speed_check::RENDERED_PLAN_NAME];
                    let plans = nearest.map(|p| (p, names)).into_iter();
                    for (plan, [polished_name, rendered_name]) in plans.chain(others) {
                        let polished =
                            polished(post.features, &plan, &[], &PolishConfig::default())?;
                        let (motion, contacts) = rendered_plan(internal, post.features, &plan)?;
                        let rendered = Synthesized::of_plan(motion, contacts, &plan, None);
                        for (name, result) in [(polished_name, polished), (rendered_name, rendered)]
                        {
                            let finished = post.finish(&result, None)?;
                            candidates.push(meter.measure(
                                name,
                                &finished.output,
                                &finished.cleanup,
                            ));
                            results.push((result, finished));
                        }
                    }
                    continue;
                }
            };
            let mut report = |p: Progress| {
                progress(Progress { stage: "patch synthesis (speed check)", fraction: p.fraction })
            };
            let result = synthesize_patch(
                post.features,
                post.internal_target,
                &config,
                post.config.seed,
                planned.as_deref(),
                &mut report,
            )?;
            let finished = post.finish(&result, None)?;
            candidates.push(meter.measure(name, &finished.output, &finished.cleanup));
            results.push((result, finished));
        }
        if !summary {
            turned_round(post, &meter, tolerance, &mut candidates, &mut results)?;
        }
        watch.lap("speed check");
    }
    Ok(keep_chosen(candidates, results))
}

/// How many of the speed check's candidates, nearest the source's speed first, [`turned_round`]
/// finishes again.
const TURNED_CANDIDATES: usize = 3;

/// For an expansion of an in-place clip whose candidates all play too slowly: the
/// [`TURNED_CANDIDATES`] nearest the source's speed finished again, turning round where their
/// root would leave the source's range, and added to `candidates` and `results` (those that
/// turned). A clip that steps forward as it moves (a kata) but comes back too little to count
/// as locomotion replays its travel in an expansion, and the in-place control squeezes that
/// travel out of every frame, which slows the whole body down. *Measured here* (`mosum eval`,
/// 2x by the patch method, joint speed over the source's): seconds 15-20 of cmu/01_01 0.93 ->
/// 0.95, every candidate before it between 0.81 and 0.93 (seconds 5-10 of cmu/cmu_martial_04
/// 0.85 -> 0.96 with the plans of session 12); as the default for every in-place expansion it
/// also turned dances that kept their speed without it (cmu/002_05 at 2x faced away for most
/// of the result).
fn turned_round(
    post: &Post<'_>,
    meter: &SpeedMeter<'_>,
    tolerance: f64,
    candidates: &mut Vec<speed_check::Candidate>,
    results: &mut Vec<(Synthesized, Finished)>,
) -> Result<(), RetimeError> {
    let cleanup = &post.config.cleanup;
    let in_place = cleanup.translation.resolved(post.stats.kind) == TranslationMode::InPlace;
    let chosen = &candidates[speed_check::choose(candidates)];
    if !in_place
        || cleanup.turn_in_place
        || chosen.speed_ratio >= 1.0
        || speed_check::within(chosen, tolerance)
    {
        return Ok(());
    }
    let config = RetimeConfig {
        cleanup: CleanupConfig { turn_in_place: true, ..cleanup.clone() },
        ..post.config.clone()
    };
    let turning = Post { config: &config, ..*post };
    // The nearest few only: each is a second finished output (and a copy of its synthesis),
    // which a long clip's memory would feel.
    let mut nearest: Vec<usize> = (0..results.len()).collect();
    nearest.sort_by(|&a, &b| candidates[a].error().total_cmp(&candidates[b].error()));
    nearest.truncate(TURNED_CANDIDATES);
    for index in nearest {
        let finished = turning.finish(&results[index].0, None)?;
        if finished.cleanup.frames_turned == 0 {
            continue;
        }
        let name = format!("{}{}", candidates[index].name, speed_check::TURNED_SUFFIX);
        candidates.push(meter.measure(&name, &finished.output, &finished.cleanup));
        results.push((results[index].0.clone(), finished));
    }
    Ok(())
}
