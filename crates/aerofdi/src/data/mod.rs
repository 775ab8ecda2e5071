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

pub mod columns;
mod csv;
pub mod dataflash;
mod flight;
pub mod inspect;
#[cfg(feature = "parquet")]
pub mod parquet;
#[cfg(feature = "parquet")]
mod parquet_pages;
pub mod phase;
pub mod resample;
pub mod ulog;
pub mod write;

use std::path::{Path, PathBuf};

pub use self::csv::Header;
pub use self::csv::read_csv;
pub use self::flight::Flight;

use crate::config::{Config, Source};
use crate::error::{DataErrorKind, Error, MissingCell, Result, Row};

/// How many bad cells an error message lists before it only counts.
const LISTED: usize = 5;

/// Largest resampling grid of a log (a guard against corrupt timestamps): 100 h at 1 kHz.
const MAX_GRID_ROWS: usize = 360_000_000;

/// The file formats [`read_flight`] knows, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Parquet,
    ULog,
    DataFlash,
}

impl Format {
    /// The format of `path` by its extension (case-insensitive): `.csv`, `.parquet`/`.pq`, `.ulg`,
    /// `.bin`.
    pub fn of(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(Format::Csv),
            Some("parquet" | "pq") => Ok(Format::Parquet),
            Some("ulg") => Ok(Format::ULog),
            Some("bin") => Ok(Format::DataFlash),
            _ => Err(Error::data(path, DataErrorKind::UnknownFormat)),
        }
    }
}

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

fn read_signals_as(path: &Path, config: &Config, plan: &Plan, format: Format) -> Result<Signals> {
    match format {
        Format::Csv => table_signals(path, config, plan, csv::read_table(path, plan)?),
        Format::Parquet => read_parquet_signals(path, config, plan),
        Format::ULog => {
            let log = ulog::ULog::read(path)?;
            let series = plan
                .wanted
                .iter()
                .map(|w| log.series(w.source_name()))
                .collect::<Result<Vec<_>>>()?;
            log_signals(path, config, plan, series)
        }
        Format::DataFlash => {
            let log = dataflash::DataFlash::read(path)?;
            let series = plan
                .wanted
                .iter()
                .map(|w| log.series(w.source_name()))
                .collect::<Result<Vec<_>>>()?;
            log_signals(path, config, plan, series)
        }
    }
}

#[cfg(feature = "parquet")]
fn read_parquet_signals(path: &Path, config: &Config, plan: &Plan) -> Result<Signals> {
    table_signals(path, config, plan, parquet::read_table(path, plan)?)
}

#[cfg(not(feature = "parquet"))]
fn read_parquet_signals(path: &Path, _config: &Config, _plan: &Plan) -> Result<Signals> {
    Err(Error::data(path, DataErrorKind::NoParquetSupport))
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

/// One signal a reader must deliver.
#[derive(Debug, Clone)]
pub struct Wanted {
    /// The configured name (or, for a sample-rule column that names no signal, the column).
    pub name: String,
    /// `sensor`, `input`, `signal` or `sample rule`, for error messages.
    pub role: &'static str,
    pub source: Source,
}

impl Wanted {
    /// The field to read: `source`, or the name.
    pub fn source_name(&self) -> &str {
        self.source.source.as_deref().unwrap_or(&self.name)
    }
}

/// What a configuration reads: sensors, inputs, `[[signals]]`, then sample-rule columns that name
/// none of them (read raw, with the default conversion and resampling).
#[derive(Debug, Clone)]
pub struct Plan {
    /// The time column of tables (`data.time_column`).
    pub time_column: String,
    pub wanted: Vec<Wanted>,
    pub n_x: usize,
    pub n_u: usize,
    /// For each condition of the sample rule, its signal in `wanted`.
    pub rule: Vec<usize>,
}

impl Plan {
    pub fn of(config: &Config) -> Plan {
        let role = |table: &str| match table {
            "sensors" => "sensor",
            "inputs" => "input",
            _ => "signal",
        };
        let mut wanted: Vec<Wanted> = config
            .named_sources()
            .into_iter()
            .map(|(table, name, source)| Wanted {
                name: name.to_string(),
                role: role(table),
                source,
            })
            .collect();
        let mut rule = Vec::new();
        for column in config.data.use_when.iter().flat_map(|r| r.columns()) {
            let k = match wanted.iter().position(|w| w.name == column) {
                Some(k) => k,
                None => {
                    wanted.push(Wanted {
                        name: column.to_string(),
                        role: "sample rule",
                        source: Source::default(),
                    });
                    wanted.len() - 1
                }
            };
            rule.push(k);
        }
        Plan {
            time_column: config.data.time_column.clone(),
            wanted,
            n_x: config.sensors.len(),
            n_u: config.inputs.len(),
            rule,
        }
    }
}

/// A table's rows: time and one raw column per [`Plan::wanted`], and how to name row `k`.
pub(crate) struct Table {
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
    row_label: Option<Box<dyn Fn(usize) -> Row>>,
}

/// The rows of a table are the grid: checks the time column and converts.
fn table_signals(path: &Path, config: &Config, plan: &Plan, table: Table) -> Result<Signals> {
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
fn log_signals(path: &Path, config: &Config, plan: &Plan, series: Vec<Series>) -> Result<Signals> {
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

/// Applies the sample rule and its phases to the signals. In a table a missing value in a row
/// the rule selects is a defect of the file and an error naming it; in a resampled log such a
/// row is only excluded and counted.
fn flight_of(signals: Signals, config: &Config, plan: &Plan) -> Result<Flight> {
    let (flight, selected_missing) = assemble(&signals, config, plan);
    if let Some(label) = &signals.row_label {
        let mut count = 0usize;
        let mut cells = Vec::new();
        for k in (0..flight.rows()).filter(|&k| selected_missing[k]) {
            for (w, col) in plan.wanted[..plan.n_x + plan.n_u]
                .iter()
                .zip(&signals.columns)
            {
                if !col[k].is_finite() {
                    count += 1;
                    if cells.len() < LISTED {
                        cells.push(MissingCell {
                            row: label(k),
                            column: w.source_name().to_string(),
                            value: col[k],
                        });
                    }
                }
            }
        }
        if count > 0 {
            return Err(Error::data(
                &signals.path,
                DataErrorKind::MissingValues { count, cells },
            ));
        }
    }
    check_used(flight, config)
}

/// Builds the flight from the signals: the missing mask, the rule, its phases. Also returns the
/// rows that would be used but for a missing sensor or input.
fn assemble(signals: &Signals, config: &Config, plan: &Plan) -> (Flight, Vec<bool>) {
    let rows = signals.time.len();
    let cols = &signals.columns;
    let (n_x, n_u) = (plan.n_x, plan.n_u);
    let mut flight = Flight {
        path: signals.path.clone(),
        x: Vec::with_capacity(rows * n_x),
        u: Vec::with_capacity(rows * n_u),
        used: Vec::with_capacity(rows),
        missing: Vec::with_capacity(rows),
        time: signals.time.clone(),
        n_x,
        n_u,
    };
    let rule = config.data.use_when.as_ref();
    let mut rule_true = Vec::with_capacity(rows);
    for k in 0..rows {
        flight.x.extend(cols[..n_x].iter().map(|s| s[k]));
        flight.u.extend(cols[n_x..n_x + n_u].iter().map(|s| s[k]));
        let missing = cols[..n_x + n_u].iter().any(|s| !s[k].is_finite());
        flight.missing.push(missing);
        rule_true.push(rule.is_none_or(|r| r.holds(&plan.rule, |i| cols[i][k])));
    }
    let in_phase = phase::phases(
        &rule_true,
        config.data.sample_time,
        config.data.min_duration_s,
        config.data.bridge_gaps_s,
    );
    let mut selected_missing = Vec::with_capacity(rows);
    for k in 0..rows {
        let rule_values_finite = plan.rule.iter().all(|&i| cols[i][k].is_finite());
        let selected = in_phase[k] && rule_values_finite;
        flight.used.push(selected && !flight.missing[k]);
        selected_missing.push(selected && flight.missing[k]);
    }
    (flight, selected_missing)
}

/// A flight in which no row is used is an error.
fn check_used(flight: Flight, config: &Config) -> Result<Flight> {
    if flight.used_rows() > 0 {
        return Ok(flight);
    }
    let rule = config
        .data
        .use_when
        .as_ref()
        .map_or("(all rows)".to_string(), |r| r.to_string());
    Err(Error::data(
        &flight.path,
        DataErrorKind::NoUsedRows {
            rule,
            rows: flight.rows(),
            missing: flight.missing_rows(),
        },
    ))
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
