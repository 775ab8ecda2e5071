//! What a person reads: text tables of a fitted model (the paper's Tables 3–4 and the numbers of
//! Fig. 3), SVG figures, the fit report and the campaign report with its findings.

pub mod campaign_figures;
mod csv;
pub mod figures;
pub mod findings;
pub mod fit_report;
pub mod html;
#[cfg(feature = "png")]
pub mod png;
pub mod summary_table;

/// Whether this build writes PNG figures (the cargo feature `png`), for a caller that refuses
/// `--png` before the campaigns rather than after.
pub const PNG_SUPPORT: bool = cfg!(feature = "png");

use std::fmt::Write;

use crate::model::{ModelFile, SizeRule};

/// Escapes text for HTML.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A sensor name made safe for a file name and an HTML id, and unique: a name of ASCII letters,
/// digits, `-` and `_` is its own stem; any other has those characters kept, the rest replaced by
/// `_`, and `.` and the XXH64 of the name appended, so that `a.b` and `a_b` never share a figure
/// (a safe name has no `.`, so it cannot meet a replaced one).
pub(crate) fn file_stem(name: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_';
    if !name.is_empty() && name.chars().all(safe) {
        return name.to_string();
    }
    let mut kept: String = name
        .chars()
        .map(|c| if safe(c) { c } else { '_' })
        .collect();
    if kept.is_empty() {
        kept.push('_');
    }
    format!(
        "{kept}.{:016x}",
        twox_hash::XxHash64::oneshot(0, name.as_bytes())
    )
}

/// An SVG document without its XML declaration, for inlining.
pub(crate) fn inline(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(k) => &svg[k..],
        None => svg,
    }
}

/// A flight file for the reports: `path (used/rows rows used)`, escaped for HTML.
pub(crate) fn file_entry(path: &std::path::Path, used_rows: usize, rows: usize) -> String {
    format!(
        "{} ({used_rows}/{rows} rows used)",
        esc(&path.display().to_string())
    )
}

/// The flight files of a model, for the reports.
pub(crate) fn file_list(records: &[crate::model::FileRecord]) -> String {
    records
        .iter()
        .map(|r| file_entry(&r.path, r.used_rows, r.rows))
        .collect::<Vec<_>>()
        .join("; ")
}

/// XXH64 (seed 0) of the model's JSON, in hex: names the model a report was made with.
pub fn model_hash(model: &ModelFile) -> String {
    match model.to_json() {
        Ok(json) => format!("{:016x}", twox_hash::XxHash64::oneshot(0, json.as_bytes())),
        Err(_) => "unavailable (the model does not serialise)".to_string(),
    }
}

/// The fit summary as plain text: selected regressors per sensor in entering order (Table 3),
/// their count (Table 4) and train/validation RMSE per sensor (Fig. 3).
pub fn fit_tables(model: &ModelFile) -> String {
    let mut out = String::new();
    let rule = match model.size_rule {
        SizeRule::MinimumValidationRmse => {
            "model size: the nested model with the minimum validation RMSE (§7, Fig. 2)"
        }
        SizeRule::Stepwise => {
            "model size: no validation flights given, so every regressor the stepwise selection \
             kept is used (no overfitting check)"
        }
    };
    let width = model
        .sensors
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(out, "{rule}\n");
    let _ = writeln!(out, "Selected regressors, in entering order (Table 3)");
    for s in &model.selection {
        let list = if s.regressors.is_empty() {
            "(none)".to_string()
        } else {
            s.regressors.join(" ")
        };
        let _ = writeln!(out, "  {:<width$}  {list}", s.sensor);
    }
    let _ = writeln!(
        out,
        "\nRegressors and RMSE per sensor (Table 4, Fig. 3; RMSE in normalised units)"
    );
    let _ = writeln!(
        out,
        "  {:<width$}  {:>8}  {:>9}  {:>10}  {:>14}",
        "sensor", "selected", "stepwise", "train RMSE", "validation RMSE"
    );
    for s in &model.selection {
        let validation = s
            .validation_rmse
            .map_or("-".to_string(), |v| format!("{v:.4}"));
        let converged = if s.stepwise_converged { "" } else { "*" };
        let _ = writeln!(
            out,
            "  {:<width$}  {:>8}  {:>8}{converged:1}  {:>10.4}  {:>14}",
            s.sensor,
            s.regressors.len(),
            s.stepwise_order.len(),
            s.train_rmse,
            validation
        );
    }
    if model.selection.iter().any(|s| !s.stepwise_converged) {
        let _ = writeln!(
            out,
            "  * stepwise selection stopped at max_steps = {} before it settled",
            model.stepwise.max_steps
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::file_stem;

    #[test]
    fn file_stems_are_safe_and_unique() {
        assert_eq!(file_stem("vane_AOA"), "vane_AOA");
        assert_eq!(file_stem("a-b_9"), "a-b_9");
        let names = ["a.b", "a_b", "a/b", "a b", "a\u{b0}b", "", "..", "a_b.0"];
        let stems: Vec<String> = names.iter().map(|n| file_stem(n)).collect();
        for (k, stem) in stems.iter().enumerate() {
            assert!(
                !stem.is_empty()
                    && stem
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
                    && !stem.starts_with('.'),
                "{stem:?}"
            );
            for other in &stems[k + 1..] {
                assert_ne!(stem, other);
            }
        }
    }
}
