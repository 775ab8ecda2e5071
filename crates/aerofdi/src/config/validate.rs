//! The checks of a configuration that TOML types alone cannot make: ranges, names, sources and
//! the settings' consistency, each failing with the key at fault.

use super::Config;
use super::error::ConfigFault;
use crate::error::{Allowed, ConfigErrorKind, Error, Result};

impl Config {
    /// Checks the values that TOML types alone cannot. The error names no file
    /// ([`Error::in_config_file`] adds it).
    pub fn validate(&self) -> Result<()> {
        self.check_values()
            .map_err(|fault| Error::config(fault.key, fault.kind))
    }

    /// [`Config::validate`]'s check, its fault as the key and the kind.
    pub(crate) fn check_values(&self) -> std::result::Result<(), ConfigFault> {
        let out_of_range = |key: &str, value: f64, allowed: Allowed| {
            Err(ConfigFault::new(
                key,
                ConfigErrorKind::OutOfRange { value, allowed },
            ))
        };
        let d = &self.data;
        if !(d.sample_time.is_finite() && d.sample_time > 0.0) {
            return out_of_range("data.sample_time", d.sample_time, Allowed::PositiveSeconds);
        }
        if self.sensors.len() < 2 {
            return Err(ConfigFault::new(
                "sensors",
                ConfigErrorKind::TooFewSensors {
                    got: self.sensors.len(),
                },
            ));
        }
        for (key, v) in [
            ("data.min_duration_s", d.min_duration_s),
            ("data.bridge_gaps_s", d.bridge_gaps_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return out_of_range(key, v, Allowed::NonNegativeSeconds);
            }
        }
        if !(d.segment_gap_s.is_finite() && d.segment_gap_s > d.sample_time) {
            return out_of_range(
                "data.segment_gap_s",
                d.segment_gap_s,
                Allowed::LongerThanSampleTime(d.sample_time),
            );
        }
        let mut seen: Vec<&str> = vec![d.time_column.as_str()];
        for (table, name, source) in self.named_sources() {
            if name.is_empty() {
                return Err(ConfigFault::new(table, ConfigErrorKind::EmptyName));
            }
            if seen.contains(&name) {
                return Err(ConfigFault::new(
                    table,
                    ConfigErrorKind::DuplicateName {
                        name: name.to_string(),
                    },
                ));
            }
            seen.push(name);
            source.validate(table, name)?;
        }
        for s in &self.sensors {
            if let Some(a) = s.max_fault
                && !(a.is_finite() && a > 0.0)
            {
                return out_of_range(
                    &format!("sensors.{}.max_fault", s.name),
                    a,
                    Allowed::PositiveNumber,
                );
            }
        }
        let st = &self.stepwise;
        let p_ok = |p: f64| p > 0.0 && p < 1.0;
        if !(p_ok(st.p_enter) && p_ok(st.p_remove) && st.p_enter < st.p_remove) {
            return Err(ConfigFault::new(
                "stepwise",
                ConfigErrorKind::PValues {
                    p_enter: st.p_enter,
                    p_remove: st.p_remove,
                },
            ));
        }
        if st.max_steps == 0 {
            return Err(ConfigFault::new(
                "stepwise.max_steps",
                ConfigErrorKind::Zero,
            ));
        }
        let b = &self.bayes;
        if !(b.threshold > 0.0 && b.threshold < 1.0) {
            return out_of_range("bayes.threshold", b.threshold, Allowed::UnitInterval);
        }
        if !(b.alpha_distance.is_finite() && b.alpha_distance > 0.0) {
            return out_of_range("bayes.alpha_distance", b.alpha_distance, Allowed::Positive);
        }
        let det = &self.detection;
        if !(det.average_s.is_finite() && det.average_s > 0.0) {
            return out_of_range(
                "detection.average_s",
                det.average_s,
                Allowed::PositiveSeconds,
            );
        }
        for (key, v) in [
            ("detection.slow_average_s", det.slow_average_s),
            ("detection.bias_time_constant_s", det.bias_time_constant_s),
            ("detection.release_s", det.release_s),
            ("detection.clear_s", det.clear_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return out_of_range(key, v, Allowed::SecondsOrOff);
            }
        }
        if det.bias_time_constant_s > 0.0 && det.bias_time_constant_s < d.sample_time {
            return out_of_range(
                "detection.bias_time_constant_s",
                det.bias_time_constant_s,
                Allowed::OffOrSampleTime(d.sample_time),
            );
        }
        if !(det.false_alarms_per_hour.is_finite() && det.false_alarms_per_hour >= 0.0) {
            return out_of_range(
                "detection.false_alarms_per_hour",
                det.false_alarms_per_hour,
                Allowed::NonNegative,
            );
        }
        if !(det.threshold_margin.is_finite() && det.threshold_margin >= 1.0) {
            return out_of_range(
                "detection.threshold_margin",
                det.threshold_margin,
                Allowed::AtLeastOne,
            );
        }
        if det.persistence_n > aerofdi_core::MAX_WINDOW {
            return Err(ConfigFault::new(
                "detection.persistence_n",
                ConfigErrorKind::TooLarge {
                    value: det.persistence_n,
                    max: aerofdi_core::MAX_WINDOW,
                },
            ));
        }
        if det.persistence_m == 0 || det.persistence_m > det.persistence_n {
            return Err(ConfigFault::new(
                "detection",
                ConfigErrorKind::Persistence {
                    m: det.persistence_m,
                    n: det.persistence_n,
                },
            ));
        }
        Ok(())
    }
}
