//! Steady, wings-level, constant-altitude trim by Newton's method.
//!
//! Unknowns: α, β, stabilator, aileron, rudder, throttle and propeller speed; the
//! equations: zero body accelerations (u̇, v̇, ẇ, ṗ, q̇, ṙ) and zero shaft acceleration.
//! With φ = 0 and θ = α the flight path is exactly level (γ = 0) for any β.

use crate::aero::Surfaces;
use crate::atmosphere::Atmosphere;
use crate::dynamics::{Inputs, State, evaluate, mat_t_vec};
use crate::error::SimError;
use crate::linalg::solve;
use crate::pmath::Portable;

/// A trimmed flight condition.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trim {
    pub state: State,
    pub surfaces: Surfaces,
    pub throttle: f64,
}

/// Requested trim condition.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TrimPoint {
    /// True air speed, m/s.
    pub tas: f64,
    /// Altitude above MSL, m.
    pub altitude: f64,
    /// Heading, rad.
    pub heading: f64,
    /// Pitch-trim tab deflection, rad.
    pub trim_tab: f64,
    /// North, east position, m.
    pub north_east: [f64; 2],
}

fn build(z: &[f64; 7], pt: &TrimPoint, wind_ned: [f64; 3], atm: Atmosphere) -> (State, Inputs) {
    let (alpha, beta) = (z[0], z[1]);
    let air = [
        pt.tas * alpha.pcos() * beta.pcos(),
        pt.tas * beta.psin(),
        pt.tas * alpha.psin() * beta.pcos(),
    ];
    let attitude = State::new([0.0; 3], [0.0; 3], [0.0, alpha, pt.heading], 0.0);
    let w = mat_t_vec(&attitude.body_to_ned(), &wind_ned);
    let pos = [pt.north_east[0], pt.north_east[1], -pt.altitude];
    let vel = [air[0] + w[0], air[1] + w[1], air[2] + w[2]];
    let state = State::new(pos, vel, [0.0, alpha, pt.heading], z[6]);
    let inputs = Inputs {
        surfaces: Surfaces {
            stabilator: z[2],
            aileron: z[3],
            rudder: z[4],
            trim_tab: pt.trim_tab,
        },
        throttle: z[5],
        wind_ned,
        gust_body: [0.0; 3],
        atmosphere: atm,
    };
    (state, inputs)
}

fn residual(z: &[f64; 7], pt: &TrimPoint, wind: [f64; 3], atm: Atmosphere) -> [f64; 7] {
    let (s, i) = build(z, pt, wind, atm);
    let d = evaluate(&s, &i).derivative.0;
    // u̇ v̇ ẇ, ṗ q̇ ṙ, ω̇ (indices of `dynamics`).
    [d[3], d[4], d[5], d[10], d[11], d[12], d[13]]
}

/// Trims the aircraft at `pt` in steady wind `wind_ned` (no turbulence).
pub(crate) fn trim(pt: &TrimPoint, wind_ned: [f64; 3], atm: Atmosphere) -> Result<Trim, SimError> {
    let fail = || SimError::TrimFailed {
        speed_mps: pt.tas,
        altitude_m: pt.altitude,
    };
    if !(pt.tas.is_finite() && pt.altitude.is_finite() && pt.tas > 0.0) {
        return Err(fail());
    }
    let mut z = [0.03, 0.0, 0.0, 0.0, 0.0, 0.6, 220.0];
    let steps = [1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4];
    for _ in 0..50 {
        let r = residual(&z, pt, wind_ned, atm);
        if r.iter().all(|v| v.abs() < 1e-10) {
            let (state, inputs) = build(&z, pt, wind_ned, atm);
            let sane = (0.0..=1.0).contains(&z[5])
                && z[0].abs() < crate::aero::ALPHA_STALL * 0.8
                && z[2].abs() < 0.3;
            return if sane {
                Ok(Trim {
                    state,
                    surfaces: inputs.surfaces,
                    throttle: z[5],
                })
            } else {
                Err(fail())
            };
        }
        let mut jac = vec![vec![0.0; 7]; 7];
        for j in 0..7 {
            let mut zp = z;
            zp[j] += steps[j];
            let rp = residual(&zp, pt, wind_ned, atm);
            for i in 0..7 {
                jac[i][j] = (rp[i] - r[i]) / steps[j];
            }
        }
        let dz = solve(jac, r.iter().map(|v| -v).collect()).ok_or_else(fail)?;
        for j in 0..7 {
            z[j] += dz[j];
        }
        if !z.iter().all(|v| v.is_finite()) {
            return Err(fail());
        }
    }
    Err(fail())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::G0;
    use crate::dynamics::rk4_step;

    fn still() -> Atmosphere {
        Atmosphere {
            isa_deviation_k: 0.0,
        }
    }

    #[test]
    fn trim_is_an_equilibrium_with_plausible_controls() {
        let pt = TrimPoint {
            tas: 52.0,
            altitude: 1200.0,
            heading: 0.7,
            trim_tab: 0.0,
            north_east: [0.0, 0.0],
        };
        let t = trim(&pt, [3.0, -4.0, 0.0], still()).expect("cruise trims");
        let e = evaluate(
            &t.state,
            &Inputs {
                surfaces: t.surfaces,
                throttle: t.throttle,
                wind_ned: [3.0, -4.0, 0.0],
                gust_body: [0.0; 3],
                atmosphere: still(),
            },
        );
        assert!((e.air.tas - 52.0).abs() < 1e-9);
        assert!(e.derivative.0[2].abs() < 1e-9, "level");
        // Level flight: specific force magnitude equals g.
        let f = e.specific_force;
        let fm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((fm - G0).abs() < 1e-6);
        assert!((0.3..0.95).contains(&t.throttle), "throttle {}", t.throttle);
        let rpm = crate::engine::engine_rpm(t.state.prop_speed());
        assert!((4300.0..5700.0).contains(&rpm), "rpm {rpm}");
        assert!(t.surfaces.stabilator.abs() < 0.1);
        // Propeller torque needs a little aileron and rudder.
        assert!(t.surfaces.aileron.abs() < 0.05 && t.surfaces.rudder.abs() < 0.05);
    }

    #[test]
    fn trimmed_level_flight_stays_level_for_60_s_in_still_air() {
        let pt = TrimPoint {
            tas: 50.0,
            altitude: 1000.0,
            heading: 0.0,
            trim_tab: 0.0,
            north_east: [0.0, 0.0],
        };
        let t = trim(&pt, [0.0; 3], still()).expect("trim");
        let inp = Inputs {
            surfaces: t.surfaces,
            throttle: t.throttle,
            wind_ned: [0.0; 3],
            gust_body: [0.0; 3],
            atmosphere: still(),
        };
        let mut s = t.state;
        let mut max_dh: f64 = 0.0;
        let mut max_dv: f64 = 0.0;
        let mut max_att: f64 = 0.0;
        let e0 = s.euler();
        for _ in 0..6000 {
            s = rk4_step(&s, &inp, 0.01);
            let air = evaluate(&s, &inp).air;
            max_dh = max_dh.max((s.altitude() - 1000.0).abs());
            max_dv = max_dv.max((air.tas - 50.0).abs());
            let e = s.euler();
            max_att = max_att.max((e[0] - e0[0]).abs()).max((e[1] - e0[1]).abs());
        }
        println!(
            "60 s hands-off: |Δh| ≤ {max_dh:.2e} m, |ΔV| ≤ {max_dv:.2e} m/s, |Δφ|,|Δθ| ≤ {max_att:.2e} rad"
        );
        // Bounds: altitude within 0.5 m, speed within 0.05 m/s, attitude within 0.1°.
        assert!(max_dh < 0.5, "altitude drift {max_dh} m");
        assert!(max_dv < 0.05, "speed drift {max_dv} m/s");
        assert!(
            max_att < 0.1f64.to_radians(),
            "attitude drift {max_att} rad"
        );
    }
}

#[cfg(test)]
mod phugoid {
    use super::*;
    use crate::atmosphere::G0;
    use crate::dynamics::rk4_step;

    #[test]
    fn perturbed_trim_shows_a_bounded_phugoid_with_lanchester_period() {
        let atm = Atmosphere {
            isa_deviation_k: 0.0,
        };
        let v0 = 50.0;
        let pt = TrimPoint {
            tas: v0,
            altitude: 1000.0,
            heading: 0.0,
            trim_tab: 0.0,
            north_east: [0.0, 0.0],
        };
        let t = trim(&pt, [0.0; 3], atm).expect("trim");
        let inp = Inputs {
            surfaces: t.surfaces,
            throttle: t.throttle,
            wind_ned: [0.0; 3],
            gust_body: [0.0; 3],
            atmosphere: atm,
        };
        // +1 m/s forward speed, controls fixed: the phugoid trades speed and height.
        let mut s = t.state;
        s.0[3] += 1.0;
        let mut crossings = Vec::new();
        let (mut prev, mut max_dh, mut early, mut late) = (1.0, 0.0f64, 0.0f64, 0.0f64);
        for k in 1..=12_000 {
            s = rk4_step(&s, &inp, 0.01);
            let dv = evaluate(&s, &inp).air.tas - v0;
            if prev < 0.0 && dv >= 0.0 {
                crossings.push(k as f64 * 0.01);
            }
            prev = dv;
            max_dh = max_dh.max((s.altitude() - 1000.0).abs());
            if k <= 4000 {
                early = early.max(dv.abs());
            } else if k > 8000 {
                late = late.max(dv.abs());
            }
        }
        // Energy bound: 1 m/s at 50 m/s is worth v Δv / g ≈ 5 m of height.
        assert!(early < 1.5 && max_dh < 10.0, "Δv {early}, Δh {max_dh}");
        // Lanchester's phugoid period T = π √2 V / g (22.7 s at 50 m/s) neglects the
        // pitch-moment coupling and the propeller's thrust change with speed, both of
        // which lengthen the period: we require 1.0–1.7 times it, and a damped mode.
        assert!(crossings.len() >= 3, "phugoid oscillates: {crossings:?}");
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let lanchester = std::f64::consts::PI * 2f64.sqrt() * v0 / G0;
        println!(
            "phugoid period {period:.1} s (Lanchester {lanchester:.1} s), max |Δh| {max_dh:.2} m, |Δv| {early:.2} → {late:.2} m/s"
        );
        assert!(
            (1.0..1.7).contains(&(period / lanchester)),
            "period {period}"
        );
        assert!(late < 0.8 * early, "phugoid damped: {early} → {late}");
    }
}
