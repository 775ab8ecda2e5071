//! The reader every flight-file format implements: open a file, describe what it holds, and
//! deliver the samples of the signals a [`Plan`] wants, as a table on the sample grid or as each
//! signal's own time series. It is public so that a format outside the crate can be read:
//! implement [`LogSource`] and pass the reader to [`read_flight_from`](crate::data::read_flight_from);
//! the grid, the unit conversions and the sample rule come with it.

use std::path::Path;

use crate::data::{Plan, Series, Table};
use crate::error::{DataErrorKind, Error, Result};

/// The samples of the signals of a [`Plan`], in the order of [`Plan::wanted`].
pub enum Samples {
    /// A table whose rows are the sample grid (CSV, Parquet): its time column and the raw
    /// columns.
    Table(Table),
    /// Each signal's own samples (ULog, DataFlash), to be resampled onto one grid.
    Series(Vec<Series>),
}

/// A flight file opened by the reader of its format. A format of the crate implements this and
/// gets a variant in [`Format`](crate::data::Format); a format outside the crate implements it
/// and is read by [`read_flight_from`](crate::data::read_flight_from). Errors name the file
/// ([`Error::Data`](crate::Error::Data) with [`DataErrorKind::Unreadable`](crate::error::DataErrorKind::Unreadable)
/// for a damaged file, [`DataErrorKind::SourceNotFound`](crate::error::DataErrorKind::SourceNotFound)
/// for a source the file does not have).
pub trait LogSource {
    /// Opens `path`: a log is parsed whole; a table, read column by column, is only named.
    fn open(path: &Path) -> Result<Self>
    where
        Self: Sized;

    /// What the file holds, for a person writing a configuration (`aerofdi inspect`): its
    /// signals or columns with their types, counts or rates, and first values.
    fn describe(&self) -> Result<String>;

    /// The raw samples of the signals `plan` wants (no unit conversion).
    fn samples(&self, plan: &Plan) -> Result<Samples>;
}

/// The [`Samples`] of a log whose signals are read one by one by their source: `series` is
/// called with each [`Wanted::source_name`](crate::data::Wanted::source_name) of the plan, in order.
pub fn series_of(plan: &Plan, series: impl Fn(&str) -> Result<Series>) -> Result<Samples> {
    plan.wanted
        .iter()
        .map(|w| series(w.source_name()))
        .collect::<Result<Vec<_>>>()
        .map(Samples::Series)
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
