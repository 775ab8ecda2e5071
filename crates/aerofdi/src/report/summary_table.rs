//! The first screen of the campaign report: the sensor × method summary table, colour-coded on
//! a fixed scale, with its legend.

use std::fmt::Write as _;

use aerofdi_core::Method;

use super::campaign_figures::method_label;
use super::esc;
use super::findings::{FIP_LEVEL, PAPER_DELAY_S, Summary};

/// Colour classes of the fixed scale, best first (`q3` … `q0`), and `na` for no value.
pub const CSS: &str = ".q3{background:#a8ddb5}.q2{background:#d9f0c4}.q1{background:#fff0b0}\
.q0{background:#f4b6ae}.na{background:#eee;color:#777}\
table.sum td,table.sum th{padding:2px 4px;font-size:12px}table.sum td{white-space:nowrap}table.sum td.best{font-weight:bold;\
outline:2px solid #333;outline-offset:-2px}table.sum th.m{border-bottom:3px solid}\
.legend span{display:inline-block;padding:0 6px;margin-right:4px;border:1px solid #bbb}";

/// Class of a percentage where higher is better (FIP, correct declarations).
fn percent_class(v: f64) -> &'static str {
    if !v.is_finite() {
        "na"
    } else if v >= 99.0 {
        "q3"
    } else if v >= FIP_LEVEL {
        "q2"
    } else if v >= 50.0 {
        "q1"
    } else {
        "q0"
    }
}

/// Class of the smallest amplitude isolated at ≥ 80 %, relative to `A_M`.
fn amplitude_class(v: Option<f64>, max_fault: f64) -> &'static str {
    match v {
        None => "q0",
        Some(a) if a <= 0.25 * max_fault => "q3",
        Some(a) if a <= 0.5 * max_fault => "q2",
        Some(_) => "q1",
    }
}

/// Class of a mean delay, seconds.
fn delay_class(v: Option<f64>) -> &'static str {
    match v {
        None => "q0",
        Some(d) if d <= 1.0 => "q3",
        Some(d) if d <= 2.0 => "q2",
        Some(d) if d <= PAPER_DELAY_S => "q1",
        Some(_) => "q0",
    }
}

/// Class of false declarations per flight hour.
fn false_alarm_class(v: f64) -> &'static str {
    if !v.is_finite() {
        "na"
    } else if v <= 0.1 {
        "q3"
    } else if v <= 0.5 {
        "q2"
    } else if v <= 2.0 {
        "q1"
    } else {
        "q0"
    }
}

/// Colour of a method in the figures, as CSS.
fn method_css_color(m: Method) -> String {
    let c = super::campaign_figures::METHOD_COLORS[m.index()];
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Writes the summary table and its legend.
pub fn write(h: &mut String, summary: &Summary, window_s: f64) {
    let endtoend = summary
        .rows
        .iter()
        .any(|r| r.cells.iter().any(|c| c.endtoend_correct_percent.is_some()));
    // Columns per method: FIP at −A_M and +A_M, smallest |A| ≥ 80 %, delay, and the end-to-end one.
    let per_method = if endtoend { 5 } else { 4 };
    h.push_str("<table class=\"sum\" id=\"summary-table\">\n<tr><th class=\"l\" rowspan=\"2\">sensor</th><th rowspan=\"2\">A_M</th>");
    for m in Method::ALL {
        let _ = write!(
            h,
            "<th class=\"m\" colspan=\"{per_method}\" style=\"border-bottom-color:{}\">{}</th>",
            method_css_color(m),
            method_label(m)
        );
    }
    h.push_str("<th class=\"l\" rowspan=\"2\">best</th></tr>\n<tr>");
    for _ in Method::ALL {
        h.push_str(
            "<th title=\"FIP at −A_M\">FIP −A_M</th><th title=\"FIP at +A_M\">FIP +A_M</th>\
             <th title=\"smallest |A| from which FIP ≥ 80 % on both signs\">80 % from</th>\
             <th title=\"mean isolation delay for |A| ≥ A_M/2, ideal detection, seconds\">delay [s]</th>",
        );
        if endtoend {
            h.push_str(
                "<th title=\"end-to-end: onsets at ±A_M whose first declaration is the faulty \
                 sensor\">e2e ok</th>",
            );
        }
    }
    h.push_str("</tr>\n");
    for row in &summary.rows {
        let unit = if row.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", esc(&row.unit))
        };
        let _ = write!(
            h,
            "<tr><td class=\"l\"><a href=\"#s-{}\">{}</a></td><td>{}{unit}</td>",
            super::file_stem(&row.name),
            esc(&row.name),
            row.max_fault
        );
        for m in Method::ALL {
            let c = &row.cells[m.index()];
            let best = if row.best.contains(&m) { " best" } else { "" };
            let (neg, pos) = c.fip_at_max;
            let _ = write!(
                h,
                "<td class=\"{}{best}\">{neg:.1}</td><td class=\"{}{best}\">{pos:.1}</td>",
                percent_class(neg),
                percent_class(pos)
            );
            let _ = write!(
                h,
                "<td class=\"{}{best}\">{}</td>",
                amplitude_class(c.min_amplitude, row.max_fault),
                c.min_amplitude
                    .map_or("—".to_string(), |a| format!("{a:.3}"))
            );
            let _ = write!(
                h,
                "<td class=\"{}{best}\">{}</td>",
                delay_class(c.mean_delay_s),
                c.mean_delay_s
                    .map_or("—".to_string(), |d| format!("{d:.2}"))
            );
            if endtoend {
                let v = c.endtoend_correct_percent.unwrap_or(f64::NAN);
                let _ = write!(
                    h,
                    "<td class=\"{}{best}\">{}</td>",
                    percent_class(v),
                    c.endtoend_correct_percent
                        .map_or("—".to_string(), |v| format!("{v:.0} %"))
                );
            }
        }
        let names: Vec<String> = row.best.iter().map(|m| method_label(*m)).collect();
        let _ = writeln!(h, "<td class=\"l\">{}</td></tr>", names.join(", "));
    }
    if let Some(rates) = summary.false_declarations_per_hour {
        let _ = write!(
            h,
            "<tr><td class=\"l\" colspan=\"2\">false declarations per flight hour</td>"
        );
        for m in Method::ALL {
            let v = rates[m.index()];
            let _ = write!(
                h,
                "<td colspan=\"{per_method}\" class=\"{}\">{v:.2}</td>",
                false_alarm_class(v)
            );
        }
        h.push_str("<td></td></tr>\n");
    }
    h.push_str("</table>\n");
    let _ = writeln!(
        h,
        "<p class=\"legend\">FIP (eq 48) in %: <span class=\"q3\">≥ 99</span><span \
         class=\"q2\">≥ {FIP_LEVEL}</span><span class=\"q1\">≥ 50</span><span class=\"q0\">&lt; \
         50</span> · 80 % from (smallest |A| with FIP ≥ {FIP_LEVEL} % on both signs, in the \
         sensor's unit): <span class=\"q3\">≤ A_M/4</span><span class=\"q2\">≤ A_M/2</span><span \
         class=\"q1\">≤ A_M</span><span class=\"q0\">never</span> · delay (eq 50, mean over |A| ≥ \
         A_M/2, bank started at the onset, {window_s} s window): <span class=\"q3\">≤ 1 \
         s</span><span class=\"q2\">≤ 2 s</span><span class=\"q1\">≤ {PAPER_DELAY_S} \
         s</span><span class=\"q0\">slower or never</span> · outlined bold: the row's best \
         method (smallest 80 % amplitude, then highest FIP at ±A_M, then shortest delay).</p>"
    );
}

/// The summary table as plain text for a terminal: a row per faulty sensor with, per method, the
/// offline FIP (eq 48) at the weaker sign of `±A_M` and, when the end-to-end campaign ran, the
/// share of onsets at `±A_M` whose first declaration is the faulty sensor (weaker sign); then the
/// false declarations per clean flight hour. Columns in [`Method::ALL`] order.
pub fn text(summary: &Summary) -> String {
    let endtoend = summary
        .rows
        .iter()
        .any(|r| r.cells.iter().any(|c| c.endtoend_correct_percent.is_some()));
    let labels: Vec<String> = Method::ALL.into_iter().map(method_label).collect();
    let name_width = summary
        .rows
        .iter()
        .map(|r| r.name.chars().count())
        .chain([6])
        .max()
        .unwrap_or(6);
    let amplitude = |r: &super::findings::SensorRow| {
        if r.unit.is_empty() {
            format!("{}", r.max_fault)
        } else {
            format!("{} {}", r.max_fault, r.unit)
        }
    };
    let a_width = summary
        .rows
        .iter()
        .map(|r| amplitude(r).chars().count())
        .chain([3])
        .max()
        .unwrap_or(3);
    let group = |cells: &mut dyn Iterator<Item = String>| {
        cells
            .map(|c| format!("{c:>8}"))
            .collect::<Vec<_>>()
            .join("")
    };
    let mut t = String::new();
    let pad = name_width + a_width + 2;
    let group_width = 8 * Method::COUNT;
    let _ = write!(t, "{:pad$}{:<group_width$}", "", "  offline FIP at ±A_M, %");
    if endtoend {
        let _ = write!(t, "  end to end, correct first at ±A_M, %");
    }
    t.push('\n');
    let _ = write!(
        t,
        "{:<name_width$}  {:<a_width$}{}",
        "sensor",
        "A_M",
        group(&mut labels.iter().cloned())
    );
    if endtoend {
        let _ = write!(t, "  {}", group(&mut labels.iter().cloned()));
    }
    t.push('\n');
    let percent = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.1}"));
    for row in &summary.rows {
        let _ = write!(
            t,
            "{:<name_width$}  {:<a_width$}{}",
            row.name,
            amplitude(row),
            group(
                &mut row
                    .cells
                    .iter()
                    .map(|c| percent(Some(c.fip_at_max_lowest())))
            )
        );
        if endtoend {
            let _ = write!(
                t,
                "  {}",
                group(
                    &mut row
                        .cells
                        .iter()
                        .map(|c| percent(c.endtoend_correct_percent))
                )
            );
        }
        t.push('\n');
    }
    if let (true, Some(rates)) = (endtoend, summary.false_declarations_per_hour) {
        let _ = writeln!(
            t,
            "{:<width$}  {}",
            "false declarations per clean flight hour",
            group(&mut rates.iter().map(|v| format!("{v:.2}"))),
            width = pad + group_width
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::super::findings::{Cell, SensorRow};
    use super::*;

    fn row(name: &str, fip: f64, e2e: Option<f64>) -> SensorRow {
        let cell = Cell {
            fip_at_max: (fip, fip + 1.0),
            min_amplitude: None,
            mean_delay_s: None,
            endtoend_correct_percent: e2e,
        };
        SensorRow {
            sensor: 0,
            name: name.into(),
            unit: "deg".into(),
            max_fault: 2.0,
            cells: [cell.clone(), cell.clone(), cell.clone(), cell],
            best: vec![],
        }
    }

    #[test]
    fn the_text_table_has_a_line_per_sensor_and_the_weaker_sign() {
        let summary = Summary {
            rows: vec![
                row("alpha", 98.5, Some(100.0)),
                row("a_very_long_name", 10.0, None),
            ],
            false_declarations_per_hour: Some([0.0, 0.5, 1.0, 2.0]),
        };
        let t = text(&summary);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 2 + 2 + 1, "{t}");
        assert!(
            lines[2].starts_with("alpha") && lines[2].contains("98.5"),
            "{t}"
        );
        assert!(!lines[2].contains("99.5"), "the weaker sign: {t}");
        assert!(lines[2].contains("100.0") && lines[3].contains('—'), "{t}");
        assert!(lines[4].contains("2.00"), "{t}");
        // Columns line up: every row is as wide as the header of the methods.
        let width = lines[1].chars().count();
        assert!(
            lines[2..4].iter().all(|l| l.chars().count() == width),
            "{t}"
        );
        let without = Summary {
            rows: vec![row("alpha", 98.5, None)],
            false_declarations_per_hour: None,
        };
        assert!(!text(&without).contains("end to end"));
    }
}
