//! The common time grid of a flight's signals: a table's rows checked as the grid (its time
//! column steps by `data.sample_time`), or a log's signals resampled onto one grid spanning them
//! (refusing a grid a corrupt timestamp would make huge). Both give [`Signals`], converted to
//! the signals' units.

use std::path::{Path, PathBuf};

use crate::config::Config;
use crate::data::{Plan, resample};
use crate::error::{DataErrorKind, Error, Result, Row};

/// Largest resampling grid of a log (a guard against corrupt timestamps): 100 h at 1 kHz.
const MAX_GRID_ROWS: usize = 360_000_000;

/// A table's rows: time and one raw column per [`Plan::wanted`] (in its order, raw: before the
/// unit conversion), and how to name row `k`. Its time column must step by `data.sample_time`.
pub struct Table {
    pub time: Vec<f64>,
    pub columns: Vec<Vec<f64>>,
    /// Name of the time column as found, for messages.
    pub time_name: String,
    /// Row `k` as a file names it: a line (CSV, the header is line 1) or a row (Parquet, from 1).
    pub row_label: Box<dyn Fn(usize) -> Row>,
}

/// A log signal's own samples: time in seconds and raw values (NaN where not finite).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub time: Vec<f64>,
    pub values: Vec<f64>,
}

/// A flight's configured signals on one grid, converted to their units, before the sample rule.
pub struct Signals {
    pub path: PathBuf,
    /// Grid times, seconds.
    pub time: Vec<f64>,
    /// Signal names: sensors, inputs, `[[signals]]`, then raw sample-rule columns.
    pub names: Vec<String>,
    /// One column per name; NaN where missing.
    pub columns: Vec<Vec<f64>>,
    /// For tables: how to name row `k` (a line or a row); `None` for resampled logs.
    pub(crate) row_label: Option<Box<dyn Fn(usize) -> Row>>,
}

/// The rows of a table are the grid: checks the time column and converts.
pub(crate) fn table_signals(
    path: &Path,
    config: &Config,
    plan: &Plan,
    table: Table,
) -> Result<Signals> {
    if table.time.is_empty() {
        return Err(Error::data(
            path,
            DataErrorKind::NoRows {
                after_header: false,
            },
        ));
    }
    let at_time = |k: usize, kind| {
        Error::data_at(
            path,
            (table.row_label)(k),
            Some(table.time_name.clone()),
            kind,
        )
    };
    for k in 0..table.time.len() {
        let t = table.time[k];
        if !t.is_finite() {
            return Err(at_time(k, DataErrorKind::TimeNotFinite));
        }
        if k > 0 && t <= table.time[k - 1] {
            return Err(at_time(
                k,
                DataErrorKind::TimeNotIncreasing {
                    time: t,
                    previous: table.time[k - 1],
                },
            ));
        }
    }
    check_time_step(&table.time, config.data.sample_time)
        .map_err(|kind| Error::data(path, kind))?;
    let columns = table
        .columns
        .iter()
        .zip(&plan.wanted)
        .map(|(raw, w)| raw.iter().map(|&v| w.source.convert(v)).collect())
        .collect();
    Ok(Signals {
        path: path.to_path_buf(),
        time: table.time,
        names: plan.wanted.iter().map(|w| w.name.clone()).collect(),
        columns,
        row_label: Some(table.row_label),
    })
}

/// Resamples each series onto the grid spanning all of them and converts.
pub(crate) fn log_signals(
    path: &Path,
    config: &Config,
    plan: &Plan,
    series: Vec<Series>,
) -> Result<Signals> {
    let dt = config.data.sample_time;
    let (start, end) = series
        .iter()
        .filter_map(|s| Some((*s.time.first()?, *s.time.last()?)))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (s, e)| {
            (a.min(s), b.max(e))
        });
    if !(start.is_finite() && end.is_finite()) {
        return Err(Error::data(path, DataErrorKind::NoSamples));
    }
    let rows = (end - start) / dt;
    check_span(path, plan, &series, rows, dt)?;
    if rows > MAX_GRID_ROWS as f64 {
        return Err(corrupt_timestamp(
            path,
            format!(
                "the configured signals span {start} s to {end} s: {rows:.0} rows at \
                 data.sample_time = {dt} s is more than {MAX_GRID_ROWS}; a timestamp is probably \
                 corrupt (see the time ranges in `aerofdi inspect`)"
            ),
        ));
    }
    // Log times are whole microseconds: so are the grid times (exact, and printed short).
    let time: Vec<f64> = resample::grid(start, end, dt)
        .into_iter()
        .map(|t| (t * 1e6).round() / 1e6)
        .collect();
    let columns = series
        .iter()
        .zip(&plan.wanted)
        .map(|(s, w)| {
            resample::resample(
                &s.time,
                &s.values,
                &time,
                w.source.resample,
                w.source.max_gap_s,
            )
            .into_iter()
            .map(|v| w.source.convert(v))
            .collect()
        })
        .collect();
    Ok(Signals {
        path: path.to_path_buf(),
        time,
        names: plan.wanted.iter().map(|w| w.name.clone()).collect(),
        columns,
        row_label: None,
    })
}

/// A grid longer than this many rows is checked for an isolated timestamp ([`check_span`]).
const SPAN_CHECKED_ROWS: f64 = 1e5;

/// A grid of more rows than this per sample of the used signals (all of them together) is
/// refused: its size would not be bounded by the file's (e.g. 1 Hz GPS on a 1 kHz grid is 1000).
const ROWS_PER_SAMPLE: f64 = 1000.0;

/// A gap between the samples of the used signals longer than this, and longer than the rest of
/// their span, is taken for a corrupt timestamp: no flight log pauses for hours.
const CORRUPT_GAP_S: f64 = 3600.0;

/// The grid of a log spans its used signals' samples: when one gap between them (all signals'
/// samples merged) is longer than [`CORRUPT_GAP_S`] and than everything else together, the
/// samples on the smaller side are out of line, most likely a corrupt timestamp. Then the grid
/// would be mostly empty and possibly huge: an error naming the field and the timestamp. Any
/// other grid of more than [`ROWS_PER_SAMPLE`] rows per sample is refused too, so that the
/// memory a log costs is bounded by its size.
fn check_span(path: &Path, plan: &Plan, series: &[Series], rows: f64, dt: f64) -> Result<()> {
    if rows <= SPAN_CHECKED_ROWS {
        return Ok(());
    }
    let mut merged: Vec<(f64, usize, usize)> = series
        .iter()
        .enumerate()
        .flat_map(|(i, s)| s.time.iter().enumerate().map(move |(k, &t)| (t, i, k)))
        .collect();
    merged.sort_by(|a, b| a.0.total_cmp(&b.0));
    let Some((at, gap)) = merged
        .windows(2)
        .enumerate()
        .map(|(j, w)| (j + 1, w[1].0 - w[0].0))
        .max_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return Ok(());
    };
    let span = merged[merged.len() - 1].0 - merged[0].0;
    if !(gap > CORRUPT_GAP_S && gap > span - gap) {
        if rows > ROWS_PER_SAMPLE * merged.len() as f64 {
            let (first, last) = (merged[0], merged[merged.len() - 1]);
            return Err(corrupt_timestamp(
                path,
                format!(
                    "the configured signals have {} samples from {} s ({} `{}`) to {} s ({} `{}`): \
                     a grid at data.sample_time = {dt} s would have {rows:.0} rows, more than \
                     {ROWS_PER_SAMPLE} per sample; a timestamp is probably corrupt (see the time \
                     ranges in `aerofdi inspect`) or data.sample_time is far too small",
                    merged.len(),
                    first.0,
                    plan.wanted[first.1].role,
                    plan.wanted[first.1].source_name(),
                    last.0,
                    plan.wanted[last.1].role,
                    plan.wanted[last.1].source_name(),
                ),
            ));
        }
        return Ok(());
    }
    // The smaller side is out of line; name its sample nearest the gap.
    let (t, i, k) = if at <= merged.len() - at {
        merged[at - 1]
    } else {
        merged[at]
    };
    let others = at.max(merged.len() - at);
    Err(corrupt_timestamp(
        path,
        format!(
            "{} `{}` (source `{}`): sample {} at {t} s is {gap:.0} s away from the other {others} \
             samples of the configured signals; a timestamp is probably corrupt (a grid over \
             it would have {rows:.0} rows at data.sample_time = {} s)",
            plan.wanted[i].role,
            plan.wanted[i].name,
            plan.wanted[i].source_name(),
            k + 1,
            dt
        ),
    ))
}

fn corrupt_timestamp(path: &Path, detail: String) -> Error {
    Error::data(path, DataErrorKind::CorruptTimestamp { detail })
}

/// The median time step must equal `sample_time` within 1 %.
fn check_time_step(time: &[f64], sample_time: f64) -> std::result::Result<(), DataErrorKind> {
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return Ok(());
    }
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    if (median - sample_time).abs() > 0.01 * sample_time {
        return Err(DataErrorKind::TimeStep {
            median,
            sample_time,
        });
    }
    Ok(())
}
