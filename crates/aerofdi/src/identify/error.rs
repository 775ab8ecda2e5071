//! What is wrong when identification cannot run: the kinds of [`Error::Identify`](super::Error).

use std::fmt;
use std::path::PathBuf;

use crate::data::FlightShape;

use super::step::Step;
use crate::model::{FileRecord, ModelErrorKind};

/// Why the flights do not allow identification, or why a staged fit cannot go on. Paths are
/// the flights' as the summaries record them.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum IdentifyErrorKind {
    /// Fewer than 2 used training samples: no standard deviation.
    TooFewSamples { count: usize },
    /// The signal `column` is constant over the `count` used training samples (σ = `std`).
    ConstantColumn {
        column: String,
        count: usize,
        std: f64,
    },
    /// No more used training samples than the largest model's regressors.
    FewerSamplesThanRegressors { samples: usize, regressors: usize },
    /// The regressors chosen for `sensor` are collinear.
    Collinear {
        sensor: String,
        regressors: Vec<String>,
    },
    /// S_r is singular or nearly so: its eigenvalues span `min` to `max`; `smallest` holds the
    /// (up to 3) sensors of smallest residual variance with that variance.
    SingularCovariance {
        min: f64,
        max: f64,
        smallest: Vec<(String, f64)>,
    },
    /// S_r has no Cholesky factor.
    NotPositiveDefinite,
    /// The Cholesky factor of S_r cannot be inverted.
    ZeroCholeskyDiagonal,
    /// The flight `path` was read with `n_x` sensors and `n_u` inputs, the configuration has
    /// `n` and `m`.
    FlightShape {
        path: PathBuf,
        n_x: usize,
        n_u: usize,
        n: usize,
        m: usize,
    },
    /// A flight was to be mapped by a complete fit.
    NothingToMap,
    /// A complete fit was to be reduced.
    FitComplete,
    /// `step` reads the training flights only, `given` validation summaries were given.
    ValidationGiven { step: Step, given: usize },
    /// No training flight.
    NoTrainingFlight,
    /// The fitted model fails the model file's checks.
    InvalidModel { kind: ModelErrorKind },
    /// The model was asked of a fit whose step `next` is still to run (none: no step left).
    FitIncomplete { next: Option<Step> },
    /// The flight `path` has a summary of `step`, where `expected` (any other step when none)
    /// was expected.
    SummaryOfStep {
        path: PathBuf,
        step: Step,
        expected: Option<Step>,
    },
    /// `step` has `count` flights of the `set` (training or validation), the first steps had
    /// `expected`.
    FlightCount {
        set: &'static str,
        step: Step,
        count: usize,
        expected: usize,
    },
    /// Flight `index` of the `set` at `step` is `flight`, the first steps had `expected`.
    OtherFlight {
        set: &'static str,
        index: usize,
        step: Step,
        flight: FileRecord,
        expected: FileRecord,
    },
    /// `what` (a flight summary, a fit state) could not be written as JSON; `message` is the
    /// writer's.
    NotSerialised { what: &'static str, message: String },
    /// The text is not `what` of this version; `message` is the JSON reader's.
    NotOfThisVersion { what: &'static str, message: String },
    /// `summaries` fault-free summaries for `flights` calibration flights.
    SummaryCount { summaries: usize, flights: usize },
    /// The fault-free summary of `path` has distance sums of other than `n` sensors.
    SummarySensors { path: PathBuf, n: usize },
    /// The fault-free summary of `path` has directional series of another configuration.
    SummarySeries { path: PathBuf },
    /// No calibration sample has a usable residual.
    NoCalibrationResidual,
    /// The core refuses the calibrated monitor.
    UnusableMonitor { source: aerofdi_core::Error },
}

impl IdentifyErrorKind {
    /// The paths the kind names, for [`Error::relocated`](super::Error::relocated).
    pub(crate) fn paths_mut(&mut self) -> Vec<&mut PathBuf> {
        match self {
            IdentifyErrorKind::FlightShape { path, .. }
            | IdentifyErrorKind::SummaryOfStep { path, .. }
            | IdentifyErrorKind::SummarySensors { path, .. }
            | IdentifyErrorKind::SummarySeries { path } => vec![path],
            IdentifyErrorKind::OtherFlight {
                flight, expected, ..
            } => vec![&mut flight.path, &mut expected.path],
            _ => Vec::new(),
        }
    }
}

impl From<FlightShape> for IdentifyErrorKind {
    fn from(shape: FlightShape) -> Self {
        let FlightShape {
            path,
            n_x,
            n_u,
            n,
            m,
        } = shape;
        IdentifyErrorKind::FlightShape {
            path,
            n_x,
            n_u,
            n,
            m,
        }
    }
}

impl fmt::Display for IdentifyErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdentifyErrorKind::TooFewSamples { count } => write!(
                f,
                "{count} used training sample(s): at least 2 are needed for a standard deviation"
            ),
            IdentifyErrorKind::ConstantColumn { column, count, std } => write!(
                f,
                "column `{column}` is constant over the {count} used training samples (σ = \
                 {std}): it carries no information; remove it from the configuration"
            ),
            IdentifyErrorKind::FewerSamplesThanRegressors {
                samples,
                regressors,
            } => write!(
                f,
                "{samples} used training samples for models of up to {regressors} regressors: \
                 more samples than regressors are needed"
            ),
            IdentifyErrorKind::Collinear { sensor, regressors } => write!(
                f,
                "sensor `{sensor}`: the regressors {regressors:?} are collinear"
            ),
            IdentifyErrorKind::SingularCovariance { min, max, smallest } => {
                write!(
                    f,
                    "the residual covariance S_r is singular or nearly so (eigenvalues {min:e} \
                     to {max:e}): some sensor is predicted (almost) exactly by the others; \
                     smallest residual variances: "
                )?;
                for (k, (name, variance)) in smallest.iter().enumerate() {
                    if k > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{name} {variance:e}")?;
                }
                Ok(())
            }
            IdentifyErrorKind::NotPositiveDefinite => {
                f.write_str("the residual covariance S_r is not positive definite")
            }
            IdentifyErrorKind::ZeroCholeskyDiagonal => {
                f.write_str("the Cholesky factor of S_r has a zero on its diagonal")
            }
            IdentifyErrorKind::FlightShape {
                path,
                n_x,
                n_u,
                n,
                m,
            } => FlightShape {
                path: path.clone(),
                n_x: *n_x,
                n_u: *n_u,
                n: *n,
                m: *m,
            }
            .write(f, "the configuration"),
            IdentifyErrorKind::NothingToMap => {
                f.write_str("the fit is complete: no step is left to map a flight")
            }
            IdentifyErrorKind::FitComplete => f.write_str("the fit is complete: no step is left"),
            IdentifyErrorKind::ValidationGiven { step, given } => write!(
                f,
                "step {} reads the training flights only, {given} validation summaries were given",
                step.as_str()
            ),
            IdentifyErrorKind::NoTrainingFlight => f.write_str("no training flight given"),
            IdentifyErrorKind::InvalidModel { kind } => write!(f, "{kind}"),
            IdentifyErrorKind::FitIncomplete { next } => write!(
                f,
                "the fit is not complete: step {} is next",
                next.map_or("none", Step::as_str)
            ),
            IdentifyErrorKind::SummaryOfStep {
                path,
                step,
                expected,
            } => {
                write!(
                    f,
                    "{}: a summary of step {} where ",
                    path.display(),
                    step.as_str()
                )?;
                match expected {
                    Some(e) => write!(f, "step {} was expected", e.as_str()),
                    None => f.write_str("another step was expected"),
                }
            }
            IdentifyErrorKind::FlightCount {
                set,
                step,
                count,
                expected,
            } => write!(
                f,
                "step {} has {count} {set} flights, the first steps had {expected}",
                step.as_str()
            ),
            IdentifyErrorKind::OtherFlight {
                set,
                index,
                step,
                flight,
                expected,
            } => write!(
                f,
                "{set} flight {index} of step {} is {} ({} rows, {} used), the first steps had {} \
                 ({} rows, {} used): give every step the same flights in the same order",
                step.as_str(),
                flight.path.display(),
                flight.rows,
                flight.used_rows,
                expected.path.display(),
                expected.rows,
                expected.used_rows
            ),
            IdentifyErrorKind::NotSerialised { what, message } => {
                write!(f, "{what} could not be serialised: {message}")
            }
            IdentifyErrorKind::NotOfThisVersion { what, message } => {
                write!(f, "not {what} of this aerofdi version: {message}")
            }
            IdentifyErrorKind::SummaryCount { summaries, flights } => write!(
                f,
                "{summaries} fault-free summaries for {flights} calibration flights"
            ),
            IdentifyErrorKind::SummarySensors { path, n } => write!(
                f,
                "{}: fault-free summary: distance sums of other than {n} sensors",
                path.display()
            ),
            IdentifyErrorKind::SummarySeries { path } => write!(
                f,
                "{}: fault-free summary: directional series of another configuration",
                path.display()
            ),
            IdentifyErrorKind::NoCalibrationResidual => {
                f.write_str("no calibration sample has a usable residual to calibrate the monitor")
            }
            IdentifyErrorKind::UnusableMonitor { source } => write!(
                f,
                "the calibrated monitor is not usable ({source}): a fault-free statistic is \
                 zero or not finite on the calibration flights"
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use std::path::Path;

    fn record(path: &str, rows: usize, used_rows: usize) -> FileRecord {
        FileRecord {
            path: path.into(),
            rows,
            used_rows,
        }
    }

    /// The messages as the `format!` calls before the kinds wrote them.
    #[test]
    fn messages_are_those_of_the_format_strings() {
        use IdentifyErrorKind as K;
        let cases: Vec<(K, &str)> = vec![
            (
                K::TooFewSamples { count: 1 },
                "1 used training sample(s): at least 2 are needed for a standard deviation",
            ),
            (
                K::ConstantColumn {
                    column: "v".into(),
                    count: 40,
                    std: 0.0,
                },
                "column `v` is constant over the 40 used training samples (σ = 0): it carries \
                 no information; remove it from the configuration",
            ),
            (
                K::FewerSamplesThanRegressors {
                    samples: 4,
                    regressors: 4,
                },
                "4 used training samples for models of up to 4 regressors: more samples than \
                 regressors are needed",
            ),
            (
                K::Collinear {
                    sensor: "a".into(),
                    regressors: vec!["b".into(), "c".into()],
                },
                "sensor `a`: the regressors [\"b\", \"c\"] are collinear",
            ),
            (
                K::SingularCovariance {
                    min: 1e-20,
                    max: 2.5,
                    smallest: vec![("bcalt".into(), 1e-20), ("a".into(), 0.5)],
                },
                "the residual covariance S_r is singular or nearly so (eigenvalues 1e-20 to \
                 2.5e0): some sensor is predicted (almost) exactly by the others; smallest \
                 residual variances: bcalt 1e-20, a 5e-1",
            ),
            (
                K::NotPositiveDefinite,
                "the residual covariance S_r is not positive definite",
            ),
            (
                K::ZeroCholeskyDiagonal,
                "the Cholesky factor of S_r has a zero on its diagonal",
            ),
            (
                K::FlightShape {
                    path: "f.csv".into(),
                    n_x: 2,
                    n_u: 1,
                    n: 3,
                    m: 0,
                },
                "f.csv: read with 2 sensors and 1 inputs, the configuration has 3 and 0",
            ),
            (
                K::NothingToMap,
                "the fit is complete: no step is left to map a flight",
            ),
            (K::FitComplete, "the fit is complete: no step is left"),
            (
                K::ValidationGiven {
                    step: Step::Extent,
                    given: 2,
                },
                "step extent reads the training flights only, 2 validation summaries were given",
            ),
            (K::NoTrainingFlight, "no training flight given"),
            (
                K::InvalidModel {
                    kind: ModelErrorKind::SampleTime,
                },
                "`sample_time` must be a positive number of seconds",
            ),
            (
                K::FitIncomplete {
                    next: Some(Step::Extent),
                },
                "the fit is not complete: step extent is next",
            ),
            (
                K::FitIncomplete { next: None },
                "the fit is not complete: step none is next",
            ),
            (
                K::SummaryOfStep {
                    path: "f.csv".into(),
                    step: Step::Extent,
                    expected: None,
                },
                "f.csv: a summary of step extent where another step was expected",
            ),
            (
                K::SummaryOfStep {
                    path: "f.csv".into(),
                    step: Step::Extent,
                    expected: Some(Step::Moments),
                },
                "f.csv: a summary of step extent where step moments was expected",
            ),
            (
                K::FlightCount {
                    set: "training",
                    step: Step::Moments,
                    count: 1,
                    expected: 2,
                },
                "step moments has 1 training flights, the first steps had 2",
            ),
            (
                K::OtherFlight {
                    set: "validation",
                    index: 0,
                    step: Step::Moments,
                    flight: record("b.csv", 10, 9),
                    expected: record("a.csv", 12, 11),
                },
                "validation flight 0 of step moments is b.csv (10 rows, 9 used), the first steps \
                 had a.csv (12 rows, 11 used): give every step the same flights in the same order",
            ),
            (
                K::NotSerialised {
                    what: "a fit state",
                    message: "oops".into(),
                },
                "a fit state could not be serialised: oops",
            ),
            (
                K::NotOfThisVersion {
                    what: "a flight summary",
                    message: "EOF".into(),
                },
                "not a flight summary of this aerofdi version: EOF",
            ),
            (
                K::SummaryCount {
                    summaries: 1,
                    flights: 2,
                },
                "1 fault-free summaries for 2 calibration flights",
            ),
            (
                K::SummarySensors {
                    path: "f.csv".into(),
                    n: 3,
                },
                "f.csv: fault-free summary: distance sums of other than 3 sensors",
            ),
            (
                K::SummarySeries {
                    path: "f.csv".into(),
                },
                "f.csv: fault-free summary: directional series of another configuration",
            ),
            (
                K::NoCalibrationResidual,
                "no calibration sample has a usable residual to calibrate the monitor",
            ),
        ];
        for (kind, text) in cases {
            assert_eq!(
                Error::identify(kind).to_string(),
                format!("identification: {text}")
            );
        }
    }

    #[test]
    fn relocated_renames_the_paths_of_a_kind() {
        let e = Error::identify(IdentifyErrorKind::OtherFlight {
            set: "training",
            index: 1,
            step: Step::Moments,
            flight: record("/tmp/x/b.csv", 1, 1),
            expected: record("/tmp/x/a.csv", 1, 1),
        })
        .relocated(Path::new("/tmp/x"), Path::new("out"));
        let Some(IdentifyErrorKind::OtherFlight {
            flight, expected, ..
        }) = e.identify_kind()
        else {
            panic!("{e:?}");
        };
        assert_eq!(
            (flight.path.as_path(), expected.path.as_path()),
            (Path::new("out/b.csv"), Path::new("out/a.csv"))
        );
    }
}
