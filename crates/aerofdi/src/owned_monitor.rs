//! A monitor that owns its model buffers and its storage, for callers that cannot keep the
//! borrow of [`aerofdi_core::Session`] alive beside it (a Python object, a task sent to another
//! thread). Row by row it feeds the core's session, as `aerofdi monitor` does
//! ([`crate::stream`]), with the model's `[data] segment_gap_s` and an optional trigger time
//! (ideal detection; the rules are the session's), and returns each row's events.

use std::path::{Path, PathBuf};

use aerofdi_core::{Method, Session, Step};

use crate::bridge::{ModelBuffers, row_error};
use crate::data::Flight;
use crate::error::{DataErrorKind, Error, EvaluateErrorKind, Result, Row};
use crate::model::ModelFile;

/// What happened on a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventKind {
    /// The detector started the bank.
    Detected,
    /// A sensor was declared faulty.
    Declared,
    /// A declaration ended.
    Cleared,
}

impl EventKind {
    /// `detected`, `declared` or `cleared`, as in the JSON lines of `aerofdi monitor`.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::Detected => "detected",
            EventKind::Declared => "declared",
            EventKind::Cleared => "cleared",
        }
    }
}

/// One event of the monitor.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MonitorEvent {
    /// Time of the row, seconds.
    pub time: f64,
    pub kind: EventKind,
    /// The declared or cleared sensor (model order); none for a detection.
    pub sensor: Option<usize>,
    /// The chosen method's amplitude estimate on the declaring row, in the sensor's unit.
    pub amplitude: Option<f64>,
    /// For a declaration: the time of the detection (or trigger) that started the bank.
    pub detected_at: Option<f64>,
}

/// The core's session and the storage it borrows, in one value.
#[ouroboros::self_referencing]
struct Core {
    storage: Vec<f64>,
    #[borrows(mut storage)]
    #[covariant]
    session: Session<'this>,
}

/// A monitor of a model that owns everything it uses.
pub struct OwnedMonitor {
    core: Core,
    method: Method,
    n: usize,
    m: usize,
    /// Names the model in errors.
    model_path: PathBuf,
}

impl OwnedMonitor {
    /// The monitor of `model` (read from `model_path`, for messages) with `method`; with
    /// `trigger_at`, the bank starts at the first used row at or after that time instead of at
    /// the detector's first alarm.
    pub fn new(
        model: &ModelFile,
        model_path: &Path,
        method: Method,
        trigger_at: Option<f64>,
    ) -> Result<OwnedMonitor> {
        if let Some(t) = trigger_at
            && !t.is_finite()
        {
            return Err(Error::evaluate(EvaluateErrorKind::TriggerNotFinite {
                time: t,
            }));
        }
        let buffers = ModelBuffers::new(model);
        let core = CoreTryBuilder {
            storage: buffers.monitor_storage(),
            session_builder: |storage: &mut Vec<f64>| {
                buffers.session(method, trigger_at, true, storage, model_path)
            },
        }
        .try_build()?;
        Ok(OwnedMonitor {
            core,
            method,
            n: model.n_x(),
            m: model.n_u(),
            model_path: model_path.to_path_buf(),
        })
    }

    /// The method whose beliefs decide.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Segments of used rows begun so far.
    pub fn segments(&self) -> usize {
        self.core.borrow_session().segments().count
    }

    /// One used row: sensor values `x` and inputs `u` in model order, converted to their units
    /// (NaN: missing, the row is skipped without changing the state). Returns its events in the
    /// order of `aerofdi monitor`'s JSON lines: detected, declared, cleared.
    pub fn step(&mut self, time: f64, x: &[f64], u: &[f64]) -> Result<Vec<MonitorEvent>> {
        self.row(time, true, x, u)
    }

    /// One row; a row the sample rule does not use (`used` false) only advances the time.
    pub fn row(
        &mut self,
        time: f64,
        used: bool,
        x: &[f64],
        u: &[f64],
    ) -> Result<Vec<MonitorEvent>> {
        if x.len() != self.n || u.len() != self.m {
            return Err(Error::data(
                &self.model_path,
                DataErrorKind::RowLength {
                    x: x.len(),
                    u: u.len(),
                    n: self.n,
                    m: self.m,
                },
            ));
        }
        let path = self.model_path.as_path();
        let step = self.core.with_session_mut(|session| {
            let refused = |e, s: &Session<'_>| row_error(e, time, s.last_time(), path, path);
            if used {
                session
                    .step(time, x, u)
                    .map(Some)
                    .map_err(|e| refused(e, session))
            } else {
                session
                    .unused(time)
                    .map(|()| None)
                    .map_err(|e| refused(e, session))
            }
        })?;
        Ok(step.map_or_else(Vec::new, |step| events(&step)))
    }

    /// Every row of `flight` (read with the model's configuration), its events in order.
    /// Errors name the flight and the row (from 1).
    pub fn run(&mut self, flight: &Flight) -> Result<Vec<MonitorEvent>> {
        let mut events = Vec::new();
        for k in 0..flight.rows() {
            let row = self
                .row(
                    flight.time[k],
                    flight.used[k],
                    flight.x_row(k),
                    flight.u_row(k),
                )
                .map_err(|e| match e {
                    Error::Data { kind, .. } => {
                        Error::data_at(&flight.path, Row::Number(k + 1), None, kind)
                    }
                    other => other,
                })?;
            events.extend(row);
        }
        let session = self.core.borrow_session();
        if let Some(t) = session.trigger_pending() {
            return Err(Error::data(
                &flight.path,
                DataErrorKind::TriggerAfterEnd {
                    trigger: t,
                    last: session.last_time(),
                    said_last: false,
                },
            ));
        }
        Ok(events)
    }
}

/// The events of one step, in the order of `aerofdi monitor`'s JSON lines.
fn events(step: &Step) -> Vec<MonitorEvent> {
    let (time, e) = (step.time, &step.diagnosis.events);
    let mut events = Vec::new();
    if e.detected {
        events.push(MonitorEvent {
            time,
            kind: EventKind::Detected,
            sensor: None,
            amplitude: None,
            detected_at: None,
        });
    }
    if let Some(declared) = e.declared {
        events.push(MonitorEvent {
            time,
            kind: EventKind::Declared,
            sensor: Some(declared.sensor),
            amplitude: declared.amplitude,
            detected_at: step.detected_at,
        });
    }
    if let Some(sensor) = e.cleared {
        events.push(MonitorEvent {
            time,
            kind: EventKind::Cleared,
            sensor: Some(sensor),
            amplitude: None,
            detected_at: None,
        });
    }
    events
}
