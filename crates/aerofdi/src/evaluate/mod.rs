//! Fault-injection campaigns on evaluation flights (§8–9): which sensor each method isolates, how
//! well it estimates the amplitude and how fast the Bayesian bank declares, as functions of the
//! fault amplitude.
//!
//! * [`offline`]: step faults on every used sample, FIP (eq 48) and RFRE (eq 49), through the
//!   projection fast path of [`fast`];
//! * [`online`]: the bank started at equally spaced onsets, isolation delay (eq 50), and the belief
//!   traces of Fig. 10–12;
//! * [`evaluate`] runs both on a model and its flights, [`Evaluation`] holds the results and
//!   writes the CSV files; `report::html` turns them into the report.
//!
//! Everything is deterministic: the same model, flights and [`Settings`] give the same results
//! bit for bit (parallel partial sums are added in a fixed order), except the measured times,
//! which are only taken when [`Settings::measure_time`] is set.

pub mod endtoend;
pub mod fast;
pub mod offline;
pub mod online;

use std::path::PathBuf;
use std::time::Instant;

use aerofdi_core::{BeliefBank, Frame, Method};

use self::endtoend::{EndToEndPoint, FalseAlarms};
use self::fast::Projector;
use self::offline::OfflinePoint;
use self::online::{FlightResiduals, OnlinePoint, Runner, Trace};
use crate::data::Flight;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::online::{ModelBuffers, Segments, core_error};

/// What to inject and how to observe it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Faulty sensors by name; empty: every sensor with a `max_fault`.
    pub sensors: Vec<String>,
    /// `A_M` overrides by sensor name, in the sensor's unit.
    pub max_fault: Vec<(String, f64)>,
    /// Amplitudes per sensor, `linspace(−A_M, A_M, amplitudes)` (§8: 50).
    pub amplitudes: usize,
    /// Onsets per evaluation flight (§9: 10).
    pub onsets: usize,
    /// Observation window after an onset, seconds (§9: 10 s).
    pub window_s: f64,
    /// Run the online campaigns: the paper's ideal detection, the end-to-end monitor and its
    /// false alarms (and the traces).
    pub online: bool,
    /// Method of the belief traces (Fig. 10–12: RBE-Pr).
    #[serde(with = "crate::fleet::method_serde")]
    pub trace_method: Method,
    /// Measure times (Table 1 and the campaign); the outputs are then no longer reproducible.
    pub measure_time: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            sensors: Vec::new(),
            max_fault: Vec::new(),
            amplitudes: 50,
            onsets: 10,
            window_s: 10.0,
            online: true,
            trace_method: Method::RbePr,
            measure_time: true,
        }
    }
}

/// One faulty sensor of the campaign.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fault {
    /// Index in model order.
    pub sensor: usize,
    pub name: String,
    pub unit: String,
    /// `A_M`, in the sensor's unit.
    pub max_fault: f64,
    /// The campaign's amplitudes, `linspace(−A_M, A_M, N)`.
    pub amplitudes: Vec<f64>,
    /// Fault-free residual standard deviation in the sensor's unit, `σ_i √S_r,ii` (training).
    pub residual_std: f64,
    /// Mean and standard deviation of the fault-free residual `σ_i r_i` (after the monitor's
    /// bias tracking) on the evaluation
    /// flights, in the sensor's unit: a mean far from 0 (a bias between flights) shifts the FIP
    /// curve, since a fault `A ≈ −mean` cancels it.
    pub evaluation_residual: (f64, f64),
}

impl Fault {
    /// The amplitudes of the belief traces: `±A_M`, `±A_M/2`, `±σ_i √S_r,ii` (Fig. 10–12).
    pub fn trace_amplitudes(&self) -> [f64; 6] {
        let (a, s) = (self.max_fault, self.residual_std);
        [a, a / 2.0, s, -s, -a / 2.0, -a]
    }
}

/// An evaluation flight.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlightSummary {
    pub path: PathBuf,
    pub rows: usize,
    pub used_rows: usize,
    /// Times of the online onsets, seconds.
    pub onset_times: Vec<f64>,
}

/// Measured times; only with [`Settings::measure_time`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// The per-sample projections of all flights, seconds.
    pub projections_s: f64,
    /// The offline campaign on them, seconds.
    pub offline_s: f64,
    /// The online campaign (ideal detection), seconds.
    pub online_s: Option<f64>,
    /// The end-to-end campaign and the false alarms, seconds.
    pub endtoend_s: Option<f64>,
    /// Per method (in [`Method::ALL`] order): load + isolate + bank update of one raw sample by
    /// the core, nanoseconds (the best of three passes over the evaluation samples).
    pub per_sample_ns: [f64; Method::COUNT],
}

/// The results of [`evaluate`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    pub settings: Settings,
    pub faults: Vec<Fault>,
    pub flights: Vec<FlightSummary>,
    /// Observation window in samples.
    pub window_samples: usize,
    /// Sample time, seconds.
    pub sample_time: f64,
    /// Offline points, ordered sensor, amplitude, method.
    pub offline: Vec<OfflinePoint>,
    /// Online points (ideal detection), ordered method, sensor, amplitude; `None` when skipped.
    pub online: Option<Vec<OnlinePoint>>,
    /// End-to-end points (the model's own detector), ordered method, sensor, amplitude.
    pub endtoend: Option<Vec<EndToEndPoint>>,
    /// The end-to-end monitor's false alarms on the fault-free evaluation flights, per method.
    pub false_alarms: Option<Vec<FalseAlarms>>,
    /// Belief traces (the first flight with a valid onset), ordered sensor, amplitude (as
    /// [`Fault::trace_amplitudes`]).
    pub traces: Vec<Trace>,
    /// Sizes of the core's state per method: `(model storage, per-sample state)` in `f64`s.
    pub storage: (usize, usize),
    pub timings: Option<Timings>,
}

/// Reads evaluation flights with the configuration the model was fitted with (sources,
/// conversions, resampling, sample rule and flight phases).
pub fn read_flights(model: &Model, paths: &[PathBuf]) -> Result<Vec<Flight>> {
    crate::data::read_flights(paths, &model.config)
}

/// The faulty sensors of `settings` with their `A_M` and amplitudes.
pub fn faults(model: &Model, settings: &Settings) -> Result<Vec<Fault>> {
    let err = |m: String| Error::Evaluate(m);
    if settings.amplitudes < 2 {
        return Err(err(format!(
            "at least 2 amplitudes are needed, got {}",
            settings.amplitudes
        )));
    }
    let names: Vec<&str> = model.sensors.iter().map(|s| s.name.as_str()).collect();
    let index = |name: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            err(format!(
                "`{name}` is not a sensor of the model; its sensors are: {}",
                names.join(", ")
            ))
        })
    };
    let mut max_fault: Vec<Option<f64>> = model.sensors.iter().map(|s| s.max_fault).collect();
    for (name, value) in &settings.max_fault {
        if !(value.is_finite() && *value > 0.0) {
            return Err(err(format!(
                "max fault of `{name}` must be a positive number, got {value}"
            )));
        }
        max_fault[index(name)?] = Some(*value);
    }
    let chosen: Vec<usize> = if settings.sensors.is_empty() {
        (0..names.len())
            .filter(|&i| max_fault[i].is_some())
            .collect()
    } else {
        let mut chosen = Vec::new();
        for name in &settings.sensors {
            let i = index(name)?;
            if chosen.contains(&i) {
                return Err(err(format!("sensor `{name}` is listed twice")));
            }
            chosen.push(i);
        }
        chosen
    };
    if chosen.is_empty() {
        return Err(err(
            "no sensor has a max_fault: give the sensors and their A_M (--max-fault name=value)"
                .into(),
        ));
    }
    chosen
        .into_iter()
        .map(|i| {
            let a_max = max_fault[i].ok_or_else(|| {
                err(format!(
                    "sensor `{}` has no max_fault: give one with --max-fault {}=value",
                    names[i], names[i]
                ))
            })?;
            let s = &model.sensors[i];
            Ok(Fault {
                sensor: i,
                name: s.name.clone(),
                unit: s.unit.clone(),
                max_fault: a_max,
                amplitudes: offline::amplitudes(a_max, settings.amplitudes),
                residual_std: s.std * model.residual_covariance[i][i].sqrt(),
                evaluation_residual: (f64::NAN, f64::NAN),
            })
        })
        .collect()
}

/// Runs the campaigns of `settings` with `model` on `flights` (read with [`read_flights`]).
/// `progress` is told the name of each stage as it starts.
pub fn evaluate(
    model: &Model,
    flights: &[Flight],
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> Result<Evaluation> {
    let (n, m) = (model.n_x(), model.n_u());
    let mut faults = faults(model, settings)?;
    if flights.is_empty() {
        return Err(Error::Evaluate("no evaluation flight given".into()));
    }
    for f in flights {
        if f.n_x != n || f.n_u != m {
            return Err(Error::Evaluate(format!(
                "{}: read with {} sensors and {} inputs, the model has {n} and {m}",
                f.path.display(),
                f.n_x,
                f.n_u
            )));
        }
    }
    if !(settings.window_s.is_finite() && settings.window_s > 0.0) {
        return Err(Error::Evaluate(format!(
            "the observation window must be a positive number of seconds, got {}",
            settings.window_s
        )));
    }
    if settings.online && settings.onsets == 0 {
        return Err(Error::Evaluate(
            "at least 1 onset per flight is needed".into(),
        ));
    }
    let window = ((settings.window_s / model.sample_time).round() as usize).max(1);

    progress("fault-free residuals and projections");
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage)?;
    let projector = Projector::new(model)?;
    let started = Instant::now();
    let total: usize = flights.iter().map(|f| f.used_rows()).sum();
    let mut projections = projector.projections(total);
    let mut frame_buf = vec![0.0; Frame::len(n, m)];
    let mut frame = Frame::new(n, m, &mut frame_buf).map_err(core_error)?;
    let mut residuals = Vec::with_capacity(flights.len());
    // The bias the monitor tracks on each fault-free flight: a monitor that never starts a bank,
    // so only its detector's alarms freeze the tracker.
    let mut tracker_storage = buffers.monitor_storage();
    let mut tracker = buffers.monitor(
        Method::RbeTr,
        aerofdi_core::Activation::External,
        &mut tracker_storage,
    )?;
    for f in flights {
        let mut res = FlightResiduals {
            time: Vec::with_capacity(f.used_rows()),
            row: Vec::with_capacity(f.used_rows()),
            starts: Vec::with_capacity(f.used_rows()),
            r0: Vec::with_capacity(f.used_rows() * n),
            raw: Vec::with_capacity(f.used_rows() * n),
        };
        tracker.reset();
        let mut segments = Segments::new(model.config.data.segment_gap_s);
        for k in f.used_indices() {
            let starts = segments.starts(f.time[k]);
            if starts {
                tracker.new_segment();
            }
            // A non-finite sample leaves an unusable frame: keep it as NaN, never isolated.
            let valid = core
                .load(&mut frame, f.x_row(k), f.u_row(k))
                .map_err(core_error)?;
            let start = res.r0.len();
            res.raw.extend_from_slice(frame.residual());
            res.r0.extend(
                frame
                    .residual()
                    .iter()
                    .zip(tracker.bias())
                    .map(|(r, b)| r - b),
            );
            if valid != aerofdi_core::Validity::Finite {
                res.r0[start..].fill(f64::NAN);
                res.raw[start..].fill(f64::NAN);
            }
            tracker
                .step_residual(&res.raw[start..])
                .map_err(core_error)?;
            projections.push(&projector, &res.r0[start..])?;
            res.time.push(f.time[k]);
            res.row.push(k);
            res.starts.push(starts);
        }
        residuals.push(res);
    }
    let projections_s = started.elapsed().as_secs_f64();
    for f in &mut faults {
        let sigma = model.sensors[f.sensor].std;
        let values = || {
            residuals.iter().flat_map(|r| {
                r.r0.chunks_exact(n)
                    .map(|row| sigma * row[f.sensor])
                    .filter(|v| v.is_finite())
            })
        };
        let count = values().count().max(1) as f64;
        let mean = values().sum::<f64>() / count;
        let var = values().map(|v| (v - mean) * (v - mean)).sum::<f64>() / count;
        f.evaluation_residual = (mean, var.sqrt());
    }

    progress("offline campaign");
    let started = Instant::now();
    let fault_list: Vec<(usize, Vec<f64>)> = faults
        .iter()
        .map(|f| (f.sensor, f.amplitudes.clone()))
        .collect();
    let offline = offline::campaign(&projector, &projections, &fault_list)?;
    let offline_s = started.elapsed().as_secs_f64();

    let w = model.w();
    let runner = Runner::new(core, model, &w);
    let mut summaries: Vec<FlightSummary> = flights
        .iter()
        .map(|f| FlightSummary {
            path: f.path.clone(),
            rows: f.rows(),
            used_rows: f.used_rows(),
            onset_times: Vec::new(),
        })
        .collect();
    let (mut online, mut online_s, mut traces) = (None, None, Vec::new());
    let (mut endtoend, mut false_alarms, mut endtoend_s) = (None, None, None);
    if settings.online {
        progress("online campaign");
        let started = Instant::now();
        let mut with_onsets = Vec::with_capacity(residuals.len());
        for (res, summary) in residuals.iter().zip(&mut summaries) {
            let onsets = res.onsets(window, settings.onsets);
            summary.onset_times = onsets.iter().map(|&s| res.time[s]).collect();
            with_onsets.push((res, onsets));
        }
        if with_onsets.iter().all(|(_, o)| o.is_empty()) {
            return Err(Error::Evaluate(format!(
                "no flight has {window} consecutive used samples ({} s) for an onset",
                settings.window_s
            )));
        }
        online = Some(runner.campaign(&with_onsets, &fault_list, window)?);
        online_s = Some(started.elapsed().as_secs_f64());

        progress("end-to-end campaign");
        let started = Instant::now();
        let std_x: Vec<f64> = model.sensors.iter().map(|s| s.std).collect();
        let (points, alarms) = endtoend::campaign(
            &buffers,
            &w,
            &std_x,
            &with_onsets,
            &fault_list,
            window,
            model.sample_time,
        )?;
        endtoend = Some(points);
        false_alarms = Some(alarms);
        endtoend_s = Some(started.elapsed().as_secs_f64());

        progress("belief traces");
        // The first flight with a full window: Fig. 10–12 use one flight's mid-point.
        let (first, onset) = residuals
            .iter()
            .find_map(|r| r.onset_at(window, 0.5).map(|s| (r, s)))
            .ok_or_else(|| {
                Error::Evaluate(format!(
                    "no flight has {window} consecutive used samples for the belief traces"
                ))
            })?;
        for f in &faults {
            for a in f.trace_amplitudes() {
                traces.push(runner.trace(
                    first,
                    settings.trace_method,
                    f.sensor,
                    a,
                    onset,
                    window,
                )?);
            }
        }
    }

    let timings = if settings.measure_time {
        progress("Table 1 timing");
        let mut per_sample_ns = [0.0; Method::COUNT];
        for method in Method::ALL {
            per_sample_ns[method.index()] = time_per_sample(&buffers, model, flights, method)?;
        }
        Some(Timings {
            projections_s,
            offline_s,
            online_s,
            endtoend_s,
            per_sample_ns,
        })
    } else {
        None
    };

    Ok(Evaluation {
        settings: settings.clone(),
        faults,
        flights: summaries,
        window_samples: window,
        sample_time: model.sample_time,
        offline,
        online,
        endtoend,
        false_alarms,
        traces,
        storage: (
            aerofdi_core::Model::storage_len(n, m),
            Frame::len(n, m) + 2 * n,
        ),
        timings,
    })
}

/// Best of three passes of load + isolate + bank update over the used samples, ns per sample.
fn time_per_sample(
    buffers: &ModelBuffers,
    model: &Model,
    flights: &[Flight],
    method: Method,
) -> Result<f64> {
    let (n, m) = (model.n_x(), model.n_u());
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage)?;
    let mut frame_buf = vec![0.0; Frame::len(n, m)];
    let mut frame = Frame::new(n, m, &mut frame_buf).map_err(core_error)?;
    let (mut errors, mut bank_buf) = (vec![0.0; n], vec![0.0; n]);
    let alpha = method.bank_alpha(model.bayes.alpha_distance);
    let mut bank =
        BeliefBank::new(&mut bank_buf, alpha, model.bayes.threshold).map_err(core_error)?;
    let scaling = method.scaling(
        &model.calibration.mean_distance_maha_pr,
        &model.calibration.mean_distance_maha_tr,
    );
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let mut count = 0usize;
        let started = Instant::now();
        for f in flights {
            for k in f.used_indices() {
                core.load(&mut frame, f.x_row(k), f.u_row(k))
                    .map_err(core_error)?;
                if core
                    .isolate(method, &frame, &mut errors)
                    .map_err(core_error)?
                    .is_some()
                {
                    bank.update(&errors, scaling).map_err(core_error)?;
                }
                count += 1;
            }
        }
        let ns = started.elapsed().as_secs_f64() * 1e9 / count.max(1) as f64;
        best = best.min(ns);
        std::hint::black_box(bank.declared());
    }
    Ok(best)
}

impl Evaluation {
    /// The name of sensor `i` in the campaign.
    pub fn sensor_name(&self, i: usize) -> &str {
        self.faults
            .iter()
            .find(|f| f.sensor == i)
            .map_or("?", |f| f.name.as_str())
    }

    /// The FIP curve of `method` on sensor `i`: `(A, FIP)` by increasing `A`.
    pub fn fip_curve(&self, method: Method, i: usize) -> Vec<(f64, f64)> {
        self.offline
            .iter()
            .filter(|p| p.method == method && p.sensor == i)
            .map(|p| (p.amplitude, p.fip_percent()))
            .collect()
    }

    /// The criterion of Table 5 per sensor and method: the smallest `|A|` from which the FIP stays
    /// at or above `level` percent, `(negative side, positive side)`.
    pub fn min_amplitudes(&self, level: f64) -> Vec<(usize, Method, Option<f64>, Option<f64>)> {
        let mut rows = Vec::new();
        for f in &self.faults {
            for method in Method::ALL {
                let (neg, pos) = offline::min_amplitude(&self.fip_curve(method, f.sensor), level);
                rows.push((f.sensor, method, neg, pos));
            }
        }
        rows
    }
}
