//! Campaigns spread over many processes or machines, flight by flight: every per-flight
//! [`Evaluation`] travels as JSON ([`to_json`], [`from_json`]) and [`merge`] adds their counts,
//! so that the campaigns of a fleet are those of one [`crate::evaluate::evaluate`] on all its
//! flights (counts exactly; sums of delays and errors up to their order of addition).

use std::path::PathBuf;

use crate::error::{Error, EvaluateErrorKind, Result};
use crate::evaluate::Evaluation;

/// An evaluation as JSON text (non-finite numbers are written as `null` and not read back:
/// a campaign's results are finite).
pub fn to_json(evaluation: &Evaluation) -> Result<String> {
    serde_json::to_string(evaluation).map_err(|e| {
        Error::evaluate(EvaluateErrorKind::NotSerialised {
            message: e.to_string(),
        })
    })
}

/// An evaluation from [`to_json`]'s text.
pub fn from_json(text: &str) -> Result<Evaluation> {
    serde_json::from_str(text).map_err(|e| {
        Error::evaluate(EvaluateErrorKind::NotOfThisVersion {
            message: e.to_string(),
        })
    })
}

/// The evaluation of all the flights of `parts` (each of the same model and settings, on its
/// own flights), in their order: per point the counts and sums of every part added, the flights
/// listed in order, the belief traces of the first part that has them (the pooled campaign
/// takes them from its first flight with a full window), the fault-free residual statistics
/// pooled by used samples. No timings: they are per process.
pub fn merge(parts: Vec<Evaluation>) -> Result<Evaluation> {
    let mut parts = parts.into_iter();
    let mut merged = parts
        .next()
        .ok_or_else(|| Error::evaluate(EvaluateErrorKind::NothingToMerge))?;
    merged.timings = None;
    merged.settings.measure_time = false;
    let mut used: f64 = merged.flights.iter().map(|f| f.used_rows as f64).sum();
    // Σ n·mean and Σ n·(std² + mean²) per fault, for the pooled mean and std.
    let mut moments: Vec<(f64, f64)> = merged
        .faults
        .iter()
        .map(|f| {
            let (mean, std) = f.evaluation_residual;
            (used * mean, used * (std * std + mean * mean))
        })
        .collect();
    for part in parts {
        check_alike(&merged, &part)?;
        let n: f64 = part.flights.iter().map(|f| f.used_rows as f64).sum();
        for (m, f) in moments.iter_mut().zip(&part.faults) {
            let (mean, std) = f.evaluation_residual;
            m.0 += n * mean;
            m.1 += n * (std * std + mean * mean);
        }
        used += n;
        for (a, b) in merged.offline.iter_mut().zip(&part.offline) {
            a.samples += b.samples;
            a.isolated += b.isolated;
            a.relative_error_sum += b.relative_error_sum;
        }
        if let (Some(a), Some(b)) = (&mut merged.online, &part.online) {
            for (a, b) in a.iter_mut().zip(b) {
                a.onsets += b.onsets;
                a.isolated += b.isolated;
                a.delay_sum += b.delay_sum;
                a.wrong += b.wrong;
            }
        }
        if let (Some(a), Some(b)) = (&mut merged.endtoend, &part.endtoend) {
            for (a, b) in a.iter_mut().zip(b) {
                a.onsets += b.onsets;
                a.correct += b.correct;
                a.wrong += b.wrong;
                a.missed += b.missed;
                a.detected += b.detected;
                a.detection_delay_sum += b.detection_delay_sum;
                a.delay_sum += b.delay_sum;
            }
        }
        if let (Some(a), Some(b)) = (&mut merged.false_alarms, &part.false_alarms) {
            for (a, b) in a.iter_mut().zip(b) {
                a.flight_hours += b.flight_hours;
                a.detections += b.detections;
                a.declarations += b.declarations;
            }
        }
        if merged.traces.is_empty() {
            merged.traces = part.traces;
        }
        merged.flights.extend(part.flights);
    }
    for (f, (sum, sum2)) in merged.faults.iter_mut().zip(moments) {
        let mean = sum / used.max(1.0);
        let var = (sum2 / used.max(1.0) - mean * mean).max(0.0);
        f.evaluation_residual = (mean, var.sqrt());
    }
    Ok(merged)
}

/// Parts merge when they ran the same campaign: settings, faults and their amplitudes, window.
fn check_alike(a: &Evaluation, b: &Evaluation) -> Result<()> {
    let mut settings = b.settings.clone();
    settings.measure_time = a.settings.measure_time;
    let faults = |e: &Evaluation| -> Vec<(usize, Vec<f64>)> {
        e.faults
            .iter()
            .map(|f| (f.sensor, f.amplitudes.clone()))
            .collect()
    };
    let same = settings == a.settings
        && faults(a) == faults(b)
        && a.window_samples == b.window_samples
        && a.sample_time == b.sample_time
        && a.offline.len() == b.offline.len()
        && a.online.as_ref().map(Vec::len) == b.online.as_ref().map(Vec::len)
        && a.endtoend.as_ref().map(Vec::len) == b.endtoend.as_ref().map(Vec::len);
    if same {
        Ok(())
    } else {
        Err(Error::evaluate(EvaluateErrorKind::OtherCampaign {
            flights: flight_paths(b),
            first: flight_paths(a),
        }))
    }
}

fn flight_paths(e: &Evaluation) -> Vec<PathBuf> {
    e.flights.iter().map(|f| f.path.clone()).collect()
}
