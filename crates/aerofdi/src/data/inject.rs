//! Fault injection into a CSV flight log: an additive fault f_i(t) on one sensor column (eq 8),
//! of the paper's step shape (eq 9) or of the shapes real sensors show beyond it.
//!
//! Only the faulty cells change; every other cell, the header and the column order are copied
//! as read. Missing (empty) cells stay missing.

use std::io::{Read, Write};
use std::path::Path;

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;

pub use crate::data::FaultSpecError;
use crate::data::Header;
use crate::error::{DataErrorKind, Error, Result, Row};

/// The fault's shape in time, from the onset T on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// x + A for t ≥ T (eq 9).
    Step { amplitude: f64 },
    /// Drift: x + A·min(1, (t − T)/ramp_s), a linear ramp to A that then holds.
    Ramp { amplitude: f64, ramp_s: f64 },
    /// Stuck sensor: from T on, every value equals the last value before T.
    Stuck,
    /// Extra noise: x + n, n zero-mean Gaussian with standard deviation `std`, seeded.
    Noise { std: f64, seed: u64 },
    /// Intermittent step: x + A during the first `duty` share of every `period_s` from T on.
    Intermittent {
        amplitude: f64,
        period_s: f64,
        duty: f64,
    },
}

/// Where and when a fault is injected.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FaultSpec {
    /// The faulty sensor's column.
    pub sensor: String,
    /// Onset T, in the time column's seconds.
    pub at: f64,
    /// End of the fault (exclusive); none: to the end of the flight.
    pub until: Option<f64>,
    pub shape: Shape,
}

impl FaultSpec {
    /// Checks the onset, the end and the shape's parameters.
    pub fn validate(&self) -> std::result::Result<(), FaultSpecError> {
        let finite_positive = |v: f64| v.is_finite() && v > 0.0;
        if !self.at.is_finite() {
            return Err(FaultSpecError::OnsetNotFinite { at: self.at });
        }
        if let Some(until) = self.until
            && until.partial_cmp(&self.at) != Some(std::cmp::Ordering::Greater)
        {
            return Err(FaultSpecError::EndsBeforeStart { at: self.at, until });
        }
        match self.shape {
            Shape::Step { amplitude } | Shape::Ramp { amplitude, .. } if !amplitude.is_finite() => {
                Err(FaultSpecError::AmplitudeNotFinite { amplitude })
            }
            Shape::Ramp { ramp_s, .. } if !finite_positive(ramp_s) => {
                Err(FaultSpecError::RampNotPositive { ramp_s })
            }
            Shape::Noise { std, .. } if !finite_positive(std) => {
                Err(FaultSpecError::NoiseNotPositive { std })
            }
            Shape::Intermittent {
                amplitude,
                period_s,
                duty,
            } if !(amplitude.is_finite()
                && finite_positive(period_s)
                && duty > 0.0
                && duty < 1.0) =>
            {
                Err(FaultSpecError::Intermittent {
                    amplitude,
                    period_s,
                    duty,
                })
            }
            _ => Ok(()),
        }
    }
}

/// What an injection changed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Injected {
    /// Rows whose value changed or were held (missing cells are not counted).
    pub faulty_rows: usize,
    /// Time of the first faulty row.
    pub first_time: f64,
}

/// Copies the CSV flight `input` to `output` with `fault` injected, reading time from
/// `time_column`. `name` is used in error messages.
pub fn inject_csv(
    input: impl Read,
    output: impl Write,
    name: &Path,
    time_column: &str,
    fault: &FaultSpec,
) -> Result<Injected> {
    let invalid = |error: FaultSpecError| Error::data(name, DataErrorKind::InvalidFault { error });
    let unreadable = |e: ::csv::Error| crate::data::unreadable(name, e);
    let not_written = |e: ::csv::Error| {
        Error::data(
            name,
            DataErrorKind::NotWritten {
                detail: e.to_string(),
            },
        )
    };
    fault.validate().map_err(invalid)?;
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(input);
    let header = reader.headers().map_err(unreadable)?.clone();
    let columns = Header::new(&header);
    let column = |wanted: &str, role: &str| columns.find(name, wanted, role);
    let time_col = column(time_column, "time column")?;
    let sensor_col = column(&fault.sensor, "faulty sensor")?;
    let mut writer = ::csv::Writer::from_writer(output);
    writer.write_record(&header).map_err(not_written)?;

    let mut noise = match fault.shape {
        Shape::Noise { std, seed } => Some((
            Pcg64::seed_from_u64(seed),
            // `validate` refused a std that is not finite and positive, which is all `Normal` refuses.
            Normal::new(0.0, std).map_err(|_| invalid(FaultSpecError::NoiseNotPositive { std }))?,
        )),
        _ => None,
    };
    let mut held: Option<f64> = None;
    let mut last_before: Option<f64> = None;
    let mut injected = Injected {
        faulty_rows: 0,
        first_time: f64::NAN,
    };
    let mut previous_time: Option<f64> = None;
    let mut record = ::csv::StringRecord::new();
    let mut out: Vec<String> = Vec::with_capacity(header.len());
    while reader.read_record(&mut record).map_err(unreadable)? {
        let line = record.position().map_or(0, |p| p.line());
        // Empty cells (and NaN) are missing values: they are copied as they are.
        let number = |col: usize| -> Result<Option<f64>> {
            let v = columns.number(name, &record, col)?;
            Ok((!v.is_nan()).then_some(v))
        };
        let at_time =
            |column: Option<String>, kind| Error::data_at(name, Row::Line(line), column, kind);
        let t = number(time_col)?.ok_or_else(|| at_time(None, DataErrorKind::EmptyTimeCell))?;
        if !t.is_finite() {
            return Err(at_time(
                Some(time_column.to_string()),
                DataErrorKind::TimeInfinite { time: t },
            ));
        }
        if let Some(previous) = previous_time
            && t <= previous
        {
            return Err(at_time(
                Some(time_column.to_string()),
                DataErrorKind::TimeNotIncreasing { time: t, previous },
            ));
        }
        previous_time = Some(t);
        let active = t >= fault.at && fault.until.is_none_or(|end| t < end);
        let value = number(sensor_col)?;
        let new_value = match value {
            Some(x) if active => {
                let f = match fault.shape {
                    Shape::Step { amplitude } => x + amplitude,
                    Shape::Ramp { amplitude, ramp_s } => {
                        x + amplitude * ((t - fault.at) / ramp_s).min(1.0)
                    }
                    Shape::Stuck => *held.get_or_insert(last_before.unwrap_or(x)),
                    Shape::Noise { .. } => match &mut noise {
                        Some((rng, normal)) => x + normal.sample(rng),
                        None => unreachable!("the generator exists for the noise shape"),
                    },
                    Shape::Intermittent {
                        amplitude,
                        period_s,
                        duty,
                    } => {
                        let phase = ((t - fault.at) / period_s).fract();
                        if phase < duty { x + amplitude } else { x }
                    }
                };
                if injected.faulty_rows == 0 {
                    injected.first_time = t;
                }
                injected.faulty_rows += 1;
                Some(f)
            }
            Some(x) => {
                if t < fault.at {
                    last_before = Some(x);
                }
                None
            }
            None => None,
        };
        out.clear();
        out.extend(record.iter().map(str::to_string));
        if let Some(v) = new_value {
            out[sensor_col] = format_value(v);
        }
        writer.write_record(&out).map_err(not_written)?;
    }
    writer.flush().map_err(|e| Error::io(name, e))?;
    if injected.faulty_rows == 0 {
        return Err(Error::data_in_column(
            name,
            &fault.sensor,
            DataErrorKind::NothingInjected { at: fault.at },
        ));
    }
    Ok(injected)
}

/// The shortest text that reads back as exactly `v`.
fn format_value(v: f64) -> String {
    format!("{v}")
}

#[cfg(test)]
mod tests {
    use super::*;

    const FLIGHT: &str = "t,a,b\n0,1.5,x\n1,2,y\n2,,z\n3,4,w\n4,5,v\n";

    fn run(shape: Shape, at: f64, until: Option<f64>) -> Result<(String, Injected)> {
        let fault = FaultSpec {
            sensor: "a".into(),
            at,
            until,
            shape,
        };
        let mut out = Vec::new();
        let injected = inject_csv(FLIGHT.as_bytes(), &mut out, Path::new("f.csv"), "t", &fault)?;
        Ok((String::from_utf8(out).unwrap(), injected))
    }

    fn column_a(csv: &str) -> Vec<String> {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().to_string())
            .collect()
    }

    #[test]
    fn an_invalid_fault_is_refused_with_its_kind_before_any_row_is_written() {
        let kind = |shape: Shape, at: f64, until: Option<f64>| match run(shape, at, until) {
            Err(Error::Data {
                path,
                kind: DataErrorKind::InvalidFault { error },
                ..
            }) => {
                assert_eq!(path, Path::new("f.csv"));
                error
            }
            other => panic!("{other:?}"),
        };
        let step = Shape::Step { amplitude: 1.0 };
        assert_eq!(
            kind(step, f64::NAN, None).to_string(),
            "onset time NaN is not finite"
        );
        assert_eq!(
            kind(step, 2.0, Some(2.0)),
            FaultSpecError::EndsBeforeStart {
                at: 2.0,
                until: 2.0
            }
        );
        assert!(matches!(
            kind(
                Shape::Step {
                    amplitude: f64::INFINITY
                },
                0.0,
                None
            ),
            FaultSpecError::AmplitudeNotFinite { .. }
        ));
        assert_eq!(
            kind(
                Shape::Ramp {
                    amplitude: 1.0,
                    ramp_s: 0.0
                },
                0.0,
                None
            ),
            FaultSpecError::RampNotPositive { ramp_s: 0.0 }
        );
        assert_eq!(
            kind(Shape::Noise { std: -1.0, seed: 1 }, 0.0, None),
            FaultSpecError::NoiseNotPositive { std: -1.0 }
        );
        let e = kind(
            Shape::Intermittent {
                amplitude: 1.0,
                period_s: 2.0,
                duty: 1.0,
            },
            0.0,
            None,
        );
        assert_eq!(
            Error::data("f.csv", DataErrorKind::InvalidFault { error: e }).to_string(),
            "f.csv: fault: intermittent fault needs a finite amplitude, a positive period and \
             0 < duty < 1 (got 1, 2 s, 1)"
        );
    }

    #[test]
    fn a_step_changes_only_the_faulty_cells() {
        let (out, injected) = run(Shape::Step { amplitude: 0.25 }, 1.0, None).unwrap();
        assert_eq!(column_a(&out), ["1.5", "2.25", "", "4.25", "5.25"]);
        assert_eq!(injected.faulty_rows, 3);
        assert_eq!(injected.first_time, 1.0);
        // Every other cell is unchanged.
        for (a, b) in FLIGHT.lines().zip(out.lines()) {
            let (a, b): (Vec<_>, Vec<_>) = (a.split(',').collect(), b.split(',').collect());
            assert_eq!((a[0], a[2]), (b[0], b[2]));
        }
    }

    #[test]
    fn ramp_stuck_and_intermittent_follow_their_definitions() {
        let (out, _) = run(
            Shape::Ramp {
                amplitude: 2.0,
                ramp_s: 2.0,
            },
            1.0,
            None,
        )
        .unwrap();
        assert_eq!(column_a(&out), ["1.5", "2", "", "6", "7"]);
        let (out, _) = run(Shape::Stuck, 1.0, None).unwrap();
        assert_eq!(column_a(&out), ["1.5", "1.5", "", "1.5", "1.5"]);
        let shape = Shape::Intermittent {
            amplitude: 1.0,
            period_s: 2.0,
            duty: 0.5,
        };
        let (out, _) = run(shape, 0.0, None).unwrap();
        assert_eq!(column_a(&out), ["2.5", "2", "", "4", "6"]);
        let (out, _) = run(Shape::Step { amplitude: 1.0 }, 1.0, Some(3.0)).unwrap();
        assert_eq!(column_a(&out), ["1.5", "3", "", "4", "5"]);
    }

    #[test]
    fn noise_is_seeded() {
        let shape = Shape::Noise { std: 0.1, seed: 7 };
        let (a, _) = run(shape, 0.0, None).unwrap();
        let (b, _) = run(shape, 0.0, None).unwrap();
        assert_eq!(a, b);
        assert_ne!(column_a(&a)[0], "1.5");
        let (c, _) = run(Shape::Noise { std: 0.1, seed: 8 }, 0.0, None).unwrap();
        assert_ne!(a, c);
    }

    #[test]
    fn bad_requests_are_explained() {
        let msg = run(Shape::Step { amplitude: 1.0 }, 10.0, None)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("nothing was injected"), "{msg}");
        let fault = FaultSpec {
            sensor: "nope".into(),
            at: 0.0,
            until: None,
            shape: Shape::Stuck,
        };
        let msg = inject_csv(
            FLIGHT.as_bytes(),
            Vec::new(),
            Path::new("f.csv"),
            "t",
            &fault,
        )
        .unwrap_err()
        .to_string();
        assert!(
            msg.contains("f.csv") && msg.contains("column `nope` (faulty sensor)"),
            "{msg}"
        );
        let msg = run(
            Shape::Ramp {
                amplitude: 1.0,
                ramp_s: 0.0,
            },
            0.0,
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(msg.contains("ramp duration"), "{msg}");
    }
}
