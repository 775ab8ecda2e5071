//! Dense kernels on row-major `f64` slices: dot products, matrix–vector products and a small
//! Cholesky factorisation with its triangular solves.
//!
//! The Cholesky factorisation is hand-written because nalgebra's dynamically sized
//! decompositions need `alloc`; it runs once, at model load time (O(n³)), to precompute
//! `S_r⁻¹ w̄_j`. Per sample only the forward substitution `L y = r` (O(n²/2)) is used, for
//! `rᵀ S_r⁻¹ r = ‖y‖²`. All loops run over `zip`/`chunks_exact`, so no index can go out of
//! bounds whatever the lengths; callers validate the lengths beforehand.

/// `aᵀ b` over the common length.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

/// `out = A x` for a row-major `A` with `x.len()` columns.
#[inline]
pub(crate) fn mat_vec(a: &[f64], x: &[f64], out: &mut [f64]) {
    if x.is_empty() {
        out.fill(0.0);
        return;
    }
    for (o, row) in out.iter_mut().zip(a.chunks_exact(x.len())) {
        *o = dot(row, x);
    }
}

/// `out = out − A x` for a row-major `A` with `x.len()` columns.
#[inline]
pub(crate) fn mat_vec_sub(a: &[f64], x: &[f64], out: &mut [f64]) {
    if x.is_empty() {
        return;
    }
    for (o, row) in out.iter_mut().zip(a.chunks_exact(x.len())) {
        *o -= dot(row, x);
    }
}

/// Lower Cholesky factor `L` (row-major n×n, zeros above the diagonal) of the symmetric
/// matrix whose lower triangle is read from `s`. Returns `false` if a pivot is not positive
/// and finite, i.e. `s` is not (numerically) positive definite.
pub(crate) fn cholesky(s: &[f64], n: usize, l: &mut [f64]) -> bool {
    if n == 0 {
        return true;
    }
    l.fill(0.0);
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let Some(row_j) = rest.get_mut(..n) else {
            return false;
        };
        let Some(s_row_j) = s.get(j * n..(j + 1) * n) else {
            return false;
        };
        // Off-diagonal entries L[j][k], k < j, from rows already factored.
        for (k, row_k) in done.chunks_exact(n).enumerate() {
            let (Some(&s_jk), Some(&l_kk)) = (s_row_j.get(k), row_k.get(k)) else {
                return false;
            };
            let v = (s_jk - dot(&row_j[..k], &row_k[..k])) / l_kk;
            row_j[k] = v;
        }
        let Some(&s_jj) = s_row_j.get(j) else {
            return false;
        };
        let d = s_jj - dot(&row_j[..j], &row_j[..j]);
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        row_j[j] = libm::sqrt(d);
    }
    true
}

/// Solves `L y = b` in place (`b` becomes `y`) for the lower factor from [`cholesky`].
#[inline]
pub(crate) fn forward_solve(l: &[f64], b: &mut [f64]) {
    let n = b.len();
    if n == 0 {
        return;
    }
    for (i, row) in l.chunks_exact(n).enumerate().take(n) {
        let (solved, rest) = b.split_at_mut(i);
        if let Some(bi) = rest.first_mut() {
            *bi = (*bi - dot(&row[..i], solved)) / row[i];
        }
    }
}

/// Solves `Lᵀ x = y` in place (`y` becomes `x`) for the lower factor from [`cholesky`].
pub(crate) fn backward_solve_transposed(l: &[f64], y: &mut [f64]) {
    let n = y.len();
    if n == 0 {
        return;
    }
    for i in (0..n).rev() {
        // x_i = (y_i − Σ_{k>i} L[k][i] x_k) / L[i][i]
        let mut acc = 0.0;
        for (k, xk) in y.iter().enumerate().skip(i + 1) {
            if let Some(&lki) = l.get(k * n + i) {
                acc += lki * xk;
            }
        }
        if let (Some(&lii), Some(yi)) = (l.get(i * n + i), y.get_mut(i)) {
            *yi = (*yi - acc) / lii;
        }
    }
}
