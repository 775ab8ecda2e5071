//! `aerofdi monitor`: the online scheme over a flight log or a live telemetry pipe.

use std::io::BufReader;
use std::path::PathBuf;

use aerofdi::stream::{Output, StreamSettings, monitor_csv, monitor_file, reads_whole};
use aerofdi_core::Method;

#[derive(clap::Args)]
pub struct Args {
    /// Model file from `aerofdi fit`.
    #[arg(long)]
    pub model: PathBuf,
    /// Isolation method whose beliefs decide: maha-pr, maha-tr, rbe-pr or rbe-tr.
    #[arg(long, default_value = "rbe-tr", value_parser = parse_method)]
    pub method: Method,
    /// Flight: CSV (read row by row), or `-` for CSV on standard input; ULog (.ulg), DataFlash
    /// (.bin) and Parquet files are read whole through the model's configuration.
    #[arg(long, default_value = "-")]
    pub input: PathBuf,
    /// Print only events: detections, declarations (time, sensor, amplitude, delay since
    /// detection) and clears, and a closing count.
    #[arg(long)]
    pub summary: bool,
    /// Start the Bayesian bank at this time (ideal detection, as in the paper) instead of at the
    /// first detector alarm.
    #[arg(long, allow_negative_numbers = true)]
    pub trigger_at: Option<f64>,
}

fn parse_method(text: &str) -> Result<Method, String> {
    text.parse::<Method>()
        .map_err(|_| format!("`{text}` is not a method: use maha-pr, maha-tr, rbe-pr or rbe-tr"))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let model = aerofdi::ModelFile::read(&args.model)?;
    let settings = StreamSettings {
        method: args.method,
        trigger_at: args.trigger_at,
        output: if args.summary {
            Output::Summary
        } else {
            Output::JsonLines
        },
    };
    let stdout = std::io::stdout().lock();
    if args.input.as_os_str() == "-" {
        let stdin = std::io::stdin().lock();
        monitor_csv(
            &model,
            &args.model,
            settings,
            stdin,
            stdout,
            "<stdin>".as_ref(),
        )?;
    } else if reads_whole(&model, &args.input)? {
        monitor_file(&model, &args.model, settings, &args.input, stdout)?;
    } else {
        let file = std::fs::File::open(&args.input)
            .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
        monitor_csv(
            &model,
            &args.model,
            settings,
            BufReader::new(file),
            stdout,
            &args.input,
        )?;
    }
    Ok(())
}
