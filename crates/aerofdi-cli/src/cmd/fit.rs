//! `aerofdi fit`: identification from fault-free flights.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;

#[derive(clap::Args)]
pub struct Args {
    /// Aircraft configuration (TOML).
    #[arg(long)]
    pub config: PathBuf,
    /// Fault-free training flights.
    #[arg(long, required = true, num_args = 1..)]
    pub train: Vec<PathBuf>,
    /// Validation flights that choose each model's size; without them the stepwise result is kept.
    #[arg(long, num_args = 1..)]
    pub validate: Vec<PathBuf>,
    /// Where to write the model file (JSON); the figures go next to it.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let config = aerofdi::Config::read(&args.config)?;
    let loading = Instant::now();
    let train = aerofdi::data::read_flights(&args.train, &config)?;
    let validate = aerofdi::data::read_flights(&args.validate, &config)?;
    let load_s = loading.elapsed().as_secs_f64();
    let fitting = Instant::now();
    let model = aerofdi::fit(&config, &train, &validate)?;
    let fit_s = fitting.elapsed().as_secs_f64();
    print!("{}", aerofdi::report::fit_tables(&model));
    model
        .write(&args.out)
        .with_context(|| format!("writing the model to {}", args.out.display()))?;
    let figures = aerofdi::report::figures::write_fit_figures(&model, &args.out)?;
    let report =
        aerofdi::report::fit_report::write_fit_report(&model, &args.out, &train, &validate)?;
    println!();
    for f in train.iter().chain(&validate) {
        println!("{}", f.summary());
    }
    let used = |f: &[aerofdi::Flight]| f.iter().map(|f| f.used_rows()).sum::<usize>();
    println!(
        "loaded {} training and {} validation samples in {load_s:.3} s; fit in {fit_s:.3} s",
        used(&train),
        used(&validate)
    );
    println!("model: {}", args.out.display());
    for f in figures {
        println!("figure: {}", f.display());
    }
    println!("fit report: {}", report.display());
    Ok(())
}
