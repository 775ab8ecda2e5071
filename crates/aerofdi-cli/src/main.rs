//! The `aerofdi` command: a thin layer of argument parsing and progress over the library.

mod cmd;
mod console;
mod features;

use std::io::Write as _;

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
    /// The whole method on the built-in simulated data set: simulate, fit, evaluate, report.
    Demo(cmd::demo::Args),
    /// Write the built-in data set of simulated flights and its configuration.
    Simulate(cmd::simulate::Args),
    /// Identify sensor models from fault-free flights and write a model file (paper §7).
    Fit(cmd::fit::Args),
    /// Run the online scheme over a flight log or standard input, one JSON line per sample.
    Monitor(cmd::monitor::Args),
    /// Write a faulty copy of a CSV flight log.
    Inject(cmd::inject::Args),
    /// Fault-injection campaigns on evaluation flights and their report (paper §8–9).
    Evaluate(cmd::evaluate::Args),
    /// Write a model as C source (`static const` data) for the C ABI of crates/aerofdi-ffi.
    Export(cmd::export::Args),
    /// Cross-validation by flight: each flight the test flight of a model fitted on the others.
    Crossval(cmd::crossval::Args),
    /// List what a flight file contains (topics/messages/columns, fields, counts, first values).
    Inspect(cmd::inspect::Args),
    /// Write a flight's configured signals, resampled, as CSV or Parquet.
    Convert(cmd::convert::Args),
}

fn main() -> anyhow::Result<()> {
    // Ctrl-C, and SIGTERM or SIGHUP (what `timeout`, systemd and a closed terminal send): remove
    // the outputs being written (previous complete ones stay) and exit 130.
    ctrlc::set_handler(|| {
        let _ = writeln!(std::io::stderr(), "interrupted: partial outputs removed");
        aerofdi::output::remove_temporaries_and_exit(130)
    })?;
    match run(Cli::parse()) {
        // A closed stdout (e.g. `aerofdi monitor … | head`) ends the program quietly.
        Err(e) if is_broken_pipe(&e) => Ok(()),
        Err(e) => Err(features::explain(e)),
        ok => ok,
    }
}

/// Whether `e` is, or was caused by, writing to a closed pipe: such an error ends a command
/// quietly (the `monitor` stream goes through this too).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Demo(args) => cmd::demo::run(args),
        Command::Simulate(args) => cmd::simulate::run(args),
        Command::Fit(args) => cmd::fit::run(args),
        Command::Monitor(args) => cmd::monitor::run(args),
        Command::Inject(args) => cmd::inject::run(args),
        Command::Evaluate(args) => cmd::evaluate::run(args),
        Command::Export(args) => cmd::export::run(args),
        Command::Crossval(args) => cmd::crossval::run(args),
        Command::Inspect(args) => cmd::inspect::run(args),
        Command::Convert(args) => cmd::convert::run(args),
    }
}
