//! The library's error type: every variant names the file, row, column or key at fault.

use std::path::PathBuf;

/// Everything that can go wrong in the std library, with enough context to fix the input.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The configuration file is not valid TOML or has a wrong or missing key.
    #[error("{path}: {message}")]
    Config { path: PathBuf, message: String },
    /// A flight log is malformed; `message` names the row and column.
    #[error("{path}: {message}")]
    Data { path: PathBuf, message: String },
    /// A model file is malformed, of another format or version, or inconsistent.
    #[error("{path}: {message}")]
    Model { path: PathBuf, message: String },
    /// The data do not allow identification (too few samples, constant or collinear signals).
    #[error("identification: {0}")]
    Identify(String),
    /// A fault-injection campaign cannot be run as asked (unknown sensor, no `max_fault`, no
    /// valid onset, bad setting).
    #[error("evaluate: {0}")]
    Evaluate(String),
    /// An output path cannot be written as asked (it is an input, or a folder not ours).
    #[error("{path}: {message}")]
    Output { path: PathBuf, message: String },
    /// A figure could not be drawn.
    #[error("figure {path}: {message}")]
    Figure { path: PathBuf, message: String },
}

impl Error {
    /// The same error with a path under `from` (a temporary output) named under `to` (where
    /// the output goes), so that messages name the user's path.
    pub fn relocated(mut self, from: &std::path::Path, to: &std::path::Path) -> Self {
        match &mut self {
            Error::Io { path, .. }
            | Error::Config { path, .. }
            | Error::Data { path, .. }
            | Error::Model { path, .. }
            | Error::Output { path, .. }
            | Error::Figure { path, .. } => {
                if let Ok(rest) = path.strip_prefix(from) {
                    *path = to.join(rest);
                }
            }
            Error::Identify(_) | Error::Evaluate(_) => {}
        }
        self
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
