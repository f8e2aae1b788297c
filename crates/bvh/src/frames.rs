//! The MOTION section: `Frames:`, `Frame Time:` and one line of channel values per frame, with the
//! lenient/strict handling of frame-count mismatches and a truncated last line.

use crate::error::{BvhError, ErrorKind, Warning, shorten};
use crate::lines::{Line, LineReader, is_blank, is_space, parse_number, tokens};

/// What the MOTION section holds.
#[derive(Debug)]
pub(crate) struct MotionSection {
    pub(crate) frame_time_secs: f64,
    pub(crate) num_frames: usize,
    /// (num_frames, num_channels), row-major.
    pub(crate) values: Vec<f64>,
}

/// Reads from `MOTION` to the end of the file for a hierarchy of `num_channels` channels.
pub(crate) fn parse_motion(
    reader: &mut LineReader<'_>,
    num_channels: usize,
    strict: bool,
    warnings: &mut Vec<Warning>,
) -> Result<MotionSection, BvhError> {
    let motion = reader.next_required("MOTION")?;
    match motion.keyword() {
        Some((keyword, rest)) if keyword.eq_ignore_ascii_case("MOTION") && is_blank(rest) => {}
        Some((keyword, _)) if keyword.starts_with('}') => {
            return Err(motion.error(ErrorKind::UnmatchedClose));
        }
        Some((keyword, rest)) if keyword.eq_ignore_ascii_case("ROOT") => {
            let name = shorten(rest.trim_matches(is_space));
            return Err(motion.error(ErrorKind::MultipleRoots(name)));
        }
        _ => return Err(motion.unexpected("MOTION")),
    }
    let frames_line = reader.next_required("Frames:")?;
    let Some(count) = label_value(frames_line.text, &["frames"]) else {
        return Err(frames_line.unexpected("Frames:"));
    };
    let declared: u64 = count
        .parse()
        .map_err(|_| frames_line.error(ErrorKind::InvalidFrameCount(shorten(count))))?;
    let time_line = reader.next_required("Frame Time:")?;
    let Some(time) = label_value(time_line.text, &["frame", "time"]) else {
        return Err(time_line.unexpected("Frame Time:"));
    };
    let frame_time_secs = parse_number(time).map_err(|kind| time_line.error(kind))?;
    if frame_time_secs <= 0.0 {
        return Err(time_line.error(ErrorKind::BadFrameTime(shorten(time))));
    }
    let (num_frames, values) =
        parse_frames(reader, num_channels, declared, frames_line.number, strict, warnings)?;
    Ok(MotionSection { frame_time_secs, num_frames, values })
}

/// The data lines after `Frame Time:`.
fn parse_frames(
    reader: &mut LineReader<'_>,
    num_channels: usize,
    declared: u64,
    frames_line: usize,
    strict: bool,
    warnings: &mut Vec<Warning>,
) -> Result<(usize, Vec<f64>), BvhError> {
    // Never trust the declared count for memory: each value takes at least two bytes.
    let room = reader.remaining_bytes() / 2 / num_channels.max(1) + 1;
    let capacity = usize::try_from(declared).unwrap_or(usize::MAX).min(room);
    let mut values = Vec::with_capacity(capacity * num_channels);
    let mut num_frames = 0usize;
    // A line with too few values: fine only if it turns out to be the last one.
    let mut short: Option<(usize, usize)> = None;
    while let Some(line) = reader.next_line() {
        let line = line?;
        if num_channels > 0 && line.is_blank() {
            continue;
        }
        if let Some((number, found)) = short {
            return Err(value_count(number, num_channels, found));
        }
        let found = read_values(&line, num_channels, &mut values)?;
        if found == num_channels {
            num_frames += 1;
        } else {
            values.truncate(num_frames * num_channels);
            short = Some((line.number, found));
        }
    }
    if let Some((number, found)) = short {
        if strict || num_frames == 0 {
            return Err(value_count(number, num_channels, found));
        }
        warnings.push(Warning {
            line: number,
            message: format!(
                "dropped a truncated last frame: expected {num_channels} values, found {found}"
            ),
        });
    }
    if num_frames == 0 && declared > 0 {
        let kind = ErrorKind::NoFrameData { declared, values: num_channels };
        return Err(BvhError::new(reader.last_number(), kind));
    }
    if num_frames as u64 != declared {
        if strict {
            let kind = ErrorKind::FrameCount { declared, found: num_frames };
            return Err(BvhError::new(frames_line, kind));
        }
        warnings.push(Warning {
            line: frames_line,
            message: format!(
                "Frames: declares {declared} frames but the data has {num_frames}; \
                 using all {num_frames}"
            ),
        });
    }
    Ok((num_frames, values))
}

/// Appends the values of one data line (at most `expected`); returns how many the line has.
fn read_values(line: &Line<'_>, expected: usize, values: &mut Vec<f64>) -> Result<usize, BvhError> {
    let mut found = 0;
    for token in tokens(line.text) {
        if found == expected {
            let found = expected + 1 + tokens(line.text).skip(expected + 1).count();
            return Err(value_count(line.number, expected, found));
        }
        values.push(parse_number(token).map_err(|kind| line.error(kind))?);
        found += 1;
    }
    Ok(found)
}

fn value_count(line: usize, expected: usize, found: usize) -> BvhError {
    BvhError::new(line, ErrorKind::ValueCount { expected, found })
}

/// If `text` is the label `words` (ASCII case ignored, any white space between and around the
/// words, an optional `:`), the trimmed value after it.
fn label_value<'a>(text: &'a str, words: &[&str]) -> Option<&'a str> {
    let mut rest = text;
    for word in words {
        rest = rest.trim_start_matches(is_space);
        let head = rest.get(..word.len())?;
        if !head.eq_ignore_ascii_case(word) {
            return None;
        }
        rest = &rest[word.len()..];
    }
    rest = rest.trim_start_matches(is_space);
    rest = rest.strip_prefix(':').unwrap_or(rest);
    let value = rest.trim_matches(is_space);
    (!value.is_empty()).then_some(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_ignore_case_spacing_and_colon() {
        assert_eq!(label_value("Frames: 12", &["frames"]), Some("12"));
        assert_eq!(label_value("FRAMES:12 ", &["frames"]), Some("12"));
        assert_eq!(label_value("Frame Time:\t0.04", &["frame", "time"]), Some("0.04"));
        assert_eq!(label_value("frame  time 0.04", &["frame", "time"]), Some("0.04"));
        assert_eq!(label_value("Frame Time: 0.04", &["frames"]), None);
        assert_eq!(label_value("Frames:", &["frames"]), None);
    }
}
