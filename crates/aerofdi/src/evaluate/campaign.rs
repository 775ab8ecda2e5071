//! Running the campaigns: [`evaluate`] injects the faults of its [`Settings`] into every
//! evaluation flight through the projection identity, runs the offline, online and end-to-end
//! campaigns and, when asked, measures the time per sample.
//!
//! The offline campaign scores the primary residuals of the faulty flight itself (eq 48–49):
//! the fault is on from the first sample, so there is no fault-free stretch to learn a bias from,
//! and no bias is compensated. Bias tracking is causal and belongs to the online campaign (the
//! bias tracked up to the onset, then frozen) and to the end-to-end campaign (the monitor's own).
//!
//! **One model.** The model is prepared once by the core (`PreparedModel`); the offline
//! projections, the online runs, the end-to-end monitors' fault directions and the timing all read
//! it. What is campaign-specific is kept here: the fault-free residuals of each flight, the bias
//! tracker's view of them, and the projector's cross-products of the directions.
//!
//! **Faults by the linear shortcut.** All three campaigns inject a step of `a` (normalised) on
//! sensor `i` as `r = r₀ + a·w_i` (and `ρ = ρ₀ + a·w_ρi`), with `w_i` the constant column `i` of
//! `W`: exact for the paper's linear model (eq 6), where the residual of `x + a·e_i` is that.
//! A model whose residual is nonlinear in the sensors (derived signals, issue L) must instead load
//! each faulty sample `x + a·e_i` through the core (`PreparedModel::load`, isolating along
//! `PreparedModel::derive_directions`), here and in `online.rs`, `endtoend.rs` and `projection.rs`.

use std::time::Instant;

use aerofdi_core::{BeliefBank, Frame, Method, PreparedModel};

use super::offline;
use super::online::{FlightResiduals, Runner};
use super::projection::Projector;
use super::{EvaluatedFlight, Evaluation, Settings, Timings, endtoend, faults};
use crate::bridge::{ModelBuffers, Segments, core_error};
use crate::data::Flight;
use crate::error::{Error, EvaluateErrorKind, Result};
use crate::model::ModelFile;

/// Runs the campaigns of `settings` with `model` on `flights` (read with
/// [`read_flights`](super::read_flights)).
/// `progress` is told the name of each stage as it starts.
pub fn evaluate(
    model: &ModelFile,
    flights: &[Flight],
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> Result<Evaluation> {
    let (n, m) = (model.n_x(), model.n_u());
    let mut faults = faults(model, settings)?;
    if flights.is_empty() {
        return Err(Error::evaluate(EvaluateErrorKind::NoFlight));
    }
    for f in flights {
        model.check_flight(f)?;
    }
    if !(settings.window_s.is_finite() && settings.window_s > 0.0) {
        return Err(Error::evaluate(EvaluateErrorKind::Window {
            seconds: settings.window_s,
        }));
    }
    if settings.online && settings.onsets == 0 {
        return Err(Error::evaluate(EvaluateErrorKind::NoOnsets));
    }
    let window = ((settings.window_s / model.sample_time).round() as usize).max(1);

    progress("fault-free residuals and projections");
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage)?;
    let projector = Projector::new(&core);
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
            // The offline campaign (eq 48–49) scores the flight's own residuals: no bias
            // compensation, nothing learnt from a fault-free copy of the flight.
            projections.push(&projector, &frame)?;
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
                r.raw
                    .chunks_exact(n)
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

    let runner = Runner::new(core, model);
    let mut summaries: Vec<EvaluatedFlight> = flights
        .iter()
        .map(|f| EvaluatedFlight {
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
            return Err(Error::evaluate(EvaluateErrorKind::NoOnsetWindow {
                window,
                seconds: settings.window_s,
            }));
        }
        online = Some(runner.campaign(&with_onsets, &fault_list, window)?);
        online_s = Some(started.elapsed().as_secs_f64());

        progress("end-to-end campaign");
        let started = Instant::now();
        let (points, alarms) = endtoend::campaign(
            &buffers,
            core.w(),
            core.std_x(),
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
            .ok_or_else(|| Error::evaluate(EvaluateErrorKind::NoTraceWindow { window }))?;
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
            per_sample_ns[method.index()] = time_per_sample(&core, model, flights, method)?;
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
        storage: (PreparedModel::storage_len(n, m), Frame::len(n, m) + 2 * n),
        timings,
    })
}

/// Best of three passes of load + isolate + bank update over the used samples, ns per sample.
fn time_per_sample(
    core: &PreparedModel<'_>,
    model: &ModelFile,
    flights: &[Flight],
    method: Method,
) -> Result<f64> {
    let (n, m) = (core.n(), core.m());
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
