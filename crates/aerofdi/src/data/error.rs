//! What is wrong with a flight file: [`DataErrorKind`], the kind of
//! [`Error::Data`](crate::Error::Data).

use std::fmt;
use std::path::PathBuf;

use crate::place::Row;

/// A missing or non-finite value in a row the sample rule uses.
#[derive(Debug, Clone, PartialEq)]
pub struct MissingCell {
    pub row: Row,
    /// The column (the signal's source).
    pub column: String,
    /// The value as read (NaN for an empty cell, or ±inf).
    pub value: f64,
}

/// What is wrong with a flight file. The `column` of [`Error::Data`](crate::Error::Data) is the column or source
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
    InvalidFault { error: FaultSpecError },
    /// No row of the faulty sensor `column` at or after the onset `at` has a value.
    NothingInjected { at: f64 },
}

/// The text of [`Error::Data`](crate::Error::Data)(crate::Error::Data) after the path.
pub(crate) struct DataMessage<'a> {
    pub(crate) row: Option<&'a Row>,
    pub(crate) column: Option<&'a str>,
    pub(crate) kind: &'a DataErrorKind,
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

/// Why a [`FaultSpec`](super::inject::FaultSpec) cannot be injected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FaultSpecError {
    #[error("onset time {at} is not finite")]
    OnsetNotFinite { at: f64 },
    #[error("the fault must end after it starts ({until} <= {at})")]
    EndsBeforeStart { at: f64, until: f64 },
    #[error("amplitude {amplitude} is not finite")]
    AmplitudeNotFinite { amplitude: f64 },
    #[error("ramp duration {ramp_s} s must be positive")]
    RampNotPositive { ramp_s: f64 },
    #[error("noise standard deviation {std} must be positive")]
    NoiseNotPositive { std: f64 },
    #[error(
        "intermittent fault needs a finite amplitude, a positive period and 0 < duty < 1 \
         (got {amplitude}, {period_s} s, {duty})"
    )]
    Intermittent {
        amplitude: f64,
        period_s: f64,
        duty: f64,
    },
}

/// A flight read with `n_x` sensors and `n_u` inputs where `n` and `m` are expected (a flight
/// read with another configuration): what [`Flight::check_shape`](crate::Flight::check_shape)
/// finds. The identification and campaign kinds carry it as their `FlightShape`, saying what
/// has `n` and `m`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightShape {
    pub path: PathBuf,
    pub n_x: usize,
    pub n_u: usize,
    pub n: usize,
    pub m: usize,
}

impl FlightShape {
    /// The message, where `what` (the configuration, the model) has `n` and `m`.
    pub(crate) fn write(&self, f: &mut fmt::Formatter<'_>, what: &str) -> fmt::Result {
        let FlightShape {
            path,
            n_x,
            n_u,
            n,
            m,
        } = self;
        write!(
            f,
            "{}: read with {n_x} sensors and {n_u} inputs, {what} has {n} and {m}",
            path.display()
        )
    }
}
