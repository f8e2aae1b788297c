//! Why a picture could not be made: typed errors with the clip or setting they concern.

use mosum_features::FeatureError;

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The list of motions is empty.
    #[error("no motions to render")]
    NoMotions,
    /// A motion has no frames.
    #[error("motion '{label}' has no frames")]
    EmptyMotion {
        /// The motion's label.
        label: String,
    },
    /// No joint position of a motion is finite (values overflowed), so nothing can be drawn.
    #[error("motion '{label}' has no finite joint positions to draw")]
    NoFinitePositions {
        /// The motion's label.
        label: String,
    },
    /// The body frame (up axis, body height, floor) of a motion could not be detected.
    #[error("motion '{label}': {source}")]
    Body {
        /// The motion's label.
        label: String,
        /// What went wrong.
        #[source]
        source: FeatureError,
    },
    /// A setting is out of range.
    #[error("{field}: {reason}")]
    Config {
        /// The setting, as its serde path (`"plot.width"`).
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// The timeline has no frames, or its arrays disagree with its frame count.
    #[error("timeline: {0}")]
    Timeline(String),
    /// The picture would be too large to allocate.
    #[error("picture of {width} x {height} pixels is too large")]
    TooLarge {
        /// Width in pixels.
        width: u64,
        /// Height in pixels.
        height: u64,
    },
    /// The image encoder failed.
    #[error("encoding {format}: {message}")]
    Encode {
        /// `"PNG"` or `"GIF"`.
        format: &'static str,
        /// The encoder's message.
        message: String,
    },
}

impl RenderError {
    /// A [`RenderError::Config`] error.
    pub(crate) fn config(field: &'static str, reason: impl Into<String>) -> RenderError {
        RenderError::Config { field, reason: reason.into() }
    }
}
