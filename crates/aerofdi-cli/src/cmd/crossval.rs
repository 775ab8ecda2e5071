//! `aerofdi crossval`: each flight in turn as the test flight, fitted and calibrated on the
//! others; how the scheme will do on the next flight.

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerofdi::output::{StagedDir, refuse_inputs_in_dir};

use crate::cmd::evaluate::CampaignArgs;
use crate::console::{note, say};

#[derive(clap::Args)]
pub struct Args {
    /// Aircraft configuration (TOML).
    #[arg(long)]
    pub config: PathBuf,
    /// The flights, at least 3 (fault-free).
    #[arg(long, required = true, num_args = 1..)]
    pub flights: Vec<PathBuf>,
    /// Output directory (crossval.csv, crossval.html, fold-K/).
    #[arg(long)]
    pub out: PathBuf,
    /// Validation flights per fold (the flights after the test flight, cyclically).
    #[arg(long, default_value_t = 1)]
    pub validate_count: usize,
    #[command(flatten)]
    pub campaign: CampaignArgs,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let config = aerofdi::Config::read(&args.config)?;
    let settings = args.campaign.settings()?;
    // Checked before reading anything, so that a bad count fails fast.
    aerofdi::crossval::plan(args.flights.len(), args.validate_count)?;
    let inputs: Vec<&Path> = args.flights.iter().map(PathBuf::as_path).collect();
    aerofdi::data::refuse_repeated_flights(&inputs)?;
    refuse_inputs_in_dir(
        &args.out,
        &[inputs.as_slice(), &[args.config.as_path()]].concat(),
    )?;
    let started = Instant::now();
    let flights = aerofdi::data::read_flights(&args.flights, &config)?;
    let load_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let folds = aerofdi::crossval::crossval(
        &config,
        &flights,
        args.validate_count,
        &settings,
        &|stage| note!("{stage}"),
    )?;
    // The folder is written whole: an interrupted run leaves the previous one (or none).
    let staged = StagedDir::new(&args.out)?;
    let files = aerofdi::crossval::write(&folds, staged.path()).map_err(|e| staged.relocate(e))?;
    staged.commit()?;
    let run_s = started.elapsed().as_secs_f64();
    say!(
        "{} folds over {} flights (loaded in {load_s:.2} s), folds run in {run_s:.2} s",
        folds.len(),
        flights.len()
    )?;
    for fold in &folds {
        say!(
            "\n== fold {}: test {}",
            fold.plan.test + 1,
            fold.test.display()
        )?;
        crate::cmd::evaluate::print_summary(&fold.evaluation)?;
    }
    say!("\nwrote {} files in {}", files.len(), args.out.display())?;
    Ok(())
}
