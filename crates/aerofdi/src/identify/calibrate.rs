//! Fault-free calibration measured on the training flights with the core's own per-sample code:
//! the mean distances that scale the Bayesian bank's inputs for the distance methods (§5.2.1)
//! and the detector threshold on ‖ρ‖² for the configured false-alarm rate.
//!
//! The detector alarms when M of the last N statistics exceed the threshold, i.e. when the M-th
//! largest of the window does. The threshold is therefore the upper quantile, at the false-alarm
//! rate, of that M-th largest value over the training samples: exactly the configured share of
//! fault-free training samples raise the alarm, whatever the tails of ‖ρ‖² look like.

use aerofdi_core::{Frame, Method};

use crate::data::Flight;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::online::ModelBuffers;

/// Fills `model.calibration` and `model.detection.threshold` from the training flights.
pub fn calibrate(model: &mut Model, train: &[Flight]) -> Result<()> {
    let (n, m) = (model.n_x(), model.n_u());
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage)?;
    let mut frame_buf = vec![0.0; Frame::len(n, m)];
    let mut frame = Frame::new(n, m, &mut frame_buf).map_err(crate::online::core_error)?;
    let mut errors = vec![0.0; n];
    let mut sum_pr = vec![0.0; n];
    let mut sum_tr = vec![0.0; n];
    let mut count = 0usize;
    let (persistence, window) = (model.detection.persistence_m, model.detection.persistence_n);
    let mut persistent = Vec::new();
    for f in train {
        let mut recent: Vec<f64> = Vec::with_capacity(window);
        let mut sorted: Vec<f64> = Vec::with_capacity(window);
        for k in f.used_indices() {
            core.load(&mut frame, f.x_row(k), f.u_row(k))
                .map_err(crate::online::core_error)?;
            if recent.len() == window {
                recent.remove(0);
            }
            recent.push(frame.statistic());
            persistent.push(mth_largest(&recent, persistence, &mut sorted));
            let pr = core.isolate(Method::MahaPr, &frame, &mut errors);
            if !matches!(pr, Ok(Some(_))) {
                continue;
            }
            sum_pr.iter_mut().zip(&errors).for_each(|(s, e)| *s += e);
            let tr = core.isolate(Method::MahaTr, &frame, &mut errors);
            if !matches!(tr, Ok(Some(_))) {
                sum_pr.iter_mut().zip(&errors).for_each(|(s, e)| *s -= e);
                continue;
            }
            sum_tr.iter_mut().zip(&errors).for_each(|(s, e)| *s += e);
            count += 1;
        }
    }
    if count == 0 {
        return Err(Error::Identify(
            "no training sample has a usable residual to calibrate the distance methods".into(),
        ));
    }
    let mean = |sums: Vec<f64>| sums.into_iter().map(|s| s / count as f64).collect();
    model.calibration.mean_distance_maha_pr = mean(sum_pr);
    model.calibration.mean_distance_maha_tr = mean(sum_tr);
    model.detection.threshold = upper_quantile(persistent, model.detection.false_alarm_rate);
    Ok(())
}

/// The `m`-th largest of `window` (−∞ while it holds fewer than `m` values: no alarm yet).
fn mth_largest(window: &[f64], m: usize, sorted: &mut Vec<f64>) -> f64 {
    if window.len() < m {
        return f64::NEG_INFINITY;
    }
    sorted.clear();
    sorted.extend_from_slice(window);
    sorted.sort_by(|a, b| b.total_cmp(a));
    sorted[m - 1]
}

/// The smallest value that at most a share `rate` of `values` exceed.
fn upper_quantile(mut values: Vec<f64>, rate: f64) -> f64 {
    values.retain(|v| !v.is_nan());
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let index = ((1.0 - rate) * values.len() as f64).ceil() as usize;
    values[index.clamp(1, values.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::{mth_largest, upper_quantile};
    use aerofdi_core::{Detector, DetectorConfig};

    #[test]
    fn the_threshold_is_exceeded_by_at_most_the_rate() {
        let values: Vec<f64> = (1..=1000).map(f64::from).collect();
        let t = upper_quantile(values.clone(), 0.01);
        assert_eq!(t, 990.0);
        assert_eq!(values.iter().filter(|&&v| v > t).count(), 10);
        assert_eq!(upper_quantile(vec![3.0], 0.5), 3.0);
    }

    /// The calibrated threshold makes the core's M-of-N detector alarm on exactly the share of
    /// samples the quantile leaves above it.
    #[test]
    fn the_persistent_threshold_matches_the_core_detector() {
        let stats: Vec<f64> = (0..2000u64)
            .map(|k| ((k * 7919 % 1000) as f64).powi(2) / 1000.0)
            .collect();
        let (m, n, rate) = (3, 5, 0.02);
        let mut sorted = Vec::new();
        let persistent: Vec<f64> = (0..stats.len())
            .map(|k| mth_largest(&stats[k.saturating_sub(n - 1)..=k], m, &mut sorted))
            .collect();
        let threshold = upper_quantile(persistent.clone(), rate);
        let config = DetectorConfig {
            threshold,
            persistence: m,
            window: n,
        };
        let mut detector = Detector::new(config).unwrap();
        let alarms = stats.iter().filter(|&&s| detector.update(s)).count();
        let expected = persistent.iter().filter(|&&s| s > threshold).count();
        assert_eq!(alarms, expected);
        assert!(alarms as f64 <= rate * stats.len() as f64);
        assert!(alarms > 0);
    }
}
