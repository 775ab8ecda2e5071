//! The reports as a new user sees them: rendered by headless Chromium at 1280 px on a simulated
//! 14-sensor data set (the demo's aircraft, fewer flights and amplitudes). The page must raise no
//! error and the campaign report's summary table must lie within the first screen.
//!
//! Chromium is installed by `.ci/run`; outside CI the test is skipped, with the reason printed,
//! when no `chromium` is on the PATH.

use std::path::{Path, PathBuf};
use std::process::Command;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 800;

fn aerofdi(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .args(args)
        .output()
        .expect("run aerofdi");
    assert!(
        out.status.success(),
        "aerofdi {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The browser, or `None` (with the reason printed) outside CI.
fn chromium() -> Option<PathBuf> {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(out) = Command::new("which").arg(name).output()
            && out.status.success()
        {
            let path = String::from_utf8_lossy(&out.stdout).trim().to_string();
            if !path.is_empty() {
                return Some(PathBuf::from(path));
            }
        }
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true and no chromium on the PATH: .ci/run installs it"
    );
    eprintln!("skipping: no chromium on the PATH (apt-get install chromium)");
    None
}

/// What the probe measured in the page: errors raised and the summary table's box.
#[derive(Debug)]
struct Probe {
    errors: Vec<String>,
    /// `(top, bottom, right)` of `#summary-table` in CSS pixels, if present.
    table: Option<(f64, f64, f64)>,
    viewport: (f64, f64),
}

/// Loads a copy of `page` (same folder, so relative links resolve alike) with a probe script
/// that records errors (script errors, failed loads, `console.error`) and the summary table's
/// box, and reads the result from the DOM Chromium dumps.
fn probe(browser: &Path, page: &Path) -> Probe {
    let html = std::fs::read_to_string(page).unwrap();
    let catcher = "<script>window.__errors=[];addEventListener('error',function(e){\
        window.__errors.push((e.message||('failed to load '+(e.target&&(e.target.src||e.target.href))))\
        )},true);var __ce=console.error;console.error=function(){window.__errors.push(\
        Array.prototype.join.call(arguments,' '));__ce.apply(console,arguments)};</script>";
    let report = "<script>addEventListener('load',function(){var t=document.getElementById(\
        'summary-table');var r=t?t.getBoundingClientRect():null;var p=document.createElement('pre');\
        p.id='probe';p.textContent=JSON.stringify({errors:window.__errors,table:r?[r.top,r.bottom,\
        r.right]:null,viewport:[innerWidth,innerHeight]});document.body.appendChild(p)});</script>";
    let probed = html
        .replacen("<head>", &format!("<head>{catcher}"), 1)
        .replacen("</body>", &format!("{report}</body>"), 1);
    let copy = page.with_file_name("probe.html");
    std::fs::write(&copy, probed).unwrap();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            &format!("--window-size={WIDTH},{HEIGHT}"),
            "--virtual-time-budget=5000",
            "--dump-dom",
        ])
        .arg(format!("file://{}", copy.display()))
        .output()
        .expect("run chromium");
    let dom = String::from_utf8_lossy(&out.stdout);
    let start = dom.find("<pre id=\"probe\">").unwrap_or_else(|| {
        panic!(
            "no probe result; chromium said:\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let text = &dom[start + "<pre id=\"probe\">".len()..];
    let text = &text[..text.find("</pre>").unwrap()];
    let text = text
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    Probe {
        errors: v["errors"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e.to_string())
            .collect(),
        table: v["table"]
            .as_array()
            .map(|t| (num(&t[0]), num(&t[1]), num(&t[2]))),
        viewport: (num(&v["viewport"][0]), num(&v["viewport"][1])),
    }
}

#[test]
fn the_reports_render_without_errors_and_the_summary_is_on_the_first_screen() {
    let Some(browser) = chromium() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = d.join("data");
    let s = |p: &Path| p.display().to_string();
    aerofdi(&[
        "simulate",
        "--out",
        &s(&data),
        "--flights",
        "3",
        "--train",
        "2",
    ]);
    let model = d.join("m.json");
    aerofdi(&[
        "fit",
        "--config",
        &s(&data.join("p92.toml")),
        "--train",
        &s(&data.join("train_01.csv")),
        &s(&data.join("train_02.csv")),
        "--validate",
        &s(&data.join("validate_01.csv")),
        "--out",
        &s(&model),
    ]);
    let report = d.join("report");
    aerofdi(&[
        "evaluate",
        "--model",
        &s(&model),
        "--flights",
        &s(&data.join("validate_01.csv")),
        "--out",
        &s(&report),
        "--amplitudes",
        "10",
        "--onsets",
        "2",
        "--no-timing",
    ]);

    let campaign = probe(&browser, &report.join("report.html"));
    assert_eq!(campaign.viewport.0, f64::from(WIDTH), "{campaign:?}");
    assert!(campaign.errors.is_empty(), "{campaign:?}");
    let (top, bottom, right) = campaign.table.expect("the report has a summary table");
    assert!(
        top >= 0.0 && bottom <= campaign.viewport.1 && right <= campaign.viewport.0,
        "the summary table must lie within the first {WIDTH}×{HEIGHT} screen: {campaign:?}"
    );

    let fit = probe(&browser, &d.join("m.report.html"));
    assert!(fit.errors.is_empty(), "{fit:?}");
}
