//! Distance-based isolation: Mahalanobis distance on primary residuals (§3.1, eq 13–16) and
//! Euclidean distance on transformed residuals (§4.1, eq 32–34).

use super::best_projection;
use crate::linalg::for_each_row_dot;
use crate::{Directions, Frame};

/// Maha-Pr. With `r̄ = r/‖r‖`, precomputed `S_r⁻¹ w̄_j` and `q_j = w̄_jᵀ S_r⁻¹ w̄_j`, the columns
/// `g_j = r̄ ∓ w̄_j` of `G` (eq 13) have
/// `g_jᵀ S_r⁻¹ g_j = r̄ᵀ S_r⁻¹ r̄ ∓ 2 w̄_jᵀ S_r⁻¹ r̄ + q_j` (eq 14), whose smaller sign is
/// `r̄ᵀ S_r⁻¹ r̄ − 2 |w̄_jᵀ S_r⁻¹ r̄| + q_j`. `r̄ᵀ S_r⁻¹ r̄ = ‖L⁻¹ r‖² / ‖r‖²` comes with the
/// frame, so the whole sample costs O(n²) instead of the O(n³) of Table 1.
pub(super) fn primary(
    dirs: &Directions<'_>,
    frame: &Frame<'_>,
    errors: Option<&mut [f64]>,
) -> Option<usize> {
    let r_norm2 = frame.r_norm2;
    if !(r_norm2 > 0.0 && r_norm2.is_finite()) {
        return None;
    }
    let inv_norm = 1.0 / libm::sqrt(r_norm2);
    let quad = frame.r_maha2 / r_norm2;
    let r = frame.residual();
    let mut errors = errors;
    let mut best: Option<(usize, f64)> = None;
    let q = dirs.wbar_sinv_wbar;
    for_each_row_dot(dirs.sinv_wbar, r, |j, dot_j| {
        let cross = dot_j * inv_norm;
        let e2 = quad + q.get(j).copied().unwrap_or(f64::NAN) - 2.0 * cross.abs();
        if let Some(e) = errors.as_deref_mut().and_then(|e| e.get_mut(j)) {
            *e = e2;
        }
        if best.is_none_or(|(_, b)| e2 < b) {
            best = Some((j, e2));
        }
    });
    // Square roots in a second pass, as in `best_projection`.
    if let Some(errors) = errors {
        errors.iter_mut().for_each(|e| *e = libm::sqrt(e.max(0.0)));
    }
    best.map(|(j, _)| j)
}

/// The smaller Maha-Tr distance of sensor j, `√max(0, 2 − 2|t_j|/‖ρ‖)`, from `t_j = w̄_ρjᵀ ρ`.
pub(super) fn transformed_error(t: f64, inv_norm: f64) -> f64 {
    libm::sqrt((2.0 - 2.0 * t.abs() * inv_norm).max(0.0))
}

/// Maha-Tr. `‖ρ̄ ∓ w̄_ρj‖² = 2 ∓ 2 t_j/‖ρ‖` with `t_j = w̄_ρjᵀ ρ` (eq 32–33); the smaller sign is
/// `2 − 2|t_j|/‖ρ‖`, and `i_F = argmax_j |t_j|` (eq 34 with 16).
pub(super) fn transformed(
    dirs: &Directions<'_>,
    frame: &Frame<'_>,
    mut errors: Option<&mut [f64]>,
) -> Option<usize> {
    let rho_norm2 = frame.rho_norm2;
    if !(rho_norm2 > 0.0 && rho_norm2.is_finite()) {
        return None;
    }
    let sensor = best_projection(dirs.wrho_bar, frame.transformed(), errors.as_deref_mut());
    let inv_norm = 1.0 / libm::sqrt(rho_norm2);
    if let Some(errors) = errors {
        errors
            .iter_mut()
            .for_each(|e| *e = transformed_error(*e, inv_norm));
    }
    sensor
}
