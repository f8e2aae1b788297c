//! The requested output length of a retiming, and its resolution to an exact number of frames.

use serde::{Deserialize, Serialize};

/// Largest output, as a multiple of the input length, that any method is asked to produce.
pub const MAX_SCALE: f64 = 100.0;

/// How long the result must be.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetLength {
    /// Exactly this many frames (at the input's frame rate).
    Frames(usize),
    /// This many seconds, rounded to the nearest frame at the input's frame rate.
    Seconds(f64),
    /// This multiple of the input's length, rounded to the nearest frame.
    Scale(f64),
}

/// Why a target length cannot be met.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TargetError {
    /// The number is zero, negative, NaN or infinite.
    #[error("the target length must be a positive finite number, got {0}")]
    NotPositive(f64),
    /// The resolved length is zero frames.
    #[error("the target length rounds to 0 frames; ask for at least 1")]
    Empty,
    /// The input has no frames to retime.
    #[error("the input has no frames")]
    EmptyInput,
    /// The resolved length is more than [`MAX_SCALE`] times the input.
    #[error("{frames} frames is more than {MAX_SCALE}x the input's {input} frames")]
    TooLong {
        /// Resolved target length in frames.
        frames: usize,
        /// Input length in frames.
        input: usize,
    },
}

impl TargetLength {
    /// Resolves to an exact frame count for an input of `input_frames` frames at
    /// `frame_time_secs` seconds per frame.
    pub fn resolve(self, input_frames: usize, frame_time_secs: f64) -> Result<usize, TargetError> {
        if input_frames == 0 {
            return Err(TargetError::EmptyInput);
        }
        let frames = match self {
            TargetLength::Frames(frames) => frames,
            TargetLength::Seconds(seconds) => {
                positive(seconds)?;
                rounded(seconds / frame_time_secs, input_frames)?
            }
            TargetLength::Scale(scale) => {
                positive(scale)?;
                rounded(scale * input_frames as f64, input_frames)?
            }
        };
        if frames == 0 {
            return Err(TargetError::Empty);
        }
        if frames as f64 > MAX_SCALE * input_frames as f64 {
            return Err(TargetError::TooLong { frames, input: input_frames });
        }
        Ok(frames)
    }
}

fn positive(value: f64) -> Result<(), TargetError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(TargetError::NotPositive(value)) }
}

fn rounded(frames: f64, input: usize) -> Result<usize, TargetError> {
    let limit = MAX_SCALE * input as f64;
    if frames > limit {
        return Err(TargetError::TooLong { frames: frames.min(usize::MAX as f64) as usize, input });
    }
    Ok(frames.round() as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_each_kind() {
        assert_eq!(TargetLength::Frames(600).resolve(1000, 1.0 / 30.0), Ok(600));
        assert_eq!(TargetLength::Seconds(20.0).resolve(1000, 1.0 / 30.0), Ok(600));
        assert_eq!(TargetLength::Scale(0.5).resolve(1097, 1.0 / 120.0), Ok(549));
        // 23.976 fps: 10 s is 239.76 frames, rounded to 240.
        assert_eq!(TargetLength::Seconds(10.0).resolve(100, 0.0417083750417), Ok(240));
    }

    #[test]
    fn rejects_impossible_targets() {
        assert_eq!(TargetLength::Frames(0).resolve(10, 0.1), Err(TargetError::Empty));
        assert_eq!(TargetLength::Scale(0.01).resolve(10, 0.1), Err(TargetError::Empty));
        assert!(matches!(
            TargetLength::Scale(-1.0).resolve(10, 0.1),
            Err(TargetError::NotPositive(_))
        ));
        assert!(matches!(
            TargetLength::Seconds(f64::NAN).resolve(10, 0.1),
            Err(TargetError::NotPositive(_))
        ));
        assert!(matches!(
            TargetLength::Scale(1e300).resolve(10, 0.1),
            Err(TargetError::TooLong { .. })
        ));
        assert!(matches!(
            TargetLength::Frames(1001).resolve(10, 0.1),
            Err(TargetError::TooLong { .. })
        ));
        assert_eq!(TargetLength::Frames(5).resolve(0, 0.1), Err(TargetError::EmptyInput));
    }

    #[test]
    fn serializes_as_tagged_values() {
        let json = serde_json::to_string(&TargetLength::Scale(0.5)).unwrap();
        assert_eq!(json, r#"{"scale":0.5}"#);
    }
}
