//! Writing resampled signals (`aerofdi convert`): a time column and one column per signal, CSV or
//! (feature `parquet`) Parquet by the output's extension. Missing values are empty cells / nulls.
//! Written CSV round-trips exactly: floats are printed in their shortest exact form.

use std::path::Path;

use crate::data::{Format, Signals};
use crate::error::{DataErrorKind, Error, Result};

/// Writes `signals` with the time column `time_name` to `path` (`.csv` or `.parquet`).
pub fn write_signals(signals: &Signals, time_name: &str, path: &Path) -> Result<()> {
    match Format::of(path)? {
        Format::Csv => write_csv(signals, time_name, path),
        Format::Parquet => write_parquet(signals, time_name, path),
        Format::ULog | Format::DataFlash => Err(Error::data(path, DataErrorKind::NotWritable)),
    }
}

fn write_csv(signals: &Signals, time_name: &str, path: &Path) -> Result<()> {
    let fail = |e: ::csv::Error| {
        Error::data(
            path,
            DataErrorKind::NotWritten {
                detail: e.to_string(),
            },
        )
    };
    let mut w = ::csv::Writer::from_path(path).map_err(fail)?;
    let header = std::iter::once(time_name).chain(signals.names.iter().map(String::as_str));
    w.write_record(header).map_err(fail)?;
    let cell = |v: f64| {
        if v.is_finite() {
            v.to_string()
        } else {
            String::new()
        }
    };
    for k in 0..signals.time.len() {
        let row = std::iter::once(signals.time[k])
            .chain(signals.columns.iter().map(|c| c[k]))
            .map(cell);
        w.write_record(row).map_err(fail)?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

#[cfg(feature = "parquet")]
fn write_parquet(signals: &Signals, time_name: &str, path: &Path) -> Result<()> {
    crate::data::parquet::write(
        path,
        time_name,
        &signals.time,
        &signals.names,
        &signals.columns,
    )
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_signals: &Signals, _time_name: &str, path: &Path) -> Result<()> {
    Err(Error::data(path, DataErrorKind::NoParquetSupport))
}
