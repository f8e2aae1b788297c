//! The reader's entry point: bytes in, a [`BvhFile`] and the tolerated problems out.

use crate::error::{BvhError, Warning};
use crate::frames::parse_motion;
use crate::hierarchy::parse_hierarchy;
use crate::lines::LineReader;
use crate::model::{BvhFile, is_writable_name};

/// How forgiving [`parse`] is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// `false` (the default): a `Frames:` count that differs from the data, a truncated last data
    /// line and a joint without a `CHANNELS` line are tolerated and reported as [`Warning`]s.
    /// `true`: each of these is an error.
    pub strict: bool,
}

/// A parsed file and what the lenient reader tolerated on the way.
#[derive(Clone, Debug, PartialEq)]
pub struct Parsed {
    /// The file.
    pub file: BvhFile,
    /// Problems tolerated (always empty with `strict: true`), in file order.
    pub warnings: Vec<Warning>,
}

/// Parses a whole BVH file from bytes in one linear pass.
///
/// Accepts any rotation order per joint, any subset and order of channels (`CHANNELS 0` too),
/// End Sites or none, LF/CRLF/CR and mixed line endings, tabs, scientific notation and keywords
/// in any ASCII case. Joint names are the rest of the `ROOT`/`JOINT` line, trimmed. The data
/// section uses every complete data line (blank lines are skipped); see [`ReadOptions`] for what
/// happens when it disagrees with `Frames:`. Errors carry the 1-based line.
pub fn parse(bytes: &[u8], options: &ReadOptions) -> Result<Parsed, BvhError> {
    let mut reader = LineReader::new(bytes);
    let mut warnings = Vec::new();
    let joints = parse_hierarchy(&mut reader, options.strict, &mut warnings)?;
    debug_assert!(joints.iter().all(|joint| is_writable_name(&joint.name)));
    let num_channels = joints.iter().map(|joint| joint.channels.len()).sum();
    let motion = parse_motion(&mut reader, num_channels, options.strict, &mut warnings)?;
    let file =
        BvhFile::new_unchecked(joints, motion.frame_time_secs, motion.num_frames, motion.values);
    warnings.sort_by_key(|warning| warning.line);
    Ok(Parsed { file, warnings })
}
