//! The online campaign (§9) and the belief traces (Fig. 10–12): a step fault injected at an onset
//! `k_f`, the Bayesian bank of §5 (eq 40–43) started at `k_f` (ideal detection), and the isolation
//! delay of eq 50, the time from `k_f` until the faulty sensor's belief first reaches the
//! declaration threshold.
//!
//! Every sample goes through the core itself: `r = r₀ + a·w_i` (the linear shortcut of
//! `campaign.rs`, exact for a linear model only) is loaded with
//! `PreparedModel::load_residual`, isolated with `PreparedModel::isolate` and fed to a `BeliefBank` with the
//! method's scaling (§5.2.1 by the mean fault-free distance, §5.2.2 by the second-smallest
//! error), exactly as the core's `Monitor` does after `trigger()`.
//!
//! **Onsets.** A valid onset is a used sample followed by a full observation window of
//! `window` samples (the onset included), all used and consecutive rows: one contiguous run of
//! used samples. The `count` onsets of a flight are equally spaced over its valid onsets (the
//! `(2k+1)/(2·count)` quantiles of their list, so distinct whenever there are at least `count`).
//! **Scoring** by the bank's first declaration (core rules: the first sensor whose belief
//! reaches the threshold) within the window: *isolated* when it is the faulty sensor, *wrong*
//! when it is another, so isolated + wrong ≤ 100 %. **Delay.** `t(k) − t(k_f)` of the sample `k`
//! on which the faulty sensor was declared; the onset itself is the bank's first update, so a
//! delay of 0 s means it was declared on the onset sample. Onsets where nothing is declared are
//! "not isolated" and left out of the mean (the paper sets them to "a very large value"). The
//! paper's eq 50 looks at the faulty sensor's belief alone, which a wrong declaration can
//! precede; here such an onset counts as wrong, never as isolated.
//!
//! The residuals are the fault-free flight's minus the bias the monitor tracks on it up to the
//! onset, then frozen (the bank runs), as the online monitor's isolators see them.

use aerofdi_core::{BeliefBank, Frame, Method};
use rayon::prelude::*;

use crate::bridge::core_error;
use crate::error::{Error, EvaluateErrorKind, Result};
use crate::model::ModelFile;

/// The fault-free primary residuals of one flight's used samples, in normalised units.
#[derive(Debug, Clone)]
pub struct FlightResiduals {
    /// Time of each used sample, seconds.
    pub time: Vec<f64>,
    /// Row of each used sample in the flight.
    pub row: Vec<usize>,
    /// Whether each used sample begins a segment (after a gap, see `bridge::Segments`).
    pub starts: Vec<bool>,
    /// `r₀ − b`, row-major `used × n`: the residual minus the monitor's tracked bias on the
    /// fault-free flight, what its isolators see (NaN rows for unusable samples).
    pub r0: Vec<f64>,
    /// `r₀` itself, row-major `used × n`, what the monitor takes in.
    pub raw: Vec<f64>,
}

impl FlightResiduals {
    /// The raw residual of used sample `s`.
    pub fn raw_row(&self, s: usize) -> &[f64] {
        let n = self.raw.len() / self.len().max(1);
        &self.raw[s * n..(s + 1) * n]
    }

    /// Number of used samples.
    pub fn len(&self) -> usize {
        self.row.len()
    }

    /// Indices (into the used samples) of the valid onsets for a window of `window` samples.
    pub fn valid_onsets(&self, window: usize) -> Vec<usize> {
        let w = window.max(1);
        (0..self.len().saturating_sub(w - 1))
            .filter(|&s| self.row[s + w - 1] == self.row[s] + w - 1)
            .collect()
    }

    /// `count` equally spaced valid onsets (see the module docs); fewer if there are fewer.
    pub fn onsets(&self, window: usize, count: usize) -> Vec<usize> {
        let valid = self.valid_onsets(window);
        if valid.len() <= count {
            return valid;
        }
        (0..count)
            .map(|k| valid[(2 * k + 1) * valid.len() / (2 * count)])
            .collect()
    }

    /// The valid onset nearest to `fraction` of the flight's used time span (earlier on ties).
    pub fn onset_at(&self, window: usize, fraction: f64) -> Option<usize> {
        let (first, last) = (*self.time.first()?, *self.time.last()?);
        let target = first + fraction * (last - first);
        let mut best: Option<(usize, f64)> = None;
        for s in self.valid_onsets(window) {
            let d = (self.time[s] - target).abs();
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((s, d));
            }
        }
        best.map(|(s, _)| s)
    }
}

/// One point of the delay curves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OnlinePoint {
    pub method: Method,
    pub sensor: usize,
    /// Fault amplitude `A`, in the sensor's unit.
    pub amplitude: f64,
    /// Onsets tried (`Σ_j N_T_j`).
    pub onsets: usize,
    /// Onsets where the faulty sensor's belief reached the threshold within the window.
    pub isolated: usize,
    /// Sum of their delays, seconds.
    pub delay_sum: f64,
    /// Onsets where the bank declared another sensor (see the module docs).
    pub wrong: usize,
}

impl OnlinePoint {
    /// Mean delay over the isolated onsets (eq 50), seconds; `None` if none was isolated.
    pub fn mean_delay_s(&self) -> Option<f64> {
        (self.isolated > 0).then(|| self.delay_sum / self.isolated as f64)
    }

    /// Share of onsets isolated within the window, percent.
    pub fn isolated_percent(&self) -> f64 {
        percent(self.isolated, self.onsets)
    }

    /// Share of onsets with a wrong declaration, percent.
    pub fn wrong_percent(&self) -> f64 {
        percent(self.wrong, self.onsets)
    }
}

fn percent(k: usize, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        100.0 * k as f64 / n as f64
    }
}

/// The faulty sensor's belief after each sample of one window (Fig. 10–12).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trace {
    pub method: Method,
    pub sensor: usize,
    pub amplitude: f64,
    /// Time of the onset in its flight, seconds.
    pub onset_time: f64,
    /// `(t − t(k_f), belief)` after each update, the onset's included.
    pub points: Vec<(f64, f64)>,
}

/// What a bank run needs: the prepared core model, the fault directions and the bank settings.
pub struct Runner<'a> {
    core: aerofdi_core::PreparedModel<'a>,
    n: usize,
    m: usize,
    mean_maha_pr: &'a [f64],
    mean_maha_tr: &'a [f64],
    alpha_distance: f64,
    threshold: f64,
}

/// The outcome of one bank run over a window, by the bank's first declaration.
struct Run {
    /// Delay of the declaration, seconds, when it is the faulty sensor.
    delay: Option<f64>,
    /// The first declaration is another sensor.
    wrong: bool,
}

/// Per-thread buffers of a bank run, allocated once per task.
struct Buffers {
    frame: Vec<f64>,
    errors: Vec<f64>,
    bank: Vec<f64>,
    r: Vec<f64>,
}

impl<'a> Runner<'a> {
    /// `core` prepared from `model` (whose calibration and bank settings the runs use).
    pub fn new(core: aerofdi_core::PreparedModel<'a>, model: &'a ModelFile) -> Runner<'a> {
        Runner {
            core,
            n: core.n(),
            m: core.m(),
            mean_maha_pr: &model.calibration.mean_distance_maha_pr,
            mean_maha_tr: &model.calibration.mean_distance_maha_tr,
            alpha_distance: model.bayes.alpha_distance,
            threshold: model.bayes.threshold,
        }
    }

    fn buffers(&self) -> Buffers {
        Buffers {
            frame: vec![0.0; Frame::len(self.n, self.m)],
            errors: vec![0.0; self.n],
            bank: vec![0.0; self.n],
            r: vec![0.0; self.n],
        }
    }

    /// Runs the bank of `method` from `onset` for `window` samples with a step of `amplitude`
    /// (sensor's unit) on `sensor`, calling `each(t − t(k_f), belief of sensor)` after each update.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        buf: &mut Buffers,
        flight: &FlightResiduals,
        method: Method,
        sensor: usize,
        amplitude: f64,
        onset: usize,
        window: usize,
        stop_when_declared: bool,
        mut each: impl FnMut(f64, f64),
    ) -> Result<Run> {
        let n = self.n;
        if sensor >= n
            || onset + window > flight.len()
            || flight.r0.len() != flight.len() * n
            || flight.raw.len() != flight.len() * n
        {
            return Err(Error::evaluate(EvaluateErrorKind::WindowOutOfFlight {
                window,
                onset,
                len: flight.len(),
                sensor: Some(sensor),
            }));
        }
        let a = amplitude / self.core.std_x()[sensor];
        let w = self.core.w();
        let alpha = method.bank_alpha(self.alpha_distance);
        let scaling = method.scaling(self.mean_maha_pr, self.mean_maha_tr);
        let mut frame = Frame::new(n, self.m, &mut buf.frame).map_err(core_error)?;
        let mut bank = BeliefBank::new(&mut buf.bank, alpha, self.threshold).map_err(core_error)?;
        let (mut delay, mut wrong) = (None, false);
        for s in onset..onset + window {
            // The bias tracked up to the onset, b = r₀ − (r₀ − b), then frozen as the bank
            // runs, exactly as in the monitor.
            for (k, r) in buf.r.iter_mut().enumerate() {
                let bias = flight.raw[onset * n + k] - flight.r0[onset * n + k];
                *r = flight.raw[s * n + k] - bias + a * w[k * n + sensor];
            }
            self.core
                .load_residual(&mut frame, &buf.r)
                .map_err(core_error)?;
            if self
                .core
                .isolate(method, &frame, &mut buf.errors)
                .map_err(core_error)?
                .is_some()
            {
                bank.update(&buf.errors, scaling).map_err(core_error)?;
            }
            let belief = bank.belief(sensor).unwrap_or(f64::NAN);
            let t = flight.time[s] - flight.time[onset];
            each(t, belief);
            if delay.is_none() && !wrong {
                match bank.declared() {
                    Some(j) if j == sensor => delay = Some(t),
                    Some(_) => wrong = true,
                    None => {}
                }
                if stop_when_declared && (delay.is_some() || wrong) {
                    break;
                }
            }
        }
        Ok(Run { delay, wrong })
    }

    /// The online campaign: for every method, every `(sensor, amplitudes)` of `faults` and every
    /// onset of every flight. Points in the order method, sensor, amplitude.
    pub fn campaign(
        &self,
        flights: &[(&FlightResiduals, Vec<usize>)],
        faults: &[(usize, Vec<f64>)],
        window: usize,
    ) -> Result<Vec<OnlinePoint>> {
        let tasks: Vec<(Method, usize, f64)> = Method::ALL
            .into_iter()
            .flat_map(|m| {
                faults
                    .iter()
                    .flat_map(move |(i, amps)| amps.iter().map(move |&a| (m, *i, a)))
            })
            .collect();
        tasks
            .par_iter()
            .map(|&(method, sensor, amplitude)| {
                let mut buf = self.buffers();
                let mut point = OnlinePoint {
                    method,
                    sensor,
                    amplitude,
                    onsets: 0,
                    isolated: 0,
                    delay_sum: 0.0,
                    wrong: 0,
                };
                for (flight, onsets) in flights {
                    for &onset in onsets {
                        let run = self.run(
                            &mut buf,
                            flight,
                            method,
                            sensor,
                            amplitude,
                            onset,
                            window,
                            true,
                            |_, _| {},
                        )?;
                        point.onsets += 1;
                        if let Some(d) = run.delay {
                            point.isolated += 1;
                            point.delay_sum += d;
                        }
                        point.wrong += usize::from(run.wrong);
                    }
                }
                Ok(point)
            })
            .collect()
    }

    /// The belief of the faulty sensor over one window from `onset` of `flight`, for `method`.
    pub fn trace(
        &self,
        flight: &FlightResiduals,
        method: Method,
        sensor: usize,
        amplitude: f64,
        onset: usize,
        window: usize,
    ) -> Result<Trace> {
        let mut buf = self.buffers();
        let mut points = Vec::with_capacity(window);
        self.run(
            &mut buf,
            flight,
            method,
            sensor,
            amplitude,
            onset,
            window,
            false,
            |t, b| points.push((t, b)),
        )?;
        Ok(Trace {
            method,
            sensor,
            amplitude,
            onset_time: flight.time[onset],
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moved from `tests/evaluate_campaign.rs` (`onsets_lie_in_contiguous_used_runs_with_a_full_window`)
    /// when `evaluate::online` became crate-private: the onset rules on a hand-made set of rows.
    #[test]
    fn onsets_need_a_full_window_of_consecutive_used_rows() {
        let res = FlightResiduals {
            time: vec![0.0, 0.1, 0.2, 0.5, 0.6, 0.7, 0.8],
            row: vec![0, 1, 2, 5, 6, 7, 8],
            starts: vec![true, false, false, false, false, false, false],
            r0: vec![0.0; 7 * 4],
            raw: vec![0.0; 7 * 4],
        };
        assert_eq!(res.valid_onsets(3), vec![0, 3, 4]);
        assert_eq!(res.valid_onsets(5), Vec::<usize>::new());
        assert_eq!(res.onsets(3, 2), vec![0, 4]);
        assert_eq!(res.onset_at(3, 0.5), Some(3));
    }
}
