//! The transformation W_t of the residuals (eq 25–31): the symmetric-definite generalized
//! eigenproblem with A = S_r and B = W Wᵀ, so that W_t S_r W_tᵀ = I (eq 30) and
//! W_t W Wᵀ W_tᵀ = Λ (eq 31).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::error::{Error, IdentifyErrorKind, Result};

/// S_r must be this far from singular (smallest over largest eigenvalue) to be whitened.
pub const MIN_COVARIANCE_RCOND: f64 = 1e-14;

/// W_t and the generalized eigenvalues Λ, in decreasing order.
#[derive(Debug, Clone, PartialEq)]
pub struct Transform {
    pub w_t: DMatrix<f64>,
    pub eigenvalues: DVector<f64>,
}

/// Solves eq 28–31 by reduction with the Cholesky factor of S_r = L Lᵀ: the symmetric matrix
/// C = L⁻¹ W Wᵀ L⁻ᵀ = Q Λ Qᵀ gives V = L⁻ᵀ Q, i.e. W_t = Vᵀ = Qᵀ L⁻¹. This needs S_r positive
/// definite only; W Wᵀ may be singular (then some λ = 0).
///
/// Eigenvectors are ordered by decreasing eigenvalue and signed so that the largest-magnitude
/// component of each row of Qᵀ is positive, which makes W_t unique for distinct eigenvalues.
pub fn transform(s_r: &DMatrix<f64>, w: &DMatrix<f64>, sensors: &[String]) -> Result<Transform> {
    let n = s_r.nrows();
    let spectrum = SymmetricEigen::new(s_r.clone()).eigenvalues;
    let (lo, hi) = (spectrum.min(), spectrum.max());
    if !(hi > 0.0 && lo > MIN_COVARIANCE_RCOND * hi) {
        return Err(Error::identify(IdentifyErrorKind::SingularCovariance {
            min: lo,
            max: hi,
            smallest: smallest_variances(s_r, sensors),
        }));
    }
    let chol = s_r
        .clone()
        .cholesky()
        .ok_or_else(|| Error::identify(IdentifyErrorKind::NotPositiveDefinite))?;
    let l = chol.l();
    let identity = DMatrix::<f64>::identity(n, n);
    let l_inv = l
        .solve_lower_triangular(&identity)
        .ok_or_else(|| Error::identify(IdentifyErrorKind::ZeroCholeskyDiagonal))?;
    let b = w * w.transpose();
    let c = &l_inv * b * l_inv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(c);

    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let mut q_t = DMatrix::<f64>::zeros(n, n);
    let mut eigenvalues = DVector::<f64>::zeros(n);
    for (row, &k) in idx.iter().enumerate() {
        let v = eigen.eigenvectors.column(k);
        let sign = v
            .iter()
            .copied()
            .fold(0.0f64, |m, x| if x.abs() > m.abs() { x } else { m })
            .signum();
        for j in 0..n {
            q_t[(row, j)] = sign * v[j];
        }
        eigenvalues[row] = eigen.eigenvalues[k];
    }
    Ok(Transform {
        w_t: q_t * l_inv,
        eigenvalues,
    })
}

fn smallest_variances(s_r: &DMatrix<f64>, sensors: &[String]) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = (0..s_r.nrows())
        .map(|i| {
            (
                sensors.get(i).map_or("?", |s| s.as_str()).to_string(),
                s_r[(i, i)],
            )
        })
        .collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v.truncate(3);
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn matrix(n: usize, values: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(n, n, &values[..n * n])
    }

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("s{i}")).collect()
    }

    proptest! {
        #[test]
        fn whitens_s_r_and_diagonalises_w_w_t(
            n in 2usize..9,
            a in prop::collection::vec(-1.0f64..1.0, 81),
            wx in prop::collection::vec(-0.8f64..0.8, 81),
        ) {
            // S_r = A Aᵀ + 0.1 I is SPD; W has unit diagonal.
            let a = matrix(n, &a);
            let s_r = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
            let mut w = -matrix(n, &wx);
            for i in 0..n { w[(i, i)] = 1.0; }
            let t = transform(&s_r, &w, &names(n)).unwrap();
            let whitened = &t.w_t * &s_r * t.w_t.transpose();
            let lambda = &t.w_t * &w * w.transpose() * t.w_t.transpose();
            for i in 0..n {
                for j in 0..n {
                    let id = if i == j { 1.0 } else { 0.0 };
                    prop_assert!((whitened[(i, j)] - id).abs() < 1e-9, "W_t S_r W_tᵀ[{i},{j}] = {}", whitened[(i, j)]);
                    let expected = if i == j { t.eigenvalues[i] } else { 0.0 };
                    let scale = 1.0 + t.eigenvalues.max().abs();
                    prop_assert!((lambda[(i, j)] - expected).abs() < 1e-9 * scale, "Λ[{i},{j}] = {}", lambda[(i, j)]);
                }
            }
            for i in 1..n {
                prop_assert!(t.eigenvalues[i - 1] >= t.eigenvalues[i]);
            }
        }
    }

    #[test]
    fn a_singular_w_w_t_is_fine() {
        // W of rank 1: W Wᵀ singular, S_r SPD.
        let w = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let s_r = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let t = transform(&s_r, &w, &names(2)).unwrap();
        assert!(t.eigenvalues[1].abs() < 1e-12);
        let whitened = &t.w_t * &s_r * t.w_t.transpose();
        assert!((whitened - DMatrix::identity(2, 2)).amax() < 1e-12);
    }

    #[test]
    fn a_singular_s_r_is_reported_with_the_sensor() {
        let s_r = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1e-20]);
        let w = DMatrix::identity(2, 2);
        let e = transform(&s_r, &w, &["alt".into(), "bcalt".into()]).unwrap_err();
        assert!(
            matches!(e.identify_kind(), Some(IdentifyErrorKind::SingularCovariance { smallest, .. })
                if smallest[0] == ("bcalt".to_string(), 1e-20) && smallest.len() == 2),
            "{e:?}"
        );
    }
}
