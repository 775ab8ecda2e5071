//! Identification (§7): from fault-free flights to a [`ModelFile`]. Z-score with pooled training
//! statistics (eq 44), select each sensor's regressors stepwise, choose the model size by
//! validation RMSE (Fig. 2), then W = I − W_x, S_r (eq 24) and W_t (eq 28–31), then calibrate
//! the online monitor's detector on the fault-free flights. Every step is a per-flight summary
//! and an in-order reduction ([`stages`]), so that a fleet's flights can be summarised on many
//! processes and give the same model.

mod calibrate;
pub mod least_squares;
mod models;
mod residuals;
pub mod stages;
mod standardize;
pub mod stepwise;
pub mod transform;

pub use self::calibrate::{FaultFree, TRAINING, VALIDATION};
pub use self::models::SensorModels;
pub use self::residuals::ResidualSums;
pub use self::stages::{Fitting, FlightSummary, Role, Step, Summary};
pub use self::standardize::{Extent, Gram, Moments, Standardization};
use crate::config::Config;
use crate::data::Flight;
use crate::error::Result;
use crate::model::ModelFile;

/// Fits the model of `config`'s sensors on the `train` flights, choosing each model's size on
/// the `validate` flights (or keeping the stepwise result when there are none): the steps of
/// [`stages`] in this process.
pub fn fit(config: &Config, train: &[Flight], validate: &[Flight]) -> Result<ModelFile> {
    stages::run(config, train, validate)
}
