//! The bridge from a [`Model`] file to the `no_std` core: flat buffers the core borrows, and the
//! monitor settings the model records.

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Method, ModelView, Monitor, MonitorConfig,
};

use crate::error::{Error, Result};
use crate::model::Model;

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
    detector: DetectorConfig,
    alpha: f64,
    belief_threshold: f64,
    release: u32,
}

impl ModelBuffers {
    /// Copies what the core needs out of `model` (W = I − W_x is formed here).
    pub fn new(model: &Model) -> ModelBuffers {
        let n = model.n_x();
        ModelBuffers {
            n,
            m: model.n_u(),
            mean_x: model.sensors.iter().map(|s| s.mean).collect(),
            std_x: model.sensors.iter().map(|s| s.std).collect(),
            mean_u: model.inputs.iter().map(|s| s.mean).collect(),
            std_u: model.inputs.iter().map(|s| s.std).collect(),
            w: model.w(),
            wu: Model::flat(&model.wu),
            s_r: Model::flat(&model.residual_covariance),
            w_t: Model::flat(&model.transform),
            mean_distance_maha_pr: model.calibration.mean_distance_maha_pr.clone(),
            mean_distance_maha_tr: model.calibration.mean_distance_maha_tr.clone(),
            detector: DetectorConfig {
                threshold: model.detection.threshold,
                persistence: model.detection.persistence_m,
                window: model.detection.persistence_n,
            },
            alpha: model.bayes.alpha_distance,
            belief_threshold: model.bayes.threshold,
            // Saturating float-to-int conversion: a huge release means "never".
            release: (model.detection.release_s / model.sample_time).round() as u32,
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
        }
    }

    /// The model's monitor settings for `method` and `activation`.
    pub fn monitor_config(&self, method: Method, activation: Activation) -> MonitorConfig {
        MonitorConfig {
            method,
            alpha: self.alpha,
            belief_threshold: self.belief_threshold,
            detector: self.detector,
            activation,
            release: self.release,
        }
    }

    /// A buffer of the length a [`Monitor`] of this model needs.
    pub fn monitor_storage(&self) -> Vec<f64> {
        vec![0.0; Monitor::storage_len(self.n, self.m)]
    }

    /// A buffer of the length a prepared [`aerofdi_core::Model`] needs.
    pub fn model_storage(&self) -> Vec<f64> {
        vec![0.0; aerofdi_core::Model::storage_len(self.n, self.m)]
    }

    /// A prepared core model in `storage` (from [`ModelBuffers::model_storage`]).
    pub fn prepare<'s>(&self, storage: &'s mut [f64]) -> Result<aerofdi_core::Model<'s>> {
        aerofdi_core::Model::new(&self.view(), storage).map_err(core_error)
    }

    /// A monitor in `storage` (from [`ModelBuffers::monitor_storage`]).
    pub fn monitor<'s>(
        &self,
        method: Method,
        activation: Activation,
        storage: &'s mut [f64],
    ) -> Result<Monitor<'s>> {
        Monitor::new(
            &self.view(),
            &self.calibration(),
            self.monitor_config(method, activation),
            storage,
        )
        .map_err(core_error)
    }
}

/// A core error on a model that passed [`Model::check`] means the model file is inconsistent
/// (e.g. W_t does not whiten S_r).
pub fn core_error(e: aerofdi_core::Error) -> Error {
    Error::Model {
        path: "<model>".into(),
        message: format!("the model is not usable by the core: {e}"),
    }
}
