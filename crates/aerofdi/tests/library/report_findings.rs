//! The report's statements against the results they are computed from, on synthetic flights: the
//! summary table, the paper's findings, the sensors that need attention and the fit report.

use crate::common;

use std::path::Path;

use aerofdi::evaluate::{self, Evaluation, Settings};
use aerofdi::report::findings::{self, Holds};
use aerofdi::report::fit_report;
use aerofdi::{Config, Flight, ModelFile};
use aerofdi_core::Method;

/// `e` is pure noise: no other signal explains it, so it has no useful model.
const CONFIG: &str = r#"
name = "report"
[data]
time_column = "t"
sample_time = 0.1
[[sensors]]
name = "a"
unit = "deg"
max_fault = 0.8
[[sensors]]
name = "b"
max_fault = 0.8
[[sensors]]
name = "c"
unit = "m/s"
max_fault = 0.05
[[sensors]]
name = "e"
[[inputs]]
name = "u"
[[inputs]]
name = "v"
"#;

/// a = u + v/2, b = a − u, c = 2v (with noise); e = noise; `bias` added to `a` alone.
fn flight(rows: usize, seed: u64, bias: f64) -> Flight {
    common::synthetic_flight("report", rows, seed, |noise| {
        let (u, v) = (noise.next(), noise.next());
        let a = u + 0.5 * v + 0.05 * noise.next();
        let b = a - u + 0.05 * noise.next();
        let c = 2.0 * v + 0.05 * noise.next();
        let e = noise.next();
        (vec![a + bias, b, c, e], vec![u, v])
    })
}

fn model() -> ModelFile {
    let config = Config::parse(CONFIG, Path::new("report.toml")).unwrap();
    aerofdi::fit(&config, &[flight(3000, 1, 0.0)], &[flight(2000, 2, 0.0)]).unwrap()
}

fn evaluation(model: &ModelFile, flights: &[Flight]) -> Evaluation {
    let settings = Settings {
        amplitudes: 10,
        onsets: 3,
        window_s: 2.0,
        measure_time: false,
        ..Settings::default()
    };
    evaluate::evaluate(model, flights, &settings, &|_| {}).unwrap()
}

#[test]
fn the_summary_table_restates_the_campaign_results() {
    let model = model();
    let ev = evaluation(&model, &[flight(800, 3, 0.0)]);
    let summary = findings::summary(&ev);
    assert_eq!(summary.rows.len(), ev.faults.len());
    let min_amplitudes = ev.min_amplitudes(findings::FIP_LEVEL);
    for (row, f) in summary.rows.iter().zip(&ev.faults) {
        assert_eq!(row.sensor, f.sensor);
        for m in Method::ALL {
            let cell = &row.cells[m.index()];
            let curve = ev.fip_curve(m, f.sensor);
            // The curve's ends are ±A_M.
            assert_eq!(cell.fip_at_max.0, curve.first().unwrap().1);
            assert_eq!(cell.fip_at_max.1, curve.last().unwrap().1);
            let (_, _, neg, pos) = min_amplitudes
                .iter()
                .find(|(i, mm, ..)| *i == f.sensor && *mm == m)
                .copied()
                .unwrap();
            let both = match (neg, pos) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
            assert_eq!(cell.min_amplitude, both);
            // The delay is a mean of the points' delays over |A| ≥ A_M/2: within their range.
            let delays: Vec<f64> = ev
                .online
                .as_ref()
                .unwrap()
                .iter()
                .filter(|p| {
                    p.method == m && p.sensor == f.sensor && p.amplitude.abs() >= f.max_fault / 2.0
                })
                .filter_map(|p| p.mean_delay_s())
                .collect();
            match cell.mean_delay_s {
                Some(d) => {
                    let lo = delays.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = delays.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    assert!(lo <= d && d <= hi, "{d} outside [{lo}, {hi}]");
                }
                None => assert!(delays.is_empty()),
            }
        }
        // No method beats the marked best on the ranking key.
        assert!(!row.best.is_empty());
        let key = |c: &findings::Cell| {
            (
                c.min_amplitude.unwrap_or(f64::INFINITY),
                -c.fip_at_max_lowest(),
            )
        };
        let best = key(&row.cells[row.best[0].index()]);
        for c in &row.cells {
            assert!(
                key(c)
                    .partial_cmp(&best)
                    .is_some_and(|o| o != std::cmp::Ordering::Less)
            );
        }
    }
}

#[test]
fn the_papers_findings_follow_from_the_table() {
    let model = model();
    let ev = evaluation(&model, &[flight(800, 3, 0.0)]);
    let summary = findings::summary(&ev);
    let paper = findings::paper_findings(&ev, &summary);
    assert_eq!(
        paper.iter().map(|p| p.key).collect::<String>(),
        "abcd",
        "{paper:?}"
    );
    let all_full = summary
        .rows
        .iter()
        .all(|r| r.cells.iter().all(|c| c.fip_at_max_lowest() == 100.0));
    assert_eq!(paper[0].holds == Holds::Yes, all_full, "{:?}", paper[0]);
    // (d) holds exactly when RBE-Tr has the shortest delay on every sensor.
    let rbe_tr_fastest = summary.rows.iter().all(|r| {
        let d = |m: Method| r.cells[m.index()].mean_delay_s.unwrap_or(f64::INFINITY);
        Method::ALL.into_iter().all(|m| d(Method::RbeTr) <= d(m))
    });
    assert_eq!(
        paper[3].holds == Holds::Yes,
        rbe_tr_fastest,
        "{:?}",
        paper[3]
    );
    if paper[3].holds != Holds::Yes {
        assert!(paper[3].evidence.contains("Why:"), "{}", paper[3].evidence);
    }
}

#[test]
fn a_sensor_without_a_model_and_a_biased_flight_are_named() {
    let model = model();
    let e = model.selection.iter().find(|s| s.sensor == "e").unwrap();
    assert!(e.validation_rmse.unwrap() >= findings::NO_MODEL_RMSE);
    let ev = evaluation(&model, &[flight(800, 3, 0.0)]);
    let attention = findings::attention(&ev, &model, &findings::summary(&ev));
    let line = attention.iter().find(|a| a.sensor == "e").unwrap();
    assert!(line.message.contains("no static model"), "{line:?}");

    // A bias of 0.75 deg on `a`, 0.05 deg short of A_M: where the FIP at ±A_M is low, the
    // attention line blames the bias only if the margin is small in evaluation stds.
    let biased = evaluation(&model, &[flight(800, 3, 0.75)]);
    let attention = findings::attention(&biased, &model, &findings::summary(&biased));
    let fault = &biased.faults[0];
    let (mean, std) = fault.evaluation_residual;
    let margin = (fault.max_fault - mean.abs()) / std;
    if let Some(line) = attention
        .iter()
        .find(|a| a.sensor == "a" && a.message.contains("FIP at ±A_M"))
    {
        assert_eq!(
            line.message.contains("does not explain"),
            margin >= findings::BIAS_MARGIN_STD,
            "{line:?}, margin {margin}"
        );
        assert!(!line.message.contains("only") || margin < findings::BIAS_MARGIN_STD);
    }
}

/// The fit report shows the residuals as fitted, before the monitor's bias tracking (the
/// flight-to-flight bias is what it is there to show); without tracking the campaign's are
/// the same.
#[test]
fn the_fit_report_residuals_are_those_of_the_campaign() {
    let text = CONFIG.to_string() + "[detection]\nbias_time_constant_s = 0\n";
    let config = Config::parse(&text, Path::new("report.toml")).unwrap();
    let model = aerofdi::fit(&config, &[flight(3000, 1, 0.0)], &[flight(2000, 2, 0.0)]).unwrap();
    let flights = [flight(800, 3, 0.2)];
    let ev = evaluation(&model, &flights);
    let stats = fit_report::residuals(&model, &flights).unwrap();
    for f in &ev.faults {
        let s = &stats[f.sensor];
        assert_eq!(s.count, 800);
        approx::assert_relative_eq!(s.mean, f.evaluation_residual.0, max_relative = 1e-9);
        approx::assert_relative_eq!(s.std, f.evaluation_residual.1, max_relative = 1e-9);
    }
    // The 0.2 deg bias on `a` (several training stds) is a warning; `e` has no model.
    let train = fit_report::residuals(&model, &[flight(3000, 1, 0.0)]).unwrap();
    let warnings = fit_report::warnings(&model, &train, &stats);
    let named = |s: &str, text: &str| {
        warnings
            .iter()
            .any(|w| w.sensor.as_deref() == Some(s) && w.message.contains(text))
    };
    assert!(named("a", "biased"), "{warnings:?}");
    assert!(named("e", "no useful static model"), "{warnings:?}");

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    let written =
        fit_report::write_fit_report(&model, &path, &[flight(3000, 1, 0.0)], &flights).unwrap();
    assert_eq!(written, dir.path().join("m.report.html"));
    let html = std::fs::read_to_string(&written).unwrap();
    // Fig. 2, Fig. 3 and one histogram per sensor.
    assert_eq!(html.matches("<svg").count(), 2 + model.n_x());
    assert!(html.contains("biased on the validation flights"));
}
