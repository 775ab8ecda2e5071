//! Fault-free calibration of the online monitor, measured with the core's own `Monitor` on the
//! calibration flights: the training flights *and* the validation flights, which the regression
//! has not seen and so show how an unseen flight looks (biased, wider residuals).
//!
//! 1. With the detector off, the bias-tracked residuals give the mean fault-free distances that
//!    scale the Bayesian bank's inputs for the distance methods (§5.2.1) and the series of the
//!    fast and slow directional averages `|m_i|`, `|M_i|` (of `‖ρ'‖²` for the norm statistic).
//! 2. The budget of `false_alarms_per_hour` × calibration hours alarm episodes is shared equally
//!    by the series (each direction, each average): each threshold is the smallest value that
//!    its series crosses upwards at most its share of times (rounded down, so usually 0: just
//!    above the largest fault-free value seen). A common factor over the directions would let the
//!    heaviest-tailed direction (a manoeuvre its model misses) set every threshold.
//! 3. Every threshold is multiplied by `threshold_margin`, so that a rougher flight than any
//!    calibration flight does not fire the detector constantly, and the final monitor of each
//!    method is run on every calibration flight; its alarms and declarations are recorded in
//!    the model.

use aerofdi_core::{Activation, Method, Monitor};
use rayon::prelude::*;

use crate::config::DetectionStatistic;
use crate::data::Flight;
use crate::error::{Error, Result};
use crate::model::{FalseAlarmRecord, Model};
use crate::online::{ModelBuffers, core_error, replay};

/// Fills `model.calibration` and `model.detection` from the fault-free flights.
pub fn calibrate(model: &mut Model, train: &[Flight], validate: &[Flight]) -> Result<()> {
    let flights: Vec<(&Flight, &str)> = train
        .iter()
        .map(|f| (f, "training"))
        .chain(validate.iter().map(|f| (f, "validation")))
        .collect();
    let n = model.n_x();
    let settings = &model.config.detection;
    let directional = settings.statistic == DetectionStatistic::Directional;
    let slow = settings.slow_average_s > 0.0;

    // 1. Detector off (thresholds that nothing reaches), placeholder distances.
    let ones = vec![1.0; n];
    model.calibration.mean_distance_maha_pr = ones.clone();
    model.calibration.mean_distance_maha_tr = ones;
    let never = vec![f64::INFINITY; n];
    let open = ModelBuffers::new(model).with_thresholds(f64::MAX, &never, &never);
    let fault_free = flights
        .par_iter()
        .map(|(f, _)| fault_free_statistics(&open, f, n))
        .collect::<Result<Vec<_>>>()?;
    let count: usize = fault_free.iter().map(|s| s.count).sum();
    if count == 0 {
        return Err(Error::Identify(
            "no calibration sample has a usable residual to calibrate the monitor".into(),
        ));
    }
    let mean = |pick: fn(&FaultFree) -> &Vec<f64>| -> Vec<f64> {
        (0..n)
            .map(|i| fault_free.iter().map(|s| pick(s)[i]).sum::<f64>() / count as f64)
            .collect()
    };
    model.calibration.mean_distance_maha_pr = mean(|s| &s.sum_maha_pr);
    model.calibration.mean_distance_maha_tr = mean(|s| &s.sum_maha_tr);

    // 2. Thresholds from each series' share of the alarm budget, then the margin.
    let hours: f64 = flights
        .iter()
        .map(|(f, _)| f.used_rows() as f64 * model.sample_time / 3600.0)
        .sum();
    let budget = settings.false_alarms_per_hour * hours;
    let series = if directional {
        n * (1 + usize::from(slow))
    } else {
        1
    };
    let share = (budget / series as f64).floor() as usize;
    let margin = settings.threshold_margin;
    let threshold_of = |pick: &dyn Fn(&FaultFree) -> &[f64]| -> f64 {
        let per_flight: Vec<&[f64]> = fault_free.iter().map(pick).collect();
        margin * smallest_threshold(&per_flight, share)
    };
    let fast: Vec<f64> = (0..n).map(|i| threshold_of(&|s| &s.fast[i])).collect();
    let slow_h: Vec<f64> = if slow {
        (0..n).map(|i| threshold_of(&|s| &s.slow[i])).collect()
    } else {
        vec![1.0; n]
    };
    let threshold = if directional {
        1.0
    } else {
        threshold_of(&|s| &s.norm)
    };
    model.detection.threshold = threshold;
    model.detection.direction_thresholds = fast;
    model.detection.slow_direction_thresholds = slow_h;

    // 3. What the final monitor does on each calibration flight.
    let buffers = ModelBuffers::new(model);
    buffers.check_with_core().map_err(|e| {
        Error::Identify(format!(
            "the calibrated monitor is not usable ({e}): a fault-free statistic is zero or \
             not finite on the calibration flights"
        ))
    })?;
    model.detection.calibration_flights = flights
        .par_iter()
        .map(|(f, role)| {
            let mut detections = 0;
            let mut declarations = Vec::with_capacity(Method::ALL.len());
            for method in Method::ALL {
                let (alarms, declared) = count_alarms(&buffers, f, method)?;
                if method == Method::RbeTr {
                    detections = alarms;
                }
                declarations.push(declared);
            }
            Ok(FalseAlarmRecord {
                path: f.path.clone(),
                role: (*role).to_string(),
                hours: f.used_rows() as f64 * model.sample_time / 3600.0,
                detections,
                declarations,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(())
}

/// The smallest threshold `h > 0` that the series (one per flight) cross upwards (`v > h`
/// after `v ≤ h`, or on a flight's first value) at most `allowed` times in total.
fn smallest_threshold(series: &[&[f64]], allowed: usize) -> f64 {
    let crossings = |h: f64| -> usize {
        series
            .iter()
            .map(|s| {
                let mut above = false;
                s.iter()
                    .filter(|&&v| {
                        let up = v > h && !above;
                        above = v > h;
                        up
                    })
                    .count()
            })
            .sum()
    };
    let max = series
        .iter()
        .flat_map(|s| s.iter())
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    // Nothing is above the largest value: the answer is at most that.
    let (mut lo, mut hi) = (0.0, max);
    if allowed > 0 {
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if crossings(mid) <= allowed {
                hi = mid;
            } else {
                lo = mid;
            }
        }
    }
    hi.max(f64::MIN_POSITIVE)
}

/// Sums and series of one flight with the detector off.
struct FaultFree {
    count: usize,
    sum_maha_pr: Vec<f64>,
    sum_maha_tr: Vec<f64>,
    /// `|m_i|` per sensor, over the usable samples.
    fast: Vec<Vec<f64>>,
    /// `|M_i|` per sensor.
    slow: Vec<Vec<f64>>,
    /// `‖ρ'‖²` over the usable samples.
    norm: Vec<f64>,
}

fn fault_free_statistics(buffers: &ModelBuffers, flight: &Flight, n: usize) -> Result<FaultFree> {
    let mut storage = buffers.monitor_storage();
    let mut monitor = buffers.monitor(Method::RbeTr, Activation::External, &mut storage)?;
    let mut out = FaultFree {
        count: 0,
        sum_maha_pr: vec![0.0; n],
        sum_maha_tr: vec![0.0; n],
        fast: vec![Vec::with_capacity(flight.used_rows()); n],
        slow: vec![Vec::with_capacity(flight.used_rows()); n],
        norm: Vec::with_capacity(flight.used_rows()),
    };
    let mut errors = vec![0.0; n];
    let mut failure = None;
    replay(&mut monitor, flight, |_, d, monitor| {
        if d.skipped {
            return;
        }
        let (core, frame) = (monitor.model(), monitor.frame());
        for (i, (m, slow)) in monitor
            .averages()
            .iter()
            .zip(monitor.slow_averages())
            .enumerate()
        {
            out.fast[i].push(m.abs());
            out.slow[i].push(slow.abs());
        }
        out.norm.push(frame.statistic());
        let pr = core.isolate(Method::MahaPr, frame, &mut errors);
        let pr_errors = errors.clone();
        let tr = core.isolate(Method::MahaTr, frame, &mut errors);
        match (pr, tr) {
            (Ok(Some(_)), Ok(Some(_))) => {
                out.count += 1;
                out.sum_maha_pr
                    .iter_mut()
                    .zip(&pr_errors)
                    .for_each(|(s, e)| *s += e);
                out.sum_maha_tr
                    .iter_mut()
                    .zip(&errors)
                    .for_each(|(s, e)| *s += e);
            }
            (Err(e), _) | (_, Err(e)) => failure = Some(e),
            _ => {}
        }
    })?;
    if let Some(e) = failure {
        return Err(core_error(e));
    }
    Ok(out)
}

/// Alarm episodes (rising edges of the detector's alarm) and declarations of one monitor run.
fn count_alarms(buffers: &ModelBuffers, flight: &Flight, method: Method) -> Result<(usize, usize)> {
    let mut storage = buffers.monitor_storage();
    let mut monitor: Monitor<'_> = buffers.monitor(method, Activation::Detector, &mut storage)?;
    let (mut alarms, mut declarations, mut alarmed) = (0, 0, false);
    replay(&mut monitor, flight, |_, d, _| {
        alarms += usize::from(d.detected && !alarmed);
        alarmed = d.detected;
        declarations += usize::from(d.events.declared.is_some());
    })?;
    Ok((alarms, declarations))
}

#[cfg(test)]
mod tests {
    use super::smallest_threshold;

    #[test]
    fn the_threshold_is_crossed_at_most_the_allowed_times() {
        let a = [0.0, 3.0, 0.0, 2.0, 0.0, 1.0, 0.0];
        let b = [5.0, 0.0];
        let series: [&[f64]; 2] = [&a, &b];
        // Nothing allowed: the largest value, which nothing exceeds.
        assert_eq!(smallest_threshold(&series, 0), 5.0);
        // One crossing (b's 5) is allowed above 3, two above 2, ...
        let h1 = smallest_threshold(&series, 1);
        assert!((h1 - 3.0).abs() < 1e-9, "{h1}");
        let h2 = smallest_threshold(&series, 2);
        assert!((h2 - 2.0).abs() < 1e-9, "{h2}");
        assert!(smallest_threshold(&[&[0.0, 0.0]], 0) > 0.0);
    }
}
