//! User overrides of the analysis, `--keep A-B` and `--drop A-B`: a range of frames, or of
//! seconds with an `s` suffix (`120-300`, `4s-10s`, `4-10s`, `4.5-10.25s`).

use std::ops::Range;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A user range, end exclusive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UserRange {
    /// Frames `start..end`.
    Frames(Range<usize>),
    /// Seconds `start..end`.
    Secs {
        /// Start, seconds.
        start: f64,
        /// End, seconds.
        end: f64,
    },
}

/// Why a range does not parse.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("range {text:?}: {reason} (expected A-B in frames, or seconds with an s suffix)")]
pub struct UserRangeError {
    /// The text given.
    pub text: String,
    /// What is wrong.
    pub reason: &'static str,
}

impl UserRange {
    /// The range in frames at `fps` frames per second (seconds rounded to the nearest frame).
    pub fn to_frames(&self, fps: f64) -> Range<usize> {
        match self {
            UserRange::Frames(r) => r.clone(),
            UserRange::Secs { start, end } => {
                let frame = |secs: f64| (secs * fps).round().max(0.0) as usize;
                frame(*start)..frame(*end)
            }
        }
    }
}

impl FromStr for UserRange {
    type Err = UserRangeError;

    fn from_str(text: &str) -> Result<UserRange, UserRangeError> {
        let error = |reason| UserRangeError { text: text.into(), reason };
        let trimmed = text.trim();
        let (a, b) = trimmed.split_once('-').ok_or_else(|| error("no '-'"))?;
        let (a, b) = (a.trim(), b.trim());
        let secs = b.ends_with('s');
        if a.ends_with('s') && !secs {
            return Err(error("only the start has an s suffix"));
        }
        if secs {
            let parse = |s: &str| s.trim_end_matches('s').trim().parse::<f64>();
            let (start, end) = (parse(a), parse(b));
            let (Ok(start), Ok(end)) = (start, end) else { return Err(error("not a number")) };
            if !(start.is_finite() && end.is_finite() && 0.0 <= start && start < end) {
                return Err(error("needs 0 <= A < B"));
            }
            return Ok(UserRange::Secs { start, end });
        }
        let (Ok(start), Ok(end)) = (a.parse::<usize>(), b.parse::<usize>()) else {
            return Err(error("not a whole number of frames"));
        };
        if start >= end {
            return Err(error("needs A < B"));
        }
        Ok(UserRange::Frames(start..end))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_frames_and_seconds() {
        assert_eq!("120-300".parse(), Ok(UserRange::Frames(120..300)));
        let secs: UserRange = "4-10.5s".parse().unwrap();
        assert_eq!(secs, UserRange::Secs { start: 4.0, end: 10.5 });
        assert_eq!(secs.to_frames(30.0), 120..315);
        assert_eq!("4s-10s".parse::<UserRange>().unwrap().to_frames(30.0), 120..300);
        for bad in ["10", "5-3", "4s-10", "a-b", "-3-4s"] {
            assert!(bad.parse::<UserRange>().is_err(), "{bad}");
        }
    }
}
