//! Dense kernels on row-major `f64` slices: dot products, matrix–vector products and a small
//! Cholesky factorisation with the inverse of its factor.
//!
//! The Cholesky factorisation `S_r = L Lᵀ` and the inverse `L⁻¹` are hand-written because
//! nalgebra's dynamically sized decompositions need `alloc`; they run once, at model load time
//! (O(n³)), to precompute `S_r⁻¹ w̄_j = L⁻ᵀ L⁻¹ w̄_j`. Per sample only `y = L⁻¹ r` (a triangular
//! matrix–vector product, O(n²/2)) is used, for `rᵀ S_r⁻¹ r = ‖y‖²`.
//!
//! Loops run over `zip`/`chunks_exact`; the few direct indices address position `i < n` inside
//! a row of length `n`, with `i` bounded by the row count, so no length can make them panic.
//! Callers validate the lengths beforehand.

/// `aᵀ b` over the common length.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

/// Calls `f(i, A_i · x)` for every row `i` of the row-major `A` with `x.len()` columns, in row
/// order. Four rows are done at once so that each load of `x` serves four independent sums:
/// for n ≈ 12–14 this is about twice as fast as one dot product per row. Each row's sum runs in
/// column order, exactly as [`dot`] does, so the results do not depend on the blocking.
#[inline]
pub(crate) fn for_each_row_dot(a: &[f64], x: &[f64], mut f: impl FnMut(usize, f64)) {
    let n = x.len();
    if n == 0 {
        return;
    }
    let mut blocks = a.chunks_exact(4 * n);
    let mut i = 0;
    for block in &mut blocks {
        let (r0, rest) = block.split_at(n);
        let (r1, rest) = rest.split_at(n);
        let (r2, r3) = rest.split_at(n);
        let mut s = [0.0; 4];
        for ((((xk, a0), a1), a2), a3) in x.iter().zip(r0).zip(r1).zip(r2).zip(r3) {
            s[0] += a0 * xk;
            s[1] += a1 * xk;
            s[2] += a2 * xk;
            s[3] += a3 * xk;
        }
        for (k, sk) in s.into_iter().enumerate() {
            f(i + k, sk);
        }
        i += 4;
    }
    for row in blocks.remainder().chunks_exact(n) {
        f(i, dot(row, x));
        i += 1;
    }
}

/// `out = A x` for a row-major `A` with `x.len()` columns.
#[inline]
pub(crate) fn mat_vec(a: &[f64], x: &[f64], out: &mut [f64]) {
    if x.is_empty() {
        out.fill(0.0);
        return;
    }
    for_each_row_dot(a, x, |i, p| {
        if let Some(o) = out.get_mut(i) {
            *o = p;
        }
    });
}

/// `out = out − A x` for a row-major `A` with `x.len()` columns.
#[inline]
pub(crate) fn mat_vec_sub(a: &[f64], x: &[f64], out: &mut [f64]) {
    for_each_row_dot(a, x, |i, p| {
        if let Some(o) = out.get_mut(i) {
            *o -= p;
        }
    });
}

/// Lower Cholesky factor `L` (row-major n×n, zeros above the diagonal) of the symmetric
/// matrix whose lower triangle is read from `s`. Returns `false` if a pivot is not positive
/// and finite, i.e. `s` is not (numerically) positive definite.
pub(crate) fn cholesky(s: &[f64], n: usize, l: &mut [f64]) -> bool {
    if s.len() != n * n || l.len() != n * n {
        return false;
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

/// `out = L⁻¹` for a lower-triangular `L` with a nonzero diagonal (row-major n×n; `out` is
/// lower-triangular too). Row by row: `X_ii = 1/L_ii`, `X_ij = −(Σ_{j≤k<i} L_ik X_kj) / L_ii`.
pub(crate) fn invert_lower(l: &[f64], n: usize, out: &mut [f64]) {
    out.fill(0.0);
    if n == 0 || l.len() != n * n || out.len() != n * n {
        return;
    }
    for (i, l_row) in l.chunks_exact(n).enumerate().take(n) {
        let (done, rest) = out.split_at_mut(i * n);
        let Some(row) = rest.get_mut(..n) else {
            return;
        };
        let inv_diag = 1.0 / l_row[i];
        for j in 0..i {
            let mut acc = 0.0;
            for (k, x_row) in done.chunks_exact(n).enumerate().skip(j) {
                acc += l_row[k] * x_row[j];
            }
            row[j] = -acc * inv_diag;
        }
        row[i] = inv_diag;
    }
}

/// `out = A x` for a lower-triangular row-major `A` (n×n, n = `x.len()`): only the lower
/// triangle is read, and the rows are independent (no substitution chain).
#[inline]
pub(crate) fn lower_mat_vec(a: &[f64], x: &[f64], out: &mut [f64]) {
    let n = x.len();
    if n == 0 {
        return;
    }
    for (i, (o, row)) in out.iter_mut().zip(a.chunks_exact(n)).enumerate().take(n) {
        *o = dot(&row[..=i], &x[..=i]);
    }
}

/// `out = Aᵀ x` for a lower-triangular row-major `A` (n×n, n = `x.len()`).
pub(crate) fn lower_transposed_mat_vec(a: &[f64], x: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    let n = x.len();
    if n == 0 {
        return;
    }
    for (i, (row, xi)) in a.chunks_exact(n).zip(x).enumerate() {
        for (o, aij) in out.iter_mut().zip(&row[..=i]) {
            *o += aij * xi;
        }
    }
}
