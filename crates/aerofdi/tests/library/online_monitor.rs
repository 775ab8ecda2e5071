//! The online pieces of the std library: cross-validation folds that never see their test flight,
//! the streaming monitor reading columns exactly as `fit` does, the stream and the owned monitor
//! as thin adapters of the core's session, and the bad inputs of both.

use crate::common;

use std::path::Path;

use aerofdi::crossval::{crossval, plan};
use aerofdi::error::{Allowed, ConfigErrorKind, DataErrorKind, EvaluateErrorKind, Row};
use aerofdi::evaluate::Settings;
use aerofdi::stream::{Output, StreamSettings, monitor_csv};
use aerofdi::{Config, Error};
use aerofdi_core::Method;

const CONFIG: &str = r#"
name = "online"
[data]
time_column = "t"
sample_time = 0.1
[[sensors]]
name = "a"
unit = "deg"
max_fault = 0.6
[[sensors]]
name = "b"
[[sensors]]
name = "c"
max_fault = 1.0
[[inputs]]
name = "u"
[[inputs]]
name = "v"
[detection]
average_s = 0.3
slow_average_s = 1.0
bias_time_constant_s = 5
"#;

fn config(text: &str) -> Config {
    Config::parse(text, Path::new("online.toml")).unwrap()
}

/// a = u + v/2, b = a − u, c = 2v, with noise of size `noise`.
fn flight(rows: usize, seed: u64, noise: f64) -> aerofdi::Flight {
    common::synthetic_flight("online", rows, seed, |n| {
        let (u, v) = (n.next(), n.next());
        let a = u + 0.5 * v + noise * n.next();
        let b = a - u + noise * n.next();
        let c = 2.0 * v + noise * n.next();
        (vec![a, b, c], vec![u, v])
    })
}

fn settings() -> Settings {
    Settings {
        amplitudes: 4,
        onsets: 3,
        window_s: 2.0,
        measure_time: false,
        ..Settings::default()
    }
}

#[test]
fn a_fold_never_sees_its_test_flight() {
    let c = config(CONFIG);
    let flights = vec![
        flight(1200, 1, 0.05),
        flight(1200, 2, 0.05),
        flight(1200, 3, 0.05),
        flight(900, 4, 0.05),
    ];
    let folds = crossval(&c, &flights, 1, &settings(), &|_| {}).unwrap();
    assert_eq!(folds.len(), 4);
    // Another test flight for fold 1 (a different, noisier flight in its place).
    let mut other = flights.clone();
    other[0] = flight(700, 99, 0.2);
    let again = crossval(&c, &other, 1, &settings(), &|_| {}).unwrap();
    // Fold 1 tests flight 0: its model must not change; every other fold trains or validates on
    // flight 0, so theirs must.
    assert_eq!(again[0].model, folds[0].model);
    for k in 1..4 {
        assert_ne!(again[k].model, folds[k].model, "fold {}", k + 1);
    }
    assert_ne!(again[0].evaluation, folds[0].evaluation);
    // Every fold: test, validation and training flights are disjoint and cover all flights.
    for f in &folds {
        let mut all: Vec<usize> = f
            .plan
            .train
            .iter()
            .chain(&f.plan.validate)
            .copied()
            .collect();
        assert!(!all.contains(&f.plan.test));
        all.push(f.plan.test);
        all.sort_unstable();
        assert_eq!(all, vec![0, 1, 2, 3]);
        assert!(f.evaluation.endtoend.is_some() && f.evaluation.false_alarms.is_some());
    }
    let rows = aerofdi::crossval::rows(&folds);
    assert_eq!(rows.len(), 4 * 4 * 2);
    let csv = aerofdi::crossval::csv(&rows);
    assert_eq!(csv.lines().count(), 1 + rows.len());
}

#[test]
fn crossval_bad_input_is_an_error() {
    assert_eq!(
        plan(2, 1).unwrap_err().evaluate_kind(),
        Some(&EvaluateErrorKind::TooFewFlights { count: 2 })
    );
    assert_eq!(
        plan(4, 3).unwrap_err().evaluate_kind(),
        Some(&EvaluateErrorKind::ValidateCount {
            validate_count: 3,
            count: 4
        })
    );
    assert!(plan(4, 2).is_ok());
    // A time constant <= 0 or NaN in the configuration.
    for (key, value) in [
        ("average_s", "0"),
        ("average_s", "nan"),
        ("bias_time_constant_s", "-1"),
        ("slow_average_s", "nan"),
        ("clear_s", "-2"),
        ("threshold_margin", "0.5"),
    ] {
        let bad = CONFIG.replace("[detection]", &format!("[detection]\n{key} = {value}"));
        let bad = bad
            .replace(&format!("\n{key} = 0.3"), "")
            .replace(&format!("\n{key} = 1.0"), "");
        let bad = bad.replace(&format!("\n{key} = 5\n"), "\n");
        let err = Config::parse(&bad, Path::new("bad.toml")).unwrap_err();
        let named = match key {
            "threshold_margin" => "detection.threshold_margin".to_string(),
            _ => format!("detection.{key}"),
        };
        assert!(
            matches!(&err, Error::Config { path: Some(p), key: k, kind: ConfigErrorKind::OutOfRange { allowed, .. } }
                if p == Path::new("bad.toml") && *k == named && *allowed != Allowed::Finite),
            "{key}: {err:?}"
        );
    }
}

/// Writes `flight` as CSV with the columns named and scaled as given: `(name, scale)` per sensor
/// and input, in model order.
fn csv(flight: &aerofdi::Flight, columns: &[(&str, f64)]) -> Vec<u8> {
    let mut out = String::from("t");
    for (name, _) in columns {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for k in 0..flight.rows() {
        out.push_str(&format!("{}", flight.time[k]));
        let values = flight.x_row(k).iter().chain(flight.u_row(k));
        for (v, (_, scale)) in values.zip(columns) {
            out.push_str(&format!(",{}", v * scale));
        }
        out.push('\n');
    }
    out.into_bytes()
}

#[test]
fn a_renamed_rescaled_column_gives_identical_declarations() {
    let plain = config(CONFIG);
    // The same signal `a` read from a column `a_raw` holding it in other units (×100).
    let renamed = config(&CONFIG.replace(
        "name = \"a\"\nunit = \"deg\"",
        "name = \"a\"\nunit = \"deg\"\nsource = \"a_raw\"\nscale = 0.01",
    ));
    let (train, validate) = ([flight(2000, 5, 0.05)], [flight(1500, 6, 0.05)]);
    let model = aerofdi::fit(&plain, &train, &validate).unwrap();
    let mut faulty = flight(600, 7, 0.05);
    for k in 300..600 {
        faulty.x[k * 3] += 0.6;
    }
    let columns = |a: (&'static str, f64)| vec![a, ("b", 1.0), ("c", 1.0), ("u", 1.0), ("v", 1.0)];
    let settings = StreamSettings {
        method: Method::RbeTr,
        trigger_at: None,
        output: Output::Summary,
    };
    let run = |model: &aerofdi::ModelFile, data: Vec<u8>| {
        let mut out = Vec::new();
        let summary = monitor_csv(
            model,
            Path::new("m.json"),
            settings,
            data.as_slice(),
            &mut out,
            Path::new("f.csv"),
        )
        .unwrap();
        (summary, String::from_utf8(out).unwrap())
    };
    let (plain_summary, plain_text) = run(&model, csv(&faulty, &columns(("a", 1.0))));
    let mut renamed_model = model.clone();
    renamed_model.config = renamed;
    let (renamed_summary, renamed_text) =
        run(&renamed_model, csv(&faulty, &columns(("a_raw", 100.0))));
    assert!(!plain_summary.declarations.is_empty(), "{plain_text}");
    assert_eq!(plain_summary.declarations[0].sensor, "a");
    assert_eq!(plain_text, renamed_text);
    assert_eq!(plain_summary, renamed_summary);
    // Reading the renamed file with the plain configuration names the missing column.
    let mut out = Vec::new();
    let err = monitor_csv(
        &model,
        Path::new("m.json"),
        settings,
        csv(&faulty, &columns(("a_raw", 100.0))).as_slice(),
        &mut out,
        Path::new("f.csv"),
    )
    .unwrap_err();
    assert!(
        matches!(&err, Error::Data { path, column: Some(c), kind: DataErrorKind::MissingColumn { .. }, .. }
            if path == Path::new("f.csv") && c == "a"),
        "{err:?}"
    );
}

#[test]
fn the_stream_refuses_times_out_of_order_and_a_trigger_past_the_end() {
    let model = aerofdi::fit(
        &config(CONFIG),
        &[flight(2000, 5, 0.05)],
        &[flight(1500, 6, 0.05)],
    )
    .unwrap();
    let columns = [("a", 1.0), ("b", 1.0), ("c", 1.0), ("u", 1.0), ("v", 1.0)];
    let mut f = flight(50, 8, 0.05);
    f.time[20] = f.time[19];
    let run = |data: Vec<u8>, trigger_at: Option<f64>| {
        let settings = StreamSettings {
            method: Method::MahaPr,
            trigger_at,
            output: Output::JsonLines,
        };
        monitor_csv(
            &model,
            Path::new("m.json"),
            settings,
            data.as_slice(),
            std::io::sink(),
            Path::new("s.csv"),
        )
    };
    let err = run(csv(&f, &columns), None).unwrap_err();
    assert!(
        matches!(&err, Error::Data { path, row: Some(Row::Line(22)), kind: DataErrorKind::RowTimeNotAfter { time, previous }, .. }
            if path == Path::new("s.csv") && time == previous),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.starts_with("s.csv: line 22: time ") && msg.contains("increasing"),
        "{msg}"
    );
    let ok = flight(50, 8, 0.05);
    let err = run(csv(&ok, &columns), Some(100.0)).unwrap_err();
    assert!(
        matches!(err.data_kind(), Some(DataErrorKind::TriggerAfterEnd { trigger, last: Some(_), .. }) if *trigger == 100.0),
        "{err:?}"
    );
    let err = run(csv(&ok, &columns), Some(f64::NAN)).unwrap_err();
    assert!(
        matches!(err.evaluate_kind(), Some(EvaluateErrorKind::TriggerNotFinite { time }) if time.is_nan()),
        "{err:?}"
    );
    assert!(run(csv(&ok, &columns), Some(1.0)).is_ok());
}

#[test]
fn the_stream_and_the_owned_monitor_give_the_events_of_the_session_fed_directly() {
    use aerofdi::bridge::ModelBuffers;
    use aerofdi::owned_monitor::OwnedMonitor;

    let model = aerofdi::fit(
        &config(CONFIG),
        &[flight(2000, 5, 0.05)],
        &[flight(1500, 6, 0.05)],
    )
    .unwrap();
    // Faults on `a` and then `c`, and a gap longer than `segment_gap_s` between them.
    let mut f = flight(1200, 9, 0.05);
    let gap = model.config.data.segment_gap_s + 3.0;
    for k in 0..f.rows() {
        if (200..450).contains(&k) {
            f.x[k * 3] += 0.6;
        }
        if (700..1000).contains(&k) {
            f.x[k * 3 + 2] += 1.0;
        }
        if k >= 600 {
            f.time[k] += gap;
        }
    }
    let columns = [("a", 1.0), ("b", 1.0), ("c", 1.0), ("u", 1.0), ("v", 1.0)];
    let data = csv(&f, &columns);
    // The stream reads the CSV's printed numbers: the session and the owned monitor read the
    // same rows back.
    let read = {
        let file = tempfile::Builder::new().suffix(".csv").tempfile().unwrap();
        std::fs::write(file.path(), &data).unwrap();
        aerofdi::data::read_flight(file.path(), &model.config).unwrap()
    };
    for (method, trigger_at) in [(Method::RbeTr, None), (Method::MahaPr, Some(30.0))] {
        // The session, fed directly: (time, kind, sensor, detected_at).
        let buffers = ModelBuffers::new(&model);
        let mut storage = buffers.monitor_storage();
        let mut session = buffers
            .session(method, trigger_at, true, &mut storage, Path::new("m.json"))
            .unwrap();
        let mut direct = Vec::new();
        for k in 0..read.rows() {
            let step = session
                .step(read.time[k], read.x_row(k), read.u_row(k))
                .unwrap();
            let (t, e) = (step.time, step.diagnosis.events);
            if e.detected {
                direct.push((t, "detected", None, None));
            }
            if let Some(d) = e.declared {
                direct.push((t, "declared", Some(d.sensor), step.detected_at));
            }
            if let Some(s) = e.cleared {
                direct.push((t, "cleared", Some(s), None));
            }
        }
        assert!(
            direct.iter().filter(|e| e.1 == "declared").count() >= 2,
            "{direct:?}"
        );
        assert_eq!(session.segments().count, 2);

        let mut owned = OwnedMonitor::new(&model, Path::new("m.json"), method, trigger_at).unwrap();
        let events: Vec<_> = owned
            .run(&read)
            .unwrap()
            .into_iter()
            .map(|e| (e.time, e.kind.as_str(), e.sensor, e.detected_at))
            .collect();
        assert_eq!(events, direct, "{method}");
        assert_eq!(owned.segments(), 2);
        assert!(owned.run(&read).is_err(), "times must increase");

        let mut out = Vec::new();
        let settings = StreamSettings {
            method,
            trigger_at,
            output: Output::JsonLines,
        };
        let summary = monitor_csv(
            &model,
            Path::new("m.json"),
            settings,
            data.as_slice(),
            &mut out,
            Path::new("f.csv"),
        )
        .unwrap();
        let sensor = |name: &str| model.sensors.iter().position(|s| s.name == name);
        let mut streamed = Vec::new();
        for line in String::from_utf8(out).unwrap().lines() {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            let t = v["time"].as_f64().unwrap();
            for e in v["events"].as_array().unwrap() {
                let kind = e["kind"].as_str().unwrap().to_string();
                let s = e["sensor"].as_str().and_then(sensor);
                // The JSON lines do not carry the detection time: the summary's declarations do.
                let at = summary
                    .declarations
                    .iter()
                    .find(|d| kind == "declared" && d.time == t)
                    .map(|d| d.detected_at);
                streamed.push((t, kind, s, at));
            }
        }
        let direct: Vec<_> = direct
            .into_iter()
            .map(|(t, kind, s, at)| (t, kind.to_string(), s, at))
            .collect();
        assert_eq!(streamed, direct, "{method}");
        assert_eq!(summary.segments, 2);
        assert_eq!(summary.rows, f.rows());
    }
}
