//! Residuals and the four isolators on random well-conditioned models, checked against direct
//! evaluations of the paper's equations.

use crate::common;

use aerofdi_core::{Frame, Isolation, Method, ModelView, PreparedModel, Validity};
use common::{TestModel, direct_maha_pr, random_model};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

struct Prepared {
    model_buf: Vec<f64>,
    frame_buf: Vec<f64>,
}

impl Prepared {
    fn new(t: &TestModel) -> Self {
        Prepared {
            model_buf: vec![0.0; PreparedModel::storage_len(t.n, t.m)],
            frame_buf: vec![0.0; Frame::len(t.n, t.m)],
        }
    }

    fn parts(&mut self, view: &ModelView<'_>) -> (PreparedModel<'_>, Frame<'_>) {
        let model = PreparedModel::new(view, &mut self.model_buf).expect("valid model");
        let frame = Frame::new(view.n, view.m, &mut self.frame_buf).expect("frame");
        (model, frame)
    }
}

/// Every method through `isolate`, checked against `isolation` and `isolate_all`.
fn isolate_all(
    model: &PreparedModel<'_>,
    frame: &Frame<'_>,
    n: usize,
) -> [(Option<Isolation>, Vec<f64>); 4] {
    let each = Method::ALL.map(|method| {
        let mut errors = vec![0.0; n];
        let iso = model
            .isolate(method, frame, &mut errors)
            .expect("sizes match");
        // The path without errors gives the same isolation.
        assert_eq!(model.isolation(method, frame).unwrap(), iso, "{method}");
        (iso, errors)
    });
    // All four at once: bit for bit the same (NaN where there is no isolation).
    let mut errors = vec![0.0; 4 * n];
    let all = model.isolate_all(frame, &mut errors).unwrap();
    for (k, (iso, e)) in each.iter().enumerate() {
        assert_eq!(all[k], *iso);
        let same = e
            .iter()
            .zip(&errors[k * n..(k + 1) * n])
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(
            same,
            "{}: {e:?} vs {:?}",
            Method::ALL[k],
            &errors[k * n..(k + 1) * n]
        );
    }
    each
}

fn assert_rel(a: f64, b: f64, tol: f64) {
    assert!(
        (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-300),
        "{a} vs {b} (tol {tol})"
    );
}

/// Random z-scored sample.
fn random_z(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = common::Rng::new(seed);
    (0..len).map(|_| rng.uniform(-3.0, 3.0)).collect()
}

fn model_strategy() -> impl Strategy<Value = (usize, usize, u64)> {
    (2usize..=10, 0usize..=5, any::<u64>())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Eq 6 and 25 against nalgebra on the z-scored sample.
    #[test]
    fn residuals_match_eq_6_and_25((n, m, seed) in model_strategy(), sample in any::<u64>()) {
        let t = random_model(n, m, seed);
        let view = t.view();
        let mut p = Prepared::new(&t);
        let (model, mut frame) = p.parts(&view);
        let zx = random_z(n, sample);
        let zu = random_z(m, sample ^ 1);
        let v = model.load(&mut frame, &t.raw_x(&zx), &t.raw_u(&zu)).unwrap();
        prop_assert_eq!(v, Validity::Finite);
        let r = t.w_mat() * DVector::from_column_slice(&zx) - t.wu_mat() * DVector::from_column_slice(&zu);
        let rho = t.wt_mat() * &r;
        for i in 0..n {
            prop_assert!((frame.residual()[i] - r[i]).abs() <= 1e-9 * (1.0 + r.norm()));
            prop_assert!((frame.transformed()[i] - rho[i]).abs() <= 1e-9 * (1.0 + rho.norm()));
        }
        prop_assert!((frame.statistic() - rho.norm_squared()).abs() <= 1e-9 * (1.0 + rho.norm_squared()));
        let maha = (r.transpose() * t.s_mat().try_inverse().unwrap() * &r)[(0, 0)];
        prop_assert!((frame.mahalanobis2() - maha).abs() <= 1e-9 * (1.0 + maha));
    }

    /// A noise-free fault `x = a·ε_i` (u at its mean) gives `r = a·w_i`: every method isolates
    /// sensor i, and every amplitude estimate is exactly a (eq 19, 21, 35, 39), σ_i·a in units.
    #[test]
    fn noise_free_fault_is_isolated_with_exact_amplitude(
        (n, m, seed) in model_strategy(),
        sensor in any::<prop::sample::Index>(),
        magnitude in 0.01f64..100.0,
        negative in any::<bool>(),
    ) {
        let t = random_model(n, m, seed);
        let i = sensor.index(n);
        let a = if negative { -magnitude } else { magnitude };
        let view = t.view();
        let mut p = Prepared::new(&t);
        let (model, mut frame) = p.parts(&view);
        let mut z = vec![0.0; n];
        z[i] = a;
        model.load(&mut frame, &t.raw_x(&z), &t.mean_u).unwrap();
        for (method, (iso, errors)) in Method::ALL.iter().zip(isolate_all(&model, &frame, n)) {
            let iso = iso.expect("a fault is isolated");
            prop_assert_eq!(iso.sensor, i, "{}", method);
            assert_rel(iso.amplitude_normalised, a, 1e-9);
            assert_rel(iso.amplitude, a * t.std_x[i], 1e-9);
            // The faulty sensor's error vanishes (relative to the residual's scale).
            let scale = if method.is_distance() { 1.0 } else if *method == Method::RbePr {
                frame.residual().iter().map(|v| v * v).sum::<f64>().sqrt()
            } else {
                frame.statistic().sqrt()
            };
            prop_assert!(errors[i] <= 1e-6 * scale, "{} error {}", method, errors[i]);
        }
    }

    /// Maha-Tr and RBE-Tr isolate the same sensor on every sample (see `isolate` docs), and their
    /// errors are the direct eq 32–33 and eq 36–37; RBE-Pr's are the direct eq 20–21.
    #[test]
    fn transformed_methods_agree_and_errors_match_direct(
        (n, m, seed) in model_strategy(),
        sample in any::<u64>(),
    ) {
        let t = random_model(n, m, seed);
        let view = t.view();
        let mut p = Prepared::new(&t);
        let (model, mut frame) = p.parts(&view);
        let zx = random_z(n, sample);
        let zu = random_z(m, sample ^ 7);
        model.load(&mut frame, &t.raw_x(&zx), &t.raw_u(&zu)).unwrap();
        let [_, (maha_tr, e_mtr), (rbe_pr, e_rpr), (rbe_tr, e_rtr)] = isolate_all(&model, &frame, n);
        let (maha_tr, rbe_pr, rbe_tr) = (maha_tr.unwrap(), rbe_pr.unwrap(), rbe_tr.unwrap());
        prop_assert_eq!(maha_tr.sensor, rbe_tr.sensor);

        let r = DVector::from_column_slice(frame.residual());
        let rho = DVector::from_column_slice(frame.transformed());
        let w = t.w_mat();
        let w_rho = t.wt_mat() * &w;
        let rho_bar = &rho / rho.norm();
        for j in 0..n {
            let wr = w_rho.column(j).into_owned();
            let wr_bar = &wr / wr.norm();
            let d = (&rho_bar - &wr_bar).norm().min((&rho_bar + &wr_bar).norm());
            prop_assert!((e_mtr[j] - d).abs() <= 1e-9, "maha-tr {} vs {}", e_mtr[j], d);
            let f = wr.dot(&rho) / wr.dot(&wr);
            let d = (&rho - &wr * f).norm();
            prop_assert!((e_rtr[j] - d).abs() <= 1e-7 * (1.0 + rho.norm()), "rbe-tr {} vs {}", e_rtr[j], d);
            let wj = w.column(j).into_owned();
            let f = wj.dot(&r) / wj.dot(&wj);
            let d = (&r - &wj * f).norm();
            prop_assert!((e_rpr[j] - d).abs() <= 1e-7 * (1.0 + r.norm()), "rbe-pr {} vs {}", e_rpr[j], d);
        }
        // Eq 22 and 37: the isolated sensor has the least error and Â = f̂_{i_F}.
        let i = rbe_pr.sensor;
        prop_assert!(e_rpr.iter().all(|&e| e >= e_rpr[i] - 1e-7 * (1.0 + r.norm())));
        let wi = w.column(i).into_owned();
        assert_rel(rbe_pr.amplitude_normalised, wi.dot(&r) / wi.dot(&wi), 1e-9);
        let i = rbe_tr.sensor;
        let wr = w_rho.column(i).into_owned();
        assert_rel(rbe_tr.amplitude_normalised, wr.dot(&rho) / wr.dot(&wr), 1e-9);
        // Eq 35: Maha-Tr's amplitude is the PRIMARY residual of its sensor.
        prop_assert_eq!(maha_tr.amplitude_normalised, r[maha_tr.sensor]);
    }

    /// Maha-Pr's O(n²) formula equals eq 13–14 with an explicit S_r⁻¹ over all 2n columns.
    #[test]
    fn maha_pr_fast_formula_equals_direct(
        (n, m, seed) in model_strategy(),
        sample in any::<u64>(),
    ) {
        let t = random_model(n, m, seed);
        let view = t.view();
        let mut p = Prepared::new(&t);
        let (model, mut frame) = p.parts(&view);
        let zx = random_z(n, sample);
        let zu = random_z(m, sample ^ 3);
        model.load(&mut frame, &t.raw_x(&zx), &t.raw_u(&zu)).unwrap();
        let mut errors = vec![0.0; n];
        let iso = model.isolate(Method::MahaPr, &frame, &mut errors).unwrap().unwrap();
        let direct = direct_maha_pr(&t, frame.residual());
        for j in 0..n {
            prop_assert!((errors[j] - direct[j]).abs() <= 1e-9 * (1.0 + direct[j]), "{} vs {}", errors[j], direct[j]);
        }
        let best = direct.iter().cloned().fold(f64::INFINITY, f64::min);
        let first_best = direct.iter().position(|&d| d <= best + 1e-9).unwrap();
        // Unless two sensors are within rounding of each other, the choice is the direct argmin.
        if direct.iter().filter(|&&d| d <= best + 1e-9).count() == 1 {
            prop_assert_eq!(iso.sensor, first_best);
        }
        prop_assert_eq!(iso.amplitude_normalised, frame.residual()[iso.sensor]);
    }
}

#[test]
fn zero_residual_isolates_nothing() {
    let t = random_model(5, 3, 11);
    let view = t.view();
    let mut p = Prepared::new(&t);
    let (model, mut frame) = p.parts(&view);
    // Raw values at their means: z = 0 exactly, so r = 0 exactly.
    assert_eq!(
        model.load(&mut frame, &t.mean_x, &t.mean_u).unwrap(),
        Validity::Finite
    );
    assert!(frame.residual().iter().all(|&v| v == 0.0));
    for (iso, errors) in isolate_all(&model, &frame, 5) {
        assert_eq!(iso, None);
        assert!(errors.iter().all(|e| e.is_nan()));
    }
    assert_eq!(
        model.load_residual(&mut frame, &[0.0; 5]).unwrap(),
        Validity::Finite
    );
    assert!(
        isolate_all(&model, &frame, 5)
            .iter()
            .all(|(iso, _)| iso.is_none())
    );
}

/// A symmetric model on which every method ties between sensors 0 and 1: the lowest wins.
#[test]
fn ties_go_to_the_lowest_index() {
    let c = 0.3;
    let (w, s, wt) = ([1.0, c, c, 1.0], [1.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]);
    let view = ModelView {
        n: 2,
        m: 0,
        mean_x: &[0.0, 0.0],
        std_x: &[1.0, 1.0],
        mean_u: &[],
        std_u: &[],
        w: &w,
        wu: &[],
        s_r: &s,
        w_t: &wt,
    };
    let mut mb = vec![0.0; PreparedModel::storage_len(2, 0)];
    let mut fb = vec![0.0; Frame::len(2, 0)];
    let model = PreparedModel::new(&view, &mut mb).unwrap();
    let mut frame = Frame::new(2, 0, &mut fb).unwrap();
    for r in [[1.0, 1.0], [-2.0, -2.0]] {
        model.load_residual(&mut frame, &r).unwrap();
        for (method, (iso, errors)) in Method::ALL.iter().zip(isolate_all(&model, &frame, 2)) {
            assert_eq!(errors[0], errors[1], "{method}");
            assert_eq!(iso.unwrap().sensor, 0, "{method}");
        }
    }
}

#[test]
fn non_finite_samples_are_not_usable() {
    let t = random_model(4, 2, 5);
    let view = t.view();
    let mut p = Prepared::new(&t);
    let (model, mut frame) = p.parts(&view);
    let mut x = t.mean_x.clone();
    x[0] += 1.0;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut xb = x.clone();
        xb[2] = bad;
        assert_eq!(
            model.load(&mut frame, &xb, &t.mean_u).unwrap(),
            Validity::NonFinite
        );
        assert!(
            isolate_all(&model, &frame, 4)
                .iter()
                .all(|(iso, _)| iso.is_none())
        );
        let mut ub = t.mean_u.clone();
        ub[1] = bad;
        assert_eq!(
            model.load(&mut frame, &x, &ub).unwrap(),
            Validity::NonFinite
        );
    }
    // Finite but absurd readings are faults, not missing data: the z-scores are clamped, so
    // nothing overflows and the sensor reading 1e300 is isolated.
    let mut huge = t.mean_x.clone();
    huge[2] = 1e300;
    assert_eq!(
        model.load(&mut frame, &huge, &t.mean_u).unwrap(),
        Validity::Finite
    );
    assert!(frame.statistic().is_finite());
    for (method, (iso, _)) in Method::ALL.into_iter().zip(isolate_all(&model, &frame, 4)) {
        let iso = iso.unwrap();
        assert_eq!(iso.sensor, 2, "{method}");
        assert!(iso.amplitude.is_finite() && iso.amplitude > 0.0);
    }
    // A valid sample again is fine.
    assert_eq!(
        model.load(&mut frame, &x, &t.mean_u).unwrap(),
        Validity::Finite
    );
    assert_eq!(
        model
            .isolate(Method::RbeTr, &frame, &mut [0.0; 4])
            .unwrap()
            .map(|i| i.sensor),
        Some(0)
    );
}

#[test]
fn wrong_lengths_are_errors() {
    let t = random_model(4, 2, 9);
    let view = t.view();
    let mut p = Prepared::new(&t);
    let (model, mut frame) = p.parts(&view);
    assert!(model.load(&mut frame, &[0.0; 3], &t.mean_u).is_err());
    assert!(model.load(&mut frame, &t.mean_x, &[0.0; 3]).is_err());
    assert!(model.load_residual(&mut frame, &[0.0; 5]).is_err());
    model.load(&mut frame, &t.mean_x, &t.mean_u).unwrap();
    assert!(model.isolate_all(&frame, &mut [0.0; 15]).is_err());
    assert!(
        model
            .isolate(Method::MahaPr, &frame, &mut [0.0; 3])
            .is_err()
    );
    let mut other = vec![0.0; Frame::len(4, 1)];
    let other = Frame::new(4, 1, &mut other).unwrap();
    assert!(
        model
            .isolate(Method::MahaPr, &other, &mut [0.0; 4])
            .is_err()
    );
    assert!(model.amplitude(Method::MahaPr, &frame, 4).is_none());
    assert!(Frame::new(4, 2, &mut [0.0; 3]).is_err());
}

/// The crate's S_r⁻¹ w̄_j path agrees with nalgebra even for a strongly correlated S_r.
#[test]
fn ill_conditioned_covariance() {
    let n = 6;
    let mut t = random_model(n, 2, 42);
    let a = DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.999 });
    let s = a * 1e-3;
    t.s_r = common::row_major(&s);
    t.w_t = common::row_major(&common::whitening(&t.w_mat(), &s));
    let view = t.view();
    let mut p = Prepared::new(&t);
    let (model, mut frame) = p.parts(&view);
    let zx = random_z(n, 1);
    model
        .load(&mut frame, &t.raw_x(&zx), &t.raw_u(&[0.5, -0.5]))
        .unwrap();
    let mut errors = vec![0.0; n];
    model
        .isolate(Method::MahaPr, &frame, &mut errors)
        .unwrap()
        .unwrap();
    let direct = direct_maha_pr(&t, frame.residual());
    for j in 0..n {
        assert!(
            (errors[j] - direct[j]).abs() <= 1e-7 * (1.0 + direct[j]),
            "{} vs {}",
            errors[j],
            direct[j]
        );
    }
}

/// Row `j`: column `j` of the row-major `n×n` matrix `a`.
fn columns(a: &[f64], n: usize) -> Vec<f64> {
    (0..n * n).map(|k| a[(k % n) * n + k / n]).collect()
}

#[test]
fn the_constant_directions_are_the_derivation_on_the_columns_of_w() {
    for (n, m, seed) in [(2, 0, 1), (5, 2, 2), (12, 8, 3), (14, 6, 4)] {
        let t = random_model(n, m, seed);
        let mut p = Prepared::new(&t);
        let view = t.view();
        let (model, mut frame) = p.parts(&view);
        let mut storage = vec![0.0; aerofdi_core::Directions::storage_len(n)];
        let derived = model
            .derive_directions(&columns(model.w(), n), &mut storage)
            .unwrap();
        let constant = model.directions();
        assert_eq!(derived.n(), n);
        // Bit for bit: one derivation serves both.
        assert_eq!(derived.wbar(), constant.wbar());
        assert_eq!(derived.w_norm(), constant.w_norm());
        assert_eq!(derived.sinv_wbar(), constant.sinv_wbar());
        assert_eq!(derived.wbar_sinv_wbar(), constant.wbar_sinv_wbar());
        assert_eq!(derived.wrho_bar(), constant.wrho_bar());
        assert_eq!(derived.wrho_norm(), constant.wrho_norm());
        for k in 0..20 {
            let x = t.raw_x(&random_z(n, seed * 100 + k));
            let u = t.raw_u(&random_z(m, seed * 100 + k + 50));
            model.load(&mut frame, &x, &u).unwrap();
            for method in Method::ALL {
                let (mut e1, mut e2) = (vec![0.0; n], vec![0.0; n]);
                let a = model.isolate(method, &frame, &mut e1).unwrap();
                let b = model
                    .isolate_with(method, &frame, &derived, &mut e2)
                    .unwrap();
                assert_eq!(a, b, "{method}");
                assert_eq!(
                    e1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    e2.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
            }
        }
    }
}

/// The accessors against the paper's quantities computed directly with nalgebra.
#[test]
fn prepared_quantities_match_a_direct_computation() {
    let t = random_model(7, 3, 11);
    let n = t.n;
    let mut p = Prepared::new(&t);
    let view = t.view();
    let (model, _) = p.parts(&view);
    assert_eq!((model.n(), model.m()), (7, 3));
    assert_eq!(model.w(), t.w.as_slice());
    assert_eq!(model.wu(), t.wu.as_slice());
    assert_eq!(model.w_t(), t.w_t.as_slice());
    assert_eq!(model.mean_x(), t.mean_x.as_slice());
    assert_eq!(model.mean_u(), t.mean_u.as_slice());
    assert_eq!(model.std_x(), t.std_x.as_slice());
    let s = t.s_mat();
    let s_inv = s.clone().try_inverse().unwrap();
    let l_inv = DMatrix::from_row_slice(n, n, model.chol_inv());
    // L⁻¹ S_r L⁻ᵀ = I.
    let id = &l_inv * &s * l_inv.transpose();
    assert!((id - DMatrix::<f64>::identity(n, n)).amax() < 1e-10);
    let d = model.directions();
    let w_rho = t.wt_mat() * t.w_mat();
    for j in 0..n {
        let wj = t.w_mat().column(j).into_owned();
        let wbar = &wj / wj.norm();
        let row = |a: &[f64]| DVector::from_column_slice(&a[j * n..(j + 1) * n]);
        assert!((row(d.wbar()) - &wbar).amax() < 1e-14);
        assert_rel(d.w_norm()[j], wj.norm(), 1e-14);
        assert!((row(d.sinv_wbar()) - &s_inv * &wbar).amax() < 1e-9 * s_inv.amax());
        assert_rel(d.wbar_sinv_wbar()[j], wbar.dot(&(&s_inv * &wbar)), 1e-9);
        let wr = w_rho.column(j).into_owned();
        assert!((row(d.wrho_bar()) - &wr / wr.norm()).amax() < 1e-12);
        assert_rel(d.wrho_norm()[j], wr.norm(), 1e-12);
    }
}

/// Per-sample directions: a residual along direction `k` of an arbitrary direction set (unit
/// diagonal, as a Jacobian of a model that never uses its own sensor has) is isolated as `k`
/// with its amplitude by every method along those directions.
#[test]
fn per_sample_directions_isolate_a_fault_along_them() {
    let (n, m) = (6, 2);
    let t = random_model(n, m, 21);
    let mut p = Prepared::new(&t);
    let view = t.view();
    let (model, mut frame) = p.parts(&view);
    let mut rng = common::Rng::new(5);
    // Row j: the direction of sensor j, unlike the columns of W.
    let raw: Vec<f64> = (0..n * n)
        .map(|k| {
            if k / n == k % n {
                1.0
            } else {
                rng.uniform(-0.8, 0.8)
            }
        })
        .collect();
    let mut storage = vec![0.0; aerofdi_core::Directions::storage_len(n)];
    let dirs = model.derive_directions(&raw, &mut storage).unwrap();
    let mut errors = vec![0.0; n];
    for k in 0..n {
        for a in [-3.0, 0.5, 2.0] {
            let r: Vec<f64> = raw[k * n..(k + 1) * n].iter().map(|v| a * v).collect();
            model.load_residual(&mut frame, &r).unwrap();
            for method in Method::ALL {
                let iso = model
                    .isolate_with(method, &frame, &dirs, &mut errors)
                    .unwrap()
                    .unwrap();
                assert_eq!(iso.sensor, k, "{method} k {k} a {a}");
                assert_rel(iso.amplitude_normalised, a, 1e-9);
                assert_rel(iso.amplitude, a * t.std_x[k], 1e-9);
            }
        }
    }
}

#[test]
fn bad_per_sample_directions_are_errors() {
    let t = random_model(4, 1, 8);
    let n = t.n;
    let mut p = Prepared::new(&t);
    let view = t.view();
    let (model, frame) = p.parts(&view);
    let good = columns(model.w(), n);
    let mut storage = vec![0.0; aerofdi_core::Directions::storage_len(n)];
    let e = model
        .derive_directions(&good[1..], &mut storage)
        .unwrap_err();
    assert!(matches!(e, aerofdi_core::Error::Length { .. }), "{e:?}");
    let e = model
        .derive_directions(&good, &mut storage[1..])
        .unwrap_err();
    assert!(matches!(e, aerofdi_core::Error::Length { .. }), "{e:?}");
    let mut nan = good.clone();
    nan[3] = f64::NAN;
    let e = model.derive_directions(&nan, &mut storage).unwrap_err();
    assert!(matches!(e, aerofdi_core::Error::NonFinite { .. }), "{e:?}");
    let mut off = good.clone();
    off[2 * n + 2] = 1.5;
    let e = model.derive_directions(&off, &mut storage).unwrap_err();
    assert_eq!(e, aerofdi_core::Error::NotUnitDiagonal { index: 2 });
    // Directions of another size are refused by the isolators.
    let other = random_model(3, 1, 9);
    let mut q = Prepared::new(&other);
    let other_view = other.view();
    let (other_model, _) = q.parts(&other_view);
    let mut errors = vec![0.0; n];
    let e = model
        .isolate_with(
            Method::RbePr,
            &frame,
            &other_model.directions(),
            &mut errors,
        )
        .unwrap_err();
    assert!(matches!(e, aerofdi_core::Error::Length { .. }), "{e:?}");
}
