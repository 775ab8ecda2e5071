//! Fault-free calibration of the online monitor, measured with the core's own `Monitor` on the
//! calibration flights: the training flights *and* the validation flights, which the regression
//! has not seen and so show how an unseen flight looks (biased, wider residuals).
//!
//! 1. With the detector off, the bias-tracked residuals give the mean fault-free distances that
//!    scale the Bayesian bank's inputs for the distance methods (§5.2.1) and the series of the
//!    fast and slow directional averages `|m_i|`, `|M_i|` (of `‖ρ'‖²` for the norm statistic).
//! 2. Each series gets the threshold that a common share `p` of its samples exceed (the same
//!    exceedance level for every direction and average, so that no heavy-tailed direction — a
//!    manoeuvre its model misses — sets the others' thresholds), with `p` the largest level at
//!    which the upward crossings of all series add up to at most `false_alarms_per_hour` ×
//!    calibration hours (0, i.e. every threshold at its largest fault-free value, when the
//!    budget allows none).
//! 3. Every threshold is multiplied by `threshold_margin`, so that a rougher flight than any
//!    calibration flight does not fire the detector constantly, and the final monitor of each
//!    method is run on every calibration flight; its alarms and declarations are recorded in
//!    the model.
//!
//! Steps 1 and 3 run the monitor over each flight ([`FaultFree::of`], [`false_alarms`]): the
//! expensive part, done flight by flight (on a cluster's workers by `aerofdi.fleet.fit`). Step 2
//! ([`set_thresholds`]) needs the series of every flight at once: the thresholds are order
//! statistics of the pooled series at levels up to 10 % and the crossings are counted on each
//! flight's sequence, so no summary much smaller than the series gives the same thresholds
//! exactly (see `FaultFree`).

use std::path::Path;

use aerofdi_core::{Activation, Method, Monitor};
use serde::{Deserialize, Serialize};

use crate::bridge::{ModelBuffers, core_error, replay};
use crate::config::DetectionStatistic;
use crate::data::Flight;
use crate::error::{Error, IdentifyErrorKind, Result};
use crate::model::{FalseAlarmRecord, ModelFile};

/// Role of a training flight in the model's calibration records.
pub const TRAINING: &str = "training";
/// Role of a validation flight.
pub const VALIDATION: &str = "validation";

/// Step 2: the mean fault-free distances and the thresholds of `model` from the [`FaultFree`]
/// summaries of its calibration flights (training then validation, in the order of
/// `model.training_files` and `model.validation_files`, whose used rows give the hours).
pub fn set_thresholds(model: &mut ModelFile, fault_free: &[FaultFree]) -> Result<()> {
    let n = model.n_x();
    let settings = &model.config.detection;
    let directional = settings.statistic == DetectionStatistic::Directional;
    let slow = settings.slow_average_s > 0.0;
    let files: Vec<_> = model
        .training_files
        .iter()
        .chain(&model.validation_files)
        .collect();
    if files.len() != fault_free.len() {
        return Err(Error::identify(IdentifyErrorKind::SummaryCount {
            summaries: fault_free.len(),
            flights: files.len(),
        }));
    }
    for (s, file) in fault_free.iter().zip(&files) {
        s.check(&file.path, n, directional, slow)?;
    }
    let count: usize = fault_free.iter().map(|s| s.count).sum();
    if count == 0 {
        return Err(Error::identify(IdentifyErrorKind::NoCalibrationResidual));
    }
    let mean = |pick: fn(&FaultFree) -> &Vec<f64>| -> Vec<f64> {
        (0..n)
            .map(|i| fault_free.iter().map(|s| pick(s)[i]).sum::<f64>() / count as f64)
            .collect()
    };
    model.calibration.mean_distance_maha_pr = mean(|s| &s.sum_maha_pr);
    model.calibration.mean_distance_maha_tr = mean(|s| &s.sum_maha_tr);

    // 2. Thresholds at a common exceedance level of every series, the largest level whose
    //    crossings stay within the alarm budget; then the margin.
    let hours: f64 = files
        .iter()
        .map(|f| f.used_rows as f64 * model.sample_time / 3600.0)
        .sum();
    let budget = settings.false_alarms_per_hour * hours;
    let mut series: Vec<Series> = Vec::new();
    if directional {
        for i in 0..n {
            series.push(Series::new(
                fault_free.iter().map(|s| s.fast[i].as_slice()).collect(),
            ));
            if slow {
                series.push(Series::new(
                    fault_free.iter().map(|s| s.slow[i].as_slice()).collect(),
                ));
            }
        }
    } else {
        series.push(Series::new(
            fault_free.iter().map(|s| s.norm.as_slice()).collect(),
        ));
    }
    let level = common_level(&series, budget);
    let margin = settings.threshold_margin;
    let mut thresholds = series.iter().map(|s| margin * s.threshold(level));
    let (threshold, fast, slow_h) = if directional {
        let mut fast = Vec::with_capacity(n);
        let mut slow_h = Vec::with_capacity(n);
        for _ in 0..n {
            fast.extend(thresholds.next());
            slow_h.push(if slow {
                thresholds.next().unwrap_or(1.0)
            } else {
                1.0
            });
        }
        (1.0, fast, slow_h)
    } else {
        (thresholds.next().unwrap_or(1.0), vec![1.0; n], vec![1.0; n])
    };
    model.detection.threshold = threshold;
    model.detection.exceedance = level;
    model.detection.direction_thresholds = fast;
    model.detection.slow_direction_thresholds = slow_h;
    ModelBuffers::new(model)
        .check_with_core()
        .map_err(|source| Error::identify(IdentifyErrorKind::UnusableMonitor { source }))
}

/// Step 3: what the calibrated monitor of each method does on one calibration flight of
/// `role` ([`TRAINING`] or [`VALIDATION`]): its alarm episodes (of `rbe-tr`) and declarations.
pub fn false_alarms(model: &ModelFile, flight: &Flight, role: &str) -> Result<FalseAlarmRecord> {
    let buffers = ModelBuffers::new(model);
    let gap_s = model.config.data.segment_gap_s;
    let mut detections = 0;
    let mut declarations = Vec::with_capacity(Method::ALL.len());
    for method in Method::ALL {
        let (alarms, declared) = count_alarms(&buffers, flight, method, gap_s)?;
        if method == Method::RbeTr {
            detections = alarms;
        }
        declarations.push(declared);
    }
    Ok(FalseAlarmRecord {
        path: flight.path.clone(),
        role: role.to_string(),
        hours: flight.used_rows() as f64 * model.sample_time / 3600.0,
        detections,
        declarations,
    })
}

/// One fault-free statistic over the calibration flights (one slice per flight).
struct Series<'a> {
    flights: Vec<&'a [f64]>,
    sorted: Vec<f64>,
}

impl<'a> Series<'a> {
    fn new(flights: Vec<&'a [f64]>) -> Series<'a> {
        let mut sorted: Vec<f64> = flights
            .iter()
            .flat_map(|s| s.iter().copied())
            .filter(|v| v.is_finite())
            .collect();
        sorted.sort_by(f64::total_cmp);
        Series { flights, sorted }
    }

    /// The value that a share `level` of the samples exceed (0: the largest), never 0.
    fn threshold(&self, level: f64) -> f64 {
        let len = self.sorted.len();
        if len == 0 {
            return 1.0;
        }
        let above = ((level * len as f64).floor() as usize).min(len - 1);
        self.sorted[len - 1 - above].max(f64::MIN_POSITIVE)
    }

    /// Upward crossings of `h` (`v > h` after `v ≤ h`, or on a flight's first value).
    fn crossings(&self, h: f64) -> usize {
        self.flights
            .iter()
            .map(|s| {
                let mut above = false;
                s.iter()
                    .filter(|&&v| {
                        let up = v > h && !above;
                        above = v > h;
                        up
                    })
                    .count()
            })
            .sum()
    }
}

/// The largest exceedance level (share of samples over each series' threshold) at which the
/// crossings of all series add up to at most `budget`; 0 (every threshold at its series'
/// largest value) when even the smallest level crosses more.
fn common_level(series: &[Series<'_>], budget: f64) -> f64 {
    let total = |level: f64| -> f64 {
        series
            .iter()
            .map(|s| s.crossings(s.threshold(level)) as f64)
            .sum()
    };
    let (mut lo, mut hi) = (1e-9_f64, 0.1_f64);
    if total(lo) > budget {
        return 0.0;
    }
    if total(hi) <= budget {
        return hi;
    }
    for _ in 0..40 {
        let mid = (lo * hi).sqrt();
        if total(mid) <= budget {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Step 1 on one flight, with the detector off (thresholds that nothing reaches): the sums of
/// the bias-tracked Mahalanobis distances and the series the thresholds are set on (only those
/// the configured statistic uses). Its size is that of the series: 8 bytes per usable sample and
/// series (2n series with a slow average, n without, 1 for the norm statistic); the client of a
/// fleet fit holds those of every calibration flight at once (see the module's notes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultFree {
    pub count: usize,
    pub sum_maha_pr: Vec<f64>,
    pub sum_maha_tr: Vec<f64>,
    /// `|m_i|` per sensor, over the usable samples (directional statistic).
    pub fast: Vec<Vec<f64>>,
    /// `|M_i|` per sensor (directional statistic with a slow average).
    pub slow: Vec<Vec<f64>>,
    /// `‖ρ'‖²` over the usable samples (norm statistic).
    pub norm: Vec<f64>,
}

impl FaultFree {
    /// Runs the monitor of `model` (its thresholds ignored) over `flight`.
    pub fn of(model: &ModelFile, flight: &Flight) -> Result<FaultFree> {
        let n = model.n_x();
        let settings = &model.config.detection;
        let directional = settings.statistic == DetectionStatistic::Directional;
        let slow = directional && settings.slow_average_s > 0.0;
        let never = vec![f64::INFINITY; n];
        let open = ModelBuffers::new(model).with_thresholds(f64::MAX, &never, &never);
        let mut storage = open.monitor_storage();
        let mut monitor = open.monitor(Method::RbeTr, Activation::External, &mut storage)?;
        let used = flight.used_rows();
        let series = |on: bool| {
            if on {
                vec![Vec::with_capacity(used); n]
            } else {
                Vec::new()
            }
        };
        let mut out = FaultFree {
            count: 0,
            sum_maha_pr: vec![0.0; n],
            sum_maha_tr: vec![0.0; n],
            fast: series(directional),
            slow: series(slow),
            norm: Vec::with_capacity(if directional { 0 } else { used }),
        };
        let mut errors = vec![0.0; n];
        let mut failure = None;
        replay(
            &mut monitor,
            flight,
            model.config.data.segment_gap_s,
            |_, d, monitor| {
                if d.skipped {
                    return;
                }
                let (core, frame) = (monitor.model(), monitor.frame());
                if directional {
                    for (i, m) in monitor.averages().iter().enumerate() {
                        out.fast[i].push(m.abs());
                    }
                }
                if slow {
                    for (i, m) in monitor.slow_averages().iter().enumerate() {
                        out.slow[i].push(m.abs());
                    }
                }
                if !directional {
                    out.norm.push(frame.statistic());
                }
                let pr = core.isolate(Method::MahaPr, frame, &mut errors);
                let pr_errors = errors.clone();
                let tr = core.isolate(Method::MahaTr, frame, &mut errors);
                match (pr, tr) {
                    (Ok(Some(_)), Ok(Some(_))) => {
                        out.count += 1;
                        out.sum_maha_pr
                            .iter_mut()
                            .zip(&pr_errors)
                            .for_each(|(s, e)| *s += e);
                        out.sum_maha_tr
                            .iter_mut()
                            .zip(&errors)
                            .for_each(|(s, e)| *s += e);
                    }
                    (Err(e), _) | (_, Err(e)) => failure = Some(e),
                    _ => {}
                }
            },
        )?;
        if let Some(e) = failure {
            return Err(core_error(e));
        }
        Ok(out)
    }

    /// Shapes a summary of the flight `path`, read from elsewhere, must have for `n` sensors.
    fn check(&self, path: &Path, n: usize, directional: bool, slow: bool) -> Result<()> {
        let want = |on: bool| if on { n } else { 0 };
        if self.sum_maha_pr.len() != n || self.sum_maha_tr.len() != n {
            return Err(Error::identify(IdentifyErrorKind::SummarySensors {
                path: path.to_path_buf(),
                n,
            }));
        }
        if self.fast.len() != want(directional) || self.slow.len() != want(directional && slow) {
            return Err(Error::identify(IdentifyErrorKind::SummarySeries {
                path: path.to_path_buf(),
            }));
        }
        Ok(())
    }
}

/// Alarm episodes (rising edges of the detector's alarm) and declarations of one monitor run.
fn count_alarms(
    buffers: &ModelBuffers,
    flight: &Flight,
    method: Method,
    gap_s: f64,
) -> Result<(usize, usize)> {
    let mut storage = buffers.monitor_storage();
    let mut monitor: Monitor<'_> = buffers.monitor(method, Activation::Detector, &mut storage)?;
    let (mut alarms, mut declarations, mut alarmed) = (0, 0, false);
    replay(&mut monitor, flight, gap_s, |_, d, _| {
        alarms += usize::from(d.detected && !alarmed);
        alarmed = d.detected;
        declarations += usize::from(d.events.declared.is_some());
    })?;
    Ok((alarms, declarations))
}

#[cfg(test)]
mod tests {
    use super::{Series, common_level};

    #[test]
    fn thresholds_at_a_level_and_their_crossings() {
        let a = [0.0, 3.0, 0.0, 2.0, 0.0, 1.0, 0.0];
        let b = [5.0, 0.0];
        let s = Series::new(vec![&a, &b]);
        // Level 0: the largest value, which nothing exceeds.
        assert_eq!(s.threshold(0.0), 5.0);
        assert_eq!(s.crossings(5.0), 0);
        // One sample in nine above: 3.
        assert_eq!(s.threshold(1.0 / 9.0), 3.0);
        assert_eq!(s.crossings(3.0), 1);
        assert_eq!(s.crossings(0.5), 4);
        // The budget of crossings bounds the level's crossings.
        for budget in [1.0, 2.0, 4.0] {
            let level = common_level(std::slice::from_ref(&s), budget);
            assert!(s.crossings(s.threshold(level)) as f64 <= budget);
        }
        // A long series: the level is as large as the budget allows, and no larger.
        let long: Vec<f64> = (0..10_000).map(|k| ((k * 7919) % 1000) as f64).collect();
        let l = Series::new(vec![&long]);
        let level = common_level(std::slice::from_ref(&l), 50.0);
        assert!(l.crossings(l.threshold(level)) <= 50);
        assert!(l.crossings(l.threshold(level * 1.1)) > 50);
        let none = common_level(std::slice::from_ref(&s), 0.0);
        assert_eq!(s.crossings(s.threshold(none)), 0);
        let zeros = [0.0, 0.0];
        assert!(Series::new(vec![&zeros]).threshold(0.0) > 0.0);
    }
}
