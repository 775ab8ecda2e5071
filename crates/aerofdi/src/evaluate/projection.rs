//! The projection fast path of the offline campaign (docs/method.md, "Evaluation").
//!
//! A step of normalised size `a` on sensor `i` gives `r = r₀ + a·w_i` and `ρ = ρ₀ + a·w_ρi`
//! (eq 6, 25–26). Every quantity the four isolators compare is linear or quadratic in `a`:
//!
//! * RBE-Pr (eq 20–22): `p_j = w̄_jᵀ r = w̄_jᵀ r₀ + a·w̄_jᵀ w_i`;
//! * Maha-Tr and RBE-Tr (eq 32–38): `t_j = w̄_ρjᵀ ρ = w̄_ρjᵀ ρ₀ + a·w̄_ρjᵀ w_ρi`;
//! * Maha-Pr (eq 13–16): `c_j = (S_r⁻¹ w̄_j)ᵀ r = c_j⁰ + a·(S_r⁻¹ w̄_j)ᵀ w_i`, with
//!   `‖r‖² = ‖r₀‖² + 2a·w_iᵀ r₀ + a²‖w_i‖²` and `rᵀS_r⁻¹r = r₀ᵀS_r⁻¹r₀ + 2a·w_iᵀS_r⁻¹r₀ + a²·w_iᵀS_r⁻¹w_i`.
//!
//! **Linear models only.** The identity `r = r₀ + a·w_i` with a constant `w_i` (a column of `W`)
//! holds because the residual is linear in the sensors (eq 6). Where it is not (derived signals,
//! issue L), the direction of a fault depends on the sample and on `a`, and a campaign must load
//! each faulty sample through the core (`PreparedModel::load`, with per-sample directions from
//! `PreparedModel::derive_directions`) instead of this shortcut.
//!
//! Nothing of the model is derived here: [`Projector::new`] takes the core's prepared model and
//! reads its directions (`PreparedModel::directions`: `w̄_j`, `w̄_ρj`, `S_r⁻¹ w̄_j`, `q_j` and the
//! norms), adding only their cross-products for a step on each sensor (`g`, the campaign's own).
//! [`Projections::push`] takes `r₀`, `ρ₀` and the three norms from the core's frame and adds the
//! projections `p⁰`, `t⁰`, `c⁰` (O(n²) per sample), and [`Projector::isolate`] decides one
//! `(i, a)` for all four methods in O(n), with the same decision rules as
//! `aerofdi_core::PreparedModel::isolate` (ties to the lowest index; `None` when `‖r‖² = 0` or
//! `‖ρ‖² = 0`): Maha-Pr is `argmin_j q_j − 2|c_j|/‖r‖` (the core's `e_j²` minus a term common to
//! all `j`), RBE-Pr `argmax_j |p_j|`, Maha-Tr and RBE-Tr `argmax_j |t_j|`. `Projector::score`,
//! the campaign's kernel, evaluates the same expressions for all the amplitudes of a sensor at
//! once and only asks whether the faulty sensor wins, so its counts are exactly those of
//! [`Projector::isolate`] (the benchmark and the numpy baseline agree on them).
//!
//! **Agreement with the core.** Both use the same prepared quantities, but in a different order of
//! floating-point operations (`w̄ᵀ(r₀ + a w_i)` against `w̄ᵀr₀ + a·w̄ᵀw_i`), so the scores differ by a
//! few ulps and the decisions can differ only where two sensors' scores are equal to within that
//! rounding (an exact tie, in real data practically never). The tests check exact agreement of the
//! decisions away from such near-ties and count them.

use aerofdi_core::{Directions, Frame, Method, PreparedModel, Validity};
use multiversion::multiversion;

use crate::error::{Error, EvaluateErrorKind, ModelErrorKind, Result};

/// The cross-products of the fault directions that the linear shortcut needs, on top of the
/// core's prepared model (whose directions, `S_r⁻¹ w̄_j` and norms it reads: it derives nothing
/// of the model itself). O(n³), once.
#[derive(Debug, Clone)]
pub struct Projector<'s> {
    core: PreparedModel<'s>,
    dirs: Directions<'s>,
    n: usize,
    /// Row `i`, entry `j`: `w̄_jᵀ w_i` (RBE-Pr), `w̄_ρjᵀ w_ρi` (transformed), `(S_r⁻¹ w̄_j)ᵀ w_i`
    /// (Maha-Pr): how a step on sensor `i` moves the projections on direction `j`.
    g_pr: Vec<f64>,
    g_tr: Vec<f64>,
    g_mp: Vec<f64>,
    /// `‖w_i‖²`, `w_iᵀ S_r⁻¹ w_i`, `‖w_ρi‖²`.
    ww: Vec<f64>,
    wsw: Vec<f64>,
    wrwr: Vec<f64>,
}

/// The per-sample projections of the residuals of a set of samples, row-major `samples × n`
/// (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Projections {
    n: usize,
    r0: Vec<f64>,
    p0: Vec<f64>,
    t0: Vec<f64>,
    c0: Vec<f64>,
    /// `‖r₀‖²`, `‖ρ₀‖²`, `r₀ᵀ S_r⁻¹ r₀`.
    r_norm2: Vec<f64>,
    rho_norm2: Vec<f64>,
    maha2: Vec<f64>,
}

/// The decisions of the four methods on one sample, in `Method::ALL` order: the isolated sensor
/// and the normalised amplitude estimate `Â` (de-normalise with σ, eq 45).
pub type Decisions = [Option<(usize, f64)>; Method::COUNT];

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

impl<'s> Projector<'s> {
    /// The projector of a model prepared by the core (`aerofdi_core::PreparedModel::new`): its
    /// constant directions `w̄_j`, `w̄_ρj`, `S_r⁻¹ w̄_j`, `q_j = w̄_jᵀ S_r⁻¹ w̄_j` and norms
    /// (`PreparedModel::directions`, eq 13–39), and their cross-products for a step on each
    /// sensor (O(n³)).
    pub fn new(core: &PreparedModel<'s>) -> Projector<'s> {
        let n = core.n();
        let dirs = core.directions();
        let (wbar, sinv_wbar, wrho_bar) = (dirs.wbar(), dirs.sinv_wbar(), dirs.wrho_bar());
        let (w_norm, wrho_norm, q) = (dirs.w_norm(), dirs.wrho_norm(), dirs.wbar_sinv_wbar());
        let rows = |m: &'s [f64]| m.chunks_exact(n);
        let mut g_pr = Vec::with_capacity(n * n);
        let mut g_tr = Vec::with_capacity(n * n);
        let mut g_mp = Vec::with_capacity(n * n);
        for ((wi, wri), (&wn, &wrn)) in rows(wbar)
            .zip(rows(wrho_bar))
            .zip(w_norm.iter().zip(wrho_norm))
        {
            for ((wj, wrj), sj) in rows(wbar).zip(rows(wrho_bar)).zip(rows(sinv_wbar)) {
                g_pr.push(dot(wj, wi) * wn);
                g_tr.push(dot(wrj, wri) * wrn);
                g_mp.push(dot(sj, wi) * wn);
            }
        }
        let ww: Vec<f64> = w_norm.iter().map(|w| w * w).collect();
        let wsw = q.iter().zip(&ww).map(|(q, ww)| q * ww).collect();
        let wrwr = wrho_norm.iter().map(|w| w * w).collect();
        Projector {
            core: *core,
            dirs,
            n,
            g_pr,
            g_tr,
            g_mp,
            ww,
            wsw,
            wrwr,
        }
    }

    /// `W[j][i]`: entry `j` of the fault direction `w_i` (eq 6), the step's part of `r_j`.
    #[inline]
    fn w(&self, j: usize, i: usize) -> f64 {
        self.core.w()[j * self.n + i]
    }

    /// Number of sensors.
    pub fn n(&self) -> usize {
        self.n
    }

    /// σ_x, the de-normalisation of eq 45.
    pub fn std_x(&self) -> &'s [f64] {
        self.core.std_x()
    }

    /// Empty projections with room for `samples` samples.
    pub fn projections(&self, samples: usize) -> Projections {
        let n = self.n;
        Projections {
            n,
            r0: Vec::with_capacity(samples * n),
            p0: Vec::with_capacity(samples * n),
            t0: Vec::with_capacity(samples * n),
            c0: Vec::with_capacity(samples * n),
            r_norm2: Vec::with_capacity(samples),
            rho_norm2: Vec::with_capacity(samples),
            maha2: Vec::with_capacity(samples),
        }
    }

    /// The four decisions for a step of normalised size `a` on sensor `i`, on sample `s` of
    /// `proj`. O(n). All `None` when `i` or `s` is out of range.
    #[inline]
    pub fn isolate(&self, proj: &Projections, s: usize, i: usize, a: f64) -> Decisions {
        let n = self.n;
        if i >= n || s >= proj.len() || proj.n != n {
            return [None; Method::COUNT];
        }
        let row = s * n..(s + 1) * n;
        let gi = i * n..(i + 1) * n;
        let (r0, p0, t0, c0) = (
            &proj.r0[row.clone()],
            &proj.p0[row.clone()],
            &proj.t0[row.clone()],
            &proj.c0[row],
        );
        let (g_pr, g_tr, g_mp) = (
            &self.g_pr[gi.clone()],
            &self.g_tr[gi.clone()],
            &self.g_mp[gi],
        );
        let (w_norm, wrho_norm) = (self.dirs.w_norm(), self.dirs.wrho_norm());
        let mut out: Decisions = [None; Method::COUNT];
        let r_norm2 = proj.r_norm2[s] + a * (2.0 * w_norm[i] * p0[i] + a * self.ww[i]);
        let maha2 = proj.maha2[s] + a * (2.0 * w_norm[i] * c0[i] + a * self.wsw[i]);
        let rho_norm2 = proj.rho_norm2[s] + a * (2.0 * wrho_norm[i] * t0[i] + a * self.wrwr[i]);
        // As the core's `Validity`: any non-finite norm makes the sample unusable.
        if !(r_norm2.is_finite() && maha2.is_finite() && rho_norm2.is_finite()) {
            return out;
        }
        if r_norm2 > 0.0 {
            // RBE-Pr: argmax |p_j|, Â = p_iF / ‖w_iF‖ (eq 21).
            let (j, p) = argmax_abs(p0, g_pr, a);
            out[2] = Some((j, p / w_norm[j]));
            // Maha-Pr: argmin q_j − 2|c_j|/‖r‖, Â = r_iF (eq 19).
            let inv = 1.0 / r_norm2.sqrt();
            let mut best = (0usize, f64::INFINITY);
            let q = self.dirs.wbar_sinv_wbar();
            for (j, ((&c, &g), &q)) in c0.iter().zip(g_mp).zip(q).enumerate() {
                let key = q - 2.0 * (c + a * g).abs() * inv;
                if key < best.1 {
                    best = (j, key);
                }
            }
            out[0] = Some((best.0, r0[best.0] + a * self.w(best.0, i)));
        }
        if rho_norm2 > 0.0 {
            let (j, t) = argmax_abs(t0, g_tr, a);
            // Maha-Tr: Â = r_iF (eq 35); RBE-Tr: Â = t_iF / ‖w_ρiF‖ (eq 37, 39).
            out[1] = Some((j, r0[j] + a * self.w(j, i)));
            out[3] = Some((j, t / wrho_norm[j]));
        }
        out
    }
}

/// Correct isolations and the sum of `|Â − A|/|A|` over them (0 for `A = 0`), for one method and
/// amplitude.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Tally {
    pub(crate) isolated: usize,
    pub(crate) error_sum: f64,
}

/// Per-task scratch of [`Projector::score`]: one value per amplitude, allocated once per task.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    a: Vec<f64>,
    inv: Vec<f64>,
    valid_pr: Vec<bool>,
    valid_tr: Vec<bool>,
    target_p: Vec<f64>,
    target_t: Vec<f64>,
    target_m: Vec<f64>,
    win_p: Vec<bool>,
    win_t: Vec<bool>,
    win_m: Vec<bool>,
}

impl Scratch {
    fn resize(&mut self, len: usize) {
        for v in [
            &mut self.a,
            &mut self.inv,
            &mut self.target_p,
            &mut self.target_t,
            &mut self.target_m,
        ] {
            v.resize(len, 0.0);
        }
        for v in [
            &mut self.valid_pr,
            &mut self.valid_tr,
            &mut self.win_p,
            &mut self.win_t,
            &mut self.win_m,
        ] {
            v.resize(len, false);
        }
    }
}

/// The loops of [`Projector::score`], compiled for AVX-512 (8 amplitudes per instruction), AVX2
/// (4) and the baseline (2), the best one the CPU has chosen at run time by `multiversion`'s safe
/// dispatch (its AVX-512 version needs the Ice Lake feature set: `multiversion` avoids AVX-512 on
/// older CPUs, which slow down for it). Rust never fuses `a * b + c` into an FMA, so every
/// version gives the same bits as the portable build.
#[multiversion(targets("x86_64+avx512f", "x86_64+avx2"))]
fn score_kernel(
    projector: &Projector<'_>,
    proj: &Projections,
    samples: std::ops::Range<usize>,
    i: usize,
    amps: &[f64],
    scratch: &mut Scratch,
    tally: &mut [Tally],
) {
    projector.score_portable(proj, samples, i, amps, scratch, tally);
}

impl Projector<'_> {
    /// Scores a step on sensor `i` for every amplitude of `amps` (sensor's unit) on the samples
    /// `samples` of `proj`, adding to `tally[k * Method::COUNT + method]`. The decisions are those of
    /// [`Projector::isolate`], computed with the very same expressions, but with the amplitudes
    /// in the innermost loop (so that it vectorises) and only asking whether sensor `i` wins:
    /// with ties to the lowest index, `i` wins an argmax iff every `j < i` scores strictly less
    /// and every `j > i` no more (and the reverse for Maha-Pr's argmin). O(n) per amplitude.
    pub(crate) fn score(
        &self,
        proj: &Projections,
        samples: std::ops::Range<usize>,
        i: usize,
        amps: &[f64],
        scratch: &mut Scratch,
        tally: &mut [Tally],
    ) -> Result<()> {
        let len = amps.len();
        if i >= self.n
            || proj.n != self.n
            || tally.len() != len * Method::COUNT
            || samples.end > proj.len()
        {
            return Err(Error::evaluate(EvaluateErrorKind::ScoringShape {
                sensor: i,
                n: self.n,
                samples,
                projections: proj.len(),
                amplitudes: len,
                tallies: tally.len(),
            }));
        }
        score_kernel(self, proj, samples, i, amps, scratch, tally);
        Ok(())
    }

    #[inline(always)]
    fn score_portable(
        &self,
        proj: &Projections,
        samples: std::ops::Range<usize>,
        i: usize,
        amps: &[f64],
        scratch: &mut Scratch,
        tally: &mut [Tally],
    ) {
        // The sizes were checked by `score`.
        let n = self.n;
        let len = amps.len();
        scratch.resize(len);
        let sigma = self.core.std_x()[i];
        for (a, amp) in scratch.a.iter_mut().zip(amps) {
            *a = amp / sigma;
        }
        let gi = i * n..(i + 1) * n;
        let (g_pr, g_tr, g_mp) = (
            &self.g_pr[gi.clone()],
            &self.g_tr[gi.clone()],
            &self.g_mp[gi],
        );
        let (wn, wrn, q) = (
            self.dirs.w_norm()[i],
            self.dirs.wrho_norm()[i],
            self.dirs.wbar_sinv_wbar(),
        );
        for s in samples {
            let row = s * n..(s + 1) * n;
            let (r0, p0, t0, c0) = (
                &proj.r0[row.clone()],
                &proj.p0[row.clone()],
                &proj.t0[row.clone()],
                &proj.c0[row],
            );
            let Scratch {
                a,
                inv,
                valid_pr,
                valid_tr,
                target_p,
                target_t,
                target_m,
                win_p,
                win_t,
                win_m,
            } = &mut *scratch;
            let (r_n2, m_n2, rho_n2) = (proj.r_norm2[s], proj.maha2[s], proj.rho_norm2[s]);
            let (p_i, t_i, c_i) = (p0[i], t0[i], c0[i]);
            let (lin_r, lin_m, lin_t) = (2.0 * wn * p_i, 2.0 * wn * c_i, 2.0 * wrn * t_i);
            let (ww, wsw, wrwr, q_i) = (self.ww[i], self.wsw[i], self.wrwr[i], q[i]);
            let (gp, gt, gm) = (g_pr[i], g_tr[i], g_mp[i]);
            let lanes = a
                .iter()
                .zip(inv.iter_mut())
                .zip(valid_pr.iter_mut().zip(valid_tr.iter_mut()))
                .zip(
                    target_p
                        .iter_mut()
                        .zip(target_t.iter_mut())
                        .zip(target_m.iter_mut()),
                )
                .zip(win_p.iter_mut().zip(win_t.iter_mut()).zip(win_m.iter_mut()));
            for ((((&a, inv), (vpr, vtr)), ((tp, tt), tm)), ((wp, wt), wm)) in lanes {
                let r_norm2 = r_n2 + a * (lin_r + a * ww);
                let maha2 = m_n2 + a * (lin_m + a * wsw);
                let rho_norm2 = rho_n2 + a * (lin_t + a * wrwr);
                let finite = r_norm2.is_finite() & maha2.is_finite() & rho_norm2.is_finite();
                *vpr = finite & (r_norm2 > 0.0);
                *vtr = finite & (rho_norm2 > 0.0);
                *inv = 1.0 / r_norm2.sqrt();
                *tp = (p_i + a * gp).abs();
                *tt = (t_i + a * gt).abs();
                *tm = q_i - 2.0 * (c_i + a * gm).abs() * *inv;
                *wp = true;
                *wt = true;
                *wm = true;
            }
            for j in (0..n).filter(|&j| j != i) {
                let (x_p, d_p, x_t, d_t, x_c, d_c, q_j) =
                    (p0[j], g_pr[j], t0[j], g_tr[j], c0[j], g_mp[j], q[j]);
                let lanes = a
                    .iter()
                    .zip(inv.iter())
                    .zip(target_p.iter().zip(target_t.iter()).zip(target_m.iter()))
                    .zip(win_p.iter_mut().zip(win_t.iter_mut()).zip(win_m.iter_mut()));
                if j < i {
                    for (((&a, &inv), ((&tp, &tt), &tm)), ((wp, wt), wm)) in lanes {
                        *wp &= (x_p + a * d_p).abs() < tp;
                        *wt &= (x_t + a * d_t).abs() < tt;
                        *wm &= q_j - 2.0 * (x_c + a * d_c).abs() * inv > tm;
                    }
                } else {
                    for (((&a, &inv), ((&tp, &tt), &tm)), ((wp, wt), wm)) in lanes {
                        *wp &= (x_p + a * d_p).abs() <= tp;
                        *wt &= (x_t + a * d_t).abs() <= tt;
                        *wm &= q_j - 2.0 * (x_c + a * d_c).abs() * inv >= tm;
                    }
                }
            }
            for (k, &amp) in amps.iter().enumerate() {
                let a = a[k];
                // Â of sensor i (W_ii = 1): r_i, r_i, p_i/‖w_i‖, t_i/‖w_ρi‖ (eq 19, 35, 21, 37).
                let r_i = r0[i] + a * self.w(i, i);
                let estimates = [
                    (valid_pr[k] && win_m[k], r_i),
                    (valid_tr[k] && win_t[k], r_i),
                    (valid_pr[k] && win_p[k], (p0[i] + a * g_pr[i]) / wn),
                    (valid_tr[k] && win_t[k], (t0[i] + a * g_tr[i]) / wrn),
                ];
                for (m, (won, estimate)) in estimates.into_iter().enumerate() {
                    if won {
                        let t = &mut tally[k * Method::COUNT + m];
                        t.isolated += 1;
                        // RFRE is undefined for A = 0 (an odd number of amplitudes).
                        if amp != 0.0 {
                            t.error_sum += ((estimate * sigma - amp) / amp).abs();
                        }
                    }
                }
            }
        }
    }
}

/// `argmax_j |v_j + a·g_j|` (strictly greater wins: lowest index on ties) with the signed value.
#[inline]
fn argmax_abs(v: &[f64], g: &[f64], a: f64) -> (usize, f64) {
    let mut best = (0usize, f64::NEG_INFINITY, 0.0);
    for (j, (&x, &d)) in v.iter().zip(g).enumerate() {
        let p = x + a * d;
        if p.abs() > best.1 {
            best = (j, p.abs(), p);
        }
    }
    (best.0, best.2)
}

impl Projections {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.r_norm2.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.r_norm2.is_empty()
    }

    /// Appends the sample loaded in `frame` by the core (`PreparedModel::load` or `load_residual`
    /// with the projector's model): its `r₀`, `ρ₀`, `‖r₀‖²`, `‖ρ₀‖²` and `r₀ᵀ S_r⁻¹ r₀` come from the
    /// frame, and the projections on every direction are O(n²), with no allocation within the
    /// capacity given to [`Projector::projections`]. A frame that is not `Validity::Finite` is
    /// kept as NaN; every decision on it is then `None`, as in the core.
    pub fn push(&mut self, projector: &Projector<'_>, frame: &Frame<'_>) -> Result<()> {
        let n = self.n;
        let (r0, rho) = (frame.residual(), frame.transformed());
        if r0.len() != n || projector.n != n {
            return Err(Error::model(
                "<model>",
                ModelErrorKind::ResidualLength { len: r0.len(), n },
            ));
        }
        if frame.validity() != Validity::Finite {
            for v in [&mut self.r0, &mut self.p0, &mut self.t0, &mut self.c0] {
                v.extend(std::iter::repeat_n(f64::NAN, n));
            }
            for v in [&mut self.r_norm2, &mut self.rho_norm2, &mut self.maha2] {
                v.push(f64::NAN);
            }
            return Ok(());
        }
        let dirs = &projector.dirs;
        self.r0.extend_from_slice(r0);
        let rows = dirs
            .wbar()
            .chunks_exact(n)
            .zip(dirs.wrho_bar().chunks_exact(n))
            .zip(dirs.sinv_wbar().chunks_exact(n));
        for ((wbar_j, wrho_bar_j), sinv_wbar_j) in rows {
            self.p0.push(dot(wbar_j, r0));
            self.t0.push(dot(wrho_bar_j, rho));
            self.c0.push(dot(sinv_wbar_j, r0));
        }
        self.r_norm2.push(frame.residual_norm2());
        self.rho_norm2.push(frame.statistic());
        self.maha2.push(frame.mahalanobis2());
        Ok(())
    }
}
