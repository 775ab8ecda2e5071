//! The end-to-end campaign: what a user flying the monitor gets. The core's `Session`, with the
//! model's own detector, bias tracker, clearing and segments, runs over each evaluation flight;
//! at each onset a step fault of amplitude `A` is added on sensor `i`, and the onset is scored by the monitor's first declaration within the observation window:
//! *correct* (the faulty sensor), *wrong* (another sensor) or *missed* (none). Delays are from
//! the onset, its own sample included (0 s = on the onset sample): to the first detector alarm
//! (0 if one is already on) and to a correct declaration.
//!
//! The monitor's state just before an onset does not depend on the fault, so the clean flight is
//! run once per method and its state is copied at each onset ([`Session::copy_state_from`]) for
//! every (sensor, amplitude): the faulty runs start from exactly the state an uninterrupted run
//! would have, and stop at their first declaration. The same clean runs give the false alarms:
//! detections and declarations per flight hour of the fault-free flights.

use aerofdi_core::{Method, Session};
use rayon::prelude::*;

use super::online::FlightResiduals;
use crate::bridge::{MODEL_IN_MEMORY, ModelBuffers, core_error};
use crate::error::{Error, EvaluateErrorKind, Result};

/// One point of the end-to-end curves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EndToEndPoint {
    pub method: Method,
    pub sensor: usize,
    /// Fault amplitude `A`, in the sensor's unit.
    pub amplitude: f64,
    pub onsets: usize,
    /// First declaration within the window on the faulty sensor.
    pub correct: usize,
    /// First declaration within the window on another sensor.
    pub wrong: usize,
    /// No declaration within the window.
    pub missed: usize,
    /// Onsets with a detector alarm within the window.
    pub detected: usize,
    /// Sum of the detection delays of those, seconds.
    pub detection_delay_sum: f64,
    /// Sum of the delays of the correct declarations, seconds.
    pub delay_sum: f64,
}

fn percent(k: usize, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        100.0 * k as f64 / n as f64
    }
}

impl EndToEndPoint {
    /// Share of onsets whose first declaration is the faulty sensor, percent.
    pub fn correct_percent(&self) -> f64 {
        percent(self.correct, self.onsets)
    }

    /// Share of onsets whose first declaration is another sensor, percent.
    pub fn wrong_percent(&self) -> f64 {
        percent(self.wrong, self.onsets)
    }

    /// Share of onsets without a declaration in the window, percent.
    pub fn missed_percent(&self) -> f64 {
        percent(self.missed, self.onsets)
    }

    /// Mean delay from the onset to the first alarm, over the detected onsets, seconds.
    pub fn mean_detection_delay_s(&self) -> Option<f64> {
        (self.detected > 0).then(|| self.detection_delay_sum / self.detected as f64)
    }

    /// Mean delay from the onset to a correct declaration, seconds.
    pub fn mean_delay_s(&self) -> Option<f64> {
        (self.correct > 0).then(|| self.delay_sum / self.correct as f64)
    }
}

/// The monitor's false alarms on the fault-free evaluation flights, for one method.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FalseAlarms {
    pub method: Method,
    /// Used flight time, hours.
    pub flight_hours: f64,
    /// Detections (the bank started by an alarm).
    pub detections: usize,
    /// Declarations (every one is false: the flights are fault-free).
    pub declarations: usize,
}

impl FalseAlarms {
    /// False declarations per flight hour.
    pub fn declarations_per_hour(&self) -> f64 {
        if self.flight_hours > 0.0 {
            self.declarations as f64 / self.flight_hours
        } else {
            0.0
        }
    }
}

/// How one faulty run from an onset ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The first declared sensor and its delay, seconds.
    pub declared: Option<(usize, f64)>,
    /// Delay of the first alarm, seconds.
    pub detection: Option<f64>,
}

/// Per-flight, per-method result: the counts of every (sensor, amplitude) and the false alarms.
struct FlightRun {
    /// `(fault index, amplitude index)` → outcomes of this flight's onsets.
    outcomes: Vec<Vec<Outcome>>,
    detections: usize,
    declarations: usize,
}

/// Runs the end-to-end campaign: for every method, every `(sensor, amplitudes)` of `faults` and
/// every onset of every flight (positions in its used samples, each with `window` consecutive
/// used samples after it). Points in the order method, sensor, amplitude; false alarms per
/// method.
pub fn campaign(
    buffers: &ModelBuffers,
    w: &[f64],
    std_x: &[f64],
    flights: &[(&FlightResiduals, Vec<usize>)],
    faults: &[(usize, Vec<f64>)],
    window: usize,
    sample_time: f64,
) -> Result<(Vec<EndToEndPoint>, Vec<FalseAlarms>)> {
    let tasks: Vec<(Method, usize)> = Method::ALL
        .into_iter()
        .flat_map(|m| (0..flights.len()).map(move |f| (m, f)))
        .collect();
    let runs = tasks
        .par_iter()
        .map(|&(method, f)| {
            let (flight, onsets) = &flights[f];
            run_flight(buffers, w, std_x, flight, onsets, faults, window, method)
        })
        .collect::<Result<Vec<FlightRun>>>()?;
    let mut points = Vec::new();
    let mut false_alarms = Vec::new();
    let hours: f64 = flights
        .iter()
        .map(|(f, _)| f.len() as f64 * sample_time / 3600.0)
        .sum();
    for (m, method) in Method::ALL.into_iter().enumerate() {
        let per_flight = &runs[m * flights.len()..(m + 1) * flights.len()];
        false_alarms.push(FalseAlarms {
            method,
            flight_hours: hours,
            detections: per_flight.iter().map(|r| r.detections).sum(),
            declarations: per_flight.iter().map(|r| r.declarations).sum(),
        });
        let mut slot = 0;
        for (sensor, amplitudes) in faults {
            for &amplitude in amplitudes {
                let mut point = EndToEndPoint {
                    method,
                    sensor: *sensor,
                    amplitude,
                    onsets: 0,
                    correct: 0,
                    wrong: 0,
                    missed: 0,
                    detected: 0,
                    detection_delay_sum: 0.0,
                    delay_sum: 0.0,
                };
                for run in per_flight {
                    for outcome in &run.outcomes[slot] {
                        score(&mut point, outcome);
                    }
                }
                points.push(point);
                slot += 1;
            }
        }
    }
    Ok((points, false_alarms))
}

/// Adds one onset's outcome to its point.
pub fn score(point: &mut EndToEndPoint, outcome: &Outcome) {
    point.onsets += 1;
    match outcome.declared {
        Some((j, delay)) if j == point.sensor => {
            point.correct += 1;
            point.delay_sum += delay;
        }
        Some(_) => point.wrong += 1,
        None => point.missed += 1,
    }
    if let Some(d) = outcome.detection {
        point.detected += 1;
        point.detection_delay_sum += d;
    }
}

#[allow(clippy::too_many_arguments)]
fn run_flight(
    buffers: &ModelBuffers,
    w: &[f64],
    std_x: &[f64],
    flight: &FlightResiduals,
    onsets: &[usize],
    faults: &[(usize, Vec<f64>)],
    window: usize,
    method: Method,
) -> Result<FlightRun> {
    let n = std_x.len();
    // Only the chosen method's isolations: the same decisions, a cheaper step.
    let session = |storage| buffers.session(method, None, false, storage, MODEL_IN_MEMORY.as_ref());
    let mut clean_storage = buffers.monitor_storage();
    let mut clean = session(&mut clean_storage)?;
    let mut branch_storage = buffers.monitor_storage();
    let mut branch = session(&mut branch_storage)?;
    let slots: usize = faults.iter().map(|(_, a)| a.len()).sum();
    let mut out = FlightRun {
        outcomes: vec![Vec::with_capacity(onsets.len()); slots],
        detections: 0,
        declarations: 0,
    };
    let mut r = vec![0.0; n];
    let mut next_onset = onsets.iter().copied().peekable();
    for s in 0..flight.len() {
        while next_onset.peek() == Some(&s) {
            next_onset.next();
            let mut slot = 0;
            for (sensor, amplitudes) in faults {
                for &amplitude in amplitudes {
                    branch.copy_state_from(&clean).map_err(core_error)?;
                    let a = amplitude / std_x[*sensor];
                    let outcome = run_faulty(&mut branch, flight, s, window, &mut r, |k| {
                        w[k * n + sensor] * a
                    })?;
                    out.outcomes[slot].push(outcome);
                    slot += 1;
                }
            }
        }
        let step = clean
            .step_residual(flight.time[s], flight.raw_row(s))
            .map_err(core_error)?;
        let d = &step.diagnosis;
        out.detections += usize::from(d.events.detected);
        out.declarations += usize::from(d.events.declared.is_some());
    }
    Ok(out)
}

/// Runs `session` from used sample `onset` for up to `window` samples with the fault `add(k)`
/// added to component `k` of the raw residual, until its first declaration.
pub fn run_faulty(
    session: &mut Session<'_>,
    flight: &FlightResiduals,
    onset: usize,
    window: usize,
    r: &mut [f64],
    add: impl Fn(usize) -> f64,
) -> Result<Outcome> {
    if onset + window > flight.len() {
        return Err(Error::evaluate(EvaluateErrorKind::WindowOutOfFlight {
            window,
            onset,
            len: flight.len(),
            sensor: None,
        }));
    }
    let mut outcome = Outcome {
        declared: None,
        detection: None,
    };
    for s in onset..onset + window {
        for (k, (v, raw)) in r.iter_mut().zip(flight.raw_row(s)).enumerate() {
            *v = raw + add(k);
        }
        let step = session
            .step_residual(flight.time[s], r)
            .map_err(core_error)?;
        let d = &step.diagnosis;
        let t = flight.time[s] - flight.time[onset];
        if d.detected && outcome.detection.is_none() {
            outcome.detection = Some(t);
        }
        if let Some(x) = d.events.declared {
            outcome.declared = Some((x.sensor, t));
            break;
        }
    }
    Ok(outcome)
}
