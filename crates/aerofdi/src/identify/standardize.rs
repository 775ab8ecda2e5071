//! Z-scoring with pooled training statistics (eq 44) and the Gram matrices of z-scored signals
//! from which every least-squares fit of identification is computed, as per-flight summaries
//! ([`Extent`], [`Moments`], [`Gram`]) and their in-order reductions (see [`super::stages`]).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::data::Flight;
use crate::error::{Error, IdentifyErrorKind, Result};

/// Per-signal mean and sample standard deviation (n − 1) of the used training rows, sensors
/// first, then inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardization {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

impl Standardization {
    /// Pooled statistics over the used rows of all `flights`; `names` name sensors then inputs:
    /// the reduction of their [`Extent`]s, then of their [`Moments`].
    ///
    /// Fails on a constant signal (σ = 0), which cannot be z-scored, naming it. (The fit runs
    /// these reductions step by step, in `stages`; this is their one-process form for the
    /// tests.)
    #[cfg(test)]
    pub fn pooled(flights: &[Flight], names: &[String]) -> Result<Standardization> {
        let p = names.len();
        let mut extent = Extent::empty(p);
        for f in flights {
            extent.merge(&Extent::of(f));
        }
        let scale = extent.scale();
        let mut moments = Moments::empty(p);
        for f in flights {
            moments.merge(&Moments::of(f, &scale));
        }
        moments.standardization(&scale, names)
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

/// Stage 1 of the z-score (eq 44): the largest magnitude of each signal over a flight's used
/// rows. Each signal is later divided by a power of two near its largest magnitude, so that no
/// intermediate of the moments overflows for finite inputs (values up to `f64::MAX`); a power
/// of two scales exactly, so ordinary data give the same bits as without it. The reduction is
/// the maximum, which does not depend on the order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extent {
    pub largest: Vec<f64>,
}

impl Extent {
    /// The extent of no row: zeros, the identity of [`Extent::merge`].
    pub fn empty(signals: usize) -> Extent {
        Extent {
            largest: vec![0.0; signals],
        }
    }

    /// The largest |value| of each signal over the used rows of `flight`.
    pub fn of(flight: &Flight) -> Extent {
        let mut extent = Extent::empty(flight.n_x + flight.n_u);
        for k in flight.used_indices() {
            for (j, v) in signals(flight, k).enumerate() {
                extent.largest[j] = extent.largest[j].max(v.abs());
            }
        }
        extent
    }

    /// The extent of both sets of rows.
    pub fn merge(&mut self, other: &Extent) {
        for (a, b) in self.largest.iter_mut().zip(&other.largest) {
            *a = a.max(*b);
        }
    }

    /// The power-of-two scale of each signal.
    pub fn scale(&self) -> Vec<f64> {
        self.largest
            .iter()
            .map(|&m| power_of_two_scale(m))
            .collect()
    }
}

/// Stage 2 of the z-score (eq 44): count, mean and sum of squared deviations (M2) of each
/// scaled signal over a set of used rows. Within a flight, Welford's update (stable for
/// signals with a large mean, such as altitudes in feet); between flights, the pairwise
/// combination of Chan, Golub and LeVeque, applied in flight order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    pub count: usize,
    pub mean: Vec<f64>,
    pub m2: Vec<f64>,
}

impl Moments {
    /// The moments of no row, the identity of [`Moments::merge`].
    pub fn empty(signals: usize) -> Moments {
        Moments {
            count: 0,
            mean: vec![0.0; signals],
            m2: vec![0.0; signals],
        }
    }

    /// The moments of the used rows of `flight`, each signal divided by its `scale`.
    pub fn of(flight: &Flight, scale: &[f64]) -> Moments {
        let mut out = Moments::empty(scale.len());
        for k in flight.used_indices() {
            out.count += 1;
            for (j, v) in signals(flight, k).enumerate() {
                let v = v / scale[j];
                let delta = v - out.mean[j];
                out.mean[j] += delta / out.count as f64;
                out.m2[j] += delta * (v - out.mean[j]);
            }
        }
        out
    }

    /// Adds the rows of `other` (after those of `self`). An empty side leaves the other's
    /// values untouched, so one flight's moments are exactly its Welford recurrence.
    pub fn merge(&mut self, other: &Moments) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = other.clone();
            return;
        }
        let (a, b) = (self.count as f64, other.count as f64);
        let total = a + b;
        for j in 0..self.mean.len() {
            let delta = other.mean[j] - self.mean[j];
            self.mean[j] += delta * (b / total);
            self.m2[j] += other.m2[j] + delta * delta * (a * b / total);
        }
        self.count += other.count;
    }

    /// Mean and sample standard deviation in the signals' units (`scale` undone); fails on
    /// fewer than 2 rows or a constant signal, naming it (`names`: sensors then inputs).
    pub fn standardization(&self, scale: &[f64], names: &[String]) -> Result<Standardization> {
        let count = self.count;
        if count < 2 {
            return Err(Error::identify(IdentifyErrorKind::TooFewSamples { count }));
        }
        let std: Vec<f64> = self
            .m2
            .iter()
            .zip(scale)
            .map(|(s, c)| (s / (count - 1) as f64).sqrt() * c)
            .collect();
        let mean: Vec<f64> = self.mean.iter().zip(scale).map(|(m, c)| m * c).collect();
        for (j, &s) in std.iter().enumerate() {
            if !(s > 0.0 && s.is_finite()) {
                return Err(Error::identify(IdentifyErrorKind::ConstantColumn {
                    column: names[j].clone(),
                    count,
                    std: s,
                }));
            }
        }
        Ok(Standardization { mean, std })
    }
}

/// Σ z zᵀ over the used rows of a set of flights, and the number of rows: the statistic every
/// least-squares fit of identification (§7) is computed from. Per flight, then summed in flight
/// order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gram {
    pub samples: usize,
    #[serde(with = "matrix_rows")]
    pub matrix: DMatrix<f64>,
}

impl Gram {
    /// The Gram matrix of no row, the identity of [`Gram::add`].
    pub fn empty(signals: usize) -> Gram {
        Gram {
            samples: 0,
            matrix: DMatrix::zeros(signals, signals),
        }
    }

    /// Gram matrix of the z-scored used rows of `flights`: the sum of their [`Gram::of_flight`]
    /// (in one process, for the tests).
    #[cfg(test)]
    pub fn of(flights: &[Flight], standard: &Standardization) -> Gram {
        let mut gram = Gram::empty(standard.mean.len());
        for f in flights {
            gram.add(&Gram::of_flight(f, standard));
        }
        gram
    }

    /// Gram matrix of the z-scored used rows of one flight.
    pub fn of_flight(flight: &Flight, standard: &Standardization) -> Gram {
        let p = standard.mean.len();
        let mut matrix = DMatrix::<f64>::zeros(p, p);
        let mut z = vec![0.0; p];
        let mut samples = 0;
        for k in flight.used_indices() {
            standard.z_row(flight, k, &mut z);
            samples += 1;
            for a in 0..p {
                for b in 0..=a {
                    matrix[(a, b)] += z[a] * z[b];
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

    /// Adds the rows of `other`.
    pub fn add(&mut self, other: &Gram) {
        self.samples += other.samples;
        self.matrix += &other.matrix;
    }
}

/// Serde of a square matrix as its rows (nalgebra is built without its serde feature).
pub(crate) mod matrix_rows {
    use nalgebra::DMatrix;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<Vec<f64>> = (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect();
        rows.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DMatrix<f64>, D::Error> {
        let rows = Vec::<Vec<f64>>::deserialize(d)?;
        let n = rows.len();
        if let Some(bad) = rows.iter().position(|r| r.len() != n) {
            return Err(serde::de::Error::custom(format!(
                "row {bad} of a {n}×{n} matrix has {} entries",
                rows[bad].len()
            )));
        }
        Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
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

    /// The pre-stage computation, one pass over all rows of all flights: Welford's update and
    /// one running Gram sum.
    fn direct(flights: &[Flight], staged: &Standardization) -> (Vec<f64>, Vec<f64>, DMatrix<f64>) {
        let p = flights[0].n_x + flights[0].n_u;
        let (mut count, mut mean, mut m2) = (0usize, vec![0.0; p], vec![0.0; p]);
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
        let std: Vec<f64> = m2.iter().map(|s| (s / (count - 1) as f64).sqrt()).collect();
        // The Gram sum with the staged z-score, so that only the order of the sums differs.
        let mut gram = DMatrix::<f64>::zeros(p, p);
        let mut z = vec![0.0; p];
        for f in flights {
            for k in f.used_indices() {
                staged.z_row(f, k, &mut z);
                gram += DMatrix::from_fn(p, p, |a, b| z[a] * z[b]);
            }
        }
        (mean, std, gram)
    }

    proptest::proptest! {
        #[test]
        fn staged_moments_and_gram_equal_one_pass_over_all_rows(
            sizes in proptest::collection::vec(0usize..60, 1..6),
            offset in -5e4f64..5e4,
            seed in 0u64..1000,
        ) {
            // Flights of the given sizes (some empty), with a large common mean: the case
            // where a naive sum of squares loses every digit.
            let mut s = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
            let mut next = || {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let flights: Vec<Flight> = sizes
                .iter()
                .map(|&rows| {
                    let a: Vec<f64> = (0..rows).map(|_| offset + next()).collect();
                    let b: Vec<f64> = a.iter().map(|v| 0.3 * (v - offset) + 0.1 * next()).collect();
                    flight(&a, &b)
                })
                .collect();
            let total: usize = sizes.iter().sum();
            proptest::prop_assume!(total >= 3);
            let names = vec!["a".to_string(), "b".to_string()];
            let staged = Standardization::pooled(&flights, &names).unwrap();
            let gram = Gram::of(&flights, &staged);
            let (mean, std, direct_gram) = direct(&flights, &staged);
            for j in 0..2 {
                let scale = mean[j].abs().max(std[j]);
                proptest::prop_assert!((staged.mean[j] - mean[j]).abs() <= 1e-12 * scale,
                    "mean {j}: {} vs {}", staged.mean[j], mean[j]);
                proptest::prop_assert!((staged.std[j] - std[j]).abs() <= 1e-9 * std[j],
                    "std {j}: {} vs {}", staged.std[j], std[j]);
            }
            proptest::prop_assert_eq!(gram.samples, total);
            let scale = direct_gram.amax();
            proptest::prop_assert!((&gram.matrix - &direct_gram).amax() <= 1e-12 * scale,
                "{} vs {}", gram.matrix, direct_gram);
        }
    }

    #[test]
    fn merging_moments_is_exact_for_one_side_and_counts_every_row() {
        let f = flight(&[1.0, 2.0, 4.0], &[0.5, 0.25, 0.0]);
        let one = Moments::of(&f, &[4.0, 1.0]);
        let mut merged = Moments::empty(2);
        merged.merge(&one);
        merged.merge(&Moments::empty(2));
        assert_eq!(merged, one);
        // Two halves of 1..=4: mean 2.5, M2 = 5 (sample variance 5 / 3), exact in binary.
        let a = Moments::of(&flight(&[1.0, 2.0], &[0.0, 1.0]), &[1.0, 1.0]);
        let b = Moments::of(&flight(&[3.0, 4.0], &[2.0, 3.0]), &[1.0, 1.0]);
        let mut ab = a.clone();
        ab.merge(&b);
        assert_eq!(ab.count, 4);
        assert_eq!(ab.mean, vec![2.5, 1.5]);
        assert_eq!(ab.m2, vec![5.0, 5.0]);
        let extent = Extent::of(&flight(&[-3.0, 2.0], &[0.0, 1e-320]));
        assert_eq!(extent.largest, vec![3.0, 1e-320]);
        assert_eq!(extent.scale(), vec![2.0, 1.0]);
    }
}
