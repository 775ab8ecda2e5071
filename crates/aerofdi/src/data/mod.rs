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
mod flight;
mod format;
mod grid;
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
pub use self::csv::read_csv;
pub use self::flight::Flight;
pub use self::format::Format;
pub(crate) use self::grid::Table;
pub use self::grid::{Series, Signals};
use self::grid::{log_signals, table_signals};
pub use self::plan::{Plan, Wanted};
use self::select::flight_of;
use self::source::Samples;

use crate::config::Config;
use crate::error::{DataErrorKind, Error, Result};

/// Reads one flight log, choosing the reader by the file's extension (see [`Format::of`]).
pub fn read_flight(path: &Path, config: &Config) -> Result<Flight> {
    read_flight_as(path, config, Format::of(path)?)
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
    match format.open(path)?.samples(plan)? {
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

/// The file `path` cannot be read, for the reason `e` gives.
pub(crate) fn unreadable(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::data(
        path,
        DataErrorKind::Unreadable {
            detail: e.to_string(),
        },
    )
}

/// Reads several flight logs, failing on the first bad one.
pub fn read_flights(paths: &[PathBuf], config: &Config) -> Result<Vec<Flight>> {
    paths.iter().map(|p| read_flight(p, config)).collect()
}
