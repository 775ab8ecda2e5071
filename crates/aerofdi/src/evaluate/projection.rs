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
//! So [`Projections::push`] computes `p⁰`, `t⁰`, `c⁰`, `r₀` and three norms once per sample
//! (O(n²)), and [`Projector::isolate`] decides one `(i, a)` for all four methods in O(n), with the
//! same decision rules as `aerofdi_core::PreparedModel::isolate` (ties to the lowest index; `None` when
//! `‖r‖² = 0` or `‖ρ‖² = 0`): Maha-Pr is `argmin_j q_j − 2|c_j|/‖r‖` (the core's `e_j²` minus a
//! term common to all `j`), RBE-Pr `argmax_j |p_j|`, Maha-Tr and RBE-Tr `argmax_j |t_j|`.
//! [`Projector::score`], the campaign's kernel, evaluates the same expressions for all the
//! amplitudes of a sensor at once and only asks whether the faulty sensor wins, so its counts are
//! exactly those of [`Projector::isolate`] (the benchmark and the numpy baseline agree on them).
//!
//! **Agreement with the core.** Both compute the same quantities, but in a different order of
//! floating-point operations (`w̄ᵀ(r₀ + a w_i)` against `w̄ᵀr₀ + a·w̄ᵀw_i`), so the scores differ by a
//! few ulps and the decisions can differ only where two sensors' scores are equal to within that
//! rounding (an exact tie, in real data practically never). The tests check exact agreement of the
//! decisions away from such near-ties and count them.

use aerofdi_core::Method;
use multiversion::multiversion;
use nalgebra::DMatrix;

use crate::error::{Error, EvaluateErrorKind, ModelErrorKind, Result};
use crate::model::ModelFile;

/// The fault directions and their cross-products, precomputed from a model (O(n³), once).
#[derive(Debug, Clone)]
pub struct Projector {
    n: usize,
    std_x: Vec<f64>,
    /// Row `j`: `w̄_j`.
    wbar: Vec<f64>,
    /// Row `j`: `S_r⁻¹ w̄_j`.
    sinv_wbar: Vec<f64>,
    /// `q_j = w̄_jᵀ S_r⁻¹ w̄_j`.
    q: Vec<f64>,
    /// Row `j`: `w̄_ρj`.
    wrho_bar: Vec<f64>,
    /// `W_t` (n×n).
    w_t: Vec<f64>,
    /// `S_r⁻¹` (n×n).
    sinv: Vec<f64>,
    /// `‖w_j‖`, `‖w_ρj‖`.
    w_norm: Vec<f64>,
    wrho_norm: Vec<f64>,
    /// Row `i`, entry `j`: `w̄_jᵀ w_i` (RBE-Pr), `w̄_ρjᵀ w_ρi` (transformed), `(S_r⁻¹ w̄_j)ᵀ w_i`
    /// (Maha-Pr), `W[j][i]` (the primary residual estimate of the distance methods, eq 19/35).
    g_pr: Vec<f64>,
    g_tr: Vec<f64>,
    g_mp: Vec<f64>,
    w_col: Vec<f64>,
    /// `‖w_i‖²`, `w_iᵀ S_r⁻¹ w_i`, `‖w_ρi‖²`.
    ww: Vec<f64>,
    wsw: Vec<f64>,
    wrwr: Vec<f64>,
}

/// The per-sample projections of the fault-free residuals of a set of samples, row-major
/// `samples × n` (see the module docs).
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
    /// Scratch for `ρ₀` (n).
    rho: Vec<f64>,
}

/// The decisions of the four methods on one sample, in `Method::ALL` order: the isolated sensor
/// and the normalised amplitude estimate `Â` (de-normalise with σ, eq 45).
pub type Decisions = [Option<(usize, f64)>; Method::COUNT];

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

impl Projector {
    /// From a model file: `W = I − W_x`, `S_r`, `W_t` and σ_x.
    pub fn new(model: &ModelFile) -> Result<Projector> {
        let n = model.n_x();
        let w = model.w();
        let std_x: Vec<f64> = model.sensors.iter().map(|s| s.std).collect();
        Projector::from_matrices(
            n,
            &w,
            &ModelFile::flat(&model.residual_covariance),
            &ModelFile::flat(&model.transform),
            &std_x,
        )
    }

    /// From row-major `W` (n×n), `S_r` (n×n, positive definite), `W_t` (n×n) and σ_x (n).
    pub fn from_matrices(
        n: usize,
        w: &[f64],
        s_r: &[f64],
        w_t: &[f64],
        std_x: &[f64],
    ) -> Result<Projector> {
        let bad = |kind: ModelErrorKind| Error::model("<model>", kind);
        let nn = n * n;
        if n < 2 || w.len() != nn || s_r.len() != nn || w_t.len() != nn || std_x.len() != n {
            return Err(bad(ModelErrorKind::CampaignSizes { n }));
        }
        let s = DMatrix::from_row_slice(n, n, s_r);
        let chol = s
            .cholesky()
            .ok_or_else(|| bad(ModelErrorKind::CovarianceNotPositiveDefinite))?;
        let sinv_m = chol.inverse();
        let sinv: Vec<f64> = (0..nn).map(|k| sinv_m[(k / n, k % n)]).collect();
        let mut wbar = vec![0.0; nn];
        let mut w_norm = vec![0.0; n];
        let mut wrho_bar = vec![0.0; nn];
        let mut wrho_norm = vec![0.0; n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            for (k, c) in col.iter_mut().enumerate() {
                *c = w[k * n + j];
            }
            let norm = dot(&col, &col).sqrt();
            // W_ρ = W_t W (eq 26): column j is W_t w_j.
            let mut norm_rho = 0.0;
            for k in 0..n {
                let v = dot(&w_t[k * n..(k + 1) * n], &col);
                wrho_bar[j * n + k] = v;
                norm_rho += v * v;
            }
            let norm_rho = norm_rho.sqrt();
            if !(norm > 0.0 && norm.is_finite() && norm_rho > 0.0 && norm_rho.is_finite()) {
                return Err(bad(ModelErrorKind::ZeroFaultDirection { sensor: j }));
            }
            for k in 0..n {
                wbar[j * n + k] = col[k] / norm;
                wrho_bar[j * n + k] /= norm_rho;
            }
            w_norm[j] = norm;
            wrho_norm[j] = norm_rho;
        }
        let mut sinv_wbar = vec![0.0; nn];
        let mut q = vec![0.0; n];
        for j in 0..n {
            for k in 0..n {
                sinv_wbar[j * n + k] = dot(&sinv[k * n..(k + 1) * n], &wbar[j * n..(j + 1) * n]);
            }
            q[j] = dot(&wbar[j * n..(j + 1) * n], &sinv_wbar[j * n..(j + 1) * n]);
        }
        let (mut g_pr, mut g_tr, mut g_mp, mut w_col) =
            (vec![0.0; nn], vec![0.0; nn], vec![0.0; nn], vec![0.0; nn]);
        let (mut ww, mut wsw, mut wrwr) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let wi = &wbar[i * n..(i + 1) * n];
            let wri = &wrho_bar[i * n..(i + 1) * n];
            for j in 0..n {
                g_pr[i * n + j] = dot(&wbar[j * n..(j + 1) * n], wi) * w_norm[i];
                g_tr[i * n + j] = dot(&wrho_bar[j * n..(j + 1) * n], wri) * wrho_norm[i];
                g_mp[i * n + j] = dot(&sinv_wbar[j * n..(j + 1) * n], wi) * w_norm[i];
                w_col[i * n + j] = w[j * n + i];
            }
            ww[i] = w_norm[i] * w_norm[i];
            wsw[i] = q[i] * ww[i];
            wrwr[i] = wrho_norm[i] * wrho_norm[i];
        }
        Ok(Projector {
            n,
            std_x: std_x.to_vec(),
            wbar,
            sinv_wbar,
            q,
            wrho_bar,
            w_t: w_t.to_vec(),
            sinv,
            w_norm,
            wrho_norm,
            g_pr,
            g_tr,
            g_mp,
            w_col,
            ww,
            wsw,
            wrwr,
        })
    }

    /// Number of sensors.
    pub fn n(&self) -> usize {
        self.n
    }

    /// σ_x, the de-normalisation of eq 45.
    pub fn std_x(&self) -> &[f64] {
        &self.std_x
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
            rho: vec![0.0; n],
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
        let (g_pr, g_tr, g_mp, w_col) = (
            &self.g_pr[gi.clone()],
            &self.g_tr[gi.clone()],
            &self.g_mp[gi.clone()],
            &self.w_col[gi],
        );
        let mut out: Decisions = [None; Method::COUNT];
        let r_norm2 = proj.r_norm2[s] + a * (2.0 * self.w_norm[i] * p0[i] + a * self.ww[i]);
        let maha2 = proj.maha2[s] + a * (2.0 * self.w_norm[i] * c0[i] + a * self.wsw[i]);
        let rho_norm2 =
            proj.rho_norm2[s] + a * (2.0 * self.wrho_norm[i] * t0[i] + a * self.wrwr[i]);
        // As the core's `Validity`: any non-finite norm makes the sample unusable.
        if !(r_norm2.is_finite() && maha2.is_finite() && rho_norm2.is_finite()) {
            return out;
        }
        if r_norm2 > 0.0 {
            // RBE-Pr: argmax |p_j|, Â = p_iF / ‖w_iF‖ (eq 21).
            let (j, p) = argmax_abs(p0, g_pr, a);
            out[2] = Some((j, p / self.w_norm[j]));
            // Maha-Pr: argmin q_j − 2|c_j|/‖r‖, Â = r_iF (eq 19).
            let inv = 1.0 / r_norm2.sqrt();
            let mut best = (0usize, f64::INFINITY);
            for (j, ((&c, &g), &q)) in c0.iter().zip(g_mp).zip(&self.q).enumerate() {
                let key = q - 2.0 * (c + a * g).abs() * inv;
                if key < best.1 {
                    best = (j, key);
                }
            }
            out[0] = Some((best.0, r0[best.0] + a * w_col[best.0]));
        }
        if rho_norm2 > 0.0 {
            let (j, t) = argmax_abs(t0, g_tr, a);
            // Maha-Tr: Â = r_iF (eq 35); RBE-Tr: Â = t_iF / ‖w_ρiF‖ (eq 37, 39).
            out[1] = Some((j, r0[j] + a * w_col[j]));
            out[3] = Some((j, t / self.wrho_norm[j]));
        }
        out
    }
}

/// Correct isolations and the sum of `|Â − A|/|A|` over them (0 for `A = 0`), for one method and
/// amplitude.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tally {
    pub isolated: usize,
    pub error_sum: f64,
}

/// Per-task scratch of [`Projector::score`]: one value per amplitude, allocated once per task.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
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
    projector: &Projector,
    proj: &Projections,
    samples: std::ops::Range<usize>,
    i: usize,
    amps: &[f64],
    scratch: &mut Scratch,
    tally: &mut [Tally],
) {
    projector.score_portable(proj, samples, i, amps, scratch, tally);
}

impl Projector {
    /// Scores a step on sensor `i` for every amplitude of `amps` (sensor's unit) on the samples
    /// `samples` of `proj`, adding to `tally[k * Method::COUNT + method]`. The decisions are those of
    /// [`Projector::isolate`], computed with the very same expressions, but with the amplitudes
    /// in the innermost loop (so that it vectorises) and only asking whether sensor `i` wins:
    /// with ties to the lowest index, `i` wins an argmax iff every `j < i` scores strictly less
    /// and every `j > i` no more (and the reverse for Maha-Pr's argmin). O(n) per amplitude.
    pub fn score(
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
        let sigma = self.std_x[i];
        for (a, amp) in scratch.a.iter_mut().zip(amps) {
            *a = amp / sigma;
        }
        let gi = i * n..(i + 1) * n;
        let (g_pr, g_tr, g_mp) = (
            &self.g_pr[gi.clone()],
            &self.g_tr[gi.clone()],
            &self.g_mp[gi],
        );
        let (wn, wrn, q) = (self.w_norm[i], self.wrho_norm[i], &self.q);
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
                let r_i = r0[i] + a * self.w_col[i * n + i];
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

    /// Appends one fault-free primary residual `r₀` (n, normalised units): O(n²), no allocation
    /// within the capacity given to [`Projector::projections`]. A non-finite `r₀` is kept; every
    /// decision on it is then `None`, as in the core.
    pub fn push(&mut self, projector: &Projector, r0: &[f64]) -> Result<()> {
        let n = self.n;
        if r0.len() != n || projector.n != n {
            return Err(Error::model(
                "<model>",
                ModelErrorKind::ResidualLength { len: r0.len(), n },
            ));
        }
        for (k, rho) in self.rho.iter_mut().enumerate() {
            *rho = dot(&projector.w_t[k * n..(k + 1) * n], r0);
        }
        let mut maha2 = 0.0;
        for (k, &rk) in r0.iter().enumerate() {
            maha2 += rk * dot(&projector.sinv[k * n..(k + 1) * n], r0);
        }
        self.r0.extend_from_slice(r0);
        for j in 0..n {
            let row = j * n..(j + 1) * n;
            self.p0.push(dot(&projector.wbar[row.clone()], r0));
            self.t0
                .push(dot(&projector.wrho_bar[row.clone()], &self.rho));
            self.c0.push(dot(&projector.sinv_wbar[row], r0));
        }
        self.r_norm2.push(dot(r0, r0));
        self.rho_norm2.push(dot(&self.rho, &self.rho));
        self.maha2.push(maha2);
        Ok(())
    }
}
