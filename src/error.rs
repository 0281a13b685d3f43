//! One error type for the whole tool. Every variant renders as a single line that names the
//! file (and line or field) and says what is wrong; the CLI prints it and exits with status 2.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be parsed at all (syntax, unknown or mistyped field).
    #[error("{file}:{line}: {msg}")]
    Parse { file: String, line: usize, msg: String },
    /// The file parsed, but a field's value is not acceptable.
    #[error("{file}: {field}: {msg}")]
    Invalid { file: String, field: String, msg: String },
    #[error("{path}: {msg}")]
    Io { path: String, msg: String },
    /// A command-line value that is out of range or inconsistent with the scenario.
    #[error("{0}")]
    Usage(String),
    /// A backend failed (device lost, out of memory, ...).
    #[error("backend: {0}")]
    Backend(String),
    /// A set of shards that cannot be merged (missing, duplicate, of different runs).
    #[error("merge: {0}")]
    Merge(String),
    /// An output (CSV, JSON, plot) could not be rendered.
    #[error("output: {0}")]
    Output(String),
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(file: &str, field: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Invalid { file: file.to_string(), field: field.into(), msg: msg.into() }
    }
    pub fn io(path: &Path, err: impl std::fmt::Display) -> Self {
        Error::Io { path: path.display().to_string(), msg: err.to_string() }
    }
}

/// 1-based line of a byte offset in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1
}
