//! What a flight file contains, as text for a person writing a configuration (`aerofdi inspect`).

use std::path::Path;

use crate::data::Format;
use crate::error::Result;

/// A description of `path`: for ULog its topics (multi-ids, fields with types, message counts,
/// rates, first values), info, parameters and dropouts; for DataFlash its messages and fields;
/// for CSV and Parquet its columns, rows and first values.
pub fn inspect(path: &Path) -> Result<String> {
    Format::of(path)?.open(path)?.describe()
}
