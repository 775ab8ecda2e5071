//! The aircraft configuration file (TOML): which signals are sensors and inputs and where each comes
//! from (source, unit conversion, resampling), which samples are used (sample rule, flight phases),
//! and the settings of identification, the Bayesian bank and the detector.
//!
//! Every key and its default is documented in docs/configuration.md.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

mod error;
mod rule;
mod signal;
mod validate;

pub(crate) use error::ConfigMessage;
pub use error::{Allowed, ConfigErrorKind};

pub use error::RuleError;
pub use rule::{Comparison, Condition, SampleRule};
pub use signal::{DEFAULT_MAX_GAP_S, InputConfig, Resample, SensorConfig, SignalConfig, Source};

/// One aircraft's configuration, as read from a TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Free-form name of the aircraft or data set, copied into the model file.
    #[serde(default)]
    pub name: String,
    pub data: DataConfig,
    /// The possibly faulty sensors x (paper §2), in model order.
    pub sensors: Vec<SensorConfig>,
    /// The inputs u, assumed healthy (paper §2).
    #[serde(default)]
    pub inputs: Vec<InputConfig>,
    /// Signals read for the sample rule (or `convert`) only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub signals: Vec<SignalConfig>,
    #[serde(default)]
    pub stepwise: StepwiseConfig,
    #[serde(default)]
    pub bayes: BayesConfig,
    #[serde(default)]
    pub detection: DetectionConfig,
}

/// `[data]`: the time column, the sample time and the sample rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataConfig {
    /// Name of the time column, in seconds.
    pub time_column: String,
    /// Sample time in seconds (the time column must step by it, within 1 %).
    pub sample_time: f64,
    /// Which rows are used for fitting and evaluation, e.g. `"Dadc1_tas > 100"` (§6); all rows when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub use_when: Option<SampleRule>,
    /// A run of rule-true samples lasting less than this (seconds) is not used; 0 keeps every run.
    #[serde(default, skip_serializing_if = "signal::is_zero")]
    pub min_duration_s: f64,
    /// A run of rule-false samples lasting less than this (seconds) between two rule-true samples
    /// is taken as part of the phase; 0 bridges nothing. Applied before `min_duration_s`.
    #[serde(default, skip_serializing_if = "signal::is_zero")]
    pub bridge_gaps_s: f64,
    /// A gap between two consecutive used samples longer than this (seconds) splits the flight
    /// into segments ([`crate::data::Flight::used_segments`]); must exceed `sample_time`.
    #[serde(
        default = "default_segment_gap",
        skip_serializing_if = "is_default_segment_gap"
    )]
    pub segment_gap_s: f64,
}

/// Default of `data.segment_gap_s`, seconds.
pub const DEFAULT_SEGMENT_GAP_S: f64 = 1.0;

fn default_segment_gap() -> f64 {
    DEFAULT_SEGMENT_GAP_S
}
fn is_default_segment_gap(x: &f64) -> bool {
    *x == DEFAULT_SEGMENT_GAP_S
}

/// `[stepwise]`: regressor selection (§7), with MATLAB `stepwisefit` defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepwiseConfig {
    /// A candidate enters when the p-value of its partial F-test is below this.
    pub p_enter: f64,
    /// A regressor leaves when the p-value of its partial F-test is above this.
    pub p_remove: f64,
    /// Upper bound on add/remove steps per sensor (a guard against cycling).
    pub max_steps: usize,
}

impl Default for StepwiseConfig {
    fn default() -> Self {
        StepwiseConfig {
            p_enter: 0.05,
            p_remove: 0.10,
            max_steps: 200,
        }
    }
}

/// `[bayes]`: the bank of discrete Bayesian filters (§5). The reconstruction methods always use
/// α = ln 2 (§5.2.2), and beliefs are kept in [ε, 1 − ε] with the core's `BELIEF_FLOOR`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BayesConfig {
    /// A fault is declared on the sensor whose belief first reaches this (§5.1).
    pub threshold: f64,
    /// α of eq 41 for the distance methods (errors scaled by their mean fault-free value).
    pub alpha_distance: f64,
}

impl Default for BayesConfig {
    fn default() -> Self {
        BayesConfig {
            threshold: 0.7,
            alpha_distance: std::f64::consts::LN_2,
        }
    }
}

/// The detector's statistic (`[detection] statistic`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DetectionStatistic {
    /// Averaged whitened projections of the residual on each sensor's fault direction, each
    /// against its own threshold: sensitive to a fault on one sensor.
    #[default]
    Directional,
    /// `‖ρ‖²` (χ² with n degrees of freedom): the paper's detection statistic.
    Norm,
}

/// `[detection]`: what starts the Bayesian bank, how the residual bias is tracked, how its
/// thresholds are calibrated and when a declaration ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectionConfig {
    pub statistic: DetectionStatistic,
    /// Time constant of the fast exponential average of each directional statistic, seconds
    /// (> 0; the sample time or less: no averaging).
    pub average_s: f64,
    /// Time constant of the slow average, with its own thresholds, for faults too small for the
    /// fast one, seconds (0: none).
    pub slow_average_s: f64,
    /// Time constant of the residual bias tracker, seconds (0: no tracking).
    pub bias_time_constant_s: f64,
    /// Target of the threshold calibration: alarm episodes per flight hour on the fault-free
    /// calibration flights (training and validation), shared equally by the directions and
    /// averages, before the margin.
    pub false_alarms_per_hour: f64,
    /// The calibrated thresholds are multiplied by this (≥ 1): rougher weather than the
    /// calibration flights had should not fire the detector.
    pub threshold_margin: f64,
    /// "Fault present" when at least `persistence_m` of the last `persistence_n` samples exceed it.
    pub persistence_m: usize,
    pub persistence_n: usize,
    /// A bank started by the detector that has declared nothing stops after this long without
    /// an alarm (0: it runs on until the end of the stream).
    pub release_s: f64,
    /// A declaration is cleared after its sensor's averaged statistic has stayed under its
    /// threshold this long (0: declarations stand).
    pub clear_s: f64,
}

impl Default for DetectionConfig {
    fn default() -> Self {
        DetectionConfig {
            statistic: DetectionStatistic::Directional,
            average_s: 1.0,
            slow_average_s: 5.0,
            bias_time_constant_s: 60.0,
            false_alarms_per_hour: 0.5,
            threshold_margin: 1.25,
            persistence_m: 3,
            persistence_n: 5,
            release_s: 2.0,
            clear_s: 10.0,
        }
    }
}

impl Config {
    /// Reads and validates a configuration file.
    pub fn read(path: &Path) -> Result<Config> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Config::parse(&text, path)
    }

    /// Parses and validates configuration text; `path` is used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<Config> {
        let config: Config = toml::from_str(text).map_err(|e| {
            let (key, kind) = parser_error(e.message(), e.to_string().trim_end(), text);
            Error::config(key, kind).in_config_file(path)
        })?;
        config.validate().map_err(|e| e.in_config_file(path))?;
        Ok(config)
    }

    /// Parses and validates a configuration given as JSON text with the keys of the TOML file
    /// (e.g. from a Python dict); `name` stands for the file in error messages.
    pub fn from_json(text: &str, name: &Path) -> Result<Config> {
        let config: Config = serde_json::from_str(text).map_err(|e| {
            let message = e.to_string();
            let (key, kind) = parser_error(&message, &message, text);
            Error::config(key, kind).in_config_file(name)
        })?;
        config.validate().map_err(|e| e.in_config_file(name))?;
        Ok(config)
    }

    /// Every configured signal as (table, name, source): sensors, inputs, then `[[signals]]`.
    pub fn named_sources(&self) -> Vec<(&'static str, &str, Source)> {
        let sensors = self
            .sensors
            .iter()
            .map(|s| ("sensors", s.name.as_str(), s.source()));
        let inputs = self
            .inputs
            .iter()
            .map(|s| ("inputs", s.name.as_str(), s.source()));
        let signals = self
            .signals
            .iter()
            .map(|s| ("signals", s.name.as_str(), s.source()));
        sensors.chain(inputs).chain(signals).collect()
    }

    /// Names of the sensors, in model order.
    pub fn sensor_names(&self) -> Vec<String> {
        self.sensors.iter().map(|s| s.name.clone()).collect()
    }

    /// Names of the inputs, in model order.
    pub fn input_names(&self) -> Vec<String> {
        self.inputs.iter().map(|s| s.name.clone()).collect()
    }
}

/// Writes `config` as TOML (used by tools that generate configurations).
pub fn to_toml(config: &Config) -> Result<String> {
    toml::to_string(config).map_err(|e| Error::Config {
        path: Some(PathBuf::from("<generated>")),
        key: String::new(),
        kind: ConfigErrorKind::Write {
            message: e.to_string(),
        },
    })
}

/// The key a parser's error (TOML or JSON) names and its kind, from its `message` (serde's
/// words, which may be followed by the place), with `full` its whole text. `text` is the
/// configuration, whose sample rule is parsed again to recover the rule's error.
fn parser_error(message: &str, full: &str, text: &str) -> (String, ConfigErrorKind) {
    let named = |prefix: &str| {
        let rest = message.strip_prefix(prefix)?;
        Some(rest.split_once('`')?.0.to_string())
    };
    let full = full.to_string();
    if let Some(key) = named("unknown field `") {
        return (key, ConfigErrorKind::UnknownKey { message: full });
    }
    if let Some(key) = named("missing field `") {
        return (key, ConfigErrorKind::MissingKey { message: full });
    }
    if let Some(error) = rule_error(message, text) {
        return (
            "data.use_when".into(),
            ConfigErrorKind::Rule {
                error: Box::new(error),
                message: full,
            },
        );
    }
    (String::new(), ConfigErrorKind::Syntax { message: full })
}

/// The sample rule's error when the parser's `message` is it: the rule of `text` (TOML or JSON)
/// is found by parsing `text` as a generic value.
fn rule_error(message: &str, text: &str) -> Option<RuleError> {
    if !message.starts_with("sample rule") {
        return None;
    }
    let rule = match toml::from_str::<toml::Table>(text) {
        Ok(table) => table.get("data")?.get("use_when")?.as_str()?.to_string(),
        Err(_) => {
            let value: serde_json::Value = serde_json::from_str(text).ok()?;
            value.get("data")?.get("use_when")?.as_str()?.to_string()
        }
    };
    SampleRule::parse(&rule)
        .err()
        .filter(|e| message.starts_with(&e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Allowed;

    const MINIMAL: &str = r#"
[data]
time_column = "t"
sample_time = 0.1
use_when = "a > 1 and b <= -2.5"

[[sensors]]
name = "a"
unit = "deg"
max_fault = 2

[[sensors]]
name = "b"

[[inputs]]
name = "c"
"#;

    fn parse(text: &str) -> Result<Config> {
        Config::parse(text, Path::new("test.toml"))
    }

    #[test]
    fn defaults_are_the_documented_ones() {
        let c = parse(MINIMAL).unwrap();
        assert_eq!(c.stepwise.p_enter, 0.05);
        assert_eq!(c.stepwise.p_remove, 0.10);
        assert_eq!(c.bayes.threshold, 0.7);
        assert_eq!(c.sensors[0].max_fault, Some(2.0));
        assert_eq!(c.sensors[1].max_fault, None);
        let rule = c.data.use_when.as_ref().unwrap();
        assert_eq!(rule.to_string(), "a > 1 and b <= -2.5");
        assert!(rule.conditions[0].holds(1.5) && !rule.conditions[0].holds(1.0));
        assert!(!rule.conditions[0].holds(f64::NAN));
    }

    const SOURCES: &str = r#"
[data]
time_column = "t"
sample_time = 0.1
use_when = "tas > 20 and zlaser > 30"
min_duration_s = 10
bridge_gaps_s = 2

[[sensors]]
name = "tas"
source = "airspeed.true_airspeed_m_s"
scale = 1.943844
offset = -0.5
resample = "hold"
max_gap_s = 0.25

[[sensors]]
name = "b"

[[signals]]
name = "zlaser"
source = "distance_sensor:1.current_distance"
"#;

    #[test]
    fn source_keys_and_their_defaults() {
        let c = parse(MINIMAL).unwrap();
        let s = c.sensors[0].source();
        assert_eq!(s, Source::default());
        assert_eq!(
            (s.scale, s.offset, s.max_gap_s),
            (1.0, 0.0, DEFAULT_MAX_GAP_S)
        );
        assert_eq!(s.resample, Resample::Linear);
        assert_eq!((c.data.min_duration_s, c.data.bridge_gaps_s), (0.0, 0.0));
        let c = parse(SOURCES).unwrap();
        let s = c.sensors[0].source();
        assert_eq!(s.source.as_deref(), Some("airspeed.true_airspeed_m_s"));
        assert_eq!(s.resample, Resample::Hold);
        assert_eq!(s.convert(10.0), 10.0 * 1.943844 - 0.5);
        assert_eq!((c.data.min_duration_s, c.data.bridge_gaps_s), (10.0, 2.0));
        assert_eq!(c.signals[0].name, "zlaser");
        let names: Vec<&str> = c.named_sources().iter().map(|n| n.1).collect();
        assert_eq!(names, ["tas", "b", "zlaser"]);
        assert_eq!(c, parse(&to_toml(&c).unwrap()).unwrap());
        // Defaults are not written out: old configurations serialise as before.
        let text = to_toml(&parse(MINIMAL).unwrap()).unwrap();
        assert!(
            !text.contains("scale") && !text.contains("min_duration_s"),
            "{text}"
        );
    }

    /// The key and kind of the configuration error of `text`.
    fn key_and_kind(text: &str) -> (String, ConfigErrorKind) {
        match parse(text) {
            Err(Error::Config {
                path: Some(path),
                key,
                kind,
            }) => {
                assert_eq!(path, Path::new("test.toml"));
                (key, kind)
            }
            other => panic!("not a configuration error: {other:?}"),
        }
    }

    fn out_of_range(allowed: Allowed) -> impl Fn(&ConfigErrorKind) -> bool {
        move |kind| matches!(kind, ConfigErrorKind::OutOfRange { allowed: a, .. } if *a == allowed)
    }

    #[test]
    fn bad_source_keys_are_named() {
        let (key, kind) = key_and_kind(&SOURCES.replace("scale = 1.943844", "scale = 0"));
        assert_eq!(key, "sensors.tas.scale");
        assert!(out_of_range(Allowed::FiniteNonZero)(&kind), "{kind:?}");
        // The message names the signal as the table and its name.
        let msg = error_of(&SOURCES.replace("scale = 1.943844", "scale = 0"));
        assert!(
            msg.contains("sensors `tas`: scale must be a finite non-zero number, got 0"),
            "{msg}"
        );
        let (key, kind) = key_and_kind(&SOURCES.replace("max_gap_s = 0.25", "max_gap_s = -1"));
        assert_eq!(key, "sensors.tas.max_gap_s");
        assert!(out_of_range(Allowed::PositiveSeconds)(&kind), "{kind:?}");
        let (_, kind) = key_and_kind(&SOURCES.replace("\"hold\"", "\"cubic\""));
        assert!(
            matches!(&kind, ConfigErrorKind::Syntax { message }
                if message.contains("cubic") && message.contains("linear")),
            "{kind:?}"
        );
        let (key, kind) =
            key_and_kind(&SOURCES.replace("min_duration_s = 10", "min_duration_s = -1"));
        assert_eq!(key, "data.min_duration_s");
        assert!(out_of_range(Allowed::NonNegativeSeconds)(&kind), "{kind:?}");
        let (key, kind) =
            key_and_kind(&SOURCES.replace("bridge_gaps_s = 2", "bridge_gaps_s = inf"));
        assert_eq!(key, "data.bridge_gaps_s");
        assert!(
            matches!(kind, ConfigErrorKind::OutOfRange { value, .. } if value == f64::INFINITY)
        );
        let (key, kind) = key_and_kind(&SOURCES.replace("name = \"zlaser\"", "name = \"b\""));
        assert_eq!(key, "signals");
        assert_eq!(kind, ConfigErrorKind::DuplicateName { name: "b".into() });
        let (key, kind) =
            key_and_kind(&SOURCES.replace("source = \"distance", "sourc = \"distance"));
        assert_eq!(key, "sourc");
        assert!(
            matches!(kind, ConfigErrorKind::UnknownKey { .. }),
            "{kind:?}"
        );
        let (key, kind) = key_and_kind(&SOURCES.replace("airspeed.true_airspeed_m_s", " "));
        assert_eq!(key, "sensors.tas.source");
        assert_eq!(kind, ConfigErrorKind::EmptySource);
    }

    #[test]
    fn a_name_with_dots_is_one_signal() {
        let text = SOURCES.replace("name = \"tas\"", "name = \"a.b\"");
        let (key, _) = key_and_kind(&text.replace("scale = 1.943844", "scale = 0"));
        assert_eq!(key, "sensors.a.b.scale");
        let msg = error_of(&text.replace("scale = 1.943844", "scale = 0"));
        assert!(msg.contains("sensors `a.b`: scale must be"), "{msg}");
    }

    #[test]
    fn round_trips_through_toml() {
        let c = parse(MINIMAL).unwrap();
        let again = parse(&to_toml(&c).unwrap()).unwrap();
        assert_eq!(c, again);
    }

    fn error_of(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn unknown_key_is_named() {
        let (key, kind) = key_and_kind(&MINIMAL.replace("unit = \"deg\"", "units = \"deg\""));
        assert_eq!(key, "units");
        assert!(
            matches!(kind, ConfigErrorKind::UnknownKey { .. }),
            "{kind:?}"
        );
        // The parser's message says where: the file and the line.
        let msg = error_of(&MINIMAL.replace("unit = \"deg\"", "units = \"deg\""));
        assert!(
            msg.starts_with("test.toml: ") && msg.contains("line 9"),
            "{msg}"
        );
    }

    #[test]
    fn missing_key_is_named() {
        let (key, kind) = key_and_kind(&MINIMAL.replace("time_column = \"t\"", ""));
        assert_eq!(key, "time_column");
        assert!(
            matches!(kind, ConfigErrorKind::MissingKey { .. }),
            "{kind:?}"
        );
    }

    #[test]
    fn bad_values_are_named() {
        let (key, kind) = key_and_kind(&MINIMAL.replace("max_fault = 2", "max_fault = -2"));
        assert_eq!(key, "sensors.a.max_fault");
        assert!(out_of_range(Allowed::PositiveNumber)(&kind), "{kind:?}");
        let (key, kind) = key_and_kind(&format!("{MINIMAL}\n[stepwise]\np_enter = 0.2\n"));
        assert_eq!(key, "stepwise");
        assert_eq!(
            kind,
            ConfigErrorKind::PValues {
                p_enter: 0.2,
                p_remove: 0.1
            }
        );
        let (key, kind) = key_and_kind(&MINIMAL.replace("name = \"c\"", "name = \"a\""));
        assert_eq!(key, "inputs");
        assert_eq!(kind, ConfigErrorKind::DuplicateName { name: "a".into() });
        let rule_error = |text: &str| match key_and_kind(text) {
            (key, ConfigErrorKind::Rule { error, .. }) if key == "data.use_when" => *error,
            other => panic!("not a sample-rule error: {other:?}"),
        };
        let rule = "a >> 1 and b <= -2.5".to_string();
        assert_eq!(
            rule_error(&MINIMAL.replace("a > 1 and", "a >> 1 and")),
            RuleError::UnknownComparison {
                rule,
                comparison: ">>".into()
            }
        );
        assert!(matches!(
            rule_error(&MINIMAL.replace("a > 1 and", "a > one and")),
            RuleError::NotANumber { value, .. } if value == "one"
        ));
        assert!(matches!(
            rule_error(&MINIMAL.replace("a > 1 and", "and")),
            RuleError::NotACondition { part, .. } if part.is_empty()
        ));
        let msg = error_of(&MINIMAL.replace("a > 1 and", "a > one and"));
        assert!(msg.contains("`one` is not a number"), "{msg}");
        let (key, kind) = key_and_kind(&MINIMAL.replace("sample_time = 0.1", "sample_time = 0"));
        assert_eq!(key, "data.sample_time");
        assert!(out_of_range(Allowed::PositiveSeconds)(&kind), "{kind:?}");
    }

    #[test]
    fn checks_in_memory_name_no_file() {
        let mut c = parse(MINIMAL).unwrap();
        c.detection.persistence_m = 0;
        let e = c.validate().unwrap_err();
        assert!(
            matches!(&e, Error::Config { path: None, key, kind: ConfigErrorKind::Persistence { m: 0, n: 5 } } if key == "detection"),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "detection: need 1 <= persistence_m <= persistence_n, got 0 of 5"
        );
    }

    #[test]
    fn json_is_checked_as_toml_is() {
        let json = r#"{"data": {"time_column": "t", "sample_time": 0.1, "use_when": "a >> 1"},
            "sensors": [{"name": "a"}, {"name": "b"}]}"#;
        let e = Config::from_json(json, Path::new("<dict>")).unwrap_err();
        assert!(
            matches!(&e, Error::Config { key, kind: ConfigErrorKind::Rule { .. }, .. } if key == "data.use_when"),
            "{e:?}"
        );
        assert!(
            e.to_string().starts_with("<dict>: sample rule `a >> 1`"),
            "{e}"
        );
    }
}
