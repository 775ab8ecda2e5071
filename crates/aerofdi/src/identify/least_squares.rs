//! Ordinary least squares without intercept (the data are centred), solved from the Gram matrix by
//! Cholesky, with the collinearity check that keeps redundant regressors out.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// A regressor whose part not explained by the regressors already in the model is below this
/// share of its own power (1 − R² of regressing it on them) is collinear with them and cannot
/// enter. At 1e-10 the Gram matrix stays far from the limit of double precision (its condition
/// number grows like 1 / (1 − R²)), while two altitude channels that differ by only a rounding
/// error are still told apart when they genuinely do differ.
pub const COLLINEARITY_TOLERANCE: f64 = 1e-10;

/// The least-squares fit of one target on a set of regressors.
#[derive(Debug, Clone)]
pub struct SubsetFit {
    /// The regressors, as indices into the Gram matrix.
    pub regressors: Vec<usize>,
    /// Coefficients, in the order of `regressors`.
    pub coef: Vec<f64>,
    /// Residual sum of squares on the data of the Gram matrix.
    pub rss: f64,
    chol: Option<Cholesky<f64, Dyn>>,
    /// L⁻¹ g_St, kept for the add-one updates.
    projected_target: DVector<f64>,
}

impl SubsetFit {
    /// Fits `target` on `regressors` from the Gram matrix `g`. Returns `None` when the regressors'
    /// Gram block is not positive definite (they are collinear).
    pub fn new(g: &DMatrix<f64>, target: usize, regressors: &[usize]) -> Option<SubsetFit> {
        let k = regressors.len();
        let g_tt = g[(target, target)];
        if k == 0 {
            return Some(SubsetFit {
                regressors: Vec::new(),
                coef: Vec::new(),
                rss: g_tt.max(0.0),
                chol: None,
                projected_target: DVector::zeros(0),
            });
        }
        let block = DMatrix::from_fn(k, k, |a, b| g[(regressors[a], regressors[b])]);
        let g_st = DVector::from_fn(k, |a, _| g[(regressors[a], target)]);
        let chol = Cholesky::new(block)?;
        let l = chol.l_dirty();
        let projected_target = l.solve_lower_triangular(&g_st)?;
        let coef = chol.solve(&g_st);
        let rss = (g_tt - projected_target.norm_squared()).max(0.0);
        Some(SubsetFit {
            regressors: regressors.to_vec(),
            coef: coef.iter().copied().collect(),
            rss,
            chol: Some(chol),
            projected_target,
        })
    }

    /// RSS after adding `candidate`, or `None` when it is collinear with the current regressors
    /// (see [`COLLINEARITY_TOLERANCE`]). O(k²) by the bordered Cholesky update.
    pub fn rss_with(&self, g: &DMatrix<f64>, target: usize, candidate: usize) -> Option<f64> {
        let g_jj = g[(candidate, candidate)];
        let g_tj = g[(target, candidate)];
        let (schur, cross) = match &self.chol {
            None => (g_jj, g_tj),
            Some(chol) => {
                let g_sj = DVector::from_fn(self.regressors.len(), |a, _| {
                    g[(self.regressors[a], candidate)]
                });
                let b = chol.l_dirty().solve_lower_triangular(&g_sj)?;
                (
                    g_jj - b.norm_squared(),
                    g_tj - self.projected_target.dot(&b),
                )
            }
        };
        if !(g_jj > 0.0 && schur > COLLINEARITY_TOLERANCE * g_jj) {
            return None;
        }
        Some((self.rss - cross * cross / schur).max(0.0))
    }

    /// RSS after removing each regressor in turn: RSS + β_j² / (G⁻¹)_jj.
    pub fn rss_without_each(&self) -> Vec<f64> {
        let Some(chol) = &self.chol else {
            return Vec::new();
        };
        let inverse = chol.inverse();
        self.coef
            .iter()
            .enumerate()
            .map(|(j, b)| self.rss + b * b / inverse[(j, j)])
            .collect()
    }

    /// Sum of squared errors of this fit's coefficients on other data, given their Gram matrix:
    /// g_tt − 2 βᵀ g_St + βᵀ G_SS β.
    pub fn sse_on(&self, g: &DMatrix<f64>, target: usize) -> f64 {
        let r = &self.regressors;
        let mut sse = g[(target, target)];
        for (a, &ia) in r.iter().enumerate() {
            sse -= 2.0 * self.coef[a] * g[(ia, target)];
            for (b, &ib) in r.iter().enumerate() {
                sse += self.coef[a] * self.coef[b] * g[(ia, ib)];
            }
        }
        sse.max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A small synthetic regression: y = 2 a − b + 0.5 c + noise, with a deterministic pseudo-noise.
    fn data(n: usize) -> DMatrix<f64> {
        let mut z = DMatrix::zeros(n, 4);
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..n {
            let (a, b, c) = (next(), next(), next() + 0.3 * next());
            z[(k, 0)] = 2.0 * a - b + 0.5 * c + 0.05 * next();
            z[(k, 1)] = a;
            z[(k, 2)] = b;
            z[(k, 3)] = c;
        }
        z
    }

    #[test]
    fn coefficients_equal_a_direct_normal_equation_solve() {
        let z = data(200);
        let g = z.transpose() * &z;
        let fit = SubsetFit::new(&g, 0, &[1, 2, 3]).unwrap();
        // Independent: form X and y, solve (XᵀX) β = Xᵀy by LU.
        let x = z.columns(1, 3).into_owned();
        let y = z.column(0).into_owned();
        let beta = (x.transpose() * &x)
            .lu()
            .solve(&(x.transpose() * &y))
            .unwrap();
        for j in 0..3 {
            assert_relative_eq!(fit.coef[j], beta[j], max_relative = 1e-10);
        }
        let rss = (y - x * beta).norm_squared();
        assert_relative_eq!(fit.rss, rss, max_relative = 1e-8);
    }

    #[test]
    fn add_and_remove_updates_equal_refits() {
        let z = data(150);
        let g = z.transpose() * &z;
        let fit = SubsetFit::new(&g, 0, &[1, 3]).unwrap();
        let full = SubsetFit::new(&g, 0, &[1, 3, 2]).unwrap();
        assert_relative_eq!(
            fit.rss_with(&g, 0, 2).unwrap(),
            full.rss,
            max_relative = 1e-9
        );
        let without = full.rss_without_each();
        for (j, rss) in without.iter().enumerate() {
            let mut rest = vec![1, 3, 2];
            rest.remove(j);
            let refit = SubsetFit::new(&g, 0, &rest).unwrap();
            assert_relative_eq!(*rss, refit.rss, max_relative = 1e-9);
        }
        assert_relative_eq!(
            full.sse_on(&g, 0),
            full.rss,
            max_relative = 1e-8,
            epsilon = 1e-12
        );
    }

    #[test]
    fn a_collinear_candidate_cannot_enter() {
        let mut z = data(100);
        // Column 3 becomes an exact copy of column 1 (think: two altitude channels).
        let copy = z.column(1).into_owned();
        z.set_column(3, &copy);
        let g = z.transpose() * &z;
        let fit = SubsetFit::new(&g, 0, &[1]).unwrap();
        assert!(fit.rss_with(&g, 0, 3).is_none());
        assert!(fit.rss_with(&g, 0, 2).is_some());
    }
}
