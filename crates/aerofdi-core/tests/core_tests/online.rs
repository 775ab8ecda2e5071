//! The monitor's online machinery: the directional statistic against a direct computation, the
//! bias tracker (a running mean, frozen while alarmed), reconstruction and clearing of declared
//! faults with a second fault declared after a first, state copies and `step_residual`; the
//! session's per-row rules: segments at gaps, refused rows, non-finite rows, the trigger and the
//! detection time.

use crate::common;

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Diagnosis, Error, Method, Monitor, MonitorConfig,
    Session, SessionConfig, Statistic,
};
use common::{Rng, TestModel, random_model};
use nalgebra::DVector;

const N: usize = 6;
const M: usize = 2;

fn config(method: Method, average: f64, bias: f64) -> MonitorConfig {
    MonitorConfig {
        statistic: Statistic::Directional,
        average,
        bias,
        release: 0,
        clear: 0,
        ..MonitorConfig::new(
            method,
            DetectorConfig {
                threshold: 1.0,
                persistence: 1,
                window: 1,
            },
        )
    }
}

struct Fixture {
    t: TestModel,
    thresholds: Vec<f64>,
    buf: Vec<f64>,
}

impl Fixture {
    fn new(seed: u64, threshold: f64) -> Self {
        Fixture {
            t: random_model(N, M, seed),
            thresholds: vec![threshold; N],
            buf: vec![0.0; Monitor::storage_len(N, M)],
        }
    }

    fn monitor(&mut self, config: MonitorConfig) -> Monitor<'_> {
        let cal = calibration(&self.thresholds);
        Monitor::new(&self.t.view(), &cal, config, &mut self.buf).unwrap()
    }
}

/// Unit mean distances and `thresholds` for both averages.
fn calibration(thresholds: &[f64]) -> Calibration<'_> {
    const ONES: [f64; N] = [1.0; N];
    Calibration {
        mean_distance_maha_pr: &ONES,
        mean_distance_maha_tr: &ONES,
        direction_thresholds: thresholds,
        slow_direction_thresholds: thresholds,
    }
}

/// Raw sensor and input values whose z-scores are `zx`, `zu`.
fn raw(t: &TestModel, zx: &[f64], zu: &[f64]) -> (Vec<f64>, Vec<f64>) {
    (t.raw_x(zx), t.raw_u(zu))
}

fn noise(rng: &mut Rng, len: usize, scale: f64) -> Vec<f64> {
    (0..len).map(|_| rng.uniform(-scale, scale)).collect()
}

/// The primary residual of z-scores, `W x − W_u u` (eq 6), by nalgebra.
fn residual(t: &TestModel, zx: &[f64], zu: &[f64]) -> DVector<f64> {
    t.w_mat() * DVector::from_column_slice(zx) - t.wu_mat() * DVector::from_column_slice(zu)
}

#[test]
fn directional_statistic_equals_a_direct_computation() {
    let average = 0.2;
    let mut f = Fixture::new(21, 50.0);
    let t = f.t.clone();
    let (w, wt) = (t.w_mat(), t.wt_mat());
    let slow = 0.05;
    let mut mon = f.monitor(MonitorConfig {
        slow_average: slow,
        ..config(Method::RbeTr, average, 0.0)
    });
    let mut rng = Rng::new(5);
    let mut m = DVector::<f64>::zeros(N);
    let mut slow_m = DVector::<f64>::zeros(N);
    for _ in 0..200 {
        let (zx, zu) = (noise(&mut rng, N, 1.0), noise(&mut rng, M, 1.0));
        let (x, u) = raw(&t, &zx, &zu);
        let d = mon.step(&x, &u).unwrap();
        let rho = &wt * residual(&t, &zx, &zu);
        let mut expected: f64 = 0.0;
        for i in 0..N {
            // d_i = W_t w_i, the fault direction of sensor i in whitened space.
            let d_i = &wt * w.column(i);
            let t_i = d_i.dot(&rho) / d_i.norm();
            m[i] += average * (t_i - m[i]);
            slow_m[i] += slow * (t_i - slow_m[i]);
            assert!((mon.slow_averages()[i] - slow_m[i]).abs() < 1e-9);
            assert!(
                (mon.averages()[i] - m[i]).abs() < 1e-9,
                "{i}: {} vs {}",
                mon.averages()[i],
                m[i]
            );
            expected = expected.max(m[i].abs() / 50.0).max(slow_m[i].abs() / 50.0);
        }
        assert!((d.statistic - expected).abs() < 1e-9);
        assert!(!d.detected);
    }
}

#[test]
fn bias_tracker_is_a_running_mean_and_freezes_while_alarmed() {
    let bias = 0.05;
    // Thresholds on the unaveraged statistic that fault-free z-scores of ±0.01 never reach.
    let mut f = Fixture::new(22, 0.5);
    let t = f.t.clone();
    let mut mon = f.monitor(config(Method::RbePr, 1.0, bias));
    let mut rng = Rng::new(6);
    let offset: Vec<f64> = noise(&mut rng, N, 0.01);
    let mut b = DVector::<f64>::zeros(N);
    for k in 1..=100u32 {
        let zx: Vec<f64> = offset
            .iter()
            .zip(noise(&mut rng, N, 0.001))
            .map(|(o, e)| o + e)
            .collect();
        let zu = noise(&mut rng, M, 0.001);
        let (x, u) = raw(&t, &zx, &zu);
        let d = mon.step(&x, &u).unwrap();
        assert!(!d.detected, "k={k}");
        let r = residual(&t, &zx, &zu);
        let weight = (1.0 / f64::from(k)).max(bias);
        b += weight * (r - &b);
        for i in 0..N {
            assert!((mon.bias()[i] - b[i]).abs() < 1e-12, "k={k} i={i}");
        }
    }
    // A large fault alarms: from then on the tracker does not move.
    let frozen = mon.bias().to_vec();
    let mut zx = offset.clone();
    zx[2] += 40.0;
    let (x, u) = raw(&t, &zx, &[0.0; M]);
    for _ in 0..20 {
        let d = mon.step(&x, &u).unwrap();
        assert!(d.detected || d.active || !d.declarations.is_empty());
        assert_eq!(mon.bias(), frozen.as_slice());
    }
    // A new segment restarts the tracker.
    mon.new_segment();
    assert!(mon.bias().iter().all(|&b| b == 0.0));
    assert!(mon.averages().iter().all(|&m| m == 0.0));
}

/// Steps `samples` with faults `faults(k)` added (z-score units) on top of small noise; returns
/// the diagnoses.
fn run(
    mon: &mut Monitor<'_>,
    t: &TestModel,
    samples: usize,
    faults: impl Fn(usize) -> Vec<(usize, f64)>,
) -> Vec<Diagnosis> {
    let mut rng = Rng::new(77);
    (0..samples)
        .map(|k| {
            let mut zx = noise(&mut rng, N, 0.01);
            for (i, a) in faults(k) {
                zx[i] += a;
            }
            let (x, u) = raw(t, &zx, &noise(&mut rng, M, 0.01));
            mon.step(&x, &u).unwrap()
        })
        .collect()
}

#[test]
fn a_second_fault_is_declared_after_a_first_and_both_clear() {
    for method in Method::ALL {
        let mut f = Fixture::new(23, 0.5);
        let t = f.t.clone();
        let mut c = config(method, 0.5, 0.0);
        c.clear = 10;
        let mut mon = f.monitor(c);
        // Sensor 0 faulty on samples 20..80, sensor 3 on 40..120.
        let faults = |k: usize| {
            let mut v = Vec::new();
            if (20..80).contains(&k) {
                v.push((0, 3.0));
            }
            if (40..120).contains(&k) {
                v.push((3, -4.0));
            }
            v
        };
        let d = run(&mut mon, &t, 160, faults);
        let declared: Vec<(usize, usize)> = d
            .iter()
            .enumerate()
            .filter_map(|(k, d)| d.events.declared.map(|x| (k, x.sensor)))
            .collect();
        let cleared: Vec<(usize, usize)> = d
            .iter()
            .enumerate()
            .filter_map(|(k, d)| d.events.cleared.map(|s| (k, s)))
            .collect();
        assert_eq!(
            declared.iter().map(|x| x.1).collect::<Vec<_>>(),
            [0, 3],
            "{method}: {declared:?}"
        );
        assert!((20..30).contains(&declared[0].0), "{method}: {declared:?}");
        assert!((40..50).contains(&declared[1].0), "{method}: {declared:?}");
        // While both stand, the reconstruction estimates both amplitudes (z · σ).
        let both = &d[60];
        assert_eq!(both.declarations.len(), 2);
        for (dec, a) in both.declarations.as_slice().iter().zip([3.0, -4.0]) {
            let expected = a * t.std_x[dec.sensor];
            let amp = dec.amplitude.unwrap();
            assert!((amp - expected).abs() < 0.05 * expected.abs(), "{method}");
        }
        assert_eq!(
            cleared.iter().map(|x| x.1).collect::<Vec<_>>(),
            [0, 3],
            "{method}: {cleared:?}"
        );
        assert!((80..100).contains(&cleared[0].0), "{method}: {cleared:?}");
        assert!((120..140).contains(&cleared[1].0), "{method}: {cleared:?}");
        assert!(d[159].declarations.is_empty() && !d[159].detected);
    }
}

#[test]
fn without_clearing_a_declaration_stands() {
    let mut f = Fixture::new(24, 0.5);
    let t = f.t.clone();
    let mut mon = f.monitor(config(Method::RbeTr, 0.5, 0.0));
    let d = run(&mut mon, &t, 100, |k| {
        if (10..30).contains(&k) {
            vec![(1, 5.0)]
        } else {
            vec![]
        }
    });
    assert!(d[99].declared.is_some_and(|x| x.sensor == 1));
    assert!(d.iter().all(|d| d.events.cleared.is_none()));
}

#[test]
fn a_copied_state_continues_identically() {
    let mut f = Fixture::new(25, 0.5);
    let t = f.t.clone();
    let mut c = config(Method::MahaPr, 0.3, 0.02);
    c.clear = 5;
    c.release = 4;
    let thresholds = f.thresholds.clone();
    let cal = calibration(&thresholds);
    let mut buf_b = vec![0.0; Monitor::storage_len(N, M)];
    let mut b = Monitor::new(&t.view(), &cal, c, &mut buf_b).unwrap();
    let mut a = f.monitor(c);
    let faults = |k: usize| {
        if k >= 30 { vec![(4, 2.5)] } else { vec![] }
    };
    let first = run(&mut a, &t, 35, faults);
    b.copy_state_from(&a).unwrap();
    let mut rng = Rng::new(1);
    for k in 35..90 {
        let mut zx = noise(&mut rng, N, 0.01);
        if k < 60 {
            zx[4] += 2.5;
        }
        let (x, u) = raw(&t, &zx, &noise(&mut rng, M, 0.01));
        assert_eq!(a.step(&x, &u).unwrap(), b.step(&x, &u).unwrap(), "k={k}");
    }
    assert!(first.iter().any(|d| d.events.detected));
    // A monitor of another configuration is refused.
    let mut other_config = c;
    other_config.clear = 6;
    let mut buf_c = vec![0.0; Monitor::storage_len(N, M)];
    let mut other = Monitor::new(&t.view(), &cal, other_config, &mut buf_c).unwrap();
    assert!(other.copy_state_from(&a).is_err());
}

#[test]
fn step_residual_equals_step_on_the_raw_values() {
    let mut f = Fixture::new(26, 0.5);
    let t = f.t.clone();
    let thresholds = f.thresholds.clone();
    let cal = calibration(&thresholds);
    let mut c = config(Method::RbeTr, 0.3, 0.05);
    c.activation = Activation::Detector;
    c.clear = 5;
    let mut buf_b = vec![0.0; Monitor::storage_len(N, M)];
    let mut b = Monitor::new(&t.view(), &cal, c, &mut buf_b).unwrap();
    let mut a = f.monitor(c);
    let mut rng = Rng::new(9);
    for k in 0..120 {
        let mut zx = noise(&mut rng, N, 0.05);
        if (40..80).contains(&k) {
            zx[5] -= 3.0;
        }
        let zu = noise(&mut rng, M, 0.05);
        let (x, u) = raw(&t, &zx, &zu);
        let r: Vec<f64> = residual(&t, &zx, &zu).iter().copied().collect();
        let (da, db) = (a.step(&x, &u).unwrap(), b.step_residual(&r).unwrap());
        assert_eq!(da.detected, db.detected, "k={k}");
        assert_eq!(
            da.events.declared.map(|d| d.sensor),
            db.events.declared.map(|d| d.sensor)
        );
        assert!((da.statistic - db.statistic).abs() < 1e-9 * (1.0 + da.statistic.abs()));
    }
}

#[test]
fn the_chosen_method_alone_decides_as_all_four() {
    for method in Method::ALL {
        let mut f = Fixture::new(27, 0.5);
        let t = f.t.clone();
        let thresholds = f.thresholds.clone();
        let cal = calibration(&thresholds);
        let mut c = config(method, 0.3, 0.05);
        c.clear = 5;
        let mut buf_b = vec![0.0; Monitor::storage_len(N, M)];
        let one = MonitorConfig {
            all_isolations: false,
            ..c
        };
        let mut b = Monitor::new(&t.view(), &cal, one, &mut buf_b).unwrap();
        let mut a = f.monitor(c);
        let mut rng = Rng::new(10);
        for k in 0..150 {
            let mut zx = noise(&mut rng, N, 0.05);
            if (30..90).contains(&k) {
                zx[2] += 2.0;
            }
            if (60..120).contains(&k) {
                zx[4] -= 3.0;
            }
            let (x, u) = raw(&t, &zx, &noise(&mut rng, M, 0.05));
            let (da, db) = (a.step(&x, &u).unwrap(), b.step(&x, &u).unwrap());
            assert_eq!(da.events, db.events, "{method} k={k}");
            assert_eq!(da.declarations, db.declarations, "{method} k={k}");
            assert_eq!(da.statistic, db.statistic, "{method} k={k}");
            assert_eq!(da.isolation(method), db.isolation(method), "{method} k={k}");
            let others = Method::ALL.into_iter().filter(|&m| m != method);
            assert!(others.into_iter().all(|m| db.isolation(m).is_none()));
        }
    }
}

// ---- The session's per-row rules (aerofdi_core::Session) ----

/// A session of `f`'s model with `config` and `rules`.
fn session<'s>(
    t: &TestModel,
    thresholds: &[f64],
    config: MonitorConfig,
    rules: SessionConfig,
    buf: &'s mut [f64],
) -> Session<'s> {
    Session::new(&t.view(), &calibration(thresholds), config, rules, buf).unwrap()
}

/// A row of small noise, with a fault of 2.5 on sensor 3 between `from` and `to` (row indices).
fn faulty_row(
    t: &TestModel,
    rng: &mut Rng,
    k: usize,
    from: usize,
    to: usize,
) -> (Vec<f64>, Vec<f64>) {
    let mut zx = noise(rng, N, 0.01);
    if (from..to).contains(&k) {
        zx[3] += 2.5;
    }
    raw(t, &zx, &noise(rng, M, 0.01))
}

fn rules(segment_gap_s: f64, trigger_at: Option<f64>) -> SessionConfig {
    SessionConfig {
        segment_gap_s,
        trigger_at,
    }
}

#[test]
fn a_session_is_the_monitor_with_a_new_segment_after_each_gap_between_used_rows() {
    let f = Fixture::new(31, 0.5);
    let mut c = config(Method::RbeTr, 0.3, 0.05);
    c.clear = 5;
    c.release = 6;
    let gap = 0.5;
    let mut buf_s = vec![0.0; Session::storage_len(N, M)];
    let mut s = session(&f.t, &f.thresholds, c, rules(gap, None), &mut buf_s);
    let mut buf_m = vec![0.0; Monitor::storage_len(N, M)];
    let mut mon = Monitor::new(&f.t.view(), &calibration(&f.thresholds), c, &mut buf_m).unwrap();
    let mut rng = Rng::new(9);
    let (mut time, mut last_used, mut starts) = (0.0, None::<f64>, 0);
    for k in 0..400 {
        // Steps of 0.1 s, some of 0.4–1.2 s (gaps, or not), and unused rows in between.
        time += if rng.uniform(0.0, 1.0) < 0.05 {
            rng.uniform(0.4, 1.2)
        } else {
            0.1
        };
        if rng.uniform(0.0, 1.0) < 0.1 {
            s.unused(time).unwrap();
            continue;
        }
        let (x, u) = faulty_row(&f.t, &mut rng, k, 100, 200);
        let expected_start = last_used.is_none_or(|l| time - l > gap);
        if expected_start {
            mon.new_segment();
            starts += 1;
        }
        last_used = Some(time);
        let step = s.step(time, &x, &u).unwrap();
        assert_eq!(step.new_segment, expected_start, "k={k}");
        assert_eq!(step.time, time);
        assert_eq!(step.diagnosis, mon.step(&x, &u).unwrap(), "k={k}");
        assert_eq!(s.segments().count, starts);
        assert_eq!(s.last_time(), Some(time));
    }
    assert!(starts > 2, "the rows have gaps");
}

#[test]
fn a_refused_row_changes_nothing() {
    let f = Fixture::new(32, 0.5);
    let c = config(Method::MahaTr, 0.3, 0.05);
    let mut buf_a = vec![0.0; Session::storage_len(N, M)];
    let mut a = session(&f.t, &f.thresholds, c, rules(1.0, None), &mut buf_a);
    let mut buf_b = vec![0.0; Session::storage_len(N, M)];
    let mut b = session(&f.t, &f.thresholds, c, rules(1.0, None), &mut buf_b);
    let mut rng = Rng::new(10);
    // Times in steps of 1/8 s, exact in binary.
    let time = |k: usize| 0.125 * k as f64;
    for k in 0..150 {
        let (x, u) = faulty_row(&f.t, &mut rng, k, 50, 90);
        if k > 0 {
            let previous = time(k - 1);
            // Equal, backwards, non-finite times and wrong lengths are refused by `a`.
            for bad in [
                previous,
                previous - 0.0625,
                f64::NAN,
                f64::INFINITY,
                -f64::INFINITY,
            ] {
                let e = a.step(bad, &x, &u).unwrap_err();
                let expected = if bad.is_finite() {
                    Error::TimeNotAfter
                } else {
                    Error::TimeNotFinite
                };
                assert_eq!(e, expected, "{bad}");
                assert_eq!(a.unused(bad).unwrap_err(), expected);
                assert_eq!(a.step_residual(bad, &x[..N]).unwrap_err(), expected);
                assert_eq!(a.last_time(), Some(previous));
            }
            let t = time(k);
            assert!(matches!(a.step(t, &x[1..], &u), Err(Error::Length { .. })));
            assert!(matches!(a.step(t, &x, &[]), Err(Error::Length { .. })));
            assert!(matches!(
                a.step_residual(t, &x[1..]),
                Err(Error::Length { .. })
            ));
            assert_eq!(a.last_time(), Some(previous));
        }
        assert_eq!(
            a.step(time(k), &x, &u).unwrap(),
            b.step(time(k), &x, &u).unwrap(),
            "k={k}"
        );
    }
}

#[test]
fn a_non_finite_row_is_skipped_without_changing_the_state() {
    let f = Fixture::new(33, 0.5);
    let mut c = config(Method::RbePr, 0.3, 0.05);
    c.clear = 5;
    let mut buf_a = vec![0.0; Session::storage_len(N, M)];
    let mut a = session(&f.t, &f.thresholds, c, rules(1.0, None), &mut buf_a);
    let mut buf_b = vec![0.0; Session::storage_len(N, M)];
    let mut b = session(&f.t, &f.thresholds, c, rules(1.0, None), &mut buf_b);
    let mut rng = Rng::new(11);
    let mut skipped = 0;
    for k in 0..200 {
        let time = 0.1 * k as f64;
        let (x, u) = faulty_row(&f.t, &mut rng, k, 60, 120);
        if k % 7 == 3 {
            // `a` gets a row with a missing value between two of `b`'s.
            let mut bad = x.clone();
            bad[k % N] = if k % 2 == 0 { f64::NAN } else { f64::INFINITY };
            let step = a.step(time - 0.05, &bad, &u).unwrap();
            assert!(step.diagnosis.skipped && !step.new_segment);
            assert!(step.diagnosis.events == Default::default());
            assert!(step.diagnosis.isolations.iter().all(Option::is_none));
            skipped += 1;
        }
        let (da, db) = (a.step(time, &x, &u).unwrap(), b.step(time, &x, &u).unwrap());
        // The same state: everything but the sample counter, which counts skipped samples.
        assert_eq!(da.diagnosis.sample, db.diagnosis.sample + skipped, "k={k}");
        let same = Diagnosis {
            sample: db.diagnosis.sample,
            ..da.diagnosis
        };
        assert_eq!(
            (same, da.detected_at),
            (db.diagnosis, db.detected_at),
            "k={k}"
        );
    }
    assert!(skipped > 20);
}

#[test]
fn the_trigger_starts_the_bank_at_the_first_used_row_at_or_after_it() {
    let f = Fixture::new(34, 1e9);
    let mut c = config(Method::RbeTr, 1.0, 0.0);
    c.activation = Activation::External;
    // Rows every 1/8 s; row 40 (t = 5) is unused, so each trigger starts the bank at t = 5.125.
    for trigger in [5.0, 5.0625, 5.125] {
        let mut buf = vec![0.0; Session::storage_len(N, M)];
        let mut s = session(&f.t, &f.thresholds, c, rules(1.0, Some(trigger)), &mut buf);
        let mut rng = Rng::new(12);
        let (mut declared, mut first_active, mut reached) = (None, None, false);
        for k in 0..200 {
            let time = 0.125 * k as f64;
            assert_eq!(s.trigger_pending(), (!reached).then_some(trigger), "k={k}");
            reached |= time >= trigger;
            if k == 40 {
                s.unused(time).unwrap();
                continue;
            }
            let (x, u) = faulty_row(&f.t, &mut rng, k, 30, 200);
            let step = s.step(time, &x, &u).unwrap();
            let d = &step.diagnosis;
            // Thresholds of 1e9: the detector never alarms, only the trigger starts the bank.
            assert!(!d.events.detected);
            if time < trigger {
                assert!(!d.active && d.declared.is_none(), "t={time}");
            } else if first_active.is_none() {
                assert!(d.active || d.events.declared.is_some(), "t={time}");
                first_active = Some(time);
            }
            match d.events.declared {
                Some(x) if declared.is_none() => declared = Some((x.sensor, step.detected_at)),
                Some(_) => {}
                None => assert_eq!(step.detected_at, None),
            }
        }
        assert_eq!(first_active, Some(5.125), "trigger {trigger}");
        assert_eq!(declared, Some((3, Some(5.125))), "trigger {trigger}");
        assert_eq!(s.trigger_pending(), None);
    }
    // A trigger after the last row is still pending; bad settings are refused.
    let mut buf = vec![0.0; Session::storage_len(N, M)];
    let mut s = session(&f.t, &f.thresholds, c, rules(1.0, Some(30.0)), &mut buf);
    s.unused(29.0).unwrap();
    assert_eq!(s.trigger_pending(), Some(30.0));
    for bad in [
        rules(0.0, None),
        rules(f64::NAN, None),
        rules(f64::INFINITY, None),
        rules(1.0, Some(f64::NAN)),
    ] {
        let mut buf = vec![0.0; Session::storage_len(N, M)];
        let e = Session::new(&f.t.view(), &calibration(&f.thresholds), c, bad, &mut buf);
        assert!(matches!(e, Err(Error::InvalidParameter { .. })), "{bad:?}");
    }
}

#[test]
fn a_declaration_reports_the_detection_that_started_its_bank() {
    let f = Fixture::new(35, 0.5);
    let mut c = config(Method::RbeTr, 0.3, 0.02);
    c.clear = 5;
    let mut buf = vec![0.0; Session::storage_len(N, M)];
    let mut s = session(&f.t, &f.thresholds, c, rules(1.0, None), &mut buf);
    let mut rng = Rng::new(13);
    let (mut detected, mut declarations) = (None, 0);
    for k in 0..300 {
        let time = 0.1 * k as f64;
        let (x, u) = faulty_row(&f.t, &mut rng, k % 100, 30, 70);
        let step = s.step(time, &x, &u).unwrap();
        let d = &step.diagnosis;
        if d.events.detected {
            detected = Some(time);
        }
        match d.events.declared {
            Some(_) => {
                assert_eq!(step.detected_at, detected, "k={k}");
                declarations += 1;
            }
            None => assert_eq!(step.detected_at, None),
        }
    }
    assert!(declarations >= 2, "{declarations}");
    // Reset: back to a fresh session, any time accepted.
    s.reset();
    assert_eq!((s.last_time(), s.segments().count), (None, 0));
    assert!(
        s.step(-5.0, &f.t.raw_x(&[0.0; N]), &f.t.raw_u(&[0.0; M]))
            .unwrap()
            .new_segment
    );
}

#[test]
fn a_copied_session_continues_identically() {
    let f = Fixture::new(36, 0.5);
    let mut c = config(Method::MahaPr, 0.3, 0.02);
    c.clear = 5;
    let mut buf_a = vec![0.0; Session::storage_len(N, M)];
    let mut a = session(&f.t, &f.thresholds, c, rules(0.5, None), &mut buf_a);
    let mut buf_b = vec![0.0; Session::storage_len(N, M)];
    let mut b = session(&f.t, &f.thresholds, c, rules(0.5, None), &mut buf_b);
    let mut rng = Rng::new(14);
    let time = |k: usize| 0.1 * k as f64 + if k >= 60 { 2.0 } else { 0.0 };
    for k in 0..40 {
        let (x, u) = faulty_row(&f.t, &mut rng, k, 30, 80);
        a.step(time(k), &x, &u).unwrap();
    }
    b.copy_state_from(&a).unwrap();
    for k in 40..120 {
        let (x, u) = faulty_row(&f.t, &mut rng, k, 30, 80);
        assert_eq!(
            a.step(time(k), &x, &u).unwrap(),
            b.step(time(k), &x, &u).unwrap()
        );
    }
    assert_eq!(a.segments(), b.segments());
    assert_eq!(a.segments().count, 2);
    let mut buf_c = vec![0.0; Session::storage_len(N, M)];
    let mut other = session(&f.t, &f.thresholds, c, rules(0.6, None), &mut buf_c);
    assert!(other.copy_state_from(&a).is_err());
}
