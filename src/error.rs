//! Errors and exit statuses.
//!
//! Every error is one line: what is wrong, where (file, line, column when
//! the input is a file), and what was expected. Exit statuses, as the README
//! documents them:
//!
//! | status | meaning |
//! |---|---|
//! | 0 | success (warnings, if any, went to stderr) |
//! | 1 | an internal error (a bug in stsc) |
//! | 2 | bad input: command line, unreadable or invalid files, unreachable chair |
//! | 3 | the motion failed its check (what the motion asks for, or `--require`): nothing written, unless `--allow-infeasible` |
//! | 4 | the output could not be written |
//! | 5 | `stsc simulate --run`: the script could not be started, or ran past a time limit |

use std::fmt;

/// Where in an input a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file as the user named it (or a built-in's name).
    pub file: String,
    /// 1-based line, if known.
    pub line: Option<usize>,
    /// 1-based column in characters, if known.
    pub column: Option<usize>,
}

impl Location {
    /// A whole file.
    pub fn file(file: &str) -> Location {
        Location { file: file.to_string(), line: None, column: None }
    }

    /// A position given as a byte offset into `text`.
    pub fn from_offset(file: &str, text: &str, offset: usize) -> Location {
        let (line, column) = line_column(text, offset);
        Location { file: file.to_string(), line: Some(line), column: Some(column) }
    }

    /// A 1-based line and column.
    pub fn at(file: &str, line: usize, column: usize) -> Location {
        Location { file: file.to_string(), line: Some(line), column: Some(column) }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        Ok(())
    }
}

/// 1-based line and column (in characters) of a byte offset. Lines end at
/// LF, CRLF or a bare CR.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let mut line = 1;
    let mut line_start = 0;
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < offset {
        match bytes[i] {
            b'\n' => {
                line += 1;
                line_start = i + 1;
            }
            b'\r' if bytes.get(i + 1) != Some(&b'\n') => {
                line += 1;
                line_start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    let start = line_start.min(offset);
    let column = text.get(start..offset).map_or(offset - start, |s| s.chars().count()) + 1;
    (line, column)
}

/// Everything that can go wrong in stsc.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A command-line value that makes no sense.
    #[error("{0}")]
    Usage(String),
    /// A file that cannot be read at all.
    #[error("cannot read `{path}`: {reason}")]
    Read { path: String, reason: String },
    /// Malformed or invalid input.
    #[error("{}{message}", location.as_ref().map(|l| format!("{l}: ")).unwrap_or_default())]
    Invalid { location: Option<Location>, message: String },
    /// The motion failed its check (the verdict the motion asks for, or
    /// `--require`): nothing was written.
    #[error("{0}")]
    CheckFailed(String),
    /// The output could not be written.
    #[error("cannot write `{path}`: {reason}")]
    Write { path: String, reason: String },
    /// A script run under the simulated NAO could not start or did not
    /// finish in time (`stsc simulate --run`).
    #[error("{0}")]
    Script(String),
}

impl Error {
    /// The process exit status for this error.
    pub fn exit_status(&self) -> u8 {
        match self {
            Error::Usage(_) | Error::Read { .. } | Error::Invalid { .. } => 2,
            Error::CheckFailed(_) => 3,
            Error::Write { .. } => 4,
            Error::Script(_) => 5,
        }
    }

    /// An invalid-input error at a location.
    pub fn invalid(location: Location, message: impl Into<String>) -> Error {
        Error::Invalid { location: Some(location), message: message.into() }
    }

    /// A TOML syntax or schema error in `text`, read from `file`.
    pub fn toml(file: &str, text: &str, err: &toml::de::Error) -> Error {
        let location = match err.span() {
            Some(span) => Location::from_offset(file, text, span.start),
            None => Location::file(file),
        };
        Error::Invalid { location: Some(location), message: one_line(err.message()) }
    }

    /// A JSON syntax or schema error from `file`.
    pub fn json(file: &str, err: &serde_json::Error) -> Error {
        let location =
            if err.line() > 0 { Location::at(file, err.line(), err.column().max(1)) } else { Location::file(file) };
        // serde_json appends " at line L column C"; the location says it already.
        let text = err.to_string();
        let message = match text.rfind(" at line ") {
            Some(i) => text[..i].to_string(),
            None => text,
        };
        Error::Invalid { location: Some(location), message: one_line(&message) }
    }
}

/// Collapses a multi-line message into one line.
pub fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_every_line_ending() {
        let text = "a\nbc\r\nd\re";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 3), (2, 2));
        assert_eq!(line_column(text, 6), (3, 1));
        assert_eq!(line_column(text, 8), (4, 1));
        assert_eq!(line_column("é=x", 2), (1, 2), "columns count characters");
    }

    #[test]
    fn statuses_are_distinct_per_kind() {
        assert_eq!(Error::Usage("x".into()).exit_status(), 2);
        assert_eq!(Error::CheckFailed("x".into()).exit_status(), 3);
        assert_eq!(Error::Write { path: "p".into(), reason: "r".into() }.exit_status(), 4);
        let e = Error::invalid(Location::at("f.toml", 3, 4), "bad");
        assert_eq!(e.to_string(), "f.toml:3:4: bad");
    }
}
