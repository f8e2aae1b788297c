//! Lexing: splitting bytes into numbered UTF-8 lines (LF, CRLF or CR endings) and numbers into
//! finite f64 values.

use crate::error::{BvhError, ErrorKind, shorten};

/// One line of the file without its line ending.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line<'a> {
    /// 1-based line number.
    pub(crate) number: usize,
    /// The text, line ending removed.
    pub(crate) text: &'a str,
}

impl<'a> Line<'a> {
    /// The first white-space separated token and the rest of the line (untrimmed at its end).
    pub(crate) fn keyword(&self) -> Option<(&'a str, &'a str)> {
        let text = self.text.trim_start_matches(is_space);
        if text.is_empty() {
            return None;
        }
        let end = text.find(is_space).unwrap_or(text.len());
        Some((&text[..end], &text[end..]))
    }

    /// Whether the line holds only white space.
    pub(crate) fn is_blank(&self) -> bool {
        is_blank(self.text)
    }

    /// An error at this line.
    pub(crate) fn error(&self, kind: ErrorKind) -> BvhError {
        BvhError::new(self.number, kind)
    }

    /// An "expected X, found this line" error.
    pub(crate) fn unexpected(&self, expected: &'static str) -> BvhError {
        let found = shorten(self.text.trim_matches(is_space));
        self.error(ErrorKind::Unexpected { expected, found })
    }
}

/// The separators between tokens: ASCII white space (space, tab, form feed, vertical tab).
pub(crate) fn is_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\x0b' | '\x0c')
}

/// Whether `text` holds only white space.
pub(crate) fn is_blank(text: &str) -> bool {
    text.trim_matches(is_space).is_empty()
}

/// Tokens of `text` separated by [`is_space`].
pub(crate) fn tokens(text: &str) -> impl Iterator<Item = &str> {
    text.split(is_space).filter(|token| !token.is_empty())
}

/// Reads a byte buffer line by line; each line is checked to be UTF-8 when it is read, so the
/// whole parse stays a single linear pass.
#[derive(Debug)]
pub(crate) struct LineReader<'a> {
    bytes: &'a [u8],
    position: usize,
    number: usize,
}

impl<'a> LineReader<'a> {
    /// A reader at the start of `bytes`; a UTF-8 byte order mark is skipped.
    pub(crate) fn new(bytes: &'a [u8]) -> LineReader<'a> {
        let position = if bytes.starts_with(b"\xEF\xBB\xBF") { 3 } else { 0 };
        LineReader { bytes, position, number: 0 }
    }

    /// Number of the last line returned (0 before the first).
    pub(crate) fn last_number(&self) -> usize {
        self.number.max(1)
    }

    /// Bytes not read yet.
    pub(crate) fn remaining_bytes(&self) -> usize {
        self.bytes.len() - self.position
    }

    /// The next line, or `None` at the end. A final line ending does not start another line.
    pub(crate) fn next_line(&mut self) -> Option<Result<Line<'a>, BvhError>> {
        if self.position >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.position..];
        let (content, consumed) = match rest.iter().position(|&b| b == b'\n' || b == b'\r') {
            None => (rest, rest.len()),
            Some(end) if rest[end] == b'\r' && rest.get(end + 1) == Some(&b'\n') => {
                (&rest[..end], end + 2)
            }
            Some(end) => (&rest[..end], end + 1),
        };
        self.position += consumed;
        self.number += 1;
        Some(match std::str::from_utf8(content) {
            Ok(text) => Ok(Line { number: self.number, text }),
            Err(_) => Err(BvhError::new(self.number, ErrorKind::NotUtf8)),
        })
    }

    /// The next non-blank line, or an end-of-file error saying `expected` was still missing.
    pub(crate) fn next_required(&mut self, expected: &'static str) -> Result<Line<'a>, BvhError> {
        match self.next_nonblank() {
            Some(line) => line,
            None => Err(BvhError::new(
                self.last_number(),
                ErrorKind::UnexpectedEnd { expected: expected.to_string() },
            )),
        }
    }

    /// The next line that is not blank, or `None` at the end.
    pub(crate) fn next_nonblank(&mut self) -> Option<Result<Line<'a>, BvhError>> {
        loop {
            match self.next_line()? {
                Ok(line) if line.is_blank() => continue,
                other => return Some(other),
            }
        }
    }
}

/// Parses one number token into a finite f64.
///
/// Accepts what Rust's `f64` parser accepts built only from digits, signs, `.` and `e`/`E`
/// (`12`, `-0`, `.5`, `1.5E-03`), so `NaN`, `inf` and `infinity` are refused; values that
/// overflow to infinity (`1e999`) are refused too.
pub(crate) fn parse_number(token: &str) -> Result<f64, ErrorKind> {
    let plausible = !token.is_empty()
        && token.bytes().all(|b| matches!(b, b'0'..=b'9' | b'+' | b'-' | b'.' | b'e' | b'E'));
    if !plausible {
        return Err(number_error(token));
    }
    match token.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(ErrorKind::NonFinite(shorten(token))),
        Err(_) => Err(ErrorKind::InvalidNumber(shorten(token))),
    }
}

/// The error for a token that is not made of number characters.
fn number_error(token: &str) -> ErrorKind {
    let lower = token.trim_start_matches(['+', '-']).to_ascii_lowercase();
    if matches!(lower.as_str(), "nan" | "inf" | "infinity") {
        ErrorKind::NonFinite(shorten(token))
    } else {
        ErrorKind::InvalidNumber(shorten(token))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_lines(bytes: &[u8]) -> Vec<(usize, String)> {
        let mut reader = LineReader::new(bytes);
        let mut lines = Vec::new();
        while let Some(line) = reader.next_line() {
            let line = line.unwrap();
            lines.push((line.number, line.text.to_string()));
        }
        lines
    }

    #[test]
    fn splits_lf_crlf_cr_and_a_missing_final_newline() {
        let lines = all_lines(b"a\r\nb\nc\rd");
        let texts: Vec<_> = lines.iter().map(|(n, t)| (*n, t.as_str())).collect();
        assert_eq!(texts, [(1, "a"), (2, "b"), (3, "c"), (4, "d")]);
        assert_eq!(all_lines(b"a\n\nb\n").len(), 3);
        assert!(all_lines(b"").is_empty());
    }

    #[test]
    fn reports_non_utf8_with_its_line() {
        let mut reader = LineReader::new(b"ok\n\xff\xfe\n");
        assert!(reader.next_line().unwrap().is_ok());
        let error = reader.next_line().unwrap().unwrap_err();
        assert_eq!((error.line, error.kind), (2, ErrorKind::NotUtf8));
    }

    #[test]
    fn numbers_are_finite_and_plain() {
        assert_eq!(parse_number("1.5E-03"), Ok(0.0015));
        assert!(parse_number("-0").unwrap().is_sign_negative());
        assert_eq!(parse_number(".5"), Ok(0.5));
        for bad in ["NaN", "inf", "-inf", "infinity", "1e999", "1,5", "", "1e", "--1", "0x10"] {
            assert!(parse_number(bad).is_err(), "{bad}");
        }
        assert!(matches!(parse_number("nan"), Err(ErrorKind::NonFinite(_))));
    }

    #[test]
    fn keyword_splits_the_first_token() {
        let line = Line { number: 1, text: "\tJOINT  mixamorig:Left Arm " };
        assert_eq!(line.keyword(), Some(("JOINT", "  mixamorig:Left Arm ")));
        assert!(Line { number: 1, text: " \t" }.is_blank());
    }
}
