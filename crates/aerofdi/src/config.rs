//! The aircraft configuration file (TOML): which columns are sensors and inputs, which samples are
//! used, and the settings of identification, the Bayesian bank and the detector.
//!
//! Every key and its default is documented in the README ("Configuration file").

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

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
}

/// `[[sensors]]`: one sensor of x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// Column name in the flight logs.
    pub name: String,
    /// Unit, for tables and figures.
    #[serde(default)]
    pub unit: String,
    /// The paper's A_M (§8): largest fault amplitude of campaigns, in the sensor's unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_fault: Option<f64>,
}

/// `[[inputs]]`: one input of u.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputConfig {
    /// Column name in the flight logs.
    pub name: String,
    /// Unit, for tables and figures.
    #[serde(default)]
    pub unit: String,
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

/// `[detection]`: the persistence test on ‖ρ‖² that starts the Bayesian bank.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectionConfig {
    /// Target share of fault-free training samples with ‖ρ‖² above the threshold.
    pub false_alarm_rate: f64,
    /// "Fault present" when at least `persistence_m` of the last `persistence_n` samples exceed it.
    pub persistence_m: usize,
    pub persistence_n: usize,
    /// A bank started by the detector that has declared nothing stops after this long without
    /// an alarm (0: it runs on until the end of the stream).
    pub release_s: f64,
}

impl Default for DetectionConfig {
    fn default() -> Self {
        DetectionConfig {
            false_alarm_rate: 1e-3,
            persistence_m: 3,
            persistence_n: 5,
            release_s: 2.0,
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
        let config: Config = toml::from_str(text).map_err(|e| Error::Config {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        config.validate().map_err(|message| Error::Config {
            path: path.to_path_buf(),
            message,
        })?;
        Ok(config)
    }

    /// Checks the values that TOML types alone cannot.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let d = &self.data;
        if !(d.sample_time.is_finite() && d.sample_time > 0.0) {
            return Err(format!(
                "data.sample_time must be a positive number of seconds, got {}",
                d.sample_time
            ));
        }
        if self.sensors.len() < 2 {
            return Err(format!(
                "at least 2 [[sensors]] are needed (each is modelled from the others), got {}",
                self.sensors.len()
            ));
        }
        let mut seen: Vec<&str> = vec![d.time_column.as_str()];
        let names = self
            .sensors
            .iter()
            .map(|s| ("sensors", s.name.as_str()))
            .chain(self.inputs.iter().map(|s| ("inputs", s.name.as_str())));
        for (table, name) in names {
            if name.is_empty() {
                return Err(format!("{table}: a name is empty"));
            }
            if seen.contains(&name) {
                return Err(format!(
                    "{table}: column `{name}` is listed twice (or is the time column)"
                ));
            }
            seen.push(name);
        }
        for s in &self.sensors {
            if let Some(a) = s.max_fault
                && !(a.is_finite() && a > 0.0)
            {
                return Err(format!(
                    "sensors `{}`: max_fault must be a positive number, got {a}",
                    s.name
                ));
            }
        }
        let st = &self.stepwise;
        let p_ok = |p: f64| p > 0.0 && p < 1.0;
        if !(p_ok(st.p_enter) && p_ok(st.p_remove) && st.p_enter < st.p_remove) {
            return Err(format!(
                "stepwise: need 0 < p_enter < p_remove < 1, got p_enter = {}, p_remove = {}",
                st.p_enter, st.p_remove
            ));
        }
        if st.max_steps == 0 {
            return Err("stepwise.max_steps must be at least 1".into());
        }
        let b = &self.bayes;
        if !(b.threshold > 0.0 && b.threshold < 1.0) {
            return Err(format!(
                "bayes.threshold must be in (0, 1), got {}",
                b.threshold
            ));
        }
        if !(b.alpha_distance.is_finite() && b.alpha_distance > 0.0) {
            return Err(format!(
                "bayes.alpha_distance must be positive, got {}",
                b.alpha_distance
            ));
        }
        let det = &self.detection;
        if !(det.false_alarm_rate > 0.0 && det.false_alarm_rate < 1.0) {
            return Err(format!(
                "detection.false_alarm_rate must be in (0, 1), got {}",
                det.false_alarm_rate
            ));
        }
        if !(det.release_s.is_finite() && det.release_s >= 0.0) {
            return Err(format!(
                "detection.release_s must be a number of seconds >= 0, got {}",
                det.release_s
            ));
        }
        if det.persistence_n > aerofdi_core::MAX_WINDOW {
            return Err(format!(
                "detection.persistence_n must be at most {}, got {}",
                aerofdi_core::MAX_WINDOW,
                det.persistence_n
            ));
        }
        if det.persistence_m == 0 || det.persistence_m > det.persistence_n {
            return Err(format!(
                "detection: need 1 <= persistence_m <= persistence_n, got {} of {}",
                det.persistence_m, det.persistence_n
            ));
        }
        Ok(())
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
        path: PathBuf::from("<generated>"),
        message: e.to_string(),
    })
}

/// Comparison operator of a [`Condition`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Comparison {
    Greater,
    GreaterEqual,
    Less,
    LessEqual,
}

impl Comparison {
    fn symbol(self) -> &'static str {
        match self {
            Comparison::Greater => ">",
            Comparison::GreaterEqual => ">=",
            Comparison::Less => "<",
            Comparison::LessEqual => "<=",
        }
    }
}

/// `column op value`, e.g. `Dadc1_tas > 100`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    pub column: String,
    pub comparison: Comparison,
    pub value: f64,
}

impl Condition {
    /// True when `x` satisfies the condition; a non-finite comparison (NaN) is false.
    pub fn holds(&self, x: f64) -> bool {
        match self.comparison {
            Comparison::Greater => x > self.value,
            Comparison::GreaterEqual => x >= self.value,
            Comparison::Less => x < self.value,
            Comparison::LessEqual => x <= self.value,
        }
    }
}

/// The sample rule: conditions joined by `and`; a row is used when all of them hold.
///
/// Written and read as text, e.g. `"Dadc1_tas > 100 and Dadc1_alt >= 1000"`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRule {
    pub conditions: Vec<Condition>,
}

impl SampleRule {
    /// Parses `column op number [and column op number ...]`.
    pub fn parse(text: &str) -> std::result::Result<SampleRule, String> {
        let mut conditions = Vec::new();
        for part in split_and(text) {
            let tokens: Vec<&str> = part.split_whitespace().collect();
            let [column, op, value] = tokens[..] else {
                return Err(format!(
                    "sample rule `{text}`: `{part}` is not of the form `column > number`"
                ));
            };
            let comparison = match op {
                ">" => Comparison::Greater,
                ">=" => Comparison::GreaterEqual,
                "<" => Comparison::Less,
                "<=" => Comparison::LessEqual,
                _ => {
                    return Err(format!(
                        "sample rule `{text}`: unknown comparison `{op}` (use >, >=, < or <=)"
                    ));
                }
            };
            let value: f64 = value
                .parse()
                .map_err(|_| format!("sample rule `{text}`: `{value}` is not a number"))?;
            if !value.is_finite() {
                return Err(format!("sample rule `{text}`: `{value}` is not finite"));
            }
            conditions.push(Condition {
                column: column.to_string(),
                comparison,
                value,
            });
        }
        if conditions.is_empty() {
            return Err("sample rule is empty".into());
        }
        Ok(SampleRule { conditions })
    }

    /// The columns the rule reads.
    pub fn columns(&self) -> impl Iterator<Item = &str> {
        self.conditions.iter().map(|c| c.column.as_str())
    }
}

/// Splits on the word `and` (whitespace-separated), keeping empty parts so that they error.
fn split_and(text: &str) -> Vec<String> {
    let mut parts = vec![String::new()];
    for token in text.split_whitespace() {
        if token == "and" {
            parts.push(String::new());
        } else if let Some(last) = parts.last_mut() {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(token);
        }
    }
    if parts.len() == 1 && parts[0].is_empty() {
        parts.clear();
    }
    parts
}

impl fmt::Display for SampleRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, c) in self.conditions.iter().enumerate() {
            if k > 0 {
                f.write_str(" and ")?;
            }
            write!(f, "{} {} {}", c.column, c.comparison.symbol(), c.value)?;
        }
        Ok(())
    }
}

impl Serialize for SampleRule {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for SampleRule {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        SampleRule::parse(&text).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let msg = error_of(&MINIMAL.replace("unit = \"deg\"", "units = \"deg\""));
        assert!(msg.contains("test.toml") && msg.contains("units"), "{msg}");
    }

    #[test]
    fn missing_key_is_named() {
        let msg = error_of(&MINIMAL.replace("time_column = \"t\"", ""));
        assert!(msg.contains("time_column"), "{msg}");
    }

    #[test]
    fn bad_values_are_named() {
        let msg = error_of(&MINIMAL.replace("max_fault = 2", "max_fault = -2"));
        assert!(msg.contains("max_fault") && msg.contains("`a`"), "{msg}");
        let msg = error_of(&format!("{MINIMAL}\n[stepwise]\np_enter = 0.2\n"));
        assert!(msg.contains("p_enter"), "{msg}");
        let msg = error_of(&MINIMAL.replace("name = \"c\"", "name = \"a\""));
        assert!(msg.contains("`a`") && msg.contains("twice"), "{msg}");
        let msg = error_of(&MINIMAL.replace("a > 1 and", "a >> 1 and"));
        assert!(msg.contains("unknown comparison `>>`"), "{msg}");
        let msg = error_of(&MINIMAL.replace("a > 1 and", "a > one and"));
        assert!(msg.contains("`one` is not a number"), "{msg}");
        let msg = error_of(&MINIMAL.replace("a > 1 and", "and"));
        assert!(msg.contains("not of the form"), "{msg}");
        let msg = error_of(&MINIMAL.replace("sample_time = 0.1", "sample_time = 0"));
        assert!(msg.contains("sample_time"), "{msg}");
    }
}
