//! A flight file as the model file records it (and the identification errors name it).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// A flight file used by the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileRecord {
    pub path: PathBuf,
    pub rows: usize,
    pub used_rows: usize,
}
