//! Parse errors and warnings, each tied to the 1-based line of the file where it was found.

use std::fmt;

/// A BVH file that could not be read: the 1-based line and what was wrong there.
///
/// Displays as `line 812: expected 96 values, found 95`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {kind}")]
pub struct BvhError {
    /// 1-based line number (for problems at the end of the file, the last line).
    pub line: usize,
    /// What was wrong.
    pub kind: ErrorKind,
}

impl BvhError {
    pub(crate) fn new(line: usize, kind: ErrorKind) -> BvhError {
        BvhError { line, kind }
    }
}

/// What was wrong with a BVH file; each message says what was expected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ErrorKind {
    /// The file has no content (or only white space).
    #[error("the file is empty, expected a BVH HIERARCHY")]
    Empty,
    /// A line is not valid UTF-8 (binary data or another text encoding).
    #[error("the text is not valid UTF-8 (binary data or another encoding)")]
    NotUtf8,
    /// Something other than what the grammar allows at this point.
    #[error("expected {expected}, found '{found}'")]
    Unexpected {
        /// What the grammar allows here.
        expected: &'static str,
        /// The text found (shortened).
        found: String,
    },
    /// The file ends before the hierarchy or the motion header is complete.
    #[error("unexpected end of file, expected {expected}")]
    UnexpectedEnd {
        /// What was still missing.
        expected: String,
    },
    /// A `}` without a matching `{`.
    #[error("'}}' without a matching '{{'")]
    UnmatchedClose,
    /// A token that should be a number is not one.
    #[error("expected a number, found '{0}'")]
    InvalidNumber(String),
    /// A number that parses but is NaN or infinite (or overflows to infinity).
    #[error("expected a finite number, found '{0}'")]
    NonFinite(String),
    /// The `Frames:` count is not a non-negative integer.
    #[error("expected a whole number of frames, found '{0}'")]
    InvalidFrameCount(String),
    /// The frame time is zero or negative.
    #[error("expected a positive frame time in seconds, found {0}")]
    BadFrameTime(String),
    /// A `ROOT` or `JOINT` line without a name.
    #[error("expected a joint name after {0}")]
    MissingName(&'static str),
    /// A name that cannot be written back unchanged.
    #[error("the joint name '{0}' cannot be written back (it ends with '{{')")]
    UnwritableName(String),
    /// Two joints share a name.
    #[error("expected unique joint names, '{name}' is already used on line {first_line}")]
    DuplicateName {
        /// The shared name.
        name: String,
        /// Line of the first joint with that name.
        first_line: usize,
    },
    /// A channel name other than `[XYZ]position` / `[XYZ]rotation`.
    #[error("expected a channel name like Xposition or Zrotation, found '{0}'")]
    UnknownChannel(String),
    /// A `CHANNELS` count that differs from the number of names listed.
    #[error("CHANNELS declares {declared} channels, found {found} names")]
    ChannelCount {
        /// The declared count (as written).
        declared: String,
        /// Names listed on the line.
        found: usize,
    },
    /// A second `ROOT`.
    #[error("expected one ROOT, found a second ROOT '{0}'")]
    MultipleRoots(String),
    /// An `OFFSET` or `CHANNELS` line repeated within one block, or after its child joints.
    #[error("{what} {problem}")]
    Misplaced {
        /// The keyword.
        what: &'static str,
        /// What is wrong with where it is.
        problem: &'static str,
    },
    /// A joint or End Site closed without an `OFFSET`.
    #[error("expected an OFFSET in {0} before its '}}'")]
    MissingOffset(String),
    /// A joint closed without a `CHANNELS` line (an error only when strict).
    #[error("expected a CHANNELS line in joint '{0}'")]
    MissingChannels(String),
    /// The wrong number of numbers on an `OFFSET` or data line.
    #[error("expected {expected} values, found {found}")]
    ValueCount {
        /// How many the hierarchy requires.
        expected: usize,
        /// How many the line has.
        found: usize,
    },
    /// The number of data lines differs from `Frames:` (an error only when strict).
    #[error("Frames: declares {declared} frames, found {found} complete data lines")]
    FrameCount {
        /// The declared count.
        declared: u64,
        /// Complete data lines found.
        found: usize,
    },
    /// `Frames:` promises frames but there is no data at all.
    #[error("expected {declared} frames of {values} values, found no frame data")]
    NoFrameData {
        /// The declared count.
        declared: u64,
        /// Values per frame.
        values: usize,
    },
}

/// A problem the lenient reader tolerated (each is an error with `strict: true`).
///
/// Displays as `line 9: ...`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// 1-based line number.
    pub line: usize,
    /// What was tolerated and what the reader did about it.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

/// At most 40 characters of `text`, for error messages.
pub(crate) fn shorten(text: &str) -> String {
    const MAX: usize = 40;
    match text.char_indices().nth(MAX) {
        None => text.to_string(),
        Some((end, _)) => format!("{}...", &text[..end]),
    }
}
