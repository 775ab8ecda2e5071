//! `aerofdi demo`: the whole method on the built-in data set — simulate, fit, evaluate, report.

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

fn step(title: &str) -> anyhow::Result<Instant> {
    say!("\n== {title}")?;
    Ok(Instant::now())
}

fn done(started: Instant) -> anyhow::Result<()> {
    say!("   ({:.1} s)", started.elapsed().as_secs_f64())
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let total = Instant::now();
    let data = args.out.join("data");
    let started = step("1/3 simulate 9 flights of a Tecnam P92-class aircraft (aerofdi-sim)")?;
    let summary = simulate::run(simulate::Args {
        out: data.clone(),
        seed: args.seed,
        flights: 9,
        train: 5,
    })?;
    done(started)?;

    let started = step("2/3 fit the sensor models on the training flights (§7)")?;
    let flights = |role: Role| -> Vec<PathBuf> {
        summary
            .files
            .iter()
            .filter(|f| f.role == role)
            .map(|f| f.path.clone())
            .collect()
    };
    let model = args.out.join("model.json");
    fit::run(fit::Args {
        config: summary.config.clone(),
        train: flights(Role::Train),
        validate: flights(Role::Validate),
        out: model.clone(),
    })?;
    done(started)?;

    finish(&args.out, &model, &flights(Role::Validate), total)
}

fn finish(out: &Path, model: &Path, validation: &[PathBuf], total: Instant) -> anyhow::Result<()> {
    let started =
        step("3/3 fault-injection campaigns on the validation flights (§8–9) and report")?;
    let report = out.join("report");
    evaluate::run(evaluate::Args {
        model: model.to_path_buf(),
        flights: validation.to_vec(),
        out: report.clone(),
        png: false,
        campaign: evaluate::CampaignArgs::default(),
    })?;
    done(started)?;
    say!(
        "\ndemo finished in {:.1} s; open {}",
        total.elapsed().as_secs_f64(),
        report.join("report.html").display()
    )?;
    Ok(())
}
