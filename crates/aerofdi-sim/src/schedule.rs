//! Seeded random manoeuvre schedule: cruise legs at different speeds and altitudes,
//! coordinated turns both ways (15–35° bank), climbs and descents, open-loop throttle
//! changes, pitch-trim changes and 3-2-1-1 or doublet test inputs on each of aileron,
//! rudder, stabilator and throttle — data rich in manoeuvres, as the paper requires (§10).

use crate::atmosphere::G0;
use crate::autopilot::{Axis, Commands};
use crate::pmath::Portable;
use rand::{Rng, RngExt};

/// Envelope the schedule keeps to: air speed (m/s), climb and descent rates (m/s).
const SPEED_RANGE: (f64, f64) = (40.0, 60.0);
const CLIMB_SPEED: (f64, f64) = (42.0, 48.0);
const CLIMB_RATE: (f64, f64) = (1.0, 2.0);
const DESCENT_RATE: (f64, f64) = (1.5, 4.0);
/// Delay from the start of an excitation segment to the first pulse, s.
const LEAD_IN: f64 = 2.0;

/// Test-input wave forms.
#[derive(Clone, Copy, Debug)]
enum Shape {
    /// Pulses of 3, 2, 1, 1 time units with alternating sign.
    ThreeTwoOneOne,
    /// Two pulses of 1 unit, opposite sign.
    Doublet,
}

impl Shape {
    fn pulses(self) -> &'static [(f64, f64)] {
        match self {
            Shape::ThreeTwoOneOne => &[(3.0, 1.0), (2.0, -1.0), (1.0, 1.0), (1.0, -1.0)],
            Shape::Doublet => &[(1.0, 1.0), (1.0, -1.0)],
        }
    }
    fn units(self) -> f64 {
        self.pulses().iter().map(|p| p.0).sum()
    }
    /// Normalised input (−1, 0 or 1) at `tau` time units after the start.
    fn value(self, tau: f64) -> f64 {
        let mut t0 = 0.0;
        for &(len, sign) in self.pulses() {
            if tau >= t0 && tau < t0 + len {
                return sign;
            }
            t0 += len;
        }
        0.0
    }
}

#[derive(Clone, Copy, Debug)]
struct Excitation {
    axis: Axis,
    shape: Shape,
    amplitude: f64,
    unit: f64,
}

#[derive(Clone, Copy, Debug)]
struct Segment {
    start: f64,
    /// Commands held over the segment (excitation and throttle hold included).
    base: Commands,
    excitation: Option<Excitation>,
}

/// A precomputed manoeuvre schedule.
#[derive(Clone, Debug)]
pub(crate) struct Schedule {
    segments: Vec<Segment>,
    cursor: usize,
}

/// Where the flight starts and the altitude band it may use.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Start {
    pub speed: f64,
    pub altitude: f64,
    pub heading: f64,
    /// Pitch-trim tab position at the start, rad.
    pub trim_tab: f64,
    pub altitude_band: (f64, f64),
}

impl Schedule {
    /// Draws a schedule covering `duration` seconds.
    pub fn generate<R: Rng>(rng: &mut R, start: &Start, duration: f64) -> Self {
        let mut c = Commands {
            speed: start.speed,
            altitude: start.altitude,
            climb_rate: 2.0,
            heading: start.heading,
            bank_limit: 10f64.to_radians(),
            throttle_hold: None,
            trim_tab: start.trim_tab,
            excitation: None,
        };
        // Start with a short steady leg so the flight opens trimmed.
        let mut segments = vec![Segment {
            start: 0.0,
            base: c,
            excitation: None,
        }];
        let mut t = rng.random_range(20.0..40.0);
        // Excitations visit the four axes in turn, starting at a random one.
        let mut next_axis = rng.random_range(0..4u32);
        while t < duration {
            c.throttle_hold = None;
            c.bank_limit = 10f64.to_radians();
            let mut excitation = None;
            let pick = rng.random_range(0..100u32);
            let length = match pick {
                // Cruise leg with a small heading correction.
                0..10 => {
                    c.heading += rng.random_range(-20f64..20.0).to_radians();
                    rng.random_range(40.0..120.0)
                }
                // Speed change (the speed loop moves the throttle).
                10..20 => {
                    c.speed = rng.random_range(SPEED_RANGE.0..SPEED_RANGE.1);
                    rng.random_range(50.0..110.0)
                }
                // Climb or descent to a new cruise altitude.
                20..35 => {
                    let (lo, hi) = start.altitude_band;
                    let step = rng.random_range(100.0..400.0);
                    let up =
                        c.altitude + step <= hi && (c.altitude - step < lo || rng.random_bool(0.5));
                    let target = if up {
                        c.altitude + step
                    } else {
                        c.altitude - step
                    };
                    let climbing = target > c.altitude;
                    c.climb_rate = if climbing {
                        c.speed = rng.random_range(CLIMB_SPEED.0..CLIMB_SPEED.1);
                        rng.random_range(CLIMB_RATE.0..CLIMB_RATE.1)
                    } else {
                        rng.random_range(DESCENT_RATE.0..DESCENT_RATE.1)
                    };
                    let dh = (target - c.altitude).abs();
                    c.altitude = target;
                    dh / c.climb_rate + rng.random_range(25.0..45.0)
                }
                // Coordinated turn, either way.
                35..55 => {
                    let bank = rng.random_range(15f64..35.0).to_radians();
                    let change = rng.random_range(60f64..360.0).to_radians();
                    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    c.heading += sign * change;
                    c.bank_limit = bank;
                    let rate = G0 * bank.ptan() / c.speed;
                    change / rate + rng.random_range(15.0..30.0)
                }
                // Open-loop throttle change; the speed floats, altitude is held.
                55..60 => {
                    c.throttle_hold = Some(rng.random_range(0.3..1.0));
                    rng.random_range(30.0..70.0)
                }
                // Pitch-trim change, absorbed by the pitch loop.
                60..66 => {
                    c.trim_tab = rng.random_range(-5f64..5.0).to_radians();
                    rng.random_range(20.0..40.0)
                }
                // 3-2-1-1 or doublet on one axis.
                _ => {
                    let shape = if rng.random_bool(0.5) {
                        Shape::ThreeTwoOneOne
                    } else {
                        Shape::Doublet
                    };
                    next_axis = (next_axis + 1) % 4;
                    let (axis, amp, unit) = match next_axis {
                        0 => (
                            Axis::Aileron,
                            rng.random_range(1f64..2.5).to_radians(),
                            rng.random_range(0.3..0.5),
                        ),
                        1 => (
                            Axis::Rudder,
                            rng.random_range(2f64..5.0).to_radians(),
                            rng.random_range(0.4..0.9),
                        ),
                        2 => (
                            Axis::Stabilator,
                            rng.random_range(0.8f64..2.0).to_radians(),
                            rng.random_range(0.3..0.6),
                        ),
                        _ => (
                            Axis::Throttle,
                            rng.random_range(0.1..0.25),
                            rng.random_range(1.5..3.0),
                        ),
                    };
                    let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    excitation = Some(Excitation {
                        axis,
                        shape,
                        amplitude: sign * amp,
                        unit,
                    });
                    LEAD_IN + shape.units() * unit + rng.random_range(12.0..20.0)
                }
            };
            segments.push(Segment {
                start: t,
                base: c,
                excitation,
            });
            t += length;
        }
        Self {
            segments,
            cursor: 0,
        }
    }

    /// Commands at time `t` (s). Calls must come with non-decreasing `t`.
    pub fn commands(&mut self, t: f64) -> Commands {
        while self.cursor + 1 < self.segments.len() && self.segments[self.cursor + 1].start <= t {
            self.cursor += 1;
        }
        let seg = &self.segments[self.cursor];
        let mut c = seg.base;
        c.excitation = seg.excitation.and_then(|e| {
            let tau = (t - seg.start - LEAD_IN) / e.unit;
            (tau >= 0.0 && tau < e.shape.units() + 1.0)
                .then(|| (e.axis, e.amplitude * e.shape.value(tau)))
        });
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream};

    #[test]
    fn three_two_one_one_has_the_right_pulses() {
        let s = Shape::ThreeTwoOneOne;
        assert_eq!(s.units(), 7.0);
        let v: Vec<f64> = (0..8).map(|i| s.value(i as f64 + 0.5)).collect();
        assert_eq!(v, [1.0, 1.0, 1.0, -1.0, -1.0, 1.0, -1.0, 0.0]);
    }

    #[test]
    fn schedule_is_rich_in_manoeuvres() {
        let start = Start {
            speed: 50.0,
            altitude: 1500.0,
            heading: 0.0,
            trim_tab: 0.0,
            altitude_band: (1000.0, 2500.0),
        };
        let (mut left, mut right) = (0, 0);
        for seed in 0..10 {
            let mut rng = stream(seed, 0, Stream::Schedule);
            let mut s = Schedule::generate(&mut rng, &start, 1800.0);
            let (mut excited, mut alt_changes) = ([false; 4], 0);
            let mut prev = s.commands(0.0);
            let mut t = 0.0;
            while t < 1800.0 {
                let c = s.commands(t);
                right += usize::from(c.heading > prev.heading + 0.9);
                left += usize::from(c.heading < prev.heading - 0.9);
                alt_changes += usize::from(c.altitude != prev.altitude);
                assert!((1000.0..=2500.0).contains(&c.altitude));
                if let Some((a, _)) = c.excitation {
                    excited[a as usize] = true;
                }
                prev = c;
                t += 0.1;
            }
            assert!(
                alt_changes >= 2,
                "seed {seed}: {alt_changes} altitude changes"
            );
            assert!(excited.iter().all(|&e| e), "seed {seed}: {excited:?}");
            assert!(
                s.segments.len() > 20,
                "seed {seed}: {} segments",
                s.segments.len()
            );
        }
        // Turns both ways, in similar numbers.
        assert!(
            left >= 10 && right >= 10,
            "turns left {left}, right {right}"
        );
    }
}
