//! The online monitor: per sample, residuals → bias tracking → reconstruction of the declared
//! sensors → the four isolators → detection → the Bayesian bank of the chosen method → a
//! [`Diagnosis`]. Everything lives in one caller-owned buffer of [`Monitor::storage_len`]`(n, m)`
//! values; `step` allocates nothing and is O(n² + nm).
//!
//! **Bias tracking.** With [`MonitorConfig::bias`] `= λ_b > 0`, a slow causal mean `b` of the
//! primary residual is subtracted from it, `r' = r − b`, before anything else: the fault-free
//! residuals of a flight the models were not fitted on are biased (weather, weight, instrument
//! offsets), and an unremoved bias reads as a fault. `b ← b + λ_k (r − b)` with
//! `λ_k = max(1/k, λ_b)` over the `k` samples tracked since the segment began (a plain mean
//! until `1/λ_b` samples, then an exponential average with time constant `≈ 1/λ_b` samples). It
//! is frozen while the detector alarms, while the bank runs and while any fault is declared, so
//! that it does not absorb the fault it should reveal; a slow drift starting outside those times
//! is partly absorbed (the price of the fewer false alarms).
//!
//! **Detection.** [`Statistic::Directional`]: for each sensor `i`, the whitened projection
//! `t_i = w̄_ρiᵀ ρ'` (`~N(0, 1)` fault-free, eq 30; a fault `a` on sensor `i` adds `a ‖w_ρi‖`):
//! the generalized likelihood ratio of a fault along `w_ρi` is `t_i²/2`, and Maha-Tr/RBE-Tr
//! isolate on the same `t_i`. Its exponential average `m_i ← m_i + λ_d (t_i − m_i)`
//! ([`MonitorConfig::average`] `= λ_d`) is compared with a per-direction threshold `h_i`
//! ([`Calibration::direction_thresholds`]); a slow average `M_i` with its own thresholds `H_i`
//! ([`MonitorConfig::slow_average`], optional) reveals smaller faults, later. The detector's
//! statistic is `max_i max(|m_i| / h_i, |M_i| / H_i)`.
//! [`Statistic::Norm`]: the statistic is `‖ρ'‖²` (χ² with `n` degrees of freedom). Either
//! statistic goes through the M-of-N [`Detector`] against [`DetectorConfig::threshold`]
//! (1 for the directional statistic, whose scale is in `h_i`).
//!
//! **Declarations and what follows.** The bank starts (eq 43, beliefs `1/n`) at a detector
//! alarm with [`Activation::Detector`], or at [`Monitor::trigger`]. When a belief reaches the
//! threshold, that sensor is *declared*: from the next sample on its fault is reconstructed
//! (the generalised least-squares estimate of the declared faults, `f̂_D = (W_Dᵀ S_r⁻¹ W_D)⁻¹
//! W_Dᵀ S_r⁻¹ r'`, eq 37 for one sensor, is removed: `r_c = r' − W_D f̂_D`, whose whitened image
//! is `ρ'` projected off the declared directions), the bank is stopped, and the other sensors are
//! watched on `r_c`, so that a second fault can be declared (at most [`MAX_DECLARED`] at once,
//! and never the last two undeclared sensors: isolation needs a choice). A declared sensor's own
//! statistic is then its GLS t-ratio `f̂_j / sd(f̂_j)`, averaged like the others; when its
//! `|m_j|` stays under `h_j` for [`MonitorConfig::clear`] consecutive samples the declaration is
//! *cleared* (the way an airspeed selector re-enables a sensor after a passing fault) and the
//! bank waits for the next alarm. A bank started by the detector that declares nothing stops
//! after [`MonitorConfig::release`] samples without an alarm.
//!
//! **Segments.** [`Monitor::new_segment`] restarts the bias tracker, the averages and the
//! detector after a gap in the data (declarations stand).
//!
//! **Non-finite samples.** If a raw value is NaN or infinite the sample is *skipped*: no state
//! changes, the diagnosis has `skipped = true` and no isolation, and the sample counter still
//! advances. Finite but absurd readings are clamped at [`MAX_STANDARD_SCORE`](crate::MAX_STANDARD_SCORE)
//! standard deviations and are faults like any other. Only wrong slice lengths are errors.

use crate::belief::{BeliefBank, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD};
use crate::detect::{Detector, DetectorConfig};
use crate::error::{check_finite, check_len};
use crate::linalg::dot;
use crate::{Error, Frame, Isolation, Method, ModelView, PreparedModel, Validity};

/// Largest number of sensors declared faulty at the same time.
pub const MAX_DECLARED: usize = 4;

/// What starts the Bayesian bank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// A detector alarm, or [`Monitor::trigger`].
    Detector,
    /// Only [`Monitor::trigger`]; the detector still runs and is reported.
    External,
}

/// The detector's statistic (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Statistic {
    /// `max_i |m_i| / h_i`: averaged whitened projections on the fault directions.
    Directional,
    /// `‖ρ'‖²`.
    Norm,
}

/// Monitor parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorConfig {
    /// The method whose errors feed the bank and whose estimate is reported for the declared sensor.
    pub method: Method,
    /// `α` of eq 41 for the distance methods (default `ln 2`); the reconstruction methods always
    /// use `ln 2` (§5.2.2).
    pub alpha: f64,
    /// Belief at which a sensor is declared faulty (default 0.7, §5.1).
    pub belief_threshold: f64,
    /// What the detector looks at.
    pub statistic: Statistic,
    /// The M-of-N detector on the statistic.
    pub detector: DetectorConfig,
    /// `λ_d ∈ (0, 1]`: weight of the newest sample in the fast directional averages (1: none).
    pub average: f64,
    /// `λ_s ∈ [0, 1]`: weight of the slow directional averages, which reveal small faults that
    /// the fast ones cannot (0: no slow averages).
    pub slow_average: f64,
    /// `λ_b ∈ [0, 1]`: weight of the bias tracker (0: no tracking).
    pub bias: f64,
    /// What starts the bank.
    pub activation: Activation,
    /// Isolate by all four methods on every sample for [`Diagnosis::isolations`] (`true`), or
    /// by the chosen method only (`false`: the others are `None`; the decisions are the same
    /// and a step is cheaper, as in the fault campaigns).
    pub all_isolations: bool,
    /// With [`Activation::Detector`]: an undeclared bank stops after this many consecutive
    /// usable samples without an alarm (0: it runs until [`Monitor::reset`]).
    pub release: u32,
    /// A declaration is cleared after this many consecutive usable samples with `|m_j| < h_j`
    /// (0: declarations stand until [`Monitor::reset`]).
    pub clear: u32,
}

impl MonitorConfig {
    /// The paper's monitor: `α = ln 2`, belief threshold 0.7, [`Statistic::Norm`], no averaging,
    /// no bias tracking, [`Activation::Detector`], no release, no clearing.
    pub const fn new(method: Method, detector: DetectorConfig) -> Self {
        MonitorConfig {
            method,
            alpha: DEFAULT_ALPHA,
            belief_threshold: DEFAULT_BELIEF_THRESHOLD,
            statistic: Statistic::Norm,
            detector,
            average: 1.0,
            slow_average: 0.0,
            bias: 0.0,
            activation: Activation::Detector,
            all_isolations: true,
            release: 0,
            clear: 0,
        }
    }

    fn validate(&self) -> Result<(), Error> {
        self.detector.validate()?;
        if !(self.average > 0.0 && self.average <= 1.0) {
            return Err(Error::InvalidParameter {
                what: "average weight",
            });
        }
        if !(0.0..=1.0).contains(&self.slow_average) {
            return Err(Error::InvalidParameter {
                what: "slow average weight",
            });
        }
        if !(0.0..=1.0).contains(&self.bias) {
            return Err(Error::InvalidParameter {
                what: "bias weight",
            });
        }
        Ok(())
    }
}

/// Fault-free calibration (§5.2.1 and the detector).
#[derive(Debug, Clone, Copy)]
pub struct Calibration<'a> {
    /// Mean Maha-Pr distance per sensor (n, all > 0).
    pub mean_distance_maha_pr: &'a [f64],
    /// Mean Maha-Tr distance per sensor (n, all > 0).
    pub mean_distance_maha_tr: &'a [f64],
    /// `h_i` of the fast directional averages (n, all > 0; `+∞` never alarms).
    pub direction_thresholds: &'a [f64],
    /// `H_i` of the slow directional averages (n, all > 0; unused without them).
    pub slow_direction_thresholds: &'a [f64],
}

/// A sensor declared faulty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Declared {
    /// The declared sensor.
    pub sensor: usize,
    /// Its amplitude estimate on this sample, in the sensor's unit (eq 45): on the declaring
    /// sample the chosen method's, afterwards the reconstruction's `f̂_j`; `None` on a
    /// skipped sample.
    pub amplitude: Option<f64>,
}

/// The sensors declared faulty, oldest first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Declarations {
    items: [Declared; MAX_DECLARED],
    len: usize,
}

impl Declarations {
    const EMPTY: Declarations = Declarations {
        items: [Declared {
            sensor: 0,
            amplitude: None,
        }; MAX_DECLARED],
        len: 0,
    };

    /// The declarations, oldest first.
    pub fn as_slice(&self) -> &[Declared] {
        &self.items[..self.len]
    }

    /// Number of declared sensors.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no sensor is declared.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether `sensor` is declared.
    pub fn contains(&self, sensor: usize) -> bool {
        self.as_slice().iter().any(|d| d.sensor == sensor)
    }
}

/// What happened on one sample (several at once are possible).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Events {
    /// The detector started the bank on this sample (a *detection*).
    pub detected: bool,
    /// A sensor was declared faulty on this sample.
    pub declared: Option<Declared>,
    /// A declaration was cleared on this sample.
    pub cleared: Option<usize>,
}

/// The monitor's output for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnosis {
    /// Index of this sample since the last reset (skipped samples included).
    pub sample: u64,
    /// The sample had a non-finite value and was skipped.
    pub skipped: bool,
    /// The detector's statistic (NaN when skipped): `max_i |m_i| / h_i` or `‖ρ'‖²`.
    pub statistic: f64,
    /// The detector's M-of-N alarm.
    pub detected: bool,
    /// The bank is running.
    pub active: bool,
    /// The oldest standing declaration, if any.
    pub declared: Option<Declared>,
    /// Every standing declaration.
    pub declarations: Declarations,
    /// What happened on this sample.
    pub events: Events,
    /// `i_F` and `Â` of each method on this sample (on the reconstructed residual while faults
    /// are declared, among the undeclared sensors), indexed by [`Method::index`].
    pub isolations: [Option<Isolation>; Method::COUNT],
}

impl Diagnosis {
    /// The isolation by `method` on this sample.
    pub fn isolation(&self, method: Method) -> Option<Isolation> {
        self.isolations[method.index()]
    }
}

/// The declared set and the quantities its reconstruction needs (module docs).
#[derive(Debug, Clone, Copy)]
struct Reconstruction {
    sensors: [usize; MAX_DECLARED],
    len: usize,
    /// `G⁻¹`, `G_jk = w_jᵀ S_r⁻¹ w_k` over the declared sensors (row-major, `len × len`).
    g_inv: [f64; MAX_DECLARED * MAX_DECLARED],
    /// Consecutive samples with `|m_j| < h_j`, per declared sensor.
    quiet: [u32; MAX_DECLARED],
    /// `f̂_j` (normalised) of the last usable sample.
    amplitude: [f64; MAX_DECLARED],
}

/// The per-sensor state of a monitor, in its storage.
#[derive(Debug)]
struct State<'s> {
    errors: &'s mut [f64],
    /// `t_i`, then the detector inputs `s_i`.
    projections: &'s mut [f64],
    /// `m_i` (fast, n) then `M_i` (slow, n).
    averages: &'s mut [f64],
    /// `b`.
    bias: &'s mut [f64],
    /// `‖P_D w̄_ρi‖` for the undeclared sensors (1 when nothing is declared).
    projected_norm: &'s mut [f64],
}

/// The online monitor.
#[derive(Debug)]
pub struct Monitor<'s> {
    model: PreparedModel<'s>,
    frame: Frame<'s>,
    bank: BeliefBank<'s>,
    state: State<'s>,
    mean_maha_pr: &'s [f64],
    mean_maha_tr: &'s [f64],
    thresholds: &'s [f64],
    detector: Detector,
    config: MonitorConfig,
    active: bool,
    /// Consecutive usable samples without an alarm while the bank runs undeclared.
    quiet: u32,
    /// Samples the bias tracker has taken in since the segment began.
    tracked: u64,
    declared: Reconstruction,
    sample: u64,
}

/// Inverts the symmetric positive definite `k × k` matrix `g` (row-major) into `out` by
/// Gauss–Jordan elimination without pivoting; `false` when a pivot is not clearly positive
/// (the declared directions are nearly dependent).
fn invert_small(g: &[f64], k: usize, out: &mut [f64]) -> bool {
    let mut a = [0.0; MAX_DECLARED * MAX_DECLARED];
    a[..k * k].copy_from_slice(&g[..k * k]);
    out[..k * k].fill(0.0);
    for i in 0..k {
        out[i * k + i] = 1.0;
    }
    for p in 0..k {
        let pivot = a[p * k + p];
        let scale = 1e-9 * g[p * k + p].abs().max(f64::MIN_POSITIVE);
        if pivot.is_nan() || pivot <= scale || !pivot.is_finite() {
            return false;
        }
        for j in 0..k {
            a[p * k + j] /= pivot;
            out[p * k + j] /= pivot;
        }
        for i in (0..k).filter(|&i| i != p) {
            let factor = a[i * k + p];
            for j in 0..k {
                a[i * k + j] -= factor * a[p * k + j];
                out[i * k + j] -= factor * out[p * k + j];
            }
        }
    }
    true
}

impl<'s> Monitor<'s> {
    /// Number of `f64` a monitor needs: the model, a frame, the bank (n), the errors of the four
    /// methods (4n), the four calibration vectors (4n) and the per-sensor state (5n), saturating.
    pub const fn storage_len(n: usize, m: usize) -> usize {
        PreparedModel::storage_len(n, m)
            .saturating_add(Frame::len(n, m))
            .saturating_add(n.saturating_mul(14))
    }

    /// Validates everything and builds a monitor in `storage` (length [`Monitor::storage_len`]).
    pub fn new(
        view: &ModelView<'_>,
        calibration: &Calibration<'_>,
        config: MonitorConfig,
        storage: &'s mut [f64],
    ) -> Result<Self, Error> {
        view.validate()?;
        let (n, m) = (view.n, view.m);
        check_len("storage", storage, Self::storage_len(n, m))?;
        for (what, values) in [
            ("mean_distance_maha_pr", calibration.mean_distance_maha_pr),
            ("mean_distance_maha_tr", calibration.mean_distance_maha_tr),
        ] {
            check_len(what, values, n)?;
            check_finite(what, values)?;
        }
        check_len("direction_thresholds", calibration.direction_thresholds, n)?;
        check_len(
            "slow_direction_thresholds",
            calibration.slow_direction_thresholds,
            n,
        )?;
        for (what, values) in [
            ("mean_distance_maha_pr", calibration.mean_distance_maha_pr),
            ("mean_distance_maha_tr", calibration.mean_distance_maha_tr),
            ("direction_thresholds", calibration.direction_thresholds),
            (
                "slow_direction_thresholds",
                calibration.slow_direction_thresholds,
            ),
        ] {
            if let Some(index) = values.iter().position(|&v| v.is_nan() || v <= 0.0) {
                return Err(Error::NotPositive { what, index });
            }
        }
        config.validate()?;
        let detector = Detector::new(config.detector)?;
        let alpha = config.method.bank_alpha(config.alpha);
        let (model_buf, rest) = storage.split_at_mut(PreparedModel::storage_len(n, m));
        let (frame_buf, rest) = rest.split_at_mut(Frame::len(n, m));
        let (bank_buf, rest) = rest.split_at_mut(n);
        let (errors, rest) = rest.split_at_mut(Method::COUNT * n);
        let (mean_pr, rest) = rest.split_at_mut(n);
        let (mean_tr, rest) = rest.split_at_mut(n);
        let (thresholds, rest) = rest.split_at_mut(2 * n);
        let (projections, rest) = rest.split_at_mut(n);
        let (averages, rest) = rest.split_at_mut(2 * n);
        let (bias, projected_norm) = rest.split_at_mut(n);
        mean_pr.copy_from_slice(calibration.mean_distance_maha_pr);
        mean_tr.copy_from_slice(calibration.mean_distance_maha_tr);
        thresholds[..n].copy_from_slice(calibration.direction_thresholds);
        thresholds[n..].copy_from_slice(calibration.slow_direction_thresholds);
        let mut monitor = Monitor {
            model: PreparedModel::new(view, model_buf)?,
            frame: Frame::new(n, m, frame_buf)?,
            bank: BeliefBank::new(bank_buf, alpha, config.belief_threshold)?,
            state: State {
                errors,
                projections,
                averages,
                bias,
                projected_norm,
            },
            mean_maha_pr: mean_pr,
            mean_maha_tr: mean_tr,
            thresholds,
            detector,
            config,
            active: false,
            quiet: 0,
            tracked: 0,
            declared: Reconstruction {
                sensors: [0; MAX_DECLARED],
                len: 0,
                g_inv: [0.0; MAX_DECLARED * MAX_DECLARED],
                quiet: [0; MAX_DECLARED],
                amplitude: [0.0; MAX_DECLARED],
            },
            sample: 0,
        };
        monitor.reset();
        Ok(monitor)
    }

    /// Processes one raw sample: `x_raw` (n sensors) and `u_raw` (m inputs), in their units.
    pub fn step(&mut self, x_raw: &[f64], u_raw: &[f64]) -> Result<Diagnosis, Error> {
        let validity = self.model.load_primary(&mut self.frame, x_raw, u_raw)?;
        self.process(validity)
    }

    /// Processes one sample given as its primary residual `r = W x − W_u u` (n, normalised
    /// units, before bias tracking), e.g. `r₀ + a·w_i` in a fault campaign: the same as
    /// [`Monitor::step`] on the raw values that give this `r`, without the z-scoring.
    pub fn step_residual(&mut self, r: &[f64]) -> Result<Diagnosis, Error> {
        check_len("r", r, self.model.n)?;
        let validity = if r.iter().all(|v| v.is_finite()) {
            self.frame.r.copy_from_slice(r);
            Validity::Finite
        } else {
            Validity::NonFinite
        };
        self.process(validity)
    }

    fn process(&mut self, validity: Validity) -> Result<Diagnosis, Error> {
        let sample = self.sample;
        self.sample = self.sample.wrapping_add(1);
        let mut diagnosis = Diagnosis {
            sample,
            skipped: validity == Validity::NonFinite,
            statistic: f64::NAN,
            detected: self.detector.alarm(),
            active: self.active,
            declared: None,
            declarations: self.declarations(false),
            events: Events::default(),
            isolations: [None; Method::COUNT],
        };
        diagnosis.declared = diagnosis.declarations.as_slice().first().copied();
        if diagnosis.skipped {
            return Ok(diagnosis);
        }
        let n = self.model.n;
        let tracking = self.config.bias > 0.0;
        if tracking {
            self.frame
                .r
                .iter_mut()
                .zip(self.state.bias.iter())
                .for_each(|(r, b)| *r -= b);
        }
        let reconstructed = self.declared.len > 0;
        let declared_t = self.reconstruct();
        if self.model.finish(&mut self.frame) == Validity::NonFinite {
            // Only reachable for models with absurd coefficients: the z-scores are clamped.
            diagnosis.skipped = true;
            return Ok(diagnosis);
        }
        let isolations = if self.config.all_isolations {
            self.model.isolate_all_projecting(
                &self.frame,
                self.state.errors,
                Some(self.state.projections),
            )?
        } else {
            self.model.isolate_one_projecting(
                self.config.method,
                &self.frame,
                self.state.errors,
                self.state.projections,
            )?
        };
        diagnosis.isolations = isolations;
        if self.frame.rho_norm2 == 0.0 {
            self.state.projections.fill(0.0);
        }
        self.update_averages(&declared_t);
        diagnosis.statistic = match self.config.statistic {
            Statistic::Directional => self.directional_statistic(),
            Statistic::Norm => self.frame.rho_norm2,
        };
        diagnosis.detected = self.detector.update(diagnosis.statistic);
        diagnosis.events.cleared = self.clear_quiet_declarations();

        let by_detector = self.config.activation == Activation::Detector;
        if self.active && by_detector && self.config.release > 0 {
            self.quiet = if diagnosis.detected {
                0
            } else {
                self.quiet + 1
            };
            if self.quiet >= self.config.release {
                self.active = false;
                self.bank.reset();
            }
        }
        if diagnosis.detected && !self.active && by_detector && self.can_declare() {
            self.start();
            diagnosis.events.detected = true;
        }
        let chosen = self.config.method;
        if self.declared.len > 0 {
            self.mask_declared(&mut diagnosis.isolations);
        }
        if self.active
            && diagnosis.isolation(chosen).is_some()
            && let Some(errors) = self.state.errors.chunks_exact(n).nth(chosen.index())
        {
            let scaling = chosen.scaling(self.mean_maha_pr, self.mean_maha_tr);
            self.bank.update(errors, scaling)?;
        }
        if let Some(sensor) = self.bank.declared() {
            let declared = Declared {
                sensor,
                amplitude: self
                    .model
                    .amplitude(chosen, &self.frame, sensor)
                    .map(|a| a.amplitude),
            };
            diagnosis.events.declared = Some(declared);
            self.declare(sensor);
        }
        // Bias update with this sample's r' (b + λ(r − b) = b + λ r'), unless this sample
        // alarms, the bank runs or a fault is declared; nothing was reconstructed, so `frame.r`
        // still holds r'.
        if tracking
            && !reconstructed
            && !diagnosis.detected
            && !self.active
            && self.declared.len == 0
        {
            self.tracked = self.tracked.saturating_add(1);
            let weight = (1.0 / self.tracked as f64).max(self.config.bias);
            self.state
                .bias
                .iter_mut()
                .zip(self.frame.r.iter())
                .for_each(|(b, r)| *b += weight * r);
        }
        diagnosis.active = self.active;
        diagnosis.declarations = self.declarations(true);
        if let Some(d) = diagnosis.events.declared {
            // On the declaring sample, the chosen method's estimate (as before reconstruction).
            if let Some(slot) = diagnosis.declarations.items[..diagnosis.declarations.len]
                .iter_mut()
                .find(|s| s.sensor == d.sensor)
            {
                *slot = d;
            }
        }
        diagnosis.declared = diagnosis.declarations.as_slice().first().copied();
        Ok(diagnosis)
    }

    /// Removes the declared faults from `frame.r` (module docs); returns each declared sensor's
    /// t-ratio `f̂_j / sd(f̂_j)`, the input of its average.
    fn reconstruct(&mut self) -> [f64; MAX_DECLARED] {
        let mut t_ratio = [0.0; MAX_DECLARED];
        let k = self.declared.len;
        if k == 0 {
            return t_ratio;
        }
        let (model, n) = (&self.model, self.model.n);
        // g_j = w_jᵀ S_r⁻¹ r' = ‖w_j‖ (S_r⁻¹ w̄_j)ᵀ r'.
        let mut g = [0.0; MAX_DECLARED];
        for (gj, &j) in g.iter_mut().zip(&self.declared.sensors[..k]) {
            *gj = model.w_norm[j] * dot(&model.sinv_wbar[j * n..(j + 1) * n], self.frame.r);
        }
        let g_inv = &self.declared.g_inv;
        for a in 0..k {
            let f: f64 = (0..k).map(|b| g_inv[a * k + b] * g[b]).sum();
            self.declared.amplitude[a] = f;
            t_ratio[a] = f / libm::sqrt(g_inv[a * k + a]);
        }
        for (a, &j) in self.declared.sensors[..k].iter().enumerate() {
            // r_c = r' − f̂_j w_j, w_j = ‖w_j‖ w̄_j.
            let scale = self.declared.amplitude[a] * model.w_norm[j];
            self.frame
                .r
                .iter_mut()
                .zip(&model.wbar[j * n..(j + 1) * n])
                .for_each(|(r, w)| *r -= scale * w);
        }
        t_ratio
    }

    fn update_averages(&mut self, declared_t: &[f64; MAX_DECLARED]) {
        let k = self.declared.len;
        let state = &mut self.state;
        for (p, c) in state
            .projections
            .iter_mut()
            .zip(state.projected_norm.iter())
        {
            *p /= c;
        }
        for (a, &j) in self.declared.sensors[..k].iter().enumerate() {
            state.projections[j] = declared_t[a];
        }
        let n = state.projections.len();
        let (fast, slow) = state.averages.split_at_mut(n);
        let weight = self.config.average;
        fast.iter_mut()
            .zip(state.projections.iter())
            .for_each(|(m, s)| *m += weight * (s - *m));
        let weight = self.config.slow_average;
        if weight > 0.0 {
            slow.iter_mut()
                .zip(state.projections.iter())
                .for_each(|(m, s)| *m += weight * (s - *m));
        }
    }

    /// `|m_i| / h_i`, and `|M_i| / H_i` when the slow averages run, for sensor `i`.
    fn ratio(&self, i: usize) -> f64 {
        let n = self.model.n;
        let fast = self.state.averages[i].abs() / self.thresholds[i];
        if self.config.slow_average > 0.0 {
            fast.max(self.state.averages[n + i].abs() / self.thresholds[n + i])
        } else {
            fast
        }
    }

    /// `max_i` of [`Monitor::ratio`] over the undeclared sensors.
    fn directional_statistic(&self) -> f64 {
        let declared = &self.declared.sensors[..self.declared.len];
        (0..self.model.n)
            .filter(|i| !declared.contains(i))
            .fold(0.0, |acc: f64, i| acc.max(self.ratio(i)))
    }

    /// Counts the quiet samples of each declaration and clears the first that has been quiet
    /// for `clear` samples.
    fn clear_quiet_declarations(&mut self) -> Option<usize> {
        let k = self.declared.len;
        let mut cleared = None;
        for a in 0..k {
            let j = self.declared.sensors[a];
            let quiet = self.ratio(j) < 1.0;
            self.declared.quiet[a] = if quiet {
                self.declared.quiet[a].saturating_add(1)
            } else {
                0
            };
            if cleared.is_none()
                && self.config.clear > 0
                && self.declared.quiet[a] >= self.config.clear
            {
                cleared = Some(a);
            }
        }
        let a = cleared?;
        let sensor = self.declared.sensors[a];
        for b in a..k - 1 {
            self.declared.sensors[b] = self.declared.sensors[b + 1];
            self.declared.quiet[b] = self.declared.quiet[b + 1];
            self.declared.amplitude[b] = self.declared.amplitude[b + 1];
        }
        self.declared.len -= 1;
        // Removing a direction from an invertible set leaves it invertible.
        self.prepare_reconstruction();
        self.active = false;
        self.bank.reset();
        Some(sensor)
    }

    /// Whether another declaration is possible: room in the set and at least three undeclared
    /// sensors (two remain to choose between afterwards).
    fn can_declare(&self) -> bool {
        self.declared.len < MAX_DECLARED && self.model.n >= self.declared.len + 3
            || self.declared.len == 0
    }

    fn declare(&mut self, sensor: usize) {
        self.active = false;
        self.bank.reset();
        let k = self.declared.len;
        if k >= MAX_DECLARED || self.declared.sensors[..k].contains(&sensor) {
            return;
        }
        self.declared.sensors[k] = sensor;
        self.declared.quiet[k] = 0;
        self.declared.len = k + 1;
        if !self.prepare_reconstruction() {
            // Its direction is (nearly) in the span of those already declared: it cannot be
            // reconstructed separately, so it is not added.
            self.declared.len = k;
            self.prepare_reconstruction();
            return;
        }
        // Watch the others afresh on the reconstructed residual.
        let (declared, n) = (&self.declared.sensors[..self.declared.len], self.model.n);
        for (i, m) in self.state.averages.iter_mut().enumerate() {
            if !declared.contains(&(i % n)) {
                *m = 0.0;
            }
        }
        self.detector.reset();
    }

    /// `G⁻¹` and the projected norms for the current declared set; `false` if `G` is singular.
    fn prepare_reconstruction(&mut self) -> bool {
        let (model, n, k) = (&self.model, self.model.n, self.declared.len);
        let sensors = self.declared.sensors;
        let cross = |i: usize, j: usize| {
            // w_iᵀ S_r⁻¹ w_j = ‖w_i‖ ‖w_j‖ (S_r⁻¹ w̄_i)ᵀ w̄_j.
            model.w_norm[i]
                * model.w_norm[j]
                * dot(
                    &model.sinv_wbar[i * n..(i + 1) * n],
                    &model.wbar[j * n..(j + 1) * n],
                )
        };
        let mut g = [0.0; MAX_DECLARED * MAX_DECLARED];
        for a in 0..k {
            for b in 0..k {
                g[a * k + b] = cross(sensors[a], sensors[b]);
            }
        }
        if !invert_small(&g, k, &mut self.declared.g_inv) {
            return false;
        }
        let g_inv = self.declared.g_inv;
        for i in 0..n {
            if sensors[..k].contains(&i) {
                self.state.projected_norm[i] = 1.0;
                continue;
            }
            // ‖P_D w̄_ρi‖² = 1 − vᵀ G⁻¹ v, v_j = w̄_ρiᵀ w_ρj = w_iᵀ S_r⁻¹ w_j / ‖w_ρi‖.
            let mut v = [0.0; MAX_DECLARED];
            for (va, &j) in v.iter_mut().zip(&sensors[..k]) {
                *va = cross(i, j) / model.wrho_norm[i];
            }
            let mut quad = 0.0;
            for a in 0..k {
                for b in 0..k {
                    quad += v[a] * g_inv[a * k + b] * v[b];
                }
            }
            let norm2 = 1.0 - quad;
            // A direction inside the declared span carries no new information: it never alarms.
            self.state.projected_norm[i] = if norm2 > 1e-9 {
                libm::sqrt(norm2)
            } else {
                f64::INFINITY
            };
        }
        true
    }

    /// Declared sensors get an infinite error (the bank cannot pick them) and, where a method
    /// isolated one, the isolation moves to the undeclared sensor with the smallest error.
    fn mask_declared(&mut self, isolations: &mut [Option<Isolation>; Method::COUNT]) {
        let n = self.model.n;
        let declared = &self.declared.sensors[..self.declared.len];
        for (method, (errors, slot)) in Method::ALL.into_iter().zip(
            self.state
                .errors
                .chunks_exact_mut(n)
                .zip(isolations.iter_mut()),
        ) {
            for &j in declared {
                errors[j] = f64::INFINITY;
            }
            if slot.is_some_and(|iso| declared.contains(&iso.sensor)) {
                let best = errors.iter().enumerate().filter(|(_, e)| !e.is_nan()).fold(
                    None,
                    |best: Option<(usize, f64)>, (i, &e)| match best {
                        Some((_, b)) if b <= e => best,
                        _ => Some((i, e)),
                    },
                );
                *slot = best
                    .filter(|&(i, _)| !declared.contains(&i))
                    .and_then(|(i, _)| self.model.amplitude(method, &self.frame, i));
            }
        }
    }

    fn declarations(&self, with_amplitude: bool) -> Declarations {
        let mut out = Declarations::EMPTY;
        let k = self.declared.len;
        for a in 0..k {
            let j = self.declared.sensors[a];
            out.items[a] = Declared {
                sensor: j,
                amplitude: with_amplitude.then(|| self.declared.amplitude[a] * self.model.std_x[j]),
            };
        }
        out.len = k;
        out
    }

    /// Starts the bank now (ideal detection at `k_f`): the next [`Monitor::step`] is its first
    /// update. Does nothing if it is already running.
    pub fn trigger(&mut self) {
        if !self.active {
            self.start();
        }
    }

    fn start(&mut self) {
        self.bank.reset();
        self.active = true;
        self.quiet = 0;
    }

    /// Back to the initial state: no history, no bias, bank stopped at eq 43, no declaration,
    /// sample 0.
    pub fn reset(&mut self) {
        self.declared.len = 0;
        self.prepare_reconstruction();
        self.new_segment();
        self.bank.reset();
        self.active = false;
        self.sample = 0;
    }

    /// A new segment of data after a gap: the bias tracker, the averages and the detector
    /// restart and an undeclared bank stops; declarations stand.
    pub fn new_segment(&mut self) {
        self.detector.reset();
        self.state.averages.fill(0.0);
        self.state.bias.fill(0.0);
        self.tracked = 0;
        self.quiet = 0;
        if self.active {
            self.active = false;
            self.bank.reset();
        }
    }

    /// Copies the whole dynamic state (detector, bias, averages, bank, declarations, sample
    /// counter) of `other`, a monitor of the same model, calibration and configuration, so that
    /// both continue identically: a campaign runs a clean flight once and branches at each onset.
    pub fn copy_state_from(&mut self, other: &Monitor<'_>) -> Result<(), Error> {
        if other.model.n != self.model.n || other.model.m != self.model.m {
            return Err(Error::Length {
                what: "monitor",
                expected: Self::storage_len(self.model.n, self.model.m),
                found: Self::storage_len(other.model.n, other.model.m),
            });
        }
        if other.config != self.config {
            return Err(Error::InvalidParameter {
                what: "monitor configuration (differs between the monitors)",
            });
        }
        self.state.bias.copy_from_slice(other.state.bias);
        self.state.averages.copy_from_slice(other.state.averages);
        self.state
            .projected_norm
            .copy_from_slice(other.state.projected_norm);
        self.bank.copy_from(&other.bank)?;
        self.detector = other.detector.clone();
        self.active = other.active;
        self.quiet = other.quiet;
        self.tracked = other.tracked;
        self.declared = other.declared;
        self.sample = other.sample;
        Ok(())
    }

    /// Current beliefs of the chosen method's bank into `out` (n); `1/n` each while stopped.
    pub fn beliefs(&self, out: &mut [f64]) -> Result<(), Error> {
        self.bank.beliefs(out)
    }

    /// The fast averaged directional statistics `m_i` (n): whitened projections for the
    /// undeclared sensors, t-ratios of the reconstruction for the declared ones.
    pub fn averages(&self) -> &[f64] {
        &self.state.averages[..self.model.n]
    }

    /// The slow averages `M_i` (n; zeros without them).
    pub fn slow_averages(&self) -> &[f64] {
        &self.state.averages[self.model.n..]
    }

    /// The tracked bias `b` of the primary residual (n, normalised units).
    pub fn bias(&self) -> &[f64] {
        self.state.bias
    }

    /// The frame of the last usable sample: bias-corrected and reconstructed `r`, `ρ`.
    pub fn frame(&self) -> &Frame<'s> {
        &self.frame
    }

    /// The prepared model (for [`PreparedModel::isolate`] and friends on other frames).
    pub fn model(&self) -> &PreparedModel<'s> {
        &self.model
    }

    /// The parameters.
    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }
}
