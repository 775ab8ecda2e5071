//! The model file's content: what a fit found, as the JSON document stores it, and the checks of
//! its shapes and values (the core's own check is [`ModelFile::from_json`]'s, in `read.rs`).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::{FileRecord, ModelErrorKind};
use crate::config::{BayesConfig, Config, SampleRule, StepwiseConfig};
use crate::data::Flight;
use crate::error::{Error, Result};

/// A fitted model, as stored in the model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Always [`FORMAT`](crate::model::FORMAT).
    pub format: String,
    /// Always [`VERSION`](crate::model::VERSION).
    pub version: u32,
    /// The configuration's `name`.
    pub name: String,
    /// The tool and version that wrote the file.
    pub created_by: String,
    pub time_column: String,
    /// Sample time of the flights, seconds.
    pub sample_time: f64,
    /// Which rows are used (§6); all rows when absent.
    pub sample_rule: Option<SampleRule>,
    /// Sensors x in model order, with their z-scoring statistics (eq 44) and A_M.
    pub sensors: Vec<Signal>,
    /// Inputs u in model order, with their z-scoring statistics.
    pub inputs: Vec<Signal>,
    /// W_x (n_x × n_x, eq 3): row i is the model of sensor i in normalised units; zero diagonal.
    pub wx: Vec<Vec<f64>>,
    /// W_u (n_x × n_u, eq 3).
    pub wu: Vec<Vec<f64>>,
    /// S_r (eq 24): sample covariance of the fault-free training residuals.
    pub residual_covariance: Vec<Vec<f64>>,
    /// W_t (eq 30–31).
    pub transform: Vec<Vec<f64>>,
    /// Generalized eigenvalues Λ of eq 31, in decreasing order.
    pub eigenvalues: Vec<f64>,
    /// How the model size of each sensor was chosen.
    pub size_rule: SizeRule,
    /// Regressor selection and RMSE of each sensor's model (Table 3–4, Fig. 2–3).
    pub selection: Vec<SensorSelection>,
    pub stepwise: StepwiseConfig,
    pub bayes: BayesConfig,
    pub detection: Detection,
    /// Fault-free statistics that scale the Bayesian bank's inputs (§5.2.1).
    pub calibration: MeanDistances,
    pub training_files: Vec<FileRecord>,
    pub validation_files: Vec<FileRecord>,
    /// The configuration of the fit, verbatim: flights are read again with it (signal sources,
    /// conversions, resampling, sample rule, flight phases).
    pub config: Config,
}

/// A sensor or input: name, unit and the z-scoring statistics of the training data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Signal {
    pub name: String,
    pub unit: String,
    pub mean: f64,
    /// Sample standard deviation (n − 1).
    pub std: f64,
    /// A_M, for sensors that have one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_fault: Option<f64>,
}

/// The rule that chose each sensor's model size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SizeRule {
    /// The nested model (along the entering order) with the smallest validation RMSE (§7).
    MinimumValidationRmse,
    /// No validation flights: every regressor the stepwise selection kept.
    Stepwise,
}

/// The regressors of one sensor's model and how well the nested models fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSelection {
    pub sensor: String,
    /// Every regressor the stepwise selection kept, in the order they entered.
    pub stepwise_order: Vec<String>,
    /// False when the stepwise selection hit `max_steps`.
    pub stepwise_converged: bool,
    /// The regressors of the model: the first `regressors.len()` of `stepwise_order`.
    pub regressors: Vec<String>,
    /// Training RMSE (eq 47, normalised) of the nested models with 0, 1, … regressors.
    pub train_rmse_by_size: Vec<f64>,
    /// Validation RMSE of the same nested models; empty without validation flights.
    pub validation_rmse_by_size: Vec<f64>,
    /// RMSE of the chosen model on the training flights.
    pub train_rmse: f64,
    /// RMSE of the chosen model on the validation flights.
    pub validation_rmse: Option<f64>,
}

/// The detector's calibration (its settings are `config.detection`): thresholds set on the
/// fault-free calibration flights and the false alarms measured there with them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Detection {
    /// Threshold of the M-of-N test on the statistic: on ‖ρ‖² for the norm statistic, 1 for the
    /// directional one (whose scale is in `direction_thresholds`).
    pub threshold: f64,
    /// h_i of each sensor's fast averaged directional statistic (unused by the norm statistic).
    pub direction_thresholds: Vec<f64>,
    /// H_i of the slow averages (unused without them).
    pub slow_direction_thresholds: Vec<f64>,
    /// The share of fault-free calibration samples over each threshold before the margin.
    pub exceedance: f64,
    /// Per calibration flight, the alarms and declarations of the final monitor on it.
    pub calibration_flights: Vec<FalseAlarmRecord>,
}

/// What the calibrated monitor does on one fault-free calibration flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FalseAlarmRecord {
    pub path: PathBuf,
    /// `training` or `validation`.
    pub role: String,
    /// Used flight time, hours.
    pub hours: f64,
    /// Alarm episodes of the detector (with the default method's bank).
    pub detections: usize,
    /// Declarations per method, in the order maha-pr, maha-tr, rbe-pr, rbe-tr.
    pub declarations: Vec<usize>,
}

/// Mean fault-free distances min(e⁺, e⁻) per sensor, over the training samples (§5.2.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeanDistances {
    pub mean_distance_maha_pr: Vec<f64>,
    pub mean_distance_maha_tr: Vec<f64>,
}

impl ModelFile {
    /// Number of sensors n_x.
    pub fn n_x(&self) -> usize {
        self.sensors.len()
    }

    /// Number of inputs n_u.
    pub fn n_u(&self) -> usize {
        self.inputs.len()
    }

    /// Whether `flight` has this model's sensors and inputs (as a flight read with another
    /// configuration may not): an [`EvaluateErrorKind::FlightShape`](crate::error::EvaluateErrorKind::FlightShape) error naming it if not.
    pub fn check_flight(&self, flight: &Flight) -> Result<()> {
        flight
            .check_shape(self.n_x(), self.n_u())
            .map_err(|shape| Error::evaluate(shape.into()))
    }

    /// Checks shapes and values that the JSON types alone cannot.
    pub fn check(&self) -> std::result::Result<(), ModelErrorKind> {
        let (n, m) = (self.n_x(), self.n_u());
        if n < 2 {
            return Err(ModelErrorKind::TooFewSensors { got: n });
        }
        for (key, signals) in [("sensors", &self.sensors), ("inputs", &self.inputs)] {
            for s in signals.iter() {
                if !(s.mean.is_finite() && s.std.is_finite() && s.std > 0.0) {
                    return Err(ModelErrorKind::SignalScale {
                        key,
                        name: s.name.clone(),
                    });
                }
            }
        }
        check_matrix("wx", &self.wx, n, n)?;
        check_matrix("wu", &self.wu, n, m)?;
        check_matrix("residual_covariance", &self.residual_covariance, n, n)?;
        check_matrix("transform", &self.transform, n, n)?;
        for (i, row) in self.wx.iter().enumerate() {
            if row[i] != 0.0 {
                return Err(ModelErrorKind::NonZeroDiagonal {
                    index: i,
                    value: row[i],
                });
            }
        }
        let vectors = [
            ("eigenvalues", self.eigenvalues.len()),
            (
                "calibration.mean_distance_maha_pr",
                self.calibration.mean_distance_maha_pr.len(),
            ),
            (
                "calibration.mean_distance_maha_tr",
                self.calibration.mean_distance_maha_tr.len(),
            ),
            ("selection", self.selection.len()),
        ];
        for (key, len) in vectors {
            if len != n {
                return Err(ModelErrorKind::VectorLength {
                    key,
                    len,
                    expected: n,
                });
            }
        }
        let positive = self
            .calibration
            .mean_distance_maha_pr
            .iter()
            .chain(&self.calibration.mean_distance_maha_tr)
            .all(|d| d.is_finite() && *d > 0.0);
        if !positive {
            return Err(ModelErrorKind::CalibrationDistances);
        }
        let det = &self.detection;
        if !(det.threshold.is_finite() && det.threshold > 0.0) {
            return Err(ModelErrorKind::DetectionThreshold);
        }
        for (key, h) in [
            ("detection.direction_thresholds", &det.direction_thresholds),
            (
                "detection.slow_direction_thresholds",
                &det.slow_direction_thresholds,
            ),
        ] {
            if h.len() != n {
                return Err(ModelErrorKind::VectorLength {
                    key,
                    len: h.len(),
                    expected: n,
                });
            }
            if let Some(i) = h.iter().position(|h| !(h.is_finite() && *h > 0.0)) {
                return Err(ModelErrorKind::DirectionThreshold {
                    key,
                    index: i,
                    value: h[i],
                });
            }
        }
        if let Some(s) = self
            .sensors
            .iter()
            .find(|s| s.max_fault.is_some_and(|a| !(a.is_finite() && a > 0.0)))
        {
            return Err(ModelErrorKind::MaxFault {
                name: s.name.clone(),
            });
        }
        let positive = self.eigenvalues.iter().all(|v| v.is_finite() && *v >= 0.0);
        if !positive {
            return Err(ModelErrorKind::Eigenvalues);
        }
        if !(self.sample_time.is_finite() && self.sample_time > 0.0) {
            return Err(ModelErrorKind::SampleTime);
        }
        self.config
            .check_values()
            .map_err(|e| ModelErrorKind::Config {
                key: e.key,
                kind: e.kind,
            })?;
        let d = &self.config.data;
        let names = |signals: &[Signal]| signals.iter().map(|s| s.name.clone()).collect::<Vec<_>>();
        if d.time_column != self.time_column
            || d.sample_time != self.sample_time
            || d.use_when != self.sample_rule
            || self.config.sensor_names() != names(&self.sensors)
            || self.config.input_names() != names(&self.inputs)
        {
            return Err(ModelErrorKind::ConfigDisagrees);
        }
        Ok(())
    }

    /// W = I − W_x (eq 6), row-major.
    pub fn w(&self) -> Vec<f64> {
        let n = self.n_x();
        let mut w = ModelFile::flat(&self.wx);
        for (k, v) in w.iter_mut().enumerate() {
            *v = if k / n == k % n { 1.0 - *v } else { -*v };
        }
        w
    }

    /// Row-major copy of a matrix key, for the core's borrowed views.
    pub fn flat(rows: &[Vec<f64>]) -> Vec<f64> {
        rows.iter().flatten().copied().collect()
    }
}

fn check_matrix(
    key: &'static str,
    rows: &[Vec<f64>],
    n: usize,
    m: usize,
) -> std::result::Result<(), ModelErrorKind> {
    if rows.len() != n {
        return Err(ModelErrorKind::MatrixRows {
            key,
            rows: rows.len(),
            expected: n,
        });
    }
    for (i, row) in rows.iter().enumerate() {
        if row.len() != m {
            return Err(ModelErrorKind::MatrixRowLength {
                key,
                row: i,
                len: row.len(),
                expected: m,
            });
        }
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(ModelErrorKind::MatrixNotFinite {
                key,
                row: i,
                column: j,
            });
        }
    }
    Ok(())
}
