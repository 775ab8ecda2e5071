//! The parameters of identification, checked before any flight is read, in linfa's shape:
//! [`FitParams::new`] → [`FitParams::check`] → [`ValidFitParams::fit`].

use super::stages::{self, Fitting};
use crate::config::{BayesConfig, Config, DetectionConfig, StepwiseConfig};
use crate::data::Flight;
use crate::error::Result;
use crate::model::ModelFile;

/// What a fit needs to know: the configuration (the signals, the sample rule, the stepwise
/// selection of §7, the Bayesian bank of §5 and the detector), not yet checked. A configuration
/// built in code goes through the same checks as one read from a file.
///
/// ```no_run
/// # fn main() -> aerofdi::Result<()> {
/// use std::path::Path;
/// let config = aerofdi::Config::read(Path::new("aircraft.toml"))?;
/// let train = aerofdi::data::read_flights(&["a.csv".into()], &config)?;
/// let validate = aerofdi::data::read_flights(&["b.csv".into()], &config)?;
/// let model = aerofdi::FitParams::new(config).check()?.fit(&train, &validate)?;
/// model.write(Path::new("model.json"))?;
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FitParams {
    config: Config,
}

/// [`FitParams`] that passed [`FitParams::check`]: a fit with them fails only on the flights.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidFitParams {
    config: Config,
}

impl FitParams {
    /// The parameters of `config`.
    pub fn new(config: Config) -> FitParams {
        FitParams { config }
    }

    /// The same with the stepwise selection's settings replaced (`[stepwise]`, §7).
    pub fn stepwise(mut self, stepwise: StepwiseConfig) -> FitParams {
        self.config.stepwise = stepwise;
        self
    }

    /// The same with the Bayesian bank's settings replaced (`[bayes]`, §5).
    pub fn bayes(mut self, bayes: BayesConfig) -> FitParams {
        self.config.bayes = bayes;
        self
    }

    /// The same with the detector's settings replaced (`[detection]`).
    pub fn detection(mut self, detection: DetectionConfig) -> FitParams {
        self.config.detection = detection;
        self
    }

    /// The parameters, if the configuration is valid ([`Config::validate`]); otherwise the
    /// first [`Error::Config`](crate::Error::Config) found, naming its key.
    pub fn check(self) -> Result<ValidFitParams> {
        self.config.validate()?;
        Ok(ValidFitParams {
            config: self.config,
        })
    }
}

impl ValidFitParams {
    /// The checked configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Fits the model of the sensors on the `train` flights, choosing each model's size on the
    /// `validate` flights (or keeping the stepwise result when there are none): the steps of
    /// [`Fitting`] in this process, on all cores. The model is complete: the monitor's
    /// thresholds are calibrated and its false alarms recorded.
    pub fn fit(&self, train: &[Flight], validate: &[Flight]) -> Result<ModelFile> {
        stages::run(self.fitting(), train, validate)
    }

    /// The same fit as a sequence of per-flight steps, for flights summarised on other
    /// processes (a cluster's workers): see [`Fitting`].
    pub fn fitting(&self) -> Fitting {
        Fitting::new(self.config.clone())
    }
}
