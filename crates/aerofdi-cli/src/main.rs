//! The `aerofdi` command: a thin layer of argument parsing and progress over the library.

mod cmd;

use clap::{Parser, Subcommand};

/// Data-driven sensor fault isolation and estimation for aircraft.
#[derive(Parser)]
#[command(name = "aerofdi", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Identify sensor models from fault-free flights and write a model file (paper §7).
    Fit(cmd::fit::Args),
    /// List what a flight file contains (topics/messages/columns, fields, counts, first values).
    Inspect(cmd::inspect::Args),
    /// Write a flight's configured signals, resampled, as CSV or Parquet.
    Convert(cmd::convert::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Fit(args) => cmd::fit::run(args),
        Command::Inspect(args) => cmd::inspect::run(args),
        Command::Convert(args) => cmd::convert::run(args),
    }
}
