//! Fault detection: the statistic `‖ρ‖²` (χ²-like with `n` degrees of freedom, since
//! `S_ρ = I`, eq 30) against a threshold, with M-of-N persistence over the last N samples.
//!
//! The history is a ring buffer of one bit per sample in a `u64`, so N ≤ [`MAX_WINDOW`] = 64
//! and no storage is needed. The alarm is the current M-of-N state (it clears when fewer than M
//! of the last N samples exceed the threshold). A NaN statistic is ignored (the history does
//! not move). Before N samples have been seen, the missing ones count as below threshold.

use crate::Error;

/// Largest persistence window N.
pub const MAX_WINDOW: usize = 64;

/// Detector parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorConfig {
    /// Threshold on `‖ρ‖²` (finite, ≥ 0); a sample is over it when `‖ρ‖² > threshold`.
    pub threshold: f64,
    /// M: samples over the threshold needed among the last N (1 ≤ M ≤ N).
    pub persistence: usize,
    /// N: the window length (1 ≤ N ≤ [`MAX_WINDOW`]).
    pub window: usize,
}

impl DetectorConfig {
    /// Checks the documented ranges.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.threshold >= 0.0 && self.threshold.is_finite()) {
            return Err(Error::InvalidParameter {
                what: "detector threshold",
            });
        }
        if !(1..=MAX_WINDOW).contains(&self.window) {
            return Err(Error::InvalidParameter {
                what: "detector window",
            });
        }
        if !(1..=self.window).contains(&self.persistence) {
            return Err(Error::InvalidParameter {
                what: "detector persistence",
            });
        }
        Ok(())
    }
}

/// The persistence detector.
#[derive(Debug, Clone)]
pub struct Detector {
    config: DetectorConfig,
    mask: u64,
    history: u64,
    alarm: bool,
}

impl Detector {
    /// A detector with no history.
    pub fn new(config: DetectorConfig) -> Result<Self, Error> {
        config.validate()?;
        let mask = u64::MAX >> (MAX_WINDOW - config.window);
        Ok(Detector {
            config,
            mask,
            history: 0,
            alarm: false,
        })
    }

    /// Feeds one statistic and returns the alarm state.
    pub fn update(&mut self, statistic: f64) -> bool {
        if statistic.is_nan() {
            return self.alarm;
        }
        let over = u64::from(statistic > self.config.threshold);
        self.history = ((self.history << 1) | over) & self.mask;
        self.alarm = self.history.count_ones() as usize >= self.config.persistence;
        self.alarm
    }

    /// The current alarm state.
    pub fn alarm(&self) -> bool {
        self.alarm
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.history = 0;
        self.alarm = false;
    }

    /// The parameters.
    pub fn config(&self) -> DetectorConfig {
        self.config
    }
}
