//! What a campaign injects and how it observes it: the [`Settings`] and the faulty sensors
//! ([`FaultySensor`]) they choose, with their largest fault `A_M` and the amplitudes swept.

use aerofdi_core::Method;

use crate::error::{Error, EvaluateErrorKind, Result};
use crate::evaluate::offline;
use crate::model::ModelFile;

/// What to inject and how to observe it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Faulty sensors by name; empty: every sensor with a `max_fault`.
    pub sensors: Vec<String>,
    /// `A_M` overrides by sensor name, in the sensor's unit.
    pub max_fault: Vec<(String, f64)>,
    /// Amplitudes per sensor, `linspace(−A_M, A_M, amplitudes)` (§8: 50).
    pub amplitudes: usize,
    /// Onsets per evaluation flight (§9: 10).
    pub onsets: usize,
    /// Observation window after an onset, seconds (§9: 10 s).
    pub window_s: f64,
    /// Run the online campaigns: the paper's ideal detection, the end-to-end monitor and its
    /// false alarms (and the traces).
    pub online: bool,
    /// Method of the belief traces (Fig. 10–12: RBE-Pr).
    pub trace_method: Method,
    /// Measure times (Table 1 and the campaign); the outputs are then no longer reproducible.
    pub measure_time: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            sensors: Vec::new(),
            max_fault: Vec::new(),
            amplitudes: 50,
            onsets: 10,
            window_s: 10.0,
            online: true,
            trace_method: Method::RbePr,
            measure_time: true,
        }
    }
}

/// One faulty sensor of the campaign.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaultySensor {
    /// Index in model order.
    pub sensor: usize,
    pub name: String,
    pub unit: String,
    /// `A_M`, in the sensor's unit.
    pub max_fault: f64,
    /// The campaign's amplitudes, `linspace(−A_M, A_M, N)`.
    pub amplitudes: Vec<f64>,
    /// Fault-free residual standard deviation in the sensor's unit, `σ_i √S_r,ii` (training).
    pub residual_std: f64,
    /// Mean and standard deviation of the fault-free primary residual `σ_i r_i` on the
    /// evaluation flights (no bias compensation: what the offline campaign scores), in the
    /// sensor's unit: a mean far from 0 (a bias between flights) shifts the FIP curve, since a
    /// fault `A ≈ −mean` cancels it.
    pub evaluation_residual: (f64, f64),
}

impl FaultySensor {
    /// The amplitudes of the belief traces: `±A_M`, `±A_M/2`, `±σ_i √S_r,ii` (Fig. 10–12).
    pub fn trace_amplitudes(&self) -> [f64; 6] {
        let (a, s) = (self.max_fault, self.residual_std);
        [a, a / 2.0, s, -s, -a / 2.0, -a]
    }
}

/// The faulty sensors of `settings` with their `A_M` and amplitudes.
pub fn faults(model: &ModelFile, settings: &Settings) -> Result<Vec<FaultySensor>> {
    let err = Error::evaluate;
    if settings.amplitudes < 2 {
        return Err(err(EvaluateErrorKind::TooFewAmplitudes {
            got: settings.amplitudes,
        }));
    }
    let names: Vec<&str> = model.sensors.iter().map(|s| s.name.as_str()).collect();
    let index = |name: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            err(EvaluateErrorKind::UnknownSensor {
                name: name.to_string(),
                sensors: names.iter().map(|n| n.to_string()).collect(),
            })
        })
    };
    let mut max_fault: Vec<Option<f64>> = model.sensors.iter().map(|s| s.max_fault).collect();
    for (name, value) in &settings.max_fault {
        if !(value.is_finite() && *value > 0.0) {
            return Err(err(EvaluateErrorKind::MaxFault {
                name: name.clone(),
                value: *value,
            }));
        }
        max_fault[index(name)?] = Some(*value);
    }
    let chosen: Vec<usize> = if settings.sensors.is_empty() {
        (0..names.len())
            .filter(|&i| max_fault[i].is_some())
            .collect()
    } else {
        let mut chosen = Vec::new();
        for name in &settings.sensors {
            let i = index(name)?;
            if chosen.contains(&i) {
                return Err(err(EvaluateErrorKind::RepeatedSensor {
                    name: name.clone(),
                }));
            }
            chosen.push(i);
        }
        chosen
    };
    if chosen.is_empty() {
        return Err(err(EvaluateErrorKind::NoMaxFault));
    }
    chosen
        .into_iter()
        .map(|i| {
            let a_max = max_fault[i].ok_or_else(|| {
                err(EvaluateErrorKind::SensorWithoutMaxFault {
                    name: names[i].to_string(),
                })
            })?;
            let s = &model.sensors[i];
            Ok(FaultySensor {
                sensor: i,
                name: s.name.clone(),
                unit: s.unit.clone(),
                max_fault: a_max,
                amplitudes: offline::amplitudes(a_max, settings.amplitudes),
                residual_std: s.std * model.residual_covariance[i][i].sqrt(),
                evaluation_residual: (f64::NAN, f64::NAN),
            })
        })
        .collect()
}
