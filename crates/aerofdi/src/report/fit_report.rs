//! The fit report, `M.report.html` beside the model file `M.json`: warnings first (a sensor
//! without a useful model, residuals biased on the validation flights, …), the paper's Tables
//! 3–4, the RMSE curves (Fig. 2–3) and, per sensor, the histogram of its fault-free residual on
//! the training and on the validation flights: the flight-to-flight bias is the main effect on
//! real data, and the histograms show it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::findings::NO_MODEL_RMSE;
use super::{esc, figures, file_stem, inline};
use crate::bridge::ModelBuffers;
use crate::data::Flight;
use crate::error::{Error, FigureErrorKind, Result};
use crate::model::{ModelFile, SizeRule};

/// Bins of a residual histogram.
const BINS: usize = 40;

/// Validation bias, in training standard deviations, from which a sensor gets a warning.
pub const BIAS_WARNING_STD: f64 = 0.5;

/// Validation/training spread ratio from which a sensor gets a warning.
pub const SPREAD_WARNING_RATIO: f64 = 1.5;

/// Mean and standard deviation of a sensor's fault-free residual on a set of flights, in the
/// sensor's unit, with the values themselves for the histogram.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResidualStats {
    pub count: usize,
    pub mean: f64,
    pub std: f64,
    pub values: Vec<f64>,
}

impl ResidualStats {
    fn new(values: Vec<f64>) -> ResidualStats {
        let count = values.len();
        let k = count.max(1) as f64;
        let mean = values.iter().sum::<f64>() / k;
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / k;
        ResidualStats {
            count,
            mean,
            std: var.sqrt(),
            values,
        }
    }
}

/// Per sensor (model order), the fault-free residuals `σ_i r_i` of the used, finite samples of
/// `flights`, in the sensor's unit.
pub fn residuals(model: &ModelFile, flights: &[Flight]) -> Result<Vec<ResidualStats>> {
    let buffers = ModelBuffers::new(model);
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); model.n_x()];
    for f in flights {
        model.check_flight(f)?;
        buffers.each_frame(f, |_, frame, _| {
            for (i, (v, r)) in values.iter_mut().zip(frame.residual()).enumerate() {
                v.push(model.sensors[i].std * r);
            }
            Ok(())
        })?;
    }
    Ok(values.into_iter().map(ResidualStats::new).collect())
}

/// A warning of the fit report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Warning {
    pub sensor: Option<String>,
    pub message: String,
}

/// The warnings of a fit, from the model and the residual statistics.
pub fn warnings(
    model: &ModelFile,
    train: &[ResidualStats],
    validate: &[ResidualStats],
) -> Vec<Warning> {
    let mut out = Vec::new();
    if model.size_rule == SizeRule::Stepwise {
        out.push(Warning {
            sensor: None,
            message: "no validation flights: every regressor the stepwise selection kept is \
                      used, with no check for overfitting or for how an unseen flight looks"
                .into(),
        });
    }
    for (i, s) in model.selection.iter().enumerate() {
        let unit = &model.sensors[i].unit;
        let worst = s.validation_rmse.unwrap_or(s.train_rmse);
        if worst >= NO_MODEL_RMSE {
            out.push(Warning {
                sensor: Some(s.sensor.clone()),
                message: format!(
                    "no useful static model: {} RMSE {worst:.2} (1 = predicting the mean); its \
                     faults are isolated only as far as other sensors' models see them",
                    if s.validation_rmse.is_some() {
                        "validation"
                    } else {
                        "training"
                    }
                ),
            });
        }
        if !s.stepwise_converged {
            out.push(Warning {
                sensor: Some(s.sensor.clone()),
                message: format!(
                    "the stepwise selection stopped at max_steps = {} before it settled",
                    model.stepwise.max_steps
                ),
            });
        }
        let (Some(t), Some(v)) = (train.get(i), validate.get(i)) else {
            continue;
        };
        if t.count == 0 || v.count == 0 || t.std == 0.0 {
            continue;
        }
        let shift = (v.mean - t.mean) / t.std;
        if shift.abs() >= BIAS_WARNING_STD {
            out.push(Warning {
                sensor: Some(s.sensor.clone()),
                message: format!(
                    "biased on the validation flights: residual mean {:.4} {unit} against \
                     {:.4} {unit} in training, {shift:+.2} training σ; a fault of that size is \
                     hidden by it or mistaken for it",
                    v.mean, t.mean
                ),
            });
        }
        let ratio = v.std / t.std;
        if ratio >= SPREAD_WARNING_RATIO {
            out.push(Warning {
                sensor: Some(s.sensor.clone()),
                message: format!(
                    "{ratio:.1}× wider on the validation flights (std {:.4} {unit} against {:.4} \
                     {unit}): thresholds set on the training flights fire more often",
                    v.std, t.std
                ),
            });
        }
    }
    out
}

/// Tables 3–4 as an HTML table (shared by the fit and the campaign report).
pub fn tables_3_4(h: &mut String, model: &ModelFile) {
    let rule = match model.size_rule {
        SizeRule::MinimumValidationRmse => "nested model with the minimum validation RMSE (§7)",
        SizeRule::Stepwise => "every regressor the stepwise selection kept (no validation flights)",
    };
    let _ = writeln!(
        h,
        "<p>Model size: {rule}. RMSE in normalised units (eq 47).</p>"
    );
    h.push_str(
        "<table><tr><th class=\"l\">sensor</th><th class=\"l\">selected regressors in entering \
         order (Table 3)</th><th>selected (Table 4)</th><th>stepwise</th><th>train RMSE</th>\
         <th>validation RMSE</th></tr>\n",
    );
    for s in &model.selection {
        let validation = s
            .validation_rmse
            .map_or("—".to_string(), |v| format!("{v:.4}"));
        let converged = if s.stepwise_converged { "" } else { "*" };
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}{converged}</td>\
             <td>{:.4}</td><td>{validation}</td></tr>",
            esc(&s.sensor),
            esc(&s.regressors.join(" ")),
            s.regressors.len(),
            s.stepwise_order.len(),
            s.train_rmse,
        );
    }
    h.push_str("</table>\n");
}

/// Histogram of the training and validation residuals of one sensor as an SVG, as densities on
/// common bins between the 0.5 % and 99.5 % quantiles of both sets.
pub fn histogram_svg(
    name: &str,
    unit: &str,
    train: &ResidualStats,
    validate: &ResidualStats,
) -> Result<String> {
    let err = |message: String| Error::Figure {
        path: format!("histogram-{}.svg", file_stem(name)).into(),
        kind: FigureErrorKind::Drawing { message },
    };
    let mut pooled: Vec<f64> = train
        .values
        .iter()
        .chain(&validate.values)
        .copied()
        .collect();
    pooled.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        if pooled.is_empty() {
            0.0
        } else {
            pooled[((pooled.len() - 1) as f64 * q).round() as usize]
        }
    };
    let (mut lo, mut hi) = (quantile(0.005), quantile(0.995));
    if hi <= lo {
        (lo, hi) = (lo - 1.0, hi + 1.0);
    }
    // Huge or non-finite residuals: bins on a range plotters can draw (see `figures::axis`).
    let range = figures::axis(lo, hi);
    let (lo, hi) = (range.start, range.end);
    let width = (hi - lo) / BINS as f64;
    let density = |s: &ResidualStats| {
        let mut counts = vec![0usize; BINS];
        for v in &s.values {
            let k = ((v - lo) / width).floor();
            if k >= 0.0 && (k as usize) < BINS {
                counts[k as usize] += 1;
            }
        }
        let total = s.count.max(1) as f64;
        counts
            .into_iter()
            .map(|c| c as f64 / total / width)
            .collect::<Vec<f64>>()
    };
    let (dt, dv) = (density(train), density(validate));
    let top = figures::axis(
        0.0,
        dt.iter()
            .chain(&dv)
            .fold(0.0f64, |a, &b| a.max(b))
            .max(1e-12)
            * 1.1,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (420, 280)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let x_desc = if unit.is_empty() {
            "residual".to_string()
        } else {
            format!("residual [{unit}]")
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(name, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..hi, top.clone())
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("density")
            .x_labels(5)
            .y_labels(4)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for (values, color, label) in [
            (&dt, figures::TRAIN, "training"),
            (&dv, figures::VALIDATION, "validation"),
        ] {
            let steps: Vec<(f64, f64)> = values
                .iter()
                .enumerate()
                .flat_map(|(k, &d)| {
                    let (x0, d) = (lo + k as f64 * width, figures::within(&top, d));
                    [(x0, d), ((x0 + width).min(hi), d)]
                })
                .collect();
            chart
                .draw_series(LineSeries::new(steps, color.stroke_width(2)))
                .map_err(|e| err(e.to_string()))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(svg)
}

/// The path of the fit report of the model file `model_path` (`m.json` → `m.report.html`).
pub fn report_path(model_path: &Path) -> PathBuf {
    let stem = model_path
        .file_stem()
        .map_or("model".into(), |s| s.to_string_lossy().into_owned());
    model_path.with_file_name(format!("{stem}.report.html"))
}

/// The fit report page.
pub fn fit_report_html(model: &ModelFile, train: &[Flight], validate: &[Flight]) -> Result<String> {
    let train_stats = residuals(model, train)?;
    let validate_stats = residuals(model, validate)?;
    let warnings = warnings(model, &train_stats, &validate_stats);
    let mut h = String::new();
    let title = if model.name.is_empty() {
        "aerofdi fit report".to_string()
    } else {
        format!("aerofdi fit report: {}", esc(&model.name))
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\n\
         <style>body{{font:14px/1.4 sans-serif;max-width:1300px;margin:auto;padding:0 12px}}\
         table{{border-collapse:collapse;margin:4px 0}}td,th{{border:1px solid #bbb;padding:2px 6px;\
         text-align:right}}th{{background:#eee}}td.l,th.l{{text-align:left}}\
         h2{{font-size:17px;border-bottom:1px solid #ddd}}.grid{{display:grid;\
         grid-template-columns:repeat(3,minmax(0,1fr));gap:6px}}.grid svg,.wide svg{{width:100%;\
         height:auto}}ul.warn li{{color:#8a3a00}}</style></head><body>\n<h1>{title}</h1>\n"
    );
    let _ = writeln!(
        h,
        "<p>{} sensors, {} inputs, sample time {} s. Training: {}. Validation: {}. Fitted by {}; \
         XXH64 of the model JSON {}.</p>",
        model.n_x(),
        model.n_u(),
        model.sample_time,
        super::file_list(&model.training_files),
        if model.validation_files.is_empty() {
            "none".to_string()
        } else {
            super::file_list(&model.validation_files)
        },
        esc(&model.created_by),
        super::model_hash(model)
    );
    h.push_str("<h2>Warnings</h2>\n");
    if warnings.is_empty() {
        h.push_str("<p>None.</p>\n");
    } else {
        h.push_str("<ul class=\"warn\">\n");
        for w in &warnings {
            match &w.sensor {
                Some(s) => {
                    let _ = writeln!(h, "<li><b>{}</b>: {}</li>", esc(s), esc(&w.message));
                }
                None => {
                    let _ = writeln!(h, "<li>{}</li>", esc(&w.message));
                }
            }
        }
        h.push_str("</ul>\n");
    }
    h.push_str("<h2>Selected regressors and model sizes (Tables 3–4)</h2>\n");
    tables_3_4(&mut h, model);
    h.push_str("<h2>RMSE curves (Fig. 2–3)</h2>\n<div class=\"wide\">\n");
    h.push_str(inline(&figures::rmse_vs_regressors_svg(model)?));
    h.push_str(inline(&figures::rmse_per_sensor_svg(model)?));
    h.push_str(
        "</div>\n<h2>Fault-free residuals on training and validation flights</h2>\n<p>Residual \
         σ_i r_i in the sensor's unit; a validation mean away from the training mean is the \
         flight-to-flight bias.</p>\n<table><tr><th class=\"l\">sensor</th><th>training mean</th>\
         <th>training std</th><th>validation mean</th><th>validation std</th>\
         <th>bias [training σ]</th></tr>\n",
    );
    let fmt = |v: f64| {
        if v.is_finite() {
            format!("{v:.4}")
        } else {
            "—".into()
        }
    };
    for (i, s) in model.sensors.iter().enumerate() {
        let (t, v) = (&train_stats[i], &validate_stats[i]);
        let has_validation = v.count > 0;
        let shift = if has_validation && t.std > 0.0 {
            (v.mean - t.mean) / t.std
        } else {
            f64::NAN
        };
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&s.name),
            fmt(t.mean),
            fmt(t.std),
            if has_validation {
                fmt(v.mean)
            } else {
                "—".into()
            },
            if has_validation {
                fmt(v.std)
            } else {
                "—".into()
            },
            fmt(shift)
        );
    }
    h.push_str("</table>\n<div class=\"grid\">\n");
    for (i, s) in model.sensors.iter().enumerate() {
        h.push_str(inline(&histogram_svg(
            &s.name,
            &s.unit,
            &train_stats[i],
            &validate_stats[i],
        )?));
    }
    h.push_str("</div>\n</body></html>\n");
    Ok(h)
}

/// Writes the fit report beside `model_path` and returns its path.
pub fn write_fit_report(
    model: &ModelFile,
    model_path: &Path,
    train: &[Flight],
    validate: &[Flight],
) -> Result<PathBuf> {
    let path = report_path(model_path);
    let html = fit_report_html(model, train, validate)?;
    std::fs::write(&path, html).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}
