//! Errors of encoding, decoding and configuring feature matrices.

use mosum_motion::MotionError;

/// Why a motion could not be encoded, a matrix decoded, or a config accepted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FeatureError {
    /// A config value is out of range.
    #[error("config: {field}: {reason}")]
    Config {
        /// Dotted path of the offending field, e.g. `contacts.height_threshold`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A configured foot joint name is not in the skeleton.
    #[error("foot joint '{0}' is not in the skeleton")]
    UnknownFootJoint(String),
    /// A data array has the wrong length for the layout.
    #[error(
        "feature data: expected {expected} values ({num_frames} frames x {num_channels} channels), found {found}"
    )]
    Shape {
        /// Frames implied by the caller.
        num_frames: usize,
        /// Channels of the layout.
        num_channels: usize,
        /// Expected length.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// The layout, the statistics and the metadata of a matrix do not fit together.
    #[error("feature matrix parts disagree: {0}")]
    Mismatch(String),
    /// A feature value is NaN or infinite.
    #[error("frame {frame}, channel {channel}: value is not finite")]
    NonFinite {
        /// Frame index.
        frame: usize,
        /// Channel index.
        channel: usize,
    },
    /// The decoded arrays do not make a valid motion.
    #[error("decoded motion")]
    Motion(#[from] MotionError),
}
