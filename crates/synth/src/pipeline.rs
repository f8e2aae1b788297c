//! The retiming pipeline shared by every front end: encode the motion, run the chosen method to
//! an exact [`TargetLength`], decode and clean the result, with timings for the report.
//!
//! Frame-level baselines ([`Method::Resample`], [`Method::Seam`]) pick source times and build
//! the result from the source frames directly. Synthesis ([`Method::Patch`]) runs on features at
//! about [`SYNTHESIS_FPS`] (inputs above [`MAX_NATIVE_FPS`] are resampled first), decodes, and is
//! resampled back to exactly the requested number of frames at the input's own frame time.

use std::time::Instant;

use mosum_features::{EncodeConfig, FeatureError, FeatureMatrix, decode, decode_contacts, encode};
use mosum_motion::resample::resample_to_frame_time;
use mosum_motion::{Motion, MotionError};
use serde::{Deserialize, Serialize};

use crate::matrix::MatrixRef;
use crate::patch::{self, PatchConfig, PatchError, PatchStats};
use crate::resample;
use crate::seam::{self, SeamConfig};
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
}

impl Method {
    /// Short name of the method, as the CLI spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Resample => "resample",
            Method::Seam(_) => "seam",
            Method::Patch(_) => "patch",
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
    /// Seed of the method's randomness (noisy initializations); reported with every result.
    #[serde(default)]
    pub seed: u64,
}

impl RetimeConfig {
    /// A configuration with default feature settings and seed 0.
    pub fn new(target: TargetLength, method: Method) -> RetimeConfig {
        RetimeConfig { target, method, features: EncodeConfig::default(), seed: 0 }
    }
}

/// Why a retiming failed.
#[derive(Debug, thiserror::Error)]
pub enum RetimeError {
    /// The target length cannot be met.
    #[error(transparent)]
    Target(#[from] TargetError),
    /// The motion could not be encoded or the result decoded.
    #[error("features: {0}")]
    Features(#[from] FeatureError),
    /// Patch synthesis failed.
    #[error("patch synthesis: {0}")]
    Patch(#[from] PatchError),
    /// The result is not a valid motion.
    #[error("building the result failed: {0}")]
    Motion(#[from] MotionError),
    /// An impossible shape (a bug, reported rather than panicking).
    #[error("internal error: {0}")]
    Internal(&'static str),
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

/// Retimes `motion` as `config` says, reporting progress through `progress`.
pub fn retime(
    motion: &Motion,
    config: &RetimeConfig,
    progress: &mut dyn FnMut(Progress),
) -> Result<Retimed, RetimeError> {
    let target = config.target.resolve(motion.num_frames(), motion.frame_time_secs())?;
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
        Method::Patch(patch_config) => {
            synthesize_patch(motion, target, patch_config, config, progress)
        }
    }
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
    })
}

/// `count` evenly spaced times over `0..=last` (the first and last included).
fn even_times(count: usize, last: f64) -> TimeMap {
    let step = if count > 1 { last / (count - 1) as f64 } else { 0.0 };
    TimeMap::new((0..count).map(|i| i as f64 * step).collect())
}

fn synthesize_patch(
    motion: &Motion,
    target: usize,
    patch_config: &PatchConfig,
    config: &RetimeConfig,
    progress: &mut dyn FnMut(Progress),
) -> Result<Retimed, RetimeError> {
    let mut watch = Stopwatch::new();
    let internal = if motion.fps() > MAX_NATIVE_FPS {
        resample_to_frame_time(motion, 1.0 / SYNTHESIS_FPS)?
    } else {
        motion.clone()
    };
    // Source frames per internal frame.
    let stride = internal.frame_time_secs() / motion.frame_time_secs();
    let internal_target = ((target as f64 * motion.frame_time_secs() / internal.frame_time_secs())
        .round() as usize)
        .max(1);
    watch.lap("resample input");
    let features = encode(&internal, &config.features)?;
    watch.lap("encode");
    let seed = match patch_config.init {
        patch::PatchInit::OrderKeeping => None,
        patch::PatchInit::Noisy { .. } => Some(config.seed),
    };
    let result =
        patch::synthesize(view(&features)?, internal_target, patch_config, seed, &mut |p| {
            let done = p.level as f64 * p.iterations as f64 + p.iteration as f64;
            let total = (p.levels * p.iterations).max(1) as f64;
            progress(Progress { stage: "patch synthesis", fraction: done / total })
        })?;
    watch.lap("synthesize");
    let synthesized = features.with_data(internal_target, result.data)?;
    let decoded = decode(&synthesized)?;
    let _contacts = decode_contacts(&synthesized);
    watch.lap("decode");
    // Back to exactly `target` frames at the input's frame time.
    let out_map = even_times(target, (internal_target - 1) as f64);
    let output = apply_to_motion(&out_map, &decoded)?.with_frame_time(motion.frame_time_secs())?;
    let internal_times = result.source_times.times();
    let time_map = TimeMap::new(
        out_map
            .times()
            .iter()
            .map(|&t| {
                let i = (t.round() as usize).min(internal_times.len().saturating_sub(1));
                internal_times.get(i).map_or(0.0, |s| s * stride)
            })
            .collect(),
    );
    watch.lap("resample output");
    Ok(Retimed {
        motion: output,
        copies: vec![None; target],
        time_map,
        timings: watch.timings,
        patch_stats: Some(result.stats),
        synthesis_fps: internal.fps(),
    })
}
