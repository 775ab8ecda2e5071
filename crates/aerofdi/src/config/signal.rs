//! The signal tables of the configuration (`[[sensors]]`, `[[inputs]]`, `[[signals]]`): a
//! signal's name and where it comes from in a log ([`Source`]: column or topic/field, unit
//! conversion, resampling onto the log's grid).

use serde::{Deserialize, Serialize};

use super::error::ConfigFault;
use crate::error::{Allowed, ConfigErrorKind};

/// How a signal's own samples are brought onto the common grid of a log (ULog, DataFlash).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Resample {
    /// Straight line between the two samples around a grid time.
    #[default]
    Linear,
    /// The latest sample at or before a grid time (zero-order hold).
    Hold,
}

/// Where a signal comes from and how its raw values become the signal's unit: the keys shared by
/// `[[sensors]]`, `[[inputs]]` and `[[signals]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The field in the log: a column (CSV, Parquet), `topic[:multi_id].field` (ULog),
    /// `MSG[instance].Field` (DataFlash); the signal's name when absent.
    pub source: Option<String>,
    /// value = raw · scale + offset.
    pub scale: f64,
    pub offset: f64,
    /// Resampling onto the grid of a log.
    pub resample: Resample,
    /// Grid samples farther than this (seconds) from the signal's samples are missing: for
    /// `linear` a gap between two samples longer than this, for `hold` a sample older than this.
    pub max_gap_s: f64,
}

impl Default for Source {
    fn default() -> Self {
        Source {
            source: None,
            scale: 1.0,
            offset: 0.0,
            resample: Resample::Linear,
            max_gap_s: DEFAULT_MAX_GAP_S,
        }
    }
}

impl Source {
    /// Applies `scale` and `offset`; the identity leaves the value's bits untouched.
    pub fn convert(&self, raw: f64) -> f64 {
        if self.scale == 1.0 && self.offset == 0.0 {
            raw
        } else {
            raw * self.scale + self.offset
        }
    }

    /// Checks the keys of the signal `name` of `table` (`sensors`, `inputs`, `signals`).
    pub(super) fn validate(&self, table: &str, name: &str) -> std::result::Result<(), ConfigFault> {
        let key = |field: &str| format!("{table}.{name}.{field}");
        let out_of_range = |field: &str, value: f64, allowed: Allowed| {
            Err(ConfigFault::new(
                key(field),
                ConfigErrorKind::OutOfRange { value, allowed },
            ))
        };
        if !(self.scale.is_finite() && self.scale != 0.0) {
            return out_of_range("scale", self.scale, Allowed::FiniteNonZero);
        }
        if !self.offset.is_finite() {
            return out_of_range("offset", self.offset, Allowed::Finite);
        }
        if !(self.max_gap_s.is_finite() && self.max_gap_s > 0.0) {
            return out_of_range("max_gap_s", self.max_gap_s, Allowed::PositiveSeconds);
        }
        if self.source.as_deref().is_some_and(|s| s.trim().is_empty()) {
            return Err(ConfigFault::new(
                key("source"),
                ConfigErrorKind::EmptySource,
            ));
        }
        Ok(())
    }
}

/// Default of `max_gap_s`, seconds.
pub const DEFAULT_MAX_GAP_S: f64 = 1.0;

fn one() -> f64 {
    1.0
}
fn default_max_gap() -> f64 {
    DEFAULT_MAX_GAP_S
}
/// Whether an offset (or another default-zero number) is 0, to leave it out of the TOML.
pub(super) fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}
fn is_default_max_gap(x: &f64) -> bool {
    *x == DEFAULT_MAX_GAP_S
}
fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
}

/// Defines a signal table: its own keys plus the source keys shared by all signal tables
/// (`source`, `scale`, `offset`, `resample`, `max_gap_s`; see [`Source`]). The keys are repeated in
/// each struct rather than `#[serde(flatten)]`ed because flattening defeats `deny_unknown_fields`.
macro_rules! signal_table {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident : $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            /// Signal name (and, without `source`, the column name in the flight logs).
            pub name: String,
            /// Unit, for tables and figures.
            #[serde(default)]
            pub unit: String,
            $($(#[$fmeta])* pub $field: $ty,)*
            /// The field in the log; the name when absent (see [`Source::source`]).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub source: Option<String>,
            #[serde(default = "one", skip_serializing_if = "is_one")]
            pub scale: f64,
            #[serde(default, skip_serializing_if = "is_zero")]
            pub offset: f64,
            #[serde(default, skip_serializing_if = "is_default")]
            pub resample: Resample,
            #[serde(default = "default_max_gap", skip_serializing_if = "is_default_max_gap")]
            pub max_gap_s: f64,
        }

        impl $name {
            /// Where the signal comes from and how it is converted.
            pub fn source(&self) -> Source {
                Source {
                    source: self.source.clone(),
                    scale: self.scale,
                    offset: self.offset,
                    resample: self.resample,
                    max_gap_s: self.max_gap_s,
                }
            }
        }
    };
}

signal_table! {
    /// `[[sensors]]`: one sensor of x.
    SensorConfig {
        /// The paper's A_M (§8): largest fault amplitude of campaigns, in the sensor's unit.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_fault: Option<f64>,
    }
}

signal_table! {
    /// `[[inputs]]`: one input of u.
    InputConfig {}
}

signal_table! {
    /// `[[signals]]`: a signal that is read and resampled but not modelled, e.g. for the sample
    /// rule or `convert`.
    SignalConfig {}
}
