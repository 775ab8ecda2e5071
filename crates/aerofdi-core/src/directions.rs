//! The fault directions as the isolators read them: a borrowed [`Directions`] view of the
//! per-direction quantities of eq 13–39, whatever their source.
//!
//! A fault of size `a` on sensor `j` moves the primary residual by `a·w_j` (eq 6) and the
//! transformed one by `a·w_ρj = a·W_t w_j` (eq 25–26). For the paper's linear model `w_j` is the
//! constant column `j` of `W`: [`PreparedModel::new`](crate::PreparedModel::new) derives its
//! quantities once and [`PreparedModel::directions`](crate::PreparedModel::directions) hands them
//! out. Where the residual is nonlinear in the sensors (derived signals), `w_j` is the Jacobian
//! `∂r/∂x_j` at the current sample; a caller computes it per sample and
//! [`PreparedModel::derive_directions`](crate::PreparedModel::derive_directions) turns it into the
//! same view in the caller's scratch, which [`PreparedModel::isolate_with`](crate::PreparedModel::isolate_with)
//! reads (docs/method.md, "Fault directions"). Both go through one derivation, so the constant
//! directions are exactly the per-sample ones evaluated on the columns of `W`.

use crate::Error;
use crate::linalg::{dot, lower_mat_vec, lower_transposed_mat_vec};

/// The per-direction quantities of `n` fault directions, borrowed row-major slices: row `j`
/// (or entry `j`) belongs to sensor `j`. Cheap to copy.
#[derive(Debug, Clone, Copy)]
pub struct Directions<'a> {
    pub(crate) n: usize,
    /// Row `j`: `w̄_j = w_j / ‖w_j‖`.
    pub(crate) wbar: &'a [f64],
    /// `‖w_j‖`.
    pub(crate) w_norm: &'a [f64],
    /// Row `j`: `S_r⁻¹ w̄_j`.
    pub(crate) sinv_wbar: &'a [f64],
    /// `w̄_jᵀ S_r⁻¹ w̄_j`.
    pub(crate) wbar_sinv_wbar: &'a [f64],
    /// Row `j`: `w̄_ρj = w_ρj / ‖w_ρj‖`.
    pub(crate) wrho_bar: &'a [f64],
    /// `‖w_ρj‖`.
    pub(crate) wrho_norm: &'a [f64],
}

impl<'a> Directions<'a> {
    /// Number of `f64` the directions of `n` sensors take: `3n² + 3n` (saturating).
    pub const fn storage_len(n: usize) -> usize {
        n.saturating_mul(n)
            .saturating_mul(3)
            .saturating_add(n.saturating_mul(3))
    }

    /// Number of directions (= sensors) `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Row `j` is the normalised primary direction `w̄_j = w_j / ‖w_j‖` (n×n): the `w̄_j` of the
    /// columns `g_j = r̄ ∓ w̄_j` of eq 13 and, times `‖w_j‖`, the `w_j` of eq 20–21.
    pub fn wbar(&self) -> &'a [f64] {
        self.wbar
    }

    /// `‖w_j‖` (n), the norm that turns `w̄_jᵀ r` into `f̂_j = w_jᵀ r / w_jᵀ w_j` (eq 21).
    pub fn w_norm(&self) -> &'a [f64] {
        self.w_norm
    }

    /// Row `j` is `S_r⁻¹ w̄_j` (n×n), the cross term `w̄_jᵀ S_r⁻¹ r̄` of eq 14.
    pub fn sinv_wbar(&self) -> &'a [f64] {
        self.sinv_wbar
    }

    /// `w̄_jᵀ S_r⁻¹ w̄_j` (n), the last term of eq 14.
    pub fn wbar_sinv_wbar(&self) -> &'a [f64] {
        self.wbar_sinv_wbar
    }

    /// Row `j` is the normalised transformed direction `w̄_ρj = w_ρj / ‖w_ρj‖` with
    /// `w_ρj = W_t w_j`, column `j` of `W_ρ = W_t W` (n×n): eq 26, 32–33 and 36–37.
    pub fn wrho_bar(&self) -> &'a [f64] {
        self.wrho_bar
    }

    /// `‖w_ρj‖` (n), the norm of eq 37: `f̂_j = w̄_ρjᵀ ρ / ‖w_ρj‖`.
    pub fn wrho_norm(&self) -> &'a [f64] {
        self.wrho_norm
    }
}

/// The mutable slots of a [`Directions`] being derived; `wbar` holds the raw `w_j` on entry.
pub(crate) struct DirectionsMut<'a> {
    pub(crate) n: usize,
    pub(crate) wbar: &'a mut [f64],
    pub(crate) w_norm: &'a mut [f64],
    pub(crate) sinv_wbar: &'a mut [f64],
    pub(crate) wbar_sinv_wbar: &'a mut [f64],
    pub(crate) wrho_bar: &'a mut [f64],
    pub(crate) wrho_norm: &'a mut [f64],
}

impl<'a> DirectionsMut<'a> {
    /// Splits `storage` (at least [`Directions::storage_len`]`(n)`, the caller checked) into the
    /// slots, in the order of the fields.
    pub(crate) fn split(n: usize, storage: &'a mut [f64]) -> Option<Self> {
        let nn = n.checked_mul(n)?;
        let (wbar, rest) = storage.split_at_mut_checked(nn)?;
        let (w_norm, rest) = rest.split_at_mut_checked(n)?;
        let (sinv_wbar, rest) = rest.split_at_mut_checked(nn)?;
        let (wbar_sinv_wbar, rest) = rest.split_at_mut_checked(n)?;
        let (wrho_bar, rest) = rest.split_at_mut_checked(nn)?;
        let (wrho_norm, _) = rest.split_at_mut_checked(n)?;
        Some(DirectionsMut {
            n,
            wbar,
            w_norm,
            sinv_wbar,
            wbar_sinv_wbar,
            wrho_bar,
            wrho_norm,
        })
    }

    /// Derives every quantity from the raw directions `w_j` in the rows of `wbar`, given `L⁻¹`
    /// (`S_r = L Lᵀ`, lower-triangular) and `W_t`, both n×n row-major: `w̄_j` and `‖w_j‖`,
    /// `S_r⁻¹ w̄_j = L⁻ᵀ (L⁻¹ w̄_j)` and `w̄_jᵀ S_r⁻¹ w̄_j = ‖L⁻¹ w̄_j‖²` (eq 14), then
    /// `w_ρj = W_t w_j = ‖w_j‖ W_t w̄_j` (eq 26) normalised. O(n³). A zero or non-finite norm is
    /// [`Error::ZeroDirection`]: that sensor's fault would not show in the residual.
    pub(crate) fn derive(self, chol_inv: &[f64], w_t: &[f64]) -> Result<Directions<'a>, Error> {
        let DirectionsMut {
            n,
            wbar,
            w_norm,
            sinv_wbar,
            wbar_sinv_wbar,
            wrho_bar,
            wrho_norm,
        } = self;
        if n == 0 {
            return Err(Error::TooFewSensors { n });
        }
        {
            // The first row of `wrho_bar`, written last, holds L⁻¹ w̄_j meanwhile.
            let (tmp, _) = wrho_bar.split_at_mut(n.min(wrho_bar.len()));
            let rows = wbar
                .chunks_exact_mut(n)
                .zip(sinv_wbar.chunks_exact_mut(n))
                .zip(w_norm.iter_mut().zip(wbar_sinv_wbar.iter_mut()));
            for (j, ((row, sinv_row), (norm_j, q_j))) in rows.enumerate() {
                let norm = libm::sqrt(dot(row, row));
                if !(norm > 0.0 && norm.is_finite()) {
                    return Err(Error::ZeroDirection { index: j });
                }
                row.iter_mut().for_each(|v| *v /= norm);
                *norm_j = norm;
                lower_mat_vec(chol_inv, row, tmp);
                lower_transposed_mat_vec(chol_inv, tmp, sinv_row);
                *q_j = dot(tmp, tmp);
            }
        }
        let rows = wrho_bar
            .chunks_exact_mut(n)
            .zip(wbar.chunks_exact(n).zip(w_norm.iter()))
            .zip(wrho_norm.iter_mut());
        for (j, ((row, (wbar_j, &norm_j)), rho_norm_j)) in rows.enumerate() {
            for (v, wt_row) in row.iter_mut().zip(w_t.chunks_exact(n)) {
                // (W_t W)[i][j] = Σ_k W_t[i][k] W[k][j] = W_t[i] · (‖w_j‖ w̄_j)
                *v = dot(wt_row, wbar_j) * norm_j;
            }
            let norm = libm::sqrt(dot(row, row));
            if !(norm > 0.0 && norm.is_finite()) {
                return Err(Error::ZeroDirection { index: j });
            }
            row.iter_mut().for_each(|v| *v /= norm);
            *rho_norm_j = norm;
        }
        Ok(Directions {
            n,
            wbar,
            w_norm,
            sinv_wbar,
            wbar_sinv_wbar,
            wrho_bar,
            wrho_norm,
        })
    }
}
