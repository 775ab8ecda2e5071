//! Cross-validation by flight: each flight in turn is the test flight; the model is fitted on
//! the others (some of them as validation flights, for the model sizes and the monitor's
//! calibration) and the campaigns run on the test flight alone. This is how a user learns how
//! the scheme will do on the next flight: nothing of the test flight reaches the fit or the
//! calibration.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use aerofdi_core::Method;

use crate::config::Config;
use crate::data::Flight;
use crate::error::{Error, EvaluateErrorKind, Result};
use crate::evaluate::{Evaluation, Settings, evaluate};
use crate::model::ModelFile;

/// The flights of one fold, as indices into the flight list.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct FoldPlan {
    pub test: usize,
    pub train: Vec<usize>,
    pub validate: Vec<usize>,
}

/// The folds of `count` flights with `validate_count` validation flights each: flight `j` is the
/// test flight of fold `j`, the `validate_count` flights after it (cyclically) validate, the
/// others train. At least 3 flights and one training flight per fold are needed.
pub fn plan(count: usize, validate_count: usize) -> Result<Vec<FoldPlan>> {
    if count < 3 {
        return Err(Error::evaluate(EvaluateErrorKind::TooFewFlights { count }));
    }
    if validate_count + 2 > count {
        return Err(Error::evaluate(EvaluateErrorKind::ValidateCount {
            validate_count,
            count,
        }));
    }
    Ok((0..count)
        .map(|test| {
            let validate: Vec<usize> = (1..=validate_count).map(|k| (test + k) % count).collect();
            let train = (0..count)
                .filter(|j| *j != test && !validate.contains(j))
                .collect();
            FoldPlan {
                test,
                train,
                validate,
            }
        })
        .collect())
}

/// One fold's model and results.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Fold {
    pub plan: FoldPlan,
    pub test: PathBuf,
    pub model: ModelFile,
    pub evaluation: Evaluation,
}

/// Runs every fold of [`plan`] on `flights` (read with `config`). `progress` is told each fold.
pub fn crossval(
    config: &Config,
    flights: &[Flight],
    validate_count: usize,
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> Result<Vec<Fold>> {
    let plans = plan(flights.len(), validate_count)?;
    let pick = |ix: &[usize]| ix.iter().map(|&j| flights[j].clone()).collect::<Vec<_>>();
    plans
        .into_iter()
        .map(|plan| {
            let test = &flights[plan.test];
            progress(&format!(
                "fold {}: test {}",
                plan.test + 1,
                test.path.display()
            ));
            let model = crate::identify::fit(config, &pick(&plan.train), &pick(&plan.validate))?;
            let evaluation = evaluate(&model, std::slice::from_ref(test), settings, &|_| {})?;
            Ok(Fold {
                test: test.path.clone(),
                plan,
                model,
                evaluation,
            })
        })
        .collect()
}

/// One row of `crossval.csv`: a fold, a method and a faulty sensor.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    pub fold: usize,
    pub test_flight: PathBuf,
    pub method: Method,
    pub sensor: String,
    pub max_fault: f64,
    /// Offline FIP at −A_M and +A_M, percent.
    pub fip: (f64, f64),
    /// End-to-end correct first declarations at −A_M and +A_M, percent.
    pub correct: Option<(f64, f64)>,
    /// End-to-end wrong first declarations at −A_M and +A_M, percent.
    pub wrong: Option<(f64, f64)>,
    /// Mean delay of the correct declarations at ±A_M, seconds.
    pub mean_delay_s: Option<f64>,
    /// The smallest |A| of the campaign with ≥ 60 % correct first declarations at both signs.
    pub min_amplitude_60: Option<f64>,
    pub flight_hours: f64,
    pub false_declarations: Option<usize>,
}

impl Row {
    /// False declarations per flight hour of the test flight.
    pub fn false_declarations_per_hour(&self) -> Option<f64> {
        let d = self.false_declarations?;
        (self.flight_hours > 0.0).then(|| d as f64 / self.flight_hours)
    }
}

/// The rows of every fold, in fold, method, sensor order.
pub fn rows(folds: &[Fold]) -> Vec<Row> {
    let mut rows = Vec::new();
    for (k, fold) in folds.iter().enumerate() {
        let ev = &fold.evaluation;
        for method in Method::ALL {
            let alarms = ev
                .false_alarms
                .as_ref()
                .and_then(|a| a.iter().find(|a| a.method == method));
            for f in &ev.faults {
                let fip = |a: f64| {
                    ev.offline
                        .iter()
                        .find(|p| p.method == method && p.sensor == f.sensor && p.amplitude == a)
                        .map_or(f64::NAN, |p| p.fip_percent())
                };
                let e2e: Vec<_> = ev
                    .endtoend
                    .iter()
                    .flatten()
                    .filter(|p| p.method == method && p.sensor == f.sensor)
                    .collect();
                let at = |a: f64| e2e.iter().find(|p| p.amplitude == a);
                let (neg, pos) = (at(-f.max_fault), at(f.max_fault));
                let both = neg.zip(pos);
                let min_amplitude_60 = f
                    .amplitudes
                    .iter()
                    .filter(|a| **a > 0.0)
                    .find(|&&a| {
                        e2e.iter()
                            .filter(|p| p.amplitude.abs() >= a - 1e-12 * a)
                            .all(|p| p.correct_percent() >= 60.0)
                            && e2e.iter().any(|p| p.amplitude.abs() >= a - 1e-12 * a)
                    })
                    .copied();
                let delays: Vec<f64> = [neg, pos]
                    .into_iter()
                    .flatten()
                    .filter_map(|p| p.mean_delay_s())
                    .collect();
                rows.push(Row {
                    fold: k + 1,
                    test_flight: fold.test.clone(),
                    method,
                    sensor: f.name.clone(),
                    max_fault: f.max_fault,
                    fip: (fip(-f.max_fault), fip(f.max_fault)),
                    correct: both.map(|(n, p)| (n.correct_percent(), p.correct_percent())),
                    wrong: both.map(|(n, p)| (n.wrong_percent(), p.wrong_percent())),
                    mean_delay_s: (!delays.is_empty())
                        .then(|| delays.iter().sum::<f64>() / delays.len() as f64),
                    min_amplitude_60,
                    flight_hours: ev.flights.iter().map(|s| s.used_rows).sum::<usize>() as f64
                        * ev.sample_time
                        / 3600.0,
                    false_declarations: alarms.map(|a| a.declarations),
                });
            }
        }
    }
    rows
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// `crossval.csv`: one row per fold, method and faulty sensor.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "fold,test_flight,method,sensor,max_fault,fip_neg_percent,fip_pos_percent,\
         correct_neg_percent,correct_pos_percent,wrong_neg_percent,wrong_pos_percent,\
         mean_delay_s,min_amplitude_correct_60,flight_hours,false_declarations,\
         false_declarations_per_hour\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.fold,
            r.test_flight.display(),
            r.method,
            r.sensor,
            num(r.max_fault),
            num(r.fip.0),
            num(r.fip.1),
            opt(r.correct.map(|c| c.0)),
            opt(r.correct.map(|c| c.1)),
            opt(r.wrong.map(|c| c.0)),
            opt(r.wrong.map(|c| c.1)),
            opt(r.mean_delay_s),
            opt(r.min_amplitude_60),
            num(r.flight_hours),
            r.false_declarations
                .map_or(String::new(), |d| d.to_string()),
            opt(r.false_declarations_per_hour()),
        );
    }
    out
}

/// A self-contained HTML page with the rows as a table, per fold.
pub fn html(folds: &[Fold], rows: &[Row]) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let pct =
        |v: Option<(f64, f64)>| v.map_or("–".to_string(), |(a, b)| format!("{a:.1} / {b:.1}"));
    let mut out = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>aerofdi \
         cross-validation</title><style>body{font-family:sans-serif;margin:2em}table{border-\
         collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{\
         background:#eee}td:nth-child(-n+2){text-align:left}</style></head><body>\n<h1>\
         Cross-validation by flight</h1>\n<p>Each flight in turn is the test flight: the model \
         is fitted and calibrated on the others and the campaigns run on the test flight \
         alone. Offline FIP and end-to-end shares at −A<sub>M</sub> / +A<sub>M</sub>; false \
         declarations on the fault-free test flight.</p>\n",
    );
    for (k, fold) in folds.iter().enumerate() {
        let name = |ix: &[usize]| {
            ix.iter()
                .map(|&j| (j + 1).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            out,
            "<h2>Fold {}: test {}</h2>\n<p>Training flights {}; validation flights {} (by \
             position in the list).</p>\n<table><tr><th>method</th><th>sensor</th><th>A_M</th>\
             <th>FIP %</th><th>correct %</th><th>wrong %</th><th>mean delay (s)</th><th>\
             smallest |A| with ≥ 60 % correct</th><th>false declarations / h</th></tr>",
            k + 1,
            esc(&fold.test.display().to_string()),
            name(&fold.plan.train),
            name(&fold.plan.validate)
        );
        for r in rows.iter().filter(|r| r.fold == k + 1) {
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.1} / {:.1}</td><td>{}</td><td>{}\
                 </td><td>{}</td><td>{}</td><td>{}</td></tr>",
                r.method,
                esc(&r.sensor),
                num(r.max_fault),
                r.fip.0,
                r.fip.1,
                pct(r.correct),
                pct(r.wrong),
                r.mean_delay_s.map_or("–".into(), |d| format!("{d:.2}")),
                r.min_amplitude_60.map_or("–".into(), |a| format!("{a:.3}")),
                r.false_declarations_per_hour()
                    .map_or("–".into(), |d| format!("{d:.2}")),
            );
        }
        out.push_str("</table>\n");
    }
    out.push_str("</body></html>\n");
    out
}

/// Writes `crossval.csv`, `crossval.html` and, per fold, `fold-K/model.json` and the
/// campaign CSV files into `dir`; returns the paths written.
pub fn write(folds: &[Fold], dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let rows = rows(folds);
    let mut written = Vec::new();
    for (name, text) in [
        ("crossval.csv", csv(&rows)),
        ("crossval.html", html(folds, &rows)),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
        written.push(path);
    }
    for (k, fold) in folds.iter().enumerate() {
        let sub = dir.join(format!("fold-{}", k + 1));
        std::fs::create_dir_all(&sub).map_err(|e| Error::io(&sub, e))?;
        let model = sub.join("model.json");
        fold.model.write(&model)?;
        written.push(model);
        written.extend(fold.evaluation.write_csv(&sub)?);
    }
    Ok(written)
}
