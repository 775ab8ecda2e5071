//! Error type of the simulator.

use std::path::PathBuf;

/// Everything that can go wrong while simulating or writing a data set.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// An argument is out of its valid range.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// The trim solver did not converge for the requested flight condition.
    #[error("trim did not converge at V = {speed_mps} m/s, h = {altitude_m} m")]
    TrimFailed {
        /// Requested true air speed, m/s.
        speed_mps: f64,
        /// Requested altitude above mean sea level, m.
        altitude_m: f64,
    },
    /// The simulated state left the physically valid envelope (NaN, crash, …).
    #[error("flight {index} diverged at t = {time_s:.1} s: {reason}")]
    Diverged {
        /// Flight index.
        index: usize,
        /// Simulation time of the failure, s.
        time_s: f64,
        /// What was wrong.
        reason: String,
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
