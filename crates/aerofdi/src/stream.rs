//! The streaming monitor: CSV rows in (a file or a live telemetry pipe, read row by row), one
//! diagnosis of the core's [`Monitor`] out per row, as JSON lines or as declarations only.
//!
//! Rows the model's sample rule rejects are not given to the monitor (its models hold only in
//! the flight phase they were fitted on) and are reported as `"used": false`. Missing or
//! non-finite values are given to it: the core skips such a sample without touching its state
//! and the row is reported with `"skipped": true`. The bank starts at the first detector alarm
//! (§5, eq 43) — or, with a trigger time, at the first used row at or after it (the paper's ideal
//! detection at k_f) — and the first sensor whose belief reaches the threshold is declared; that
//! declaration stands for the rest of the stream.

use std::io::{BufRead, Write};
use std::path::Path;

use aerofdi_core::{Activation, Method};
use serde_json::json;

use crate::data::Header;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::online::{ModelBuffers, core_error};

/// What the stream prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// One JSON object per row.
    JsonLines,
    /// One line per declaration, and a closing line.
    Summary,
}

/// A declaration, as the summary reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct Declaration {
    pub time: f64,
    pub sensor: String,
    /// The chosen method's estimate on the declaring sample, in the sensor's unit.
    pub amplitude: Option<f64>,
    /// Time of the detection that started the bank.
    pub detected_at: f64,
}

/// Counts over a whole stream.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSummary {
    pub rows: usize,
    pub used: usize,
    pub skipped: usize,
    /// Rows on which the detector's M-of-N alarm was on.
    pub alarms: usize,
    pub declaration: Option<Declaration>,
}

/// How the monitor runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamSettings {
    /// The method whose beliefs decide.
    pub method: Method,
    /// Start the bank at this time instead of at the first detector alarm.
    pub trigger_at: Option<f64>,
    pub output: Output,
}

/// Runs the monitor of `model` over CSV rows from `input`, writing to `output`. `name` is used
/// in error messages. Output is flushed after every row.
pub fn monitor_csv(
    model: &Model,
    settings: StreamSettings,
    input: impl BufRead,
    mut output: impl Write,
    name: &Path,
) -> Result<StreamSummary> {
    let (method, mode) = (settings.method, settings.output);
    let activation = match settings.trigger_at {
        Some(_) => Activation::External,
        None => Activation::Detector,
    };
    let err = |message: String| Error::Data {
        path: name.to_path_buf(),
        message,
    };
    let io = |e: std::io::Error| Error::io("<output>", e);
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.monitor_storage();
    let mut monitor = buffers.monitor(method, activation, &mut storage)?;
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(input);
    let header = Header::new(reader.headers().map_err(|e| err(e.to_string()))?);
    let column = |wanted: &str, role: &str| header.find(wanted, role).map_err(err);
    let time_col = column(&model.time_column, "time column")?;
    let sensor_cols: Vec<usize> = model
        .sensors
        .iter()
        .map(|s| column(&s.name, "sensor"))
        .collect::<Result<_>>()?;
    let input_cols: Vec<usize> = model
        .inputs
        .iter()
        .map(|s| column(&s.name, "input"))
        .collect::<Result<_>>()?;
    let rule_cols: Vec<usize> = match &model.sample_rule {
        Some(rule) => rule
            .columns()
            .map(|c| column(c, "sample rule"))
            .collect::<Result<_>>()?,
        None => Vec::new(),
    };

    let (n, m) = (model.n_x(), model.n_u());
    let mut x = vec![0.0; n];
    let mut u = vec![0.0; m];
    let mut beliefs = vec![0.0; n];
    let mut summary = StreamSummary {
        rows: 0,
        used: 0,
        skipped: 0,
        alarms: 0,
        declaration: None,
    };
    let mut detected_at: Option<f64> = None;
    let mut record = ::csv::StringRecord::new();
    while reader
        .read_record(&mut record)
        .map_err(|e| err(e.to_string()))?
    {
        let cell = |col: usize| header.number(&record, col).map_err(err);
        summary.rows += 1;
        let time = cell(time_col)?;
        let used = match &model.sample_rule {
            Some(rule) => {
                let mut all = true;
                for (cond, &c) in rule.conditions.iter().zip(&rule_cols) {
                    all &= cond.holds(cell(c)?);
                }
                all
            }
            None => true,
        };
        if !used {
            if mode == Output::JsonLines {
                writeln!(output, "{}", json!({"time": time, "used": false})).map_err(io)?;
                output.flush().map_err(io)?;
            }
            continue;
        }
        summary.used += 1;
        for (v, &c) in x.iter_mut().zip(&sensor_cols) {
            *v = cell(c)?;
        }
        for (v, &c) in u.iter_mut().zip(&input_cols) {
            *v = cell(c)?;
        }
        if settings.trigger_at.is_some_and(|t| time >= t) {
            monitor.trigger();
        }
        let diagnosis = monitor.step(&x, &u).map_err(core_error)?;
        summary.skipped += usize::from(diagnosis.skipped);
        summary.alarms += usize::from(diagnosis.detected);
        // The start of the current activation (a released bank starts afresh at the next alarm).
        if !diagnosis.active {
            detected_at = None;
        } else if detected_at.is_none() {
            detected_at = Some(time);
        }
        let newly_declared = summary.declaration.is_none() && diagnosis.declared.is_some();
        if let (true, Some(d)) = (newly_declared, diagnosis.declared) {
            let declaration = Declaration {
                time,
                sensor: model.sensors[d.sensor].name.clone(),
                amplitude: d.amplitude,
                detected_at: detected_at.unwrap_or(time),
            };
            if mode == Output::Summary {
                writeln!(output, "{}", describe(&declaration, model, d.sensor)).map_err(io)?;
                output.flush().map_err(io)?;
            }
            summary.declaration = Some(declaration);
        }
        if mode == Output::JsonLines {
            monitor.beliefs(&mut beliefs).map_err(core_error)?;
            let isolations: serde_json::Map<String, serde_json::Value> = Method::ALL
                .iter()
                .map(|&method| {
                    let value = match diagnosis.isolation(method) {
                        Some(i) => json!({
                            "sensor": model.sensors[i.sensor].name,
                            "amplitude": i.amplitude,
                        }),
                        None => serde_json::Value::Null,
                    };
                    (method.as_str().to_string(), value)
                })
                .collect();
            let declared = diagnosis
                .declared
                .map(|d| json!({"sensor": model.sensors[d.sensor].name, "amplitude": d.amplitude}));
            let row = json!({
                "time": time,
                "used": true,
                "skipped": diagnosis.skipped,
                "statistic": finite_or_null(diagnosis.statistic),
                "detected": diagnosis.detected,
                "active": diagnosis.active,
                "beliefs": if diagnosis.active { json!(beliefs) } else { serde_json::Value::Null },
                "declared": declared,
                "isolations": isolations,
            });
            writeln!(output, "{row}").map_err(io)?;
            output.flush().map_err(io)?;
        }
    }
    if mode == Output::Summary {
        if summary.declaration.is_none() {
            writeln!(output, "no fault declared").map_err(io)?;
        }
        writeln!(
            output,
            "{} rows, {} used by the sample rule, {} skipped (missing values), detector alarm on {}, method {}",
            summary.rows,
            summary.used,
            summary.skipped,
            summary.alarms,
            method.as_str()
        )
        .map_err(io)?;
    }
    Ok(summary)
}

fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}

fn describe(d: &Declaration, model: &Model, sensor: usize) -> String {
    let unit = &model.sensors[sensor].unit;
    let amplitude = d
        .amplitude
        .map_or("unknown".to_string(), |a| format!("{a:+.4} {unit}"));
    format!(
        "t = {:.2} s: fault declared on {} (amplitude {amplitude}), {:.2} s after detection at t = {:.2} s",
        d.time,
        d.sensor,
        d.time - d.detected_at,
        d.detected_at
    )
}
