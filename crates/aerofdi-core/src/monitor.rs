//! The online monitor: per sample, residuals → detector → the four isolators → the Bayesian
//! bank of the chosen method → a [`Diagnosis`]. Everything lives in one caller-owned buffer of
//! [`Monitor::storage_len`]`(n, m)` values; `step` allocates nothing and is O(n² + nm).
//!
//! **Non-finite samples.** If a raw value is NaN or infinite, or the residual norms overflow,
//! the sample is *skipped*: the detector, the bank and the declaration are untouched, the
//! diagnosis has `skipped = true`, no isolation and no amplitude, and the sample counter still
//! advances. Only wrong slice lengths are errors.
//!
//! **Activation.** The bank starts (eq 43, beliefs `1/n`) on the first detector alarm with
//! [`Activation::Detector`], or when [`Monitor::trigger`] is called (ideal detection at `k_f`, as
//! in the fault campaigns) with either activation. The starting sample already updates it.
//! Once started, the bank keeps running until [`Monitor::reset`].

use crate::belief::{BeliefBank, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD, Scaling};
use crate::detect::{Detector, DetectorConfig};
use crate::error::{check_finite, check_len};
use crate::{Error, Frame, Isolation, Method, Model, ModelView, Validity};

/// What starts the Bayesian bank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// The first detector alarm, or [`Monitor::trigger`].
    Detector,
    /// Only [`Monitor::trigger`]; the detector still runs and is reported.
    External,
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
    /// The detector.
    pub detector: DetectorConfig,
    /// What starts the bank.
    pub activation: Activation,
    /// With [`Activation::Detector`]: a bank that has declared nothing stops (back to eq 43)
    /// after this many consecutive usable samples without a detector alarm, so that a passing
    /// false alarm does not leave it running for the rest of the flight. 0 keeps it running
    /// until [`Monitor::reset`] (the paper's reading, where detection is ideal).
    pub release: u32,
}

impl MonitorConfig {
    /// Defaults: `α = ln 2`, threshold 0.7, [`Activation::Detector`].
    pub const fn new(method: Method, detector: DetectorConfig) -> Self {
        MonitorConfig {
            method,
            alpha: DEFAULT_ALPHA,
            belief_threshold: DEFAULT_BELIEF_THRESHOLD,
            detector,
            activation: Activation::Detector,
            release: 0,
        }
    }
}

/// Fault-free calibration of the distance methods (§5.2.1): for each sensor, the mean over the
/// training samples of the error that [`Model::isolate`] returns (`min(e_i⁺, e_i⁻)`).
#[derive(Debug, Clone, Copy)]
pub struct Calibration<'a> {
    /// Mean Maha-Pr distance per sensor (n, all > 0).
    pub mean_distance_maha_pr: &'a [f64],
    /// Mean Maha-Tr distance per sensor (n, all > 0).
    pub mean_distance_maha_tr: &'a [f64],
}

/// The sensor declared faulty by the bank.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Declared {
    /// The declared sensor.
    pub sensor: usize,
    /// The chosen method's amplitude estimate for it on this sample, in the sensor's unit
    /// (eq 45); `None` on a skipped sample.
    pub amplitude: Option<f64>,
}

/// The monitor's output for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnosis {
    /// Index of this sample since the last reset (skipped samples included).
    pub sample: u64,
    /// The sample had a non-finite value and was skipped.
    pub skipped: bool,
    /// `‖ρ‖²` (NaN when skipped).
    pub statistic: f64,
    /// The detector's M-of-N alarm.
    pub detected: bool,
    /// The bank is running.
    pub active: bool,
    /// The declared sensor, if any.
    pub declared: Option<Declared>,
    /// `i_F` and `Â` of each method on this sample, indexed by [`Method::index`].
    pub isolations: [Option<Isolation>; 4],
}

impl Diagnosis {
    /// The isolation by `method` on this sample.
    pub fn isolation(&self, method: Method) -> Option<Isolation> {
        self.isolations[method.index()]
    }
}

/// The online monitor.
#[derive(Debug)]
pub struct Monitor<'s> {
    model: Model<'s>,
    frame: Frame<'s>,
    bank: BeliefBank<'s>,
    errors: &'s mut [f64],
    mean_maha_pr: &'s [f64],
    mean_maha_tr: &'s [f64],
    detector: Detector,
    config: MonitorConfig,
    active: bool,
    /// Consecutive usable samples without an alarm while the bank runs undeclared.
    quiet: u32,
    sample: u64,
}

impl<'s> Monitor<'s> {
    /// Number of `f64` a monitor needs: the model, a frame, the bank (n), the errors of the four
    /// methods (4n) and the two calibration vectors (2n), saturating.
    pub const fn storage_len(n: usize, m: usize) -> usize {
        Model::storage_len(n, m)
            .saturating_add(Frame::len(n, m))
            .saturating_add(n.saturating_mul(7))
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
        for (what, means) in [
            ("mean_distance_maha_pr", calibration.mean_distance_maha_pr),
            ("mean_distance_maha_tr", calibration.mean_distance_maha_tr),
        ] {
            check_len(what, means, n)?;
            check_finite(what, means)?;
            if let Some(index) = means.iter().position(|&v| v <= 0.0) {
                return Err(Error::NotPositive { what, index });
            }
        }
        let detector = Detector::new(config.detector)?;
        let alpha = if config.method.is_distance() {
            config.alpha
        } else {
            DEFAULT_ALPHA
        };
        let (model_buf, rest) = storage.split_at_mut(Model::storage_len(n, m));
        let (frame_buf, rest) = rest.split_at_mut(Frame::len(n, m));
        let (bank_buf, rest) = rest.split_at_mut(n);
        let (errors, rest) = rest.split_at_mut(4 * n);
        let (mean_pr, mean_tr) = rest.split_at_mut(n);
        mean_pr.copy_from_slice(calibration.mean_distance_maha_pr);
        mean_tr.copy_from_slice(calibration.mean_distance_maha_tr);
        Ok(Monitor {
            model: Model::new(view, model_buf)?,
            frame: Frame::new(n, m, frame_buf)?,
            bank: BeliefBank::new(bank_buf, alpha, config.belief_threshold)?,
            errors,
            mean_maha_pr: mean_pr,
            mean_maha_tr: mean_tr,
            detector,
            config,
            active: false,
            quiet: 0,
            sample: 0,
        })
    }

    /// Processes one raw sample: `x_raw` (n sensors) and `u_raw` (m inputs), in their units.
    pub fn step(&mut self, x_raw: &[f64], u_raw: &[f64]) -> Result<Diagnosis, Error> {
        let validity = self.model.load(&mut self.frame, x_raw, u_raw)?;
        let sample = self.sample;
        self.sample = self.sample.wrapping_add(1);
        let mut diagnosis = Diagnosis {
            sample,
            skipped: validity == Validity::NonFinite,
            statistic: f64::NAN,
            detected: self.detector.alarm(),
            active: self.active,
            declared: self.bank.declared().map(|sensor| Declared {
                sensor,
                amplitude: None,
            }),
            isolations: [None; 4],
        };
        if diagnosis.skipped {
            return Ok(diagnosis);
        }
        diagnosis.statistic = self.frame.statistic();
        diagnosis.detected = self.detector.update(diagnosis.statistic);
        let by_detector = self.config.activation == Activation::Detector;
        if self.active && by_detector && self.config.release > 0 && self.bank.declared().is_none() {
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
        if diagnosis.detected && !self.active && by_detector {
            self.start();
        }
        let chosen = self.config.method;
        // All four at once (Maha-Tr and RBE-Tr share their projections); the chosen method's
        // errors feed the bank.
        diagnosis.isolations = self.model.isolate_all(&self.frame, self.errors)?;
        let n = self.model.n();
        if self.active
            && diagnosis.isolation(chosen).is_some()
            && let Some(errors) = self.errors.chunks_exact(n).nth(chosen.index())
        {
            let scaling = match chosen {
                Method::MahaPr => Scaling::ByMean(self.mean_maha_pr),
                Method::MahaTr => Scaling::ByMean(self.mean_maha_tr),
                Method::RbePr | Method::RbeTr => Scaling::BySecondSmallest,
            };
            self.bank.update(errors, scaling)?;
        }
        diagnosis.active = self.active;
        diagnosis.declared = self.bank.declared().map(|sensor| Declared {
            sensor,
            amplitude: self
                .model
                .amplitude(chosen, &self.frame, sensor)
                .map(|a| a.amplitude),
        });
        Ok(diagnosis)
    }

    /// Starts the bank now (ideal detection at `k_f`): the next [`Monitor::step`] is its first
    /// update. Does nothing if it is already running.
    pub fn trigger(&mut self) {
        if !self.active {
            self.start();
        }
    }

    /// Back to the initial state: no history, bank stopped at eq 43, no declaration, sample 0.
    pub fn reset(&mut self) {
        self.detector.reset();
        self.bank.reset();
        self.active = false;
        self.quiet = 0;
        self.sample = 0;
    }

    fn start(&mut self) {
        self.bank.reset();
        self.active = true;
        self.quiet = 0;
    }

    /// Current beliefs of the chosen method's bank into `out` (n); `1/n` each before activation.
    pub fn beliefs(&self, out: &mut [f64]) -> Result<(), Error> {
        self.bank.beliefs(out)
    }

    /// The prepared model (for [`Model::isolate`] and friends on other frames).
    pub fn model(&self) -> &Model<'s> {
        &self.model
    }

    /// The parameters.
    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }
}
