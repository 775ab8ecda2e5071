//! Z-scoring with pooled training statistics (eq 44) and the Gram matrices of z-scored signals
//! from which every least-squares fit of identification is computed.

use nalgebra::DMatrix;

use crate::data::Flight;
use crate::error::{Error, Result};

/// Per-signal mean and sample standard deviation (n − 1) of the used training rows, sensors
/// first, then inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardization {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

impl Standardization {
    /// Pooled statistics over the used rows of all `flights`; `names` name sensors then inputs.
    ///
    /// Fails on a constant signal (σ = 0), which cannot be z-scored, naming it.
    pub fn pooled(flights: &[Flight], names: &[String]) -> Result<Standardization> {
        let p = names.len();
        let mut count = 0usize;
        let mut mean = vec![0.0; p];
        let mut m2 = vec![0.0; p];
        // Welford's update: stable for signals with a large mean, such as altitudes in feet.
        for f in flights {
            for k in f.used_indices() {
                count += 1;
                for (j, v) in signals(f, k).enumerate() {
                    let delta = v - mean[j];
                    mean[j] += delta / count as f64;
                    m2[j] += delta * (v - mean[j]);
                }
            }
        }
        if count < 2 {
            return Err(Error::Identify(format!(
                "{count} used training sample(s): at least 2 are needed for a standard deviation"
            )));
        }
        let std: Vec<f64> = m2.iter().map(|s| (s / (count - 1) as f64).sqrt()).collect();
        for (j, &s) in std.iter().enumerate() {
            if !(s > 0.0 && s.is_finite()) {
                return Err(Error::Identify(format!(
                    "column `{}` is constant over the {count} used training samples (σ = {s}): \
                     it carries no information; remove it from the configuration",
                    names[j]
                )));
            }
        }
        Ok(Standardization { mean, std })
    }

    /// The z-scored signals of row `k` of `flight` into `z` (sensors then inputs).
    pub fn z_row(&self, flight: &Flight, k: usize, z: &mut [f64]) {
        for (j, v) in signals(flight, k).enumerate() {
            z[j] = (v - self.mean[j]) / self.std[j];
        }
    }
}

/// Sensors then inputs of row `k`.
fn signals(f: &Flight, k: usize) -> impl Iterator<Item = f64> + '_ {
    f.x_row(k).iter().chain(f.u_row(k)).copied()
}

/// Σ z zᵀ over the used rows of a set of flights, and the number of rows.
#[derive(Debug, Clone)]
pub struct Gram {
    pub samples: usize,
    pub matrix: DMatrix<f64>,
}

impl Gram {
    /// Gram matrix of the z-scored used rows of `flights`.
    pub fn of(flights: &[Flight], standard: &Standardization) -> Gram {
        let p = standard.mean.len();
        let mut matrix = DMatrix::<f64>::zeros(p, p);
        let mut z = vec![0.0; p];
        let mut samples = 0;
        for f in flights {
            for k in f.used_indices() {
                standard.z_row(f, k, &mut z);
                samples += 1;
                for a in 0..p {
                    for b in 0..=a {
                        matrix[(a, b)] += z[a] * z[b];
                    }
                }
            }
        }
        for a in 0..p {
            for b in 0..a {
                matrix[(b, a)] = matrix[(a, b)];
            }
        }
        Gram { samples, matrix }
    }
}
