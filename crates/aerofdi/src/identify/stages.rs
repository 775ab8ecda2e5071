//! Identification (§7) as a sequence of per-flight map steps, each followed by an in-order
//! reduction on one process, so that fitting on a fleet's flights can read and summarise them
//! where they are (on a cluster's workers) and still give the model of one process bit for bit:
//! [`super::fit`] runs exactly these steps, and the Python package's `aerofdi.fleet.fit` ships
//! the same [`Fitting`] and [`FlightSummary`] values between processes as JSON.
//!
//! | step | per flight ([`Fitting::map`]) | reduction ([`Fitting::reduce`]) |
//! |---|---|---|
//! | [`Step::Extent`] | largest \|value\| per signal (`Extent`) | maximum → power-of-two scales |
//! | [`Step::Moments`] | count, mean, M2 per scaled signal (`Moments`) | Chan's pairwise combination → z-score of eq 44 |
//! | [`Step::Gram`] | Σ z zᵀ of training and of validation flights (`Gram`) | sum → stepwise selection, sizing by validation RMSE (`SensorModels`) |
//! | [`Step::Residuals`] | count, Σ r, Σ r rᵀ (`ResidualSums`) | sum → S_r (eq 24), W_t (eq 28–31), RMSE (eq 47) |
//! | [`Step::FaultFree`] | the monitor's fault-free distances and series (`FaultFree`) | mean distances (§5.2.1), thresholds at a common exceedance level |
//! | [`Step::FalseAlarms`] | the calibrated monitor's alarms ([`FalseAlarmRecord`]) | the model's calibration records |
//!
//! Only the first two steps read the training flights alone; the others read the validation
//! flights too. Every reduction adds in flight order (training flights, then validation
//! flights), so the result does not depend on which process summarised which flight. The
//! client's memory is that of the summaries: a few p × p matrices per flight, except for the
//! fault-free series of `FaultFree` (8 bytes per usable sample and series).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::calibrate::{self, FaultFree, TRAINING, VALIDATION};
use super::models::SensorModels;
use super::residuals::ResidualSums;
use super::standardize::{Extent, Gram, Moments, Standardization};
use super::step::Step;
use super::transform;
use crate::config::Config;
use crate::data::Flight;
use crate::error::{Error, IdentifyErrorKind, Result};
use crate::model::{FalseAlarmRecord, FileRecord, ModelFile, Signal, SizeRule};

/// Which set a flight belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    Train,
    Validate,
}

/// What one flight contributes to one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum Summary {
    Extent(Extent),
    Moments(Moments),
    Gram(Gram),
    Residuals(ResidualSums),
    FaultFree(FaultFree),
    FalseAlarms(FalseAlarmRecord),
}

impl Summary {
    fn step(&self) -> Step {
        match self {
            Summary::Extent(_) => Step::Extent,
            Summary::Moments(_) => Step::Moments,
            Summary::Gram(_) => Step::Gram,
            Summary::Residuals(_) => Step::Residuals,
            Summary::FaultFree(_) => Step::FaultFree,
            Summary::FalseAlarms(_) => Step::FalseAlarms,
        }
    }
}

/// A flight's summary for one step, with the flight it was computed on (checked by the
/// reduction against the flights of the earlier steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightSummary {
    /// The flight it was computed on.
    pub file: FileRecord,
    pub(crate) summary: Summary,
}

impl FlightSummary {
    /// The step it belongs to.
    pub fn step(&self) -> Step {
        self.summary.step()
    }

    /// The summary as JSON text (exact: floats round-trip).
    pub fn to_json(&self) -> Result<String> {
        to_json(self, "a flight summary")
    }

    /// A summary from [`FlightSummary::to_json`]'s text.
    pub fn from_json(text: &str) -> Result<FlightSummary> {
        from_json(text, "a flight summary")
    }
}

/// The state of a fit between two steps: the configuration, the flights seen so far and what
/// the reductions so far have found. Small (the model at most), so that it can be sent to every
/// process that maps a flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fitting {
    config: Config,
    training_files: Vec<FileRecord>,
    validation_files: Option<Vec<FileRecord>>,
    stage: Stage,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Stage {
    Extent,
    Moments {
        scale: Vec<f64>,
    },
    Gram {
        standard: Standardization,
    },
    Residuals {
        standard: Standardization,
        models: SensorModels,
    },
    FaultFree {
        model: Box<ModelFile>,
    },
    FalseAlarms {
        model: Box<ModelFile>,
    },
    Done {
        model: Box<ModelFile>,
    },
}

impl Fitting {
    /// A fit of `config`'s sensors (checked: [`super::ValidFitParams::fitting`]), before its
    /// first step.
    pub(super) fn new(config: Config) -> Fitting {
        Fitting {
            config,
            training_files: Vec::new(),
            validation_files: None,
            stage: Stage::Extent,
        }
    }

    /// The configuration being fitted.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The step whose flight summaries [`Fitting::reduce`] takes next; `None` when the model
    /// is complete.
    pub fn step(&self) -> Option<Step> {
        Some(match self.stage {
            Stage::Extent => Step::Extent,
            Stage::Moments { .. } => Step::Moments,
            Stage::Gram { .. } => Step::Gram,
            Stage::Residuals { .. } => Step::Residuals,
            Stage::FaultFree { .. } => Step::FaultFree,
            Stage::FalseAlarms { .. } => Step::FalseAlarms,
            Stage::Done { .. } => return None,
        })
    }

    /// Fails unless `flight` was read with this configuration's sensors and inputs.
    pub fn check_flight(&self, flight: &Flight) -> Result<()> {
        flight
            .check_shape(self.config.sensors.len(), self.config.inputs.len())
            .map_err(|shape| Error::identify(shape.into()))
    }

    /// The current step's summary of one flight of `role`.
    pub fn map(&self, flight: &Flight, role: Role) -> Result<FlightSummary> {
        self.check_flight(flight)?;
        let summary = match &self.stage {
            Stage::Extent => Summary::Extent(Extent::of(flight)),
            Stage::Moments { scale } => Summary::Moments(Moments::of(flight, scale)),
            Stage::Gram { standard } => Summary::Gram(Gram::of_flight(flight, standard)),
            Stage::Residuals { standard, models } => {
                Summary::Residuals(ResidualSums::of(flight, standard, models))
            }
            Stage::FaultFree { model } => Summary::FaultFree(FaultFree::of(model, flight)?),
            Stage::FalseAlarms { model } => {
                let role = match role {
                    Role::Train => TRAINING,
                    Role::Validate => VALIDATION,
                };
                Summary::FalseAlarms(calibrate::false_alarms(model, flight, role)?)
            }
            Stage::Done { .. } => {
                return Err(Error::identify(IdentifyErrorKind::NothingToMap));
            }
        };
        Ok(FlightSummary {
            file: FileRecord {
                path: flight.path.clone(),
                rows: flight.rows(),
                used_rows: flight.used_rows(),
            },
            summary,
        })
    }

    /// The state after the current step, from the summaries of every training flight and
    /// (when [`Step::reads_validation`]) every validation flight, each list in flight order.
    pub fn reduce(self, train: &[FlightSummary], validate: &[FlightSummary]) -> Result<Fitting> {
        let Some(step) = self.step() else {
            return Err(Error::identify(IdentifyErrorKind::FitComplete));
        };
        if !step.reads_validation() && !validate.is_empty() {
            return Err(Error::identify(IdentifyErrorKind::ValidationGiven {
                step,
                given: validate.len(),
            }));
        }
        let Fitting {
            config,
            mut training_files,
            mut validation_files,
            stage,
        } = self;
        let train_files = files_of(train, step)?;
        if step == Step::Extent {
            if train.is_empty() {
                return Err(Error::identify(IdentifyErrorKind::NoTrainingFlight));
            }
            training_files = train_files;
        } else {
            same_flights("training", &training_files, &train_files, step)?;
        }
        if step.reads_validation() {
            let files = files_of(validate, step)?;
            match &validation_files {
                None => validation_files = Some(files),
                Some(seen) => same_flights("validation", seen, &files, step)?,
            }
        }
        let names = signal_names(&config);
        let stage = match stage {
            Stage::Extent => {
                let extent = sum(train, extent, Extent::empty(names.len()), Extent::merge)?;
                Stage::Moments {
                    scale: extent.scale(),
                }
            }
            Stage::Moments { scale } => {
                let moments = sum(train, moments, Moments::empty(names.len()), Moments::merge)?;
                Stage::Gram {
                    standard: moments.standardization(&scale, &names)?,
                }
            }
            Stage::Gram { standard } => {
                let p = names.len();
                let train_gram = sum(train, gram, Gram::empty(p), Gram::add)?;
                let validation = (!validate.is_empty())
                    .then(|| sum(validate, gram, Gram::empty(p), Gram::add))
                    .transpose()?;
                Stage::Residuals {
                    models: SensorModels::select(&config, &train_gram, validation.as_ref())?,
                    standard,
                }
            }
            Stage::Residuals { standard, models } => {
                let n = config.sensors.len();
                let train_sums = sum(train, residuals, ResidualSums::empty(n), ResidualSums::add)?;
                let validation_sums = (!validate.is_empty())
                    .then(|| {
                        sum(
                            validate,
                            residuals,
                            ResidualSums::empty(n),
                            ResidualSums::add,
                        )
                    })
                    .transpose()?;
                let model = uncalibrated(
                    &config,
                    &standard,
                    models,
                    &train_sums,
                    validation_sums.as_ref(),
                    &training_files,
                    validation_files.as_deref().unwrap_or_default(),
                )?;
                Stage::FaultFree {
                    model: Box::new(model),
                }
            }
            Stage::FaultFree { mut model } => {
                let parts: Vec<FaultFree> = pick(train, fault_free)?
                    .chain(pick(validate, fault_free)?)
                    .cloned()
                    .collect();
                calibrate::set_thresholds(&mut model, &parts)?;
                Stage::FalseAlarms { model }
            }
            Stage::FalseAlarms { mut model } => {
                model.detection.calibration_flights = pick(train, false_alarms)?
                    .chain(pick(validate, false_alarms)?)
                    .cloned()
                    .collect();
                model
                    .check()
                    .map_err(|kind| Error::identify(IdentifyErrorKind::InvalidModel { kind }))?;
                Stage::Done { model }
            }
            // `step` is None for a complete fit, which returned above.
            Stage::Done { .. } => {
                return Err(Error::identify(IdentifyErrorKind::FitComplete));
            }
        };
        Ok(Fitting {
            config,
            training_files,
            validation_files,
            stage,
        })
    }

    /// The model, once every step is reduced.
    pub fn into_model(self) -> Result<ModelFile> {
        match self.stage {
            Stage::Done { model } => Ok(*model),
            _ => Err(Error::identify(IdentifyErrorKind::FitIncomplete {
                next: self.step(),
            })),
        }
    }

    /// The state as JSON text (exact: floats round-trip).
    pub fn to_json(&self) -> Result<String> {
        to_json(self, "a fit state")
    }

    /// A state from [`Fitting::to_json`]'s text.
    pub fn from_json(text: &str) -> Result<Fitting> {
        let fitting: Fitting = from_json(text, "a fit state")?;
        fitting.config.validate()?;
        Ok(fitting)
    }
}

/// Runs every step on flights in this process: each flight of a step in parallel, the
/// reduction in flight order.
pub(super) fn run(
    mut fitting: Fitting,
    train: &[Flight],
    validate: &[Flight],
) -> Result<ModelFile> {
    for f in train.iter().chain(validate) {
        fitting.check_flight(f)?;
    }
    while let Some(step) = fitting.step() {
        let map = |flights: &[Flight], role| -> Result<Vec<FlightSummary>> {
            flights.par_iter().map(|f| fitting.map(f, role)).collect()
        };
        let t = map(train, Role::Train)?;
        let v = if step.reads_validation() {
            map(validate, Role::Validate)?
        } else {
            Vec::new()
        };
        fitting = fitting.reduce(&t, &v)?;
    }
    fitting.into_model()
}

/// `empty` with every summary of the current step added, in order.
fn sum<'a, T: 'a>(
    summaries: &'a [FlightSummary],
    get: fn(&'a Summary) -> Option<&'a T>,
    mut total: T,
    add: fn(&mut T, &T),
) -> Result<T> {
    for part in pick(summaries, get)? {
        add(&mut total, part);
    }
    Ok(total)
}

fn extent(s: &Summary) -> Option<&Extent> {
    match s {
        Summary::Extent(e) => Some(e),
        _ => None,
    }
}

fn moments(s: &Summary) -> Option<&Moments> {
    match s {
        Summary::Moments(m) => Some(m),
        _ => None,
    }
}

fn gram(s: &Summary) -> Option<&Gram> {
    match s {
        Summary::Gram(g) => Some(g),
        _ => None,
    }
}

fn residuals(s: &Summary) -> Option<&ResidualSums> {
    match s {
        Summary::Residuals(r) => Some(r),
        _ => None,
    }
}

fn fault_free(s: &Summary) -> Option<&FaultFree> {
    match s {
        Summary::FaultFree(f) => Some(f),
        _ => None,
    }
}

fn false_alarms(s: &Summary) -> Option<&FalseAlarmRecord> {
    match s {
        Summary::FalseAlarms(r) => Some(r),
        _ => None,
    }
}

/// The summaries of the current step, or an error naming the first flight of another step.
fn pick<'a, T: 'a>(
    summaries: &'a [FlightSummary],
    get: fn(&'a Summary) -> Option<&'a T>,
) -> Result<impl Iterator<Item = &'a T>> {
    let values: Vec<&T> = summaries
        .iter()
        .map(|s| {
            get(&s.summary).ok_or_else(|| {
                Error::identify(IdentifyErrorKind::SummaryOfStep {
                    path: s.file.path.clone(),
                    step: s.summary.step(),
                    expected: None,
                })
            })
        })
        .collect::<Result<_>>()?;
    Ok(values.into_iter())
}

fn files_of(summaries: &[FlightSummary], step: Step) -> Result<Vec<FileRecord>> {
    summaries
        .iter()
        .map(|s| {
            if s.summary.step() == step {
                Ok(s.file.clone())
            } else {
                Err(Error::identify(IdentifyErrorKind::SummaryOfStep {
                    path: s.file.path.clone(),
                    step: s.summary.step(),
                    expected: Some(step),
                }))
            }
        })
        .collect()
}

/// Every step must see the same flights in the same order.
fn same_flights(
    set: &'static str,
    seen: &[FileRecord],
    now: &[FileRecord],
    step: Step,
) -> Result<()> {
    if seen.len() != now.len() {
        return Err(Error::identify(IdentifyErrorKind::FlightCount {
            set,
            step,
            count: now.len(),
            expected: seen.len(),
        }));
    }
    for (k, (a, b)) in seen.iter().zip(now).enumerate() {
        if a != b {
            return Err(Error::identify(IdentifyErrorKind::OtherFlight {
                set,
                index: k,
                step,
                flight: b.clone(),
                expected: a.clone(),
            }));
        }
    }
    Ok(())
}

/// Sensor names, then input names.
fn signal_names(config: &Config) -> Vec<String> {
    config
        .sensor_names()
        .into_iter()
        .chain(config.input_names())
        .collect()
}

/// The model of everything but the monitor's calibration: S_r and W_t from the training
/// residual sums, the RMSEs, and placeholders (unit thresholds and distances) that
/// [`calibrate::set_thresholds`] and the false-alarm records replace.
fn uncalibrated(
    config: &Config,
    standard: &Standardization,
    models: SensorModels,
    train: &ResidualSums,
    validation: Option<&ResidualSums>,
    training_files: &[FileRecord],
    validation_files: &[FileRecord],
) -> Result<ModelFile> {
    let n = config.sensors.len();
    let names = signal_names(config);
    let s_r = train.covariance();
    let transform = transform::transform(&s_r, &models.w(), &config.sensor_names())?;
    let SensorModels {
        wx, wu, selection, ..
    } = models;
    let mut selection = selection;
    for (i, s) in selection.iter_mut().enumerate() {
        s.train_rmse = train.rmse(i);
        s.validation_rmse = validation.map(|v| v.rmse(i));
    }
    let rows = |mat: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..mat.nrows())
            .map(|i| mat.row(i).iter().copied().collect())
            .collect()
    };
    let signal = |j: usize, unit: &str, max_fault: Option<f64>| Signal {
        name: names[j].clone(),
        unit: unit.to_string(),
        mean: standard.mean[j],
        std: standard.std[j],
        max_fault,
    };
    Ok(ModelFile {
        format: crate::model::FORMAT.to_string(),
        version: crate::model::VERSION,
        name: config.name.clone(),
        created_by: format!("aerofdi {}", env!("CARGO_PKG_VERSION")),
        time_column: config.data.time_column.clone(),
        sample_time: config.data.sample_time,
        sample_rule: config.data.use_when.clone(),
        sensors: config
            .sensors
            .iter()
            .enumerate()
            .map(|(j, s)| signal(j, &s.unit, s.max_fault))
            .collect(),
        inputs: config
            .inputs
            .iter()
            .enumerate()
            .map(|(j, s)| signal(n + j, &s.unit, None))
            .collect(),
        wx: rows(&wx),
        wu,
        residual_covariance: rows(&s_r),
        transform: rows(&transform.w_t),
        eigenvalues: transform.eigenvalues.iter().copied().collect(),
        size_rule: if validation_files.is_empty() {
            SizeRule::Stepwise
        } else {
            SizeRule::MinimumValidationRmse
        },
        selection,
        stepwise: config.stepwise.clone(),
        bayes: config.bayes.clone(),
        detection: crate::model::Detection {
            threshold: 1.0,
            direction_thresholds: vec![1.0; n],
            slow_direction_thresholds: vec![1.0; n],
            exceedance: 0.0,
            calibration_flights: Vec::new(),
        },
        calibration: crate::model::MeanDistances {
            mean_distance_maha_pr: vec![1.0; n],
            mean_distance_maha_tr: vec![1.0; n],
        },
        training_files: training_files.to_vec(),
        validation_files: validation_files.to_vec(),
        config: config.clone(),
    })
}

fn to_json<T: Serialize>(value: &T, what: &'static str) -> Result<String> {
    serde_json::to_string(value).map_err(|e| {
        Error::identify(IdentifyErrorKind::NotSerialised {
            what,
            message: e.to_string(),
        })
    })
}

fn from_json<T: serde::de::DeserializeOwned>(text: &str, what: &'static str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| {
        Error::identify(IdentifyErrorKind::NotOfThisVersion {
            what,
            message: e.to_string(),
        })
    })
}
