//! Airframe data and aerodynamic forces and moments.
//!
//! Geometry and mass are those of the Tecnam P92 Echo class (span 9.6 m, wing area
//! 13.2 m², mean chord 1.40 m, ≈ 600 kg). The non-dimensional stability and control
//! derivatives are the published light-aircraft set of J. Roskam, *Airplane Flight
//! Dynamics and Automatic Flight Controls, Part I* (DARcorporation, 1995), Appendix B,
//! Airplane A (Cessna 182, cruise), a high-wing single-engine aircraft of the same
//! class; they are scaled to the P92 by using its own reference geometry (S, b, c̄).
//! Two modelling choices follow R. W. Beard & T. W. McLain, *Small Unmanned Aircraft*
//! (Princeton, 2012), §4.4: the stall nonlinearity of C_L (a sigmoid blend from the
//! linear lift curve to flat-plate lift beyond α₀ = 15°) and the quadratic drag polar
//! C_D = C_D0 + C_L²/(π e A). The inertias are the Cessna 172/182 values scaled by
//! mass × length² to the P92 (an estimate, no published P92 inertias exist).
//! Conventions: body axes x forward, y right, z down; positive aileron rolls right,
//! positive rudder yaws left, positive stabilator (trailing edge down) pitches down.

use crate::pmath::Portable;

/// Mass, kg.
pub(crate) const MASS: f64 = 600.0;
/// Wing reference area, m².
pub(crate) const S: f64 = 13.2;
/// Wing span, m.
pub(crate) const B: f64 = 9.6;
/// Mean aerodynamic chord, m.
pub(crate) const C: f64 = 1.40;
/// Roll, pitch and yaw moments of inertia, kg m² (product I_xz neglected, as in Roskam's set).
pub(crate) const IXX: f64 = 560.0;
pub(crate) const IYY: f64 = 800.0;
pub(crate) const IZZ: f64 = 1170.0;

/// Oswald efficiency factor (typical strut-braced high wing).
const OSWALD: f64 = 0.75;
/// Zero-lift drag coefficient.
const CD0: f64 = 0.027;
/// Lift coefficient at α = 0 (cambered section plus wing incidence).
const CL0: f64 = 0.20;
/// Lift-curve slope, 1/rad.
const CL_ALPHA: f64 = 4.41;
/// Centre (17°) and sharpness (1/rad) of the sigmoid lift blend; with them C_L peaks at
/// C_L,max ≈ 1.29 at [`ALPHA_STALL`].
const ALPHA_BLEND: f64 = 17.0 * std::f64::consts::PI / 180.0;
const STALL_SHARPNESS: f64 = 80.0;
/// Stall angle of attack (the α of C_L,max), rad.
pub(crate) const ALPHA_STALL: f64 = 14.8 * std::f64::consts::PI / 180.0;
const CL_Q: f64 = 3.9;
const CL_DE: f64 = 0.43;
const CM0: f64 = 0.02;
const CM_ALPHA: f64 = -0.613;
/// Pitch damping C_mq + C_mα̇ (the α̇ derivative is lumped into q, a standard
/// quasi-steady approximation that keeps the short-period damping).
const CM_Q: f64 = -12.4 - 7.27;
const CM_DE: f64 = -1.122;
/// Pitch-trim tab effectiveness, 1/rad (a tab on the stabilator trailing edge; about
/// 13 % of the surface's own effectiveness).
const CM_DT: f64 = -0.15;
const CY_BETA: f64 = -0.393;
const CY_P: f64 = -0.075;
const CY_R: f64 = 0.214;
const CY_DR: f64 = 0.187;
const CL_BETA: f64 = -0.0923;
const CL_P: f64 = -0.484;
const CL_R: f64 = 0.0798;
const CL_DA: f64 = 0.229;
const CL_DR: f64 = 0.0147;
const CN_BETA: f64 = 0.0587;
const CN_P: f64 = -0.0278;
const CN_R: f64 = -0.0937;
const CN_DA: f64 = -0.0216;
const CN_DR: f64 = -0.0645;

/// Control-surface deflections, rad.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Surfaces {
    pub aileron: f64,
    pub rudder: f64,
    pub stabilator: f64,
    pub trim_tab: f64,
}

/// Air-relative flight condition at the centre of gravity.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AirState {
    /// True air speed, m/s.
    pub tas: f64,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Angle of sideslip, rad.
    pub beta: f64,
    /// Air density, kg/m³.
    pub rho: f64,
}

impl AirState {
    /// Air data from the air-relative velocity in body axes.
    pub fn from_body_velocity(v: [f64; 3], rho: f64) -> Self {
        let tas = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let alpha = v[2].patan2(v[0]);
        let beta = if tas > 0.0 {
            (v[1] / tas).clamp(-1.0, 1.0).pasin()
        } else {
            0.0
        };
        Self {
            tas,
            alpha,
            beta,
            rho,
        }
    }
}

/// Static lift coefficient: linear below stall, blended to flat-plate lift
/// 2 sin²α cos α above it (Beard & McLain eq. 4.9).
pub(crate) fn lift_coefficient(alpha: f64) -> f64 {
    let m = STALL_SHARPNESS;
    let a0 = ALPHA_BLEND;
    let e1 = (-m * (alpha - a0)).pexp();
    let e2 = (m * (alpha + a0)).pexp();
    let sigma = (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2));
    let linear = CL0 + CL_ALPHA * alpha;
    let plate = 2.0 * alpha.signum() * alpha.psin() * alpha.psin() * alpha.pcos();
    (1.0 - sigma) * linear + sigma * plate
}

/// Aerodynamic force (N) and moment (N m) in body axes about the CG, given air data,
/// body rates `omega` = (p, q, r) in rad/s and the surface deflections.
pub(crate) fn forces_moments(
    air: &AirState,
    omega: [f64; 3],
    s: &Surfaces,
) -> ([f64; 3], [f64; 3]) {
    let v = air.tas.max(1.0);
    let qbar = 0.5 * air.rho * air.tas * air.tas;
    let (p, q, r) = (omega[0], omega[1], omega[2]);
    let ph = p * B / (2.0 * v);
    let qh = q * C / (2.0 * v);
    let rh = r * B / (2.0 * v);
    let (a, be) = (air.alpha, air.beta);

    let cl = lift_coefficient(a) + CL_Q * qh + CL_DE * s.stabilator;
    let k = 1.0 / (std::f64::consts::PI * OSWALD * B * B / S);
    let cd = CD0 + k * cl * cl;
    let cy = CY_BETA * be + CY_P * ph + CY_R * rh + CY_DR * s.rudder;
    let c_roll = CL_BETA * be + CL_P * ph + CL_R * rh + CL_DA * s.aileron + CL_DR * s.rudder;
    let c_pitch = CM0 + CM_ALPHA * a + CM_Q * qh + CM_DE * s.stabilator + CM_DT * s.trim_tab;
    let c_yaw = CN_BETA * be + CN_P * ph + CN_R * rh + CN_DA * s.aileron + CN_DR * s.rudder;

    let (sa, ca) = a.psin_cos();
    let force = [
        qbar * S * (-cd * ca + cl * sa),
        qbar * S * cy,
        qbar * S * (-cd * sa - cl * ca),
    ];
    let moment = [
        qbar * S * B * c_roll,
        qbar * S * C * c_pitch,
        qbar * S * B * c_yaw,
    ];
    (force, moment)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lift_is_linear_below_stall_and_breaks_above() {
        let d = std::f64::consts::PI / 180.0;
        let slope = (lift_coefficient(4.0 * d) - lift_coefficient(2.0 * d)) / (2.0 * d);
        assert!((slope - CL_ALPHA).abs() < 0.01, "slope {slope}");
        let (cl_max, at) = (0..3000)
            .map(|i| (lift_coefficient(i as f64 * 0.01 * d), i as f64 * 0.01 * d))
            .fold((f64::MIN, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        // C_L,max of a clean light-aircraft wing: about 1.2–1.5, reached at ALPHA_STALL.
        assert!((1.2..1.6).contains(&cl_max), "CLmax {cl_max}");
        assert!((at - ALPHA_STALL).abs() < 0.1 * d, "stall at {at}");
        assert!(lift_coefficient(25.0 * d) < cl_max - 0.2);
    }

    #[test]
    fn derivatives_give_stable_modes() {
        // Static stability: restoring pitch moment with α, weathercock stability with β,
        // dihedral effect (roll away from sideslip), and damping in all three axes.
        let air = AirState {
            tas: 50.0,
            alpha: 0.05,
            beta: 0.0,
            rho: 1.1,
        };
        let s = Surfaces::default();
        let (_, m0) = forces_moments(&air, [0.0; 3], &s);
        let (_, m1) = forces_moments(&AirState { alpha: 0.06, ..air }, [0.0; 3], &s);
        assert!(m1[1] < m0[1]);
        let (_, mb) = forces_moments(&AirState { beta: 0.02, ..air }, [0.0; 3], &s);
        assert!(mb[2] > m0[2] && mb[0] < m0[0]);
        let (_, mr) = forces_moments(&air, [0.1, 0.1, 0.1], &s);
        assert!(mr[0] < m0[0] && mr[1] < m0[1] && mr[2] < m0[2]);
    }
}
