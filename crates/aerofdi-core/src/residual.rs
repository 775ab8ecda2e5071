//! Per-sample residuals: z-scoring (eq 44), the primary residual `r = W x − W_u u` (eq 6) and
//! the transformed residual `ρ = W_t r` (eq 25), computed into a caller-owned [`Frame`].

use crate::error::check_len;
use crate::linalg::{dot, lower_mat_vec, mat_vec, mat_vec_sub};
use crate::{Error, PreparedModel};

/// Largest `|z|` of a z-scored value (eq 44): a finite reading farther than this many standard
/// deviations from its mean is taken as this far. Such a reading is a fault by any measure, and
/// the clamp keeps `‖r‖²` finite, so that it is detected and isolated instead of overflowing
/// into a skipped sample (its amplitude estimate then saturates near `10¹² σ`).
pub const MAX_STANDARD_SCORE: f64 = 1e12;

/// Whether a loaded sample can be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Validity {
    /// All inputs and residual norms are finite.
    Finite,
    /// An input is NaN/infinite, or a residual norm overflowed: the sample must be skipped.
    /// The frame's residuals are then unspecified and every isolator returns `None`.
    NonFinite,
}

/// Per-sample workspace: `r`, `ρ` and their norms, in a caller-owned buffer of
/// [`Frame::len`]`(n, m)` values. Filled by [`PreparedModel::load`] or [`PreparedModel::load_residual`].
#[derive(Debug)]
pub struct Frame<'w> {
    pub(crate) n: usize,
    pub(crate) m: usize,
    /// z-scored sensors (n) then inputs (m).
    pub(crate) z: &'w mut [f64],
    pub(crate) r: &'w mut [f64],
    pub(crate) rho: &'w mut [f64],
    /// `y = L⁻¹ r` with `S_r = L Lᵀ`.
    pub(crate) y: &'w mut [f64],
    pub(crate) r_norm2: f64,
    pub(crate) rho_norm2: f64,
    /// `rᵀ S_r⁻¹ r = ‖y‖²`.
    pub(crate) r_maha2: f64,
    pub(crate) validity: Validity,
}

impl<'w> Frame<'w> {
    /// Number of `f64` a frame needs: `4n + m` (saturating).
    pub const fn len(n: usize, m: usize) -> usize {
        n.saturating_mul(4).saturating_add(m)
    }

    /// A frame for `n` sensors and `m` inputs over `buf` (length [`Frame::len`]`(n, m)`).
    pub fn new(n: usize, m: usize, buf: &'w mut [f64]) -> Result<Self, Error> {
        check_len("frame buffer", buf, Self::len(n, m))?;
        let (z, rest) = buf.split_at_mut(n + m);
        let (r, rest) = rest.split_at_mut(n);
        let (rho, y) = rest.split_at_mut(n);
        Ok(Frame {
            n,
            m,
            z,
            r,
            rho,
            y,
            r_norm2: f64::NAN,
            rho_norm2: f64::NAN,
            r_maha2: f64::NAN,
            validity: Validity::NonFinite,
        })
    }

    /// The primary residual `r` (eq 6), normalised units.
    pub fn residual(&self) -> &[f64] {
        self.r
    }

    /// The transformed residual `ρ = W_t r` (eq 25).
    pub fn transformed(&self) -> &[f64] {
        self.rho
    }

    /// `‖r‖²`, the squared norm of the primary residual (the `‖r‖` of `r̄ = r/‖r‖`, eq 13, and of eq 20).
    pub fn residual_norm2(&self) -> f64 {
        self.r_norm2
    }

    /// `‖ρ‖²`, the detection statistic (χ²-like with `n` degrees of freedom since `S_ρ = I`, eq 30).
    pub fn statistic(&self) -> f64 {
        self.rho_norm2
    }

    /// `rᵀ S_r⁻¹ r`, the squared Mahalanobis norm of the primary residual.
    pub fn mahalanobis2(&self) -> f64 {
        self.r_maha2
    }

    /// Whether the last loaded sample is usable.
    pub fn validity(&self) -> Validity {
        self.validity
    }
}

impl PreparedModel<'_> {
    pub(crate) fn check_frame(&self, frame: &Frame<'_>) -> Result<(), Error> {
        if frame.n == self.n && frame.m == self.m {
            Ok(())
        } else {
            Err(Error::Length {
                what: "frame",
                expected: Frame::len(self.n, self.m),
                found: Frame::len(frame.n, frame.m),
            })
        }
    }

    /// The first half of [`PreparedModel::load`]: z-scoring and `r` only, so that the monitor can
    /// correct `r` (bias, reconstruction) before [`PreparedModel::finish`] computes `ρ` and the norms.
    /// The frame stays [`Validity::NonFinite`] until then.
    pub(crate) fn load_primary(
        &self,
        frame: &mut Frame<'_>,
        x_raw: &[f64],
        u_raw: &[f64],
    ) -> Result<Validity, Error> {
        self.check_frame(frame)?;
        check_len("x_raw", x_raw, self.n)?;
        check_len("u_raw", u_raw, self.m)?;
        frame.validity = Validity::NonFinite;
        if !x_raw.iter().chain(u_raw).all(|v| v.is_finite()) {
            return Ok(Validity::NonFinite);
        }
        let (xz, uz) = frame.z.split_at_mut(self.n);
        for (((z, raw), mu), inv) in xz
            .iter_mut()
            .zip(x_raw)
            .zip(self.mean_x)
            .zip(self.inv_std_x)
        {
            *z = ((raw - mu) * inv).clamp(-MAX_STANDARD_SCORE, MAX_STANDARD_SCORE);
        }
        for (((z, raw), mu), inv) in uz
            .iter_mut()
            .zip(u_raw)
            .zip(self.mean_u)
            .zip(self.inv_std_u)
        {
            *z = ((raw - mu) * inv).clamp(-MAX_STANDARD_SCORE, MAX_STANDARD_SCORE);
        }
        mat_vec(self.w, xz, frame.r);
        mat_vec_sub(self.wu, uz, frame.r);
        Ok(Validity::Finite)
    }

    /// Loads a raw sample: z-scores `x_raw` (n) and `u_raw` (m) with eq 44, then computes
    /// `r = W x − W_u u` (eq 6), `ρ = W_t r` (eq 25) and their norms. O(n² + nm).
    ///
    /// Wrong lengths are an error; non-finite values are not: they give
    /// [`Validity::NonFinite`] and leave no usable residual.
    pub fn load(
        &self,
        frame: &mut Frame<'_>,
        x_raw: &[f64],
        u_raw: &[f64],
    ) -> Result<Validity, Error> {
        match self.load_primary(frame, x_raw, u_raw)? {
            Validity::Finite => Ok(self.finish(frame)),
            Validity::NonFinite => Ok(Validity::NonFinite),
        }
    }

    /// Loads a primary residual `r` (n, normalised units) directly, e.g. `r₀ + a·w_i` in a fault
    /// campaign, and computes `ρ` and the norms. O(n²).
    pub fn load_residual(&self, frame: &mut Frame<'_>, r: &[f64]) -> Result<Validity, Error> {
        self.check_frame(frame)?;
        check_len("r", r, self.n)?;
        frame.validity = Validity::NonFinite;
        if !r.iter().all(|v| v.is_finite()) {
            return Ok(Validity::NonFinite);
        }
        frame.r.copy_from_slice(r);
        Ok(self.finish(frame))
    }

    /// `ρ = W_t r` (eq 25), `y = L⁻¹ r` and the norms of the `r` in `frame`; O(1.5 n²).
    pub(crate) fn finish(&self, frame: &mut Frame<'_>) -> Validity {
        mat_vec(self.w_t, frame.r, frame.rho);
        lower_mat_vec(self.chol_inv, frame.r, frame.y);
        frame.r_norm2 = dot(frame.r, frame.r);
        frame.rho_norm2 = dot(frame.rho, frame.rho);
        frame.r_maha2 = dot(frame.y, frame.y);
        frame.validity = if frame.r_norm2.is_finite()
            && frame.rho_norm2.is_finite()
            && frame.r_maha2.is_finite()
        {
            Validity::Finite
        } else {
            Validity::NonFinite
        };
        frame.validity
    }
}
