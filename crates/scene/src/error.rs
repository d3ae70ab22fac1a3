//! The typed error of reading a scene file.
//!
//! Every [`SceneError`] displays as ONE line that names the file and the field path exactly as
//! `meshes/scenes/SCHEMA.md` writes it (`solid.holes[1].radius`, `loads[0].depths[2]`), the
//! offending value where there is one, and the rule it breaks:
//!
//! ```text
//! meshes/scenes/bad.toml: material.poisson = 0.5: must lie in the open interval (-1, 0.5)
//! ```

use std::path::PathBuf;

/// The pseudo field path of a TOML syntax error (the file is not TOML at all).
pub const SYNTAX_FIELD: &str = "toml";

/// The pseudo field path of a file that cannot be read.
pub const FILE_FIELD: &str = "file";

/// The largest scene file read (bytes, 1 MiB). The largest scene the schema allows (64 holes,
/// 64 loads of 64 depths each) takes about 150 kB; a larger file is refused before it is parsed,
/// so that a hostile file (a million holes, `/dev/zero`) costs neither minutes nor gigabytes.
pub use crate::limits::MAX_SCENE_BYTES;

/// Values shown in messages are cut to this many characters (a 100 kB string stays readable).
pub const MAX_SHOWN_CHARS: usize = 60;

/// Why a scene file was refused. Each variant names the file and the field path; fix the field
/// that the message names and read the file again.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read (missing, unreadable, not UTF-8).
    #[error("{}: cannot read the scene file: {}", file.display(), one_line(message))]
    Io {
        /// The scene file.
        file: PathBuf,
        /// What the operating system (or the UTF-8 decoder) said.
        message: String,
    },
    /// The file is larger than [`MAX_SCENE_BYTES`].
    #[error("{}: file: more than {MAX_SCENE_BYTES} bytes{}: a scene file holds at most 1 MiB", file.display(), size.map(|n| format!(" ({n} bytes)")).unwrap_or_default())]
    TooLarge {
        /// The scene file.
        file: PathBuf,
        /// Its size (bytes) where the operating system tells it.
        size: Option<u64>,
    },
    /// The file is not valid TOML; `line` and `column` are 1-based.
    #[error("{}: toml (line {line}, column {column}): {}", file.display(), one_line(message))]
    Syntax {
        /// The scene file.
        file: PathBuf,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column (in characters) of the error.
        column: usize,
        /// The parser's description.
        message: String,
    },
    /// A key that the schema does not know (including a `radius` on a square hole, a `side` on a
    /// round hole, `depths` on a `force` load and `force` on an `indent` load).
    #[error("{}: {}: unknown key{}", file.display(), shorten(field, 4 * MAX_SHOWN_CHARS), hint.as_deref().map(|h| format!(" ({h})")).unwrap_or_default())]
    UnknownKey {
        /// The scene file.
        file: PathBuf,
        /// The full path of the unknown key, e.g. `solid.holes[0].radius`.
        field: String,
        /// What the key should probably have been, if known.
        hint: Option<String>,
    },
    /// A value of the wrong TOML type or shape (a string for a float, two entries for three).
    #[error("{}: {}{}: {}", file.display(), shorten(field, 4 * MAX_SHOWN_CHARS), location(*line, *column), one_line(message))]
    Type {
        /// The scene file.
        file: PathBuf,
        /// The field path.
        field: String,
        /// 1-based line of the value, 0 if unknown.
        line: usize,
        /// 1-based column of the value, 0 if unknown.
        column: usize,
        /// What was expected.
        message: String,
    },
    /// A required field or table is absent.
    #[error("{}: {field}: missing; it is required", file.display())]
    Missing {
        /// The scene file.
        file: PathBuf,
        /// The field path of the missing field.
        field: String,
    },
    /// A value that breaks one of the schema's rules.
    #[error("{}: {field} = {value}: {rule}", file.display())]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// The field path, e.g. `material.poisson`.
        field: String,
        /// The offending value as written in messages (`0.5`, `nan`, `"top"`).
        value: String,
        /// The rule the value breaks.
        rule: String,
    },
}

impl SceneError {
    /// The field path the error is about, as SCHEMA.md writes it (`toml` for a syntax error,
    /// `file` for an unreadable file).
    pub fn field(&self) -> &str {
        match self {
            SceneError::Io { .. } | SceneError::TooLarge { .. } => FILE_FIELD,
            SceneError::Syntax { .. } => SYNTAX_FIELD,
            SceneError::UnknownKey { field, .. }
            | SceneError::Type { field, .. }
            | SceneError::Missing { field, .. }
            | SceneError::Invalid { field, .. } => field,
        }
    }

    /// The scene file the error is about.
    pub fn file(&self) -> &std::path::Path {
        match self {
            SceneError::Io { file, .. }
            | SceneError::TooLarge { file, .. }
            | SceneError::Syntax { file, .. }
            | SceneError::UnknownKey { file, .. }
            | SceneError::Type { file, .. }
            | SceneError::Missing { file, .. }
            | SceneError::Invalid { file, .. } => file,
        }
    }
}

fn location(line: usize, column: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(" (line {line}, column {column})")
    }
}

/// Collapses every whitespace run into one space, so that messages taken from parsers stay on
/// one line, and cuts a text longer than `4 * MAX_SHOWN_CHARS` characters (a parser's message
/// that quotes a huge value) to its start and its length.
pub(crate) fn one_line(text: &str) -> String {
    shorten(&text.split_whitespace().collect::<Vec<_>>().join(" "), 4 * MAX_SHOWN_CHARS)
}

/// `text` if it has at most `max` characters, else its first `max` characters, `...` and its
/// length: `AAAA... (200000 characters)`.
pub fn shorten(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_owned();
    }
    let head: String = text.chars().take(max).collect();
    format!("{head}... ({n} characters)")
}

/// Formats a float the way scene-file messages show values: `nan`, `inf`, `-inf`, or the
/// shortest representation that reads back to the same number (`0.5`, `1e-7`, `3000000.0`).
pub fn format_float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".to_owned() } else { "-inf".to_owned() }
    } else {
        format!("{x:?}")
    }
}

/// Formats a string value as messages show it: in double quotes, with every character a reader
/// could not see written as an escape (see [`escape_str`]), cut to [`MAX_SHOWN_CHARS`]
/// characters of the value (`"AAAA..." (200000 characters)`). A trailing space stays inside the
/// quotes (`"force_center "`), a line break shows as `\n` (`"two\nlines"`). Python:
/// `fem_reference.scene.format_str`, which gives the same text.
pub(crate) fn format_str(s: &str) -> String {
    let n = s.chars().count();
    if n <= MAX_SHOWN_CHARS {
        format!("\"{}\"", escape_str(s))
    } else {
        let head: String = s.chars().take(MAX_SHOWN_CHARS).collect();
        format!("\"{}...\" ({n} characters)", escape_str(&head))
    }
}

/// `s` with `\"` and `\\` escaped, `\n`, `\r` and `\t` written as such, and every other
/// character that a terminal shows as nothing or as a plain space (controls, the no-break and
/// typographic spaces, zero-width and direction marks, line and paragraph separators, the byte
/// order mark) written as `\u{hex}`, so that two values that differ look different. The plain
/// space U+0020 is kept (inside quotes it is visible).
pub(crate) fn escape_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if is_hidden(c) => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    out
}

/// The characters [`escape_str`] writes as `\u{hex}`: the same list as Python's
/// `fem_reference.scene._HIDDEN`.
fn is_hidden(c: char) -> bool {
    matches!(
        c as u32,
        0x00..=0x1F
            | 0x7F..=0xA0
            | 0xAD
            | 0x1680
            | 0x180E
            | 0x2000..=0x200F
            | 0x2028..=0x202F
            | 0x205F..=0x206F
            | 0x3000
            | 0xFEFF
    )
}

/// Formats a computed (not user-written) float rounded to 9 significant digits, so that
/// messages show `0.02` rather than `0.019999999999999997`.
pub fn format_derived(x: f64) -> String {
    if !x.is_finite() {
        return format_float(x);
    }
    let rounded: f64 = format!("{x:.8e}").parse().unwrap_or(x);
    format_float(rounded)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same cases as `fem_reference/tests/test_scene.py::test_string_values_are_shown_with_visible_escapes`.
    #[test]
    fn string_values_are_shown_with_visible_escapes() {
        assert_eq!(format_str("force_center "), "\"force_center \"");
        assert_eq!(format_str("two\nlines\t"), "\"two\\nlines\\t\"");
        assert_eq!(format_str("a\"b\\c"), "\"a\\\"b\\\\c\"");
        assert_eq!(format_str("nbsp\u{a0}zw\u{200b}bom\u{feff}\u{1}"), "\"nbsp\\u{a0}zw\\u{200b}bom\\u{feff}\\u{1}\"");
        assert_eq!(format_str("bo\u{ee}te"), "\"bo\u{ee}te\"");
        assert_eq!(format_str(&"a".repeat(61)), format!("\"{}...\" (61 characters)", "a".repeat(60)));
    }
}
