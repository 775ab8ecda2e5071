//! A monitoring session: the [`Monitor`] fed one timed row at a time, with every per-row rule
//! that is not the scheme itself. It is the one per-row loop of aerofdi: `aerofdi monitor`, the
//! owned monitor of the std crate (Python's `Monitor.step`), the C ABI and the end-to-end
//! campaign all feed a [`Session`] and report what its [`Step`] says.
//!
//! The rules, in the order a row meets them:
//!
//! 1. **Time.** A row's time must be finite ([`Error::TimeNotFinite`]) and after the previous
//!    row's, used or not ([`Error::TimeNotAfter`]); then the sensor and input values must have
//!    the model's lengths ([`Error::Length`]). A refused row changes nothing.
//! 2. **Used rows.** A row the caller's sample rule rejects is given to [`Session::unused`]: only
//!    the time advances (the monitor's models hold only in the flight phase they were fitted on).
//! 3. **Segments.** A gap of more than [`SessionConfig::segment_gap_s`] between used rows starts
//!    a new segment ([`Segments`], [`Monitor::new_segment`]): the bias tracker, the averages and
//!    the detector restart, declarations stand. The first used row begins the first segment.
//! 4. **Trigger.** With [`SessionConfig::trigger_at`], every used row at or after that time starts
//!    the bank if it is stopped ([`Monitor::trigger`]: the paper's ideal detection at `k_f`);
//!    with it, use [`Activation::External`](crate::Activation) so that only the trigger starts
//!    the bank.
//! 5. **The scheme.** [`Monitor::step`] (eq 6, 25, the isolators, eq 40–43; non-finite values
//!    skip the sample without changing the state).
//! 6. **Detection time.** The session remembers when the running bank started (the row of the
//!    detector's alarm, or of the first row it ran on after a trigger), and a declaration reports
//!    it ([`Step::detected_at`]); it is forgotten when the bank stops.
//!
//! Nothing allocates and nothing panics: the session lives in the monitor's caller-owned storage
//! ([`Monitor::storage_len`]) and a few scalars.

use crate::error::check_len;
use crate::{Calibration, Diagnosis, Error, ModelView, Monitor, MonitorConfig};

/// Tells, used row by used row, where a new segment of data begins: after a gap between used
/// rows longer than `gap_s` seconds (the first row begins the first segment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segments {
    gap_s: f64,
    last: Option<f64>,
    /// Segments begun so far.
    pub count: usize,
    /// Seconds spent in gaps between segments.
    pub gap_seconds: f64,
}

impl Segments {
    /// Segments split at gaps longer than `gap_s` seconds.
    pub const fn new(gap_s: f64) -> Segments {
        Segments {
            gap_s,
            last: None,
            count: 0,
            gap_seconds: 0.0,
        }
    }

    /// Whether the used row at `time` begins a new segment.
    pub fn starts(&mut self, time: f64) -> bool {
        let new = match self.last {
            None => true,
            Some(last) if time - last > self.gap_s => {
                self.gap_seconds += time - last;
                true
            }
            Some(_) => false,
        };
        self.last = Some(time);
        self.count = self.count.saturating_add(usize::from(new));
        new
    }
}

/// The per-row settings of a session.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SessionConfig {
    /// A gap longer than this between used rows starts a new segment, seconds (finite, > 0).
    pub segment_gap_s: f64,
    /// Start the bank at the first used row at or after this time (finite), instead of at the
    /// detector's alarms.
    pub trigger_at: Option<f64>,
}

impl SessionConfig {
    fn validate(&self) -> Result<(), Error> {
        if !(self.segment_gap_s.is_finite() && self.segment_gap_s > 0.0) {
            return Err(Error::InvalidParameter {
                what: "segment gap",
            });
        }
        if self.trigger_at.is_some_and(|t| !t.is_finite()) {
            return Err(Error::InvalidParameter {
                what: "trigger time",
            });
        }
        Ok(())
    }
}

/// What happened on one used row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The row's time, seconds.
    pub time: f64,
    /// The row began a new segment (the first used row, or after a gap).
    pub new_segment: bool,
    /// The monitor's diagnosis of the row; its [`Events`](crate::Events) are, in this order, a
    /// detection, a declaration and a clear.
    pub diagnosis: Diagnosis,
    /// With a declaration on this row: the time of the detection (or trigger) that started the
    /// bank that declared (the row's own time when it started on this row); `None` otherwise.
    pub detected_at: Option<f64>,
}

/// The online monitor fed timed rows (module docs).
#[derive(Debug)]
pub struct Session<'s> {
    monitor: Monitor<'s>,
    config: SessionConfig,
    segments: Segments,
    /// Time of the previous accepted row, used or not.
    last_time: Option<f64>,
    /// Start of the running bank.
    detected_at: Option<f64>,
}

impl<'s> Session<'s> {
    /// Number of `f64` a session needs: a [`Monitor`]'s.
    pub const fn storage_len(n: usize, m: usize) -> usize {
        Monitor::storage_len(n, m)
    }

    /// Validates everything and builds a session in `storage` (length [`Session::storage_len`]).
    pub fn new(
        view: &ModelView<'_>,
        calibration: &Calibration<'_>,
        monitor: MonitorConfig,
        config: SessionConfig,
        storage: &'s mut [f64],
    ) -> Result<Self, Error> {
        config.validate()?;
        Ok(Session {
            monitor: Monitor::new(view, calibration, monitor, storage)?,
            config,
            segments: Segments::new(config.segment_gap_s),
            last_time: None,
            detected_at: None,
        })
    }

    /// One used row: `time` in seconds, raw sensor values `x` (n) and inputs `u` (m) in model
    /// order and units.
    pub fn step(&mut self, time: f64, x: &[f64], u: &[f64]) -> Result<Step, Error> {
        self.check_time(time)?;
        let model = self.monitor.model();
        check_len("x", x, model.n())?;
        check_len("u", u, model.m())?;
        self.advance(time, |monitor| monitor.step(x, u))
    }

    /// One used row given as its primary residual `r` (n, normalised units, before bias
    /// tracking): [`Monitor::step_residual`] under the session's rules.
    pub fn step_residual(&mut self, time: f64, r: &[f64]) -> Result<Step, Error> {
        self.check_time(time)?;
        check_len("r", r, self.monitor.model().n())?;
        self.advance(time, |monitor| monitor.step_residual(r))
    }

    /// A row the sample rule rejects: its time is checked and becomes the previous row's;
    /// nothing else changes.
    pub fn unused(&mut self, time: f64) -> Result<(), Error> {
        self.check_time(time)?;
        self.last_time = Some(time);
        Ok(())
    }

    fn check_time(&self, time: f64) -> Result<(), Error> {
        if !time.is_finite() {
            return Err(Error::TimeNotFinite);
        }
        if self.last_time.is_some_and(|last| time <= last) {
            return Err(Error::TimeNotAfter);
        }
        Ok(())
    }

    /// Rules 3–6 on a row whose time and lengths are checked.
    fn advance(
        &mut self,
        time: f64,
        step: impl FnOnce(&mut Monitor<'s>) -> Result<Diagnosis, Error>,
    ) -> Result<Step, Error> {
        self.last_time = Some(time);
        let new_segment = self.segments.starts(time);
        if new_segment {
            self.monitor.new_segment();
        }
        if self.config.trigger_at.is_some_and(|t| time >= t) {
            self.monitor.trigger();
        }
        let diagnosis = step(&mut self.monitor)?;
        let events = &diagnosis.events;
        if events.detected || (diagnosis.active && self.detected_at.is_none()) {
            self.detected_at = Some(time);
        }
        let detected_at = events.declared.map(|_| self.detected_at.unwrap_or(time));
        if !diagnosis.active {
            self.detected_at = None;
        }
        Ok(Step {
            time,
            new_segment,
            diagnosis,
            detected_at,
        })
    }

    /// Back to the state just after [`Session::new`]: the monitor reset ([`Monitor::reset`]),
    /// no segment, any time accepted next.
    pub fn reset(&mut self) {
        self.monitor.reset();
        self.segments = Segments::new(self.config.segment_gap_s);
        self.last_time = None;
        self.detected_at = None;
    }

    /// Copies the whole dynamic state of `other`, a session of the same model and settings
    /// ([`Monitor::copy_state_from`] and the session's times and segments), so that both
    /// continue identically: a campaign runs a clean flight once and branches at each onset.
    pub fn copy_state_from(&mut self, other: &Session<'_>) -> Result<(), Error> {
        if other.config != self.config {
            return Err(Error::InvalidParameter {
                what: "session configuration (differs between the sessions)",
            });
        }
        self.monitor.copy_state_from(&other.monitor)?;
        self.segments = other.segments;
        self.last_time = other.last_time;
        self.detected_at = other.detected_at;
        Ok(())
    }

    /// Time of the previous accepted row, used or not.
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    /// The segments begun so far.
    pub fn segments(&self) -> &Segments {
        &self.segments
    }

    /// The trigger time if no row at or after it has been seen yet (at the end of a flight: a
    /// trigger after its last row).
    pub fn trigger_pending(&self) -> Option<f64> {
        self.config
            .trigger_at
            .filter(|&t| self.last_time.is_none_or(|last| t > last))
    }

    /// The monitor (its beliefs, averages, bias, frame and model).
    pub fn monitor(&self) -> &Monitor<'s> {
        &self.monitor
    }

    /// The per-row settings.
    pub fn config(&self) -> &SessionConfig {
        &self.config
    }
}
