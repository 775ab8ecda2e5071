//! One simulated flight: per-flight conditions, trim, the closed-loop simulation at
//! [`SIM_RATE_HZ`](crate::SIM_RATE_HZ) and the 10 Hz recording of sensors and inputs.

use crate::aero::Surfaces;
use crate::atmosphere::Atmosphere;
use crate::autopilot::{Autopilot, Measured, Servos};
use crate::dynamics::{Evaluation, Inputs, State, evaluate, rk4_step};
use crate::engine::engine_rpm;
use crate::error::SimError;
use crate::pmath::Portable;
use crate::rng::{Stream, stream};
use crate::schedule::{Schedule, Start};
use crate::sensors::{Suite, Truth};
use crate::terrain::{MAX_RELIEF, Terrain};
use crate::trim::{TrimPoint, trim};
use crate::turbulence::Dryden;
use crate::{OUTPUT_RATE_HZ, SIM_RATE_HZ};
use rand::RngExt;
use std::f64::consts::{PI, TAU};

/// Names of the 14 sensor columns, in file order (Table 2's x₀).
pub const SENSORS: [(&str, &str); 14] = [
    ("alpha", "deg"),
    ("beta", "deg"),
    ("tas", "m/s"),
    ("phi", "deg"),
    ("theta", "deg"),
    ("psi", "deg"),
    ("p", "deg/s"),
    ("q", "deg/s"),
    ("r", "deg/s"),
    ("nx", "g"),
    ("ny", "g"),
    ("nz", "g"),
    ("zlaser", "m"),
    ("zgps", "m"),
];
/// Names and units of the 6 input columns, in file order (Table 2's u₀).
pub const INPUTS: [(&str, &str); 6] = [
    ("aileron", "deg"),
    ("rudder", "deg"),
    ("thrust_lever", "percent"),
    ("pitch_trim", "deg"),
    ("stabilator", "deg"),
    ("engine_rpm", "rpm"),
];
/// All 21 column names in file order: `time_s`, the sensors, then the inputs.
pub const COLUMNS: [&str; 21] = [
    "time_s",
    "alpha",
    "beta",
    "tas",
    "phi",
    "theta",
    "psi",
    "p",
    "q",
    "r",
    "nx",
    "ny",
    "nz",
    "zlaser",
    "zgps",
    "aileron",
    "rudder",
    "thrust_lever",
    "pitch_trim",
    "stabilator",
    "engine_rpm",
];
/// Longest flight accepted, s.
const MAX_DURATION: f64 = 24.0 * 3600.0;
/// Minimum height above terrain before a flight counts as crashed, m.
const MIN_AGL: f64 = 30.0;

/// The random conditions a flight is flown in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightConditions {
    /// Steady wind speed, m/s.
    pub wind_speed_mps: f64,
    /// Direction the wind blows from, degrees true.
    pub wind_from_deg: f64,
    /// Dryden turbulence intensity σ, m/s.
    pub turbulence_sigma_mps: f64,
    /// Temperature deviation from ISA, K.
    pub isa_deviation_k: f64,
    /// Mean elevation of the data set's terrain region, m above MSL.
    pub terrain_base_m: f64,
    /// Start position relative to the region's centre: north and east, m.
    pub start_north_east_m: [f64; 2],
}

/// An in-memory flight record: one column per entry of [`COLUMNS`], sampled at 10 Hz.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    /// The conditions the flight was flown in.
    pub conditions: FlightConditions,
    columns: Vec<Vec<f64>>,
}

impl Flight {
    /// Number of samples (rows).
    pub fn len(&self) -> usize {
        self.columns[0].len()
    }
    /// Whether the flight has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Duration covered by the samples, s (samples × 0.1 s).
    pub fn duration_s(&self) -> f64 {
        self.len() as f64 / OUTPUT_RATE_HZ as f64
    }
    /// The column named `name` (see [`COLUMNS`]), if any.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        COLUMNS
            .iter()
            .position(|c| *c == name)
            .map(|i| self.columns[i].as_slice())
    }
    /// All columns, in [`COLUMNS`] order.
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }
}

/// One instant of the true simulation, for recording and checks.
pub(crate) struct Snapshot<'a> {
    pub time: f64,
    pub state: &'a State,
    pub eval: &'a Evaluation,
    pub inputs: &'a Inputs,
    /// Unwrapped heading, rad.
    pub psi: f64,
    pub terrain: f64,
    pub servos: &'a Servos,
}

fn wrap_pi(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

/// Simulates flight `index` of the data set with seed `seed` for `duration_s` seconds and
/// records its 14 sensors and 6 inputs at 10 Hz (`round(duration_s × 10)` samples,
/// `time_s` = 0, 0.1, …).
///
/// The flight's wind, turbulence, temperature, terrain, start condition, manoeuvre
/// schedule and sensor errors are all drawn from `seed` and `index`, so the same
/// arguments always give the same flight.
pub fn simulate_flight(seed: u64, index: usize, duration_s: f64) -> Result<Flight, SimError> {
    let mut sensor_rng = stream(seed, index, Stream::Sensors);
    let mut suite = Suite::new(&mut sensor_rng);
    let samples = output_samples(duration_s)?;
    let mut columns: Vec<Vec<f64>> = (0..COLUMNS.len())
        .map(|_| Vec::with_capacity(samples))
        .collect();
    let conditions = run(seed, index, duration_s, |snap| {
        let truth = truth_of(snap);
        let m = suite.measure(snap.time, &truth, &mut sensor_rng);
        columns[0].push(snap.time);
        for (col, v) in columns[1..].iter_mut().zip(m) {
            col.push(v);
        }
    })?;
    Ok(Flight {
        conditions,
        columns,
    })
}

fn output_samples(duration_s: f64) -> Result<usize, SimError> {
    if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= MAX_DURATION) {
        return Err(SimError::InvalidArgument(format!(
            "flight duration must be in (0, {MAX_DURATION}] s, got {duration_s}"
        )));
    }
    // In range by the check above: at most 864 000 samples.
    Ok((duration_s * OUTPUT_RATE_HZ as f64).round().max(1.0) as usize)
}

/// What the sensors see at a snapshot.
pub(crate) fn truth_of(s: &Snapshot) -> Truth {
    let euler = s.state.euler();
    Truth {
        air_body: s
            .state
            .air_velocity_body(s.inputs.wind_ned, s.inputs.gust_body),
        air: s.eval.air,
        euler: [euler[0], euler[1], s.psi],
        rates: s.state.rates(),
        specific_force: s.eval.specific_force,
        height_agl: s.state.altitude() - s.terrain,
        altitude: s.state.altitude(),
        inputs: [
            s.servos.position[0],
            s.servos.position[1],
            s.servos.position[3],
            s.servos.trim_tab,
            s.servos.position[2],
            engine_rpm(s.state.prop_speed()),
        ],
    }
}

/// Runs the closed-loop simulation, calling `record` at every 10 Hz output instant.
pub(crate) fn run(
    seed: u64,
    index: usize,
    duration_s: f64,
    mut record: impl FnMut(&Snapshot),
) -> Result<FlightConditions, SimError> {
    let samples = output_samples(duration_s)?;
    let mut rng = stream(seed, index, Stream::Conditions);
    let terrain = Terrain::new(seed);
    let wind_speed = rng.random_range(0.0..10.0);
    let wind_from: f64 = rng.random_range(0.0..TAU);
    let sigma = rng.random_range(0.3..1.8);
    let atmosphere = Atmosphere {
        isa_deviation_k: rng.random_range(-10.0..15.0),
    };
    let band = (
        terrain.base + MAX_RELIEF + 350.0,
        (terrain.base + MAX_RELIEF + 1900.0).min(3200.0),
    );
    let start = Start {
        speed: rng.random_range(46.0..54.0),
        altitude: rng.random_range(band.0..band.1),
        heading: rng.random_range(0.0..TAU),
        trim_tab: rng.random_range(-3f64..3.0).to_radians(),
        altitude_band: band,
    };
    // Wind blowing *from* `wind_from` moves the air mass toward the opposite direction.
    let wind_ned = [
        -wind_speed * wind_from.pcos(),
        -wind_speed * wind_from.psin(),
        0.0,
    ];
    let point = TrimPoint {
        tas: start.speed,
        altitude: start.altitude,
        heading: start.heading,
        trim_tab: start.trim_tab,
        north_east: [rng.random_range(-20e3..20e3), rng.random_range(-20e3..20e3)],
    };
    let conditions = FlightConditions {
        wind_speed_mps: wind_speed,
        wind_from_deg: wind_from.to_degrees(),
        turbulence_sigma_mps: sigma,
        isa_deviation_k: atmosphere.isa_deviation_k,
        terrain_base_m: terrain.base,
        start_north_east_m: point.north_east,
    };
    let trimmed = trim(&point, wind_ned, atmosphere)?;
    let mut schedule = Schedule::generate(
        &mut stream(seed, index, Stream::Schedule),
        &start,
        duration_s,
    );
    let mut turb_rng = stream(seed, index, Stream::Turbulence);
    let mut dryden = Dryden::new(sigma);
    let s0 = trimmed.surfaces;
    let controls = [s0.aileron, s0.rudder, s0.stabilator, trimmed.throttle];
    let mut autopilot = Autopilot::new(controls, trimmed.state.euler()[1]);
    let mut servos = Servos {
        position: controls,
        trim_tab: start.trim_tab,
    };
    let mut state = trimmed.state;
    // Unwrapped heading, starting at the schedule's (unwrapped) start heading.
    let mut psi = start.heading + wrap_pi(state.euler()[2] - start.heading);
    let dt = 1.0 / SIM_RATE_HZ as f64;
    let per_output = SIM_RATE_HZ / OUTPUT_RATE_HZ;
    let mut gust = [0.0; 3];
    for k in 0..samples * per_output {
        let time = k as f64 * dt;
        let inputs = Inputs {
            surfaces: Surfaces {
                aileron: servos.position[0],
                rudder: servos.position[1],
                stabilator: servos.position[2],
                trim_tab: servos.trim_tab,
            },
            throttle: servos.position[3],
            wind_ned,
            gust_body: gust,
            atmosphere,
        };
        let eval = evaluate(&state, &inputs);
        let pos = state.position();
        let ground = terrain.elevation(pos[0], pos[1]);
        let fail = |reason: &str| SimError::Diverged {
            index,
            time_s: time,
            reason: reason.to_string(),
        };
        if !state.is_finite() || !eval.air.tas.is_finite() {
            return Err(fail("non-finite state"));
        }
        if state.altitude() - ground < MIN_AGL {
            return Err(fail("altitude below terrain clearance"));
        }
        if eval.air.alpha.abs() > crate::aero::ALPHA_STALL || eval.air.tas < 25.0 {
            return Err(fail("stall"));
        }
        if k % per_output == 0 {
            record(&Snapshot {
                time: (k / per_output) as f64 / OUTPUT_RATE_HZ as f64,
                state: &state,
                eval: &eval,
                inputs: &inputs,
                psi,
                terrain: ground,
                servos: &servos,
            });
        }
        // Control update on the current state, then one integration step.
        let e = state.euler();
        let commands = schedule.commands(time);
        let measured = Measured {
            phi: e[0],
            theta: e[1],
            psi,
            rates: state.rates(),
            tas: eval.air.tas,
            alpha: eval.air.alpha,
            beta: eval.air.beta,
            climb: -state.velocity_ned()[2],
            altitude: state.altitude(),
        };
        let demand = autopilot.update(&measured, &commands, dt);
        servos.step(demand, commands.trim_tab, dt);
        gust = dryden.step(dt, eval.air.tas, &mut turb_rng);
        state = rk4_step(&state, &inputs, dt);
        psi += wrap_pi(state.euler()[2] - psi);
    }
    Ok(conditions)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::ALPHA_STALL;
    use crate::atmosphere::G0;
    use crate::autopilot::Commands;
    use crate::dynamics::mat_vec;
    use crate::sensors::ideal;

    /// Flies constant `commands` in still, calm ISA air from a trim at 50 m/s, 1500 m,
    /// calling `observe` with each snapshot.
    fn fly_still(commands: Commands, seconds: f64, mut observe: impl FnMut(&Snapshot)) {
        let atmosphere = Atmosphere {
            isa_deviation_k: 0.0,
        };
        let point = TrimPoint {
            tas: commands.speed,
            altitude: commands.altitude,
            heading: 0.0,
            trim_tab: 0.0,
            north_east: [0.0, 0.0],
        };
        let t = trim(&point, [0.0; 3], atmosphere).expect("trim");
        let s0 = t.surfaces;
        let controls = [s0.aileron, s0.rudder, s0.stabilator, t.throttle];
        let mut ap = Autopilot::new(controls, t.state.euler()[1]);
        let mut servos = Servos {
            position: controls,
            trim_tab: 0.0,
        };
        let mut state = t.state;
        let mut psi = state.euler()[2];
        let dt = 1.0 / SIM_RATE_HZ as f64;
        for k in 0..(seconds * SIM_RATE_HZ as f64) as usize {
            let inputs = Inputs {
                surfaces: Surfaces {
                    aileron: servos.position[0],
                    rudder: servos.position[1],
                    stabilator: servos.position[2],
                    trim_tab: servos.trim_tab,
                },
                throttle: servos.position[3],
                wind_ned: [0.0; 3],
                gust_body: [0.0; 3],
                atmosphere,
            };
            let eval = evaluate(&state, &inputs);
            observe(&Snapshot {
                time: k as f64 * dt,
                state: &state,
                eval: &eval,
                inputs: &inputs,
                psi,
                terrain: 0.0,
                servos: &servos,
            });
            let e = state.euler();
            let m = Measured {
                phi: e[0],
                theta: e[1],
                psi,
                rates: state.rates(),
                tas: eval.air.tas,
                alpha: eval.air.alpha,
                beta: eval.air.beta,
                climb: -state.velocity_ned()[2],
                altitude: state.altitude(),
            };
            let d = ap.update(&m, &commands, dt);
            servos.step(d, commands.trim_tab, dt);
            state = rk4_step(&state, &inputs, dt);
            psi += wrap_pi(state.euler()[2] - psi);
        }
    }

    fn level(heading: f64, bank_limit: f64) -> Commands {
        Commands {
            speed: 50.0,
            altitude: 1500.0,
            climb_rate: 2.0,
            heading,
            bank_limit,
            throttle_hold: None,
            trim_tab: 0.0,
            excitation: None,
        }
    }

    #[test]
    fn nz_is_one_g_in_steady_level_flight() {
        let mut worst: f64 = 0.0;
        fly_still(level(0.0, 0.2), 60.0, |s| {
            let nz = ideal(&truth_of(s))[11];
            worst = worst.max((nz - 1.0).abs());
        });
        println!("steady level flight: |nz − 1| ≤ {worst:.2e}");
        // nz = cos θ cos φ in unaccelerated flight; θ ≈ 2° gives 0.9994.
        assert!(worst < 2e-3, "|nz − 1| up to {worst}");
    }

    #[test]
    fn steady_coordinated_turn_rate_is_g_tan_phi_over_v() {
        let bank = 25f64.to_radians();
        let (mut samples, mut worst_ratio, mut worst_beta) = (0, 0.0f64, 0.0f64);
        let mut last_psi = None;
        // Command a heading far away so the bank limit holds a steady turn.
        fly_still(level(100.0, bank), 90.0, |s| {
            if s.time < 60.0 || !((s.time * 100.0).round() as usize).is_multiple_of(10) {
                return;
            }
            if let Some((t0, p0)) = last_psi {
                let (t0, p0): (f64, f64) = (t0, p0);
                let rate: f64 = (s.psi - p0) / (s.time - t0);
                let phi = s.state.euler()[0];
                let v = s.state.velocity_ned();
                let vh = (v[0] * v[0] + v[1] * v[1]).sqrt();
                let theory = G0 * phi.ptan() / vh;
                worst_ratio = worst_ratio.max((rate / theory - 1.0).abs());
                worst_beta = worst_beta.max(s.eval.air.beta.abs());
                assert!((phi - bank).abs() < 1f64.to_radians(), "bank {phi}");
                samples += 1;
            }
            last_psi = Some((s.time, s.psi));
        });
        println!(
            "steady 25° turn: turn-rate error ≤ {:.3} %, |β| ≤ {:.4}°",
            100.0 * worst_ratio,
            worst_beta.to_degrees()
        );
        assert!(samples > 100);
        assert!(worst_ratio < 0.03, "turn-rate error {worst_ratio}");
        assert!(
            worst_beta < 0.5f64.to_radians(),
            "coordinated: β {worst_beta}"
        );
    }

    #[test]
    fn hundred_seeds_stay_in_the_envelope_with_tas_from_the_state() {
        let (mut worst_alpha, mut lowest_agl, mut slowest) = (0.0f64, f64::MAX, f64::MAX);
        for seed in 0..100 {
            let mut count = 0;
            let mut max_alpha: f64 = 0.0;
            let result = run(seed, (seed % 9) as usize, 600.0, |s| {
                count += 1;
                assert!(s.state.is_finite(), "seed {seed}: NaN at {}", s.time);
                // TAS = |inertial velocity − wind − gust| exactly (rotation-invariant norm).
                let v = s.state.velocity_ned();
                let g = mat_vec(&s.state.body_to_ned(), &s.inputs.gust_body);
                let rel: f64 = (0..3)
                    .map(|i| (v[i] - s.inputs.wind_ned[i] - g[i]).powi(2))
                    .sum();
                assert!((s.eval.air.tas - rel.sqrt()).abs() < 1e-9);
                max_alpha = max_alpha.max(s.eval.air.alpha);
                lowest_agl = lowest_agl.min(s.state.altitude() - s.terrain);
                slowest = slowest.min(s.eval.air.tas);
                assert!(
                    s.state.altitude() - s.terrain > MIN_AGL,
                    "seed {seed}: crash"
                );
            });
            assert!(result.is_ok(), "seed {seed}: {result:?}");
            assert_eq!(count, 6000);
            assert!(
                max_alpha < ALPHA_STALL,
                "seed {seed}: stall, α = {max_alpha}"
            );
            worst_alpha = worst_alpha.max(max_alpha);
        }
        println!(
            "100 seeds × 10 min: max α {:.2}° (stall {:.1}°), min height above terrain {lowest_agl:.0} m, min TAS {slowest:.1} m/s",
            worst_alpha.to_degrees(),
            ALPHA_STALL.to_degrees()
        );
    }

    #[test]
    fn same_seed_same_bytes_different_seed_different_bytes() {
        let a = simulate_flight(11, 2, 60.0).expect("flight").to_csv();
        let b = simulate_flight(11, 2, 60.0).expect("flight").to_csv();
        let c = simulate_flight(12, 2, 60.0).expect("flight").to_csv();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.lines().count(), 601);
    }

    #[test]
    fn invalid_durations_are_errors() {
        for d in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e9] {
            assert!(matches!(
                simulate_flight(1, 0, d),
                Err(SimError::InvalidArgument(_))
            ));
        }
    }

    #[test]
    fn psi_is_unwrapped_and_time_steps_by_a_tenth() {
        let f = simulate_flight(5, 3, 600.0).expect("flight");
        let psi = f.column("psi").expect("psi");
        assert!(
            psi.windows(2).all(|w| (w[1] - w[0]).abs() < 20.0),
            "no ±180° jumps"
        );
        let t = f.column("time_s").expect("time");
        assert!(
            t.iter()
                .enumerate()
                .all(|(k, &v)| (v - k as f64 * 0.1).abs() < 1e-9)
        );
    }
}
