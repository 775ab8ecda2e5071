//! The `aerofdi` binary end to end on small synthetic flights: fit → inject → monitor, and the
//! errors a user sees.

use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Output};

const CONFIG: &str = r#"
name = "cli-test"
[data]
time_column = "time_s"
sample_time = 0.1
use_when = "speed > 10"
[[sensors]]
name = "a"
unit = "deg"
max_fault = 1.0
[[sensors]]
name = "b"
[[sensors]]
name = "c"
[[inputs]]
name = "u"
[[inputs]]
name = "v"
"#;

/// a = u + 0.5 v, b = a − u, c = 2 v (+ small noise); speed is 20 except on the first 10 rows.
fn flight(rows: usize, seed: u64) -> String {
    let mut s = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut csv = String::from("time_s,speed,a,b,c,u,v\n");
    for k in 0..rows {
        let (u, v) = (next(), next());
        let a = u + 0.5 * v + 0.01 * next();
        let b = a - u + 0.01 * next();
        let c = 2.0 * v + 0.01 * next();
        let speed = if k < 10 { 0.0 } else { 20.0 };
        writeln!(csv, "{:.1},{speed},{a},{b},{c},{u},{v}", k as f64 * 0.1).unwrap();
    }
    csv
}

fn aerofdi(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn fit_inject_and_monitor() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), CONFIG).unwrap();
    std::fs::write(d.join("train.csv"), flight(3000, 1)).unwrap();
    std::fs::write(d.join("val.csv"), flight(3000, 2)).unwrap();
    let fit = aerofdi(
        d,
        &[
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--validate",
            "val.csv",
            "--out",
            "m.json",
        ],
    );
    assert!(fit.status.success(), "{}", text(&fit.stderr));
    let stdout = text(&fit.stdout);
    assert!(
        stdout.contains("Selected regressors") && stdout.contains("validation RMSE"),
        "{stdout}"
    );
    for file in [
        "m.json",
        "m.rmse-vs-regressors.svg",
        "m.rmse-per-sensor.svg",
    ] {
        assert!(d.join(file).is_file(), "{file} missing");
    }

    let inject = aerofdi(
        d,
        &[
            "inject",
            "--input",
            "val.csv",
            "--output",
            "faulty.csv",
            "--sensor",
            "a",
            "--amplitude",
            "0.5",
            "--at",
            "150",
        ],
    );
    assert!(inject.status.success(), "{}", text(&inject.stderr));

    let monitor = aerofdi(
        d,
        &[
            "monitor",
            "--model",
            "m.json",
            "--method",
            "rbe-pr",
            "--input",
            "faulty.csv",
            "--summary",
            "--trigger-at",
            "150",
        ],
    );
    assert!(monitor.status.success(), "{}", text(&monitor.stderr));
    let summary = text(&monitor.stdout);
    let amplitude: f64 = summary
        .split("fault declared on a (amplitude ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|a| a.parse().ok())
        .unwrap_or_else(|| panic!("no declaration on `a`: {summary}"));
    assert!((amplitude - 0.5).abs() < 0.05, "{summary}");

    // JSON lines: one per row, unused rows marked.
    let lines = aerofdi(
        d,
        &["monitor", "--model", "m.json", "--input", "faulty.csv"],
    );
    assert!(lines.status.success(), "{}", text(&lines.stderr));
    let rows: Vec<serde_json::Value> = text(&lines.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 3000);
    assert_eq!(rows[0]["used"], false);
    assert_eq!(rows[20]["used"], true);
    assert!(rows[20]["isolations"]["rbe-tr"].is_object());
}

#[test]
fn errors_name_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = aerofdi(
        d,
        &[
            "fit",
            "--config",
            "missing.toml",
            "--train",
            "x.csv",
            "--out",
            "m.json",
        ],
    );
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("missing.toml"),
        "{}",
        text(&out.stderr)
    );

    std::fs::write(d.join("c.toml"), CONFIG).unwrap();
    std::fs::write(d.join("bad.csv"), "time_s,speed,a,b,c,u\n0,20,1,2,3,4\n").unwrap();
    let out = aerofdi(
        d,
        &[
            "fit", "--config", "c.toml", "--train", "bad.csv", "--out", "m.json",
        ],
    );
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("bad.csv") && stderr.contains("column `v` (input) not found"),
        "{stderr}"
    );

    let out = aerofdi(d, &["monitor", "--model", "m.json", "--method", "fastest"]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("`fastest` is not a method"),
        "{}",
        text(&out.stderr)
    );
}
