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

/// A folder with the configuration and a training and a validation flight.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), CONFIG).unwrap();
    std::fs::write(dir.path().join("train.csv"), flight(3000, 1)).unwrap();
    std::fs::write(dir.path().join("val.csv"), flight(3000, 2)).unwrap();
    dir
}

/// `fit` on train.csv with `validate` as the validation flight, into m.json.
fn fit_with(d: &Path, validate: &str) -> Output {
    aerofdi(
        d,
        &[
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--validate",
            validate,
            "--out",
            "m.json",
        ],
    )
}

fn fit_model(d: &Path) {
    let fit = fit_with(d, "val.csv");
    assert!(fit.status.success(), "{}", text(&fit.stderr));
}

/// A small `evaluate` of m.json on `flights` into `out`.
fn evaluate_args<'a>(out: &'a str, flights: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["evaluate", "--model", "m.json", "--flights"];
    args.extend_from_slice(flights);
    args.extend([
        "--out",
        out,
        "--amplitudes",
        "2",
        "--onsets",
        "2",
        "--skip-online",
    ]);
    args
}

/// Files in `d` whose names mark them as temporaries of an output.
fn temporaries(d: &Path) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n.contains(".old-"))
        .collect()
}

const INJECT: [&str; 7] = [
    "inject",
    "--sensor",
    "a",
    "--amplitude",
    "0.5",
    "--at",
    "150",
];

fn inject(d: &Path, input: &str, output: &str, sensor: &str) -> Output {
    let mut args = INJECT.to_vec();
    args[2] = sensor;
    args.extend(["--input", input, "--output", output]);
    aerofdi(d, &args)
}

#[test]
fn fit_into_a_missing_folder_says_so_before_reading_the_flights() {
    let dir = workspace();
    let d = dir.path();
    let out = aerofdi(
        d,
        &[
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--out",
            "new/m.json",
        ],
    );
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("new: the folder does not exist"),
        "{stderr}"
    );
    // Nothing was fitted: no selection table was printed.
    assert!(
        !text(&out.stdout).contains("Selected regressors"),
        "{}",
        text(&out.stdout)
    );
    assert!(!d.join("new").exists());
}

#[test]
fn an_output_that_is_an_input_is_refused_and_the_input_kept() {
    let dir = workspace();
    let d = dir.path();
    let original = std::fs::read(d.join("val.csv")).unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    std::os::unix::fs::symlink(d.join("val.csv"), d.join("link.csv")).unwrap();
    std::fs::hard_link(d.join("val.csv"), d.join("hard.csv")).unwrap();
    for output in ["val.csv", "./sub/../val.csv", "link.csv", "hard.csv"] {
        let out = inject(d, "val.csv", output, "a");
        assert!(!out.status.success(), "{output}");
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains("refusing to overwrite"),
            "{output}: {stderr}"
        );
        assert_eq!(
            std::fs::read(d.join("val.csv")).unwrap(),
            original,
            "{output}"
        );
    }
    let out = aerofdi(
        d,
        &[
            "convert", "val.csv", "--config", "c.toml", "--out", "val.csv",
        ],
    );
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("refusing to overwrite"),
        "{}",
        text(&out.stderr)
    );
    let out = aerofdi(
        d,
        &[
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--out",
            "train.csv",
        ],
    );
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("refusing to overwrite"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read(d.join("val.csv")).unwrap(), original);
    assert_eq!(
        std::fs::read(d.join("train.csv")).unwrap().len(),
        flight(3000, 1).len()
    );
    assert!(temporaries(d).is_empty(), "{:?}", temporaries(d));
}

#[test]
fn a_failed_inject_leaves_an_existing_output_untouched() {
    let dir = workspace();
    let d = dir.path();
    std::fs::write(d.join("faulty.csv"), "previous result\n").unwrap();
    let out = inject(d, "val.csv", "faulty.csv", "no_such_sensor");
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("no_such_sensor"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("faulty.csv")).unwrap(),
        "previous result\n"
    );
    // Input rows cut off mid-way through the file (a time going back): no partial output.
    let mut csv = flight(3000, 2);
    csv.push_str("1.0,20,1,2,3,4,5\n");
    std::fs::write(d.join("back.csv"), csv).unwrap();
    let out = inject(d, "back.csv", "faulty.csv", "a");
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("back.csv")
            && stderr.contains("line 3002")
            && stderr.contains("does not increase"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("faulty.csv")).unwrap(),
        "previous result\n"
    );
    assert!(temporaries(d).is_empty(), "{:?}", temporaries(d));
    // A good run replaces it whole.
    let out = inject(d, "val.csv", "faulty.csv", "a");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(d.join("faulty.csv")).unwrap();
    assert_eq!(written.lines().count(), 3001);
}

#[test]
fn inject_refuses_duplicate_times_naming_the_line() {
    let dir = workspace();
    let d = dir.path();
    std::fs::write(
        d.join("dup.csv"),
        "time_s,speed,a,b,c,u,v\n0,20,1,2,3,4,5\n0.1,20,1,2,3,4,5\n0.1,20,1,2,3,4,5\n",
    )
    .unwrap();
    let out = inject(d, "dup.csv", "out.csv", "a");
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("dup.csv") && stderr.contains("line 4"),
        "{stderr}"
    );
    assert!(!d.join("out.csv").exists());
}

#[test]
fn the_same_flight_twice_is_an_error_naming_it() {
    let dir = workspace();
    let d = dir.path();
    let out = aerofdi(
        d,
        &[
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--validate",
            "./train.csv",
            "--out",
            "m.json",
        ],
    );
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("train.csv") && stderr.contains("given twice"),
        "{stderr}"
    );
    fit_model(d);
    let out = aerofdi(
        d,
        &[
            "evaluate",
            "--model",
            "m.json",
            "--flights",
            "val.csv",
            "val.csv",
            "--out",
            "r",
        ],
    );
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("given twice"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn fit_evaluate_and_convert_say_segments_and_gap_seconds() {
    let dir = workspace();
    let d = dir.path();
    // 1.5 s of rows missing in the middle of the validation flight: two segments.
    let csv: String = flight(3000, 2)
        .lines()
        .enumerate()
        .filter(|(k, _)| !(1000..1015).contains(k))
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    std::fs::write(d.join("gappy.csv"), csv).unwrap();
    let fit = fit_with(d, "gappy.csv");
    assert!(fit.status.success(), "{}", text(&fit.stderr));
    let stdout = text(&fit.stdout);
    assert!(
        stdout.contains("train.csv: 1 segment(s), 0.000 s in gaps"),
        "{stdout}"
    );
    assert!(
        stdout.contains("gappy.csv: 2 segment(s), 1.600 s in gaps"),
        "{stdout}"
    );
    let out = aerofdi(
        d,
        &[
            "convert",
            "gappy.csv",
            "--config",
            "c.toml",
            "--out",
            "g.csv",
        ],
    );
    assert!(
        text(&out.stdout).contains("2 segment(s)"),
        "{}",
        text(&out.stdout)
    );
    let out = aerofdi(d, &evaluate_args("r", &["gappy.csv"]));
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("2 segment(s)"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn evaluate_replaces_its_folder_whole_and_only_its_own() {
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let evaluate = |out: &str, flight: &str| aerofdi(d, &evaluate_args(out, &[flight]));
    assert!(evaluate("r", "val.csv").status.success());
    std::fs::write(d.join("r/stale.csv"), "from an older run").unwrap();
    let out = evaluate("r", "val.csv");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(d.join("r/report.html").is_file() && !d.join("r/stale.csv").exists());
    // A folder aerofdi did not write is not replaced.
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "keep").unwrap();
    let out = evaluate("mine", "val.csv");
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("not written by aerofdi"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("mine/notes.txt")).unwrap(),
        "keep"
    );
    // Nor one holding an input.
    std::fs::copy(d.join("val.csv"), d.join("r/val.csv")).unwrap();
    let out = evaluate("r", "r/val.csv");
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("refusing to overwrite"),
        "{}",
        text(&out.stderr)
    );
    assert!(temporaries(d).is_empty(), "{:?}", temporaries(d));
}

#[test]
fn ctrl_c_exits_130_and_leaves_the_previous_result_and_no_temporaries() {
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let args = |out: &str| -> Vec<String> {
        evaluate_args(out, &["val.csv"])
            .into_iter()
            .map(String::from)
            .collect()
    };
    let first = aerofdi(d, &args("r").iter().map(String::as_str).collect::<Vec<_>>());
    assert!(first.status.success(), "{}", text(&first.stderr));
    let before = std::fs::read(d.join("r/report.html")).unwrap();
    // A run held, its report written into the staged folder, until `release` exists (the CLI's
    // test-only hook in src/cmd/evaluate.rs), and interrupted once its temporary folder exists:
    // the signal lands in that window however fast the machine is.
    let release = d.join("release");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .current_dir(d)
        .args(args("r"))
        .env("AEROFDI_TEST_HOLD_OUTPUT", &release)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while temporaries(d).is_empty() {
        // A bound on a hang, not on the run's speed.
        assert!(
            started.elapsed().as_secs() < 300,
            "no temporary folder appeared"
        );
        if child.try_wait().unwrap().is_some() {
            panic!("evaluate ended before it could be interrupted");
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    // Should the signal not end it, the held run is released after a while and ends with 0,
    // which fails below rather than hanging the test.
    let interrupted = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() && interrupted.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::fs::write(&release, "").unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert!(temporaries(d).is_empty(), "{:?}", temporaries(d));
    assert_eq!(std::fs::read(d.join("r/report.html")).unwrap(), before);
}

/// Runs `args` with stdout read for one line and then closed, like `| head -1`.
fn closed_after_one_line(d: &Path, args: &[&str]) -> std::process::ExitStatus {
    use std::io::BufRead;
    let mut child = Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .current_dir(d)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    out.status
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let quiet = |status: std::process::ExitStatus| {
        use std::os::unix::process::ExitStatusExt;
        status.code() == Some(0) || status.signal() == Some(13)
    };
    for args in [
        &[
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--out",
            "m2.json",
        ][..],
        &["convert", "val.csv", "--config", "c.toml", "--out", "v.csv"],
        &evaluate_args("r", &["val.csv"])[..],
        &["simulate", "--out", "sim", "--flights", "2", "--train", "1"],
        &["inspect", "val.csv"],
        &["monitor", "--model", "m.json", "--input", "val.csv"],
    ] {
        let status = closed_after_one_line(d, args);
        assert!(quiet(status), "{args:?}: {status:?}");
    }
    // The work is done all the same.
    assert!(d.join("m2.json").is_file() && d.join("r/report.html").is_file());
}

#[test]
fn fit_on_cells_of_1e308_does_not_call_the_column_constant() {
    let dir = workspace();
    let d = dir.path();
    let csv: String = flight(3000, 1)
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 500 || k == 501 {
                // Column c of two used rows: +1e308 and −1e308.
                let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
                cells[4] = if k == 500 { "1e308" } else { "-1e308" }.into();
                cells.join(",") + "\n"
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(d.join("big.csv"), csv).unwrap();
    let out = aerofdi(
        d,
        &[
            "fit", "--config", "c.toml", "--train", "big.csv", "--out", "m.json",
        ],
    );
    let stderr = text(&out.stderr);
    assert!(
        !stderr.contains("constant") && !stderr.contains("inf"),
        "{stderr}"
    );
}

#[test]
fn evaluate_png_writes_every_figure_as_png_beside_its_svg() {
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let mut args = evaluate_args("out", &["val.csv"]);
    args.push("--png");
    let run = aerofdi(d, &args);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let svgs: Vec<String> = std::fs::read_dir(d.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    assert!(!svgs.is_empty());
    for svg in &svgs {
        let png = d.join("out/png").join(svg.replace(".svg", ".png"));
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", png.display());
    }
    // Without `--png` there is no png folder.
    let run = aerofdi(d, &evaluate_args("plain", &["val.csv"]));
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert!(!d.join("plain/png").exists());
}

/// Runs `args` in `d` with stderr (and, with `stdout_full`, stdout too) on `/dev/full`.
fn with_full_streams(d: &Path, args: &[&str], stdout_full: bool) -> std::process::ExitStatus {
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full");
    let stdout = if stdout_full {
        std::process::Stdio::from(full().unwrap())
    } else {
        std::process::Stdio::null()
    };
    Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .current_dir(d)
        .args(args)
        .stdout(stdout)
        .stderr(full().unwrap())
        .status()
        .unwrap()
}

/// Progress and notes on a full stderr are dropped, never a panic (exit 101); a full stdout is an
/// error of the command (exit 1), also never a panic.
#[test]
fn a_full_stderr_or_stdout_never_panics() {
    if !Path::new("/dev/full").exists() {
        println!("skipped: no /dev/full on this machine");
        return;
    }
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let commands: Vec<Vec<&str>> = vec![
        vec![
            "fit",
            "--config",
            "c.toml",
            "--train",
            "train.csv",
            "--out",
            "m2.json",
        ],
        evaluate_args("r", &["val.csv"]),
        vec![
            "inject",
            "--sensor",
            "a",
            "--amplitude",
            "0.5",
            "--at",
            "150",
            "--input",
            "val.csv",
            "--output",
            "bad.csv",
        ],
        vec![
            "monitor",
            "--model",
            "m.json",
            "--input",
            "val.csv",
            "--summary",
        ],
        vec!["export", "--model", "m.json", "--c", "c-out"],
        vec!["inspect", "val.csv"],
        vec!["simulate", "--out", "sim", "--flights", "1", "--train", "1"],
    ];
    for args in &commands {
        let status = with_full_streams(d, args, false);
        assert_eq!(status.code(), Some(0), "{args:?} with a full stderr");
        let status = with_full_streams(d, args, true);
        assert_ne!(
            status.code(),
            Some(101),
            "{args:?} with a full stdout panicked"
        );
    }
}

/// Times may be negative (a flight whose clock starts below zero): the parser accepts them and
/// the command decides.
#[test]
fn negative_times_are_accepted_by_the_parser() {
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let out = aerofdi(
        d,
        &[
            "monitor",
            "--model",
            "m.json",
            "--input",
            "val.csv",
            "--summary",
            "--trigger-at",
            "-5",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = aerofdi(
        d,
        &[
            "inject",
            "--sensor",
            "a",
            "--amplitude",
            "0.5",
            "--at",
            "-5",
            "--until",
            "-1",
            "--input",
            "val.csv",
            "--output",
            "neg.csv",
        ],
    );
    let stderr = text(&out.stderr);
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
    // A negative window reaches the campaign's own check, which names it.
    let mut args = evaluate_args("r", &["val.csv"]);
    args.extend(["--window-s", "-5"]);
    let out = aerofdi(d, &args);
    let stderr = text(&out.stderr);
    assert!(!out.status.success());
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
    assert!(stderr.contains("-5"), "{stderr}");
}

/// Two sensors whose names differ only in characters a file name cannot hold get figures of
/// their own.
#[test]
fn sensors_whose_names_sanitise_alike_never_share_a_figure() {
    let dir = workspace();
    let d = dir.path();
    let config = CONFIG
        .replace("name = \"a\"", "name = \"a.b\"\nsource = \"a\"")
        .replace(
            "name = \"b\"\n",
            "name = \"a_b\"\nsource = \"b\"\nmax_fault = 1.0\n",
        );
    std::fs::write(d.join("c.toml"), config).unwrap();
    fit_model(d);
    let run = aerofdi(d, &evaluate_args("r", &["val.csv"]));
    assert!(run.status.success(), "{}", text(&run.stderr));
    let figures: Vec<String> = std::fs::read_dir(d.join("r"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("fip-"))
        .collect();
    assert_eq!(figures.len(), 2, "{figures:?}");
}

/// Whatever the model's name holds, `export --c` writes C that compiles with -Wall -Werror.
#[test]
fn exported_c_compiles_whatever_the_names_hold() {
    let Some(cc) = ["cc", "gcc", "clang"].into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    }) else {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "no C compiler in CI"
        );
        println!("skipped: no C compiler");
        return;
    };
    let dir = workspace();
    let d = dir.path();
    let config = CONFIG.replace(
        "name = \"cli-test\"",
        "name = \"x */ /* ??/ ??= \\\\ \\\" \\t end\"",
    );
    std::fs::write(d.join("c.toml"), config).unwrap();
    fit_model(d);
    let out = aerofdi(d, &["export", "--model", "m.json", "--c", "c-out"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("../aerofdi-ffi/include");
    let compiled = Command::new(cc)
        .current_dir(d)
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-c",
            "c-out/aerofdi_model.c",
            "-o",
        ])
        .arg(d.join("model.o"))
        .arg("-I")
        .arg(&include)
        .arg("-I")
        .arg(d.join("c-out"))
        .output()
        .unwrap();
    assert!(compiled.status.success(), "{}", text(&compiled.stderr));
}

/// A huge fault amplitude draws its figures (clamped axes) and ends, never a hang.
#[test]
fn an_absurd_max_fault_ends_with_figures_not_a_hang() {
    let dir = workspace();
    let d = dir.path();
    fit_model(d);
    let mut args = evaluate_args("r", &["val.csv"]);
    args.extend(["--max-fault", "a=1e308"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .current_dir(d)
        .args(&args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed().as_secs() > 120 {
            let _ = child.kill();
            panic!("evaluate --max-fault a=1e308 still running after 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    assert_ne!(out.status.code(), Some(101), "{}", text(&out.stderr));
}
