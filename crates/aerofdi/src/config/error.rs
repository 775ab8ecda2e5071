//! What is wrong with a configuration: [`ConfigErrorKind`], the kind of
//! [`Error::Config`](crate::Error::Config), and the values a key allows.

use std::fmt;
use std::path::Path;

/// What is wrong with a configuration. The `key` of [`Error::Config`](crate::Error::Config) is the dotted key
/// (`data.sample_time`, `bayes.threshold`), the table (`sensors`, `stepwise`, `detection`) for
/// a fault of several keys, `table.name.key` for a key of one signal (`sensors.alpha.scale`),
/// and, for the parser's errors, the unknown or missing key (empty when the parser names none).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ConfigErrorKind {
    /// Not valid TOML (or JSON), or a value of the wrong type; `message` is the parser's, with
    /// the line and column.
    Syntax { message: String },
    /// A key the table does not have (often a misspelling); `message` is the parser's.
    UnknownKey { message: String },
    /// A required key is absent; `message` is the parser's.
    MissingKey { message: String },
    /// The sample rule (`data.use_when`) cannot be read; `message` is the parser's, which
    /// quotes the rule's error (boxed to keep [`Error`](crate::Error) small).
    Rule {
        error: Box<RuleError>,
        message: String,
    },
    /// A number outside the values the key allows.
    OutOfRange { value: f64, allowed: Allowed },
    /// A count too large for the key (`detection.persistence_n`).
    TooLarge { value: usize, max: usize },
    /// A count that must be at least 1 is 0 (`stepwise.max_steps`).
    Zero,
    /// Fewer than 2 sensors (each is modelled from the others).
    TooFewSensors { got: usize },
    /// A signal of the table has an empty name.
    EmptyName,
    /// A signal name repeats another one or the time column.
    DuplicateName { name: String },
    /// A signal's `source` is blank.
    EmptySource,
    /// `stepwise` needs 0 < p_enter < p_remove < 1.
    PValues { p_enter: f64, p_remove: f64 },
    /// `detection` needs 1 <= persistence_m <= persistence_n.
    Persistence { m: usize, n: usize },
    /// A configuration could not be written as TOML; `message` is the writer's.
    Write { message: String },
}

/// The values a numeric key allows, as [`ConfigErrorKind::OutOfRange`] says them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Allowed {
    /// Seconds, > 0.
    PositiveSeconds,
    /// A number > 0.
    PositiveNumber,
    /// > 0 (a rate).
    Positive,
    /// Seconds, >= 0.
    NonNegativeSeconds,
    /// Seconds, >= 0, where 0 switches the feature off.
    SecondsOrOff,
    /// A number >= 0.
    NonNegative,
    /// A number >= 1.
    AtLeastOne,
    /// In the open interval (0, 1).
    UnitInterval,
    /// Finite and not 0.
    FiniteNonZero,
    /// Finite.
    Finite,
    /// Seconds longer than `data.sample_time` (the value given).
    LongerThanSampleTime(f64),
    /// 0 (off) or at least `data.sample_time` (the value given) seconds.
    OffOrSampleTime(f64),
}

impl fmt::Display for Allowed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Allowed::PositiveSeconds => f.write_str("a positive number of seconds"),
            Allowed::PositiveNumber => f.write_str("a positive number"),
            Allowed::Positive => f.write_str("positive"),
            Allowed::NonNegativeSeconds => f.write_str("a non-negative number of seconds"),
            Allowed::SecondsOrOff => f.write_str("a number of seconds >= 0 (0: off)"),
            Allowed::NonNegative => f.write_str("a number >= 0"),
            Allowed::AtLeastOne => f.write_str("a number >= 1"),
            Allowed::UnitInterval => f.write_str("in (0, 1)"),
            Allowed::FiniteNonZero => f.write_str("a finite non-zero number"),
            Allowed::Finite => f.write_str("finite"),
            Allowed::LongerThanSampleTime(dt) => {
                write!(f, "a number of seconds longer than data.sample_time ({dt})")
            }
            Allowed::OffOrSampleTime(dt) => write!(f, "0 (off) or at least the sample time {dt} s"),
        }
    }
}

/// A signal's key `table.name.key` as (table, name, key): the tables and keys have no dot, so
/// a name may.
fn signal_key(key: &str) -> Option<(&str, &str, &str)> {
    let (table, rest) = key.split_once('.')?;
    if !matches!(table, "sensors" | "inputs" | "signals") {
        return None;
    }
    let (name, field) = rest.rsplit_once('.')?;
    Some((table, name, field))
}

/// The text of [`Error::Config`](crate::Error::Config).
pub(crate) struct ConfigMessage<'a> {
    pub(crate) path: Option<&'a Path>,
    pub(crate) key: &'a str,
    pub(crate) kind: &'a ConfigErrorKind,
}

impl fmt::Display for ConfigMessage<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(path) = self.path {
            write!(f, "{}: ", path.display())?;
        }
        let key = self.key;
        // How the messages name a key: `data.sample_time`, or `sensors `a`: scale`.
        let place = || match signal_key(key) {
            Some((table, name, field)) => format!("{table} `{name}`: {field}"),
            None => key.to_string(),
        };
        match self.kind {
            ConfigErrorKind::Syntax { message }
            | ConfigErrorKind::UnknownKey { message }
            | ConfigErrorKind::MissingKey { message }
            | ConfigErrorKind::Rule { message, .. }
            | ConfigErrorKind::Write { message } => f.write_str(message),
            ConfigErrorKind::OutOfRange { value, allowed } => {
                write!(f, "{} must be {allowed}, got {value}", place())
            }
            ConfigErrorKind::TooLarge { value, max } => {
                write!(f, "{key} must be at most {max}, got {value}")
            }
            ConfigErrorKind::Zero => write!(f, "{key} must be at least 1"),
            ConfigErrorKind::TooFewSensors { got } => write!(
                f,
                "at least 2 [[sensors]] are needed (each is modelled from the others), got {got}"
            ),
            ConfigErrorKind::EmptyName => write!(f, "{key}: a name is empty"),
            ConfigErrorKind::DuplicateName { name } => write!(
                f,
                "{key}: column `{name}` is listed twice (or is the time column)"
            ),
            ConfigErrorKind::EmptySource => match signal_key(key) {
                Some((table, name, _)) => write!(f, "{table} `{name}`: source is empty"),
                None => write!(f, "{key}: source is empty"),
            },
            ConfigErrorKind::PValues { p_enter, p_remove } => write!(
                f,
                "{key}: need 0 < p_enter < p_remove < 1, got p_enter = {p_enter}, p_remove = \
                 {p_remove}"
            ),
            ConfigErrorKind::Persistence { m, n } => write!(
                f,
                "{key}: need 1 <= persistence_m <= persistence_n, got {m} of {n}"
            ),
        }
    }
}

/// Why a sample rule's text cannot be read; `rule` is the whole text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RuleError {
    /// A part between `and`s is not three words.
    #[error("sample rule `{rule}`: `{part}` is not of the form `column > number`")]
    NotACondition { rule: String, part: String },
    #[error("sample rule `{rule}`: unknown comparison `{comparison}` (use >, >=, < or <=)")]
    UnknownComparison { rule: String, comparison: String },
    #[error("sample rule `{rule}`: `{value}` is not a number")]
    NotANumber { rule: String, value: String },
    #[error("sample rule `{rule}`: `{value}` is not finite")]
    NotFinite { rule: String, value: f64 },
    #[error("sample rule is empty")]
    Empty,
}

/// A value of a configuration that is not valid: the key and what is wrong, as
/// [`Error::Config`](crate::Error::Config) has them (for errors that hold a configuration's fault, e.g. a model's).
#[derive(Debug)]
pub(crate) struct ConfigFault {
    pub key: String,
    pub kind: ConfigErrorKind,
}

impl ConfigFault {
    pub(crate) fn new(key: impl Into<String>, kind: ConfigErrorKind) -> Self {
        ConfigFault {
            key: key.into(),
            kind,
        }
    }
}
