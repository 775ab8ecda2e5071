//! The crate's own autopilot and control-surface servos.
//!
//! Classical cascaded loops (cf. Stevens, Lewis & Johnson 2016, ch. 4; Beard & McLain
//! 2012, ch. 6): heading → bank → aileron with roll-rate damping; a yaw damper with
//! turn-rate feed-forward and sideslip integral for coordination; altitude → climb
//! rate → pitch attitude → stabilator with pitch-rate damping; air speed → throttle.
//! Integrators are clamped to the actuator ranges and track the output while their
//! loop is bypassed, so re-engagement is bumpless. During an excitation manoeuvre
//! the loop of the excited axis is frozen and the test input is added to its
//! held output, as a flight-test engineer would fly a 3-2-1-1.

use crate::atmosphere::G0;
use crate::pmath::Portable;

/// Control axes that can be excited.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Axis {
    Aileron = 0,
    Rudder = 1,
    Stabilator = 2,
    Throttle = 3,
}

/// Actuator limits: aileron, rudder, stabilator (rad) and throttle fraction.
const LIMITS: [(f64, f64); 4] = [(-0.35, 0.35), (-0.44, 0.44), (-0.26, 0.26), (0.0, 1.0)];
/// Servo time constants, s (electromechanical autopilot servos; throttle servo slower).
const TAU: [f64; 4] = [0.06, 0.06, 0.06, 0.25];
/// Trim-tab servo time constant, s.
const TAU_TRIM: f64 = 0.8;
/// Air-speed envelope within which open-loop throttle holds are allowed, m/s.
const SPEED_ENVELOPE: (f64, f64) = (38.0, 64.0);
/// Largest rate of the bank-angle reference, rad/s (10°/s, a comfortable roll-in).
const ROLL_RATE_LIMIT: f64 = 0.1745;
/// Largest rate of the pitch-attitude command, rad/s (3°/s).
const PITCH_RATE_LIMIT: f64 = 0.052;
/// Throttle feed-forward per m/s of commanded climb rate.
const CLIMB_FEED_FORWARD: f64 = 0.16;
/// Angle of attack above which the pitch command is reduced (stall protection), rad.
const ALPHA_PROTECT: f64 = 0.17;

/// What the schedule asks the autopilot to fly.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Commands {
    /// Air speed, m/s.
    pub speed: f64,
    /// Altitude above MSL, m.
    pub altitude: f64,
    /// Largest climb or descent rate, m/s.
    pub climb_rate: f64,
    /// Heading, rad, unwrapped (a command 2π above the current heading is a full turn).
    pub heading: f64,
    /// Largest bank angle, rad.
    pub bank_limit: f64,
    /// Open-loop throttle fraction; `None` flies the speed loop.
    pub throttle_hold: Option<f64>,
    /// Pitch-trim tab position, rad.
    pub trim_tab: f64,
    /// Excited axis and the test-input offset added to its frozen output.
    pub excitation: Option<(Axis, f64)>,
}

/// The autopilot's view of the aircraft (from its navigation system).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Measured {
    pub phi: f64,
    pub theta: f64,
    /// Unwrapped heading, rad.
    pub psi: f64,
    pub rates: [f64; 3],
    pub tas: f64,
    pub alpha: f64,
    pub beta: f64,
    /// Vertical speed (up positive), m/s.
    pub climb: f64,
    pub altitude: f64,
}

/// Cascaded-loop autopilot.
#[derive(Clone, Debug)]
pub(crate) struct Autopilot {
    /// Integrators: aileron, rudder, stabilator, throttle; plus the pitch-attitude
    /// reference integrator of the climb-rate loop.
    integ: [f64; 4],
    theta_ref: f64,
    /// Rate-limited bank-angle reference and pitch-attitude command, rad.
    phi_ref: f64,
    theta_cmd: f64,
    /// Last outputs and, during an excitation, the frozen output of the excited axis.
    last: [f64; 4],
    frozen: Option<(Axis, f64)>,
    /// Whether the current throttle hold was ended by the speed envelope.
    hold_released: bool,
}

impl Autopilot {
    /// Autopilot engaged at a trim point: integrators preset to the trim controls.
    pub fn new(trim_controls: [f64; 4], trim_theta: f64) -> Self {
        Self {
            integ: trim_controls,
            theta_ref: trim_theta,
            phi_ref: 0.0,
            theta_cmd: trim_theta,
            last: trim_controls,
            frozen: None,
            hold_released: false,
        }
    }

    /// One control update of length `dt`: the demanded aileron, rudder, stabilator (rad)
    /// and throttle fraction.
    pub fn update(&mut self, m: &Measured, c: &Commands, dt: f64) -> [f64; 4] {
        let v = m.tas.max(20.0);
        // Lateral-directional: heading → bank → aileron; yaw damper and coordination.
        // Bank limit reduced below 42 m/s (to 30 % of it at 30 m/s) to keep stall margin.
        let bank_limit = c.bank_limit * ((m.tas - 30.0) / 12.0).clamp(0.3, 1.0);
        let phi_cmd = (0.8 * (c.heading - m.psi)).max(-bank_limit).min(bank_limit);
        // The bank reference moves toward the command at most at ROLL_RATE_LIMIT.
        let step = ROLL_RATE_LIMIT * dt;
        self.phi_ref += (phi_cmd - self.phi_ref).clamp(-step, step);
        let e_phi = self.phi_ref - m.phi;
        let ail = self.integ[0] + 0.8 * e_phi - 0.05 * m.rates[0];
        let r_ref = G0 / v * m.phi.psin() * m.theta.pcos();
        let rud = self.integ[1] + 0.3 * (m.rates[2] - r_ref) - 0.5 * m.beta;
        // Longitudinal: altitude → climb rate → pitch → stabilator.
        // Speed has priority: a climb that cannot hold the commanded speed (throttle at
        // its limit) is flattened and, if the aircraft is still slower, turned into a
        // descent; likewise a descent that overspeeds is flattened.
        let e_v = c.speed - m.tas;
        // Open-loop throttle holds let the speed float; leaving the speed envelope ends
        // the hold for good (until the schedule's next one), so it cannot chatter.
        let in_envelope = (SPEED_ENVELOPE.0..SPEED_ENVELOPE.1).contains(&m.tas);
        self.hold_released = c.throttle_hold.is_some() && (self.hold_released || !in_envelope);
        let hold = c.throttle_hold.filter(|_| !self.hold_released);
        // Speed priority acts only when the throttle cannot help: at full throttle and
        // slow, or at idle and fast; and it is bounded to 8 m/s of speed error.
        let power_limited =
            (e_v > 0.0 && self.last[3] > 0.97) || (e_v < 0.0 && self.last[3] < 0.03);
        let e_v_priority = if hold.is_none() && power_limited {
            e_v.clamp(-8.0, 8.0)
        } else {
            0.0
        };
        let climb_max = c.climb_rate * (1.0 - (e_v_priority - 2.0) / 4.0).clamp(-1.0, 1.0);
        let descent_max = c.climb_rate * (1.0 + (e_v_priority + 2.0) / 4.0).clamp(0.0, 1.0);
        let climb_cmd = (0.15 * (c.altitude - m.altitude))
            .min(climb_max)
            .max(-descent_max);
        let e_climb = climb_cmd - m.climb;
        // Stall protection from α, and speed-on-pitch when more than 3 m/s slow, so a
        // climb short of power never trades air speed away (back side of the drag curve).
        let protect = 2.0 * (m.alpha - ALPHA_PROTECT).max(0.0);
        let slow = (e_v_priority - 3.0).max(0.0);
        let theta_target =
            (self.theta_ref + 0.012 * e_climb - protect - 0.02 * slow).clamp(-0.17, 0.26);
        // The pitch command moves at most at PITCH_RATE_LIMIT.
        let pitch_step = PITCH_RATE_LIMIT * dt;
        self.theta_cmd += (theta_target - self.theta_cmd).clamp(-pitch_step, pitch_step);
        let e_theta = self.theta_cmd - m.theta;
        let q_ref = G0 / v * m.phi.psin() * m.phi.ptan().clamp(-1.0, 1.0);
        let stab = self.integ[2] - 1.5 * e_theta + 0.4 * (m.rates[1] - q_ref);
        // Speed → throttle, unless an open-loop throttle is held.
        // Climb-power feed-forward: W·ḣ is ≈ 16 % of full power per m/s of climb.
        let feed_forward = CLIMB_FEED_FORWARD * climb_cmd.max(0.0);
        let thr = hold.unwrap_or(self.integ[3] + 0.05 * e_v + feed_forward);

        let mut out = [ail, rud, stab, thr];
        let rates = [0.2 * e_phi, -0.5 * m.beta, -0.5 * e_theta, 0.015 * e_v];
        // Excitation: freeze the excited axis at its output when the manoeuvre began.
        match (c.excitation, self.frozen) {
            (Some((axis, _)), Some((f, _))) if f == axis => {}
            (Some((axis, _)), _) => self.frozen = Some((axis, self.last[axis as usize])),
            (None, _) => self.frozen = None,
        }
        let frozen = self.frozen.map(|(a, held)| (a as usize, held));
        for i in 0..4 {
            let (lo, hi) = LIMITS[i];
            if let (Some((axis, held)), Some((_, offset))) = (frozen, c.excitation)
                && axis == i
            {
                out[i] = (held + offset).clamp(lo, hi);
                continue;
            }
            if i == 3 && hold.is_some() {
                // Bypassed speed loop: track the held throttle for a bumpless return.
                self.integ[3] = (out[3] - 0.05 * e_v - feed_forward).clamp(lo, hi);
                out[3] = out[3].clamp(lo, hi);
                continue;
            }
            // Anti-windup: integrate only while the output is not saturated in that direction.
            let sat_hi = out[i] >= hi && rates[i] > 0.0;
            let sat_lo = out[i] <= lo && rates[i] < 0.0;
            if !(sat_hi || sat_lo) {
                self.integ[i] = (self.integ[i] + rates[i] * dt).clamp(lo, hi);
            }
            out[i] = out[i].clamp(lo, hi);
        }
        // The pitch-attitude reference integrates the climb-rate error (outer-loop I term).
        // It does not wind nose-up while the aircraft is slow.
        let nose_up_while_slow = slow > 0.0 && e_climb > 0.0;
        if frozen.is_none_or(|(a, _)| a != Axis::Stabilator as usize) && !nose_up_while_slow {
            self.theta_ref = (self.theta_ref + 0.006 * e_climb * dt).clamp(-0.17, 0.26);
        }
        self.last = out;
        out
    }
}

/// First-order servos for the four control channels plus the trim tab.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Servos {
    /// Aileron, rudder, stabilator (rad) and throttle fraction.
    pub position: [f64; 4],
    /// Trim-tab position, rad.
    pub trim_tab: f64,
}

impl Servos {
    /// Moves each servo toward its demand over `dt` (exact first-order response).
    pub fn step(&mut self, demand: [f64; 4], trim_demand: f64, dt: f64) {
        for i in 0..4 {
            let k = 1.0 - (-dt / TAU[i]).pexp();
            self.position[i] += k * (demand[i] - self.position[i]);
        }
        self.trim_tab += (1.0 - (-dt / TAU_TRIM).pexp()) * (trim_demand - self.trim_tab);
    }
}
