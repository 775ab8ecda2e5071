//! No panics and no poisoned state on arbitrary inputs: garbage models are rejected with an
//! error, and arbitrary raw samples (NaN, ±∞, huge, subnormal) go through `Monitor::step`.

use crate::common;

use aerofdi_core::{
    BELIEF_FLOOR, Calibration, DetectorConfig, Frame, Method, ModelView, Monitor, MonitorConfig,
    PreparedModel,
};
use common::random_model;
use proptest::prelude::*;

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -5.0f64..5.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(5e-324),
        1 => Just(0.0),
        1 => any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Any values and sizes in a model view: `PreparedModel::new` returns, it never panics.
    #[test]
    fn garbage_models_do_not_panic(
        n in 0usize..5,
        m in 0usize..3,
        values in prop::collection::vec(wild(), 200),
        lens in prop::collection::vec(0usize..30, 8),
        exact in any::<bool>(),
        finite in any::<bool>(),
    ) {
        // Half the cases have the right sizes, so validation gets past the length checks; half
        // of those have finite values only, which reach the factorisation and eq 30.
        let lens = if exact { vec![n, n, m, m, n * n, n * m, n * n, n * n] } else { lens };
        let mut it = values
            .iter()
            .map(|&v| if finite && !v.is_finite() { 0.5 } else { v })
            .cycle();
        let mut take = |len: usize| -> Vec<f64> { (&mut it).take(len).collect() };
        let mut parts: Vec<Vec<f64>> = lens.iter().map(|&l| take(l)).collect();
        if exact && finite {
            for i in 0..n {
                parts[4][i * n + i] = 1.0;
            }
        }
        let view = ModelView {
            n,
            m,
            mean_x: &parts[0],
            std_x: &parts[1],
            mean_u: &parts[2],
            std_u: &parts[3],
            w: &parts[4],
            wu: &parts[5],
            s_r: &parts[6],
            w_t: &parts[7],
        };
        let mut buf = vec![0.0; PreparedModel::storage_len(n, m).min(10_000)];
        let _ = PreparedModel::new(&view, &mut buf);
        let mut frame = vec![0.0; Frame::len(n, m)];
        let _ = Frame::new(n, m, &mut frame);
    }

    /// Arbitrary raw samples through every method's monitor: always `Ok`, beliefs in bounds,
    /// statistics either NaN (skipped) or finite and non-negative.
    #[test]
    fn wild_samples_do_not_panic_or_poison(
        seed in any::<u64>(),
        method in prop::sample::select(Method::ALL.to_vec()),
        samples in prop::collection::vec(prop::collection::vec(wild(), 7), 1..40),
    ) {
        let (n, m) = (4, 3);
        let t = random_model(n, m, seed);
        let means = vec![1.0; n];
        let cal = Calibration {
            mean_distance_maha_pr: &means,
            mean_distance_maha_tr: &means,
            direction_thresholds: &means,
            slow_direction_thresholds: &means,
        };
        let detector = DetectorConfig { threshold: 10.0, persistence: 2, window: 4 };
        let mut buf = vec![0.0; Monitor::storage_len(n, m)];
        let mut mon = Monitor::new(&t.view(), &cal, MonitorConfig::new(method, detector), &mut buf).unwrap();
        let mut beliefs = vec![0.0; n];
        for (k, s) in samples.iter().enumerate() {
            if k == 3 {
                mon.trigger();
            }
            let d = mon.step(&s[..n], &s[n..]).unwrap();
            prop_assert!(d.skipped == d.statistic.is_nan());
            prop_assert!(d.skipped || (d.statistic.is_finite() && d.statistic >= 0.0));
            if d.skipped {
                prop_assert!(s.iter().any(|v| !v.is_finite()) || s.iter().any(|v| v.abs() > 1e150));
            }
            for iso in d.isolations.iter().flatten() {
                prop_assert!(iso.sensor < n && iso.amplitude.is_finite());
            }
            mon.beliefs(&mut beliefs).unwrap();
            for b in &beliefs {
                prop_assert!((BELIEF_FLOOR..=1.0 - BELIEF_FLOOR).contains(b));
            }
        }
    }
}
