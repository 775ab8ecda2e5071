//! Flight data: one [`Flight`] per log file, its sensor and input columns in model order and the
//! rows the sample rule selects. Flights are never concatenated: time series stay per flight.
//!
//! Two kinds of source give the same [`Flight`] through the same configuration:
//! - tables (CSV, Parquet), whose rows already are the sample grid: the time column must step by
//!   `data.sample_time`, and a missing value in a row the sample rule selects is an error;
//! - autopilot logs (PX4 ULog, ArduPilot DataFlash), where every message has its own timestamps:
//!   each signal is resampled onto one grid at `data.sample_time` ([`resample`]), and grid rows
//!   where a signal has no value (a gap, or outside its time range) are *missing*: never used, and
//!   counted in [`Flight::missing_rows`].
//!
//! Then the sample rule and its flight-phase persistence ([`phase`]) choose the used rows.
//!
//! By job: `format.rs` tells the format of a file and opens its reader, a `LogSource`
//! (`source.rs`; one per format: `csv.rs`, `parquet.rs`, `ulog.rs`, `dataflash.rs`); `plan.rs`
//! says what a configuration reads; `grid.rs` puts the signals on one time grid; `select.rs`
//! chooses the used rows and builds the [`Flight`].

pub mod columns;
mod csv;
pub mod dataflash;
mod error;
mod flight;
mod format;
mod grid;
pub mod inject;
pub mod inspect;
#[cfg(feature = "parquet")]
pub mod parquet;
#[cfg(feature = "parquet")]
mod parquet_pages;
pub mod phase;
mod plan;
pub mod resample;
mod select;
mod source;
pub mod ulog;
pub mod write;

use std::path::{Path, PathBuf};

pub use self::csv::Header;
pub(crate) use self::csv::PlanRows;
pub(crate) use self::error::DataMessage;
pub use self::error::{DataErrorKind, FaultSpecError, FlightShape, MissingCell};
pub use self::flight::Flight;
pub use self::format::Format;
pub use self::grid::Table;
pub use self::grid::{Series, Signals};
use self::grid::{log_signals, table_signals};
pub use self::plan::{Plan, Wanted};
use self::select::flight_of;
pub(crate) use self::source::unreadable;
pub use self::source::{LogSource, Samples, series_of};

use crate::config::Config;
use crate::error::{Error, Result};

/// Reads one flight log, choosing the reader by the file's extension (see [`Format::of`]).
pub fn read_flight(path: &Path, config: &Config) -> Result<Flight> {
    read_flight_as(path, config, Format::of(path)?)
}

/// Reads a CSV flight log with the columns `config` names.
///
/// Empty cells are missing values. Errors name the file, the line (the header is line 1) and the
/// column: a missing column, a non-numeric cell, a non-finite value in a used row (all counted,
/// the first few listed), a time that does not increase, a time step other than `sample_time`,
/// and a flight in which the sample rule selects no row.
pub fn read_csv(path: &Path, config: &Config) -> Result<Flight> {
    read_flight_as(path, config, Format::Csv)
}

/// Reads one flight log of the given format, whatever its extension.
pub fn read_flight_as(path: &Path, config: &Config, format: Format) -> Result<Flight> {
    let plan = Plan::of(config);
    let signals = read_signals_as(path, config, &plan, format)?;
    flight_of(signals, config, &plan)
}

/// Reads the configured signals of a flight log on its grid, converted, before the sample rule:
/// what `aerofdi convert` writes.
pub fn read_signals(path: &Path, config: &Config) -> Result<Signals> {
    read_signals_as(path, config, &Plan::of(config), Format::of(path)?)
}

/// The signals of `plan` from the file `path` of `format`, on their grid.
fn read_signals_as(path: &Path, config: &Config, plan: &Plan, format: Format) -> Result<Signals> {
    signals_from(format.open(path)?.as_ref(), path, config, plan)
}

/// Reads one flight through a reader of one's own (a format the crate does not know): `source`
/// is the file `path` opened by its [`LogSource`]; the rest is as [`read_flight`].
pub fn read_flight_from(source: &dyn LogSource, path: &Path, config: &Config) -> Result<Flight> {
    let plan = Plan::of(config);
    let signals = signals_from(source, path, config, &plan)?;
    flight_of(signals, config, &plan)
}

/// The signals of `plan` from `source` (the file `path`), on their grid.
fn signals_from(
    source: &dyn LogSource,
    path: &Path,
    config: &Config,
    plan: &Plan,
) -> Result<Signals> {
    match source.samples(plan)? {
        Samples::Table(table) => table_signals(path, config, plan, table),
        Samples::Series(series) => log_signals(path, config, plan, series),
    }
}

/// An error naming the first flight file given twice (the same file after links and relative
/// paths, e.g. as a training and a validation flight): it would count twice.
pub fn refuse_repeated_flights(paths: &[&Path]) -> Result<()> {
    let mut seen: Vec<(PathBuf, &Path)> = Vec::with_capacity(paths.len());
    for &path in paths {
        let canonical = crate::output::resolve(path)?;
        if let Some((_, first)) = seen.iter().find(|(c, _)| *c == canonical) {
            return Err(Error::data(
                path,
                DataErrorKind::RepeatedFlight {
                    first: first.to_path_buf(),
                },
            ));
        }
        seen.push((canonical, path));
    }
    Ok(())
}

/// Reads several flight logs, failing on the first bad one.
pub fn read_flights(paths: &[PathBuf], config: &Config) -> Result<Vec<Flight>> {
    paths.iter().map(|p| read_flight(p, config)).collect()
}
