//! The library's error type: every variant names the file, row, column or key at fault where
//! there is one, and says what is wrong as a kind a caller can match on (the kinds of
//! identification, campaign, model, output and figure errors are in the submodules).

use std::fmt;
use std::path::{Path, PathBuf};

pub use self::evaluate::EvaluateErrorKind;
pub use self::files::{FigureErrorKind, ModelErrorKind, OutputErrorKind};
pub use self::identify::IdentifyErrorKind;
pub use crate::config::RuleError;

mod evaluate;
mod files;
mod identify;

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

/// What is wrong with a configuration. The `key` of [`Error::Config`] is the dotted key
/// (`data.sample_time`, `bayes.threshold`), the table (`sensors`, `stepwise`, `detection`) for
/// a fault of several keys, `table.name.key` for a key of one signal (`sensors.alpha.scale`),
/// and, for the parser's errors, the unknown or missing key (empty when the parser names none).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ConfigErrorKind {
    /// Not valid TOML (or JSON), or a value of the wrong type; `message` is the parser's, with
    /// the line and column.
    Syntax { message: String },
    /// A key the table does not have (often a misspelling); `message` is the parser's.
    UnknownKey { message: String },
    /// A required key is absent; `message` is the parser's.
    MissingKey { message: String },
    /// The sample rule (`data.use_when`) cannot be read; `message` is the parser's, which
    /// quotes the rule's error (boxed to keep [`Error`] small).
    Rule {
        error: Box<RuleError>,
        message: String,
    },
    /// A number outside the values the key allows.
    OutOfRange { value: f64, allowed: Allowed },
    /// A count too large for the key (`detection.persistence_n`).
    TooLarge { value: usize, max: usize },
    /// A count that must be at least 1 is 0 (`stepwise.max_steps`).
    Zero,
    /// Fewer than 2 sensors (each is modelled from the others).
    TooFewSensors { got: usize },
    /// A signal of the table has an empty name.
    EmptyName,
    /// A signal name repeats another one or the time column.
    DuplicateName { name: String },
    /// A signal's `source` is blank.
    EmptySource,
    /// `stepwise` needs 0 < p_enter < p_remove < 1.
    PValues { p_enter: f64, p_remove: f64 },
    /// `detection` needs 1 <= persistence_m <= persistence_n.
    Persistence { m: usize, n: usize },
    /// A configuration could not be written as TOML; `message` is the writer's.
    Write { message: String },
}

/// The values a numeric key allows, as [`ConfigErrorKind::OutOfRange`] says them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Allowed {
    /// Seconds, > 0.
    PositiveSeconds,
    /// A number > 0.
    PositiveNumber,
    /// > 0 (a rate).
    Positive,
    /// Seconds, >= 0.
    NonNegativeSeconds,
    /// Seconds, >= 0, where 0 switches the feature off.
    SecondsOrOff,
    /// A number >= 0.
    NonNegative,
    /// A number >= 1.
    AtLeastOne,
    /// In the open interval (0, 1).
    UnitInterval,
    /// Finite and not 0.
    FiniteNonZero,
    /// Finite.
    Finite,
    /// Seconds longer than `data.sample_time` (the value given).
    LongerThanSampleTime(f64),
    /// 0 (off) or at least `data.sample_time` (the value given) seconds.
    OffOrSampleTime(f64),
}

impl fmt::Display for Allowed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Allowed::PositiveSeconds => f.write_str("a positive number of seconds"),
            Allowed::PositiveNumber => f.write_str("a positive number"),
            Allowed::Positive => f.write_str("positive"),
            Allowed::NonNegativeSeconds => f.write_str("a non-negative number of seconds"),
            Allowed::SecondsOrOff => f.write_str("a number of seconds >= 0 (0: off)"),
            Allowed::NonNegative => f.write_str("a number >= 0"),
            Allowed::AtLeastOne => f.write_str("a number >= 1"),
            Allowed::UnitInterval => f.write_str("in (0, 1)"),
            Allowed::FiniteNonZero => f.write_str("a finite non-zero number"),
            Allowed::Finite => f.write_str("finite"),
            Allowed::LongerThanSampleTime(dt) => {
                write!(f, "a number of seconds longer than data.sample_time ({dt})")
            }
            Allowed::OffOrSampleTime(dt) => write!(f, "0 (off) or at least the sample time {dt} s"),
        }
    }
}

/// A signal's key `table.name.key` as (table, name, key): the tables and keys have no dot, so
/// a name may.
fn signal_key(key: &str) -> Option<(&str, &str, &str)> {
    let (table, rest) = key.split_once('.')?;
    if !matches!(table, "sensors" | "inputs" | "signals") {
        return None;
    }
    let (name, field) = rest.rsplit_once('.')?;
    Some((table, name, field))
}

/// The text of [`Error::Config`].
struct ConfigMessage<'a> {
    path: Option<&'a Path>,
    key: &'a str,
    kind: &'a ConfigErrorKind,
}

impl fmt::Display for ConfigMessage<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(path) = self.path {
            write!(f, "{}: ", path.display())?;
        }
        let key = self.key;
        // How the messages name a key: `data.sample_time`, or `sensors `a`: scale`.
        let place = || match signal_key(key) {
            Some((table, name, field)) => format!("{table} `{name}`: {field}"),
            None => key.to_string(),
        };
        match self.kind {
            ConfigErrorKind::Syntax { message }
            | ConfigErrorKind::UnknownKey { message }
            | ConfigErrorKind::MissingKey { message }
            | ConfigErrorKind::Rule { message, .. }
            | ConfigErrorKind::Write { message } => f.write_str(message),
            ConfigErrorKind::OutOfRange { value, allowed } => {
                write!(f, "{} must be {allowed}, got {value}", place())
            }
            ConfigErrorKind::TooLarge { value, max } => {
                write!(f, "{key} must be at most {max}, got {value}")
            }
            ConfigErrorKind::Zero => write!(f, "{key} must be at least 1"),
            ConfigErrorKind::TooFewSensors { got } => write!(
                f,
                "at least 2 [[sensors]] are needed (each is modelled from the others), got {got}"
            ),
            ConfigErrorKind::EmptyName => write!(f, "{key}: a name is empty"),
            ConfigErrorKind::DuplicateName { name } => write!(
                f,
                "{key}: column `{name}` is listed twice (or is the time column)"
            ),
            ConfigErrorKind::EmptySource => match signal_key(key) {
                Some((table, name, _)) => write!(f, "{table} `{name}`: source is empty"),
                None => write!(f, "{key}: source is empty"),
            },
            ConfigErrorKind::PValues { p_enter, p_remove } => write!(
                f,
                "{key}: need 0 < p_enter < p_remove < 1, got p_enter = {p_enter}, p_remove = \
                 {p_remove}"
            ),
            ConfigErrorKind::Persistence { m, n } => write!(
                f,
                "{key}: need 1 <= persistence_m <= persistence_n, got {m} of {n}"
            ),
        }
    }
}

/// Where in a table a data error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    /// A line of a CSV file (the header is line 1).
    Line(u64),
    /// A row of a Parquet file, a frame or a flight, from 1.
    Number(usize),
}

impl fmt::Display for Row {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Row::Line(n) => write!(f, "line {n}"),
            Row::Number(n) => write!(f, "row {n}"),
        }
    }
}

/// A missing or non-finite value in a row the sample rule uses.
#[derive(Debug, Clone, PartialEq)]
pub struct MissingCell {
    pub row: Row,
    /// The column (the signal's source).
    pub column: String,
    /// The value as read (NaN for an empty cell, or ±inf).
    pub value: f64,
}

/// What is wrong with a flight file. The `column` of [`Error::Data`] is the column or source
/// concerned where the kind names one; `row` is set for the faults of one row.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DataErrorKind {
    /// The extension names no known format.
    UnknownFormat,
    /// Flights can only be written as CSV or Parquet.
    NotWritable,
    /// This build has no Parquet support (cargo feature `parquet`).
    NoParquetSupport,
    /// The same flight file is given twice (also as `first`).
    RepeatedFlight { first: PathBuf },
    /// The file is not of its format, damaged or cut off; `detail` is the reader's account.
    Unreadable { detail: String },
    /// The flight could not be written; `detail` is the writer's account.
    NotWritten { detail: String },
    /// The configured `column` is not in the file; `role` says what it is for, `detail` what
    /// the file has instead.
    MissingColumn { role: String, detail: String },
    /// The configured `column` is in the file more than once.
    DuplicateColumn { role: String, detail: String },
    /// The `column` is of a kind that cannot be read (a list, a text column).
    UnreadableColumn { detail: String },
    /// Columns in memory of different lengths: `column` has `rows`, `first` has `first_rows`.
    UnequalLengths {
        rows: usize,
        first: String,
        first_rows: usize,
    },
    /// The cell at `row`, `column` is not a number (`text`, cut for the message).
    NotANumber { text: String },
    /// The table has no data row.
    NoRows { after_header: bool },
    /// The time at `row` is missing or not finite.
    TimeNotFinite,
    /// The time cell at `row` is empty (a copied stream).
    EmptyTimeCell,
    /// The time at `row`, `column` is ±inf or NaN (a copied stream).
    TimeInfinite { time: f64 },
    /// The time at `row` does not increase.
    TimeNotIncreasing { time: f64, previous: f64 },
    /// The time column does not step by `data.sample_time`.
    TimeStep { median: f64, sample_time: f64 },
    /// Missing or non-finite sensor or input values in rows the sample rule uses: `count` of
    /// them, the first few in `cells`.
    MissingValues {
        count: usize,
        cells: Vec<MissingCell>,
    },
    /// No row is used: none satisfies the sample rule `rule`, of `rows` rows read, `missing`
    /// of them with a missing sensor or input.
    NoUsedRows {
        rule: String,
        rows: usize,
        missing: usize,
    },
    /// None of the configured signals of a log has a sample.
    NoSamples,
    /// The samples of a log span a time that a grid cannot cover (a corrupt timestamp, or a
    /// far too small sample time); `detail` names the samples.
    CorruptTimestamp { detail: String },
    /// The source `column` is not of the form the format's sources take (`expected`).
    BadSource { expected: String },
    /// The source `column` is not in the log; `detail` says what the log has instead.
    SourceNotFound { detail: String },
    /// A row's time is not a finite number (a monitored stream).
    RowTimeNotFinite { time: f64 },
    /// A row's time is not after the previous row's (a monitored stream).
    RowTimeNotAfter { time: f64, previous: f64 },
    /// A row of `x` sensor and `u` input values for a model of `n` and `m`.
    RowLength {
        x: usize,
        u: usize,
        n: usize,
        m: usize,
    },
    /// The trigger time is after the last row; `last` is said when `said_last`.
    TriggerAfterEnd {
        trigger: f64,
        last: Option<f64>,
        said_last: bool,
    },
    /// The fault to inject is not valid; `error` says why.
    InvalidFault {
        error: crate::inject::FaultSpecError,
    },
    /// No row of the faulty sensor `column` at or after the onset `at` has a value.
    NothingInjected { at: f64 },
}

/// The text of [`Error::Data`] after the path.
struct DataMessage<'a> {
    row: Option<&'a Row>,
    column: Option<&'a str>,
    kind: &'a DataErrorKind,
}

impl fmt::Display for DataMessage<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let column = self.column.unwrap_or("?");
        if let Some(row) = self.row {
            match self.column {
                Some(c) => write!(f, "{row}, column `{c}`: ")?,
                None => write!(f, "{row}: ")?,
            }
        }
        match self.kind {
            DataErrorKind::UnknownFormat => f.write_str(
                "unknown flight file extension: use .csv, .parquet, .ulg (PX4 ULog) or .bin \
                 (ArduPilot DataFlash)",
            ),
            DataErrorKind::NotWritable => f.write_str("can only write .csv or .parquet"),
            DataErrorKind::NoParquetSupport => f.write_str(
                "this build of aerofdi has no Parquet support (cargo feature `parquet`)",
            ),
            DataErrorKind::RepeatedFlight { first } => write!(
                f,
                "this flight is given twice (also as {}): each flight may be used once",
                first.display()
            ),
            DataErrorKind::Unreadable { detail }
            | DataErrorKind::NotWritten { detail }
            | DataErrorKind::CorruptTimestamp { detail } => f.write_str(detail),
            DataErrorKind::MissingColumn { role, detail } => {
                write!(f, "column `{column}` ({role}) not found{detail}")
            }
            DataErrorKind::DuplicateColumn { role, detail } => {
                write!(f, "column `{column}` ({role}) {detail}")
            }
            DataErrorKind::UnreadableColumn { detail } => write!(f, "column `{column}` {detail}"),
            DataErrorKind::UnequalLengths {
                rows,
                first,
                first_rows,
            } => write!(
                f,
                "column `{column}` has {rows} rows, column `{first}` has {first_rows}: columns \
                 must have equal lengths"
            ),
            DataErrorKind::NotANumber { text } => write!(f, "`{text}` is not a number"),
            DataErrorKind::NoRows { after_header } => f.write_str(if *after_header {
                "no data rows after the header"
            } else {
                "no data rows"
            }),
            DataErrorKind::TimeNotFinite => f.write_str("time is missing or not finite"),
            DataErrorKind::EmptyTimeCell => f.write_str("the time cell is empty"),
            DataErrorKind::TimeInfinite { time } => write!(f, "time {time} is not finite"),
            DataErrorKind::TimeNotIncreasing { time, previous } => write!(
                f,
                "time {time} does not increase (previous row: {previous})"
            ),
            DataErrorKind::TimeStep {
                median,
                sample_time,
            } => write!(
                f,
                "the time column steps by {median} s (median) but data.sample_time is \
                 {sample_time} s"
            ),
            DataErrorKind::MissingValues { count, cells } => {
                write!(
                    f,
                    "{count} missing or non-finite value(s) in rows the sample rule uses: "
                )?;
                for (k, cell) in cells.iter().enumerate() {
                    if k > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{} column `{}` ({})", cell.row, cell.column, cell.value)?;
                }
                if *count > cells.len() {
                    f.write_str(", …")?;
                }
                Ok(())
            }
            DataErrorKind::NoUsedRows {
                rule,
                rows,
                missing,
            } => write!(
                f,
                "no row satisfies the sample rule `{rule}` ({rows} rows read, {missing} with a \
                 missing sensor or input)"
            ),
            DataErrorKind::NoSamples => f.write_str("none of the configured signals has a sample"),
            DataErrorKind::BadSource { expected } => {
                write!(f, "source `{column}` is not of the form {expected}")
            }
            DataErrorKind::SourceNotFound { detail } => write!(f, "source `{column}`: {detail}"),
            DataErrorKind::RowTimeNotFinite { time } => {
                write!(f, "the time `{time}` is not a finite number")
            }
            DataErrorKind::RowTimeNotAfter { time, previous } => write!(
                f,
                "time {time} s is not after the previous row's {previous} s: rows must be in \
                 increasing time order, without duplicates"
            ),
            DataErrorKind::RowLength { x, u, n, m } => write!(
                f,
                "a row has {x} sensor and {u} input values, the model has {n} and {m}"
            ),
            DataErrorKind::TriggerAfterEnd {
                trigger,
                last,
                said_last,
            } => {
                write!(f, "the trigger time {trigger} s is after the last row")?;
                if *said_last {
                    match last {
                        Some(l) => write!(f, " (t = {l} s)")?,
                        None => f.write_str(" (no rows)")?,
                    }
                }
                f.write_str(": nothing was triggered")
            }
            DataErrorKind::InvalidFault { error } => write!(f, "fault: {error}"),
            DataErrorKind::NothingInjected { at } => write!(
                f,
                "no row of `{column}` at or after t = {at} s has a value: nothing was injected"
            ),
        }
    }
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
