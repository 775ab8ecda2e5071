//! Writing the default data set: one CSV per flight plus a ready `p92.toml`.
//!
//! The defaults reproduce the size of the paper's data set (Cartocci et al. 2021, §6):
//! nine flights, the first five for training (2 h 20 min in total) and the other four
//! for validation (2 h 05 min), sampled at 0.1 s.

use crate::error::SimError;
use crate::flight::{COLUMNS, Flight, INPUTS, SENSORS, simulate_flight};
use crate::rng::{Stream, stream};
use rand::RngExt;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Nominal flight lengths, in tenths of a second: 2 h 20 min over five training flights
/// and 2 h 05 min over four validation flights.
const TRAIN_TENTHS: u64 = 84_000 / 5;
const VALIDATE_TENTHS: u64 = 75_000 / 4;
/// Decimal places written per column, in [`COLUMNS`] order; each is finer than the
/// column's quantisation step, so no information is lost.
const DECIMALS: [usize; 21] = [
    1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 4, 4, 4, 1, 1, 2, 2, 1, 2, 2, 0,
];

/// Size and seed of a data set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DatasetOptions {
    /// Seed of every random choice; the same seed gives byte-identical files.
    pub seed: u64,
    /// Number of flights (default 9).
    pub flights: usize,
    /// How many of them, from the first, are training flights (default 5).
    pub train: usize,
    /// Scale applied to every flight's length (default 1.0, the paper's 4 h 25 min).
    pub duration_scale: f64,
}

impl Default for DatasetOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            flights: 9,
            train: 5,
            duration_scale: 1.0,
        }
    }
}

/// Whether a flight is for fitting or for validation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Used to identify the models.
    Train,
    /// Held out to evaluate them.
    Validate,
}

impl Role {
    /// The file-name prefix, `train` or `validate`.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Train => "train",
            Role::Validate => "validate",
        }
    }
}

/// One written flight file.
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetFile {
    /// Path of the CSV file.
    pub path: PathBuf,
    /// Training or validation flight.
    pub role: Role,
    /// Number of data rows.
    pub samples: usize,
    /// Recorded duration, s.
    pub duration_s: f64,
}

/// What [`write_dataset`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetSummary {
    /// The flight files, training first.
    pub files: Vec<DatasetFile>,
    /// Path of the written `p92.toml` configuration.
    pub config: PathBuf,
}

impl DatasetSummary {
    /// Total recorded duration of the flights with `role`, s.
    pub fn total_duration_s(&self, role: Role) -> f64 {
        self.files
            .iter()
            .filter(|f| f.role == role)
            .map(|f| f.duration_s)
            .sum()
    }
}

/// Flight lengths in seconds for `opts`: each role's total is exactly its nominal
/// total, split between flights with random weights in [0.8, 1.2].
fn durations(opts: &DatasetOptions) -> Vec<(Role, f64)> {
    let mut rng = stream(opts.seed, 0, Stream::Durations);
    let mut out = Vec::with_capacity(opts.flights);
    for (role, count, tenths) in [
        (Role::Train, opts.train, TRAIN_TENTHS),
        (Role::Validate, opts.flights - opts.train, VALIDATE_TENTHS),
    ] {
        let total = (tenths as f64 * count as f64 * opts.duration_scale)
            .round()
            .max(count as f64);
        let weights: Vec<f64> = (0..count).map(|_| rng.random_range(0.8..1.2)).collect();
        let wsum: f64 = weights.iter().sum();
        let mut used = 0.0;
        for (i, w) in weights.iter().enumerate() {
            let d = if i + 1 == count {
                total - used
            } else {
                (total * w / wsum).round().max(1.0)
            };
            used += d;
            out.push((role, d / 10.0));
        }
    }
    out
}

/// Simulates the data set described by `opts` and writes it into `dir` (created if
/// missing): `train_01.csv …`, `validate_01.csv …` and the configuration `p92.toml`.
pub fn write_dataset(dir: &Path, opts: &DatasetOptions) -> Result<DatasetSummary, SimError> {
    if opts.flights == 0 || opts.flights > 99 || opts.train > opts.flights {
        return Err(SimError::InvalidArgument(format!(
            "need 1 ≤ flights ≤ 99 and train ≤ flights, got flights = {}, train = {}",
            opts.flights, opts.train
        )));
    }
    if !(opts.duration_scale.is_finite()
        && opts.duration_scale > 0.0
        && opts.duration_scale <= 10.0)
    {
        return Err(SimError::InvalidArgument(format!(
            "duration_scale must be in (0, 10], got {}",
            opts.duration_scale
        )));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SimError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    // Flights are independent (each has its own random streams), so they are simulated in
    // parallel; the files are the same whatever the number of threads.
    let mut numbers = [0usize; 2];
    let jobs: Vec<(usize, Role, f64, PathBuf)> = durations(opts)
        .into_iter()
        .enumerate()
        .map(|(index, (role, duration))| {
            let n = &mut numbers[role as usize];
            *n += 1;
            let path = dir.join(format!("{}_{:02}.csv", role.as_str(), n));
            (index, role, duration, path)
        })
        .collect();
    let files = jobs
        .into_par_iter()
        .map(|(index, role, duration, path)| {
            let flight = simulate_flight(opts.seed, index, duration)?;
            std::fs::write(&path, flight.to_csv()).map_err(io(&path))?;
            Ok(DatasetFile {
                path,
                role,
                samples: flight.len(),
                duration_s: flight.duration_s(),
            })
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let config = dir.join("p92.toml");
    std::fs::write(&config, config_text(opts.seed)).map_err(io(&config))?;
    Ok(DatasetSummary { files, config })
}

/// Formats `x` with `decimals` places, never writing a negative zero.
fn push_number(out: &mut String, x: f64, decimals: usize) {
    let start = out.len();
    // Writing to a String cannot fail.
    let _ = write!(out, "{x:.decimals$}");
    if out[start..].starts_with('-') && out[start + 1..].bytes().all(|b| b == b'0' || b == b'.') {
        out.remove(start);
    }
}

impl Flight {
    /// The flight as CSV text, exactly as [`write_dataset`] writes it: a header of
    /// [`COLUMNS`] and one row per sample, each column with a fixed number of decimals
    /// finer than its quantisation step.
    pub fn to_csv(&self) -> String {
        let cols = self.columns();
        let mut out = String::with_capacity(self.len() * 160);
        out.push_str(&COLUMNS.join(","));
        out.push('\n');
        for row in 0..self.len() {
            // time_s from the integer sample index, exact in decimal.
            let _ = write!(out, "{}.{}", row / 10, row % 10);
            for (c, decimals) in cols.iter().zip(DECIMALS).skip(1) {
                out.push(',');
                push_number(&mut out, c[row], decimals);
            }
            out.push('\n');
        }
        out
    }
}

/// Largest fault amplitude to study per sensor, in the sensor's unit.
///
/// α, β and TAS are the paper's Table 5 values (9, 19 and 3 times the RMS error of
/// their static linear models on this simulated data). The others are sized the same
/// way, at three to four times the validation RMSE of the sensor's static linear model
/// (least squares on all other sensors and inputs, five 28-minute training flights of
/// seed 1 and a held-out validation flight: the regression of
/// `tests/sim/predictability.rs`, which prints these RMSEs), in every case well above the
/// sensor's noise and bias. The heading has no static linear model (its error exceeds
/// its spread: ψ integrates the yaw rate), so its bound is a gross heading error.
const MAX_FAULT: [f64; 14] = [
    2.0,  // alpha, deg (Table 5; model RMSE 0.23)
    5.0,  // beta, deg (Table 5; 0.27)
    3.0,  // tas, m/s (Table 5; 1.0)
    20.0, // phi, deg (6.3: roll angle is weakly tied to the other signals)
    6.0,  // theta, deg (1.5)
    20.0, // psi, deg (no static model; gross heading error)
    2.5,  // p, deg/s (0.61)
    2.0,  // q, deg/s (0.46)
    5.0,  // r, deg/s (1.3)
    0.03, // nx, g (0.0063)
    0.03, // ny, g (0.0067)
    0.25, // nz, g (0.057)
    80.0, // zlaser, m (19: unmodelled terrain)
    80.0, // zgps, m (19)
];

/// The `p92.toml` configuration for data written with `seed`.
pub(crate) fn config_text(seed: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# aerofdi configuration: simulated Tecnam P92-class aircraft (aerofdi-sim, seed {seed})"
    );
    s.push_str("name = \"p92-sim\"\n\n[data]\ntime_column = \"time_s\"\nsample_time = 0.1\n");
    s.push_str(
        "use_when = \"tas > 20\"        # sample rule: rows used for fitting and evaluation\n",
    );
    for ((name, unit), fault) in SENSORS.iter().zip(MAX_FAULT) {
        let _ = write!(
            s,
            "\n[[sensors]]\nname = \"{name}\"\nunit = \"{unit}\"\nmax_fault = {fault:?}\n"
        );
    }
    for (name, unit) in INPUTS {
        let _ = write!(s, "\n[[inputs]]\nname = \"{name}\"\nunit = \"{unit}\"\n");
    }
    s.push_str("\n[stepwise]\np_enter = 0.05\np_remove = 0.10\n\n[bayes]\nthreshold = 0.7\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_durations_match_the_paper() {
        let d = durations(&DatasetOptions::default());
        let total = |r: Role| d.iter().filter(|x| x.0 == r).map(|x| x.1).sum::<f64>();
        assert_eq!(d.len(), 9);
        assert!((total(Role::Train) - 8400.0).abs() < 1e-6);
        assert!((total(Role::Validate) - 7500.0).abs() < 1e-6);
        assert!(
            d[..5].iter().all(|x| x.0 == Role::Train)
                && d[5..].iter().all(|x| x.0 == Role::Validate)
        );
        assert!(d.iter().all(|x| (1000.0..2500.0).contains(&x.1)));
    }

    #[test]
    fn numbers_never_print_negative_zero() {
        let mut s = String::new();
        push_number(&mut s, -0.00001, 2);
        s.push(',');
        push_number(&mut s, -1.5, 1);
        assert_eq!(s, "0.00,-1.5");
    }

    #[test]
    fn config_lists_every_sensor_and_input() {
        let c = config_text(1);
        assert!(c.starts_with("# aerofdi configuration: simulated Tecnam P92-class aircraft (aerofdi-sim, seed 1)\nname = \"p92-sim\"\n"));
        assert_eq!(c.matches("[[sensors]]").count(), 14);
        assert_eq!(c.matches("[[inputs]]").count(), 6);
        assert!(c.contains("name = \"alpha\"\nunit = \"deg\"\nmax_fault = 2.0\n"));
        assert!(c.contains("name = \"engine_rpm\"\nunit = \"rpm\"\n"));
        assert!(c.ends_with("[bayes]\nthreshold = 0.7\n"));
    }

    #[test]
    fn bad_options_are_rejected() {
        let dir = std::env::temp_dir().join("aerofdi-sim-never-written");
        for opts in [
            DatasetOptions {
                flights: 0,
                ..Default::default()
            },
            DatasetOptions {
                train: 10,
                ..Default::default()
            },
            DatasetOptions {
                duration_scale: f64::NAN,
                ..Default::default()
            },
        ] {
            assert!(matches!(
                write_dataset(&dir, &opts),
                Err(SimError::InvalidArgument(_))
            ));
        }
    }
}
