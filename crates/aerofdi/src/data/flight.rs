//! [`Flight`]: one log's sensor and input columns in model order, its time grid, and which rows
//! are used and which are missing; the accessors every later step reads it through.

use std::path::PathBuf;

use super::error::FlightShape;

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
    /// Rows where a sensor or input has no finite value (never used).
    pub missing: Vec<bool>,
    pub n_x: usize,
    pub n_u: usize,
}

impl Flight {
    /// The one check that the flight has `n` sensors and `m` inputs (those of a model or a
    /// configuration; a flight read with another configuration may not).
    pub fn check_shape(&self, n: usize, m: usize) -> std::result::Result<(), FlightShape> {
        if self.n_x != n || self.n_u != m {
            return Err(FlightShape {
                path: self.path.clone(),
                n_x: self.n_x,
                n_u: self.n_u,
                n,
                m,
            });
        }
        Ok(())
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.time.len()
    }

    /// Number of rows the sample rule selects.
    pub fn used_rows(&self) -> usize {
        self.used.iter().filter(|&&u| u).count()
    }

    /// Number of rows where a sensor or input is missing.
    pub fn missing_rows(&self) -> usize {
        self.missing.iter().filter(|&&m| m).count()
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

    /// The used samples split where the time between two consecutive ones exceeds `max_gap_s`:
    /// ranges of positions in the list of used samples ([`Flight::used_indices`]), in order,
    /// covering every used sample once. A flight without used samples has no segment.
    pub fn used_segments(&self, max_gap_s: f64) -> Vec<std::ops::Range<usize>> {
        let times: Vec<f64> = self.used_indices().map(|k| self.time[k]).collect();
        let mut segments = Vec::new();
        let mut start = 0;
        for j in 1..times.len() {
            if times[j] - times[j - 1] > max_gap_s {
                segments.push(start..j);
                start = j;
            }
        }
        if !times.is_empty() {
            segments.push(start..times.len());
        }
        segments
    }

    /// Seconds between consecutive segments of [`Flight::used_segments`] (from the last used
    /// sample of one to the first of the next), summed.
    pub fn gap_seconds(&self, max_gap_s: f64) -> f64 {
        let times: Vec<f64> = self.used_indices().map(|k| self.time[k]).collect();
        let segments = self.used_segments(max_gap_s);
        segments
            .windows(2)
            .map(|w| times[w[1].start] - times[w[0].end - 1])
            // From +0 (an empty `sum` is −0, printed "-0").
            .fold(0.0, |total, gap| total + gap)
    }

    /// One line for logs: segments of used samples and the seconds between them.
    pub fn segments_summary(&self, max_gap_s: f64) -> String {
        let n = self.used_segments(max_gap_s).len();
        format!(
            "{}: {n} segment(s), {:.3} s in gaps longer than {max_gap_s} s",
            self.path.display(),
            self.gap_seconds(max_gap_s)
        )
    }

    /// One line for logs: rows, used rows, missing rows.
    pub fn summary(&self) -> String {
        format!(
            "{}: {} rows, {} used, {} with a missing sensor or input",
            self.path.display(),
            self.rows(),
            self.used_rows(),
            self.missing_rows()
        )
    }
}
