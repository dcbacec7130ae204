//! Input errors: which file, where in it, what was expected.

use std::fmt;
use std::path::{Path, PathBuf};

use super::network::COMMAND_LINE;

/// Where in a file an input error is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole (missing, unreadable, or a whole-file property).
    File,
    /// 1-based line (and column, when known).
    Line { line: usize, column: Option<usize> },
    /// A field of a structured file, e.g. `signals.end`, optionally with its line.
    Field { field: String, line: Option<usize> },
}

/// A refused input. Displayed as `file:line:col: message` or `file: field `x`: message`; a
/// value given on the command line (file [`COMMAND_LINE`]) as `--flag: message`, the flag
/// standing where a file would. Every bad input leads to one of these and exit code 2, never
/// to a panic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    pub file: PathBuf,
    pub location: Location,
    pub message: String,
}

/// Longest excerpt of an input's own text that an error message quotes, in characters.
pub const EXCERPT_CHARS: usize = 80;

/// Longest message an [`InputError`] carries, in characters: a backstop behind the excerpts
/// (an input can never make an error message long).
pub const MAX_MESSAGE_CHARS: usize = 1000;

/// At most [`EXCERPT_CHARS`] characters of `text` (an ellipsis marks a cut), control
/// characters replaced by `�`: what an error message may quote of an input.
pub fn excerpt(text: &str) -> String {
    excerpt_to(text, EXCERPT_CHARS)
}

/// As [`excerpt`], at most `max` characters: for messages of a parser (e.g. JSON) that may
/// quote the input.
pub fn excerpt_to(text: &str, max: usize) -> String {
    cut(text, max)
}

/// The first few of `items` (each an [`excerpt`]), comma-separated, and how many there are
/// when that is not all of them.
pub fn list_excerpt<'a>(items: impl IntoIterator<Item = &'a str>) -> String {
    const SHOWN: usize = 8;
    let mut shown = Vec::new();
    let mut count = 0usize;
    for item in items {
        if count < SHOWN {
            shown.push(excerpt(item));
        }
        count += 1;
    }
    let mut out = shown.join(", ");
    if count > SHOWN {
        out.push_str(&format!(", … ({count} in all)"));
    }
    out
}

fn cut(text: &str, max: usize) -> String {
    let mut out: String = text
        .chars()
        .take(max)
        .map(|c| if c.is_control() { '\u{FFFD}' } else { c })
        .collect();
    if text.chars().nth(max).is_some() {
        out.push('…');
    }
    out
}

/// `message` cut to [`MAX_MESSAGE_CHARS`] (control characters kept: messages may be
/// multi-line only by our own choice, never by an input's).
fn bounded(message: String) -> String {
    if message.chars().nth(MAX_MESSAGE_CHARS).is_none() {
        return message;
    }
    let mut out: String = message.chars().take(MAX_MESSAGE_CHARS).collect();
    out.push('…');
    out
}

impl InputError {
    pub fn file(file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        InputError {
            file: file.into(),
            location: Location::File,
            message: bounded(message.into()),
        }
    }
    pub fn line(
        file: impl Into<PathBuf>,
        line: usize,
        column: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        InputError {
            file: file.into(),
            location: Location::Line { line, column },
            message: bounded(message.into()),
        }
    }
    pub fn field(
        file: impl Into<PathBuf>,
        field: impl Into<String>,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        InputError {
            file: file.into(),
            location: Location::Field {
                field: field.into(),
                line,
            },
            message: bounded(message.into()),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = self.file.display();
        match &self.location {
            Location::File => write!(f, "{file}: {}", self.message),
            Location::Line { line, column: None } => write!(f, "{file}:{line}: {}", self.message),
            Location::Line {
                line,
                column: Some(c),
            } => write!(f, "{file}:{line}:{c}: {}", self.message),
            // A command-line value: the flag is where it is (no file to name).
            Location::Field { field, line: None } if self.file == Path::new(COMMAND_LINE) => {
                write!(f, "{field}: {}", self.message)
            }
            Location::Field { field, line: None } => {
                write!(f, "{file}: field `{field}`: {}", self.message)
            }
            Location::Field {
                field,
                line: Some(l),
            } => write!(f, "{file}:{l}: field `{field}`: {}", self.message),
        }
    }
}

impl std::error::Error for InputError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpt_cuts_long_text_and_blanks_controls() {
        let long = "x".repeat(1000);
        let e = excerpt(&long);
        assert_eq!(e, format!("{}…", "x".repeat(EXCERPT_CHARS)));
        assert_eq!(excerpt("a\u{1b}[31mb"), "a\u{FFFD}[31mb");
        let exactly = "é".repeat(EXCERPT_CHARS);
        assert_eq!(excerpt(&exactly), exactly);
    }

    #[test]
    fn list_excerpt_names_the_first_few_and_the_count() {
        assert_eq!(list_excerpt(["a", "b"]), "a, b");
        let many: Vec<String> = (1..=20).map(|i| format!("n{i}")).collect();
        assert_eq!(
            list_excerpt(many.iter().map(String::as_str)),
            "n1, n2, n3, n4, n5, n6, n7, n8, … (20 in all)"
        );
    }

    #[test]
    fn a_command_line_value_is_named_by_its_flag() {
        let e = InputError::field(COMMAND_LINE, "--window", None, "too long");
        assert_eq!(e.to_string(), "--window: too long");
        let e = InputError::field("net.toml", "certify.window", None, "too long");
        assert_eq!(e.to_string(), "net.toml: field `certify.window`: too long");
        let e = InputError::field("net.toml", "gain", Some(3), "not > 0");
        assert_eq!(e.to_string(), "net.toml:3: field `gain`: not > 0");
    }

    #[test]
    fn messages_are_bounded() {
        let e = InputError::file("f", "y".repeat(5000));
        assert_eq!(e.message.chars().count(), MAX_MESSAGE_CHARS + 1);
        assert!(e.message.ends_with('…'));
        let short = InputError::line("f", 1, None, "short");
        assert_eq!(short.message, "short");
    }
}
