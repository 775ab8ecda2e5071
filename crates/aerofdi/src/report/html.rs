//! The campaign report: one self-contained HTML page (inline SVG, no scripts, no network) with the
//! model summary (Tables 3–4, Fig. 2–3), the campaign figures (Fig. 4–15), the table of the
//! smallest amplitudes isolated at 80 % (the criterion of Table 5), a measured Table 1, the
//! settings, and findings computed from the results.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use aerofdi_core::Method;

use super::campaign_figures::{self, method_label};
use super::figures;
use crate::error::{Error, Result};
use crate::evaluate::{Evaluation, Fault};
use crate::model::{Model, SizeRule};

/// FIP level of the amplitude table (Table 5's criterion, §8).
pub const FIP_LEVEL: f64 = 80.0;

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A sensor name made safe for a file name.
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// An SVG document without its XML declaration, for inlining.
fn inline(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(k) => &svg[k..],
        None => svg,
    }
}

fn fmt_opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    match v {
        Some(v) => format!("{v:.digits$}{}", if unit.is_empty() { "" } else { " " }) + unit,
        None => "—".to_string(),
    }
}

/// All figures of the report, `(file name, SVG)`.
pub fn figures(ev: &Evaluation, model: &Model) -> Result<Vec<(String, String)>> {
    let mut out = vec![
        (
            "rmse-vs-regressors.svg".to_string(),
            figures::rmse_vs_regressors_svg(model)?,
        ),
        (
            "rmse-per-sensor.svg".to_string(),
            figures::rmse_per_sensor_svg(model)?,
        ),
    ];
    for f in &ev.faults {
        let stem = file_stem(&f.name);
        out.push((format!("fip-{stem}.svg"), campaign_figures::fip_svg(ev, f)?));
        out.push((
            format!("rfre-{stem}.svg"),
            campaign_figures::rfre_svg(ev, f)?,
        ));
        if ev.online.is_some() {
            out.push((
                format!("delay-{stem}.svg"),
                campaign_figures::delay_svg(ev, f)?,
            ));
            out.push((
                format!("beliefs-{stem}.svg"),
                campaign_figures::trace_svg(ev, f)?,
            ));
        }
    }
    Ok(out)
}

/// Writes the CSV files, the SVG figures and `report.html` into `dir`; returns the paths.
pub fn write_report(ev: &Evaluation, model: &Model, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut written = ev.write_csv(dir)?;
    let figs = figures(ev, model)?;
    for (name, svg) in &figs {
        let path = dir.join(name);
        std::fs::write(&path, svg).map_err(|e| Error::io(&path, e))?;
        written.push(path);
    }
    let path = dir.join("report.html");
    std::fs::write(&path, report_html(ev, model, &figs)).map_err(|e| Error::io(&path, e))?;
    written.push(path);
    Ok(written)
}

fn figure<'a>(figs: &'a [(String, String)], name: &str) -> &'a str {
    figs.iter()
        .find(|(n, _)| n == name)
        .map_or("", |(_, svg)| inline(svg))
}

/// The report page; `figs` from [`figures`].
pub fn report_html(ev: &Evaluation, model: &Model, figs: &[(String, String)]) -> String {
    let mut h = String::new();
    let title = if model.name.is_empty() {
        "aerofdi campaign report".to_string()
    } else {
        format!("aerofdi campaign report: {}", esc(&model.name))
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\n\
         <style>body{{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em;line-height:1.4}}\
         table{{border-collapse:collapse;margin:0.5em 0}}td,th{{border:1px solid #bbb;padding:2px 8px;text-align:right}}\
         th{{background:#eee}}td.l,th.l{{text-align:left}}.figs{{display:flex;flex-wrap:wrap;gap:8px}}\
         .figs svg{{max-width:100%;height:auto}}</style></head><body>\n<h1>{title}</h1>\n"
    );
    let _ = writeln!(
        h,
        "<p>Fault isolation and estimation campaigns after Cartocci et al., <i>Sensors</i> 21 \
         (2021) 1645, §8–9, by {}.</p>",
        esc(&model.created_by)
    );
    findings(&mut h, ev);
    settings(&mut h, ev, model);
    model_summary(&mut h, model, figs);
    offline_section(&mut h, ev, figs);
    if ev.online.is_some() {
        online_section(&mut h, ev, figs);
    }
    table1(&mut h, ev, model);
    h.push_str("</body></html>\n");
    h
}

fn settings(h: &mut String, ev: &Evaluation, model: &Model) {
    let s = &ev.settings;
    h.push_str("<h2>Settings</h2>\n<table>\n");
    let rule = model
        .sample_rule
        .as_ref()
        .map_or("all rows".to_string(), |r| r.to_string());
    let rows = [
        ("sample rule (used samples)", esc(&rule)),
        ("sample time", format!("{} s", model.sample_time)),
        (
            "amplitudes per sensor",
            format!("{} (linspace(−A_M, A_M, {}))", s.amplitudes, s.amplitudes),
        ),
        (
            "offline fault",
            "step on every used sample of every flight (k_f = 1, §8)".to_string(),
        ),
        (
            "online campaign",
            if s.online {
                format!(
                    "{} onsets per flight, observation window {} s ({} samples), bank started at \
                     the onset (ideal detection)",
                    s.onsets, s.window_s, ev.window_samples
                )
            } else {
                "skipped".to_string()
            },
        ),
        (
            "belief threshold, α (distance methods)",
            format!("{}, {}", model.bayes.threshold, model.bayes.alpha_distance),
        ),
        ("trace method", method_label(s.trace_method)),
    ];
    for (k, v) in rows {
        let _ = writeln!(
            h,
            "<tr><th class=\"l\">{k}</th><td class=\"l\">{v}</td></tr>"
        );
    }
    h.push_str(
        "</table>\n<table><tr><th class=\"l\">faulty sensor</th><th>A_M</th>\
                <th>fault-free residual std σ√S_r,ii</th></tr>\n",
    );
    for f in &ev.faults {
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{} {}</td><td>{:.4} {}</td></tr>",
            esc(&f.name),
            f.max_fault,
            esc(&f.unit),
            f.residual_std,
            esc(&f.unit)
        );
    }
    h.push_str(
        "</table>\n<table><tr><th class=\"l\">evaluation flight</th><th>rows</th>\
                <th>used rows</th><th class=\"l\">onset times [s]</th></tr>\n",
    );
    for f in &ev.flights {
        let onsets: Vec<String> = f.onset_times.iter().map(|t| format!("{t:.1}")).collect();
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
            esc(&f.path.display().to_string()),
            f.rows,
            f.used_rows,
            onsets.join(" ")
        );
    }
    h.push_str("</table>\n");
}

fn model_summary(h: &mut String, model: &Model, figs: &[(String, String)]) {
    h.push_str("<h2>Model</h2>\n");
    let files = |records: &[crate::model::FileRecord]| {
        records
            .iter()
            .map(|r| {
                format!(
                    "{} ({} rows, {} used)",
                    esc(&r.path.display().to_string()),
                    r.rows,
                    r.used_rows
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let rule = match model.size_rule {
        SizeRule::MinimumValidationRmse => "nested model with the minimum validation RMSE (§7)",
        SizeRule::Stepwise => "every regressor the stepwise selection kept (no validation flights)",
    };
    let _ = writeln!(
        h,
        "<p>{} sensors, {} inputs. Training: {}. Validation: {}. Model size: {rule}.</p>",
        model.n_x(),
        model.n_u(),
        files(&model.training_files),
        if model.validation_files.is_empty() {
            "none".to_string()
        } else {
            files(&model.validation_files)
        }
    );
    h.push_str(
        "<h3>Selected regressors in entering order (Table 3) and model sizes (Table 4)</h3>\n\
         <table><tr><th class=\"l\">sensor</th><th class=\"l\">regressors</th><th>selected</th>\
         <th>stepwise</th><th>train RMSE</th><th>validation RMSE</th></tr>\n",
    );
    for s in &model.selection {
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td>\
             <td>{:.4}</td><td>{}</td></tr>",
            esc(&s.sensor),
            esc(&s.regressors.join(" ")),
            s.regressors.len(),
            s.stepwise_order.len(),
            s.train_rmse,
            fmt_opt(s.validation_rmse, 4, "")
        );
    }
    h.push_str("</table><p>RMSE in normalised units (eq 47).</p>\n<div class=\"figs\">\n");
    h.push_str(figure(figs, "rmse-vs-regressors.svg"));
    h.push_str(figure(figs, "rmse-per-sensor.svg"));
    h.push_str("</div>\n");
}

fn offline_section(h: &mut String, ev: &Evaluation, figs: &[(String, String)]) {
    h.push_str(
        "<h2>Offline campaign (§8): fault isolation percentage and reconstruction error</h2>\n\
         <p>FIP (eq 48): share of the used samples whose isolated sensor is the faulty one. RFRE \
         (eq 49): mean |Â − A|/|A| over the correctly isolated samples (drawn up to 100 %; see \
         offline.csv for all values).</p>\n",
    );
    for f in &ev.faults {
        let stem = file_stem(&f.name);
        let _ = writeln!(h, "<h3>{}</h3>\n<div class=\"figs\">", esc(&f.name));
        h.push_str(figure(figs, &format!("fip-{stem}.svg")));
        h.push_str(figure(figs, &format!("rfre-{stem}.svg")));
        h.push_str("</div>\n");
    }
    let _ = writeln!(
        h,
        "<h3>Smallest |A| from which the FIP stays ≥ {FIP_LEVEL} % (criterion of Table 5)</h3>\n\
         <table><tr><th class=\"l\">sensor</th><th class=\"l\">method</th><th>negative faults</th>\
         <th>positive faults</th></tr>"
    );
    for (i, method, neg, pos) in ev.min_amplitudes(FIP_LEVEL) {
        let unit = ev
            .faults
            .iter()
            .find(|f| f.sensor == i)
            .map_or("", |f| f.unit.as_str());
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td></tr>",
            esc(ev.sensor_name(i)),
            method_label(method),
            fmt_opt(neg, 4, unit),
            fmt_opt(pos, 4, unit)
        );
    }
    h.push_str("</table><p>— : not reached even at A_M.</p>\n");
}

fn online_section(h: &mut String, ev: &Evaluation, figs: &[(String, String)]) {
    h.push_str(
        "<h2>Online campaign (§9): isolation delay and belief traces</h2>\n\
         <p>Delay (eq 50): time from the onset until the faulty sensor's belief first reaches the \
         threshold, averaged over the onsets where it does within the window (no point: none \
         did). The traces show the faulty sensor's belief at the flight's mid-point onset for \
         ±A_M, ±A_M/2 and ± the fault-free residual std.</p>\n",
    );
    for f in &ev.faults {
        let stem = file_stem(&f.name);
        let _ = writeln!(h, "<h3>{}</h3>\n<div class=\"figs\">", esc(&f.name));
        h.push_str(figure(figs, &format!("delay-{stem}.svg")));
        h.push_str(figure(figs, &format!("beliefs-{stem}.svg")));
        h.push_str("</div>\n");
    }
    let Some(online) = &ev.online else {
        return;
    };
    h.push_str(
        "<table><tr><th class=\"l\">sensor</th><th class=\"l\">method</th><th>A</th>\
         <th>mean delay</th><th>isolated</th><th>wrong sensor declared</th></tr>\n",
    );
    for f in &ev.faults {
        for method in Method::ALL {
            for p in online.iter().filter(|p| {
                p.method == method && p.sensor == f.sensor && (p.amplitude.abs() == f.max_fault)
            }) {
                let _ = writeln!(
                    h,
                    "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{} {}</td><td>{}</td>\
                     <td>{:.0} %</td><td>{:.0} %</td></tr>",
                    esc(&f.name),
                    method_label(method),
                    p.amplitude,
                    esc(&f.unit),
                    fmt_opt(p.mean_delay_s(), 2, "s"),
                    p.isolated_percent(),
                    p.wrong_percent()
                );
            }
        }
    }
    h.push_str("</table>\n");
}

fn table1(h: &mut String, ev: &Evaluation, model: &Model) {
    let (n, m) = (model.n_x(), model.n_u());
    let _ = writeln!(
        h,
        "<h2>Computational cost (Table 1, measured)</h2>\n<p>n = {n} sensors, m = {m} inputs. \
         This implementation is O(n² + nm) per sample for all four methods (Maha-Pr uses the \
         precomputed S_r⁻¹w̄_j, method notes). Storage in f64 values: the prepared model \
         (aerofdi-core <code>Model::storage_len</code>) and the per-sample state (the residual \
         frame <code>Frame::len</code>, the errors and the bank's log-odds). Time: load of one raw \
         sample + isolation + bank update by the core, best of three passes over the evaluation \
         samples, on the machine that wrote this report.</p>\n\
         <table><tr><th class=\"l\">method</th><th>paper: complexity</th><th>paper: memory</th>\
         <th>model storage</th><th>per-sample state</th><th>time per sample</th></tr>"
    );
    for method in Method::ALL {
        let (complexity, memory) = match method {
            Method::MahaPr => ("O(n³)", "6n"),
            Method::MahaTr => ("O(n²)", "6n"),
            Method::RbePr | Method::RbeTr => ("O(n²)", "3n"),
        };
        let time = ev.timings.as_ref().map_or("not measured".to_string(), |t| {
            format!("{:.0} ns", t.per_sample_ns[method.index()])
        });
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{complexity}</td><td>{memory}</td><td>{}</td>\
             <td>{}</td><td>{time}</td></tr>",
            method_label(method),
            ev.storage.0,
            ev.storage.1
        );
    }
    h.push_str("</table>\n");
    if let Some(t) = &ev.timings {
        let _ = writeln!(
            h,
            "<p>Campaign times: projections {:.3} s, offline campaign {:.3} s{}.</p>",
            t.projections_s,
            t.offline_s,
            t.online_s
                .map_or(String::new(), |s| format!(", online campaign {s:.3} s"))
        );
    }
}

/// Per method, a score and the methods ranked by it (lower is better; `None` last).
fn ranking(scores: [Option<f64>; 4]) -> Vec<(Method, Option<f64>)> {
    let mut r: Vec<(Method, Option<f64>)> = Method::ALL.into_iter().zip(scores).collect();
    r.sort_by(|a, b| match (a.1, b.1) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    });
    r
}

fn list(r: &[(Method, Option<f64>)], digits: usize, unit: &str) -> String {
    r.iter()
        .map(|(m, v)| format!("{} {}", method_label(*m), fmt_opt(*v, digits, unit)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for v in values {
        sum += v;
        count += 1;
    }
    (count > 0).then(|| sum / count as f64)
}

/// The findings: computed from the results, per sensor and overall.
fn findings(h: &mut String, ev: &Evaluation) {
    h.push_str("<h2>Findings</h2>\n<ul>\n");
    let mut wins = [0usize; 4];
    for f in &ev.faults {
        let _ = write!(h, "<li><b>{}</b>: ", esc(&f.name));
        isolation_finding(h, ev, f, &mut wins);
        estimation_finding(h, ev, f);
        delay_finding(h, ev, f);
        h.push_str("</li>\n");
    }
    h.push_str("</ul>\n");
    let best = wins.iter().copied().max().unwrap_or(0);
    if ev.faults.len() > 1 && best == 0 {
        let _ = writeln!(
            h,
            "<p>On none of the {} sensors does a method keep FIP ≥ {FIP_LEVEL} % on both signs up \
             to A_M.</p>",
            ev.faults.len()
        );
    } else if ev.faults.len() > 1 {
        let leaders: Vec<String> = Method::ALL
            .into_iter()
            .filter(|m| wins[m.index()] == best)
            .map(method_label)
            .collect();
        let _ = writeln!(
            h,
            "<p>Over the {} sensors, the smallest amplitude isolated at ≥ {FIP_LEVEL} % on both \
             signs is reached by {} on {best} sensor(s).</p>",
            ev.faults.len(),
            leaders.join(" and ")
        );
    }
}

fn isolation_finding(h: &mut String, ev: &Evaluation, f: &Fault, wins: &mut [usize; 4]) {
    let at_max: Vec<(Method, f64)> = Method::ALL
        .into_iter()
        .map(|m| {
            let curve = ev.fip_curve(m, f.sensor);
            let lowest = curve
                .iter()
                .filter(|(a, _)| a.abs() == f.max_fault)
                .map(|(_, fip)| *fip)
                .fold(f64::INFINITY, f64::min);
            (m, lowest)
        })
        .collect();
    let all_full = at_max.iter().all(|(_, v)| *v == 100.0);
    if all_full {
        let _ = write!(
            h,
            "at ±A_M = ±{} {} every method isolates the faulty sensor on 100 % of the samples. ",
            f.max_fault,
            esc(&f.unit)
        );
    } else {
        let parts: Vec<String> = at_max
            .iter()
            .map(|(m, v)| format!("{} {v:.1} %", method_label(*m)))
            .collect();
        let (mean, std) = f.evaluation_residual;
        let _ = write!(
            h,
            "lowest FIP at ±A_M = ±{} {}: {} — not 100 %: on the evaluation flights the \
             fault-free residual of this sensor has mean {mean:.3} {u} and std {std:.3} {u} \
             (training std {:.3} {u}), so A_M is only {:.1} evaluation stds away from the bias \
             on the weaker side; larger A_M (--max-fault) separate the fault further. ",
            f.max_fault,
            esc(&f.unit),
            parts.join(", "),
            f.residual_std,
            (f.max_fault - mean.abs()) / std,
            u = esc(&f.unit)
        );
    }
    // Both signs must hold: the larger of the two sides.
    let mut scores = [None; 4];
    for (i, method, neg, pos) in ev.min_amplitudes(FIP_LEVEL) {
        if i == f.sensor {
            scores[method.index()] = match (neg, pos) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
        }
    }
    let r = ranking(scores);
    if let Some((_, Some(v))) = r.first().copied() {
        let tied: Vec<Method> = r
            .iter()
            .filter(|(_, s)| *s == Some(v))
            .map(|(m, _)| *m)
            .collect();
        for m in &tied {
            wins[m.index()] += 1;
        }
        let names: Vec<String> = tied.into_iter().map(method_label).collect();
        let _ = write!(
            h,
            "FIP ≥ {FIP_LEVEL} % on both signs from |A| = {v:.4} {} with {} (best{}); all: {}. ",
            esc(&f.unit),
            names.join(" and "),
            if names.len() > 1 { ", tied" } else { "" },
            list(&r, 4, &f.unit)
        );
    } else {
        let _ = write!(
            h,
            "no method keeps FIP ≥ {FIP_LEVEL} % on both signs up to A_M. "
        );
    }
    let means: [Option<f64>; 4] =
        Method::ALL.map(|m| mean(ev.fip_curve(m, f.sensor).into_iter().map(|(_, v)| -v)));
    let r = ranking(means);
    let shown: Vec<(Method, Option<f64>)> = r.iter().map(|(m, v)| (*m, v.map(|x| -x))).collect();
    let _ = write!(
        h,
        "Mean FIP over all amplitudes: {}. ",
        list(&shown, 1, "%")
    );
}

fn estimation_finding(h: &mut String, ev: &Evaluation, f: &Fault) {
    let scores: [Option<f64>; 4] = Method::ALL.map(|m| {
        mean(
            ev.offline
                .iter()
                .filter(|p| {
                    p.method == m && p.sensor == f.sensor && p.amplitude.abs() >= f.max_fault / 2.0
                })
                .filter_map(|p| p.rfre_percent()),
        )
    });
    let r = ranking(scores);
    if let Some((best, Some(_))) = r.first().copied() {
        let _ = write!(
            h,
            "Amplitude estimate for |A| ≥ A_M/2: {} is the most accurate (mean RFRE {}). ",
            method_label(best),
            list(&r, 1, "%")
        );
    }
}

fn delay_finding(h: &mut String, ev: &Evaluation, f: &Fault) {
    let Some(online) = &ev.online else {
        return;
    };
    let points = |m: Method| {
        online
            .iter()
            .filter(move |p| p.method == m && p.sensor == f.sensor)
    };
    let isolated: [Option<f64>; 4] =
        Method::ALL.map(|m| mean(points(m).map(|p| -p.isolated_percent())));
    let delays: [Option<f64>; 4] = Method::ALL.map(|m| {
        mean(
            points(m)
                .filter(|p| p.amplitude.abs() >= f.max_fault / 2.0)
                .filter_map(|p| p.mean_delay_s()),
        )
    });
    let r = ranking(delays);
    if let Some((best, Some(_))) = r.first().copied() {
        let _ = write!(
            h,
            "Online, for |A| ≥ A_M/2 {} declares fastest (mean delay {}). ",
            method_label(best),
            list(&r, 2, "s")
        );
    }
    let r = ranking(isolated);
    let shown: Vec<(Method, Option<f64>)> = r.iter().map(|(m, v)| (*m, v.map(|x| -x))).collect();
    let _ = write!(
        h,
        "Share of onsets isolated within the window, over all amplitudes: {}. ",
        list(&shown, 1, "%")
    );
    let wrong: Vec<String> = Method::ALL
        .into_iter()
        .filter_map(|m| {
            let worst = points(m).map(|p| p.wrong_percent()).fold(0.0, f64::max);
            (worst > 0.0).then(|| format!("{} up to {worst:.0} %", method_label(m)))
        })
        .collect();
    if wrong.is_empty() {
        h.push_str("No wrong sensor was declared. ");
    } else {
        let _ = write!(
            h,
            "A wrong sensor was declared first at some amplitudes: {}. ",
            wrong.join(", ")
        );
    }
}
