//! Per-sample fault isolation and amplitude estimation by the four methods of §3–4.
//!
//! [`PreparedModel::isolate`] fills one error per sensor — the input of the Bayesian bank before its
//! scaling — and returns the isolated sensor `i_F` with its amplitude estimate `Â`:
//!
//! | method | error `e_i` | `i_F` | `Â` (normalised) |
//! |---|---|---|---|
//! | Maha-Pr | `min(e_i⁺, e_i⁻)`, eq 13–14 | eq 15–16 | `r_{i_F}`, eq 19 |
//! | Maha-Tr | `min(e_ρi⁺, e_ρi⁻)`, eq 32–33 | eq 34, 16 | `r_{i_F}`, eq 35 |
//! | RBE-Pr | `‖r − w_i f̂_i‖`, eq 20–21 | eq 22 | `f̂_{i_F}`, eq 21 (eq 23 read as in docs/method.md) |
//! | RBE-Tr | `‖ρ − w_ρi f̂_i‖`, eq 36–37 | eq 38 | `f̂_{i_F}`, eq 39 |
//!
//! `Â` is also returned de-normalised, `σ_{i_F} Â` (eq 45). Every method is O(n²) per sample.
//!
//! **Ties** go to the lowest sensor index; for the distance methods a sensor's two signed
//! distances are first reduced to their minimum (the same minimum feeds the bank), so eq 15–16
//! is applied as `i_F = argmin_i min(e_i⁺, e_i⁻)`.
//!
//! **Zero residual.** If `‖r‖² = 0` (exactly, or by underflow), no direction is defined: every
//! method returns `None` and fills `errors` with NaN. The transformed methods do the same for
//! `‖ρ‖² = 0`, and all methods do so for a frame that is not [`Validity::Finite`].
//!
//! **Maha-Tr and RBE-Tr isolate the same sensor.** With `t_j = w̄_ρjᵀ ρ`,
//! `‖ρ̄ ∓ w̄_ρj‖² = 2 ∓ 2 t_j/‖ρ‖` (eq 33), whose smaller sign is `2 − 2|t_j|/‖ρ‖`, and
//! `‖ρ − w_ρj f̂_j‖² = ‖ρ‖² − t_j²` (eq 36–37). Both are strictly decreasing in `|t_j|`, i.e. in
//! `|cos(ρ, w_ρj)|`, so both minimisers are `argmax_j |t_j|`. The implementation selects both on
//! the very same computed `|t_j|` with the same tie rule, so the equality also holds in floating
//! point. (RBE-Pr likewise selects on `|w̄_iᵀ r|`; Maha-Pr on the squared distance.)

mod maha;
mod rbe;

use crate::error::check_len;
use crate::linalg::{dot, for_each_row_dot};
use crate::{Directions, Error, Frame, Method, PreparedModel, Validity};

/// The outcome of isolating one sample with one method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isolation {
    /// The isolated sensor `i_F` (0-based).
    pub sensor: usize,
    /// The amplitude estimate in the sensor's unit, `σ_{i_F} Â` (eq 45).
    pub amplitude: f64,
    /// The amplitude estimate `Â` in normalised units.
    pub amplitude_normalised: f64,
}

/// `argmax_j |p_j|` over `p_j = rows_jᵀ v` (strictly greater wins, so the lowest index on ties).
/// If `projections` is given it receives every `p_j`: callers map them to errors in a second,
/// tight pass, where the square roots pipeline instead of stalling the dot products.
fn best_projection(rows: &[f64], v: &[f64], mut projections: Option<&mut [f64]>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for_each_row_dot(rows, v, |j, p| {
        if let Some(slot) = projections.as_deref_mut().and_then(|e| e.get_mut(j)) {
            *slot = p;
        }
        let key = p.abs();
        if best.is_none_or(|(_, b)| key > b) {
            best = Some((j, key));
        }
    });
    best.map(|(j, _)| j)
}

/// Maha-Tr and RBE-Tr from one pass over `t_j = w̄_ρjᵀ ρ`: they isolate the same sensor (module
/// docs) and differ only in how `t_j` becomes an error.
fn transformed_both(
    dirs: &Directions<'_>,
    frame: &Frame<'_>,
    maha_errors: &mut [f64],
    rbe_errors: &mut [f64],
    projections: Option<&mut [f64]>,
) -> Option<usize> {
    let rho_norm2 = frame.rho_norm2;
    if !(rho_norm2 > 0.0 && rho_norm2.is_finite()) {
        return None;
    }
    let sensor = best_projection(dirs.wrho_bar, frame.transformed(), Some(&mut *maha_errors));
    if let Some(out) = projections {
        out.copy_from_slice(maha_errors);
    }
    let inv_norm = 1.0 / libm::sqrt(rho_norm2);
    for (m, r) in maha_errors.iter_mut().zip(rbe_errors.iter_mut()) {
        let t = *m;
        *r = rbe::error(t, rho_norm2);
        *m = maha::transformed_error(t, inv_norm);
    }
    sensor
}

impl PreparedModel<'_> {
    /// Isolates the sample loaded in `frame` with `method`, filling `errors` (n) with one error
    /// per sensor (see the module docs). Returns `None` when no direction is defined.
    pub fn isolate(
        &self,
        method: Method,
        frame: &Frame<'_>,
        errors: &mut [f64],
    ) -> Result<Option<Isolation>, Error> {
        self.isolate_with(method, frame, &self.directions(), errors)
    }

    /// [`PreparedModel::isolate`] along the fault directions `directions` instead of the model's
    /// constant ones: per-sample directions from [`PreparedModel::derive_directions`] (e.g. the
    /// Jacobian of a nonlinear residual), or [`PreparedModel::directions`], which gives exactly
    /// [`PreparedModel::isolate`]. The amplitude estimates follow eq 19, 21, 35 and 37 along them.
    pub fn isolate_with(
        &self,
        method: Method,
        frame: &Frame<'_>,
        directions: &Directions<'_>,
        errors: &mut [f64],
    ) -> Result<Option<Isolation>, Error> {
        check_len("errors", errors, self.n)?;
        let isolation = self.run(method, frame, directions, Some(&mut *errors))?;
        if isolation.is_none() {
            errors.fill(f64::NAN);
        }
        Ok(isolation)
    }

    /// [`PreparedModel::isolate`] without the per-sensor errors: only `i_F` and `Â`, which saves the n
    /// square roots (all that a campaign counting correct isolations needs).
    pub fn isolation(&self, method: Method, frame: &Frame<'_>) -> Result<Option<Isolation>, Error> {
        self.run(method, frame, &self.directions(), None)
    }

    /// All four methods at once, in the order of [`Method::ALL`]: `errors` (4n) receives the
    /// errors of method `k` in `errors[k·n..(k+1)·n]`, exactly as [`PreparedModel::isolate`] gives them.
    /// Maha-Tr and RBE-Tr share their projections, so this is cheaper than four calls.
    pub fn isolate_all(
        &self,
        frame: &Frame<'_>,
        errors: &mut [f64],
    ) -> Result<[Option<Isolation>; Method::COUNT], Error> {
        self.isolate_all_projecting(frame, errors, None)
    }

    /// [`PreparedModel::isolate_all`], also writing the whitened projections `t_j = w̄_ρjᵀ ρ` (n) that
    /// Maha-Tr and RBE-Tr share into `projections` (left untouched when `‖ρ‖` is zero or not
    /// finite): the directional detector's input at no extra cost.
    pub(crate) fn isolate_all_projecting(
        &self,
        frame: &Frame<'_>,
        errors: &mut [f64],
        projections: Option<&mut [f64]>,
    ) -> Result<[Option<Isolation>; Method::COUNT], Error> {
        self.check_frame(frame)?;
        let n = self.n;
        check_len("errors", errors, Method::COUNT * n)?;
        if let Some(p) = projections.as_deref() {
            check_len("projections", p, n)?;
        }
        let (maha_pr, rest) = errors.split_at_mut(n);
        let (maha_tr, rest) = rest.split_at_mut(n);
        let (rbe_pr, rbe_tr) = rest.split_at_mut(n);
        let dirs = self.directions();
        let sensors = if frame.validity == Validity::Finite {
            let tr = transformed_both(&dirs, frame, maha_tr, rbe_tr, projections);
            [
                maha::primary(&dirs, frame, Some(&mut *maha_pr)),
                tr,
                rbe::primary(&dirs, frame, Some(&mut *rbe_pr)),
                tr,
            ]
        } else {
            [None; Method::COUNT]
        };
        let mut out = [None; Method::COUNT];
        for (((method, sensor), slot), errors) in Method::ALL
            .into_iter()
            .zip(sensors)
            .zip(&mut out)
            .zip(errors.chunks_exact_mut(n))
        {
            *slot = sensor.and_then(|i| self.estimate(method, frame, &dirs, i));
            if slot.is_none() {
                errors.fill(f64::NAN);
            }
        }
        Ok(out)
    }

    /// [`PreparedModel::isolate_all_projecting`] for `method` alone (the transformed projections are
    /// always computed): the other methods' isolations are `None` and their errors untouched.
    pub(crate) fn isolate_one_projecting(
        &self,
        method: Method,
        frame: &Frame<'_>,
        errors: &mut [f64],
        projections: &mut [f64],
    ) -> Result<[Option<Isolation>; Method::COUNT], Error> {
        self.check_frame(frame)?;
        let n = self.n;
        check_len("errors", errors, Method::COUNT * n)?;
        check_len("projections", projections, n)?;
        let (maha_pr, rest) = errors.split_at_mut(n);
        let (maha_tr, rest) = rest.split_at_mut(n);
        let (rbe_pr, rbe_tr) = rest.split_at_mut(n);
        let mut out = [None; Method::COUNT];
        let dirs = self.directions();
        if frame.validity == Validity::Finite {
            let tr = transformed_both(&dirs, frame, maha_tr, rbe_tr, Some(projections));
            let sensor = match method {
                Method::MahaPr => maha::primary(&dirs, frame, Some(&mut *maha_pr)),
                Method::RbePr => rbe::primary(&dirs, frame, Some(&mut *rbe_pr)),
                Method::MahaTr | Method::RbeTr => tr,
            };
            out[method.index()] = sensor.and_then(|i| self.estimate(method, frame, &dirs, i));
        }
        if out[method.index()].is_none() {
            let chosen = [maha_pr, maha_tr, rbe_pr, rbe_tr];
            if let Some(e) = chosen.into_iter().nth(method.index()) {
                e.fill(f64::NAN);
            }
        }
        Ok(out)
    }

    fn run(
        &self,
        method: Method,
        frame: &Frame<'_>,
        dirs: &Directions<'_>,
        errors: Option<&mut [f64]>,
    ) -> Result<Option<Isolation>, Error> {
        self.check_frame(frame)?;
        if dirs.n != self.n {
            return Err(Error::Length {
                what: "directions",
                expected: Directions::storage_len(self.n),
                found: Directions::storage_len(dirs.n),
            });
        }
        let sensor = match (frame.validity, method) {
            (Validity::NonFinite, _) => None,
            (Validity::Finite, Method::MahaPr) => maha::primary(dirs, frame, errors),
            (Validity::Finite, Method::MahaTr) => maha::transformed(dirs, frame, errors),
            (Validity::Finite, Method::RbePr) => rbe::primary(dirs, frame, errors),
            (Validity::Finite, Method::RbeTr) => rbe::transformed(dirs, frame, errors),
        };
        Ok(sensor.and_then(|i| self.estimate(method, frame, dirs, i)))
    }

    /// The amplitude estimate that `method` gives for `sensor` on the sample in `frame`
    /// (as if `sensor` had been isolated): `r_i` for the distance methods, `f̂_i` (eq 21 / 37)
    /// for the reconstruction methods. `None` for an unusable frame or an out-of-range sensor.
    pub fn amplitude(&self, method: Method, frame: &Frame<'_>, sensor: usize) -> Option<Isolation> {
        if frame.n != self.n || frame.validity != Validity::Finite {
            return None;
        }
        self.estimate(method, frame, &self.directions(), sensor)
    }

    fn estimate(
        &self,
        method: Method,
        frame: &Frame<'_>,
        dirs: &Directions<'_>,
        sensor: usize,
    ) -> Option<Isolation> {
        let n = self.n;
        let row = sensor.checked_mul(n)?..sensor.checked_add(1)?.checked_mul(n)?;
        let a = match method {
            // Eq 19 / 35: W_ii = 1, so the i-th primary residual estimates the fault.
            Method::MahaPr | Method::MahaTr => *frame.residual().get(sensor)?,
            // Eq 21: f̂_i = w_iᵀ r / w_iᵀ w_i = w̄_iᵀ r / ‖w_i‖.
            Method::RbePr => {
                dot(dirs.wbar.get(row)?, frame.residual()) / dirs.w_norm.get(sensor)?
            }
            // Eq 37: f̂_i = w_ρiᵀ ρ / w_ρiᵀ w_ρi = w̄_ρiᵀ ρ / ‖w_ρi‖.
            Method::RbeTr => {
                dot(dirs.wrho_bar.get(row)?, frame.transformed()) / dirs.wrho_norm.get(sensor)?
            }
        };
        Some(Isolation {
            sensor,
            amplitude: a * self.std_x.get(sensor)?,
            amplitude_normalised: a,
        })
    }
}
