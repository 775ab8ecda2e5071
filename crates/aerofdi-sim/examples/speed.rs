//! Measures simulation speed: `cargo run --release -p aerofdi-sim --example speed [SECONDS]`.

use std::time::Instant;

fn main() -> Result<(), aerofdi_sim::SimError> {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3600.0);
    let start = Instant::now();
    let flight = aerofdi_sim::simulate_flight(1, 0, seconds)?;
    let wall = start.elapsed().as_secs_f64();
    println!(
        "simulated {:.0} s of flight ({} samples) in {:.3} s wall: {:.0}x real time",
        flight.duration_s(),
        flight.len(),
        wall,
        flight.duration_s() / wall
    );
    Ok(())
}
