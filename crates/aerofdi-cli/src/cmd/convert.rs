//! `aerofdi convert`: a flight's configured signals, resampled onto its grid, as CSV or Parquet.

use std::path::PathBuf;

use aerofdi::output::{StagedFile, refuse_inputs};

use crate::console::say;

#[derive(clap::Args)]
pub struct Args {
    /// A flight file: .ulg, .bin, .csv or .parquet.
    pub file: PathBuf,
    /// Aircraft configuration (TOML) naming the signals and their sources.
    #[arg(long)]
    pub config: PathBuf,
    /// Output file, .csv or .parquet: the time column, then every configured signal.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    refuse_inputs(&args.out, &[&args.file, &args.config])?;
    let config = aerofdi::Config::read(&args.config)?;
    let signals = aerofdi::data::read_signals(&args.file, &config)?;
    let staged = StagedFile::new(&args.out)?;
    aerofdi::data::write::write_signals(&signals, &config.data.time_column, staged.path())
        .map_err(|e| staged.relocate(e))?;
    staged.commit()?;
    say!(
        "{}: {} rows × {} signals written",
        args.out.display(),
        signals.time.len(),
        signals.names.len()
    )?;
    // The sample rule on the same signals: how much of the flight fitting would use.
    match aerofdi::data::read_flight(&args.file, &config) {
        Ok(flight) => {
            say!("{}", flight.summary())?;
            say!("{}", flight.segments_summary(config.data.segment_gap_s))?;
        }
        Err(e) => say!("note: as a flight for fitting: {e}")?,
    }
    Ok(())
}
