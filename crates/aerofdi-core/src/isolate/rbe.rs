//! Reconstruction-based isolation on primary (§3.2, eq 20–22) and transformed (§4.2,
//! eq 36–38) residuals.

use super::best_projection;
use crate::{Frame, Model};

/// RBE-Pr. With `p_i = w̄_iᵀ r`, `f̂_i = p_i / ‖w_i‖` (eq 21) and the reconstruction error is
/// `e_i = √max(0, ‖r‖² − p_i²)` (eq 20), so `i_F = argmax_i |p_i|` (eq 22).
pub(super) fn primary(
    model: &Model<'_>,
    frame: &Frame<'_>,
    errors: Option<&mut [f64]>,
) -> Option<usize> {
    let r_norm2 = frame.r_norm2;
    if !(r_norm2 > 0.0 && r_norm2.is_finite()) {
        return None;
    }
    best_projection(model.wbar, frame.residual(), errors, |p| {
        libm::sqrt((r_norm2 - p * p).max(0.0))
    })
}

/// RBE-Tr. The same on `ρ` and `W_ρ` (eq 36–38), with `t_i = w̄_ρiᵀ ρ`.
pub(super) fn transformed(
    model: &Model<'_>,
    frame: &Frame<'_>,
    errors: Option<&mut [f64]>,
) -> Option<usize> {
    let rho_norm2 = frame.rho_norm2;
    if !(rho_norm2 > 0.0 && rho_norm2.is_finite()) {
        return None;
    }
    best_projection(model.wrho_bar, frame.transformed(), errors, |t| {
        libm::sqrt((rho_norm2 - t * t).max(0.0))
    })
}
