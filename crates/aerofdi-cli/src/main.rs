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
    /// Fault-injection campaigns on evaluation flights and their report (paper §8–9).
    Evaluate(cmd::evaluate::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Fit(args) => cmd::fit::run(args),
        Command::Evaluate(args) => cmd::evaluate::run(args),
    }
}
