//! The library's error type: every variant names the file, row, column or key at fault where
//! there is one, and says what is wrong as a kind a caller can match on (the kinds of
//! identification, campaign, model, output and figure errors are in the submodules).

use std::path::{Path, PathBuf};

pub use self::figure::FigureErrorKind;
use crate::config::ConfigMessage;
pub use crate::config::{Allowed, ConfigErrorKind, RuleError};
use crate::data::DataMessage;
pub use crate::data::{DataErrorKind, MissingCell};
pub use crate::evaluate::EvaluateErrorKind;
pub use crate::identify::IdentifyErrorKind;
pub use crate::model::ModelErrorKind;
pub use crate::output::OutputErrorKind;
pub use crate::place::Row;

mod figure;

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
    /// The configuration is not valid TOML or has a wrong or missing key. `path` is the file
    /// (none for a configuration checked in memory), `key` the key at fault as
    /// [`ConfigErrorKind`] documents it.
    #[error("{}", ConfigMessage { path: path.as_deref(), key, kind })]
    Config {
        path: Option<PathBuf>,
        key: String,
        kind: ConfigErrorKind,
    },
    /// A flight log is malformed or does not hold what the configuration asks for. `row` and
    /// `column` locate the fault in a table when it has a place.
    #[error("{}: {}", path.display(), DataMessage { row: row.as_ref(), column: column.as_deref(), kind })]
    Data {
        path: PathBuf,
        row: Option<Row>,
        column: Option<String>,
        kind: DataErrorKind,
    },
    /// A model file is malformed, of another format or version, or inconsistent (a model made
    /// in memory is named `<memory>` or `<model>`).
    #[error("{path}: {kind}")]
    Model { path: PathBuf, kind: ModelErrorKind },
    /// The core refused the model of the file `path` (which passed its own checks): the file is
    /// inconsistent, e.g. W_t does not whiten S_r.
    #[error("{path}: the model is not usable by the core: {source}")]
    Core {
        path: PathBuf,
        #[source]
        source: aerofdi_core::Error,
    },
    /// The data do not allow identification (too few samples, constant or collinear signals),
    /// or the stages of a fit were given out of order.
    #[error("identification: {kind}")]
    Identify { kind: IdentifyErrorKind },
    /// A fault-injection campaign cannot be run as asked (unknown sensor, no `max_fault`, no
    /// valid onset, bad setting).
    #[error("evaluate: {kind}")]
    Evaluate { kind: EvaluateErrorKind },
    /// An output path cannot be written as asked (it is an input, or a folder not ours).
    #[error("{path}: {kind}")]
    Output {
        path: PathBuf,
        kind: OutputErrorKind,
    },
    /// A figure could not be drawn.
    #[error("figure {path}: {kind}")]
    Figure {
        path: PathBuf,
        kind: FigureErrorKind,
    },
}

impl Error {
    /// The same error with a path under `from` (a temporary output) named under `to` (where
    /// the output goes), so that messages name the user's path.
    pub fn relocated(mut self, from: &Path, to: &Path) -> Self {
        let paths: Vec<&mut PathBuf> = match &mut self {
            Error::Io { path, .. }
            | Error::Data { path, .. }
            | Error::Model { path, .. }
            | Error::Core { path, .. }
            | Error::Output { path, .. }
            | Error::Figure { path, .. } => vec![path],
            Error::Config { path, .. } => path.as_mut().into_iter().collect(),
            Error::Identify { kind } => kind.paths_mut(),
            Error::Evaluate { kind } => kind.paths_mut(),
        };
        for path in paths {
            if let Ok(rest) = path.strip_prefix(from) {
                *path = to.join(rest);
            }
        }
        self
    }

    /// A configuration error of the file `path`, for an error found in memory (which names no
    /// file); other errors are returned as they are.
    pub fn in_config_file(mut self, file: &Path) -> Self {
        if let Error::Config { path, .. } = &mut self {
            *path = Some(file.to_path_buf());
        }
        self
    }

    /// The kind of a configuration error.
    pub fn config_kind(&self) -> Option<&ConfigErrorKind> {
        match self {
            Error::Config { kind, .. } => Some(kind),
            _ => None,
        }
    }

    /// The kind of a data error.
    pub fn data_kind(&self) -> Option<&DataErrorKind> {
        match self {
            Error::Data { kind, .. } => Some(kind),
            _ => None,
        }
    }

    /// The kind of an identification error.
    pub fn identify_kind(&self) -> Option<&IdentifyErrorKind> {
        match self {
            Error::Identify { kind } => Some(kind),
            _ => None,
        }
    }

    /// The kind of a campaign error.
    pub fn evaluate_kind(&self) -> Option<&EvaluateErrorKind> {
        match self {
            Error::Evaluate { kind } => Some(kind),
            _ => None,
        }
    }

    /// The kind of a model file error.
    pub fn model_kind(&self) -> Option<&ModelErrorKind> {
        match self {
            Error::Model { kind, .. } => Some(kind),
            _ => None,
        }
    }

    /// The kind of an output error.
    pub fn output_kind(&self) -> Option<&OutputErrorKind> {
        match self {
            Error::Output { kind, .. } => Some(kind),
            _ => None,
        }
    }

    /// The kind of a figure error.
    pub fn figure_kind(&self) -> Option<&FigureErrorKind> {
        match self {
            Error::Figure { kind, .. } => Some(kind),
            _ => None,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// A configuration error found in memory (no file yet).
    pub(crate) fn config(key: impl Into<String>, kind: ConfigErrorKind) -> Self {
        Error::Config {
            path: None,
            key: key.into(),
            kind,
        }
    }

    /// An identification error.
    pub(crate) fn identify(kind: IdentifyErrorKind) -> Self {
        Error::Identify { kind }
    }

    /// A campaign error.
    pub(crate) fn evaluate(kind: EvaluateErrorKind) -> Self {
        Error::Evaluate { kind }
    }

    /// An error of the model file `path`.
    pub(crate) fn model(path: impl Into<PathBuf>, kind: ModelErrorKind) -> Self {
        Error::Model {
            path: path.into(),
            kind,
        }
    }

    /// An error of the output `path`.
    pub(crate) fn output(path: impl Into<PathBuf>, kind: OutputErrorKind) -> Self {
        Error::Output {
            path: path.into(),
            kind,
        }
    }

    /// A data error of the file `path` without a place in a table.
    pub(crate) fn data(path: impl Into<PathBuf>, kind: DataErrorKind) -> Self {
        Error::Data {
            path: path.into(),
            row: None,
            column: None,
            kind,
        }
    }

    /// A data error of the file `path` about `column`, in no particular row.
    pub(crate) fn data_in_column(
        path: impl Into<PathBuf>,
        column: impl Into<String>,
        kind: DataErrorKind,
    ) -> Self {
        Error::Data {
            path: path.into(),
            row: None,
            column: Some(column.into()),
            kind,
        }
    }

    /// A data error at `row` (and `column`) of the table `path`.
    pub(crate) fn data_at(
        path: impl Into<PathBuf>,
        row: Row,
        column: Option<String>,
        kind: DataErrorKind,
    ) -> Self {
        Error::Data {
            path: path.into(),
            row: Some(row),
            column,
            kind,
        }
    }
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
