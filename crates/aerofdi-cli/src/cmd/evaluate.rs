//! `aerofdi evaluate`: fault-injection campaigns on evaluation flights and their report (§8–9).

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerofdi::output::{StagedDir, refuse_inputs_in_dir};
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::console::say;

#[derive(clap::Args)]
pub struct Args {
    /// Model file written by `aerofdi fit`.
    #[arg(long)]
    pub model: PathBuf,
    /// Evaluation flights (read with the model's columns, time and sample rule).
    #[arg(long, required = true, num_args = 1..)]
    pub flights: Vec<PathBuf>,
    /// Output directory (CSV files, SVG figures, report.html).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write every figure as PNG (1280 × 800 px for the campaign figures) into `OUT/png/`.
    #[arg(long)]
    pub png: bool,
    #[command(flatten)]
    pub campaign: CampaignArgs,
}

/// The campaign options shared by `evaluate` and `crossval`.
#[derive(clap::Args)]
pub struct CampaignArgs {
    /// Faulty sensors, comma-separated; default: every sensor with a max_fault.
    #[arg(long, value_delimiter = ',')]
    pub sensors: Vec<String>,
    /// Fault amplitudes per sensor: linspace(-A_M, A_M, N).
    #[arg(long, default_value_t = 50)]
    pub amplitudes: usize,
    /// Fault onsets per evaluation flight (online and end-to-end campaigns).
    #[arg(long, default_value_t = 10)]
    pub onsets: usize,
    /// Observation window after an onset, seconds.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub window_s: f64,
    /// Skip the online and end-to-end campaigns, the false alarms and the belief traces.
    #[arg(long)]
    pub skip_online: bool,
    /// A_M of a sensor, `name=value` in its unit (overrides the model's max_fault).
    #[arg(long, num_args = 1..)]
    pub max_fault: Vec<String>,
    /// Method of the belief traces: maha-pr, maha-tr, rbe-pr or rbe-tr.
    #[arg(long, default_value = "rbe-pr")]
    pub trace_method: String,
    /// Do not measure times, so that the same inputs give byte-identical outputs.
    #[arg(long)]
    pub no_timing: bool,
}

impl Default for CampaignArgs {
    fn default() -> Self {
        CampaignArgs {
            sensors: Vec::new(),
            amplitudes: 50,
            onsets: 10,
            window_s: 10.0,
            skip_online: false,
            max_fault: Vec::new(),
            trace_method: "rbe-pr".into(),
            no_timing: false,
        }
    }
}

impl CampaignArgs {
    /// The library's campaign settings.
    pub fn settings(&self) -> anyhow::Result<aerofdi::evaluate::Settings> {
        let mut max_fault = Vec::new();
        for item in &self.max_fault {
            let Some((name, value)) = item.split_once('=') else {
                bail!("--max-fault `{item}`: expected name=value");
            };
            let value: f64 = value
                .trim()
                .parse()
                .with_context(|| format!("--max-fault `{item}`: `{value}` is not a number"))?;
            max_fault.push((name.trim().to_string(), value));
        }
        let trace_method: aerofdi_core::Method = self
            .trace_method
            .parse()
            .with_context(|| format!("--trace-method `{}`", self.trace_method))?;
        Ok(aerofdi::evaluate::Settings {
            sensors: self.sensors.clone(),
            max_fault,
            amplitudes: self.amplitudes,
            onsets: self.onsets,
            window_s: self.window_s,
            online: !self.skip_online,
            trace_method,
            measure_time: !self.no_timing,
        })
    }
}

/// What `evaluate` did: the campaigns' results, the flights and where the report went.
pub struct Evaluated {
    pub model: aerofdi::ModelFile,
    pub evaluation: aerofdi::evaluate::Evaluation,
    pub flights: Vec<aerofdi::Flight>,
    pub files: usize,
    pub out: PathBuf,
    pub load_s: f64,
    pub report_s: f64,
    pub total_s: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let e = evaluate(args)?;
    let samples: usize = e.flights.iter().map(|f| f.used_rows()).sum();
    say!(
        "{} evaluation flight(s), {samples} used samples, loaded in {:.3} s",
        e.flights.len(),
        e.load_s
    )?;
    for f in &e.flights {
        say!("{}", f.segments_summary(e.model.config.data.segment_gap_s))?;
    }
    say!(
        "{} sensor(s) x {} amplitudes x {} methods",
        e.evaluation.faults.len(),
        e.evaluation.settings.amplitudes,
        aerofdi_core::Method::COUNT
    )?;
    if let Some(t) = &e.evaluation.timings {
        say!(
            "projections {:.3} s, offline campaign {:.3} s{}{}",
            t.projections_s,
            t.offline_s,
            t.online_s
                .map_or(String::new(), |s| format!(", online campaign {s:.3} s")),
            t.endtoend_s
                .map_or(String::new(), |s| format!(", end-to-end campaign {s:.3} s"))
        )?;
    }
    print_summary(&e.evaluation)?;
    say!(
        "report (figures, CSV and HTML) written in {:.3} s",
        e.report_s
    )?;
    say!("campaigns and report in {:.3} s", e.total_s)?;
    say!("wrote {} files in {}", e.files, e.out.display())?;
    say!("report: {}", e.out.join("report.html").display())?;
    Ok(())
}

/// The sensor × method summary of `evaluation` (the report's first table) as text.
pub fn print_summary(evaluation: &aerofdi::evaluate::Evaluation) -> anyhow::Result<()> {
    let summary = aerofdi::report::findings::summary(evaluation);
    crate::console::write(format_args!(
        "{}",
        aerofdi::report::summary_table::text(&summary)
    ))
}

/// Runs the campaigns and writes the report; prints nothing.
pub fn evaluate(args: Args) -> anyhow::Result<Evaluated> {
    if args.png {
        crate::features::require_png()?;
    }
    let model = aerofdi::ModelFile::read(&args.model)?;
    let settings = args.campaign.settings()?;
    let inputs: Vec<&Path> = args.flights.iter().map(PathBuf::as_path).collect();
    aerofdi::data::refuse_repeated_flights(&inputs)?;
    refuse_inputs_in_dir(
        &args.out,
        &[inputs.as_slice(), &[args.model.as_path()]].concat(),
    )?;
    let loading = Instant::now();
    let flights = aerofdi::evaluate::read_flights(&model, &args.flights)?;
    let load_s = loading.elapsed().as_secs_f64();

    // Hidden when stderr is not a terminal.
    let bar = ProgressBar::with_draw_target(Some(6), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{pos}/{len}] {msg}")
            .context("progress bar template")?,
    );
    let started = Instant::now();
    let evaluation = aerofdi::evaluate::evaluate(&model, &flights, &settings, &|stage| {
        bar.inc(1);
        bar.set_message(stage.to_string());
    })?;
    bar.set_message("report");
    // The folder is written whole: an interrupted run leaves the previous one (or none).
    let reporting = Instant::now();
    let staged = StagedDir::new(&args.out)?;
    let options = aerofdi::report::html::ReportOptions { png: args.png };
    let files =
        aerofdi::report::html::write_report_with(&evaluation, &model, staged.path(), options)
            .map_err(|e| staged.relocate(e))?;
    hold_before_commit();
    staged.commit()?;
    let report_s = reporting.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let total_s = started.elapsed().as_secs_f64();
    Ok(Evaluated {
        model,
        evaluation,
        flights,
        files: files.len(),
        out: args.out,
        load_s,
        report_s,
        total_s,
    })
}

/// Test-only: with `AEROFDI_TEST_HOLD_OUTPUT=FILE` in the environment, the report stays written
/// but uncommitted in its staged folder until `FILE` exists, so that the Ctrl-C test
/// (crates/aerofdi-cli/tests/cli/cli.rs) interrupts a run in this window however fast the machine
/// is, instead of relying on a run being slow. Unset, it is one environment lookup.
fn hold_before_commit() {
    if let Some(release) = std::env::var_os("AEROFDI_TEST_HOLD_OUTPUT") {
        while !Path::new(&release).exists() {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
}
