//! `aerofdi simulate`: the built-in data set of simulated light-aircraft flights.

use std::path::PathBuf;
use std::time::Instant;

use aerofdi::output::StagedDir;
use aerofdi_sim::{DatasetOptions, DatasetSummary, Role, write_dataset};

use crate::console::say;

#[derive(clap::Args)]
pub struct Args {
    /// Folder for the flight CSV files and `p92.toml`.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of every random choice; the same seed gives byte-identical files.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of flights.
    #[arg(long, default_value_t = 9)]
    pub flights: usize,
    /// How many of them, from the first, are training flights.
    #[arg(long, default_value_t = 5)]
    pub train: usize,
}

/// Writes the data set; returns what was written and the seconds it took.
pub fn simulate(args: Args) -> anyhow::Result<(DatasetSummary, f64)> {
    let options = DatasetOptions {
        seed: args.seed,
        flights: args.flights,
        train: args.train,
        ..DatasetOptions::default()
    };
    let started = Instant::now();
    // The folder is written whole: an interrupted run leaves the previous one (or none).
    let staged = StagedDir::new(&args.out)?;
    let mut summary = write_dataset(staged.path(), &options)?;
    for f in &mut summary.files {
        f.path = staged.final_path(&f.path);
    }
    summary.config = staged.final_path(&summary.config);
    staged.commit()?;
    Ok((summary, started.elapsed().as_secs_f64()))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let (summary, seconds) = simulate(args)?;
    for f in &summary.files {
        say!(
            "{} ({}, {} samples, {:.1} min)",
            f.path.display(),
            f.role.as_str(),
            f.samples,
            f.duration_s / 60.0
        )?;
    }
    say!("configuration: {}", summary.config.display())?;
    say!("{}", described(&summary, seconds))
}

/// One line on the data set: hours flown, training and validation minutes, speed.
fn described(summary: &DatasetSummary, seconds: f64) -> String {
    let flown: f64 = summary.files.iter().map(|f| f.duration_s).sum();
    format!(
        "{:.1} h of flight ({:.0} min training, {:.0} min validation) simulated in {seconds:.1} s, {:.0}x real time",
        flown / 3600.0,
        summary.total_duration_s(Role::Train) / 60.0,
        summary.total_duration_s(Role::Validate) / 60.0,
        flown / seconds.max(1e-9)
    )
}
