//! The ground floor of the crate: where in an input an error is. It imports nothing of the
//! crate, so that every module's error kinds can use it.

use std::fmt;

/// Where in a table a data error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    /// A line of a CSV file (the header is line 1).
    Line(u64),
    /// A row of a Parquet file, a frame or a flight, from 1.
    Number(usize),
}

impl fmt::Display for Row {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Row::Line(n) => write!(f, "line {n}"),
            Row::Number(n) => write!(f, "row {n}"),
        }
    }
}
