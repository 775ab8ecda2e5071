//! `aerofdi convert`: a flight's configured signals, resampled onto its grid, as CSV or Parquet.

use std::path::PathBuf;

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
    let config = aerofdi::Config::read(&args.config)?;
    let signals = aerofdi::data::read_signals(&args.file, &config)?;
    aerofdi::data::write::write_signals(&signals, &config.data.time_column, &args.out)?;
    println!(
        "{}: {} rows × {} signals written",
        args.out.display(),
        signals.time.len(),
        signals.names.len()
    );
    // The sample rule on the same signals: how much of the flight fitting would use.
    match aerofdi::data::read_flight(&args.file, &config) {
        Ok(flight) => println!("{}", flight.summary()),
        Err(e) => println!("note: as a flight for fitting: {e}"),
    }
    Ok(())
}
