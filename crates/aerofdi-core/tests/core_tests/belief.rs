//! The Bayesian bank (eq 40–43) against a direct evaluation of Bayes' rule, and its bounds.

use aerofdi_core::{
    BELIEF_FLOOR, BeliefBank, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD, Error, Scaling,
};
use proptest::prelude::*;

fn beliefs(bank: &BeliefBank<'_>) -> Vec<f64> {
    let mut out = vec![0.0; bank.n()];
    bank.beliefs(&mut out).unwrap();
    out
}

/// Eq 40–41 evaluated literally.
fn bayes(prior: f64, e: f64, alpha: f64) -> f64 {
    let f = (-alpha * e).exp() * prior;
    let n = (-alpha / e).exp() * (1.0 - prior);
    f / (f + n)
}

#[test]
fn starts_at_one_over_n() {
    for n in [2, 3, 14] {
        let mut s = vec![0.0; n];
        let bank = BeliefBank::new(&mut s, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD).unwrap();
        for b in beliefs(&bank) {
            assert!((b - 1.0 / n as f64).abs() < 1e-15);
        }
        assert_eq!(bank.declared(), None);
    }
}

#[test]
fn one_update_is_bayes_rule() {
    let alpha = 0.9;
    let errors = [0.3, 0.8, 1.0, 1.7, 4.0];
    let mut s = vec![0.0; 5];
    let mut bank = BeliefBank::new(&mut s, alpha, 0.99).unwrap();
    let mut expected: Vec<f64> = vec![0.2; 5];
    for _ in 0..3 {
        assert!(bank.update(&errors, Scaling::None).unwrap());
        for (p, &e) in expected.iter_mut().zip(&errors) {
            *p = bayes(*p, e, alpha);
        }
        for (b, p) in beliefs(&bank).iter().zip(&expected) {
            assert!((b - p).abs() < 1e-12, "{b} vs {p}");
        }
    }
    // ẽ = 1 leaves the belief where it was; ẽ < 1 raises it, ẽ > 1 lowers it.
    let b = beliefs(&bank);
    assert!((b[2] - 0.2).abs() < 1e-15);
    assert!(b[0] > 0.2 && b[1] > 0.2 && b[3] < 0.2 && b[4] < 0.2);
}

#[test]
fn scaling_by_mean_and_by_second_smallest() {
    let mut s = vec![0.0; 4];
    let mut bank = BeliefBank::new(&mut s, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD).unwrap();
    // Errors equal to their means: ẽ = 1 everywhere, nothing moves.
    let means = [0.5, 1.5, 2.0, 3.0];
    bank.update(&means, Scaling::ByMean(&means)).unwrap();
    assert!(beliefs(&bank).iter().all(|b| (b - 0.25).abs() < 1e-15));
    // Halving sensor 1's error: ẽ = 1/2, Bayes' rule with α = ln 2 on the scaled error.
    bank.update(&[0.5, 0.75, 2.0, 3.0], Scaling::ByMean(&means))
        .unwrap();
    let b = beliefs(&bank);
    assert!((b[1] - bayes(0.25, 0.5, DEFAULT_ALPHA)).abs() < 1e-12);

    // §5.2.2: the nearest rises, the second stays, all others fall.
    bank.reset();
    bank.update(&[3.0, 1.0, 2.0, 2.0], Scaling::BySecondSmallest)
        .unwrap();
    let b = beliefs(&bank);
    assert!(b[1] > 0.25);
    assert!((b[2] - 0.25).abs() < 1e-15 && (b[3] - 0.25).abs() < 1e-15);
    assert!(b[0] < 0.25);
    assert!((b[1] - bayes(0.25, 0.5, DEFAULT_ALPHA)).abs() < 1e-12);

    // A zero second-smallest error is ambiguous: no update.
    bank.reset();
    assert!(
        !bank
            .update(&[0.0, 0.0, 2.0, 2.0], Scaling::BySecondSmallest)
            .unwrap()
    );
    assert!(beliefs(&bank).iter().all(|b| (b - 0.25).abs() < 1e-15));
    assert!(bank.update(&[1.0; 3], Scaling::None).is_err());
    assert!(bank.update(&[1.0; 4], Scaling::ByMean(&[1.0; 3])).is_err());
}

#[test]
fn declares_the_first_to_reach_the_threshold_and_latches() {
    let mut s = vec![0.0; 3];
    let mut bank = BeliefBank::new(&mut s, DEFAULT_ALPHA, 0.7).unwrap();
    bank.update(&[1.0, 0.9, 1.0], Scaling::None).unwrap();
    assert_eq!(bank.declared(), None);
    // Sensor 2 jumps over the threshold while sensor 1 creeps; 2 is declared.
    bank.update(&[1.0, 0.9, 0.01], Scaling::None).unwrap();
    assert_eq!(bank.declared(), Some(2));
    // Later evidence moves beliefs but not the declaration.
    for _ in 0..50 {
        bank.update(&[1.0, 0.01, 100.0], Scaling::None).unwrap();
    }
    assert_eq!(bank.declared(), Some(2));
    assert!(bank.belief(2).unwrap() < 0.7 && bank.belief(1).unwrap() > 0.7);
    bank.reset();
    assert_eq!(bank.declared(), None);
    // Two at once: the higher belief wins.
    bank.update(&[0.2, 0.1, 1.0], Scaling::None).unwrap();
    assert_eq!(bank.declared(), Some(1));
    assert_eq!(bank.belief(3), None);
}

#[test]
fn saturated_filters_recover() {
    let mut s = vec![0.0; 2];
    let mut bank = BeliefBank::new(&mut s, DEFAULT_ALPHA, 0.7).unwrap();
    for _ in 0..10_000 {
        bank.update(&[0.0, f64::INFINITY], Scaling::None).unwrap();
    }
    let b = beliefs(&bank);
    assert!((b[0] - (1.0 - BELIEF_FLOOR)).abs() < 1e-15 && (b[1] - BELIEF_FLOOR).abs() < 1e-15);
    // ln((1−ε)/ε) ≈ 27.6 log-odds to cross; ẽ = 1/4 gives α(4 − 1/4) ≈ 2.6 per sample.
    let mut steps = 0;
    while bank.belief(1).unwrap() < 0.5 {
        bank.update(&[4.0, 0.25], Scaling::None).unwrap();
        steps += 1;
        assert!(steps < 20);
    }
    assert!(bank.belief(0).unwrap() < 0.5);
}

#[test]
fn parameters_are_validated() {
    let mut s = vec![0.0; 3];
    for alpha in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            BeliefBank::new(&mut s, alpha, 0.7).unwrap_err(),
            Error::InvalidParameter { what: "alpha" }
        );
    }
    for t in [0.0, 1.0, f64::NAN, -0.5] {
        assert!(BeliefBank::new(&mut s, 1.0, t).is_err());
    }
    assert_eq!(
        BeliefBank::new(&mut [0.0], 1.0, 0.7).unwrap_err(),
        Error::TooFewSensors { n: 1 }
    );
    assert!(bank_beliefs_len_checked());
}

fn bank_beliefs_len_checked() -> bool {
    let mut s = vec![0.0; 3];
    let bank = BeliefBank::new(&mut s, 1.0, 0.7).unwrap();
    bank.beliefs(&mut [0.0; 2]).is_err()
}

fn any_error() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1e300),
        Just(f64::MAX),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::NAN),
        Just(-1.0),
        0.0f64..10.0,
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Whatever the errors, scaling and α, every belief stays in [ε, 1 − ε] ⊂ (0, 1).
    #[test]
    fn beliefs_stay_inside_the_bounds(
        n in 2usize..8,
        alpha in prop_oneof![Just(DEFAULT_ALPHA), 1e-6f64..1e6],
        samples in prop::collection::vec(prop::collection::vec(any_error(), 8), 1..60),
        means in prop::collection::vec(any_error(), 8),
        kind in 0u8..3,
    ) {
        let mut s = vec![0.0; n];
        let mut bank = BeliefBank::new(&mut s, alpha, 0.7).unwrap();
        for e in &samples {
            let scaling = match kind {
                0 => Scaling::None,
                1 => Scaling::ByMean(&means[..n]),
                _ => Scaling::BySecondSmallest,
            };
            bank.update(&e[..n], scaling).unwrap();
            for b in beliefs(&bank) {
                prop_assert!((BELIEF_FLOOR..=1.0 - BELIEF_FLOOR).contains(&b), "{}", b);
            }
        }
    }
}
