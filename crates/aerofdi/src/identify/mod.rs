//! Identification (§7): from fault-free flights to a [`ModelFile`]. Z-score with pooled training
//! statistics (eq 44), select each sensor's regressors stepwise, choose the model size by
//! validation RMSE (Fig. 2), then W = I − W_x, S_r (eq 24) and W_t (eq 28–31), then calibrate
//! the online monitor's detector on the fault-free flights. Every step is a per-flight summary
//! and an in-order reduction ([`stages`]), so that a fleet's flights can be summarised on many
//! processes and give the same model.

mod calibrate;
mod error;
mod least_squares;
mod models;
mod params;
mod residuals;
pub mod stages;
mod standardize;
mod step;
mod stepwise;
mod transform;

pub use self::error::IdentifyErrorKind;
pub use self::params::{FitParams, ValidFitParams};
pub use self::stages::{Fitting, FlightSummary, Role};
pub use self::step::Step;
use crate::config::Config;
use crate::data::Flight;
use crate::error::Result;
use crate::model::ModelFile;

/// Fits the model of `config`'s sensors on the `train` flights, choosing each model's size on
/// the `validate` flights: `FitParams::new(config.clone()).check()?.fit(train, validate)`
/// ([`FitParams`]).
pub fn fit(config: &Config, train: &[Flight], validate: &[Flight]) -> Result<ModelFile> {
    FitParams::new(config.clone()).check()?.fit(train, validate)
}
