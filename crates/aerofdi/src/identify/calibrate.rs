//! Fault-free calibration measured on the training flights with the core's own per-sample code:
//! the mean distances that scale the Bayesian bank's inputs for the distance methods (§5.2.1)
//! and the detector threshold on ‖ρ‖² for the configured false-alarm rate.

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
    let mut statistics = Vec::new();
    for f in train {
        for k in f.used_indices() {
            core.load(&mut frame, f.x_row(k), f.u_row(k))
                .map_err(crate::online::core_error)?;
            statistics.push(frame.statistic());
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
    model.detection.threshold = upper_quantile(statistics, model.detection.false_alarm_rate);
    Ok(())
}

/// The smallest value that at most a share `rate` of `values` exceed.
fn upper_quantile(mut values: Vec<f64>, rate: f64) -> f64 {
    values.retain(|v| v.is_finite());
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let index = ((1.0 - rate) * values.len() as f64).ceil() as usize;
    values[index.clamp(1, values.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::upper_quantile;

    #[test]
    fn the_threshold_is_exceeded_by_at_most_the_rate() {
        let values: Vec<f64> = (1..=1000).map(f64::from).collect();
        let t = upper_quantile(values.clone(), 0.01);
        assert_eq!(t, 990.0);
        assert_eq!(values.iter().filter(|&&v| v > t).count(), 10);
        assert_eq!(upper_quantile(vec![3.0], 0.5), 3.0);
    }
}
