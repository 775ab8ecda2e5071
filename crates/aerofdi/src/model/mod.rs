//! The model file: a self-describing JSON document with everything needed to apply a fitted model
//! without its configuration (format `aerofdi-model`, version [`VERSION`]). `file.rs` is its
//! content and checks, `read.rs` its JSON form, `error.rs` what can be wrong with it.

mod error;
mod file;
mod read;
mod record;

pub use self::error::{FORMAT, ModelErrorKind, VERSION};
pub use self::file::{
    Detection, FalseAlarmRecord, MeanDistances, ModelFile, SensorSelection, Signal, SizeRule,
};
pub use self::record::FileRecord;
