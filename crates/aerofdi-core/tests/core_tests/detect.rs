//! M-of-N persistence of the detector.

use aerofdi_core::{Detector, DetectorConfig, MAX_WINDOW};
use proptest::prelude::*;

fn config(threshold: f64, persistence: usize, window: usize) -> DetectorConfig {
    DetectorConfig {
        threshold,
        persistence,
        window,
    }
}

#[test]
fn three_of_five() {
    let mut d = Detector::new(config(1.0, 3, 5)).unwrap();
    let seq = [2.0, 0.0, 2.0, 0.5, 2.0, 2.0, 1.0, 0.0, 0.0, 2.0, 2.0];
    // Over threshold (> 1): 1 0 1 0 1 1 0 0 0 1 1 → windows of 5 hold 3 at indices 4, 5, 6.
    let alarms: Vec<bool> = seq.iter().map(|&s| d.update(s)).collect();
    let expected = [
        false, false, false, false, true, true, true, false, false, false, false,
    ];
    assert_eq!(alarms, expected);
    // NaN does not move the history; the state is kept.
    assert!(!d.update(f64::NAN));
    assert!(d.update(2.0));
    assert!(d.alarm());
    assert!(d.update(f64::NAN));
    d.reset();
    assert!(!d.alarm());
    assert!(!d.update(2.0));
}

#[test]
fn invalid_configs() {
    for c in [
        config(f64::NAN, 1, 1),
        config(-1.0, 1, 1),
        config(f64::INFINITY, 1, 1),
        config(1.0, 0, 5),
        config(1.0, 6, 5),
        config(1.0, 1, 0),
        config(1.0, 1, MAX_WINDOW + 1),
    ] {
        assert!(Detector::new(c).is_err(), "{c:?}");
    }
    assert!(Detector::new(config(0.0, MAX_WINDOW, MAX_WINDOW)).is_ok());
}

proptest! {
    /// The alarm is exactly "at least M of the last N finite statistics exceed the threshold".
    #[test]
    fn matches_a_direct_count(
        window in 1usize..=MAX_WINDOW,
        frac in 0.0f64..1.0,
        stats in prop::collection::vec(prop_oneof![0.0f64..2.0, Just(f64::NAN), Just(f64::INFINITY)], 0..200),
    ) {
        let persistence = 1 + ((window - 1) as f64 * frac) as usize;
        let mut d = Detector::new(config(1.0, persistence, window)).unwrap();
        let mut seen: Vec<bool> = Vec::new();
        for &s in &stats {
            let alarm = d.update(s);
            if !s.is_nan() {
                seen.push(s > 1.0);
            }
            let start = seen.len().saturating_sub(window);
            let count = seen[start..].iter().filter(|&&o| o).count();
            prop_assert_eq!(alarm, count >= persistence);
        }
    }
}
