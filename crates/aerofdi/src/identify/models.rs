//! The linear sensor models (§7) from the reduced Gram matrices: each sensor's regressors chosen
//! stepwise on the training Gram matrix, the model size by the smallest validation RMSE over the
//! nested stepwise models (Fig. 2), W_x and W_u of eq 6 from the chosen fits. Everything here
//! reads only the (small) Gram matrices, never a flight.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::least_squares::SubsetFit;
use super::standardize::{Gram, matrix_rows};
use super::stepwise;
use crate::config::Config;
use crate::error::{Error, IdentifyErrorKind, Result};
use crate::model::SensorSelection;

/// The sensor models: x̂ = W_x x + W_u u in z-scored units, and how each was chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorModels {
    /// n × n, zero diagonal.
    #[serde(with = "matrix_rows")]
    pub wx: DMatrix<f64>,
    /// n × m, as rows.
    pub wu: Vec<Vec<f64>>,
    /// Per sensor; `train_rmse` and `validation_rmse` are filled from the residual sums later.
    pub selection: Vec<SensorSelection>,
}

impl SensorModels {
    /// Selects and sizes every sensor's model of `config` from the training Gram matrix and, if
    /// there are validation flights, theirs.
    pub fn select(
        config: &Config,
        train: &Gram,
        validation: Option<&Gram>,
    ) -> Result<SensorModels> {
        let (n, m) = (config.sensors.len(), config.inputs.len());
        let names: Vec<String> = config
            .sensor_names()
            .into_iter()
            .chain(config.input_names())
            .collect();
        let regressors = n + m - 1;
        if train.samples <= regressors {
            return Err(Error::identify(
                IdentifyErrorKind::FewerSamplesThanRegressors {
                    samples: train.samples,
                    regressors,
                },
            ));
        }
        let mut wx = DMatrix::<f64>::zeros(n, n);
        let mut wu = vec![vec![0.0; m]; n];
        let mut selection = Vec::with_capacity(n);
        for i in 0..n {
            let candidates: Vec<usize> = (0..n + m).filter(|&j| j != i).collect();
            let chosen = stepwise::select(
                &train.matrix,
                train.samples,
                i,
                &candidates,
                &config.stepwise,
            );
            let nested: Vec<SubsetFit> = (0..=chosen.order.len())
                .map(|k| {
                    SubsetFit::new(&train.matrix, i, &chosen.order[..k]).ok_or_else(|| {
                        Error::identify(IdentifyErrorKind::Collinear {
                            sensor: names[i].clone(),
                            regressors: chosen.order[..k]
                                .iter()
                                .map(|&j| names[j].clone())
                                .collect(),
                        })
                    })
                })
                .collect::<Result<_>>()?;
            let train_rmse: Vec<f64> = nested
                .iter()
                .map(|f| (f.rss / train.samples as f64).sqrt())
                .collect();
            let validation_rmse: Vec<f64> = match validation {
                Some(v) => nested
                    .iter()
                    .map(|f| (f.sse_on(&v.matrix, i) / v.samples as f64).sqrt())
                    .collect(),
                None => Vec::new(),
            };
            let size = if validation_rmse.is_empty() {
                chosen.order.len()
            } else {
                argmin_first(&validation_rmse)
            };
            let model = &nested[size];
            for (&j, &c) in model.regressors.iter().zip(&model.coef) {
                if j < n {
                    wx[(i, j)] = c;
                } else {
                    wu[i][j - n] = c;
                }
            }
            selection.push(SensorSelection {
                sensor: names[i].clone(),
                stepwise_order: chosen.order.iter().map(|&j| names[j].clone()).collect(),
                stepwise_converged: chosen.converged,
                regressors: model.regressors.iter().map(|&j| names[j].clone()).collect(),
                train_rmse_by_size: train_rmse,
                validation_rmse_by_size: validation_rmse,
                train_rmse: 0.0,
                validation_rmse: None,
            });
        }
        Ok(SensorModels { wx, wu, selection })
    }

    /// W = I − W_x (eq 6).
    pub fn w(&self) -> DMatrix<f64> {
        let n = self.wx.nrows();
        DMatrix::<f64>::identity(n, n) - &self.wx
    }

    /// W_u as a matrix.
    pub fn wu_matrix(&self) -> DMatrix<f64> {
        let (n, m) = (self.wu.len(), self.wu.first().map_or(0, Vec::len));
        DMatrix::from_fn(n, m, |i, j| self.wu[i][j])
    }
}

/// Index of the smallest value; the first among equals (the smaller model).
fn argmin_first(values: &[f64]) -> usize {
    let mut best = 0;
    for (k, v) in values.iter().enumerate() {
        if *v < values[best] {
            best = k;
        }
    }
    best
}
