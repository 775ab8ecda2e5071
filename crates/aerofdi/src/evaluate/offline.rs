//! The offline campaign (§8): a step fault of amplitude `A` on sensor `i` present on every used
//! sample of every evaluation flight (`k_f = 1`), scored by the Fault Isolation Percentage
//! (eq 48) and the Relative Fault Reconstruction Error (eq 49) of each method.
//!
//! The work is split into tasks of one sensor and [`CHUNK`] consecutive samples, run in parallel
//! with rayon; each task scores every amplitude and method on its samples through
//! `Projector::score` (`projection.rs`). The partial sums are then added in task
//! order, so the result does not depend on the number of threads or their scheduling.

use aerofdi_core::Method;
use rayon::prelude::*;

use super::projection::{Projections, Projector, Scratch, Tally};
use crate::error::Result;

/// Samples per parallel task.
pub const CHUNK: usize = 2048;

/// One point of the FIP and RFRE curves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OfflinePoint {
    pub method: Method,
    /// Sensor index in model order.
    pub sensor: usize,
    /// Fault amplitude `A`, in the sensor's unit.
    pub amplitude: f64,
    /// Samples scored (`Σ_j N_I_j` of eq 48).
    pub samples: usize,
    /// Samples whose `i_F` is the faulty sensor (`Σ_j N_OK_j,i` of eq 48).
    pub isolated: usize,
    /// `Σ |Â − A| / |A|` over the correctly isolated samples, `Â` de-normalised (eq 45, 49);
    /// 0 for `A = 0`.
    pub relative_error_sum: f64,
}

impl OfflinePoint {
    /// FIP (eq 48), percent.
    pub fn fip_percent(&self) -> f64 {
        if self.samples == 0 {
            return 0.0;
        }
        100.0 * self.isolated as f64 / self.samples as f64
    }

    /// RFRE (eq 49), percent; `None` when no sample was isolated correctly or `A = 0`.
    pub fn rfre_percent(&self) -> Option<f64> {
        (self.isolated > 0 && self.amplitude != 0.0)
            .then(|| 100.0 * self.relative_error_sum / self.isolated as f64)
    }
}

/// `linspace(−A_M, A_M, count)` as numpy computes it: `−A_M + k·step` with the last point `A_M`.
/// `count ≥ 2` and `a_max > 0` are the caller's to check.
pub fn amplitudes(a_max: f64, count: usize) -> Vec<f64> {
    let step = 2.0 * a_max / (count.saturating_sub(1).max(1)) as f64;
    (0..count)
        .map(|k| {
            if k + 1 == count {
                a_max
            } else {
                -a_max + k as f64 * step
            }
        })
        .collect()
}

/// The offline campaign (eq 48–49) on given residuals: scores a step on every `(sensor,
/// amplitude)` of `faults` (sensor index and its amplitudes, in the sensor's unit) on every
/// sample of `proj`, for all four methods, through the linear shortcut `r = r₀ + a·w_i`
/// (`projection.rs`; linear models only). Points come out in the order sensor, amplitude, method
/// ([`Method::ALL`]).
///
/// This is what [`evaluate`](super::evaluate) runs on its flights; to run it on residuals of
/// one's own, prepare the model with the core, load each sample into a `Frame` and
/// [`Projections::push`] it, as `benches/campaign.rs` does.
pub fn campaign(
    projector: &Projector<'_>,
    proj: &Projections,
    faults: &[(usize, Vec<f64>)],
) -> Result<Vec<OfflinePoint>> {
    let samples = proj.len();
    let chunks = samples.div_ceil(CHUNK).max(1);
    let tasks: Vec<(usize, usize)> = (0..faults.len())
        .flat_map(|f| (0..chunks).map(move |c| (f, c)))
        .collect();
    let partials: Vec<Vec<Tally>> = tasks
        .par_iter()
        .map_init(Scratch::default, |scratch, &(f, c)| {
            let (sensor, amps) = &faults[f];
            let mut tally = vec![Tally::default(); amps.len() * Method::COUNT];
            let range = c * CHUNK..((c + 1) * CHUNK).min(samples);
            projector.score(proj, range, *sensor, amps, scratch, &mut tally)?;
            Ok(tally)
        })
        .collect::<Result<_>>()?;
    let mut points = Vec::with_capacity(faults.iter().map(|(_, a)| a.len() * Method::COUNT).sum());
    for (f, (sensor, amps)) in faults.iter().enumerate() {
        for (k, &amplitude) in amps.iter().enumerate() {
            for (m, method) in Method::ALL.into_iter().enumerate() {
                let mut point = OfflinePoint {
                    method,
                    sensor: *sensor,
                    amplitude,
                    samples,
                    isolated: 0,
                    relative_error_sum: 0.0,
                };
                // Chunk order: the same sums whatever the threads did.
                for part in &partials[f * chunks..(f + 1) * chunks] {
                    point.isolated += part[k * Method::COUNT + m].isolated;
                    point.relative_error_sum += part[k * Method::COUNT + m].error_sum;
                }
                points.push(point);
            }
        }
    }
    Ok(points)
}

/// The smallest `|A|` on each side from which the FIP stays at or above `level` for every larger
/// `|A|` of that sign (the criterion of Table 5): `(negative side, positive side)`, `None` when
/// the largest amplitude of that side is already below `level`. `curve` is `(A, FIP)` sorted by A.
pub fn min_amplitude(curve: &[(f64, f64)], level: f64) -> (Option<f64>, Option<f64>) {
    let side = |points: &mut dyn Iterator<Item = &(f64, f64)>| {
        let mut found = None;
        for &(a, fip) in points {
            if fip >= level {
                found = Some(a.abs());
            } else {
                break;
            }
        }
        found
    };
    // From the largest |A| inwards, while the FIP holds.
    let negative = side(&mut curve.iter().filter(|(a, _)| *a < 0.0));
    let positive = side(&mut curve.iter().rev().filter(|(a, _)| *a > 0.0));
    (negative, positive)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn amplitudes_are_numpy_linspace() {
        let a = amplitudes(2.0, 5);
        assert_eq!(a, vec![-2.0, -1.0, 0.0, 1.0, 2.0]);
        let a = amplitudes(2.0, 50);
        assert_eq!(a.len(), 50);
        assert_eq!((a[0], a[49]), (-2.0, 2.0));
        assert!(a.iter().all(|&x| x != 0.0));
        // Symmetric up to rounding.
        for k in 0..25 {
            assert!((a[k] + a[49 - k]).abs() < 1e-12);
        }
    }

    #[test]
    fn min_amplitude_needs_every_larger_amplitude_to_hold() {
        let curve = [
            (-3.0, 100.0),
            (-2.0, 85.0),
            (-1.0, 90.0),
            (1.0, 50.0),
            (2.0, 79.0),
            (3.0, 81.0),
        ];
        assert_eq!(min_amplitude(&curve, 80.0), (Some(1.0), Some(3.0)));
        let curve = [(-1.0, 10.0), (1.0, 10.0)];
        assert_eq!(min_amplitude(&curve, 80.0), (None, None));
    }
}
