//! Measures simulation speed by writing the default data set (9 flights, 4 h 25 min of
//! flight) into a temporary directory:
//! `cargo run --release -p aerofdi-sim --example speed`.

use aerofdi_sim::{DatasetOptions, Role, write_dataset};
use std::time::Instant;

fn main() -> Result<(), aerofdi_sim::SimError> {
    let dir = std::env::temp_dir().join(format!("aerofdi-sim-speed-{}", std::process::id()));
    let start = Instant::now();
    let summary = write_dataset(&dir, &DatasetOptions::default())?;
    let wall = start.elapsed().as_secs_f64();
    let flown = summary.total_duration_s(Role::Train) + summary.total_duration_s(Role::Validate);
    let samples: usize = summary.files.iter().map(|f| f.samples).sum();
    println!(
        "wrote {} flights ({flown:.0} s of flight, {samples} samples) in {wall:.2} s: {:.0}x real time",
        summary.files.len(),
        flown / wall
    );
    // Best effort: the data were only written to be timed.
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
