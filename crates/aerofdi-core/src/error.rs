//! The crate's error type: every fallible call returns `Result<_, Error>`.

use core::fmt;

/// Why a model, a parameter or a call was rejected.
///
/// Non-finite *samples* are not errors: they are skipped and reported as such
/// (see [`Validity`](crate::Validity) and [`Diagnosis::skipped`](crate::Diagnosis)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// Fewer than two sensors: isolation needs a choice between sensors.
    TooFewSensors {
        /// The number of sensors given.
        n: usize,
    },
    /// A slice has the wrong length.
    Length {
        /// Which slice.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
    /// A model entry or a parameter is NaN or infinite.
    NonFinite {
        /// Which slice or parameter.
        what: &'static str,
    },
    /// `W[i][i]` is not 1 (`W = I − W_x`, eq 6, and eq 18 relies on it).
    NotUnitDiagonal {
        /// The offending row and column.
        index: usize,
    },
    /// An entry that must be strictly positive is not (a standard deviation, a mean distance).
    NotPositive {
        /// Which slice.
        what: &'static str,
        /// The offending entry.
        index: usize,
    },
    /// `S_r` is not symmetric.
    NotSymmetric,
    /// `S_r` is not positive definite (its Cholesky factorisation broke down).
    NotPositiveDefinite,
    /// `W_t S_r W_tᵀ` differs from `I` (eq 30) by more than [`WHITENING_TOLERANCE`](crate::WHITENING_TOLERANCE).
    NotWhitening,
    /// A fault direction has zero (or non-finite) norm after the transformation.
    ZeroDirection {
        /// The sensor whose direction is degenerate.
        index: usize,
    },
    /// A scalar parameter is outside its documented range.
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
    },
    /// A string is not one of `maha-pr`, `maha-tr`, `rbe-pr`, `rbe-tr`.
    UnknownMethod,
    /// A row's time is NaN or infinite ([`Session`](crate::Session)).
    TimeNotFinite,
    /// A row's time is not after the previous row's ([`Session::last_time`](crate::Session::last_time)).
    TimeNotAfter,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::TooFewSensors { n } => write!(f, "at least 2 sensors are needed, got {n}"),
            Error::Length {
                what,
                expected,
                found,
            } => write!(f, "`{what}` has length {found}, expected {expected}"),
            Error::NonFinite { what } => write!(f, "`{what}` contains a NaN or infinite value"),
            Error::NotUnitDiagonal { index } => {
                write!(f, "W[{index}][{index}] is not 1 (W = I - W_x)")
            }
            Error::NotPositive { what, index } => {
                write!(f, "`{what}[{index}]` must be strictly positive")
            }
            Error::NotSymmetric => f.write_str("S_r is not symmetric"),
            Error::NotPositiveDefinite => f.write_str("S_r is not positive definite"),
            Error::NotWhitening => f.write_str("W_t S_r W_t^T is not the identity (eq 30)"),
            Error::ZeroDirection { index } => {
                write!(f, "the fault direction of sensor {index} has zero norm")
            }
            Error::InvalidParameter { what } => write!(f, "parameter `{what}` is out of range"),
            Error::UnknownMethod => {
                f.write_str("unknown method (expected maha-pr, maha-tr, rbe-pr or rbe-tr)")
            }
            Error::TimeNotFinite => f.write_str("the row's time is NaN or infinite"),
            Error::TimeNotAfter => f.write_str("the row's time is not after the previous row's"),
        }
    }
}

impl core::error::Error for Error {}

/// Checks that `slice` has length `expected`.
pub(crate) fn check_len(what: &'static str, slice: &[f64], expected: usize) -> Result<(), Error> {
    if slice.len() == expected {
        Ok(())
    } else {
        Err(Error::Length {
            what,
            expected,
            found: slice.len(),
        })
    }
}

/// Checks that every entry of `slice` is finite.
pub(crate) fn check_finite(what: &'static str, slice: &[f64]) -> Result<(), Error> {
    if slice.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}
