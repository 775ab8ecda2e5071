//! The streaming monitor: a flight's rows in (a CSV file or a live telemetry pipe, read row by
//! row; a ULog, DataFlash or Parquet file, read whole through the log readers), each fed to the
//! core's [`Session`] (which owns the per-row rules), one diagnosis out per row, as JSON lines or
//! as events only.
//!
//! Every row is read exactly as `fit` reads it (one [`Plan`] of the model's configuration):
//! each signal from its `source` column, converted by its `scale` and `offset`, the sample rule
//! on the converted values. Rows the rule rejects are not given to the monitor (its models hold
//! only in the flight phase they were fitted on) and are reported as `"used": false`; the flight
//! phase keys (`min_duration_s`, `bridge_gaps_s`) need later rows and apply to logs read whole,
//! not to a CSV stream. Missing or non-finite values are given to the monitor, which skips the
//! sample without touching its state (`"skipped": true`). The per-row rules (times must
//! increase, a gap of more than `[data] segment_gap_s` between used rows starts a new segment,
//! the trigger, the detection time) are the session's ([`aerofdi_core::Session`]); a row it
//! refuses is an error naming the row.
//!
//! The bank starts at a detection (or, with a trigger time, at the first used row at or after
//! it: the paper's ideal detection); declarations and clears are reported as they happen.

use std::io::{BufRead, Write};
use std::path::Path;

use aerofdi_core::{Diagnosis, Method, Session};
use serde_json::json;

use crate::bridge::{ModelBuffers, core_error_in, row_error};
use crate::data::{Format, Plan, PlanRows};
use crate::error::{DataErrorKind, Error, EvaluateErrorKind, Result, Row as TableRow};
use crate::model::ModelFile;

/// What the stream prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// One JSON object per row.
    JsonLines,
    /// One line per event (detection, declaration, clear), and a closing line.
    Summary,
}

/// A declaration, as the summary reports it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Declaration {
    pub time: f64,
    pub sensor: String,
    /// The chosen method's estimate on the declaring sample, in the sensor's unit.
    pub amplitude: Option<f64>,
    /// Time of the detection that started the bank.
    pub detected_at: f64,
}

/// A declaration that ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Clear {
    pub time: f64,
    pub sensor: String,
}

/// Counts over a whole stream.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct StreamSummary {
    pub rows: usize,
    pub used: usize,
    pub skipped: usize,
    /// Segments of used rows (split at gaps longer than `[data] segment_gap_s`).
    pub segments: usize,
    /// Rows on which the detector's M-of-N alarm was on.
    pub alarms: usize,
    /// Detections: the bank started by an alarm.
    pub detections: usize,
    pub declarations: Vec<Declaration>,
    pub clears: Vec<Clear>,
}

impl StreamSummary {
    /// The first declaration, if any.
    pub fn first_declaration(&self) -> Option<&Declaration> {
        self.declarations.first()
    }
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

/// One row as the monitor takes it.
struct Row<'a> {
    time: f64,
    used: bool,
    x: &'a [f64],
    u: &'a [f64],
}

/// The session over rows, writing as it goes.
struct Runner<'m, W: Write> {
    model: &'m ModelFile,
    model_path: &'m Path,
    settings: StreamSettings,
    output: W,
    summary: StreamSummary,
    beliefs: Vec<f64>,
}

/// Runs the monitor of `model` over the CSV rows of `input`, writing to `output`. `name` is
/// used in error messages; `model_path` names the model in core errors. Output is flushed after
/// every row.
pub fn monitor_csv(
    model: &ModelFile,
    model_path: &Path,
    settings: StreamSettings,
    input: impl BufRead,
    output: impl Write,
    name: &Path,
) -> Result<StreamSummary> {
    check_trigger(settings)?;
    let plan = Plan::of(&model.config);
    let reader = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(input);
    let mut rows = PlanRows::new(reader, name, &plan, |path, e| {
        crate::data::unreadable(path, e)
    })?;
    let (n, m) = (plan.n_x, plan.n_u);
    let mut values = vec![0.0; plan.wanted.len()];
    let mut runner = Runner::new(model, model_path, settings, output);
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.monitor_storage();
    let mut session = runner.session(&buffers, &mut storage)?;
    while let Some((line, time)) = rows.next(&mut values)? {
        for (v, w) in values.iter_mut().zip(&plan.wanted) {
            *v = w.source.convert(*v);
        }
        let used = model
            .sample_rule
            .as_ref()
            .is_none_or(|rule| rule.holds(&plan.rule, |i| values[i]));
        let row = Row {
            time,
            used,
            x: &values[..n],
            u: &values[n..n + m],
        };
        runner
            .row(&mut session, &row)
            .map_err(|e| locate(e, name, TableRow::Line(line)))?;
    }
    runner.finish(&session, name)
}

/// Runs the monitor of `model` over a flight log read whole (ULog, DataFlash, Parquet, or CSV
/// with the flight-phase keys) with the model's configuration.
pub fn monitor_file(
    model: &ModelFile,
    model_path: &Path,
    settings: StreamSettings,
    path: &Path,
    output: impl Write,
) -> Result<StreamSummary> {
    check_trigger(settings)?;
    let flight = crate::data::read_flight(path, &model.config)?;
    let mut runner = Runner::new(model, model_path, settings, output);
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.monitor_storage();
    let mut session = runner.session(&buffers, &mut storage)?;
    for k in 0..flight.rows() {
        let row = Row {
            time: flight.time[k],
            used: flight.used[k],
            x: flight.x_row(k),
            u: flight.u_row(k),
        };
        runner
            .row(&mut session, &row)
            .map_err(|e| locate(e, path, TableRow::Number(k + 1)))?;
    }
    runner.finish(&session, path)
}

/// Whether `path` is read whole by [`monitor_file`] rather than streamed: every format but CSV,
/// and CSV when the model's configuration has flight-phase keys (they need later rows).
pub fn reads_whole(model: &ModelFile, path: &Path) -> Result<bool> {
    let phases = model.config.data.min_duration_s > 0.0 || model.config.data.bridge_gaps_s > 0.0;
    Ok(Format::of(path)? != Format::Csv || phases)
}

fn check_trigger(settings: StreamSettings) -> Result<()> {
    match settings.trigger_at {
        Some(time) if !time.is_finite() => {
            Err(Error::evaluate(EvaluateErrorKind::TriggerNotFinite {
                time,
            }))
        }
        _ => Ok(()),
    }
}

/// Adds the place in the flight to a time-order error.
fn locate(e: Error, path: &Path, row: TableRow) -> Error {
    match e {
        Error::Data { kind, .. } => Error::data_at(path, row, None, kind),
        other => other,
    }
}

impl<'m, W: Write> Runner<'m, W> {
    fn new(
        model: &'m ModelFile,
        model_path: &'m Path,
        settings: StreamSettings,
        output: W,
    ) -> Self {
        Runner {
            model,
            model_path,
            settings,
            output,
            summary: StreamSummary::default(),
            beliefs: vec![0.0; model.n_x()],
        }
    }

    fn session<'s>(&self, buffers: &ModelBuffers, storage: &'s mut [f64]) -> Result<Session<'s>> {
        let s = &self.settings;
        buffers.session(s.method, s.trigger_at, true, storage, self.model_path)
    }

    fn write(&mut self, line: std::fmt::Arguments<'_>) -> Result<()> {
        let io = |e: std::io::Error| Error::io("<output>", e);
        self.output.write_fmt(line).map_err(io)?;
        self.output.write_all(b"\n").map_err(io)?;
        self.output.flush().map_err(io)
    }

    fn row(&mut self, session: &mut Session<'_>, row: &Row<'_>) -> Result<()> {
        let (time, model_path) = (row.time, self.model_path);
        let refused =
            |e, s: &Session<'_>| row_error(e, time, s.last_time(), "".as_ref(), model_path);
        if !row.used {
            session.unused(time).map_err(|e| refused(e, session))?;
            self.summary.rows += 1;
            if self.settings.output == Output::JsonLines {
                self.write(format_args!("{}", json!({"time": time, "used": false})))?;
            }
            return Ok(());
        }
        let step = session
            .step(time, row.x, row.u)
            .map_err(|e| refused(e, session))?;
        let d = &step.diagnosis;
        self.summary.rows += 1;
        self.summary.used += 1;
        self.summary.segments = session.segments().count;
        self.summary.skipped += usize::from(d.skipped);
        self.summary.alarms += usize::from(d.detected);
        if d.events.detected {
            self.summary.detections += 1;
        }
        if let Some(sensor) = d.events.cleared {
            let clear = Clear {
                time,
                sensor: self.model.sensors[sensor].name.clone(),
            };
            if self.settings.output == Output::Summary {
                self.write(format_args!(
                    "t = {time:.2} s: fault on {} cleared",
                    clear.sensor
                ))?;
            }
            self.summary.clears.push(clear);
        }
        if d.events.detected && self.settings.output == Output::Summary {
            self.write(format_args!("t = {time:.2} s: fault detected"))?;
        }
        if let Some(declared) = d.events.declared {
            let declaration = Declaration {
                time,
                sensor: self.model.sensors[declared.sensor].name.clone(),
                amplitude: declared.amplitude,
                detected_at: step.detected_at.unwrap_or(time),
            };
            if self.settings.output == Output::Summary {
                let text = describe(&declaration, self.model, declared.sensor);
                self.write(format_args!("{text}"))?;
            }
            self.summary.declarations.push(declaration);
        }
        if self.settings.output == Output::JsonLines {
            session
                .monitor()
                .beliefs(&mut self.beliefs)
                .map_err(core_error_in(self.model_path))?;
            let line = self.json_line(time, d);
            self.write(format_args!("{line}"))?;
        }
        Ok(())
    }

    fn json_line(&self, time: f64, d: &Diagnosis) -> serde_json::Value {
        let sensors = &self.model.sensors;
        let isolations: serde_json::Map<String, serde_json::Value> = Method::ALL
            .iter()
            .map(|&method| {
                let value = match d.isolation(method) {
                    Some(i) => json!({
                        "sensor": sensors[i.sensor].name,
                        "amplitude": i.amplitude,
                    }),
                    None => serde_json::Value::Null,
                };
                (method.as_str().to_string(), value)
            })
            .collect();
        let declared = |x: &aerofdi_core::Declared| json!({"sensor": sensors[x.sensor].name, "amplitude": x.amplitude});
        let mut events = Vec::new();
        if d.events.detected {
            events.push(json!({"kind": "detected"}));
        }
        if let Some(x) = d.events.declared {
            events.push(json!({"kind": "declared", "sensor": sensors[x.sensor].name, "amplitude": x.amplitude}));
        }
        if let Some(s) = d.events.cleared {
            events.push(json!({"kind": "cleared", "sensor": sensors[s].name}));
        }
        json!({
            "time": time,
            "used": true,
            "skipped": d.skipped,
            "statistic": finite_or_null(d.statistic),
            "detected": d.detected,
            "active": d.active,
            "beliefs": if d.active { json!(self.beliefs) } else { serde_json::Value::Null },
            "declared": d.declared.as_ref().map(declared),
            "declarations": d.declarations.as_slice().iter().map(declared).collect::<Vec<_>>(),
            "events": events,
            "isolations": isolations,
        })
    }

    fn finish(mut self, session: &Session<'_>, name: &Path) -> Result<StreamSummary> {
        if let Some(t) = session.trigger_pending() {
            return Err(Error::data(
                name,
                DataErrorKind::TriggerAfterEnd {
                    trigger: t,
                    last: session.last_time(),
                    said_last: true,
                },
            ));
        }
        if self.settings.output == Output::Summary {
            let s = &self.summary;
            let (declarations, clears) = (s.declarations.len(), s.clears.len());
            if declarations == 0 {
                self.write(format_args!("no fault declared"))?;
            }
            let s = &self.summary;
            let text = format!(
                "{} rows, {} used by the sample rule in {} segment(s), {} skipped (missing \
                 values), detector alarm on {}, {} detection(s), {declarations} declaration(s), \
                 {clears} clear(s), method {}",
                s.rows,
                s.used,
                s.segments,
                s.skipped,
                s.alarms,
                s.detections,
                self.settings.method.as_str()
            );
            self.write(format_args!("{text}"))?;
        }
        Ok(self.summary)
    }
}

fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// The declaration line of `--summary`.
pub fn describe(d: &Declaration, model: &ModelFile, sensor: usize) -> String {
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
