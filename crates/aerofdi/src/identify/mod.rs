//! Identification (§7): from fault-free flights to a [`Model`]. Z-score with pooled training
//! statistics (eq 44), select each sensor's regressors stepwise, choose the model size by
//! validation RMSE (Fig. 2), then W = I − W_x, S_r (eq 24) and W_t (eq 28–31).

mod calibrate;
pub mod least_squares;
mod standardize;
pub mod stepwise;
pub mod transform;

use nalgebra::DMatrix;

use self::least_squares::SubsetFit;
pub use self::standardize::{Gram, Standardization};
use crate::config::Config;
use crate::data::Flight;
use crate::error::{Error, Result};
use crate::model::{FileRecord, Model, SensorSelection, Signal, SizeRule};

/// Fits the model of `config`'s sensors on the `train` flights, choosing each model's size on
/// the `validate` flights (or keeping the stepwise result when there are none).
pub fn fit(config: &Config, train: &[Flight], validate: &[Flight]) -> Result<Model> {
    let (n, m) = (config.sensors.len(), config.inputs.len());
    let names: Vec<String> = config
        .sensor_names()
        .into_iter()
        .chain(config.input_names())
        .collect();
    if train.is_empty() {
        return Err(Error::Identify("no training flight given".into()));
    }
    for f in train.iter().chain(validate) {
        if f.n_x != n || f.n_u != m {
            return Err(Error::Identify(format!(
                "{}: read with {} sensors and {} inputs, the configuration has {n} and {m}",
                f.path.display(),
                f.n_x,
                f.n_u
            )));
        }
    }
    let standard = Standardization::pooled(train, &names)?;
    let gram = Gram::of(train, &standard);
    let regressors = n + m - 1;
    if gram.samples <= regressors {
        return Err(Error::Identify(format!(
            "{} used training samples for models of up to {regressors} regressors: \
             more samples than regressors are needed",
            gram.samples
        )));
    }
    let validation = (!validate.is_empty()).then(|| Gram::of(validate, &standard));

    let mut wx = DMatrix::<f64>::zeros(n, n);
    let mut wu = DMatrix::<f64>::zeros(n, m);
    let mut selection = Vec::with_capacity(n);
    for i in 0..n {
        let candidates: Vec<usize> = (0..n + m).filter(|&j| j != i).collect();
        let chosen = stepwise::select(&gram.matrix, gram.samples, i, &candidates, &config.stepwise);
        let nested: Vec<SubsetFit> = (0..=chosen.order.len())
            .map(|k| {
                SubsetFit::new(&gram.matrix, i, &chosen.order[..k]).ok_or_else(|| {
                    Error::Identify(format!(
                        "sensor `{}`: the regressors {:?} are collinear",
                        names[i],
                        chosen.order[..k]
                            .iter()
                            .map(|&j| &names[j])
                            .collect::<Vec<_>>()
                    ))
                })
            })
            .collect::<Result<_>>()?;
        let train_rmse: Vec<f64> = nested
            .iter()
            .map(|f| (f.rss / gram.samples as f64).sqrt())
            .collect();
        let validation_rmse: Vec<f64> = match &validation {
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
                wu[(i, j - n)] = c;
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

    let w = DMatrix::<f64>::identity(n, n) - &wx;
    let residuals = Residuals::new(&w, &wu, &standard);
    let train_stats = residuals.statistics(train);
    let s_r = train_stats.covariance();
    let sensor_names = config.sensor_names();
    let transform = transform::transform(&s_r, &w, &sensor_names)?;
    let validation_stats = (!validate.is_empty()).then(|| residuals.statistics(validate));
    for (i, s) in selection.iter_mut().enumerate() {
        s.train_rmse = train_stats.rmse(i);
        s.validation_rmse = validation_stats.as_ref().map(|v| v.rmse(i));
    }

    let rows = |mat: &DMatrix<f64>| -> Vec<Vec<f64>> {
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
    let files = |flights: &[Flight]| -> Vec<FileRecord> {
        flights
            .iter()
            .map(|f| FileRecord {
                path: f.path.clone(),
                rows: f.rows(),
                used_rows: f.used_rows(),
            })
            .collect()
    };
    let mut model = Model {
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
        wu: rows(&wu),
        residual_covariance: rows(&s_r),
        transform: rows(&transform.w_t),
        eigenvalues: transform.eigenvalues.iter().copied().collect(),
        size_rule: if validate.is_empty() {
            SizeRule::Stepwise
        } else {
            SizeRule::MinimumValidationRmse
        },
        selection,
        stepwise: config.stepwise.clone(),
        bayes: config.bayes.clone(),
        // Placeholders that `calibrate` replaces: the monitor needs a model to run.
        detection: crate::model::Detection {
            threshold: 1.0,
            direction_thresholds: vec![1.0; n],
            slow_direction_thresholds: vec![1.0; n],
            exceedance: 0.0,
            calibration_flights: Vec::new(),
        },
        calibration: crate::model::Calibration {
            mean_distance_maha_pr: Vec::new(),
            mean_distance_maha_tr: Vec::new(),
        },
        training_files: files(train),
        validation_files: files(validate),
        config: config.clone(),
    };
    calibrate::calibrate(&mut model, train, validate)?;
    model.check().map_err(Error::Identify)?;
    Ok(model)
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

/// Primary residuals r = W x − W_u u (eq 6) of z-scored rows.
struct Residuals<'a> {
    w: &'a DMatrix<f64>,
    wu: &'a DMatrix<f64>,
    standard: &'a Standardization,
}

/// Sums over the used rows of a set of flights: count, Σ r and Σ r rᵀ.
struct ResidualStatistics {
    count: usize,
    sum: Vec<f64>,
    outer: DMatrix<f64>,
}

impl<'a> Residuals<'a> {
    fn new(w: &'a DMatrix<f64>, wu: &'a DMatrix<f64>, standard: &'a Standardization) -> Self {
        Residuals { w, wu, standard }
    }

    fn statistics(&self, flights: &[Flight]) -> ResidualStatistics {
        let (n, m) = (self.w.nrows(), self.wu.ncols());
        let mut z = vec![0.0; n + m];
        let mut r = vec![0.0; n];
        let mut stats = ResidualStatistics {
            count: 0,
            sum: vec![0.0; n],
            outer: DMatrix::zeros(n, n),
        };
        for f in flights {
            for k in f.used_indices() {
                self.standard.z_row(f, k, &mut z);
                for (i, ri) in r.iter_mut().enumerate() {
                    let (zx, zu) = z.split_at(n);
                    let wx: f64 = self.w.row(i).iter().zip(zx).map(|(a, b)| a * b).sum();
                    let wu: f64 = self.wu.row(i).iter().zip(zu).map(|(a, b)| a * b).sum();
                    *ri = wx - wu;
                }
                stats.count += 1;
                for a in 0..n {
                    stats.sum[a] += r[a];
                    for b in 0..n {
                        stats.outer[(a, b)] += r[a] * r[b];
                    }
                }
            }
        }
        stats
    }
}

impl ResidualStatistics {
    /// RMSE of sensor `i` (eq 47), normalised units.
    fn rmse(&self, i: usize) -> f64 {
        (self.outer[(i, i)] / self.count as f64).sqrt()
    }

    /// Sample covariance (n − 1) of the residuals (eq 24).
    fn covariance(&self) -> DMatrix<f64> {
        let c = self.count as f64;
        let n = self.sum.len();
        DMatrix::from_fn(n, n, |a, b| {
            (self.outer[(a, b)] - self.sum[a] * self.sum[b] / c) / (c - 1.0)
        })
    }
}
