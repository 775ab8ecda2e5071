//! The Bayesian bank of §5: one binary discrete Bayes filter per sensor (eq 40–43).
//!
//! With the likelihoods of eq 41, `p(e|F) = exp(−αe)` and `p(e|N) = exp(−α/e)`, Bayes' rule
//! (eq 40) in log-odds `ℓ = ln(p(F)/p(N))` is the sum `ℓ ← ℓ − α(ẽ − 1/ẽ)`, so the belief rises
//! exactly when the scaled error `ẽ < 1` (docs/method.md). The bank keeps `ℓ`, clamped so that
//! every belief stays in `[ε, 1 − ε]` with `ε =` [`BELIEF_FLOOR`]: a filter pushed to either end
//! can recover. `ẽ = 0` moves a filter to the top bound, `ẽ = ∞` to the bottom one; a NaN or
//! negative `ẽ` leaves that filter unchanged.
//!
//! A sensor is *declared* faulty when its belief first reaches the threshold (§5.1, default
//! 0.7); the declaration is kept until [`BeliefBank::reset`]. If several filters reach it on the
//! same sample, the one with the highest belief wins (lowest index on ties).

use crate::Error;
use crate::error::check_len;

/// `ε`: beliefs are kept in `[ε, 1 − ε]`.
pub const BELIEF_FLOOR: f64 = 1e-6;

/// Default `α` of eq 41: `ln 2`, the paper's value for the reconstruction methods (§5.2.2), also
/// the default for the distance methods.
pub const DEFAULT_ALPHA: f64 = core::f64::consts::LN_2;

/// Default declaration threshold on a belief (§5.1).
pub const DEFAULT_BELIEF_THRESHOLD: f64 = 0.7;

/// How raw per-sensor errors are scaled into the `ẽ` the filters see.
#[derive(Debug, Clone, Copy)]
pub enum Scaling<'a> {
    /// The errors are already scaled.
    None,
    /// Distance methods (§5.2.1): `ẽ_i = e_i / ē_i` with `ē_i` the mean fault-free distance.
    ByMean(&'a [f64]),
    /// Reconstruction methods (§5.2.2): `ẽ_i = e_i / e_(2)` with `e_(2)` the second-smallest
    /// error of the sample. If `e_(2)` is not positive and finite the sample is ambiguous and the
    /// bank is left unchanged.
    BySecondSmallest,
}

/// The bank of `n` filters over caller-owned storage of `n` values (their log-odds).
#[derive(Debug)]
pub struct BeliefBank<'s> {
    log_odds: &'s mut [f64],
    alpha: f64,
    prior: f64,
    bound: f64,
    threshold_log_odds: f64,
    declared: Option<usize>,
}

fn logit(p: f64) -> f64 {
    libm::log(p / (1.0 - p))
}

impl<'s> BeliefBank<'s> {
    /// A bank over `storage` (one value per sensor, at least 2) with the likelihood parameter
    /// `alpha` (finite, > 0) and the declaration `threshold` (in `[ε, 1 − ε]`), initialised by
    /// eq 43.
    pub fn new(storage: &'s mut [f64], alpha: f64, threshold: f64) -> Result<Self, Error> {
        let n = storage.len();
        if n < 2 {
            return Err(Error::TooFewSensors { n });
        }
        if !(alpha > 0.0 && alpha.is_finite()) {
            return Err(Error::InvalidParameter { what: "alpha" });
        }
        if !((BELIEF_FLOOR..=1.0 - BELIEF_FLOOR).contains(&threshold)) {
            return Err(Error::InvalidParameter {
                what: "belief threshold",
            });
        }
        let bound = logit(1.0 - BELIEF_FLOOR);
        // Eq 43: p(F_i) = 1/n, so ℓ = ln((1/n) / (1 − 1/n)) = −ln(n − 1).
        let prior = (-libm::log((n - 1) as f64)).max(-bound);
        let mut bank = BeliefBank {
            log_odds: storage,
            alpha,
            prior,
            bound,
            threshold_log_odds: logit(threshold),
            declared: None,
        };
        bank.reset();
        Ok(bank)
    }

    /// Back to eq 43 (`p(F_i) = 1/n`) with no declaration.
    pub fn reset(&mut self) {
        self.log_odds.fill(self.prior);
        self.declared = None;
    }

    /// Makes this bank's state (log-odds and declaration) that of `other`, a bank of the same
    /// size and settings.
    pub fn copy_from(&mut self, other: &BeliefBank<'_>) -> Result<(), Error> {
        check_len("bank", other.log_odds, self.n())?;
        self.log_odds.copy_from_slice(other.log_odds);
        self.declared = other.declared;
        Ok(())
    }

    /// Number of filters.
    pub fn n(&self) -> usize {
        self.log_odds.len()
    }

    /// One step of eq 40–42 with the errors of one sample (n), scaled by `scaling`.
    /// Returns whether the bank was updated (`false` only for an ambiguous
    /// [`Scaling::BySecondSmallest`] sample). O(n), no exponentials.
    pub fn update(&mut self, errors: &[f64], scaling: Scaling<'_>) -> Result<bool, Error> {
        let n = self.n();
        check_len("errors", errors, n)?;
        let (alpha, bound) = (self.alpha, self.bound);
        // ℓ ← ℓ − α(ẽ − 1/ẽ) = ℓ + α(1/ẽ − ẽ), branch-free so that it vectorises. `|ẽ|` maps
        // −0 to +0; ẽ = 0 gives +∞ and ẽ = ∞ gives −∞, both clamped to the bounds; NaN or
        // negative ẽ keeps the old value.
        let filter = |l: &mut f64, e: f64, scale: f64| {
            let scaled = e / scale;
            let s = scaled.abs();
            let next = (*l + alpha * (1.0 / s - s)).max(-bound).min(bound);
            *l = if scaled >= 0.0 { next } else { *l };
        };
        let log_odds = self.log_odds.iter_mut().zip(errors);
        match scaling {
            Scaling::None => log_odds.for_each(|(l, &e)| filter(l, e, 1.0)),
            Scaling::ByMean(means) => {
                check_len("mean distances", means, n)?;
                log_odds
                    .zip(means)
                    .for_each(|((l, &e), &m)| filter(l, e, m));
            }
            Scaling::BySecondSmallest => {
                let e2 = second_smallest(errors);
                if !(e2 > 0.0 && e2.is_finite()) {
                    return Ok(false);
                }
                log_odds.for_each(|(l, &e)| filter(l, e, e2));
            }
        }
        if self.declared.is_none() {
            let mut best: Option<(usize, f64)> = None;
            for (i, &l) in self.log_odds.iter().enumerate() {
                if l >= self.threshold_log_odds && best.is_none_or(|(_, b)| l > b) {
                    best = Some((i, l));
                }
            }
            self.declared = best.map(|(i, _)| i);
        }
        Ok(true)
    }

    /// Belief `p(F_i)` of sensor `i`, in `[ε, 1 − ε]`; `None` if `i` is out of range.
    pub fn belief(&self, i: usize) -> Option<f64> {
        self.log_odds.get(i).map(|&l| self.to_belief(l))
    }

    /// All beliefs into `out` (n).
    pub fn beliefs(&self, out: &mut [f64]) -> Result<(), Error> {
        check_len("beliefs", out, self.n())?;
        for (o, &l) in out.iter_mut().zip(self.log_odds.iter()) {
            *o = self.to_belief(l);
        }
        Ok(())
    }

    /// The declared sensor, if a belief has reached the threshold since the last reset.
    pub fn declared(&self) -> Option<usize> {
        self.declared
    }

    fn to_belief(&self, l: f64) -> f64 {
        // Constant, ordered bounds: `clamp` cannot panic.
        (1.0 / (1.0 + libm::exp(-l))).clamp(BELIEF_FLOOR, 1.0 - BELIEF_FLOOR)
    }
}

/// The second-smallest of `values`, NaNs ignored (equal to the smallest if it occurs twice);
/// NaN if fewer than two values are not NaN.
fn second_smallest(values: &[f64]) -> f64 {
    let (mut first, mut second) = (f64::NAN, f64::NAN);
    for &v in values.iter().filter(|v| !v.is_nan()) {
        if first.is_nan() || v < first {
            second = first;
            first = v;
        } else if second.is_nan() || v < second {
            second = v;
        }
    }
    second
}
