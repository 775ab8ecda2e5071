//! The formats of flight files: which one a file is (by its extension) and the reader that opens
//! it ([`LogSource`]).

use std::path::Path;

use crate::data::dataflash::DataFlash;
use crate::data::source::LogSource;
use crate::data::ulog::ULog;
use crate::error::{DataErrorKind, Error, Result};

/// The file formats [`read_flight`](crate::data::read_flight) knows, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Parquet,
    ULog,
    DataFlash,
}

impl Format {
    /// The format of `path` by its extension (case-insensitive): `.csv`, `.parquet`/`.pq`, `.ulg`,
    /// `.bin`.
    pub fn of(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(Format::Csv),
            Some("parquet" | "pq") => Ok(Format::Parquet),
            Some("ulg") => Ok(Format::ULog),
            Some("bin") => Ok(Format::DataFlash),
            _ => Err(Error::data(path, DataErrorKind::UnknownFormat)),
        }
    }

    /// Opens `path` with this format's reader.
    pub(crate) fn open(self, path: &Path) -> Result<Box<dyn LogSource>> {
        Ok(match self {
            Format::Csv => Box::new(crate::data::csv::CsvFile::open(path)?),
            #[cfg(feature = "parquet")]
            Format::Parquet => Box::new(crate::data::parquet::ParquetFile::open(path)?),
            #[cfg(not(feature = "parquet"))]
            Format::Parquet => return Err(Error::data(path, DataErrorKind::NoParquetSupport)),
            Format::ULog => Box::new(ULog::open(path)?),
            Format::DataFlash => Box::new(DataFlash::open(path)?),
        })
    }
}
