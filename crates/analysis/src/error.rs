//! Errors of the analysis: bad configs, rigs without the landmarks a codebook needs, codebooks
//! that do not fit, and motions that cannot be resampled.

use mosum_features::FeatureError;
use mosum_motion::MotionError;

/// Why an analysis, a codebook or a config failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// A config value is out of range.
    #[error("config: {field}: {reason}")]
    Config {
        /// Dotted path of the offending field, e.g. `segments.unique_share`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The skeleton lacks body landmarks that a skeleton-independent descriptor needs.
    #[error(
        "the skeleton has no joint for {missing:?} (landmarks are found by name: head, hand/wrist, \
         foot/ankle with a left/right side); corpus codebooks need all of them"
    )]
    MissingLandmarks {
        /// The landmarks not found.
        missing: Vec<&'static str>,
    },
    /// One clip of a corpus could not be used.
    #[error("corpus clip {index}: {source}")]
    CorpusClip {
        /// Index of the clip in the slice given to `Codebook::learn`.
        index: usize,
        /// What went wrong with it.
        #[source]
        source: Box<AnalysisError>,
    },
    /// A corpus without any usable word.
    #[error("the corpus has no motion words (every clip is empty)")]
    EmptyCorpus,
    /// A codebook whose parts disagree, or that does not fit the descriptor of this analysis.
    #[error("codebook: {0}")]
    Codebook(String),
    /// Matrix shapes that do not fit together.
    #[error("matrix shapes: {0}")]
    Shape(String),
    /// The symmetric eigen-decomposition of PCA did not converge.
    #[error("PCA: eigen-decomposition did not converge")]
    Eigen,
    /// Resampling the motion failed.
    #[error("resampling")]
    Motion(#[from] MotionError),
    /// Body-frame detection failed.
    #[error("body frame")]
    Features(#[from] FeatureError),
}

/// Shorthand for a config error.
pub(crate) fn config_error(field: &'static str, reason: impl Into<String>) -> AnalysisError {
    AnalysisError::Config { field, reason: reason.into() }
}
