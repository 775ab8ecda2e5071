//! `aerofdi fit`: identification from fault-free flights.

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerofdi::output::{StagedFiles, refuse_inputs};
use anyhow::Context;

use crate::console::say;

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

/// What `fit` did: the model and where it and its figures and report went, the flights it read
/// and how long reading and fitting took.
pub struct Fitted {
    pub model: aerofdi::ModelFile,
    pub out: PathBuf,
    pub figures: Vec<PathBuf>,
    pub report: PathBuf,
    pub train: Vec<aerofdi::Flight>,
    pub validate: Vec<aerofdi::Flight>,
    pub load_s: f64,
    pub fit_s: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let fitted = fit(args)?;
    crate::console::write(format_args!(
        "{}",
        aerofdi::report::fit_tables(&fitted.model)
    ))?;
    say!()?;
    let gap = fitted.model.config.data.segment_gap_s;
    for f in fitted.train.iter().chain(&fitted.validate) {
        say!("{}", f.summary())?;
        say!("{}", f.segments_summary(gap))?;
    }
    say!(
        "loaded {} training and {} validation samples in {:.3} s; fit in {:.3} s",
        used(&fitted.train),
        used(&fitted.validate),
        fitted.load_s,
        fitted.fit_s
    )?;
    say!("model: {}", fitted.out.display())?;
    for f in &fitted.figures {
        say!("figure: {}", f.display())?;
    }
    say!("fit report: {}", fitted.report.display())?;
    Ok(())
}

/// Used samples of `flights`.
pub fn used(flights: &[aerofdi::Flight]) -> usize {
    flights.iter().map(|f| f.used_rows()).sum()
}

/// Fits and writes the model, its figures and its fit report; prints nothing.
pub fn fit(args: Args) -> anyhow::Result<Fitted> {
    let flights: Vec<&Path> = args
        .train
        .iter()
        .chain(&args.validate)
        .map(|p| p.as_path())
        .collect();
    aerofdi::data::refuse_repeated_flights(&flights)?;
    let inputs: Vec<&Path> = flights
        .iter()
        .copied()
        .chain([args.config.as_path()])
        .collect();
    refuse_inputs(&args.out, &inputs)?;
    // Staged first, so that a missing output folder is said before the flights are read.
    let (staged, name) = stage(&args.out)?;
    let config = aerofdi::Config::read(&args.config)?;
    let loading = Instant::now();
    let train = aerofdi::data::read_flights(&args.train, &config)?;
    let validate = aerofdi::data::read_flights(&args.validate, &config)?;
    let load_s = loading.elapsed().as_secs_f64();
    let fitting = Instant::now();
    let model = aerofdi::fit(&config, &train, &validate)?;
    let fit_s = fitting.elapsed().as_secs_f64();
    let (figures, report) =
        write_model(&model, staged, name, &args.out, &inputs, &train, &validate)?;
    Ok(Fitted {
        model,
        out: args.out,
        figures,
        report,
        train,
        validate,
        load_s,
        fit_s,
    })
}

/// A temporary folder beside `out` (whose folder must exist) and the model's file name.
fn stage(out: &Path) -> anyhow::Result<(StagedFiles, &std::ffi::OsStr)> {
    let name = out
        .file_name()
        .with_context(|| format!("--out {}: not a file name", out.display()))?;
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Ok((StagedFiles::new(parent)?, name))
}

/// Writes the model file, its figures and its fit report into the `staged` folder, then moves
/// each into place beside `out`, the model last: each file appears whole, and a model file only
/// with its figures and report. Returns the figures' and the report's paths.
fn write_model(
    model: &aerofdi::ModelFile,
    staged: StagedFiles,
    name: &std::ffi::OsStr,
    out: &Path,
    inputs: &[&Path],
    train: &[aerofdi::Flight],
    validate: &[aerofdi::Flight],
) -> anyhow::Result<(Vec<PathBuf>, PathBuf)> {
    let model_path = staged.path().join(name);
    model
        .write(&model_path)
        .map_err(|e| staged.relocate(e))
        .with_context(|| format!("writing the model to {}", out.display()))?;
    let mut files = aerofdi::report::figures::write_fit_figures(model, &model_path)
        .map_err(|e| staged.relocate(e))?;
    files.push(
        aerofdi::report::fit_report::write_fit_report(model, &model_path, train, validate)
            .map_err(|e| staged.relocate(e))?,
    );
    files.push(model_path);
    for file in &files {
        refuse_inputs(&staged.final_path(file), inputs)?;
    }
    let mut placed = staged.commit(&files)?;
    placed.pop();
    let report = placed
        .pop()
        .context("the fit report was staged, so it is placed")?;
    Ok((placed, report))
}
