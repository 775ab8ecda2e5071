//! Rotax 912 ULS engine with a two-blade fixed-pitch propeller.
//!
//! Engine: 73.5 kW at 5800 rpm with a 2.43:1 reduction gearbox (Rotax 912 ULS
//! operator's manual). Full-throttle indicated torque is a parabola peaking at
//! 5000 rpm, scaled by the throttle's manifold-pressure fraction and by the
//! Gagg–Ferrar altitude factor σ − (1 − σ)/7.55 (Gagg & Ferrar, NACA TN 483, 1934;
//! see S. Gudmundsson, *General Aviation Aircraft Design*, 2014, §7.2), minus a
//! friction torque growing with rpm.
//! Propeller: diameter 1.66 m with quadratic thrust and power coefficients
//! C_T(J), C_P(J) in the advance ratio J = V/(nD) (the form of Beard & McLain 2012,
//! 2nd ed. §4.3), fitted to give a peak efficiency of ≈ 0.76 at cruise J ≈ 0.9 and a
//! static full-throttle speed of ≈ 5000 engine rpm. The shaft speed is a state:
//! I_p ω̇ = Q_engine − Q_prop.

use crate::atmosphere::RHO0;
use std::f64::consts::PI;

/// Gearbox reduction ratio (engine : propeller).
pub(crate) const GEAR: f64 = 2.43;
/// Propeller diameter, m.
const DIAMETER: f64 = 1.66;
/// Rotational inertia of propeller plus engine, referred to the propeller shaft, kg m².
pub(crate) const PROP_INERTIA: f64 = 1.0;
/// Peak full-throttle indicated crankshaft torque at sea level, N m, and its rpm.
const TORQUE_PEAK: f64 = 128.0;
const RPM_PEAK: f64 = 5000.0;
/// Manifold-pressure fraction at closed throttle (idle air bleed).
const IDLE_FRACTION: f64 = 0.12;

/// Thrust (N) and absorbed shaft torque (N m) of the propeller at air speed `v`,
/// shaft speed `omega` (rad/s) and density `rho`.
pub(crate) fn propeller(v: f64, omega: f64, rho: f64) -> (f64, f64) {
    let n = (omega / (2.0 * PI)).max(1.0);
    let j = (v.max(0.0) / (n * DIAMETER)).min(2.0);
    let ct = 0.13 - 0.04 * j - 0.041 * j * j;
    let cp = 0.10 - 0.034 * j * j;
    let thrust = ct * rho * n * n * DIAMETER.powi(4);
    let power = cp * rho * n * n * n * DIAMETER.powi(5);
    (thrust, power / omega.max(1.0))
}

/// Engine torque delivered to the propeller shaft (N m) for throttle fraction
/// `throttle` ∈ [0, 1], shaft speed `omega` (rad/s) and density `rho`.
pub(crate) fn engine_torque(throttle: f64, omega: f64, rho: f64) -> f64 {
    let rpm = engine_rpm(omega);
    let x = rpm / RPM_PEAK - 1.0;
    let wot = TORQUE_PEAK * (1.0 - 0.5 * x * x).max(0.0);
    let sigma = rho / RHO0;
    let altitude_factor = sigma - (1.0 - sigma) / 7.55;
    let manifold = IDLE_FRACTION + (1.0 - IDLE_FRACTION) * throttle.clamp(0.0, 1.0);
    let friction = 3.0 + 0.0012 * rpm;
    (manifold * altitude_factor * wot - friction) * GEAR
}

/// Engine crankshaft speed (rpm) from the propeller shaft speed (rad/s).
pub(crate) fn engine_rpm(omega: f64) -> f64 {
    omega * GEAR * 60.0 / (2.0 * PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shaft speed where engine and propeller torques balance (bisection).
    fn balance(throttle: f64, v: f64, rho: f64) -> f64 {
        let (mut lo, mut hi) = (20.0, 400.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if engine_torque(throttle, mid, rho) > propeller(v, mid, rho).1 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    #[test]
    fn rated_power_and_static_rpm_are_those_of_a_rotax_912_uls() {
        let omega = 5800.0 / 60.0 * 2.0 * PI / GEAR;
        let p = engine_torque(1.0, omega, RHO0) * omega;
        assert!((65_000.0..78_000.0).contains(&p), "rated power {p}");
        let rpm = engine_rpm(balance(1.0, 0.0, RHO0));
        assert!((4600.0..5400.0).contains(&rpm), "static rpm {rpm}");
        // Fixed-pitch propeller: rpm rises with air speed and with throttle.
        assert!(engine_rpm(balance(1.0, 55.0, RHO0)) > rpm);
        assert!(balance(0.5, 50.0, RHO0) < balance(0.8, 50.0, RHO0));
    }

    #[test]
    fn propeller_efficiency_is_realistic_at_cruise() {
        let omega = balance(0.7, 55.0, 1.11);
        let (t, q) = propeller(55.0, omega, 1.11);
        let eta = t * 55.0 / (q * omega);
        assert!((0.65..0.8).contains(&eta), "efficiency {eta}");
    }
}
