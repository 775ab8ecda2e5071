//! `aerofdi inspect`: what a flight file contains, to write a configuration from.

use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A flight file: .ulg (PX4 ULog), .bin (ArduPilot DataFlash), .csv or .parquet.
    pub file: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let text = aerofdi::data::inspect::inspect(&args.file)?;
    // The listing is long and often piped into `head` or `less`: a closed pipe is not an error.
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}
