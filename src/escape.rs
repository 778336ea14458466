//! Control characters in the names, paths and text that messages quote, escaped.
//!
//! A scene's object names, a mesh's path or a line of a student's shader come from the user: a
//! name holding `\u{1b}[2J` would clear the terminal when an error prints it, and one holding a
//! newline would make one error look like two lines (a forged `ok:` line). Every message that
//! quotes such a string shows it through [`text`] or [`path`], which write control characters
//! (and the Unicode controls that reorder text on screen) as Rust escapes (`\u{1b}`, `\n`) and
//! everything else as it is.
//!
//! This file depends on nothing but std: `build.rs` includes it too (through
//! `src/shader_compiler.rs`).

use std::borrow::Cow;
use std::fmt;
use std::path::Path;

/// Whether `c` must not reach a terminal raw: C0 and C1 controls and DEL, and the bidirectional
/// embeddings, overrides and isolates, which reorder what is displayed.
pub fn is_unsafe(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `s` with every [`is_unsafe`] character escaped; borrowed when there is none.
pub fn escaped(s: &str) -> Cow<'_, str> {
    if !s.chars().any(is_unsafe) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if is_unsafe(c) {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// A string shown with its control characters escaped (see [`text`]).
pub struct Text<'a>(&'a str);

impl fmt::Display for Text<'_> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&escaped(self.0))
    }
}

/// `s` for a message: its control characters escaped.
pub fn text(s: &str) -> Text<'_> {
    Text(s)
}

/// A path shown as [`Path::display`] shows it, with its control characters escaped.
pub struct Shown<'a>(&'a Path);

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&escaped(&self.0.to_string_lossy()))
    }
}

/// `p` for a message: [`Path::display`] with its control characters escaped.
pub fn path(p: &Path) -> Shown<'_> {
    Shown(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_escaped_and_the_rest_is_kept() {
        assert_eq!(escaped("plain é ✓"), "plain é ✓");
        assert!(matches!(escaped("plain"), Cow::Borrowed(_)));
        assert_eq!(escaped("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(escaped("x\nok: y"), "x\\nok: y");
        assert_eq!(escaped("\r\t\u{7f}\u{85}"), "\\r\\t\\u{7f}\\u{85}");
        assert_eq!(escaped("\u{202e}txt"), "\\u{202e}txt");
        assert_eq!(
            path(Path::new("/tmp/a\nb.obj")).to_string(),
            "/tmp/a\\nb.obj"
        );
        assert_eq!(text("\u{0}").to_string(), "\\0");
    }
}
