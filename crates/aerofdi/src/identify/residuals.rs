//! Sums of the primary residuals r = W z_x − W_u z_u (eq 6) of z-scored rows, per flight and
//! added in flight order: the residual covariance S_r (eq 24) and the RMSE of each sensor model
//! (eq 47) come from them.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::models::SensorModels;
use super::standardize::{Standardization, matrix_rows};
use crate::data::Flight;

/// Count, Σ r and Σ r rᵀ over a set of used rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualSums {
    pub count: usize,
    pub sum: Vec<f64>,
    #[serde(with = "matrix_rows")]
    pub outer: DMatrix<f64>,
}

impl ResidualSums {
    /// The sums of no row, the identity of [`ResidualSums::add`].
    pub fn empty(sensors: usize) -> ResidualSums {
        ResidualSums {
            count: 0,
            sum: vec![0.0; sensors],
            outer: DMatrix::zeros(sensors, sensors),
        }
    }

    /// The sums over the used rows of `flight`, z-scored by `standard`, of the residuals of
    /// `models`.
    pub fn of(flight: &Flight, standard: &Standardization, models: &SensorModels) -> ResidualSums {
        let w = models.w();
        let wu = models.wu_matrix();
        let (n, m) = (w.nrows(), wu.ncols());
        let mut z = vec![0.0; n + m];
        let mut r = vec![0.0; n];
        let mut sums = ResidualSums::empty(n);
        for k in flight.used_indices() {
            standard.z_row(flight, k, &mut z);
            let (zx, zu) = z.split_at(n);
            for (i, ri) in r.iter_mut().enumerate() {
                let wx: f64 = w.row(i).iter().zip(zx).map(|(a, b)| a * b).sum();
                let wu: f64 = wu.row(i).iter().zip(zu).map(|(a, b)| a * b).sum();
                *ri = wx - wu;
            }
            sums.count += 1;
            for a in 0..n {
                sums.sum[a] += r[a];
                for b in 0..n {
                    sums.outer[(a, b)] += r[a] * r[b];
                }
            }
        }
        sums
    }

    /// Adds the rows of `other`.
    pub fn add(&mut self, other: &ResidualSums) {
        self.count += other.count;
        for (a, b) in self.sum.iter_mut().zip(&other.sum) {
            *a += b;
        }
        self.outer += &other.outer;
    }

    /// RMSE of sensor `i` (eq 47), normalised units.
    pub fn rmse(&self, i: usize) -> f64 {
        (self.outer[(i, i)] / self.count as f64).sqrt()
    }

    /// Sample covariance (n − 1) of the residuals: S_r of eq 24.
    pub fn covariance(&self) -> DMatrix<f64> {
        let c = self.count as f64;
        let n = self.sum.len();
        DMatrix::from_fn(n, n, |a, b| {
            (self.outer[(a, b)] - self.sum[a] * self.sum[b] / c) / (c - 1.0)
        })
    }
}
