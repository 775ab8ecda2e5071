//! The data must suit the paper's method: each sensor linearly predictable from the
//! other sensors and the inputs, with a normalised RMSE well below 1 but not zero.
//! As in the paper (§6–7): fitted by least squares on five training flights of
//! 28 minutes, evaluated on a held-out validation flight.

use aerofdi_sim::{COLUMNS, Flight, simulate_flight};

/// Solves the symmetric positive-definite system `a x = b` by Cholesky factorisation.
fn cholesky_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for j in 0..n {
        for k in 0..j {
            let l = a[j][k];
            for row in a[j..].iter_mut() {
                row[j] -= row[k] * l;
            }
        }
        let d = a[j][j].sqrt();
        assert!(d > 0.0, "regressors are collinear");
        for row in a[j..].iter_mut() {
            row[j] /= d;
        }
    }
    for i in 0..n {
        b[i] = (b[i] - (0..i).map(|k| a[i][k] * b[k]).sum::<f64>()) / a[i][i];
    }
    for i in (0..n).rev() {
        b[i] = (b[i] - (i + 1..n).map(|k| a[k][i] * b[k]).sum::<f64>()) / a[i][i];
    }
    b
}

/// Signals 1..=20 of row `k` (all columns but time) followed by a constant 1.
fn row(f: &Flight, k: usize) -> Vec<f64> {
    let mut r: Vec<f64> = f.columns()[1..].iter().map(|c| c[k]).collect();
    r.push(1.0);
    r
}

#[test]
fn sensors_are_linearly_predictable_from_the_others() {
    let train: Vec<Flight> = (0..5)
        .map(|i| simulate_flight(1, i, 1680.0).expect("flight"))
        .collect();
    let test = simulate_flight(1, 5, 1875.0).expect("flight");
    let m = COLUMNS.len(); // 20 signals + constant
    // Standardise with the training statistics, then one Gram matrix serves every model.
    let rows: Vec<Vec<f64>> = train
        .iter()
        .flat_map(|f| (0..f.len()).map(move |k| row(f, k)))
        .collect();
    let n = rows.len() as f64;
    let mean: Vec<f64> = (0..m)
        .map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / n)
        .collect();
    let scale: Vec<f64> = (0..m)
        .map(|j| {
            let v = rows.iter().map(|r| (r[j] - mean[j]).powi(2)).sum::<f64>() / n;
            if v > 0.0 { v.sqrt() } else { 1.0 }
        })
        .collect();
    let z = |r: &[f64]| -> Vec<f64> {
        (0..m)
            .map(|j| {
                if j + 1 == m {
                    1.0
                } else {
                    (r[j] - mean[j]) / scale[j]
                }
            })
            .collect()
    };
    let mut gram = vec![vec![0.0; m]; m];
    for r in &rows {
        let r = z(r);
        for i in 0..m {
            for j in 0..m {
                gram[i][j] += r[i] * r[j];
            }
        }
    }
    let test_rows: Vec<Vec<f64>> = (0..test.len()).map(|k| z(&row(&test, k))).collect();

    let mut report = Vec::new();
    for (target, &name) in COLUMNS.iter().enumerate().take(15).skip(1) {
        let t = target - 1;
        let others: Vec<usize> = (0..m).filter(|&j| j != t).collect();
        let a = others
            .iter()
            .map(|&i| others.iter().map(|&j| gram[i][j]).collect())
            .collect();
        let b = others.iter().map(|&i| gram[i][t]).collect();
        let beta = cholesky_solve(a, b);
        let y: Vec<f64> = test_rows
            .iter()
            .map(|r| r[t] * scale[t] + mean[t])
            .collect();
        let my = y.iter().sum::<f64>() / y.len() as f64;
        let sd = (y.iter().map(|v| (v - my).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
        let mse = test_rows
            .iter()
            .zip(&y)
            .map(|(r, y)| {
                let pred: f64 = others.iter().zip(&beta).map(|(&j, b)| r[j] * b).sum();
                (pred * scale[t] + mean[t] - y).powi(2)
            })
            .sum::<f64>()
            / y.len() as f64;
        let e = mse.sqrt() / sd;
        report.push(format!("{name}={e:.3} (RMSE {:.4})", mse.sqrt()));
        // Noise and unmodelled nonlinearity keep every model imperfect.
        assert!(
            e > 0.02,
            "{name} is predicted too perfectly ({e}): no noise?"
        );
        // Heading is an integral of the yaw rate with no algebraic relation to the other
        // signals. The rest must be predicted well below their spread; the air data,
        // longitudinal load factor and heights (linear physics) very well.
        let limit = match name {
            "psi" => f64::INFINITY,
            "alpha" | "tas" | "nx" | "zlaser" | "zgps" => 0.25,
            _ => 0.8,
        };
        assert!(e < limit, "{name} NRMSE {e} ≥ {limit}");
    }
    println!("validation NRMSE: {}", report.join(", "));
}
