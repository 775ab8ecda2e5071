//! The model: a borrowed [`ModelView`] of the identified matrices, validated and prepared into
//! caller-owned storage as a [`PreparedModel`] holding everything the isolators precompute.

use crate::Error;
use crate::directions::{Directions, DirectionsMut};
use crate::error::{check_finite, check_len};
use crate::linalg::{cholesky, dot, invert_lower};

/// Largest accepted `|W_t S_r W_tᵀ − I|` entry (eq 30), checked when a model is prepared.
pub const WHITENING_TOLERANCE: f64 = 1e-6;

/// Largest accepted `|W_ii − 1|`: `W = I − W_x` has a unit diagonal (eq 6, used by eq 18).
pub const UNIT_DIAGONAL_TOLERANCE: f64 = 1e-12;

/// Largest accepted `|S_ij − S_ji| / √(S_ii S_jj)`; the lower triangle is the one used.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// The identified model in normalised units, borrowed from the caller. All matrices are
/// row-major. Nothing is checked until [`ModelView::validate`] or [`PreparedModel::new`].
#[derive(Debug, Clone, Copy)]
pub struct ModelView<'a> {
    /// Number of sensors `n = n_x` (at least 2).
    pub n: usize,
    /// Number of inputs `m = n_u` (may be 0).
    pub m: usize,
    /// Sensor means μ_x (n), eq 44.
    pub mean_x: &'a [f64],
    /// Sensor standard deviations σ_x (n, all > 0), eq 44 and 45.
    pub std_x: &'a [f64],
    /// Input means μ_u (m), eq 44.
    pub mean_u: &'a [f64],
    /// Input standard deviations σ_u (m, all > 0), eq 44.
    pub std_u: &'a [f64],
    /// `W = I − W_x` (n×n, unit diagonal), eq 6.
    pub w: &'a [f64],
    /// `W_u` (n×m), eq 6.
    pub wu: &'a [f64],
    /// Residual covariance `S_r` (n×n, symmetric positive definite), eq 24.
    pub s_r: &'a [f64],
    /// Transformation `W_t` (n×n) with `W_t S_r W_tᵀ = I`, eq 30.
    pub w_t: &'a [f64],
}

impl ModelView<'_> {
    /// Checks sizes, finiteness, `σ > 0`, the unit diagonal of `W` and the symmetry of `S_r`.
    /// Positive definiteness and eq 30 are checked by [`PreparedModel::new`], which factors `S_r`.
    pub fn validate(&self) -> Result<(), Error> {
        let (n, m) = (self.n, self.m);
        if n < 2 {
            return Err(Error::TooFewSensors { n });
        }
        let nn = n
            .checked_mul(n)
            .ok_or(Error::InvalidParameter { what: "n" })?;
        let nm = n
            .checked_mul(m)
            .ok_or(Error::InvalidParameter { what: "m" })?;
        for (what, s, len) in [
            ("mean_x", self.mean_x, n),
            ("std_x", self.std_x, n),
            ("mean_u", self.mean_u, m),
            ("std_u", self.std_u, m),
            ("w", self.w, nn),
            ("wu", self.wu, nm),
            ("s_r", self.s_r, nn),
            ("w_t", self.w_t, nn),
        ] {
            check_len(what, s, len)?;
            check_finite(what, s)?;
        }
        for (what, s) in [("std_x", self.std_x), ("std_u", self.std_u)] {
            if let Some(index) = s.iter().position(|&v| v <= 0.0) {
                return Err(Error::NotPositive { what, index });
            }
        }
        for (i, row) in self.w.chunks_exact(n).enumerate() {
            if (row[i] - 1.0).abs() > UNIT_DIAGONAL_TOLERANCE {
                return Err(Error::NotUnitDiagonal { index: i });
            }
        }
        for i in 0..n {
            for j in 0..i {
                let (sij, sji) = (self.s_r[i * n + j], self.s_r[j * n + i]);
                let scale = libm::sqrt((self.s_r[i * n + i] * self.s_r[j * n + j]).abs());
                let asymmetry = (sij - sji).abs();
                if asymmetry.is_nan() || asymmetry > SYMMETRY_TOLERANCE * scale {
                    return Err(Error::NotSymmetric);
                }
            }
        }
        Ok(())
    }
}

/// A validated model with its precomputed quantities, living in caller-owned storage.
///
/// Holds `W`, `W_u`, `W_t`, the z-scoring statistics, `L⁻¹` for the Cholesky factor `S_r = L Lᵀ`
/// and the constant fault directions ([`PreparedModel::directions`]): the normalised `w̄_j` and
/// `w̄_ρj` (columns of `W` and of `W_ρ = W_t W`, eq 26) with their norms, `S_r⁻¹ w̄_j` and
/// `w̄_jᵀ S_r⁻¹ w̄_j`; each has an accessor. Cheap to copy: it only holds shared borrows.
#[derive(Debug, Clone, Copy)]
pub struct PreparedModel<'s> {
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) mean_x: &'s [f64],
    pub(crate) inv_std_x: &'s [f64],
    pub(crate) std_x: &'s [f64],
    pub(crate) mean_u: &'s [f64],
    pub(crate) inv_std_u: &'s [f64],
    pub(crate) w: &'s [f64],
    pub(crate) wu: &'s [f64],
    pub(crate) w_t: &'s [f64],
    /// `L⁻¹` (lower-triangular, row-major) with `S_r = L Lᵀ`.
    pub(crate) chol_inv: &'s [f64],
    /// Row `j` is `w̄_j = w_j / ‖w_j‖`.
    pub(crate) wbar: &'s [f64],
    /// `‖w_j‖`.
    pub(crate) w_norm: &'s [f64],
    /// Row `j` is `S_r⁻¹ w̄_j`.
    pub(crate) sinv_wbar: &'s [f64],
    /// `w̄_jᵀ S_r⁻¹ w̄_j`.
    pub(crate) wbar_sinv_wbar: &'s [f64],
    /// Row `j` is `w̄_ρj = w_ρj / ‖w_ρj‖`.
    pub(crate) wrho_bar: &'s [f64],
    /// `‖w_ρj‖`.
    pub(crate) wrho_norm: &'s [f64],
}

/// Splits `len` entries off the front of `*rest`.
fn take<'s>(rest: &mut &'s mut [f64], len: usize) -> &'s mut [f64] {
    let (head, tail) = core::mem::take(rest).split_at_mut(len);
    *rest = tail;
    head
}

impl<'s> PreparedModel<'s> {
    /// Number of `f64` a prepared model of `n` sensors and `m` inputs needs:
    /// `6n² + nm + 6n + 2m` (saturating, so absurd sizes fail the length check instead).
    pub const fn storage_len(n: usize, m: usize) -> usize {
        let nn = n.saturating_mul(n);
        nn.saturating_mul(6)
            .saturating_add(n.saturating_mul(m))
            .saturating_add(n.saturating_mul(6))
            .saturating_add(m.saturating_mul(2))
    }

    /// Validates `view` and prepares the model into `storage`, whose length must be
    /// [`PreparedModel::storage_len`]`(n, m)`. O(n³) once; nothing of `view` is borrowed afterwards.
    pub fn new(view: &ModelView<'_>, storage: &'s mut [f64]) -> Result<Self, Error> {
        view.validate()?;
        let (n, m) = (view.n, view.m);
        check_len("storage", storage, Self::storage_len(n, m))?;
        let nn = n * n;
        let mut rest = storage;
        let mean_x = take(&mut rest, n);
        let inv_std_x = take(&mut rest, n);
        let std_x = take(&mut rest, n);
        let mean_u = take(&mut rest, m);
        let inv_std_u = take(&mut rest, m);
        let w = take(&mut rest, nn);
        let wu = take(&mut rest, n * m);
        let w_t = take(&mut rest, nn);
        let chol_inv = take(&mut rest, nn);
        let wbar = take(&mut rest, nn);
        let w_norm = take(&mut rest, n);
        let sinv_wbar = take(&mut rest, nn);
        let wbar_sinv_wbar = take(&mut rest, n);
        let wrho_bar = take(&mut rest, nn);
        let wrho_norm = take(&mut rest, n);

        mean_x.copy_from_slice(view.mean_x);
        std_x.copy_from_slice(view.std_x);
        mean_u.copy_from_slice(view.mean_u);
        w.copy_from_slice(view.w);
        wu.copy_from_slice(view.wu);
        w_t.copy_from_slice(view.w_t);
        for (inv, s) in inv_std_x.iter_mut().zip(view.std_x) {
            *inv = 1.0 / s;
        }
        for (inv, s) in inv_std_u.iter_mut().zip(view.std_u) {
            *inv = 1.0 / s;
        }
        if !(inv_std_x.iter().chain(inv_std_u.iter())).all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                what: "1 / std (std is subnormal)",
            });
        }

        // S_r = L Lᵀ, with L in `wrho_bar`, which is scratch until W_ρ is written at the end.
        if !cholesky(view.s_r, n, wrho_bar) {
            return Err(Error::NotPositiveDefinite);
        }
        // Eq 30: W_t S_r W_tᵀ = I, with W_t S_r in `sinv_wbar` (scratch until filled below).
        for (t_row, wt_row) in sinv_wbar.chunks_exact_mut(n).zip(w_t.chunks_exact(n)) {
            for (k, t) in t_row.iter_mut().enumerate() {
                // (W_t S_r)[i][k] = Σ_l W_t[i][l] S_r[l][k]; S_r symmetric, so use row k.
                *t = dot(wt_row, &view.s_r[k * n..(k + 1) * n]);
            }
        }
        for (i, t_row) in sinv_wbar.chunks_exact(n).enumerate() {
            for (j, wt_row) in w_t.chunks_exact(n).enumerate() {
                let target = if i == j { 1.0 } else { 0.0 };
                let deviation = (dot(t_row, wt_row) - target).abs();
                if deviation.is_nan() || deviation > WHITENING_TOLERANCE {
                    return Err(Error::NotWhitening);
                }
            }
        }
        invert_lower(wrho_bar, n, chol_inv);

        // The constant fault directions w_j: the columns of W (eq 6), stored as rows.
        for (j, row) in wbar.chunks_exact_mut(n).enumerate() {
            for (i, v) in row.iter_mut().enumerate() {
                *v = w[i * n + j];
            }
        }
        let directions = DirectionsMut {
            n,
            wbar,
            w_norm,
            sinv_wbar,
            wbar_sinv_wbar,
            wrho_bar,
            wrho_norm,
        }
        .derive(chol_inv, w_t)?;
        let Directions {
            wbar,
            w_norm,
            sinv_wbar,
            wbar_sinv_wbar,
            wrho_bar,
            wrho_norm,
            ..
        } = directions;

        Ok(PreparedModel {
            n,
            m,
            mean_x,
            inv_std_x,
            std_x,
            mean_u,
            inv_std_u,
            w,
            wu,
            w_t,
            chol_inv,
            wbar,
            w_norm,
            sinv_wbar,
            wbar_sinv_wbar,
            wrho_bar,
            wrho_norm,
        })
    }

    /// Number of sensors `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of inputs `m`.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Sensor means μ_x (n), eq 44.
    pub fn mean_x(&self) -> &'s [f64] {
        self.mean_x
    }

    /// Sensor standard deviations σ_x (n), eq 44 and the de-normalisation factors of eq 45.
    pub fn std_x(&self) -> &'s [f64] {
        self.std_x
    }

    /// Input means μ_u (m), eq 44.
    pub fn mean_u(&self) -> &'s [f64] {
        self.mean_u
    }

    /// `W = I − W_x` (n×n, row-major, unit diagonal), eq 6: column `j` is the constant fault
    /// direction `w_j` of sensor `j` in the primary residual.
    pub fn w(&self) -> &'s [f64] {
        self.w
    }

    /// `W_u` (n×m, row-major), eq 6.
    pub fn wu(&self) -> &'s [f64] {
        self.wu
    }

    /// `W_t` (n×n, row-major) with `W_t S_r W_tᵀ = I`, eq 25 and 30.
    pub fn w_t(&self) -> &'s [f64] {
        self.w_t
    }

    /// `L⁻¹` (n×n, row-major, lower-triangular) of the Cholesky factor `S_r = L Lᵀ`: `S_r⁻¹ =
    /// L⁻ᵀ L⁻¹`, so `rᵀ S_r⁻¹ r = ‖L⁻¹ r‖²` (eq 14).
    pub fn chol_inv(&self) -> &'s [f64] {
        self.chol_inv
    }

    /// The constant fault directions of the linear model, the columns `w_j` of `W` (eq 6) and
    /// `w_ρj` of `W_ρ = W_t W` (eq 26), with what the isolators precompute from them (eq 13–39).
    pub fn directions(&self) -> Directions<'s> {
        Directions {
            n: self.n,
            wbar: self.wbar,
            w_norm: self.w_norm,
            sinv_wbar: self.sinv_wbar,
            wbar_sinv_wbar: self.wbar_sinv_wbar,
            wrho_bar: self.wrho_bar,
            wrho_norm: self.wrho_norm,
        }
    }

    /// Directions from per-sample raw directions, into caller scratch: `raw` (n×n, row-major)
    /// holds in row `j` the direction `w_j = ∂r/∂x_j` of a fault in sensor `j` in the primary
    /// residual, normalised units (e.g. the Jacobian of a nonlinear residual at this sample);
    /// `storage` has [`Directions::storage_len`]`(n)` values. The same derivation as
    /// [`PreparedModel::directions`], which is this call on the columns of `W`, bit for bit.
    ///
    /// `raw[j][j]` must be 1 (to [`UNIT_DIAGONAL_TOLERANCE`]): a sensor's model never uses that
    /// sensor, so its own residual moves one for one with it, which eq 19 and 35 rely on.
    /// O(n³), no allocation.
    pub fn derive_directions<'d>(
        &self,
        raw: &[f64],
        storage: &'d mut [f64],
    ) -> Result<Directions<'d>, Error> {
        let n = self.n;
        check_len("raw directions", raw, n * n)?;
        check_finite("raw directions", raw)?;
        check_len("directions storage", storage, Directions::storage_len(n))?;
        for (j, row) in raw.chunks_exact(n).enumerate() {
            if row
                .get(j)
                .is_none_or(|&d| (d - 1.0).abs() > UNIT_DIAGONAL_TOLERANCE)
            {
                return Err(Error::NotUnitDiagonal { index: j });
            }
        }
        let slots = DirectionsMut::split(n, storage).ok_or(Error::Length {
            what: "directions storage",
            expected: Directions::storage_len(n),
            found: 0,
        })?;
        slots.wbar.copy_from_slice(raw);
        slots.derive(self.chol_inv, self.w_t)
    }
}

/// Fixed-size, caller-owned storage, e.g. for a `static` on a flight computer:
/// `Storage::<{ Monitor::storage_len(14, 6) }>::new()`.
#[derive(Debug, Clone)]
pub struct Storage<const LEN: usize> {
    data: [f64; LEN],
}

impl<const LEN: usize> Storage<LEN> {
    /// Zero-filled storage; `const`, so it can initialise a `static`.
    pub const fn new() -> Self {
        Storage { data: [0.0; LEN] }
    }

    /// The storage as a slice, to hand to [`PreparedModel::new`] or [`Monitor::new`](crate::Monitor::new).
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data
    }
}

impl<const LEN: usize> Default for Storage<LEN> {
    fn default() -> Self {
        Self::new()
    }
}
