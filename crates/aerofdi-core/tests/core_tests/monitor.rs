//! The online monitor end to end: calibration through the per-sample API, detection,
//! activation, declaration, skipped samples, trigger and reset.

use crate::common;

use aerofdi_core::{
    Activation, Calibration, DetectorConfig, Frame, Method, Monitor, MonitorConfig, PreparedModel,
    Storage,
};
use common::{Rng, TestModel, random_model};

const N: usize = 6;
const M: usize = 3;

/// Fault-free raw samples: z-scores with small noise, so `‖ρ‖²` stays far below the threshold.
fn healthy(t: &TestModel, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let zx: Vec<f64> = (0..t.n).map(|_| rng.uniform(-1e-3, 1e-3)).collect();
    let zu: Vec<f64> = (0..t.m).map(|_| rng.uniform(-1e-3, 1e-3)).collect();
    (t.raw_x(&zx), t.raw_u(&zu))
}

/// Mean fault-free `min(e⁺, e⁻)` per sensor, computed as the std crate would: by calling
/// `PreparedModel::load` and `PreparedModel::isolate` on training samples.
fn calibrate(t: &TestModel, method: Method) -> Vec<f64> {
    let mut mb = vec![0.0; PreparedModel::storage_len(t.n, t.m)];
    let mut fb = vec![0.0; Frame::len(t.n, t.m)];
    let model = PreparedModel::new(&t.view(), &mut mb).unwrap();
    let mut frame = Frame::new(t.n, t.m, &mut fb).unwrap();
    let mut rng = Rng::new(99);
    let mut sum = vec![0.0; t.n];
    let mut errors = vec![0.0; t.n];
    for _ in 0..200 {
        let (x, u) = healthy(t, &mut rng);
        model.load(&mut frame, &x, &u).unwrap();
        model.isolate(method, &frame, &mut errors).unwrap().unwrap();
        sum.iter_mut()
            .zip(&errors)
            .for_each(|(s, e)| *s += e / 200.0);
    }
    sum
}

struct Fixture {
    t: TestModel,
    pr: Vec<f64>,
    tr: Vec<f64>,
    buf: Vec<f64>,
}

impl Fixture {
    fn new(seed: u64) -> Self {
        let t = random_model(N, M, seed);
        Fixture {
            pr: calibrate(&t, Method::MahaPr),
            tr: calibrate(&t, Method::MahaTr),
            buf: vec![0.0; Monitor::storage_len(N, M)],
            t,
        }
    }

    fn monitor(&mut self, config: MonitorConfig) -> Monitor<'_> {
        let cal = Calibration {
            mean_distance_maha_pr: &self.pr,
            mean_distance_maha_tr: &self.tr,
            direction_thresholds: &[1.0; N],
            slow_direction_thresholds: &[1.0; N],
        };
        Monitor::new(&self.t.view(), &cal, config, &mut self.buf).unwrap()
    }
}

fn detector() -> DetectorConfig {
    // Healthy ‖ρ‖² here is ~1e-6/scale; the faults below give ‖ρ‖² ≫ 1.
    DetectorConfig {
        threshold: 1.0,
        persistence: 3,
        window: 5,
    }
}

#[test]
fn detects_activates_and_declares_the_faulty_sensor() {
    for method in Method::ALL {
        for (seed, sensor, a) in [(1, 0, 4.0), (2, 3, -6.0), (3, 5, 10.0)] {
            let mut f = Fixture::new(seed);
            let t = f.t.clone();
            let mut mon = f.monitor(MonitorConfig::new(method, detector()));
            let mut rng = Rng::new(7);
            for k in 0..20 {
                let (x, u) = healthy(&t, &mut rng);
                let d = mon.step(&x, &u).unwrap();
                assert_eq!(d.sample, k);
                assert!(!d.skipped && !d.detected && !d.active && d.declared.is_none());
                assert!(d.statistic >= 0.0 && d.statistic < 1.0);
            }
            let mut beliefs = vec![0.0; N];
            mon.beliefs(&mut beliefs).unwrap();
            assert!(beliefs.iter().all(|&b| (b - 1.0 / N as f64).abs() < 1e-12));
            let mut declared_at = None;
            for k in 20..40 {
                let (mut x, u) = healthy(&t, &mut rng);
                x[sensor] += a * t.std_x[sensor];
                let d = mon.step(&x, &u).unwrap();
                // Persistence: the third faulty sample raises the alarm and starts the bank,
                // which declares at once; the fault is then reconstructed, the residual is
                // clean again and the bank stops.
                assert_eq!(d.detected, k == 22, "{method} k={k}");
                assert_eq!(d.events.detected, k == 22, "{method} k={k}");
                assert!(!d.active);
                if k <= 22 {
                    for m in Method::ALL {
                        let iso = d.isolation(m).unwrap();
                        assert_eq!(iso.sensor, sensor, "{m}");
                        let rel = (iso.amplitude - a * t.std_x[sensor]).abs()
                            / (a * t.std_x[sensor]).abs();
                        assert!(
                            rel < 0.01,
                            "{m}: {} vs {}",
                            iso.amplitude,
                            a * t.std_x[sensor]
                        );
                    }
                }
                if let Some(dec) = d.events.declared {
                    assert!(declared_at.is_none(), "{method}: declared twice");
                    declared_at = Some(k);
                    assert_eq!(dec.sensor, sensor, "{method}");
                    assert_eq!(dec.amplitude, d.isolation(method).map(|i| i.amplitude));
                }
                if let Some(dec) = d.declared {
                    assert_eq!(dec.sensor, sensor, "{method}");
                    assert_eq!(d.declarations.len(), 1);
                    // The reconstruction estimates the amplitude of a nearly noise-free fault.
                    let amp = dec.amplitude.unwrap();
                    let rel = (amp - a * t.std_x[sensor]).abs() / (a * t.std_x[sensor]).abs();
                    assert!(rel < 0.01, "{method} k={k}: {amp}");
                }
            }
            // Nearly noise-free, the faulty sensor's ẽ ≪ 1: declared on the activation sample.
            assert_eq!(declared_at, Some(22), "{method}");
        }
    }
}

#[test]
fn non_finite_samples_are_skipped_without_touching_state() {
    let mut f = Fixture::new(4);
    let t = f.t.clone();
    let mut mon = f.monitor(MonitorConfig::new(Method::RbeTr, detector()));
    let mut rng = Rng::new(3);
    let fault = |rng: &mut Rng| {
        let (mut x, u) = healthy(&t, rng);
        x[1] += 3.0 * t.std_x[1];
        (x, u)
    };
    for _ in 0..2 {
        let (x, u) = fault(&mut rng);
        mon.step(&x, &u).unwrap();
    }
    let mut before = vec![0.0; N];
    mon.beliefs(&mut before).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (mut x, u) = fault(&mut rng);
        x[4] = bad;
        let d = mon.step(&x, &u).unwrap();
        assert!(d.skipped && d.statistic.is_nan() && !d.detected && !d.active);
        assert!(d.isolations.iter().all(Option::is_none) && d.declared.is_none());
        let (x, mut u) = fault(&mut rng);
        u[0] = bad;
        assert!(mon.step(&x, &u).unwrap().skipped);
    }
    let mut after = vec![0.0; N];
    mon.beliefs(&mut after).unwrap();
    assert_eq!(before, after);
    // The detector history did not move either: the third *valid* faulty sample alarms.
    let (x, u) = fault(&mut rng);
    let d = mon.step(&x, &u).unwrap();
    assert_eq!(d.sample, 8);
    assert!(d.detected && d.events.detected);
    assert_eq!(d.declared.map(|d| d.sensor), Some(1));
    // A skipped sample after declaration keeps the declaration, without an amplitude.
    let (mut x, u) = fault(&mut rng);
    x[0] = f64::NAN;
    let d = mon.step(&x, &u).unwrap();
    assert!(d.skipped && !d.detected && !d.active);
    assert_eq!(d.declared.map(|d| (d.sensor, d.amplitude)), Some((1, None)));
    // Wrong lengths are errors, not skips.
    assert!(mon.step(&x[..N - 1], &u).is_err());
    assert!(mon.step(&x, &u[..M - 1]).is_err());
}

#[test]
fn external_trigger_and_reset() {
    let mut f = Fixture::new(5);
    let t = f.t.clone();
    let mut config = MonitorConfig::new(Method::MahaPr, detector());
    config.activation = Activation::External;
    let mut mon = f.monitor(config);
    let mut rng = Rng::new(11);
    let faulty = |rng: &mut Rng| {
        let (mut x, u) = healthy(&t, rng);
        x[2] -= 5.0 * t.std_x[2];
        (x, u)
    };
    // The detector alarms, but with external activation the bank does not start.
    for _ in 0..10 {
        let (x, u) = faulty(&mut rng);
        let d = mon.step(&x, &u).unwrap();
        assert!(!d.active && d.declared.is_none());
    }
    mon.trigger();
    let (x, u) = faulty(&mut rng);
    let d = mon.step(&x, &u).unwrap();
    // Declared on the first update; the bank then stops and the declaration stands.
    assert!(!d.active && d.detected);
    assert_eq!(d.events.declared.map(|d| d.sensor), Some(2));
    assert_eq!(d.declared.map(|d| d.sensor), Some(2));
    let (x, u) = faulty(&mut rng);
    assert_eq!(
        mon.step(&x, &u).unwrap().declared.map(|d| d.sensor),
        Some(2)
    );

    mon.reset();
    let (x, u) = healthy(&t, &mut rng);
    let d = mon.step(&x, &u).unwrap();
    assert_eq!(d.sample, 0);
    assert!(!d.detected && !d.active && d.declared.is_none());
    let mut b = vec![0.0; N];
    mon.beliefs(&mut b).unwrap();
    assert!(b.iter().all(|&b| (b - 1.0 / N as f64).abs() < 1e-12));
    // Ideal detection at k_f on a fault-free monitor: trigger, then the fault.
    mon.trigger();
    let (x, u) = faulty(&mut rng);
    let d = mon.step(&x, &u).unwrap();
    assert!(!d.active && !d.detected);
    assert_eq!(d.events.declared.map(|d| d.sensor), Some(2));
    assert_eq!(mon.config().method, Method::MahaPr);
    assert_eq!(mon.model().n(), N);
}

#[test]
fn zero_residual_sample_does_not_update_the_bank() {
    let mut f = Fixture::new(6);
    let t = f.t.clone();
    let mut mon = f.monitor(MonitorConfig::new(Method::RbePr, detector()));
    mon.trigger();
    let d = mon.step(&t.mean_x, &t.mean_u).unwrap();
    assert!(!d.skipped && d.active && d.statistic == 0.0);
    assert!(d.isolations.iter().all(Option::is_none));
    let mut b = vec![0.0; N];
    mon.beliefs(&mut b).unwrap();
    assert!(b.iter().all(|&b| (b - 1.0 / N as f64).abs() < 1e-12));
}

#[test]
fn invalid_configuration_is_rejected() {
    let mut f = Fixture::new(7);
    let t = f.t.clone();
    let pr = f.pr.clone();
    let mut zero = f.tr.clone();
    zero[2] = 0.0;
    let config = MonitorConfig::new(Method::MahaTr, detector());
    let mut buf = vec![0.0; Monitor::storage_len(N, M)];
    let bad_cal = Calibration {
        mean_distance_maha_pr: &pr,
        mean_distance_maha_tr: &zero,
        direction_thresholds: &[1.0; N],
        slow_direction_thresholds: &[1.0; N],
    };
    assert!(Monitor::new(&t.view(), &bad_cal, config, &mut buf).is_err());
    let short = Calibration {
        mean_distance_maha_pr: &pr[..N - 1],
        mean_distance_maha_tr: &f.tr,
        direction_thresholds: &[1.0; N],
        slow_direction_thresholds: &[1.0; N],
    };
    assert!(Monitor::new(&t.view(), &short, config, &mut buf).is_err());
    let good = Calibration {
        mean_distance_maha_pr: &pr,
        mean_distance_maha_tr: &f.tr,
        direction_thresholds: &[1.0; N],
        slow_direction_thresholds: &[1.0; N],
    };
    let mut c = config;
    c.detector.window = 0;
    assert!(Monitor::new(&t.view(), &good, c, &mut buf).is_err());
    let mut c = config;
    c.alpha = -1.0;
    assert!(Monitor::new(&t.view(), &good, c, &mut buf).is_err());
    let mut c = config;
    c.belief_threshold = 1.5;
    assert!(Monitor::new(&t.view(), &good, c, &mut buf).is_err());
    assert!(Monitor::new(&t.view(), &good, config, &mut buf[1..]).is_err());
    // A fixed-size buffer, as a flight computer would hold in a static.
    let mut s = Storage::<{ Monitor::storage_len(N, M) }>::new();
    assert!(Monitor::new(&t.view(), &good, config, s.as_mut_slice()).is_ok());
    assert_eq!(f.monitor(config).config().method, Method::MahaTr);
}

#[test]
fn an_undeclared_bank_is_released_after_quiet_samples() {
    for release in [0u32, 4] {
        let mut f = Fixture::new(8);
        let t = f.t.clone();
        let mut config = MonitorConfig::new(Method::MahaPr, detector());
        config.release = release;
        // Beliefs that hardly move: the bank never declares, so only release stops it.
        config.alpha = 1e-9;
        let mut mon = f.monitor(config);
        let mut rng = Rng::new(3);
        // Three faulty samples raise the alarm (3 of 5) and start the bank.
        for _ in 0..3 {
            let (mut x, u) = healthy(&t, &mut rng);
            x[1] += 3.0 * t.std_x[1];
            mon.step(&x, &u).unwrap();
        }
        let mut active = Vec::new();
        for _ in 0..12 {
            let (x, u) = healthy(&t, &mut rng);
            active.push(mon.step(&x, &u).unwrap().active);
        }
        // The alarm holds while 3 of the last 5 are over: 2 more samples; then 4 quiet ones.
        let expected: Vec<bool> = (0..12).map(|k| release == 0 || k < 2 + 3).collect();
        assert_eq!(active, expected, "release {release}");
    }
}
