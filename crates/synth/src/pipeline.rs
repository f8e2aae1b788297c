//! The retiming pipeline shared by every front end: encode the motion, run the chosen method to
//! an exact [`TargetLength`], and build the resulting motion, with timings for the report.

use std::time::Instant;

use mosum_features::{EncodeConfig, FeatureError, encode};
use mosum_motion::{Motion, MotionError};
use serde::{Deserialize, Serialize};

use crate::matrix::MatrixRef;
use crate::resample;
use crate::seam::{self, SeamConfig};
use crate::target::{TargetError, TargetLength};
use crate::timemap::{TimeMap, apply_to_motion};

/// Which method retimes the motion, with its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Method {
    /// Frame removal / duplication spread evenly ([`resample`]).
    Resample,
    /// Seam carving along time ([`seam`]).
    Seam(SeamConfig),
}

impl Method {
    /// Short name of the method, as the CLI spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Resample => "resample",
            Method::Seam(_) => "seam",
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
}

/// Why a retiming failed.
#[derive(Debug, thiserror::Error)]
pub enum RetimeError {
    /// The target length cannot be met.
    #[error(transparent)]
    Target(#[from] TargetError),
    /// The motion could not be encoded.
    #[error("feature encoding failed: {0}")]
    Features(#[from] FeatureError),
    /// The result is not a valid motion.
    #[error("building the result failed: {0}")]
    Motion(#[from] MotionError),
    /// The feature matrix has an impossible shape (a bug, reported rather than panicking).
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

/// A retimed motion and how it was made.
#[derive(Clone, Debug)]
pub struct Retimed {
    /// The result: the input's skeleton and frame time, exactly the requested number of frames.
    pub motion: Motion,
    /// For each output frame, the source frame it copies unchanged, if it does.
    pub copies: Vec<Option<usize>>,
    /// For each output frame, the (fractional) source frame it shows.
    pub time_map: TimeMap,
    /// Wall time per stage.
    pub timings: Vec<StageTime>,
}

/// Retimes `motion` as `config` says.
pub fn retime(motion: &Motion, config: &RetimeConfig) -> Result<Retimed, RetimeError> {
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |stage: &str, timings: &mut Vec<StageTime>| {
        timings.push(StageTime { stage: stage.into(), secs: clock.elapsed().as_secs_f64() });
        clock = Instant::now();
    };
    let target = config.target.resolve(motion.num_frames(), motion.frame_time_secs())?;
    let time_map = match &config.method {
        Method::Resample => resample::frame_map(motion.num_frames(), target),
        Method::Seam(seam_config) => {
            let features = encode(motion, &config.features)?;
            lap("encode", &mut timings);
            let view = MatrixRef::new(features.data(), features.num_channels())
                .ok_or(RetimeError::Internal("feature matrix shape"))?;
            seam::frame_map(view, target, seam_config)
        }
    };
    lap("method", &mut timings);
    if time_map.len() != target {
        return Err(RetimeError::Internal("the method missed the target length"));
    }
    let result = apply_to_motion(&time_map, motion)?;
    let copies = time_map
        .times()
        .iter()
        .map(|&t| (t.fract() == 0.0 && (t as usize) < motion.num_frames()).then_some(t as usize))
        .collect();
    lap("build", &mut timings);
    Ok(Retimed { motion: result, copies, time_map, timings })
}
