//! Fault-injection campaigns on evaluation flights (§8–9): which sensor each method isolates, how
//! well it estimates the amplitude and how fast the Bayesian bank declares, as functions of the
//! fault amplitude.
//!
//! * `offline.rs`: step faults on every used sample, FIP (eq 48) and RFRE (eq 49), through the
//!   projection fast path of `projection.rs` ([`Projector`], [`Projections`]; the public way in is
//!   [`offline_campaign`] on residuals loaded by the core);
//! * `online.rs`: the bank started at equally spaced onsets, isolation delay (eq 50), and the belief
//!   traces of Fig. 10–12;
//! * `endtoend.rs`: the model's own detector from the start of the segment, and false alarms;
//! * [`evaluate`] (`campaign.rs`) runs them on a model and its flights with the [`Settings`] and
//!   the faulty sensors ([`faults`]) of `settings.rs`; [`Evaluation`] holds the results, which
//!   `report` writes as CSV files and turns into the report.
//!
//! Everything is deterministic: the same model, flights and [`Settings`] give the same results
//! bit for bit (parallel partial sums are added in a fixed order), except the measured times,
//! which are only taken when [`Settings::measure_time`] is set.

mod campaign;
pub(crate) mod endtoend;
mod error;
pub(crate) mod offline;
pub(crate) mod online;
mod projection;
mod settings;

use std::path::PathBuf;

use aerofdi_core::Method;

pub use self::campaign::evaluate;
pub use self::endtoend::{EndToEndPoint, FalseAlarms};
pub use self::error::EvaluateErrorKind;
pub use self::offline::{OfflinePoint, amplitudes, campaign as offline_campaign};
pub use self::online::{OnlinePoint, Trace};
pub use self::projection::{Decisions, Projections, Projector};
pub use self::settings::{FaultySensor, Settings, faults};
use crate::data::Flight;
use crate::error::Result;
use crate::model::ModelFile;

/// An evaluation flight.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvaluatedFlight {
    pub path: PathBuf,
    pub rows: usize,
    pub used_rows: usize,
    /// Times of the online onsets, seconds.
    pub onset_times: Vec<f64>,
}

/// Measured times; only with [`Settings::measure_time`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// The per-sample projections of all flights, seconds.
    pub projections_s: f64,
    /// The offline campaign on them, seconds.
    pub offline_s: f64,
    /// The online campaign (ideal detection), seconds.
    pub online_s: Option<f64>,
    /// The end-to-end campaign and the false alarms, seconds.
    pub endtoend_s: Option<f64>,
    /// Per method (in [`Method::ALL`] order): load + isolate + bank update of one raw sample by
    /// the core, nanoseconds (the best of three passes over the evaluation samples).
    pub per_sample_ns: [f64; Method::COUNT],
}

/// The results of [`evaluate`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    pub settings: Settings,
    pub faults: Vec<FaultySensor>,
    pub flights: Vec<EvaluatedFlight>,
    /// Observation window in samples.
    pub window_samples: usize,
    /// Sample time, seconds.
    pub sample_time: f64,
    /// Offline points, ordered sensor, amplitude, method.
    pub offline: Vec<OfflinePoint>,
    /// Online points (ideal detection), ordered method, sensor, amplitude; `None` when skipped.
    pub online: Option<Vec<OnlinePoint>>,
    /// End-to-end points (the model's own detector), ordered method, sensor, amplitude.
    pub endtoend: Option<Vec<EndToEndPoint>>,
    /// The end-to-end monitor's false alarms on the fault-free evaluation flights, per method.
    pub false_alarms: Option<Vec<FalseAlarms>>,
    /// Belief traces (the first flight with a valid onset), ordered sensor, amplitude (as
    /// [`FaultySensor::trace_amplitudes`]).
    pub traces: Vec<Trace>,
    /// Sizes of the core's state per method: `(model storage, per-sample state)` in `f64`s.
    pub storage: (usize, usize),
    pub timings: Option<Timings>,
}

/// Reads evaluation flights with the configuration the model was fitted with (sources,
/// conversions, resampling, sample rule and flight phases).
pub fn read_flights(model: &ModelFile, paths: &[PathBuf]) -> Result<Vec<Flight>> {
    crate::data::read_flights(paths, &model.config)
}

impl Evaluation {
    /// The name of sensor `i` in the campaign.
    pub fn sensor_name(&self, i: usize) -> &str {
        self.faults
            .iter()
            .find(|f| f.sensor == i)
            .map_or("?", |f| f.name.as_str())
    }

    /// The FIP curve of `method` on sensor `i`: `(A, FIP)` by increasing `A`.
    pub fn fip_curve(&self, method: Method, i: usize) -> Vec<(f64, f64)> {
        self.offline
            .iter()
            .filter(|p| p.method == method && p.sensor == i)
            .map(|p| (p.amplitude, p.fip_percent()))
            .collect()
    }

    /// The criterion of Table 5 per sensor and method: the smallest `|A|` from which the FIP stays
    /// at or above `level` percent, `(negative side, positive side)`.
    pub fn min_amplitudes(&self, level: f64) -> Vec<(usize, Method, Option<f64>, Option<f64>)> {
        let mut rows = Vec::new();
        for f in &self.faults {
            for method in Method::ALL {
                let (neg, pos) = offline::min_amplitude(&self.fip_curve(method, f.sensor), level);
                rows.push((f.sensor, method, neg, pos));
            }
        }
        rows
    }
}
