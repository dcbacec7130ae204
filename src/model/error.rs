//! Input errors: which file, where in it, what was expected.

use std::fmt;
use std::path::PathBuf;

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

/// A refused input. Displayed as `file:line:col: message` or `file: field `x`: message`.
/// Every bad input leads to one of these and exit code 2, never to a panic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    pub file: PathBuf,
    pub location: Location,
    pub message: String,
}

impl InputError {
    pub fn file(file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        InputError {
            file: file.into(),
            location: Location::File,
            message: message.into(),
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
            message: message.into(),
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
            message: message.into(),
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
