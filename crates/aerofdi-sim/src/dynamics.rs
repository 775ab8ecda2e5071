//! Rigid-body six-degree-of-freedom equations of motion over a flat, non-rotating
//! Earth (B. L. Stevens, F. L. Lewis & E. N. Johnson, *Aircraft Control and
//! Simulation*, 3rd ed., Wiley 2016, §1.7), with a quaternion attitude, the propeller
//! shaft speed as a state and its gyroscopic coupling, integrated by classical
//! fixed-step fourth-order Runge–Kutta.

use crate::aero::{self, AirState, IXX, IYY, IZZ, MASS, Surfaces};
use crate::atmosphere::{Atmosphere, G0};
use crate::engine::{self, PROP_INERTIA};
use crate::pmath::Portable;

/// Number of state variables.
const N: usize = 14;
// Indices into the state vector.
const PN: usize = 0; // north, east, down position (m): 0..3
const U: usize = 3; // body-axis inertial velocity u, v, w (m/s): 3..6
const Q0: usize = 6; // attitude quaternion body→NED, scalar first: 6..10
const P: usize = 10; // body rates p, q, r (rad/s): 10..13
const OMEGA: usize = 13; // propeller shaft speed (rad/s)

/// The aircraft state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct State(pub [f64; N]);

/// Everything held constant over one integration step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Inputs {
    pub surfaces: Surfaces,
    /// Throttle fraction 0–1.
    pub throttle: f64,
    /// Steady wind, NED, m/s (velocity of the air mass).
    pub wind_ned: [f64; 3],
    /// Turbulence velocity in body axes, m/s.
    pub gust_body: [f64; 3],
    pub atmosphere: Atmosphere,
}

/// The state derivative and the derived quantities sensors need.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Evaluation {
    pub derivative: State,
    pub air: AirState,
    /// Specific force (non-gravitational acceleration) in body axes, m/s².
    pub specific_force: [f64; 3],
}

impl State {
    /// Wings-level state at NED position `pos` with body velocity `vel`, pitch `theta`,
    /// heading `psi`, roll `phi`, zero rates and shaft speed `omega`.
    pub fn new(pos: [f64; 3], vel: [f64; 3], euler: [f64; 3], omega: f64) -> Self {
        let (sr, cr) = (0.5 * euler[0]).psin_cos();
        let (sp, cp) = (0.5 * euler[1]).psin_cos();
        let (sy, cy) = (0.5 * euler[2]).psin_cos();
        let mut x = [0.0; N];
        x[PN..PN + 3].copy_from_slice(&pos);
        x[U..U + 3].copy_from_slice(&vel);
        x[Q0] = cr * cp * cy + sr * sp * sy;
        x[Q0 + 1] = sr * cp * cy - cr * sp * sy;
        x[Q0 + 2] = cr * sp * cy + sr * cp * sy;
        x[Q0 + 3] = cr * cp * sy - sr * sp * cy;
        x[OMEGA] = omega;
        Self(x)
    }
    pub fn position(&self) -> [f64; 3] {
        [self.0[PN], self.0[PN + 1], self.0[PN + 2]]
    }
    /// Altitude above mean sea level, m.
    pub fn altitude(&self) -> f64 {
        -self.0[PN + 2]
    }
    pub fn velocity_body(&self) -> [f64; 3] {
        [self.0[U], self.0[U + 1], self.0[U + 2]]
    }
    pub fn rates(&self) -> [f64; 3] {
        [self.0[P], self.0[P + 1], self.0[P + 2]]
    }
    pub fn prop_speed(&self) -> f64 {
        self.0[OMEGA]
    }
    fn quat(&self) -> [f64; 4] {
        [self.0[Q0], self.0[Q0 + 1], self.0[Q0 + 2], self.0[Q0 + 3]]
    }
    /// Direction-cosine matrix body → NED (rows: N, E, D).
    pub fn body_to_ned(&self) -> [[f64; 3]; 3] {
        let [a, b, c, d] = self.quat();
        [
            [
                a * a + b * b - c * c - d * d,
                2.0 * (b * c - a * d),
                2.0 * (b * d + a * c),
            ],
            [
                2.0 * (b * c + a * d),
                a * a - b * b + c * c - d * d,
                2.0 * (c * d - a * b),
            ],
            [
                2.0 * (b * d - a * c),
                2.0 * (c * d + a * b),
                a * a - b * b - c * c + d * d,
            ],
        ]
    }
    /// Euler angles (roll φ, pitch θ, yaw ψ ∈ (−π, π]), rad, 3-2-1 sequence.
    pub fn euler(&self) -> [f64; 3] {
        let m = self.body_to_ned();
        [
            m[2][1].patan2(m[2][2]),
            (-m[2][0]).clamp(-1.0, 1.0).pasin(),
            m[1][0].patan2(m[0][0]),
        ]
    }
    /// Inertial velocity in NED, m/s.
    pub fn velocity_ned(&self) -> [f64; 3] {
        mat_vec(&self.body_to_ned(), &self.velocity_body())
    }
    /// Air-relative velocity in body axes, m/s.
    pub fn air_velocity_body(&self, wind_ned: [f64; 3], gust_body: [f64; 3]) -> [f64; 3] {
        let w = mat_t_vec(&self.body_to_ned(), &wind_ned);
        let v = self.velocity_body();
        [
            v[0] - w[0] - gust_body[0],
            v[1] - w[1] - gust_body[1],
            v[2] - w[2] - gust_body[2],
        ]
    }
    /// Whether every state variable is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
    fn axpy(&self, h: f64, d: &State) -> State {
        let mut x = self.0;
        for (xi, di) in x.iter_mut().zip(d.0.iter()) {
            *xi += h * di;
        }
        State(x)
    }
}

pub(crate) fn mat_vec(m: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

pub(crate) fn mat_t_vec(m: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// State derivative and derived quantities.
pub(crate) fn evaluate(x: &State, inp: &Inputs) -> Evaluation {
    let c = x.body_to_ned();
    let rho = inp.atmosphere.density(x.altitude());
    let air = AirState::from_body_velocity(x.air_velocity_body(inp.wind_ned, inp.gust_body), rho);
    let omega = x.rates();
    let (fa, ma) = aero::forces_moments(&air, omega, &inp.surfaces);
    let wp = x.prop_speed();
    let (thrust, q_prop) = engine::propeller(air.tas, wp, rho);
    let q_engine = engine::engine_torque(inp.throttle, wp, rho);

    let f = [(fa[0] + thrust) / MASS, fa[1] / MASS, fa[2] / MASS];
    let mut d = rigid_body(x, &c, f, ma, q_engine);
    d.0[OMEGA] = (q_engine - q_prop) / PROP_INERTIA;
    Evaluation {
        derivative: d,
        air,
        specific_force: f,
    }
}

/// Rigid-body part of the derivative (all but the shaft speed) for specific force `f`
/// (m/s², body), external moment `ma` (N m, body) and engine torque `q_engine` (N m).
fn rigid_body(x: &State, c: &[[f64; 3]; 3], f: [f64; 3], ma: [f64; 3], q_engine: f64) -> State {
    let g = mat_t_vec(c, &[0.0, 0.0, G0]);
    let v = x.velocity_body();
    let [p, q, r] = x.rates();
    let wp = x.prop_speed();
    let mut d = [0.0; N];
    // Translational kinematics and dynamics.
    d[PN..PN + 3].copy_from_slice(&mat_vec(c, &v));
    d[U] = r * v[1] - q * v[2] + f[0] + g[0];
    d[U + 1] = p * v[2] - r * v[0] + f[1] + g[1];
    d[U + 2] = q * v[0] - p * v[1] + f[2] + g[2];
    // Quaternion kinematics, q̇ = ½ q ⊗ (0, ω).
    let [a, b, cq, dq] = x.quat();
    d[Q0] = 0.5 * (-b * p - cq * q - dq * r);
    d[Q0 + 1] = 0.5 * (a * p + cq * r - dq * q);
    d[Q0 + 2] = 0.5 * (a * q + dq * p - b * r);
    d[Q0 + 3] = 0.5 * (a * r + b * q - cq * p);
    // Rotational dynamics of airframe + rotor: I ω̇ = M_aero − Q_engine x̂ − ω × (I ω + h_rotor);
    // the engine's reaction torque rolls the airframe against the propeller's rotation.
    let h = [IXX * p + PROP_INERTIA * wp, IYY * q, IZZ * r];
    d[P] = (ma[0] - q_engine - (q * h[2] - r * h[1])) / IXX;
    d[P + 1] = (ma[1] - (r * h[0] - p * h[2])) / IYY;
    d[P + 2] = (ma[2] - (p * h[1] - q * h[0])) / IZZ;
    State(d)
}

/// One classical RK4 step of length `dt` of the full aircraft model.
pub(crate) fn rk4_step(x: &State, inp: &Inputs, dt: f64) -> State {
    rk4(x, dt, |s| evaluate(s, inp).derivative)
}

/// Classical RK4 step for derivative `f`, followed by quaternion re-normalisation.
fn rk4(x: &State, dt: f64, f: impl Fn(&State) -> State) -> State {
    let k1 = f(x);
    let k2 = f(&x.axpy(0.5 * dt, &k1));
    let k3 = f(&x.axpy(0.5 * dt, &k2));
    let k4 = f(&x.axpy(dt, &k3));
    let mut out = x.0;
    for (i, o) in out.iter_mut().enumerate() {
        *o += dt / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
    }
    let norm = out[Q0..Q0 + 4].iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 {
        out[Q0..Q0 + 4].iter_mut().for_each(|v| *v /= norm);
    }
    State(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip_and_orthonormal_dcm() {
        let e = [0.3, -0.2, 2.5];
        let s = State::new([0.0; 3], [50.0, 0.0, 0.0], e, 200.0);
        let back = s.euler();
        for i in 0..3 {
            assert!((back[i] - e[i]).abs() < 1e-12);
        }
        let m = s.body_to_ned();
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| m[i][k] * m[j][k]).sum();
                assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn torque_free_rotation_conserves_angular_momentum_and_energy() {
        // No external moment and no specific force: a free-falling, tumbling body with a
        // spinning rotor. |H| and the rotational kinetic energy are invariants.
        let mut s = State::new([0.0; 3], [10.0, 0.0, 0.0], [0.1, 0.2, 0.3], 150.0);
        s.0[P] = 0.2;
        s.0[P + 1] = 0.5;
        s.0[P + 2] = -0.1;
        let f = |s: &State| rigid_body(s, &s.body_to_ned(), [0.0; 3], [0.0; 3], 0.0);
        let inv = |s: &State| {
            let w = s.rates();
            let h = [
                IXX * w[0] + PROP_INERTIA * s.prop_speed(),
                IYY * w[1],
                IZZ * w[2],
            ];
            let e = IXX * w[0] * w[0] + IYY * w[1] * w[1] + IZZ * w[2] * w[2];
            ((h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt(), e)
        };
        let (h0, e0) = inv(&s);
        for _ in 0..1000 {
            s = rk4(&s, 0.01, f);
        }
        let (h1, e1) = inv(&s);
        assert!((h1 - h0).abs() / h0 < 1e-8, "|H| {h0} -> {h1}");
        assert!((e1 - e0).abs() / e0 < 1e-8, "E {e0} -> {e1}");
        // Free fall for 10 s: vertical inertial speed g t, horizontal speed unchanged.
        let v = s.velocity_ned();
        let v0 = State::new([0.0; 3], [10.0, 0.0, 0.0], [0.1, 0.2, 0.3], 0.0).velocity_ned();
        assert!((v[2] - v0[2] - G0 * 10.0).abs() < 1e-6);
        assert!((v[0] - v0[0]).abs() < 1e-6 && (v[1] - v0[1]).abs() < 1e-6);
    }
}
