//! The monitor's online machinery: the directional statistic against a direct computation, the
//! bias tracker (a running mean, frozen while alarmed), reconstruction and clearing of declared
//! faults with a second fault declared after a first, state copies and `step_residual`.

use crate::common;

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Diagnosis, Method, Monitor, MonitorConfig, Statistic,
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
