//! Reading OBJ and MTL text: lines (lossily decoded, of bounded length), words, numbers and
//! indices.

use std::borrow::Cow;
use std::io::{BufRead, Read};
use std::path::Path;
use std::str::FromStr;

use crate::escape;
use crate::files::{self, ReadError};

use super::{MAX_LINE_BYTES, MeshError};

/// A string from the file, quoted and escaped for a one-line message, at most 40 characters.
pub(super) fn show(s: &str) -> String {
    let mut t: String = s.chars().take(40).collect();
    if t.len() < s.len() {
        t.push('…');
    }
    format!("{t:?}")
}

/// An OBJ or MTL read a line at a time: each line lossily decoded (with a warning at the first
/// line that is not valid UTF-8), without its line ending and, on the first line, without a
/// byte-order mark.
pub(super) struct Lines<'p, R> {
    reader: R,
    path: &'p Path,
    buffer: Vec<u8>,
    /// The 1-based number of the line last read.
    number: usize,
    warned: bool,
}

impl<'p, R: BufRead> Lines<'p, R> {
    pub(super) fn new(reader: R, path: &'p Path) -> Self {
        Lines {
            reader,
            path,
            buffer: Vec::new(),
            number: 0,
            warned: false,
        }
    }

    /// The next line (`None` at the end of the file); an error for a line longer than
    /// [`MAX_LINE_BYTES`] or a read error. `warnings` gets the UTF-8 warning, if any.
    pub(super) fn next(
        &mut self,
        warnings: Option<&mut Vec<String>>,
    ) -> Result<Option<(usize, Cow<'_, str>)>, MeshError> {
        self.buffer.clear();
        let read = (&mut self.reader)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut self.buffer)
            .map_err(|e| MeshError::Read {
                path: self.path.to_owned(),
                source: ReadError::Io(e),
            })?;
        if read == 0 {
            return Ok(None);
        }
        self.number += 1;
        if self.buffer.len() > MAX_LINE_BYTES {
            return Err(MeshError::Syntax {
                path: self.path.to_owned(),
                line: self.number,
                message: format!(
                    "the line is longer than {}, the longest vkshade reads",
                    files::bytes(MAX_LINE_BYTES as u64)
                ),
            });
        }
        let mut bytes = &self.buffer[..];
        if let Some(b) = bytes.strip_suffix(b"\n") {
            bytes = b.strip_suffix(b"\r").unwrap_or(b);
        }
        if self.number == 1 {
            bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
        }
        // `from_utf8` is the fast check; the lossy decoder only for a line that needs it.
        let text = match std::str::from_utf8(bytes) {
            Ok(text) => Cow::Borrowed(text),
            Err(_) => String::from_utf8_lossy(bytes),
        };
        if let (Cow::Owned(_), false, Some(warnings)) = (&text, self.warned, warnings) {
            self.warned = true;
            warnings.push(format!(
                "{}:{}: not valid UTF-8; decoded lossily (invalid bytes became U+FFFD)",
                escape::path(self.path),
                self.number
            ));
        }
        Ok(Some((self.number, text)))
    }
}

/// How many whitespace-separated words `text` has before one that starts a comment (`#`), as
/// `split_whitespace` counts them; ASCII text without decoding it.
pub(super) fn word_count(text: &str) -> usize {
    if !text.is_ascii() {
        return text
            .split_whitespace()
            .take_while(|w| !w.starts_with('#'))
            .count();
    }
    // The ASCII white space of `char::is_whitespace`: tab to carriage return, and space.
    let space = |b: u8| b == b' ' || (b'\t'..=b'\r').contains(&b);
    let (mut count, mut in_word) = (0, false);
    for &b in text.as_bytes() {
        if space(b) {
            in_word = false;
        } else if !in_word {
            if b == b'#' {
                break;
            }
            in_word = true;
            count += 1;
        }
    }
    count
}

/// The rest of a line after its first word, trimmed.
pub(super) fn rest_of<'a>(line: &'a str, keyword: &str) -> &'a str {
    line.trim_start().get(keyword.len()..).unwrap_or("").trim()
}

/// The first `n` words parsed as f32, or `None` if there are fewer or one does not parse.
pub(super) fn floats<'a>(words: &mut impl Iterator<Item = &'a str>, n: usize) -> Option<Vec<f32>> {
    let v: Vec<f32> = words
        .take(n)
        .map(f32::from_str)
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == n).then_some(v)
}

/// The 1-based absolute index of OBJ index `x` when `count` elements are defined so far:
/// 1..=count as is, −1..=−count counting back from the last; `None` for 0 or out of range.
pub(super) fn resolve(x: isize, count: usize) -> Option<usize> {
    let count = isize::try_from(count).ok()?;
    let abs = if x < 0 { count.checked_add(x)? + 1 } else { x };
    (1..=count).contains(&abs).then_some(abs as usize)
}
