//! Flight data: one [`Flight`] per log file, its sensor and input columns in model order and the
//! rows the sample rule selects. Flights are never concatenated: time series stay per flight.

mod csv;

use std::path::{Path, PathBuf};

pub use self::csv::read_csv;

use crate::config::Config;
use crate::error::Result;

/// One flight's signals on its own time grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// Where the flight was read from.
    pub path: PathBuf,
    /// Time of each row, seconds, strictly increasing.
    pub time: Vec<f64>,
    /// Sensor values in the sensors' unit, row-major: `rows × n_x`.
    pub x: Vec<f64>,
    /// Input values, row-major: `rows × n_u`.
    pub u: Vec<f64>,
    /// Rows selected by the sample rule (§6); only these are used by fitting and evaluation.
    pub used: Vec<bool>,
    pub n_x: usize,
    pub n_u: usize,
}

impl Flight {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.time.len()
    }

    /// Number of rows the sample rule selects.
    pub fn used_rows(&self) -> usize {
        self.used.iter().filter(|&&u| u).count()
    }

    /// Sensor values of row `k`.
    pub fn x_row(&self, k: usize) -> &[f64] {
        &self.x[k * self.n_x..(k + 1) * self.n_x]
    }

    /// Input values of row `k`.
    pub fn u_row(&self, k: usize) -> &[f64] {
        &self.u[k * self.n_u..(k + 1) * self.n_u]
    }

    /// Indices of the used rows.
    pub fn used_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.used
            .iter()
            .enumerate()
            .filter_map(|(k, &u)| u.then_some(k))
    }
}

/// Reads one flight log, choosing the reader by the file's extension (`.csv`).
pub fn read_flight(path: &Path, config: &Config) -> Result<Flight> {
    read_csv(path, config)
}

/// Reads several flight logs, failing on the first bad one.
pub fn read_flights(paths: &[PathBuf], config: &Config) -> Result<Vec<Flight>> {
    paths.iter().map(|p| read_flight(p, config)).collect()
}
