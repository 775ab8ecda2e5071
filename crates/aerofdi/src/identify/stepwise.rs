//! Stepwise regressor selection by partial F-tests (§7), as MATLAB's `stepwisefit`: at each step
//! the candidate with the smallest p-value enters if p < p-enter; if none enters, the regressor
//! with the largest p-value leaves if p > p-remove; repeat until neither happens.

use nalgebra::DMatrix;
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::config::StepwiseConfig;
use crate::identify::least_squares::SubsetFit;

/// One step of the selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// A candidate entered with the p-value of its F-test.
    Add { regressor: usize, p_value: f64 },
    /// A regressor left with the p-value of its F-test.
    Remove { regressor: usize, p_value: f64 },
}

/// The outcome of stepwise selection for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The final regressors in the order they (last) entered.
    pub order: Vec<usize>,
    /// Every step taken.
    pub steps: Vec<Step>,
    /// False when `max_steps` stopped the selection before it settled.
    pub converged: bool,
}

/// Selects regressors of `target` among `candidates` from a Gram matrix of `samples` rows.
pub fn select(
    g: &DMatrix<f64>,
    samples: usize,
    target: usize,
    candidates: &[usize],
    settings: &StepwiseConfig,
) -> Selection {
    let mut order: Vec<usize> = Vec::new();
    let mut steps = Vec::new();
    let mut converged = false;
    for _ in 0..settings.max_steps {
        // A collinear set cannot arise: candidates enter only when not collinear, and removing a
        // regressor keeps the rest positive definite. The guard ends the selection all the same.
        let Some(fit) = SubsetFit::new(g, target, &order) else {
            break;
        };
        let k = order.len();
        if let Some((regressor, p_value)) = best_entry(g, samples, target, candidates, &fit)
            && p_value < settings.p_enter
        {
            order.push(regressor);
            steps.push(Step::Add { regressor, p_value });
            continue;
        }
        if let Some((position, p_value)) = worst_regressor(samples, k, &fit)
            && p_value > settings.p_remove
        {
            let regressor = order.remove(position);
            steps.push(Step::Remove { regressor, p_value });
            continue;
        }
        converged = true;
        break;
    }
    Selection {
        order,
        steps,
        converged,
    }
}

/// The candidate with the largest partial F (smallest p-value; all share the same degrees of
/// freedom, so ordering by F avoids ties among p-values that underflow to 0).
fn best_entry(
    g: &DMatrix<f64>,
    samples: usize,
    target: usize,
    candidates: &[usize],
    fit: &SubsetFit,
) -> Option<(usize, f64)> {
    let df = samples.checked_sub(fit.regressors.len() + 1)?;
    let mut best: Option<(usize, f64)> = None;
    for &j in candidates {
        if fit.regressors.contains(&j) {
            continue;
        }
        let Some(rss) = fit.rss_with(g, target, j) else {
            continue;
        };
        let f = f_statistic(fit.rss - rss, rss, df);
        if best.is_none_or(|(_, best_f)| f > best_f) {
            best = Some((j, f));
        }
    }
    best.map(|(j, f)| (j, p_value(f, df)))
}

/// The regressor with the smallest partial F (largest p-value), as its position in the model.
fn worst_regressor(samples: usize, k: usize, fit: &SubsetFit) -> Option<(usize, f64)> {
    let df = samples.checked_sub(k)?;
    let mut worst: Option<(usize, f64)> = None;
    for (position, rss_without) in fit.rss_without_each().into_iter().enumerate() {
        let f = f_statistic(rss_without - fit.rss, fit.rss, df);
        if worst.is_none_or(|(_, worst_f)| f < worst_f) {
            worst = Some((position, f));
        }
    }
    worst.map(|(position, f)| (position, p_value(f, df)))
}

/// F = (ΔRSS / 1) / (RSS / df); an exact fit (RSS = 0) with a positive ΔRSS is F = ∞.
fn f_statistic(delta_rss: f64, rss: f64, df: usize) -> f64 {
    let delta = delta_rss.max(0.0);
    if rss <= 0.0 {
        return if delta > 0.0 { f64::INFINITY } else { 0.0 };
    }
    delta / (rss / df as f64)
}

/// Upper tail of F(1, df) at `f`.
fn p_value(f: f64, df: usize) -> f64 {
    if df == 0 || f.is_nan() {
        return 1.0;
    }
    if f.is_infinite() {
        return 0.0;
    }
    match FisherSnedecor::new(1.0, df as f64) {
        Ok(dist) => dist.sf(f),
        // Degrees of freedom are positive and finite here, so the distribution exists.
        Err(_) => 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y depends on columns 1, 2 and 4 only; columns 3 and 5 are noise, column 6 is nearly a copy
    /// of column 1.
    fn gram(n: usize, seed: u64) -> DMatrix<f64> {
        let mut z = DMatrix::zeros(n, 7);
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..n {
            let regs: Vec<f64> = (0..5).map(|_| next()).collect();
            let y = 1.5 * regs[0] - 0.8 * regs[1] + 0.4 * regs[3] + 0.1 * next();
            z[(k, 0)] = y;
            for j in 0..5 {
                z[(k, j + 1)] = regs[j];
            }
            z[(k, 6)] = regs[0] + 1e-3 * next();
        }
        z.transpose() * &z
    }

    #[test]
    fn recovers_the_true_regressors_of_a_noisy_linear_system() {
        let mut recovered = 0;
        for seed in 1..=20 {
            let g = gram(2000, seed);
            let sel = select(&g, 2000, 0, &[1, 2, 3, 4, 5, 6], &StepwiseConfig::default());
            assert!(sel.converged);
            let mut set = sel.order.clone();
            set.sort();
            // The strongest regressor enters first.
            assert!(sel.order[0] == 1 || sel.order[0] == 6, "{:?}", sel.order);
            if set == vec![1, 2, 4] || set == vec![2, 4, 6] {
                recovered += 1;
            }
        }
        // With p-enter = 0.05, a noise column enters by chance in about 5 % of the tests per
        // column, so nearly all 20 seeds recover exactly the true set.
        assert!(
            recovered >= 15,
            "recovered the true set in {recovered} of 20"
        );
    }

    #[test]
    fn stops_at_max_steps() {
        let g = gram(500, 3);
        let settings = StepwiseConfig {
            max_steps: 1,
            ..StepwiseConfig::default()
        };
        let sel = select(&g, 500, 0, &[1, 2, 3, 4, 5], &settings);
        assert!(!sel.converged);
        assert_eq!(sel.order.len(), 1);
    }

    #[test]
    fn p_values_are_those_of_the_f_distribution() {
        // F(1, 10) upper 5 % point is 4.9646.
        assert!((p_value(4.9646, 10) - 0.05).abs() < 1e-4);
        assert_eq!(p_value(f64::INFINITY, 10), 0.0);
        assert_eq!(f_statistic(0.0, 0.0, 5), 0.0);
    }
}
