//! The bridge from a [`ModelFile`] to the `no_std` core: flat buffers the core borrows, and the
//! monitor settings the model records. [`ModelBuffers`] is the one place that builds the core's
//! monitors and sessions; public are it and [`core_error`], the rest is the crate's.

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Frame, Method, ModelView, Monitor, MonitorConfig,
    PreparedModel, Session, SessionConfig, Statistic, Validity,
};

use crate::config::{DetectionConfig, DetectionStatistic};

use crate::error::{DataErrorKind, Error, Result};
use crate::model::ModelFile;

/// A model's matrices as the row-major slices [`ModelView`] borrows.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBuffers {
    n: usize,
    m: usize,
    mean_x: Vec<f64>,
    std_x: Vec<f64>,
    mean_u: Vec<f64>,
    std_u: Vec<f64>,
    w: Vec<f64>,
    wu: Vec<f64>,
    s_r: Vec<f64>,
    w_t: Vec<f64>,
    mean_distance_maha_pr: Vec<f64>,
    mean_distance_maha_tr: Vec<f64>,
    direction_thresholds: Vec<f64>,
    slow_direction_thresholds: Vec<f64>,
    detector: DetectorConfig,
    alpha: f64,
    belief_threshold: f64,
    timing: Timing,
    /// `[data] segment_gap_s`.
    segment_gap_s: f64,
}

/// The detection settings of `[detection]` in the core's units: sample weights and counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Timing {
    pub statistic: Statistic,
    /// `λ_d = min(1, Ts / average_s)`.
    pub average: f64,
    /// `λ_s = min(1, Ts / slow_average_s)` (0: none).
    pub slow_average: f64,
    /// `λ_b = Ts / bias_time_constant_s` (0: off).
    pub bias: f64,
    /// `release_s / Ts`, rounded.
    pub release: u32,
    /// `clear_s / Ts`, rounded.
    pub clear: u32,
}

impl Timing {
    /// The core's view of `settings` at `sample_time` seconds per sample.
    pub(crate) fn new(settings: &DetectionConfig, sample_time: f64) -> Timing {
        // Saturating float-to-int conversions: a huge time means "never".
        let samples = |seconds: f64| (seconds / sample_time).round() as u32;
        Timing {
            statistic: match settings.statistic {
                DetectionStatistic::Directional => Statistic::Directional,
                DetectionStatistic::Norm => Statistic::Norm,
            },
            average: (sample_time / settings.average_s).min(1.0),
            slow_average: if settings.slow_average_s > 0.0 {
                (sample_time / settings.slow_average_s).min(1.0)
            } else {
                0.0
            },
            bias: if settings.bias_time_constant_s > 0.0 {
                (sample_time / settings.bias_time_constant_s).min(1.0)
            } else {
                0.0
            },
            release: samples(settings.release_s),
            clear: samples(settings.clear_s),
        }
    }
}

impl ModelBuffers {
    /// Copies what the core needs out of `model` (W = I − W_x is formed here).
    pub fn new(model: &ModelFile) -> ModelBuffers {
        let n = model.n_x();
        ModelBuffers {
            n,
            m: model.n_u(),
            mean_x: model.sensors.iter().map(|s| s.mean).collect(),
            std_x: model.sensors.iter().map(|s| s.std).collect(),
            mean_u: model.inputs.iter().map(|s| s.mean).collect(),
            std_u: model.inputs.iter().map(|s| s.std).collect(),
            w: model.w(),
            wu: ModelFile::flat(&model.wu),
            s_r: ModelFile::flat(&model.residual_covariance),
            w_t: ModelFile::flat(&model.transform),
            mean_distance_maha_pr: model.calibration.mean_distance_maha_pr.clone(),
            mean_distance_maha_tr: model.calibration.mean_distance_maha_tr.clone(),
            direction_thresholds: model.detection.direction_thresholds.clone(),
            slow_direction_thresholds: model.detection.slow_direction_thresholds.clone(),
            detector: DetectorConfig {
                threshold: model.detection.threshold,
                persistence: model.config.detection.persistence_m,
                window: model.config.detection.persistence_n,
            },
            alpha: model.bayes.alpha_distance,
            belief_threshold: model.bayes.threshold,
            timing: Timing::new(&model.config.detection, model.sample_time),
            segment_gap_s: model.config.data.segment_gap_s,
        }
    }

    /// The same model with other detector thresholds: on the statistic, and on the fast and
    /// slow directional averages.
    pub fn with_thresholds(&self, threshold: f64, fast: &[f64], slow: &[f64]) -> ModelBuffers {
        ModelBuffers {
            detector: DetectorConfig {
                threshold,
                ..self.detector
            },
            direction_thresholds: fast.to_vec(),
            slow_direction_thresholds: slow.to_vec(),
            ..self.clone()
        }
    }

    /// The core's view of the model.
    pub fn view(&self) -> ModelView<'_> {
        ModelView {
            n: self.n,
            m: self.m,
            mean_x: &self.mean_x,
            std_x: &self.std_x,
            mean_u: &self.mean_u,
            std_u: &self.std_u,
            w: &self.w,
            wu: &self.wu,
            s_r: &self.s_r,
            w_t: &self.w_t,
        }
    }

    /// The fault-free calibration of the distance methods.
    pub fn calibration(&self) -> Calibration<'_> {
        Calibration {
            mean_distance_maha_pr: &self.mean_distance_maha_pr,
            mean_distance_maha_tr: &self.mean_distance_maha_tr,
            direction_thresholds: &self.direction_thresholds,
            slow_direction_thresholds: &self.slow_direction_thresholds,
        }
    }

    /// The model's monitor settings for `method` and `activation`.
    pub fn monitor_config(&self, method: Method, activation: Activation) -> MonitorConfig {
        MonitorConfig {
            method,
            alpha: self.alpha,
            belief_threshold: self.belief_threshold,
            statistic: self.timing.statistic,
            detector: self.detector,
            average: self.timing.average,
            slow_average: self.timing.slow_average,
            bias: self.timing.bias,
            activation,
            all_isolations: true,
            release: self.timing.release,
            clear: self.timing.clear,
        }
    }

    /// Checks that the core accepts the model (positive definite S_r, W_t whitening it, the
    /// directions, the calibration and the monitor settings) by building a monitor.
    pub fn check_with_core(&self) -> std::result::Result<(), aerofdi_core::Error> {
        let mut storage = self.monitor_storage();
        self.new_monitor(Method::RbeTr, Activation::Detector, true, &mut storage)
            .map(|_| ())
    }

    /// The one place the std crate builds a core monitor.
    fn new_monitor<'s>(
        &self,
        method: Method,
        activation: Activation,
        all_isolations: bool,
        storage: &'s mut [f64],
    ) -> std::result::Result<Monitor<'s>, aerofdi_core::Error> {
        let config = MonitorConfig {
            all_isolations,
            ..self.monitor_config(method, activation)
        };
        Monitor::new(&self.view(), &self.calibration(), config, storage)
    }

    /// A monitoring session of the model for `method` in `storage` (from
    /// [`ModelBuffers::monitor_storage`]): segments at the model's `[data] segment_gap_s`; with
    /// `trigger_at`, the bank starts at the first used row at or after it
    /// ([`Activation::External`]), else at the detector's alarms. `all_isolations` as in
    /// [`MonitorConfig::all_isolations`]. `model_path` names the model in core errors.
    pub fn session<'s>(
        &self,
        method: Method,
        trigger_at: Option<f64>,
        all_isolations: bool,
        storage: &'s mut [f64],
        model_path: &std::path::Path,
    ) -> Result<Session<'s>> {
        let activation = match trigger_at {
            Some(_) => Activation::External,
            None => Activation::Detector,
        };
        let config = MonitorConfig {
            all_isolations,
            ..self.monitor_config(method, activation)
        };
        let rules = SessionConfig {
            segment_gap_s: self.segment_gap_s,
            trigger_at,
        };
        Session::new(&self.view(), &self.calibration(), config, rules, storage)
            .map_err(core_error_in(model_path))
    }

    /// A buffer of the length a [`Monitor`] of this model needs.
    pub fn monitor_storage(&self) -> Vec<f64> {
        vec![0.0; Monitor::storage_len(self.n, self.m)]
    }

    /// A buffer of the length a prepared [`aerofdi_core::PreparedModel`] needs.
    pub fn model_storage(&self) -> Vec<f64> {
        vec![0.0; aerofdi_core::PreparedModel::storage_len(self.n, self.m)]
    }

    /// A prepared core model in `storage` (from [`ModelBuffers::model_storage`]).
    pub fn prepare<'s>(&self, storage: &'s mut [f64]) -> Result<aerofdi_core::PreparedModel<'s>> {
        aerofdi_core::PreparedModel::new(&self.view(), storage).map_err(core_error)
    }

    /// Loads every used row of `flight` into the prepared model (z-scores, `r`, `ρ`: eq 44, 6,
    /// 25) and calls `each(row, frame, model)` for the rows whose values are finite (the others
    /// are skipped, as the monitor skips them).
    pub fn each_frame(
        &self,
        flight: &crate::data::Flight,
        mut each: impl FnMut(usize, &Frame<'_>, &PreparedModel<'_>) -> Result<()>,
    ) -> Result<()> {
        let mut storage = self.model_storage();
        let core = self.prepare(&mut storage)?;
        let mut frame_buf = vec![0.0; Frame::len(self.n, self.m)];
        let mut frame = Frame::new(self.n, self.m, &mut frame_buf).map_err(core_error)?;
        for k in flight.used_indices() {
            let valid = core
                .load(&mut frame, flight.x_row(k), flight.u_row(k))
                .map_err(core_error)?;
            if valid == Validity::Finite {
                each(k, &frame, &core)?;
            }
        }
        Ok(())
    }

    /// A monitor in `storage` (from [`ModelBuffers::monitor_storage`]).
    pub fn monitor<'s>(
        &self,
        method: Method,
        activation: Activation,
        storage: &'s mut [f64],
    ) -> Result<Monitor<'s>> {
        self.new_monitor(method, activation, true, storage)
            .map_err(core_error)
    }
}

/// A core error on a model that passed [`ModelFile::check`] means the model file is inconsistent
/// (e.g. W_t does not whiten S_r); `path` names the model file.
pub(crate) fn core_error_in(path: &std::path::Path) -> impl Fn(aerofdi_core::Error) -> Error + '_ {
    move |source| Error::Core {
        path: path.to_path_buf(),
        source,
    }
}

/// `core_error_in` for a model in memory, whose every path was checked when it was read or
/// fitted: a failure here is a programming error, reported as such rather than a panic.
pub fn core_error(e: aerofdi_core::Error) -> Error {
    core_error_in(MODEL_IN_MEMORY.as_ref())(e)
}

/// How errors name a model in memory (see [`core_error`]).
pub(crate) const MODEL_IN_MEMORY: &str = "<model in memory>";

/// Where a new segment of data begins (after a gap between used samples longer than `[data]
/// segment_gap_s`): the core's rule, shared with its [`Session`].
pub(crate) use aerofdi_core::Segments;

/// A row the core's [`Session`] refused, as the error users see: a time error names the time
/// (and the previous row's) at `data` (a flight, or the model for the owned monitor), any other
/// refusal is a core error on the model at `model_path`.
pub(crate) fn row_error(
    e: aerofdi_core::Error,
    time: f64,
    previous: Option<f64>,
    data: &std::path::Path,
    model_path: &std::path::Path,
) -> Error {
    match (e, previous) {
        (aerofdi_core::Error::TimeNotFinite, _) => {
            Error::data(data, DataErrorKind::RowTimeNotFinite { time })
        }
        (aerofdi_core::Error::TimeNotAfter, Some(previous)) => {
            Error::data(data, DataErrorKind::RowTimeNotAfter { time, previous })
        }
        (source, _) => core_error_in(model_path)(source),
    }
}

/// Runs `monitor` over the used samples of `flight`, restarting it at each segment (gaps longer
/// than `gap_s`), and calls `each(row, diagnosis, monitor)` after every step. Returns the segment
/// counter.
pub(crate) fn replay(
    monitor: &mut Monitor<'_>,
    flight: &crate::data::Flight,
    gap_s: f64,
    mut each: impl FnMut(usize, &aerofdi_core::Diagnosis, &Monitor<'_>),
) -> Result<Segments> {
    let mut segments = Segments::new(gap_s);
    for k in flight.used_indices() {
        if segments.starts(flight.time[k]) {
            monitor.new_segment();
        }
        let d = monitor
            .step(flight.x_row(k), flight.u_row(k))
            .map_err(core_error)?;
        each(k, &d, monitor);
    }
    Ok(segments)
}
