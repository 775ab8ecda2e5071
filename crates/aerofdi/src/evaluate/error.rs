//! What is wrong when a campaign cannot run as asked: the kinds of
//! [`Error::Evaluate`](super::Error).

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

use crate::data::FlightShape;

/// Why a fault-injection campaign (or a cross-validation, a merge of evaluations, a monitored
/// stream) cannot be run as asked.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EvaluateErrorKind {
    /// Cross-validation of `count` flights (at least 3 are needed).
    TooFewFlights { count: usize },
    /// `--validate-count` leaves no training flight of the `count`.
    ValidateCount { validate_count: usize, count: usize },
    /// An evaluation could not be written as JSON; `message` is the writer's.
    NotSerialised { message: String },
    /// The text is not an evaluation of this version; `message` is the JSON reader's.
    NotOfThisVersion { message: String },
    /// No evaluation to merge.
    NothingToMerge,
    /// The evaluation of `flights` ran another campaign than that of `first` (the first
    /// evaluation's flights).
    OtherCampaign {
        flights: Vec<PathBuf>,
        first: Vec<PathBuf>,
    },
    /// No evaluation flight.
    NoFlight,
    /// The flight `path` was read with `n_x` sensors and `n_u` inputs, the model has `n` and
    /// `m`.
    FlightShape {
        path: PathBuf,
        n_x: usize,
        n_u: usize,
        n: usize,
        m: usize,
    },
    /// The observation window (seconds) is not a positive number.
    Window { seconds: f64 },
    /// An online campaign with no onset per flight.
    NoOnsets,
    /// No flight has `window` consecutive used samples (`seconds`) for an onset.
    NoOnsetWindow { window: usize, seconds: f64 },
    /// No flight has `window` consecutive used samples for the belief traces.
    NoTraceWindow { window: usize },
    /// Fewer than 2 amplitudes.
    TooFewAmplitudes { got: usize },
    /// `name` is not one of the model's `sensors`.
    UnknownSensor { name: String, sensors: Vec<String> },
    /// The max fault given for `name` is not a positive number.
    MaxFault { name: String, value: f64 },
    /// The sensor `name` is listed twice.
    RepeatedSensor { name: String },
    /// No sensor has a max_fault.
    NoMaxFault,
    /// The chosen sensor `name` has no max_fault.
    SensorWithoutMaxFault { name: String },
    /// Scoring `sensor` of `n` on `samples` of `projections`, with `amplitudes` amplitudes and
    /// `tallies` tallies: the sizes do not agree.
    ScoringShape {
        sensor: usize,
        n: usize,
        samples: Range<usize>,
        projections: usize,
        amplitudes: usize,
        tallies: usize,
    },
    /// A window of `window` samples from used sample `onset` leaves the `len` samples of the
    /// flight (on `sensor`, for the online campaign).
    WindowOutOfFlight {
        window: usize,
        onset: usize,
        len: usize,
        sensor: Option<usize>,
    },
    /// The trigger time (seconds) is not finite.
    TriggerNotFinite { time: f64 },
    /// A figure of the online campaign, which was not run.
    NoOnlineCampaign,
}

impl EvaluateErrorKind {
    /// The paths the kind names, for [`Error::relocated`](super::Error::relocated).
    pub(crate) fn paths_mut(&mut self) -> Vec<&mut PathBuf> {
        match self {
            EvaluateErrorKind::FlightShape { path, .. } => vec![path],
            EvaluateErrorKind::OtherCampaign { flights, first } => {
                flights.iter_mut().chain(first.iter_mut()).collect()
            }
            _ => Vec::new(),
        }
    }
}

/// `paths` as a comma-separated list.
struct PathList<'a>(&'a [PathBuf]);

impl fmt::Display for PathList<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, path) in self.0.iter().enumerate() {
            if k > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}", path.display())?;
        }
        Ok(())
    }
}

impl From<FlightShape> for EvaluateErrorKind {
    fn from(shape: FlightShape) -> Self {
        let FlightShape {
            path,
            n_x,
            n_u,
            n,
            m,
        } = shape;
        EvaluateErrorKind::FlightShape {
            path,
            n_x,
            n_u,
            n,
            m,
        }
    }
}

impl fmt::Display for EvaluateErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvaluateErrorKind::TooFewFlights { count } => write!(
                f,
                "cross-validation needs at least 3 flights (one to test, one to train, one to \
                 validate), got {count}"
            ),
            EvaluateErrorKind::ValidateCount {
                validate_count,
                count,
            } => write!(
                f,
                "--validate-count {validate_count} leaves no training flight: with {count} \
                 flights it can be at most {}",
                count.saturating_sub(2)
            ),
            EvaluateErrorKind::NotSerialised { message } => {
                write!(f, "an evaluation could not be serialised: {message}")
            }
            EvaluateErrorKind::NotOfThisVersion { message } => {
                write!(f, "not an evaluation of this aerofdi version: {message}")
            }
            EvaluateErrorKind::NothingToMerge => f.write_str("no evaluation to merge"),
            EvaluateErrorKind::OtherCampaign { flights, first } => write!(
                f,
                "the evaluation of {} ran another campaign (settings, sensors or amplitudes) than \
                 that of {}: only evaluations of the same model and settings merge",
                PathList(flights),
                PathList(first)
            ),
            EvaluateErrorKind::NoFlight => f.write_str("no evaluation flight given"),
            EvaluateErrorKind::FlightShape {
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
            .write(f, "the model"),
            EvaluateErrorKind::Window { seconds } => write!(
                f,
                "the observation window must be a positive number of seconds, got {seconds}"
            ),
            EvaluateErrorKind::NoOnsets => f.write_str("at least 1 onset per flight is needed"),
            EvaluateErrorKind::NoOnsetWindow { window, seconds } => write!(
                f,
                "no flight has {window} consecutive used samples ({seconds} s) for an onset"
            ),
            EvaluateErrorKind::NoTraceWindow { window } => write!(
                f,
                "no flight has {window} consecutive used samples for the belief traces"
            ),
            EvaluateErrorKind::TooFewAmplitudes { got } => {
                write!(f, "at least 2 amplitudes are needed, got {got}")
            }
            EvaluateErrorKind::UnknownSensor { name, sensors } => write!(
                f,
                "`{name}` is not a sensor of the model; its sensors are: {}",
                sensors.join(", ")
            ),
            EvaluateErrorKind::MaxFault { name, value } => write!(
                f,
                "max fault of `{name}` must be a positive number, got {value}"
            ),
            EvaluateErrorKind::RepeatedSensor { name } => {
                write!(f, "sensor `{name}` is listed twice")
            }
            EvaluateErrorKind::NoMaxFault => f.write_str(
                "no sensor has a max_fault: give the sensors and their A_M (--max-fault \
                 name=value)",
            ),
            EvaluateErrorKind::SensorWithoutMaxFault { name } => write!(
                f,
                "sensor `{name}` has no max_fault: give one with --max-fault {name}=value"
            ),
            EvaluateErrorKind::ScoringShape {
                sensor,
                n,
                samples,
                projections,
                amplitudes,
                tallies,
            } => write!(
                f,
                "scoring sensor {sensor} of {n} on samples {samples:?} of {projections} with \
                 {amplitudes} amplitudes and {tallies} tallies"
            ),
            EvaluateErrorKind::WindowOutOfFlight {
                window,
                onset,
                len,
                sensor,
            } => {
                write!(
                    f,
                    "a window of {window} samples from used sample {onset} of {len}"
                )?;
                match sensor {
                    Some(s) => write!(f, " on sensor {s}"),
                    None => Ok(()),
                }
            }
            EvaluateErrorKind::TriggerNotFinite { time } => write!(
                f,
                "the trigger time must be a finite number of seconds, got {time}"
            ),
            EvaluateErrorKind::NoOnlineCampaign => f.write_str("no online campaign was run"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    /// The messages as the `format!` calls before the kinds wrote them.
    #[test]
    fn messages_are_those_of_the_format_strings() {
        use EvaluateErrorKind as K;
        let cases: Vec<(K, &str)> = vec![
            (
                K::TooFewFlights { count: 2 },
                "cross-validation needs at least 3 flights (one to test, one to train, one to \
                 validate), got 2",
            ),
            (
                K::ValidateCount {
                    validate_count: 3,
                    count: 4,
                },
                "--validate-count 3 leaves no training flight: with 4 flights it can be at most 2",
            ),
            (
                K::NotSerialised {
                    message: "x".into(),
                },
                "an evaluation could not be serialised: x",
            ),
            (
                K::NotOfThisVersion {
                    message: "x".into(),
                },
                "not an evaluation of this aerofdi version: x",
            ),
            (K::NothingToMerge, "no evaluation to merge"),
            (
                K::OtherCampaign {
                    flights: vec!["c.csv".into(), "d.csv".into()],
                    first: vec!["a.csv".into()],
                },
                "the evaluation of c.csv, d.csv ran another campaign (settings, sensors or \
                 amplitudes) than that of a.csv: only evaluations of the same model and settings \
                 merge",
            ),
            (K::NoFlight, "no evaluation flight given"),
            (
                K::FlightShape {
                    path: "f.csv".into(),
                    n_x: 2,
                    n_u: 0,
                    n: 3,
                    m: 1,
                },
                "f.csv: read with 2 sensors and 0 inputs, the model has 3 and 1",
            ),
            (
                K::Window { seconds: -1.5 },
                "the observation window must be a positive number of seconds, got -1.5",
            ),
            (K::NoOnsets, "at least 1 onset per flight is needed"),
            (
                K::NoOnsetWindow {
                    window: 50,
                    seconds: 2.5,
                },
                "no flight has 50 consecutive used samples (2.5 s) for an onset",
            ),
            (
                K::NoTraceWindow { window: 50 },
                "no flight has 50 consecutive used samples for the belief traces",
            ),
            (
                K::TooFewAmplitudes { got: 1 },
                "at least 2 amplitudes are needed, got 1",
            ),
            (
                K::UnknownSensor {
                    name: "zz".into(),
                    sensors: vec!["a".into(), "b".into()],
                },
                "`zz` is not a sensor of the model; its sensors are: a, b",
            ),
            (
                K::MaxFault {
                    name: "a".into(),
                    value: 0.0,
                },
                "max fault of `a` must be a positive number, got 0",
            ),
            (
                K::RepeatedSensor { name: "a".into() },
                "sensor `a` is listed twice",
            ),
            (
                K::NoMaxFault,
                "no sensor has a max_fault: give the sensors and their A_M (--max-fault \
                 name=value)",
            ),
            (
                K::SensorWithoutMaxFault { name: "b".into() },
                "sensor `b` has no max_fault: give one with --max-fault b=value",
            ),
            (
                K::ScoringShape {
                    sensor: 3,
                    n: 2,
                    samples: 0..10,
                    projections: 8,
                    amplitudes: 5,
                    tallies: 20,
                },
                "scoring sensor 3 of 2 on samples 0..10 of 8 with 5 amplitudes and 20 tallies",
            ),
            (
                K::WindowOutOfFlight {
                    window: 10,
                    onset: 5,
                    len: 12,
                    sensor: None,
                },
                "a window of 10 samples from used sample 5 of 12",
            ),
            (
                K::WindowOutOfFlight {
                    window: 10,
                    onset: 5,
                    len: 12,
                    sensor: Some(1),
                },
                "a window of 10 samples from used sample 5 of 12 on sensor 1",
            ),
            (
                K::TriggerNotFinite { time: f64::NAN },
                "the trigger time must be a finite number of seconds, got NaN",
            ),
            (K::NoOnlineCampaign, "no online campaign was run"),
        ];
        for (kind, text) in cases {
            assert_eq!(
                Error::evaluate(kind).to_string(),
                format!("evaluate: {text}")
            );
        }
    }
}
