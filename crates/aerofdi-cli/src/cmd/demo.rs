//! `aerofdi demo`: the whole method on the built-in data set — simulate, fit, evaluate, report —
//! told in one screen: a line per step, the sensor × method summary table, where the report is
//! and what to try next. The long tables are in the report and its CSV files.

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerofdi_sim::Role;

use crate::cmd::{evaluate, fit, simulate};

use crate::console::say;

#[derive(clap::Args)]
pub struct Args {
    /// Folder for the data set, the model and the report.
    #[arg(long, default_value = "aerofdi-demo")]
    pub out: PathBuf,
    /// Seed of the simulated data set.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let total = Instant::now();
    let data = args.out.join("data");
    say!("aerofdi demo: the method of Cartocci et al. (2021) on a simulated light aircraft")?;
    let (summary, seconds) = simulate::simulate(simulate::Args {
        out: data.clone(),
        seed: args.seed,
        flights: 9,
        train: 5,
    })?;
    say!(
        "1/3 simulate  {} flights of a Tecnam P92-class aircraft, {:.0} min training and {:.0} min \
         validation, {seconds:.1} s",
        summary.files.len(),
        summary.total_duration_s(Role::Train) / 60.0,
        summary.total_duration_s(Role::Validate) / 60.0,
    )?;

    let flights = |role: Role| -> Vec<PathBuf> {
        summary
            .files
            .iter()
            .filter(|f| f.role == role)
            .map(|f| f.path.clone())
            .collect()
    };
    let fitted = fit::fit(fit::Args {
        config: summary.config.clone(),
        train: flights(Role::Train),
        validate: flights(Role::Validate),
        out: args.out.join("model.json"),
    })?;
    let rmse: Vec<f64> = fitted
        .model
        .selection
        .iter()
        .filter_map(|s| s.validation_rmse)
        .collect();
    let (lo, hi) = rmse
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    say!(
        "2/3 fit       {} sensor models on {} samples (§7), validation RMSE {lo:.2}–{hi:.2}, {:.1} s",
        fitted.model.n_x(),
        fit::used(&fitted.train),
        fitted.load_s + fitted.fit_s
    )?;

    finish(&args.out, &fitted.out, &flights(Role::Validate), total)
}

fn finish(out: &Path, model: &Path, validation: &[PathBuf], total: Instant) -> anyhow::Result<()> {
    let report = out.join("report");
    let e = evaluate::evaluate(evaluate::Args {
        model: model.to_path_buf(),
        flights: validation.to_vec(),
        out: report.clone(),
        png: false,
        campaign: evaluate::CampaignArgs::default(),
    })?;
    let settings = &e.evaluation.settings;
    say!(
        "3/3 evaluate  steps on {} validation flights, {} amplitudes, {} onsets each (§8–9), {:.1} s",
        e.flights.len(),
        settings.amplitudes,
        settings.onsets,
        e.total_s
    )?;
    say!()?;
    evaluate::print_summary(&e.evaluation)?;
    say!()?;
    say!("offline: share of samples isolated (eq 48) on the faulty flights' own residuals")?;
    say!(
        "end to end: the monitor's own detector and bank, first declaration within {} s",
        settings.window_s
    )?;
    say!(
        "demo finished in {:.1} s; report: {}",
        total.elapsed().as_secs_f64(),
        report.join("report.html").display()
    )?;
    say!(
        "next: aerofdi monitor --model {} --input {} --summary",
        model.display(),
        validation
            .first()
            .map_or("FLIGHT.csv".into(), |p| p.display().to_string())
    )?;
    Ok(())
}
