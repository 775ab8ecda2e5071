//! Sensor models for the 14 measured signals and the 6 recorded inputs (Table 2).
//!
//! Grades are those of small-aircraft air-data booms, MEMS AHRS/IMUs, a laser
//! altimeter and a GPS receiver: white noise, quantisation, per-flight biases on
//! gyros and accelerometers, and for the vanes a mounting misalignment plus
//! upwash/sidewash gain. The air-data boom sits ahead of the left wing, so the vanes
//! also see the rotation-induced flow ω × r. The laser altimeter reports the height
//! above the terrain directly below (attitude-compensated by the unit); the GPS
//! altitude is updated at 1 Hz and held, with a slow, bounded random-walk
//! (Gauss–Markov, τ = 600 s) error, typical of uncorrected GPS vertical error.
//! Accelerometer sign convention: nx = f_x/g (forward), ny = f_y/g (right) and
//! nz = −f_z/g (up), f the specific force in body axes, so nz ≈ +1 in level flight.

use crate::aero::AirState;
use crate::atmosphere::G0;
use crate::pmath::Portable;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Position of the air-data boom's vanes and pitot relative to the CG, body axes, m.
const BOOM: [f64; 3] = [1.2, -3.0, -1.0];
/// Vane upwash and sidewash gains and mounting misalignments (deg).
const UPWASH: f64 = 1.12;
const SIDEWASH: f64 = 1.04;
const ALPHA_MISALIGN_DEG: f64 = 0.8;
const BETA_MISALIGN_DEG: f64 = -0.4;
/// GPS vertical error: update period (s), Gauss–Markov time constant (s) and
/// standard deviation (m), and white noise per fix (m).
const GPS_PERIOD: f64 = 1.0;
const GPS_TAU: f64 = 600.0;
const GPS_WALK_SIGMA: f64 = 2.5;
const GPS_NOISE: f64 = 0.8;

/// Noise standard deviation and quantisation step of each recorded column
/// (in the column's output unit), in `flight::COLUMNS` order after `time_s`.
pub(crate) const GRADE: [(f64, f64); 20] = [
    (0.05, 0.01),    // alpha, deg
    (0.10, 0.01),    // beta, deg
    (0.15, 0.01),    // tas, m/s
    (0.10, 0.01),    // phi, deg
    (0.10, 0.01),    // theta, deg
    (0.25, 0.01),    // psi, deg
    (0.05, 0.01),    // p, deg/s
    (0.05, 0.01),    // q, deg/s
    (0.05, 0.01),    // r, deg/s
    (0.003, 0.0005), // nx, g
    (0.003, 0.0005), // ny, g
    (0.003, 0.0005), // nz, g
    (0.30, 0.1),     // zlaser, m
    (0.0, 0.1),      // zgps, m (its error is the held GPS fix error)
    (0.03, 0.01),    // aileron, deg
    (0.03, 0.01),    // rudder, deg
    (0.05, 0.1),     // thrust_lever, percent
    (0.01, 0.01),    // pitch_trim, deg
    (0.03, 0.01),    // stabilator, deg
    (5.0, 1.0),      // engine_rpm, rpm
];
/// Column of the thrust lever, whose reading is limited to its travel.
const THRUST_LEVER: usize = 16;
/// Per-flight bias standard deviations: gyros (deg/s) and accelerometers (g).
const GYRO_BIAS: f64 = 0.1;
const ACCEL_BIAS: f64 = 0.002;

/// The true quantities a sensor suite observes at one instant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Truth {
    /// Air-relative velocity at the CG in body axes, m/s.
    pub air_body: [f64; 3],
    /// Air data at the CG (for density only).
    pub air: AirState,
    /// Roll, pitch, unwrapped yaw, rad.
    pub euler: [f64; 3],
    /// Body rates, rad/s.
    pub rates: [f64; 3],
    /// Specific force in body axes, m/s².
    pub specific_force: [f64; 3],
    /// Height of the CG above the terrain directly below, m.
    pub height_agl: f64,
    /// Altitude above MSL, m.
    pub altitude: f64,
    /// Inputs: aileron, rudder (rad), throttle fraction, trim tab, stabilator (rad), engine rpm.
    pub inputs: [f64; 6],
}

/// Ideal (noise-free) load factors (nx, ny, nz) from the specific force, with the sign
/// convention of the module documentation.
pub(crate) fn load_factors(f: [f64; 3]) -> [f64; 3] {
    [f[0] / G0, f[1] / G0, -f[2] / G0]
}

/// Ideal readings in output units, `flight::COLUMNS` order after `time_s`.
pub(crate) fn ideal(t: &Truth) -> [f64; 20] {
    let w = t.rates;
    let v = t.air_body;
    // Local flow at the boom: v + ω × r.
    let local = [
        v[0] + w[1] * BOOM[2] - w[2] * BOOM[1],
        v[1] + w[2] * BOOM[0] - w[0] * BOOM[2],
        v[2] + w[0] * BOOM[1] - w[1] * BOOM[0],
    ];
    let boom = AirState::from_body_velocity(local, t.air.rho);
    let n = load_factors(t.specific_force);
    let d = f64::to_degrees;
    [
        UPWASH * d(boom.alpha) + ALPHA_MISALIGN_DEG,
        SIDEWASH * d(boom.beta) + BETA_MISALIGN_DEG,
        boom.tas,
        d(t.euler[0]),
        d(t.euler[1]),
        d(t.euler[2]),
        d(w[0]),
        d(w[1]),
        d(w[2]),
        n[0],
        n[1],
        n[2],
        t.height_agl,
        t.altitude,
        d(t.inputs[0]),
        d(t.inputs[1]),
        100.0 * t.inputs[2],
        d(t.inputs[3]),
        d(t.inputs[4]),
        t.inputs[5],
    ]
}

/// A flight's sensor suite: its biases and GPS error state.
#[derive(Clone, Debug)]
pub(crate) struct Suite {
    /// Additive per-flight bias in output units, per column.
    bias: [f64; 20],
    gps_walk: f64,
    gps_fix_error: f64,
    next_fix: f64,
}

impl Suite {
    /// Draws per-flight gyro and accelerometer biases.
    pub fn new<R: Rng>(rng: &mut R) -> Self {
        let mut bias = [0.0; 20];
        for (i, b) in bias.iter_mut().enumerate() {
            let sigma = match i {
                6..=8 => GYRO_BIAS,
                9..=11 => ACCEL_BIAS,
                _ => 0.0,
            };
            let z: f64 = StandardNormal.sample(rng);
            *b = sigma * z;
        }
        let z: f64 = StandardNormal.sample(rng);
        Self {
            bias,
            gps_walk: GPS_WALK_SIGMA * z,
            gps_fix_error: 0.0,
            next_fix: 0.0,
        }
    }

    /// Measured values at time `time` (s, non-decreasing between calls).
    pub fn measure<R: Rng>(&mut self, time: f64, truth: &Truth, rng: &mut R) -> [f64; 20] {
        if time >= self.next_fix {
            let a = (-GPS_PERIOD / GPS_TAU).pexp();
            let z: f64 = StandardNormal.sample(rng);
            self.gps_walk = a * self.gps_walk + GPS_WALK_SIGMA * (1.0 - a * a).sqrt() * z;
            let z: f64 = StandardNormal.sample(rng);
            self.gps_fix_error = self.gps_walk + GPS_NOISE * z;
            self.next_fix += GPS_PERIOD;
        }
        let mut out = ideal(truth);
        for (i, v) in out.iter_mut().enumerate() {
            let (sigma, quantum) = GRADE[i];
            let z: f64 = StandardNormal.sample(rng);
            let gps = if i == 13 { self.gps_fix_error } else { 0.0 };
            *v = ((*v + self.bias[i] + gps + sigma * z) / quantum).round() * quantum;
            if i == THRUST_LEVER {
                // The lever transducer reads its travel, 0–100 %.
                *v = v.clamp(0.0, 100.0);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level_truth() -> Truth {
        let theta: f64 = 0.03;
        Truth {
            air_body: [50.0 * theta.pcos(), 0.0, 50.0 * theta.psin()],
            air: AirState {
                tas: 50.0,
                alpha: theta,
                beta: 0.0,
                rho: 1.1,
            },
            euler: [0.0, theta, 1.0],
            rates: [0.0; 3],
            specific_force: [G0 * theta.psin(), 0.0, -G0 * theta.pcos()],
            height_agl: 500.0,
            altitude: 900.0,
            inputs: [0.0, 0.0, 0.6, 0.0, 0.0, 5200.0],
        }
    }

    #[test]
    fn ideal_readings_follow_the_conventions() {
        let t = level_truth();
        let r = ideal(&t);
        assert!(
            (r[11] - 0.03f64.pcos()).abs() < 1e-12,
            "nz = cos θ in level flight"
        );
        assert!((r[9] - 0.03f64.psin()).abs() < 1e-12);
        assert!((r[2] - 50.0).abs() < 1e-12 && (r[12] - 500.0).abs() < 1e-12);
        assert!((r[0] - (UPWASH * 0.03f64.to_degrees() + ALPHA_MISALIGN_DEG)).abs() < 1e-9);
        // A pitch rate lowers the local angle of attack at a boom ahead of the CG.
        let pitching = Truth {
            rates: [0.0, 0.1, 0.0],
            ..t
        };
        assert!(ideal(&pitching)[0] < r[0]);
    }

    #[test]
    fn noise_bias_and_quantisation_have_the_stated_sizes() {
        let mut rng = crate::rng::stream(9, 0, crate::rng::Stream::Sensors);
        let mut suite = Suite::new(&mut rng);
        let t = level_truth();
        let ideal = ideal(&t);
        let n = 20_000;
        let mut sum = [0.0; 20];
        let mut sq = [0.0; 20];
        for k in 0..n {
            let m = suite.measure(k as f64 * 0.1, &t, &mut rng);
            for i in 0..20 {
                let q = GRADE[i].1;
                assert!(((m[i] / q).round() * q - m[i]).abs() < 1e-9 * q.max(1.0) + 1e-12);
                sum[i] += m[i] - ideal[i];
                sq[i] += (m[i] - ideal[i]).powi(2);
            }
        }
        for i in [0usize, 2, 6, 9, 12] {
            let mean = sum[i] / n as f64;
            let std = (sq[i] / n as f64 - mean * mean).sqrt();
            let (sigma, quantum) = GRADE[i];
            let expect = (sigma * sigma + quantum * quantum / 12.0).sqrt();
            assert!(
                (std - expect).abs() < 0.05 * expect,
                "column {i}: std {std} vs {expect}"
            );
            assert!((mean - suite.bias[i]).abs() < 5.0 * expect / (n as f64).sqrt() + quantum);
        }
    }
}
