//! `fit` on the real Citation II flights in ../shared: identities of the fitted model and the
//! consistency of what the model file records.

use crate::common;

use aerofdi::data::read_flight;
use nalgebra::DMatrix;

fn mat(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows.len(), rows[0].len(), &aerofdi::ModelFile::flat(rows))
}

#[test]
fn citation_model_satisfies_the_identities_of_the_method() {
    let Some((a, b)) = common::citation() else {
        return;
    };
    let config = common::citation_config();
    let train = [read_flight(&a, &config).unwrap()];
    let validate = [read_flight(&b, &config).unwrap()];
    let model = aerofdi::fit(&config, &train, &validate).unwrap();
    let n = model.n_x();
    assert_eq!((n, model.n_u()), (12, 9));
    assert_eq!(model.training_files[0].rows, 48_321);
    assert_eq!(model.validation_files[0].rows, 43_391);

    // eq 30 and eq 31.
    let s_r = mat(&model.residual_covariance);
    let w_t = mat(&model.transform);
    let w = DMatrix::identity(n, n) - mat(&model.wx);
    let whitened = &w_t * &s_r * w_t.transpose();
    assert!((whitened - DMatrix::identity(n, n)).amax() < 1e-9);
    let lambda = &w_t * &w * w.transpose() * w_t.transpose();
    let scale = model.eigenvalues[0];
    for i in 0..n {
        assert!((lambda[(i, i)] - model.eigenvalues[i]).abs() < 1e-9 * scale);
        for j in 0..n {
            if i != j {
                assert!(
                    lambda[(i, j)].abs() < 1e-9 * scale,
                    "Λ[{i},{j}] = {}",
                    lambda[(i, j)]
                );
            }
        }
    }

    for (i, s) in model.selection.iter().enumerate() {
        // Zero diagonal, and exactly the selected regressors have coefficients.
        assert_eq!(model.wx[i][i], 0.0);
        let nonzero = model.wx[i]
            .iter()
            .chain(&model.wu[i])
            .filter(|c| **c != 0.0)
            .count();
        assert_eq!(nonzero, s.regressors.len(), "{}", s.sensor);
        assert_eq!(s.regressors[..], s.stepwise_order[..s.regressors.len()]);
        // The chosen size is the minimum of the validation curve.
        let k = s.regressors.len();
        let min = s
            .validation_rmse_by_size
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert_eq!(s.validation_rmse_by_size[k], min);
        // The Gram-matrix curves agree with the residuals computed row by row.
        assert!((s.train_rmse_by_size[k] - s.train_rmse).abs() < 1e-9);
        assert!((s.validation_rmse_by_size[k] - s.validation_rmse.unwrap()).abs() < 1e-9);
        // Training RMSE never grows with more regressors (nested least squares).
        for pair in s.train_rmse_by_size.windows(2) {
            assert!(pair[1] <= pair[0] + 1e-12);
        }
    }
    // The linear models explain the air data well (normalised RMSE well below 1).
    assert!(model.selection[0].train_rmse < 0.3);
    assert!(model.selection[1].train_rmse < 0.3);

    // Round trip of the model file, byte for byte.
    let json = model.to_json().unwrap();
    let again = aerofdi::ModelFile::from_json(&json, std::path::Path::new("m.json")).unwrap();
    assert_eq!(again, model);
    assert_eq!(again.to_json().unwrap(), json);
}
