//! Fault-free calibration measured on the training flights: the mean distances that scale the
//! Bayesian bank's inputs for the distance methods (§5.2.1) and the detector threshold on ‖ρ‖².

use nalgebra::{DMatrix, DVector};

use crate::data::Flight;
use crate::error::{Error, Result};
use crate::model::Model;

/// Fills `model.calibration` and `model.detection.threshold` from the training flights.
pub fn calibrate(model: &mut Model, train: &[Flight]) -> Result<()> {
    let n = model.n_x();
    let m = model.n_u();
    let mat =
        |rows: &[Vec<f64>], c: usize| DMatrix::from_row_slice(rows.len(), c, &Model::flat(rows));
    let w = DMatrix::<f64>::identity(n, n) - mat(&model.wx, n);
    let wu = mat(&model.wu, m);
    let w_t = mat(&model.transform, n);
    let s_inv = mat(&model.residual_covariance, n)
        .try_inverse()
        .ok_or_else(|| Error::Identify("S_r is not invertible".into()))?;
    let w_rho = &w_t * &w;
    let unit = |v: DVector<f64>| {
        let norm = v.norm();
        v / norm
    };
    let w_bar: Vec<DVector<f64>> = (0..n).map(|j| unit(w.column(j).into_owned())).collect();
    let w_rho_bar: Vec<DVector<f64>> = (0..n).map(|j| unit(w_rho.column(j).into_owned())).collect();

    let mut sum_pr = vec![0.0; n];
    let mut sum_tr = vec![0.0; n];
    let mut count = 0usize;
    let mut rho_sq = Vec::new();
    let mut z = DVector::<f64>::zeros(n + m);
    for f in train {
        for k in f.used_indices() {
            for (j, v) in f.x_row(k).iter().chain(f.u_row(k)).enumerate() {
                let s = if j < n {
                    &model.sensors[j]
                } else {
                    &model.inputs[j - n]
                };
                z[j] = (v - s.mean) / s.std;
            }
            let r = &w * z.rows(0, n) - &wu * z.rows(n, m);
            let rho = &w_t * &r;
            rho_sq.push(rho.norm_squared());
            let (r_norm, rho_norm) = (r.norm(), rho.norm());
            if r_norm == 0.0 || rho_norm == 0.0 {
                continue;
            }
            let (r_bar, rho_bar) = (&r / r_norm, &rho / rho_norm);
            count += 1;
            for j in 0..n {
                let maha = |g: DVector<f64>| g.dot(&(&s_inv * &g)).max(0.0).sqrt();
                let pr = maha(&r_bar - &w_bar[j]).min(maha(&r_bar + &w_bar[j]));
                let tr = (&rho_bar - &w_rho_bar[j])
                    .norm()
                    .min((&rho_bar + &w_rho_bar[j]).norm());
                sum_pr[j] += pr;
                sum_tr[j] += tr;
            }
        }
    }
    if count == 0 {
        return Err(Error::Identify(
            "every training residual is exactly zero".into(),
        ));
    }
    model.calibration.mean_distance_maha_pr = sum_pr.iter().map(|s| s / count as f64).collect();
    model.calibration.mean_distance_maha_tr = sum_tr.iter().map(|s| s / count as f64).collect();
    rho_sq.sort_by(f64::total_cmp);
    let q = 1.0 - model.detection.false_alarm_rate;
    let index = ((q * rho_sq.len() as f64).ceil() as usize).clamp(1, rho_sq.len()) - 1;
    model.detection.threshold = rho_sq[index];
    Ok(())
}
