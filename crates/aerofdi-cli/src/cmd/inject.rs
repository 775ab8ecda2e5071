//! `aerofdi inject`: a faulty copy of a CSV flight log (eq 8–9 and further shapes).

use std::io::{BufReader, BufWriter, Write};
use std::path::PathBuf;

use aerofdi::inject::{FaultSpec, Shape, inject_csv};
use aerofdi::output::{StagedFile, refuse_inputs};
use anyhow::{Context, bail};

use crate::console::note;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ShapeName {
    /// x + A from the onset on (eq 9).
    Step,
    /// Drift: a linear ramp from 0 to A over --ramp-s, then held.
    Ramp,
    /// The value freezes at the last value before the onset (no amplitude).
    Stuck,
    /// Extra zero-mean Gaussian noise of standard deviation A (seeded by --seed).
    Noise,
    /// A step of A during the first --duty share of every --period-s.
    Intermittent,
}

#[derive(clap::Args)]
pub struct Args {
    /// CSV flight log to copy.
    #[arg(long)]
    pub input: PathBuf,
    /// Where to write the faulty copy.
    #[arg(long)]
    pub output: PathBuf,
    /// Column of the faulty sensor.
    #[arg(long)]
    pub sensor: String,
    /// Fault amplitude in the sensor's unit (noise: its standard deviation).
    #[arg(long, allow_hyphen_values = true)]
    pub amplitude: Option<f64>,
    /// Onset time, seconds of the time column.
    #[arg(long, allow_hyphen_values = true)]
    pub at: f64,
    /// End of the fault (exclusive); default: the end of the flight.
    #[arg(long, allow_negative_numbers = true)]
    pub until: Option<f64>,
    #[arg(long, value_enum, default_value = "step")]
    pub shape: ShapeName,
    /// Ramp duration, seconds.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub ramp_s: f64,
    /// Intermittent period, seconds.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub period_s: f64,
    /// Intermittent duty cycle, share of the period with the fault on.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub duty: f64,
    /// Seed of the noise shape.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Name of the time column.
    #[arg(long, default_value = "time_s")]
    pub time_column: String,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let amplitude = || {
        args.amplitude
            .context("--amplitude is required for this shape")
    };
    let shape = match args.shape {
        ShapeName::Step => Shape::Step {
            amplitude: amplitude()?,
        },
        ShapeName::Ramp => Shape::Ramp {
            amplitude: amplitude()?,
            ramp_s: args.ramp_s,
        },
        ShapeName::Stuck => {
            if args.amplitude.is_some() {
                bail!("--amplitude does not apply to a stuck sensor (it holds its last value)");
            }
            Shape::Stuck
        }
        ShapeName::Noise => Shape::Noise {
            std: amplitude()?,
            seed: args.seed,
        },
        ShapeName::Intermittent => Shape::Intermittent {
            amplitude: amplitude()?,
            period_s: args.period_s,
            duty: args.duty,
        },
    };
    let fault = FaultSpec {
        sensor: args.sensor.clone(),
        at: args.at,
        until: args.until,
        shape,
    };
    refuse_inputs(&args.output, &[&args.input])?;
    let input = std::fs::File::open(&args.input)
        .with_context(|| format!("opening {}", args.input.display()))?;
    // A bad fault (unknown sensor, …) fails before the commit: an existing output stays.
    let staged = StagedFile::new(&args.output)?;
    let output = std::fs::File::create(staged.path())
        .with_context(|| format!("creating {}", args.output.display()))?;
    let mut writer = BufWriter::new(output);
    let injected = inject_csv(
        BufReader::new(input),
        &mut writer,
        &args.input,
        &args.time_column,
        &fault,
    )
    .map_err(|e| staged.relocate(e))?;
    writer
        .flush()
        .with_context(|| format!("writing {}", args.output.display()))?;
    drop(writer);
    staged.commit()?;
    note!(
        "{}: {} rows of `{}` faulty from t = {} s",
        args.output.display(),
        injected.faulty_rows,
        args.sensor,
        injected.first_time
    );
    Ok(())
}
