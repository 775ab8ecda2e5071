//! The campaign report: one self-contained HTML page (inline SVG and CSS, no scripts, no
//! network). Its first screen is the summary table (sensor × method); then what needs attention,
//! which of the paper's findings hold, the settings and provenance, the figures as small
//! multiples (each clickable to a large version), the model (Tables 3–4, Fig. 2–3), the tables of
//! the campaigns and a measured Table 1. Everything it states is computed in [`super::findings`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use aerofdi_core::Method;

use super::campaign_figures::{self, method_label};
use super::findings::{self, FIP_LEVEL, Holds};
use super::{esc, figures, file_stem, fit_report, inline, summary_table};
use crate::error::{Error, Result};
use crate::evaluate::Evaluation;
use crate::model::ModelFile;

fn fmt_opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    match v {
        Some(v) => format!("{v:.digits$}{}", if unit.is_empty() { "" } else { " " }) + unit,
        None => "—".to_string(),
    }
}

/// The figure kinds of the small-multiples grid, `(file name prefix, column title)`.
const FIGURE_KINDS: [(&str, &str); 4] = [
    ("fip", "FIP vs amplitude (Fig. 4–6)"),
    ("rfre", "RFRE vs amplitude (Fig. 7–9)"),
    ("delay", "isolation delay vs amplitude (Fig. 13–15)"),
    ("beliefs", "belief traces (Fig. 10–12)"),
];

/// All figures of the report, `(file name, SVG)`.
pub fn figures(ev: &Evaluation, model: &ModelFile) -> Result<Vec<(String, String)>> {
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

/// What [`write_report_with`] writes besides the CSV files, the SVG figures and `report.html`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReportOptions {
    /// PNG versions of the figures in `png/` (needs the cargo feature `png`).
    pub png: bool,
}

/// Writes the CSV files, the SVG figures and `report.html` into `dir`; returns the paths.
pub fn write_report(ev: &Evaluation, model: &ModelFile, dir: &Path) -> Result<Vec<PathBuf>> {
    write_report_with(ev, model, dir, ReportOptions::default())
}

/// [`write_report`] with `options`.
pub fn write_report_with(
    ev: &Evaluation,
    model: &ModelFile,
    dir: &Path,
    options: ReportOptions,
) -> Result<Vec<PathBuf>> {
    let mut written = ev.write_csv(dir)?;
    let figs = figures(ev, model)?;
    for (name, svg) in &figs {
        let path = dir.join(name);
        std::fs::write(&path, svg).map_err(|e| Error::io(&path, e))?;
        written.push(path);
    }
    if options.png {
        written.extend(png_figures(&figs, dir)?);
    }
    let csv: Vec<String> = written
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let path = dir.join("report.html");
    std::fs::write(&path, report_html(ev, model, &figs, &csv)).map_err(|e| Error::io(&path, e))?;
    written.push(path);
    Ok(written)
}

#[cfg(feature = "png")]
fn png_figures(figs: &[(String, String)], dir: &Path) -> Result<Vec<PathBuf>> {
    super::png::write_pngs(figs, dir)
}

#[cfg(not(feature = "png"))]
fn png_figures(_figs: &[(String, String)], dir: &Path) -> Result<Vec<PathBuf>> {
    Err(Error::output(
        dir.join("png"),
        crate::error::OutputErrorKind::NoPngSupport,
    ))
}

/// A clickable figure: a thumbnail that a click turns into a large overlay (a hidden checkbox,
/// no script); `id` must be unique in the page.
fn zoomable(h: &mut String, id: &str, svg: &str) {
    let _ = write!(
        h,
        "<input type=\"checkbox\" class=\"zoom\" id=\"z-{id}\"><label class=\"fig\" \
         for=\"z-{id}\" title=\"click to enlarge\">{}</label>",
        inline(svg)
    );
}

fn figure<'a>(figs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    figs.iter()
        .find(|(n, _)| n == name)
        .map(|(_, svg)| svg.as_str())
}

const STYLE: &str = "body{font:14px/1.4 sans-serif;margin:0;display:flex;color:#222}\
nav{position:sticky;top:0;height:100vh;overflow:auto;flex:0 0 150px;background:#f5f5f5;\
border-right:1px solid #ddd;padding:8px;font-size:13px;box-sizing:border-box}\
nav a{display:block;text-decoration:none;color:#124;padding:1px 0}nav a.sub{padding-left:10px}\
main{flex:1;min-width:0;padding:0 14px 40px;max-width:1400px}h1{font-size:20px;margin:10px 0 4px}\
h2{font-size:17px;margin:18px 0 6px;border-bottom:1px solid #ddd}h3{font-size:15px;margin:10px 0 4px}\
table{border-collapse:collapse;margin:4px 0}td,th{border:1px solid #bbb;padding:2px 6px;\
text-align:right}th{background:#eee}td.l,th.l{text-align:left}p{margin:4px 0}\
.grid{display:grid;grid-template-columns:repeat(4,minmax(0,1fr));gap:6px}\
.grid2{display:grid;grid-template-columns:repeat(2,minmax(0,1fr));gap:6px}\
.zoom{display:none}.fig{display:block;cursor:zoom-in;border:1px solid #ddd}\
.fig svg{display:block;width:100%;height:auto}\
.zoom:checked+.fig{position:fixed;top:3vh;left:3vw;width:94vw;height:94vh;z-index:9;\
background:#fff;cursor:zoom-out;box-shadow:0 0 0 100vmax rgba(0,0,0,.55)}\
.zoom:checked+.fig svg{width:100%;height:100%}\
dl.prov{display:grid;grid-template-columns:max-content 1fr;gap:1px 10px;margin:4px 0}\
dl.prov dt{font-weight:bold}dl.prov dd{margin:0}ul.att li,ul.paper li{margin:2px 0}\
.holds-yes{color:#17602a}.holds-no{color:#a01818}.holds-part{color:#8a5a00}";

/// The report page; `figs` from [`figures()`], `csv` the names of the CSV files beside it.
pub fn report_html(
    ev: &Evaluation,
    model: &ModelFile,
    figs: &[(String, String)],
    csv: &[String],
) -> String {
    let summary = findings::summary(ev);
    let attention = findings::attention(ev, model, &summary);
    let paper = findings::paper_findings(ev, &summary);

    let mut h = String::new();
    let title = if model.name.is_empty() {
        "aerofdi campaign report".to_string()
    } else {
        format!("aerofdi campaign report: {}", esc(&model.name))
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width\"><title>{title}</title>\n\
         <style>{STYLE}{}</style></head><body>\n",
        summary_table::CSS
    );
    toc(&mut h, ev);
    let _ = writeln!(
        h,
        "<main>\n<h1 id=\"top\">{title}</h1>\n<p>Does it work, for which sensors, with which \
         method: fault isolation (offline, §8) and isolation delay (online, ideal detection, §9) \
         after Cartocci et al., <i>Sensors</i> 21 (2021) 1645; {} evaluation flight(s), {} used \
         samples.</p>",
        ev.flights.len(),
        ev.flights.iter().map(|f| f.used_rows).sum::<usize>()
    );
    summary_table::write(&mut h, &summary, ev.settings.window_s);
    attention_list(&mut h, &attention);
    paper_list(&mut h, &paper);
    provenance(&mut h, ev, model, csv);
    figure_grid(&mut h, ev, figs);
    model_summary(&mut h, model, figs);
    tables(&mut h, ev);
    table1(&mut h, ev, model);
    h.push_str("</main></body></html>\n");
    h
}

fn toc(h: &mut String, ev: &Evaluation) {
    h.push_str(
        "<nav><b>Contents</b><a href=\"#top\">Summary</a><a href=\"#attention\">Attention</a>\
         <a href=\"#paper\">Paper's findings</a><a href=\"#settings\">Settings, data</a>\
         <a href=\"#figures\">Figures</a>",
    );
    for f in &ev.faults {
        let _ = write!(
            h,
            "<a class=\"sub\" href=\"#s-{}\">{}</a>",
            file_stem(&f.name),
            esc(&f.name)
        );
    }
    h.push_str(
        "<a href=\"#model\">Model (Tables 3–4)</a><a href=\"#tables\">Campaign tables</a>\
         <a href=\"#table1\">Table 1</a></nav>\n",
    );
}

fn attention_list(h: &mut String, attention: &[findings::Attention]) {
    h.push_str("<h2 id=\"attention\">Needs attention</h2>\n");
    if attention.is_empty() {
        h.push_str("<p>Nothing: every sensor has a model, and every campaigned sensor is isolated at ±A_M.</p>\n");
        return;
    }
    h.push_str("<ul class=\"att\">\n");
    for a in attention {
        let _ = writeln!(h, "<li><b>{}</b>: {}</li>", esc(&a.sensor), esc(&a.message));
    }
    h.push_str("</ul>\n");
}

fn paper_list(h: &mut String, paper: &[findings::PaperFinding]) {
    h.push_str(
        "<h2 id=\"paper\">Findings of the paper checked on these data</h2>\n<ul class=\"paper\">\n",
    );
    for p in paper {
        let class = match p.holds {
            Holds::Yes => "holds-yes",
            Holds::No => "holds-no",
            Holds::Partly => "holds-part",
            Holds::NotChecked => "",
        };
        let _ = writeln!(
            h,
            "<li>({}) {}: <b class=\"{class}\">{}</b> — {}.</li>",
            p.key,
            esc(p.claim),
            p.holds.label(),
            esc(&p.evidence)
        );
    }
    h.push_str("</ul>\n");
}

fn provenance(h: &mut String, ev: &Evaluation, model: &ModelFile, csv: &[String]) {
    let s = &ev.settings;
    let rule = model
        .sample_rule
        .as_ref()
        .map_or("all rows".to_string(), |r| r.to_string());
    let flights: Vec<String> = ev
        .flights
        .iter()
        .map(|f| super::file_entry(&f.path, f.used_rows, f.rows))
        .collect();
    let faults: Vec<String> = ev
        .faults
        .iter()
        .map(|f| {
            format!(
                "{}: A_M {} {u}, fault-free residual std {:.4} {u} (training), {:.4} {u} \
                 (evaluation, mean {:.4} {u})",
                esc(&f.name),
                f.max_fault,
                f.residual_std,
                f.evaluation_residual.1,
                f.evaluation_residual.0,
                u = esc(&f.unit)
            )
        })
        .collect();
    let online = if s.online {
        format!(
            "{} onsets per flight, {} s window ({} samples), bank started at the onset (ideal \
             detection); belief threshold {}, α {} (distance methods), traces by {}",
            s.onsets,
            s.window_s,
            ev.window_samples,
            model.bayes.threshold,
            model.bayes.alpha_distance,
            method_label(s.trace_method)
        )
    } else {
        "skipped".to_string()
    };
    let command: Vec<String> = std::env::args().collect();
    let links: Vec<String> = csv
        .iter()
        .map(|n| format!("<a href=\"{0}\">{0}</a>", esc(n)))
        .collect();
    let rows = [
        ("evaluation flights", flights.join("; ")),
        ("training flights", super::file_list(&model.training_files)),
        (
            "validation flights",
            if model.validation_files.is_empty() {
                "none".to_string()
            } else {
                super::file_list(&model.validation_files)
            },
        ),
        (
            "samples",
            format!(
                "{}, sample time {} s, rule: {}",
                ev.flights.iter().map(|f| f.used_rows).sum::<usize>(),
                model.sample_time,
                esc(&rule)
            ),
        ),
        (
            "faults",
            format!(
                "{} amplitudes per sensor, linspace(−A_M, A_M); offline: a step on every used \
                 sample (§8), scored on the faulty flight's own residuals (no bias \
                 compensation). {}",
                s.amplitudes,
                faults.join("; ")
            ),
        ),
        ("online campaign", online),
        (
            "model",
            format!(
                "{} sensors, {} inputs, fitted by {}; XXH64 of its JSON {}",
                model.n_x(),
                model.n_u(),
                esc(&model.created_by),
                super::model_hash(model)
            ),
        ),
        (
            "report",
            format!(
                "aerofdi {}; command line: <code>{}</code>",
                env!("CARGO_PKG_VERSION"),
                esc(&command.join(" "))
            ),
        ),
        ("CSV files", links.join(" ")),
    ];
    h.push_str("<h2 id=\"settings\">Settings and data</h2>\n<dl class=\"prov\">\n");
    for (k, v) in rows {
        let _ = writeln!(h, "<dt>{k}</dt><dd>{v}</dd>");
    }
    h.push_str("</dl>\n");
}

fn figure_grid(h: &mut String, ev: &Evaluation, figs: &[(String, String)]) {
    h.push_str("<h2 id=\"figures\">Figures</h2>\n<p>One row per faulty sensor; colours: ");
    let colours: Vec<String> = Method::ALL
        .into_iter()
        .map(|m| {
            let c = campaign_figures::METHOD_COLORS[m.index()];
            format!(
                "<b style=\"color:#{:02x}{:02x}{:02x}\">{}</b>",
                c.0,
                c.1,
                c.2,
                method_label(m)
            )
        })
        .collect();
    let _ = writeln!(
        h,
        "{} in every figure. FIP (eq 48): share of the used samples whose isolated sensor is \
         the faulty one; RFRE (eq 49): mean |Â − A|/|A| over the correctly isolated samples \
         (clipped at {} %); delay (eq 50): from the onset until the faulty sensor's belief \
         reaches the threshold (no point: never within the window); traces: the faulty \
         sensor's belief at the first flight's mid-point onset for ±A_M, ±A_M/2 and ± the \
         fault-free residual std. Click a figure to enlarge it, click again to close.</p>",
        colours.join(", "),
        campaign_figures::RFRE_TOP
    );
    let kinds: Vec<(&str, &str)> = FIGURE_KINDS
        .into_iter()
        .filter(|(k, _)| ev.online.is_some() || matches!(*k, "fip" | "rfre"))
        .collect();
    h.push_str("<div class=\"grid\">");
    for (_, title) in &kinds {
        let _ = write!(h, "<b>{title}</b>");
    }
    h.push_str("</div>\n");
    for f in &ev.faults {
        let stem = file_stem(&f.name);
        let _ = writeln!(
            h,
            "<h3 id=\"s-{stem}\">{}</h3>\n<div class=\"grid\">",
            esc(&f.name)
        );
        for (kind, _) in &kinds {
            let name = format!("{kind}-{stem}.svg");
            if let Some(svg) = figure(figs, &name) {
                zoomable(h, &format!("{kind}-{stem}"), svg);
            }
        }
        h.push_str("</div>\n");
    }
}

fn model_summary(h: &mut String, model: &ModelFile, figs: &[(String, String)]) {
    h.push_str("<h2 id=\"model\">Model</h2>\n");
    fit_report::tables_3_4(h, model);
    h.push_str("<div class=\"grid2\">\n");
    for name in ["rmse-vs-regressors", "rmse-per-sensor"] {
        if let Some(svg) = figure(figs, &format!("{name}.svg")) {
            zoomable(h, name, svg);
        }
    }
    h.push_str("</div>\n");
}

fn tables(h: &mut String, ev: &Evaluation) {
    let _ = writeln!(
        h,
        "<h2 id=\"tables\">Campaign tables</h2>\n<h3>Offline campaign (§8): smallest |A| from which the FIP stays ≥ \
         {FIP_LEVEL} % (criterion of Table 5)</h3>\n<table><tr><th class=\"l\">sensor</th>\
         <th class=\"l\">method</th><th>negative faults</th><th>positive faults</th></tr>"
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
    let Some(online) = &ev.online else {
        return;
    };
    h.push_str(
        "<h3>Online campaign (§9) at ±A_M, ideal detection</h3>\n<table><tr><th class=\"l\">sensor\
         </th><th class=\"l\">method</th><th>A</th><th>mean delay</th><th>isolated</th>\
         <th>wrong sensor declared</th></tr>\n",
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

fn table1(h: &mut String, ev: &Evaluation, model: &ModelFile) {
    let (n, m) = (model.n_x(), model.n_u());
    let _ = writeln!(
        h,
        "<h2 id=\"table1\">Computational cost (Table 1, measured)</h2>\n<p>n = {n} sensors, m = \
         {m} inputs. This implementation is O(n² + nm) per sample for all four methods (Maha-Pr \
         uses the precomputed S_r⁻¹w̄_j, see docs/method.md in the aerofdi repository). Storage in f64 values: the prepared model \
         (aerofdi-core <code>PreparedModel::storage_len</code>) and the per-sample state (the residual \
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
