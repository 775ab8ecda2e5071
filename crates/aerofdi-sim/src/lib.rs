//! Built-in flight simulator that generates aerofdi's default data set.
//!
//! A nonlinear six-degree-of-freedom rigid-body model of a Tecnam P92-class
//! light aircraft (≈ 600 kg, 13.2 m² high wing, 74 kW Rotax 912 ULS with a
//! fixed-pitch propeller) is flown by its own autopilot through a seeded, random
//! schedule of manoeuvres in the ISA atmosphere with steady wind and Dryden
//! turbulence. Fourteen sensors and six input channels are recorded at 10 Hz,
//! mirroring Table 2 of Cartocci et al., *Sensors* 21 (2021) 1645, §6.
//!
//! ```no_run
//! use aerofdi_sim::{DatasetOptions, write_dataset};
//! let summary = write_dataset(std::path::Path::new("data"), &DatasetOptions::default())?;
//! println!("wrote {} flights, config {}", summary.files.len(), summary.config.display());
//! # Ok::<(), aerofdi_sim::SimError>(())
//! ```
//!
//! # Recorded columns
//!
//! [`COLUMNS`], in file order: `time_s` (s, from 0 in steps of 0.1); the sensors
//! `alpha`, `beta` (deg, vane readings), `tas` (m/s), `phi`, `theta` (deg), `psi` (deg,
//! unwrapped: continuous through ±180°), `p`, `q`, `r` (deg/s, body axes), `nx`, `ny`,
//! `nz` (g, body-axis load factors: specific force over g with x forward, y right and
//! **z up**, so `nz` ≈ +1 in level flight), `zlaser` (m above the terrain below),
//! `zgps` (m above MSL); and the inputs `aileron` (deg, positive rolls right),
//! `rudder` (deg, positive yaws left), `thrust_lever` (percent, 0–100), `pitch_trim`
//! (deg, trim-tab position), `stabilator` (deg, trailing edge down positive, pitches
//! down) and `engine_rpm` (crankshaft rpm).
//!
//! # Sources
//!
//! Stability and control derivatives: Roskam, *Airplane Flight Dynamics and Automatic
//! Flight Controls* Part I (1995), App. B, Airplane A (Cessna 182), on P92 geometry;
//! stall blend and drag polar: Beard & McLain, *Small Unmanned Aircraft* (2012);
//! equations of motion: Stevens, Lewis & Johnson, *Aircraft Control and Simulation*
//! (2016); turbulence: MIL-F-8785C (Dryden); atmosphere: ICAO Doc 7488 / ISO 2533 (ISA);
//! engine: Rotax 912 ULS data with the Gagg–Ferrar altitude law. Each module says more.
//!
//! Speed: `cargo run --release -p aerofdi-sim --example speed` writes the default data
//! set (4 h 25 min of flight) and prints the factor over real time (thousands).
//!
//! Modules, by what they do: `atmosphere` (ISA), `aero` (coefficients),
//! `engine` (Rotax + propeller), `dynamics` (6-DoF equations, RK4), `trim`,
//! `turbulence` (Dryden), `terrain`, `autopilot`, `schedule` (manoeuvres),
//! `sensors`, `flight` (one simulated flight) and `dataset` (files).

mod aero;
mod atmosphere;
mod autopilot;
mod dataset;
mod dynamics;
mod engine;
mod error;
mod flight;
mod linalg;
mod pmath;
mod rng;
mod schedule;
mod sensors;
mod terrain;
mod trim;
mod turbulence;

pub use dataset::{DatasetFile, DatasetOptions, DatasetSummary, Role, write_dataset};
pub use error::SimError;
pub use flight::{COLUMNS, Flight, FlightConditions, INPUTS, SENSORS, simulate_flight};

/// Integration rate of the fixed-step RK4 integrator, Hz.
pub const SIM_RATE_HZ: usize = 100;
/// Output (recording) rate, Hz: the paper's 0.1 s sample time.
pub const OUTPUT_RATE_HZ: usize = 10;
