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
        // Each signal is divided by a power of two near its largest magnitude, so that no
        // intermediate overflows for finite inputs (values up to f64::MAX); a power of two
        // scales exactly, so ordinary data give the same bits as without it.
        let mut largest = vec![0.0f64; p];
        for f in flights {
            for k in f.used_indices() {
                for (j, v) in signals(f, k).enumerate() {
                    largest[j] = largest[j].max(v.abs());
                }
            }
        }
        let scale: Vec<f64> = largest.iter().map(|&m| power_of_two_scale(m)).collect();
        let mut count = 0usize;
        let mut mean = vec![0.0; p];
        let mut m2 = vec![0.0; p];
        // Welford's update: stable for signals with a large mean, such as altitudes in feet.
        for f in flights {
            for k in f.used_indices() {
                count += 1;
                for (j, v) in signals(f, k).enumerate() {
                    let v = v / scale[j];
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
        let std: Vec<f64> = m2
            .iter()
            .zip(&scale)
            .map(|(s, c)| (s / (count - 1) as f64).sqrt() * c)
            .collect();
        let mean: Vec<f64> = mean.iter().zip(&scale).map(|(m, c)| m * c).collect();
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
            let (mean, std) = (self.mean[j], self.std[j]);
            let centred = v - mean;
            // Only values near ±f64::MAX overflow the difference: then divide first.
            z[j] = if centred.is_finite() {
                centred / std
            } else {
                v / std - mean / std
            };
        }
    }
}

/// The power of two whose binade holds `largest` (1 for 0, subnormal or non-finite values).
fn power_of_two_scale(largest: f64) -> f64 {
    let exponent = (largest.to_bits() >> 52) & 0x7ff;
    if largest.is_finite() && exponent > 0 {
        // The bits of 2^(exponent − 1023): a normal number, exactly a power of two.
        f64::from_bits(exponent << 52)
    } else {
        1.0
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A flight of two sensors with the given columns, every row used.
    fn flight(a: &[f64], b: &[f64]) -> Flight {
        let rows = a.len();
        Flight {
            path: PathBuf::from("f.csv"),
            time: (0..rows).map(|k| k as f64 * 0.1).collect(),
            x: a.iter().zip(b).flat_map(|(&a, &b)| [a, b]).collect(),
            u: Vec::new(),
            used: vec![true; rows],
            missing: vec![false; rows],
            n_x: 2,
            n_u: 0,
        }
    }

    #[test]
    fn a_finite_absurd_value_is_standardized_without_overflow() {
        // Cells of ±1e308: their squares overflow unless the signal is scaled first.
        let f = flight(
            &[1e308, -1e308, 0.0, 1e308, -1e308, 0.0],
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
        );
        let names = vec!["a".to_string(), "b".to_string()];
        let s = Standardization::pooled(std::slice::from_ref(&f), &names).unwrap();
        // Mean 0 (to rounding), sample std 1e308 · sqrt(4 / 5).
        assert!(s.mean[0].abs() < 1e293, "{}", s.mean[0]);
        let expected = 1e308 * (4.0f64 / 5.0).sqrt();
        assert!(
            ((s.std[0] - expected) / expected).abs() < 1e-12,
            "{}",
            s.std[0]
        );
        // An ordinary signal: the textbook values, mean 2.5 and std sqrt(3.5).
        assert_eq!(s.mean[1], 2.5);
        assert!((s.std[1] - 3.5f64.sqrt()).abs() < 1e-15);
        let mut z = [0.0; 2];
        for k in 0..f.rows() {
            s.z_row(&f, k, &mut z);
            assert!(z.iter().all(|v| v.is_finite()), "row {k}: {z:?}");
        }
        // f64::MAX and −f64::MAX: the centred difference overflows, z is still finite.
        let f = flight(&[f64::MAX, -f64::MAX, 0.0], &[0.0, 1.0, 2.0]);
        let s = Standardization::pooled(std::slice::from_ref(&f), &names).unwrap();
        assert!(s.std[0].is_finite() && s.std[0] > 0.0);
        for k in 0..f.rows() {
            s.z_row(&f, k, &mut z);
            assert!(z.iter().all(|v| v.is_finite()), "row {k}: {z:?}");
        }
    }

    #[test]
    fn power_of_two_scaling_keeps_the_bits_of_ordinary_data() {
        // Scaling by a power of two is exact: the same result as the unscaled recurrence.
        let a: Vec<f64> = (0..200)
            .map(|k| 1000.0 + (k as f64 * 0.37).sin() * 3.3)
            .collect();
        let b: Vec<f64> = (0..200).map(|k| (k as f64 * 0.11).cos() * 1e-3).collect();
        let f = flight(&a, &b);
        let names = vec!["a".to_string(), "b".to_string()];
        let s = Standardization::pooled(std::slice::from_ref(&f), &names).unwrap();
        for (j, col) in [&a, &b].iter().enumerate() {
            let (mut mean, mut m2) = (0.0, 0.0);
            for (n, &v) in col.iter().enumerate() {
                let delta = v - mean;
                mean += delta / (n + 1) as f64;
                m2 += delta * (v - mean);
            }
            assert_eq!(s.mean[j].to_bits(), mean.to_bits());
            assert_eq!(s.std[j].to_bits(), (m2 / 199.0f64).sqrt().to_bits());
        }
    }
}
