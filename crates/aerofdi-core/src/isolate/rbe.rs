//! Reconstruction-based isolation on primary (§3.2, eq 20–22) and transformed (§4.2,
//! eq 36–38) residuals.

use super::best_projection;
use crate::{Directions, Frame};

/// The reconstruction error `‖v − w f̂‖ = √max(0, ‖v‖² − p²)` for the projection `p = w̄ᵀv`
/// (eq 20 with eq 21, or eq 36 with eq 37).
pub(super) fn error(p: f64, norm2: f64) -> f64 {
    libm::sqrt((norm2 - p * p).max(0.0))
}

/// RBE-Pr. With `p_i = w̄_iᵀ r`, `f̂_i = p_i / ‖w_i‖` (eq 21) and the reconstruction error is
/// `e_i = √max(0, ‖r‖² − p_i²)` (eq 20), so `i_F = argmax_i |p_i|` (eq 22).
pub(super) fn primary(
    dirs: &Directions<'_>,
    frame: &Frame<'_>,
    errors: Option<&mut [f64]>,
) -> Option<usize> {
    reconstruct(dirs.wbar, frame.residual(), frame.r_norm2, errors)
}

/// RBE-Tr. The same on `ρ` and `W_ρ` (eq 36–38), with `t_i = w̄_ρiᵀ ρ`.
pub(super) fn transformed(
    dirs: &Directions<'_>,
    frame: &Frame<'_>,
    errors: Option<&mut [f64]>,
) -> Option<usize> {
    reconstruct(dirs.wrho_bar, frame.transformed(), frame.rho_norm2, errors)
}

fn reconstruct(
    directions: &[f64],
    v: &[f64],
    norm2: f64,
    mut errors: Option<&mut [f64]>,
) -> Option<usize> {
    if !(norm2 > 0.0 && norm2.is_finite()) {
        return None;
    }
    let sensor = best_projection(directions, v, errors.as_deref_mut());
    if let Some(errors) = errors {
        errors.iter_mut().for_each(|e| *e = error(*e, norm2));
    }
    sensor
}
