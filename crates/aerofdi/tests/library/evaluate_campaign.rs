//! The campaigns against independent per-sample computations with the core, on synthetic flights
//! (and on the Citation flights when they are present).

use crate::common;

use std::path::{Path, PathBuf};

use aerofdi::bridge::ModelBuffers;
use aerofdi::error::EvaluateErrorKind;
use aerofdi::evaluate::{self, Projector, Settings};
use aerofdi::{Config, Flight, ModelFile};
use aerofdi_core::{Activation, Frame, Method};
use common::Noise;

const CONFIG: &str = r#"
name = "synthetic"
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
unit = "m/s"
max_fault = 1.0
[[sensors]]
name = "d"
[[inputs]]
name = "u"
[[inputs]]
name = "v"
[detection]
# The paper's per-sample path, which the direct computations below follow: no bias tracking.
bias_time_constant_s = 0
"#;

fn config() -> Config {
    Config::parse(CONFIG, Path::new("synthetic.toml")).unwrap()
}

/// a = u + v/2, b = a − u, c = 2v, d = a + c, each with noise; `rows` samples.
fn flight(rows: usize, seed: u64) -> Flight {
    let mut noise = Noise::new(seed);
    let mut f = Flight {
        path: PathBuf::from(format!("synthetic-{seed}.csv")),
        time: (0..rows).map(|k| k as f64 * 0.1).collect(),
        x: Vec::new(),
        u: Vec::new(),
        used: vec![true; rows],
        missing: vec![false; rows],
        n_x: 4,
        n_u: 2,
    };
    for _ in 0..rows {
        let (u, v) = (noise.next(), noise.next());
        let a = u + 0.5 * v + 0.05 * noise.next();
        let b = a - u + 0.05 * noise.next();
        let c = 2.0 * v + 0.05 * noise.next();
        let d = a + c + 0.05 * noise.next();
        f.x.extend([a, b, c, d]);
        f.u.extend([u, v]);
    }
    f
}

fn model() -> ModelFile {
    aerofdi::fit(&config(), &[flight(3000, 1)], &[flight(2000, 2)]).unwrap()
}

fn settings() -> Settings {
    Settings {
        amplitudes: 12,
        onsets: 4,
        window_s: 2.0,
        measure_time: false,
        ..Settings::default()
    }
}

/// The direct path: the model applied to the faulty flight itself, every used sample through the
/// core (eq 6, 13–23) with the step added to the sensor's reading, `x_i + A`: no bias
/// compensation and nothing taken from the fault-free flight (eq 48 as the paper defines it).
struct Direct {
    isolations: Vec<Option<aerofdi_core::Isolation>>,
    /// The sample's two best errors are within 1e-9 relative (a near-tie).
    near_tie: Vec<bool>,
}

fn direct(
    model: &ModelFile,
    flights: &[Flight],
    method: Method,
    i: usize,
    amplitude: f64,
) -> Direct {
    let (n, m) = (model.n_x(), model.n_u());
    let buffers = ModelBuffers::new(model);
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage).unwrap();
    let mut buf = vec![0.0; Frame::len(n, m)];
    let mut frame = Frame::new(n, m, &mut buf).unwrap();
    let mut errors = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut out = Direct {
        isolations: Vec::new(),
        near_tie: Vec::new(),
    };
    for f in flights {
        for k in f.used_indices() {
            x.copy_from_slice(f.x_row(k));
            x[i] += amplitude;
            core.load(&mut frame, &x, f.u_row(k)).unwrap();
            let iso = core.isolate(method, &frame, &mut errors).unwrap();
            let mut sorted = errors.clone();
            sorted.sort_by(f64::total_cmp);
            out.near_tie
                .push((sorted[1] - sorted[0]).abs() <= 1e-9 * sorted[1].abs().max(1e-300));
            out.isolations.push(iso);
        }
    }
    out
}

#[test]
fn the_fast_path_decides_as_the_core_away_from_near_ties() {
    let model = model();
    let flights = [flight(600, 3)];
    let (n, m) = (model.n_x(), model.n_u());
    let buffers = ModelBuffers::new(&model);
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage).unwrap();
    let projector = Projector::new(&core);
    let mut buf = vec![0.0; Frame::len(n, m)];
    let mut frame = Frame::new(n, m, &mut buf).unwrap();
    let mut proj = projector.projections(600);
    for k in flights[0].used_indices() {
        core.load(&mut frame, flights[0].x_row(k), flights[0].u_row(k))
            .unwrap();
        proj.push(&projector, &frame).unwrap();
    }
    let (mut compared, mut ties) = (0, 0);
    for i in 0..n {
        let sigma = model.sensors[i].std;
        for amplitude in evaluate::amplitudes(0.8 * sigma, 9) {
            for method in Method::ALL {
                let d = direct(&model, &flights, method, i, amplitude);
                for s in 0..proj.len() {
                    let fast = projector.isolate(&proj, s, i, amplitude / sigma)[method.index()];
                    let reference = d.isolations[s];
                    if d.near_tie[s] {
                        ties += 1;
                        continue;
                    }
                    compared += 1;
                    let (Some((j, est)), Some(iso)) = (fast, reference) else {
                        assert_eq!(fast.is_none(), reference.is_none());
                        continue;
                    };
                    assert_eq!(
                        j, iso.sensor,
                        "{method} sensor {i} A {amplitude} sample {s}"
                    );
                    let diff = (est - iso.amplitude_normalised).abs();
                    assert!(
                        diff <= 1e-9 * (1.0 + est.abs()),
                        "{method}: {est} vs {iso:?}"
                    );
                }
            }
        }
    }
    eprintln!("{ties} near-ties out of {}", compared + ties);
    assert!(compared > 50_000, "{compared}");
    assert!(
        ties * 1000 <= compared,
        "{ties} near-ties out of {compared}"
    );
}

/// FIP and RFRE of `evaluate` against counting the direct path's isolations.
fn check_offline_against_direct(model: &ModelFile, flights: &[Flight], settings: &Settings) {
    let ev = evaluate::evaluate(model, flights, settings, &|_| {}).unwrap();
    assert!(!ev.offline.is_empty());
    for p in &ev.offline {
        let d = direct(model, flights, p.method, p.sensor, p.amplitude);
        let ties = d.near_tie.iter().filter(|&&t| t).count();
        let mut isolated = 0usize;
        let mut sum = 0.0;
        for iso in d.isolations.iter().flatten() {
            if iso.sensor == p.sensor {
                isolated += 1;
                sum += ((iso.amplitude - p.amplitude) / p.amplitude).abs();
            }
        }
        let samples = d.isolations.len();
        assert_eq!(p.samples, samples);
        assert!(
            p.isolated.abs_diff(isolated) <= ties,
            "{} {} {}: {} vs {isolated} ({ties} near-ties)",
            p.method,
            p.sensor,
            p.amplitude,
            p.isolated
        );
        if ties == 0 {
            assert_eq!(p.isolated, isolated);
            let fip = 100.0 * isolated as f64 / samples as f64;
            assert_eq!(p.fip_percent(), fip);
            match p.rfre_percent() {
                Some(r) => {
                    let expected = 100.0 * sum / isolated as f64;
                    assert!(
                        (r - expected).abs() <= 1e-9 * expected.max(1.0),
                        "{r} {expected}"
                    );
                }
                None => assert_eq!(isolated, 0),
            }
        }
    }
}

#[test]
fn fip_and_rfre_equal_a_direct_count_on_a_small_flight() {
    let model = model();
    let flights = [flight(400, 4), flight(300, 5)];
    let s = Settings {
        online: false,
        ..settings()
    };
    check_offline_against_direct(&model, &flights, &s);
}

/// Eq 48–49 come from the faulty flight's own residuals: the bias tracker, which the online and
/// end-to-end campaigns run causally, has no say in them.
#[test]
fn the_offline_campaign_does_not_depend_on_the_bias_tracker() {
    let base = model();
    let flights = [flight(400, 4), flight(300, 5)];
    let s = Settings {
        onsets: 4,
        ..settings()
    };
    let reference = evaluate::evaluate(&base, &flights, &s, &|_| {}).unwrap();
    for tau in [0.0, 0.5, 5.0] {
        let mut other = base.clone();
        other.config.detection.bias_time_constant_s = tau;
        let ev = evaluate::evaluate(&other, &flights, &s, &|_| {}).unwrap();
        assert_eq!(ev.offline, reference.offline, "bias time constant {tau} s");
        for (a, b) in ev.faults.iter().zip(&reference.faults) {
            assert_eq!(a.evaluation_residual, b.evaluation_residual);
        }
    }
    // The setting is live: the end-to-end campaign, whose monitor tracks the bias, sees it.
    let mut fast = base.clone();
    fast.config.detection.bias_time_constant_s = 0.5;
    let ev = evaluate::evaluate(&fast, &flights, &s, &|_| {}).unwrap();
    assert_ne!(ev.online, reference.online);
}

#[test]
fn large_faults_are_always_isolated() {
    let model = model();
    let flights = [flight(500, 6)];
    let s = Settings {
        sensors: vec!["a".into(), "b".into(), "c".into(), "d".into()],
        max_fault: ["a", "b", "c", "d"]
            .iter()
            .map(|n| (n.to_string(), 20.0))
            .collect(),
        amplitudes: 2,
        online: false,
        ..settings()
    };
    let ev = evaluate::evaluate(&model, &flights, &s, &|_| {}).unwrap();
    assert_eq!(ev.offline.len(), 4 * 2 * 4);
    for p in &ev.offline {
        assert_eq!(p.fip_percent(), 100.0, "{p:?}");
        assert!(p.rfre_percent().unwrap() < 5.0, "{p:?}");
    }
}

#[test]
fn the_online_delay_matches_the_cores_monitor() {
    let model = model();
    let flights = [flight(400, 7)];
    let s = settings();
    let ev = evaluate::evaluate(&model, &flights, &s, &|_| {}).unwrap();
    let online = ev.online.as_ref().unwrap();
    let buffers = ModelBuffers::new(&model);
    let onsets = &ev.flights[0].onset_times;
    assert_eq!(onsets.len(), 4);
    let window = ev.window_samples;
    assert_eq!(window, 20);
    let mut checked = 0;
    for p in online {
        let i = p.sensor;
        let (mut isolated, mut delay_sum, mut wrong) = (0, 0.0, 0);
        for &t0 in onsets {
            let k0 = flights[0].time.iter().position(|&t| t == t0).unwrap();
            let mut storage = buffers.monitor_storage();
            let mut monitor = buffers
                .monitor(p.method, Activation::External, &mut storage)
                .unwrap();
            monitor.trigger();
            let mut x = vec![0.0; model.n_x()];
            for k in k0..k0 + window {
                x.copy_from_slice(flights[0].x_row(k));
                x[i] += p.amplitude;
                let d = monitor.step(&x, flights[0].u_row(k)).unwrap();
                // Scored by the first declaration: isolated + wrong <= onsets.
                if let Some(dec) = d.events.declared {
                    if dec.sensor == i {
                        isolated += 1;
                        delay_sum += flights[0].time[k] - t0;
                    } else {
                        wrong += 1;
                    }
                    break;
                }
            }
        }
        assert_eq!(p.onsets, onsets.len());
        assert_eq!((p.isolated, p.wrong), (isolated, wrong), "{p:?}");
        assert!(p.isolated + p.wrong <= p.onsets);
        assert!((p.delay_sum - delay_sum).abs() < 1e-9, "{p:?} {delay_sum}");
        checked += 1;
    }
    assert_eq!(checked, 4 * 2 * 12);
    // Large faults are declared, on the faulty sensor, within the window.
    assert!(
        online
            .iter()
            .filter(|p| p.amplitude.abs()
                == ev
                    .faults
                    .iter()
                    .find(|f| f.sensor == p.sensor)
                    .unwrap()
                    .max_fault)
            .all(|p| p.isolated_percent() == 100.0)
    );
    let csv = ev.online_csv().unwrap();
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let (isolated, wrong): (f64, f64) = (cells[4].parse().unwrap(), cells[5].parse().unwrap());
        assert!(isolated + wrong <= 100.0 + 1e-9, "{line}");
    }
}

/// The end-to-end counts equal an uninterrupted run of the core's monitor per onset: from the
/// start of the flight, with the fault added from the onset on, scored by its first declaration.
#[test]
fn endtoend_counts_equal_a_per_onset_run_of_the_monitor() {
    let text = CONFIG.replace(
        "bias_time_constant_s = 0",
        "bias_time_constant_s = 5\naverage_s = 0.3\nclear_s = 1",
    );
    let config = Config::parse(&text, Path::new("tracked.toml")).unwrap();
    let model = aerofdi::fit(&config, &[flight(3000, 1)], &[flight(2000, 2)]).unwrap();
    let flights = [flight(500, 17)];
    let s = Settings {
        amplitudes: 6,
        ..settings()
    };
    let ev = evaluate::evaluate(&model, &flights, &s, &|_| {}).unwrap();
    let points = ev.endtoend.as_ref().unwrap();
    let buffers = ModelBuffers::new(&model);
    let onsets = &ev.flights[0].onset_times;
    let window = ev.window_samples;
    let f = &flights[0];
    let mut declared_somewhere = 0;
    for p in points {
        let i = p.sensor;
        let (mut correct, mut wrong, mut missed, mut delay_sum) = (0, 0, 0, 0.0);
        for &t0 in onsets {
            let k0 = f.time.iter().position(|&t| t == t0).unwrap();
            let mut storage = buffers.monitor_storage();
            let mut monitor = buffers
                .monitor(p.method, Activation::Detector, &mut storage)
                .unwrap();
            let mut x = vec![0.0; model.n_x()];
            let mut outcome = None;
            for k in 0..k0 + window {
                x.copy_from_slice(f.x_row(k));
                if k >= k0 {
                    x[i] += p.amplitude;
                }
                let d = monitor.step(&x, f.u_row(k)).unwrap();
                if k >= k0
                    && let Some(dec) = d.events.declared
                {
                    outcome = Some((dec.sensor, f.time[k] - t0));
                    break;
                }
            }
            match outcome {
                Some((j, delay)) if j == i => {
                    correct += 1;
                    delay_sum += delay;
                }
                Some(_) => wrong += 1,
                None => missed += 1,
            }
        }
        assert_eq!(
            (p.onsets, p.correct, p.wrong, p.missed),
            (onsets.len(), correct, wrong, missed),
            "{p:?}"
        );
        assert!((p.delay_sum - delay_sum).abs() < 1e-9, "{p:?}");
        declared_somewhere += p.correct;
    }
    assert!(declared_somewhere > 0, "the faults are declared");
    // The false alarms are counted on the clean flight.
    let alarms = ev.false_alarms.as_ref().unwrap();
    assert_eq!(alarms.len(), 4);
    assert!(
        alarms
            .iter()
            .all(|a| (a.flight_hours - 500.0 * 0.1 / 3600.0).abs() < 1e-12)
    );
}

#[test]
fn onsets_lie_in_contiguous_used_runs_with_a_full_window() {
    let model = model();
    let mut f = flight(600, 8);
    // Gaps: rows 50..60 and 300..420 unused, and a run of 15 rows (too short for 20) at 420..435.
    for k in (50..60).chain(300..420).chain(435..440) {
        f.used[k] = false;
    }
    let s = Settings {
        onsets: 7,
        ..settings()
    };
    let ev = evaluate::evaluate(&model, std::slice::from_ref(&f), &s, &|_| {}).unwrap();
    let times = &ev.flights[0].onset_times;
    assert_eq!(times.len(), 7);
    let w = ev.window_samples;
    let mut previous = None;
    for &t in times {
        let k = f.time.iter().position(|&x| x == t).unwrap();
        assert!(
            (k..k + w).all(|j| j < f.rows() && f.used[j]),
            "onset at row {k}"
        );
        assert!(previous.is_none_or(|p| p < k), "onsets increase");
        previous = Some(k);
    }
    // The residual-level helper on hand-made rows is a unit test in `evaluate/online.rs`.
}

#[test]
fn same_inputs_give_byte_identical_outputs() {
    let model = model();
    let flights = [flight(500, 9), flight(300, 10)];
    let s = settings();
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    let run = |dir: &Path| {
        let ev = evaluate::evaluate(&model, &flights, &s, &|_| {}).unwrap();
        aerofdi::report::html::write_report(&ev, &model, dir).unwrap()
    };
    let first = run(dirs[0].path());
    // The second run on one thread: the partial sums must not depend on the scheduling.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let second = pool.install(|| run(dirs[1].path()));
    assert_eq!(first.len(), second.len());
    assert!(first.iter().any(|p| p.ends_with("report.html")));
    assert!(first.iter().any(|p| p.ends_with("traces.csv")));
    for (a, b) in first.iter().zip(&second) {
        assert_eq!(a.file_name(), b.file_name());
        let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
        assert!(x == y, "{} differs", a.display());
    }
    let html = std::fs::read_to_string(dirs[0].path().join("report.html")).unwrap();
    for pattern in ["<script", " src=", "<link", "<img"] {
        assert!(
            !html.contains(pattern),
            "the report loads nothing: {pattern}"
        );
    }
    assert_eq!(html.matches("<svg").count(), 2 + 2 * 4);
}

#[test]
fn bad_settings_are_errors() {
    let model = model();
    let flights = [flight(200, 11)];
    let run = |s: Settings| {
        let e = evaluate::evaluate(&model, &flights, &s, &|_| {}).unwrap_err();
        e.evaluate_kind().cloned().ok_or(e)
    };
    let kind = run(Settings {
        sensors: vec!["zz".into()],
        ..settings()
    });
    assert!(
        matches!(&kind, Ok(EvaluateErrorKind::UnknownSensor { name, sensors })
            if name == "zz" && sensors.len() == 4),
        "{kind:?}"
    );
    // The message names the sensors the model has.
    let e = evaluate::evaluate(
        &model,
        &flights,
        &Settings {
            sensors: vec!["zz".into()],
            ..settings()
        },
        &|_| {},
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "evaluate: `zz` is not a sensor of the model; its sensors are: a, b, c, d"
    );
    let kind = run(Settings {
        sensors: vec!["b".into()],
        ..settings()
    });
    assert!(
        matches!(&kind, Ok(EvaluateErrorKind::SensorWithoutMaxFault { name }) if name == "b"),
        "{kind:?}"
    );
    let kind = run(Settings {
        amplitudes: 1,
        ..settings()
    });
    assert!(
        matches!(kind, Ok(EvaluateErrorKind::TooFewAmplitudes { got: 1 })),
        "{kind:?}"
    );
    let kind = run(Settings {
        window_s: 100.0,
        ..settings()
    });
    assert!(
        matches!(
            kind,
            Ok(EvaluateErrorKind::NoOnsetWindow { seconds: 100.0, .. }
                | EvaluateErrorKind::NoTraceWindow { .. })
        ),
        "{kind:?}"
    );
    let kind = run(Settings {
        max_fault: vec![("a".into(), -1.0)],
        ..settings()
    });
    assert!(
        matches!(&kind, Ok(EvaluateErrorKind::MaxFault { name, value }) if name == "a" && *value == -1.0),
        "{kind:?}"
    );
}

#[test]
fn citation_offline_campaign_equals_a_direct_count() {
    let Some((f18, f19)) = common::citation() else {
        return;
    };
    let config = common::citation_config();
    let train = aerofdi::data::read_flights(&[f18], &config).unwrap();
    let model = aerofdi::fit(&config, &train, &[]).unwrap();
    let mut eval = evaluate::read_flights(&model, &[f19]).unwrap();
    // A small piece of the flight: 1500 used samples from the middle.
    let f = &mut eval[0];
    let used: Vec<usize> = f.used_indices().collect();
    let keep: std::collections::HashSet<usize> = used[used.len() / 2..used.len() / 2 + 1500]
        .iter()
        .copied()
        .collect();
    for (k, u) in f.used.iter_mut().enumerate() {
        *u = *u && keep.contains(&k);
    }
    let s = Settings {
        amplitudes: 6,
        online: false,
        measure_time: false,
        ..Settings::default()
    };
    check_offline_against_direct(&model, &eval, &s);
}

#[test]
fn the_report_and_csv_files_state_what_the_results_are() {
    let model = model();
    let flights = [flight(500, 12)];
    let ev = evaluate::evaluate(&model, &flights, &settings(), &|_| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    aerofdi::report::html::write_report(&ev, &model, dir.path()).unwrap();
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();

    // offline.csv: one row per (sensor, amplitude, method); RFRE empty exactly when FIP is 0.
    let offline = read("offline.csv");
    let rows: Vec<Vec<String>> = offline
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 2 * 12 * 4);
    for r in &rows {
        let fip: f64 = r[3].parse().unwrap();
        assert_eq!(r[4].is_empty(), fip == 0.0, "{r:?}");
    }
    // The 80 % table recomputed from offline.csv alone, for the positive side of sensor `a`.
    for method in Method::ALL {
        let mut curve: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r[0] == method.as_str() && r[1] == "a")
            .map(|r| (r[2].parse().unwrap(), r[3].parse().unwrap()))
            .filter(|&(a, _): &(f64, f64)| a > 0.0)
            .collect();
        curve.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut expected = None;
        for &(a, fip) in curve.iter().rev() {
            if fip < 80.0 {
                break;
            }
            expected = Some(a);
        }
        let table = read("min_amplitude.csv");
        let line = table
            .lines()
            .find(|l| l.starts_with(&format!("a,{method},")))
            .unwrap();
        let positive = line.rsplit(',').next().unwrap();
        assert_eq!(positive.parse::<f64>().ok(), expected, "{line}");
    }
    let html = read("report.html");
    for heading in [
        "Findings",
        "Settings",
        "Model",
        "Offline campaign",
        "Online campaign",
        "Table 1",
    ] {
        assert!(html.contains(heading), "{heading}");
    }
    // Every figure written to a file is also inlined in the page.
    for entry in std::fs::read_dir(dir.path()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "svg") {
            let svg = std::fs::read_to_string(&path).unwrap();
            let body = &svg[svg.find("<svg").unwrap()..];
            assert!(html.contains(body), "{} is not inlined", path.display());
        }
    }
    // Large synthetic faults: the findings say that every method isolates them all at ±A_M.
    assert!(
        html.contains("every method isolates the faulty sensor on 100 % of the samples"),
        "{}",
        &html[html.find("Findings").unwrap()..][..600]
    );
}

#[test]
fn the_campaign_kernel_counts_exactly_what_isolate_decides() {
    let model = model();
    let flight = flight(5000, 13);
    let (n, m) = (model.n_x(), model.n_u());
    let buffers = ModelBuffers::new(&model);
    let mut storage = buffers.model_storage();
    let core = buffers.prepare(&mut storage).unwrap();
    let projector = Projector::new(&core);
    let mut buf = vec![0.0; Frame::len(n, m)];
    let mut frame = Frame::new(n, m, &mut buf).unwrap();
    let mut proj = projector.projections(flight.rows());
    for k in flight.used_indices() {
        core.load(&mut frame, flight.x_row(k), flight.u_row(k))
            .unwrap();
        proj.push(&projector, &frame).unwrap();
    }
    // More samples than one task, and amplitudes from tiny to large.
    let faults: Vec<(usize, Vec<f64>)> = (0..n)
        .map(|i| (i, evaluate::amplitudes(model.sensors[i].std, 7)))
        .collect();
    let points = evaluate::offline_campaign(&projector, &proj, &faults).unwrap();
    assert_eq!(points.len(), n * 7 * 4);
    let mut seen_partial = false;
    for p in &points {
        let sigma = model.sensors[p.sensor].std;
        let (mut isolated, mut sum) = (0usize, 0.0);
        for s in 0..proj.len() {
            if let Some((j, est)) =
                projector.isolate(&proj, s, p.sensor, p.amplitude / sigma)[p.method.index()]
                && j == p.sensor
            {
                isolated += 1;
                if p.amplitude != 0.0 {
                    sum += ((est * sigma - p.amplitude) / p.amplitude).abs();
                }
            }
        }
        assert_eq!(p.isolated, isolated, "{p:?}");
        assert!(
            (p.relative_error_sum - sum).abs() <= 1e-9 * sum.max(1.0),
            "{p:?} {sum}"
        );
        seen_partial |= isolated > 0 && isolated < proj.len();
    }
    assert!(
        seen_partial,
        "some amplitudes are neither always nor never isolated"
    );
}

#[test]
fn methods_are_written_and_read_by_name() {
    let text = serde_json::to_string(&aerofdi::Method::ALL).unwrap();
    assert_eq!(text, r#"["maha-pr","maha-tr","rbe-pr","rbe-tr"]"#);
    let back: Vec<aerofdi::Method> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, aerofdi::Method::ALL);
    let e = serde_json::from_str::<aerofdi::Method>(r#""fast""#).unwrap_err();
    assert!(
        e.to_string().contains("maha-pr, maha-tr, rbe-pr or rbe-tr"),
        "{e}"
    );
}

#[test]
fn results_serialise_for_callers_that_keep_them() {
    let model = model();
    let ev = evaluate::evaluate(&model, &[flight(600, 9)], &settings(), &|_| {}).unwrap();
    let text = serde_json::to_string(&ev).unwrap();
    let back: evaluate::Evaluation = serde_json::from_str(&text).unwrap();
    assert_eq!(back.offline, ev.offline);
    let findings = aerofdi::report::findings::summary(&ev);
    let json = serde_json::to_value(&findings).unwrap();
    assert_eq!(json["rows"].as_array().map(Vec::len), Some(ev.faults.len()));
    assert_eq!(
        json["rows"][0]["best"][0]
            .as_str()
            .map(|m| m.parse::<Method>().is_ok()),
        Some(true)
    );
}

#[test]
fn a_flight_of_another_shape_is_refused_by_the_campaign_and_the_fit_report() {
    use aerofdi::error::EvaluateErrorKind;
    let model = model();
    let mut f = flight(200, 11);
    let inputs = f.n_u;
    f.u =
        f.u.chunks(inputs)
            .flat_map(|row| row[..inputs - 1].to_vec())
            .collect();
    f.n_u = inputs - 1;
    let expected = EvaluateErrorKind::FlightShape {
        path: f.path.clone(),
        n_x: f.n_x,
        n_u: inputs - 1,
        n: model.n_x(),
        m: model.n_u(),
    };
    let flights = [f];
    let e = evaluate::evaluate(&model, &flights, &settings(), &|_| {}).unwrap_err();
    assert_eq!(e.evaluate_kind(), Some(&expected), "{e}");
    let e = aerofdi::report::fit_report::residuals(&model, &flights).unwrap_err();
    assert_eq!(e.evaluate_kind(), Some(&expected), "{e}");
    assert!(e.to_string().contains("the model has"), "{e}");
}
