//! What is wrong with a model file, an output path or a figure: the kinds of
//! [`Error::Model`](super::Error), [`Error::Output`](super::Error) and
//! [`Error::Figure`](super::Error).

use std::fmt;
use std::path::PathBuf;

use super::{ConfigErrorKind, ConfigMessage};
use crate::model::{FORMAT, VERSION};
use crate::output::MARKER;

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
    /// The matrices given to the campaign are not of a model of `n` sensors.
    CampaignSizes { n: usize },
    /// A residual of `len` values for a model of `n` sensors (campaign).
    ResidualLength { len: usize, n: usize },
    /// S_r has no Cholesky factor (campaign).
    CovarianceNotPositiveDefinite,
    /// The fault direction of `sensor` has zero (or non-finite) norm (campaign).
    ZeroFaultDirection { sensor: usize },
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
            ModelErrorKind::CampaignSizes { n } => {
                write!(f, "campaign: inconsistent model sizes for n = {n}")
            }
            ModelErrorKind::ResidualLength { len, n } => {
                write!(f, "campaign: residual of length {len} for n = {n}")
            }
            ModelErrorKind::CovarianceNotPositiveDefinite => {
                f.write_str("S_r is not positive definite")
            }
            ModelErrorKind::ZeroFaultDirection { sensor } => {
                write!(f, "the fault direction of sensor {sensor} has zero norm")
            }
        }
    }
}

/// Why an output path cannot be written as asked.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum OutputErrorKind {
    /// The output is the input `input`.
    IsInput { input: PathBuf },
    /// Writing the output folder would replace the folder holding the input `input`.
    HoldsInput { input: PathBuf },
    /// The path names no file or folder (`/`, `..`).
    NotAName,
    /// The folder `folder` of the output file does not exist.
    NoParentFolder { folder: PathBuf },
    /// The output file is a folder.
    IsAFolder,
    /// The output folder does not exist.
    NoFolder,
    /// A staged file is not in the staging folder.
    NotStaged,
    /// The output folder exists and is not a folder.
    NotAFolder,
    /// The output folder exists, is not empty and has no [`MARKER`].
    NotOurs,
    /// The folder for the C files is a file.
    CFolderIsAFile,
    /// PNG figures were asked of a build without the `png` feature.
    NoPngSupport,
}

impl fmt::Display for OutputErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let refused = |f: &mut fmt::Formatter<'_>, how: &str, input: &PathBuf| {
            write!(
                f,
                "{how} the input {}: refusing to overwrite it; choose another output",
                input.display()
            )
        };
        match self {
            OutputErrorKind::IsInput { input } => refused(f, "is", input),
            OutputErrorKind::HoldsInput { input } => {
                refused(f, "would replace the folder holding", input)
            }
            OutputErrorKind::NotAName => f.write_str("is not a file or folder name"),
            OutputErrorKind::NoParentFolder { folder } => {
                write!(f, "the folder {} does not exist", folder.display())
            }
            OutputErrorKind::IsAFolder => f.write_str("is a folder, not a file"),
            OutputErrorKind::NoFolder => f.write_str("the folder does not exist"),
            OutputErrorKind::NotStaged => f.write_str("is not in the staging folder"),
            OutputErrorKind::NotAFolder => f.write_str("exists and is not a folder"),
            OutputErrorKind::NotOurs => write!(
                f,
                "exists and was not written by aerofdi (it has no {MARKER} file): the output \
                 folder is replaced whole, so remove it or choose a new one"
            ),
            OutputErrorKind::CFolderIsAFile => {
                f.write_str("is a file: `--c` names the folder for the C files")
            }
            OutputErrorKind::NoPngSupport => {
                f.write_str("this build of aerofdi has no PNG support (cargo feature `png`)")
            }
        }
    }
}

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum FigureErrorKind {
    /// The plotting library failed; `message` is its account (plotters' errors are generic
    /// over the drawing backend, so their text is kept).
    Drawing { message: String },
    /// The SVG cannot be read for PNG; `message` is the SVG reader's.
    SvgUnreadable { message: String },
    /// No image of `width` × `height` pixels can be made.
    NoPixmap { width: u32, height: u32 },
    /// The PNG encoder failed; `message` is its account.
    PngEncoding { message: String },
}

impl fmt::Display for FigureErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FigureErrorKind::Drawing { message } => f.write_str(message),
            FigureErrorKind::SvgUnreadable { message } => {
                write!(f, "the SVG cannot be read for PNG: {message}")
            }
            FigureErrorKind::NoPixmap { width, height } => {
                write!(f, "no {width} × {height} pixel image can be made")
            }
            FigureErrorKind::PngEncoding { message } => write!(f, "PNG encoding failed: {message}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Allowed, Error};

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
                K::CampaignSizes { n: 1 },
                "campaign: inconsistent model sizes for n = 1",
            ),
            (
                K::ResidualLength { len: 2, n: 3 },
                "campaign: residual of length 2 for n = 3",
            ),
            (
                K::CovarianceNotPositiveDefinite,
                "S_r is not positive definite",
            ),
            (
                K::ZeroFaultDirection { sensor: 1 },
                "the fault direction of sensor 1 has zero norm",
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

    /// The output and figure messages as the `format!` calls before the kinds wrote them.
    #[test]
    fn output_and_figure_messages_are_those_of_the_format_strings() {
        use OutputErrorKind as K;
        let cases: Vec<(K, &str)> = vec![
            (
                K::IsInput {
                    input: "in.csv".into(),
                },
                "is the input in.csv: refusing to overwrite it; choose another output",
            ),
            (
                K::HoldsInput {
                    input: "d/in.csv".into(),
                },
                "would replace the folder holding the input d/in.csv: refusing to overwrite it; \
                 choose another output",
            ),
            (K::NotAName, "is not a file or folder name"),
            (
                K::NoParentFolder {
                    folder: "new".into(),
                },
                "the folder new does not exist",
            ),
            (K::IsAFolder, "is a folder, not a file"),
            (K::NoFolder, "the folder does not exist"),
            (K::NotStaged, "is not in the staging folder"),
            (K::NotAFolder, "exists and is not a folder"),
            (
                K::NotOurs,
                "exists and was not written by aerofdi (it has no .aerofdi-output file): the \
                 output folder is replaced whole, so remove it or choose a new one",
            ),
            (
                K::CFolderIsAFile,
                "is a file: `--c` names the folder for the C files",
            ),
            (
                K::NoPngSupport,
                "this build of aerofdi has no PNG support (cargo feature `png`)",
            ),
        ];
        for (kind, text) in cases {
            assert_eq!(
                Error::output("out", kind).to_string(),
                format!("out: {text}")
            );
        }
        let figure = |kind| Error::Figure {
            path: "fig.svg".into(),
            kind,
        };
        let cases = [
            (
                FigureErrorKind::Drawing {
                    message: "backend".into(),
                },
                "backend",
            ),
            (
                FigureErrorKind::SvgUnreadable {
                    message: "x".into(),
                },
                "the SVG cannot be read for PNG: x",
            ),
            (
                FigureErrorKind::NoPixmap {
                    width: 0,
                    height: 4,
                },
                "no 0 × 4 pixel image can be made",
            ),
            (
                FigureErrorKind::PngEncoding {
                    message: "x".into(),
                },
                "PNG encoding failed: x",
            ),
        ];
        for (kind, text) in cases {
            assert_eq!(figure(kind).to_string(), format!("figure fig.svg: {text}"));
        }
    }
}
