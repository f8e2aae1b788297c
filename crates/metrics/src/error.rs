//! Errors of the metrics: bad configs, motions that cannot be compared, and failures of the
//! resampling, body-frame and analysis steps they rely on.

use mosum_analysis::AnalysisError;
use mosum_features::FeatureError;
use mosum_motion::MotionError;

/// Which of the two motions an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clip {
    /// The source S.
    Source,
    /// The result R.
    Result,
}

impl std::fmt::Display for Clip {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Clip::Source => "source",
            Clip::Result => "result",
        })
    }
}

/// Why an evaluation or a config failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A config value is out of range.
    #[error("config: {field}: {reason}")]
    Config {
        /// Name of the offending field, e.g. `coverage_threshold`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The two skeletons differ in joint names or parents.
    #[error("the result's skeleton does not match the source's: {0}")]
    Topology(String),
    /// A motion is shorter than the longest window the metrics need.
    #[error(
        "the {clip} has {frames} frames at {fps:.3} fps; the metrics need at least {needed} \
         ({needed_secs:.2} s)"
    )]
    TooShort {
        /// Which motion.
        clip: Clip,
        /// Its frames at the comparison rate.
        frames: usize,
        /// The comparison rate, frames per second.
        fps: f64,
        /// Frames needed.
        needed: usize,
        /// The same in seconds.
        needed_secs: f64,
    },
    /// Resampling to the comparison rate failed.
    #[error("resampling: {0}")]
    Motion(#[from] MotionError),
    /// Body frame, foot or contact detection failed.
    #[error("features: {0}")]
    Features(#[from] FeatureError),
    /// The distinctive windows of the source could not be computed.
    #[error("analysis: {0}")]
    Analysis(#[from] AnalysisError),
}

/// Shorthand for a config error.
pub(crate) fn config_error(field: &'static str, reason: impl Into<String>) -> MetricsError {
    MetricsError::Config { field, reason: reason.into() }
}
