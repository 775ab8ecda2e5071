//! What is wrong with a model file (or a model in memory): [`ModelErrorKind`], the kind of
//! [`Error::Model`](crate::Error::Model).

use std::fmt;

use crate::config::ConfigErrorKind;
use crate::config::ConfigMessage;

// The format and version are defined here, at the bottom of the module, because the errors
// name them.
/// Value of the `format` key.
pub const FORMAT: &str = "aerofdi-model";
/// Value of the `version` key this library writes and reads.
pub const VERSION: u32 = 2;

/// What is wrong with a model file (or a model in memory). A `key` is the model file's key
/// (`wx`, `detection.direction_thresholds`).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelErrorKind {
    /// The model could not be written as JSON; `message` is the writer's.
    NotSerialised { message: String },
    /// Not JSON; `message` is the parser's.
    NotJson { message: String },
    /// The `format` key names another format.
    OtherFormat { format: String },
    /// No `format` key.
    NoFormat,
    /// A model format version this build does not read.
    UnsupportedVersion { version: u64 },
    /// No numeric `version` key.
    NoVersion,
    /// A key is missing or of the wrong type; `message` is the JSON reader's.
    Schema { message: String },
    /// The core refuses the model.
    NotUsableByCore { source: aerofdi_core::Error },
    /// Fewer than 2 sensors.
    TooFewSensors { got: usize },
    /// An entry `name` of `key` (`sensors`, `inputs`) has a non-finite mean or std, or std <= 0.
    SignalScale { key: &'static str, name: String },
    /// The matrix `key` has `rows` rows instead of `expected`.
    MatrixRows {
        key: &'static str,
        rows: usize,
        expected: usize,
    },
    /// Row `row` of the matrix `key` has `len` entries instead of `expected`.
    MatrixRowLength {
        key: &'static str,
        row: usize,
        len: usize,
        expected: usize,
    },
    /// The entry `row`, `column` of the matrix `key` is not finite.
    MatrixNotFinite {
        key: &'static str,
        row: usize,
        column: usize,
    },
    /// `wx` has a non-zero diagonal entry `value` at `index`.
    NonZeroDiagonal { index: usize, value: f64 },
    /// The per-sensor vector `key` has `len` entries instead of `expected`.
    VectorLength {
        key: &'static str,
        len: usize,
        expected: usize,
    },
    /// The `calibration` distances are not all finite and positive.
    CalibrationDistances,
    /// `detection.threshold` is not finite and positive.
    DetectionThreshold,
    /// Entry `index` of the thresholds `key` is `value`, not finite and positive.
    DirectionThreshold {
        key: &'static str,
        index: usize,
        value: f64,
    },
    /// The sensor `name` has a max_fault that is not a positive number.
    MaxFault { name: String },
    /// The `eigenvalues` are not all finite and non-negative.
    Eigenvalues,
    /// `sample_time` is not a positive number of seconds.
    SampleTime,
    /// The model's `config` is not valid: `key` and `kind` as [`ConfigErrorKind`] says.
    Config { key: String, kind: ConfigErrorKind },
    /// `config` disagrees with the model's own signals, time column, sample time or rule.
    ConfigDisagrees,
    /// The sample rule and the configuration's `data.use_when` differ (C export).
    RuleDiffers,
    /// `what` is `value`, which C export cannot write.
    NotFiniteForC { what: String, value: f64 },
    /// A residual of `len` values for a model of `n` sensors (campaign).
    ResidualLength { len: usize, n: usize },
}

impl fmt::Display for ModelErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelErrorKind::NotSerialised { message } | ModelErrorKind::Schema { message } => {
                f.write_str(message)
            }
            ModelErrorKind::NotJson { message } => write!(f, "not valid JSON: {message}"),
            ModelErrorKind::OtherFormat { format } => write!(
                f,
                "format is `{format}`, not `{FORMAT}`: not an aerofdi model file"
            ),
            ModelErrorKind::NoFormat => write!(
                f,
                "no `format` key: not an aerofdi model file (expected format `{FORMAT}`)"
            ),
            ModelErrorKind::UnsupportedVersion { version } => write!(
                f,
                "model format version {version} is not supported: this aerofdi reads version \
                 {VERSION}"
            ),
            ModelErrorKind::NoVersion => f.write_str("no numeric `version` key"),
            ModelErrorKind::NotUsableByCore { source } => {
                write!(f, "the model is not usable by the core: {source}")
            }
            ModelErrorKind::TooFewSensors { got } => {
                write!(f, "`sensors` has {got} entries; at least 2 are needed")
            }
            ModelErrorKind::SignalScale { key, name } => write!(
                f,
                "`{key}` entry `{name}`: mean and std must be finite and std > 0"
            ),
            ModelErrorKind::MatrixRows {
                key,
                rows,
                expected,
            } => write!(f, "`{key}` has {rows} rows, expected {expected}"),
            ModelErrorKind::MatrixRowLength {
                key,
                row,
                len,
                expected,
            } => write!(
                f,
                "`{key}` row {row} has {len} entries, expected {expected}"
            ),
            ModelErrorKind::MatrixNotFinite { key, row, column } => {
                write!(f, "`{key}`[{row}][{column}] is not finite")
            }
            ModelErrorKind::NonZeroDiagonal { index, value } => write!(
                f,
                "`wx` must have a zero diagonal; wx[{index}][{index}] = {value}"
            ),
            ModelErrorKind::VectorLength { key, len, expected } => write!(
                f,
                "`{key}` has {len} entries, expected {expected} (one per sensor)"
            ),
            ModelErrorKind::CalibrationDistances => {
                f.write_str("`calibration` distances must be finite and positive")
            }
            ModelErrorKind::DetectionThreshold => {
                f.write_str("`detection.threshold` must be finite and positive")
            }
            ModelErrorKind::DirectionThreshold { key, index, value } => write!(
                f,
                "`{key}`[{index}] must be finite and positive, got {value}"
            ),
            ModelErrorKind::MaxFault { name } => write!(
                f,
                "`sensors` entry `{name}`: max_fault must be a positive number"
            ),
            ModelErrorKind::Eigenvalues => {
                f.write_str("`eigenvalues` must be finite and non-negative")
            }
            ModelErrorKind::SampleTime => {
                f.write_str("`sample_time` must be a positive number of seconds")
            }
            ModelErrorKind::Config { key, kind } => write!(
                f,
                "`config`: {}",
                ConfigMessage {
                    path: None,
                    key,
                    kind
                }
            ),
            ModelErrorKind::ConfigDisagrees => f.write_str(
                "`config` disagrees with `time_column`, `sample_time`, `sample_rule`, `sensors` \
                 or `inputs`",
            ),
            ModelErrorKind::RuleDiffers => {
                f.write_str("the sample rule and the configuration's `data.use_when` differ")
            }
            ModelErrorKind::NotFiniteForC { what, value } => write!(
                f,
                "{what} is {value}: C export needs finite numbers (or +inf thresholds)"
            ),
            ModelErrorKind::ResidualLength { len, n } => {
                write!(f, "campaign: residual of length {len} for n = {n}")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Allowed;
    use crate::error::Error;

    /// The model file messages as the `format!` calls before the kinds wrote them.
    #[test]
    fn model_messages_are_those_of_the_format_strings() {
        use ModelErrorKind as K;
        let cases: Vec<(K, &str)> = vec![
            (
                K::NotSerialised {
                    message: "x".into(),
                },
                "x",
            ),
            (
                K::NotJson {
                    message: "EOF".into(),
                },
                "not valid JSON: EOF",
            ),
            (
                K::OtherFormat {
                    format: "other".into(),
                },
                "format is `other`, not `aerofdi-model`: not an aerofdi model file",
            ),
            (
                K::NoFormat,
                "no `format` key: not an aerofdi model file (expected format `aerofdi-model`)",
            ),
            (
                K::UnsupportedVersion { version: 1 },
                "model format version 1 is not supported: this aerofdi reads version 2",
            ),
            (K::NoVersion, "no numeric `version` key"),
            (
                K::Schema {
                    message: "missing field `wx`".into(),
                },
                "missing field `wx`",
            ),
            (
                K::NotUsableByCore {
                    source: aerofdi_core::Error::NotPositiveDefinite,
                },
                "the model is not usable by the core: ",
            ),
            (
                K::TooFewSensors { got: 1 },
                "`sensors` has 1 entries; at least 2 are needed",
            ),
            (
                K::SignalScale {
                    key: "inputs",
                    name: "u".into(),
                },
                "`inputs` entry `u`: mean and std must be finite and std > 0",
            ),
            (
                K::MatrixRows {
                    key: "wu",
                    rows: 2,
                    expected: 3,
                },
                "`wu` has 2 rows, expected 3",
            ),
            (
                K::MatrixRowLength {
                    key: "wx",
                    row: 1,
                    len: 2,
                    expected: 3,
                },
                "`wx` row 1 has 2 entries, expected 3",
            ),
            (
                K::MatrixNotFinite {
                    key: "transform",
                    row: 0,
                    column: 2,
                },
                "`transform`[0][2] is not finite",
            ),
            (
                K::NonZeroDiagonal {
                    index: 1,
                    value: 0.5,
                },
                "`wx` must have a zero diagonal; wx[1][1] = 0.5",
            ),
            (
                K::VectorLength {
                    key: "detection.direction_thresholds",
                    len: 2,
                    expected: 3,
                },
                "`detection.direction_thresholds` has 2 entries, expected 3 (one per sensor)",
            ),
            (
                K::CalibrationDistances,
                "`calibration` distances must be finite and positive",
            ),
            (
                K::DetectionThreshold,
                "`detection.threshold` must be finite and positive",
            ),
            (
                K::DirectionThreshold {
                    key: "detection.slow_direction_thresholds",
                    index: 2,
                    value: -1.0,
                },
                "`detection.slow_direction_thresholds`[2] must be finite and positive, got -1",
            ),
            (
                K::MaxFault { name: "a".into() },
                "`sensors` entry `a`: max_fault must be a positive number",
            ),
            (
                K::Eigenvalues,
                "`eigenvalues` must be finite and non-negative",
            ),
            (
                K::SampleTime,
                "`sample_time` must be a positive number of seconds",
            ),
            (
                K::Config {
                    key: "sensors.a.scale".into(),
                    kind: ConfigErrorKind::OutOfRange {
                        value: 0.0,
                        allowed: Allowed::FiniteNonZero,
                    },
                },
                "`config`: sensors `a`: scale must be a finite non-zero number, got 0",
            ),
            (
                K::ConfigDisagrees,
                "`config` disagrees with `time_column`, `sample_time`, `sample_rule`, `sensors` \
                 or `inputs`",
            ),
            (
                K::RuleDiffers,
                "the sample rule and the configuration's `data.use_when` differ",
            ),
            (
                K::NotFiniteForC {
                    what: "w[1]".into(),
                    value: f64::NAN,
                },
                "w[1] is NaN: C export needs finite numbers (or +inf thresholds)",
            ),
            (
                K::ResidualLength { len: 2, n: 3 },
                "campaign: residual of length 2 for n = 3",
            ),
        ];
        for (kind, text) in cases {
            let text = match &kind {
                K::NotUsableByCore { source } => format!("{text}{source}"),
                _ => text.to_string(),
            };
            assert_eq!(
                Error::model("m.json", kind).to_string(),
                format!("m.json: {text}")
            );
        }
    }
}
