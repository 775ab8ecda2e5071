//! The data must suit the paper's method: each sensor linearly predictable from the
//! other sensors and the inputs, with a normalised RMSE well below 1 but not zero.
//! Fitted by least squares on three 30-minute flights, evaluated on a fourth.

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

/// Regressor rows (all columns except time and the target, plus a constant) and targets.
fn rows(f: &Flight, target: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let cols = f.columns();
    let x = (0..f.len())
        .map(|k| {
            let mut r: Vec<f64> = (1..COLUMNS.len())
                .filter(|&c| c != target)
                .map(|c| cols[c][k])
                .collect();
            r.push(1.0);
            r
        })
        .collect();
    (x, cols[target].clone())
}

fn nrmse(train: &[Flight], test: &Flight, target: usize) -> f64 {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for f in train {
        let (x, y) = rows(f, target);
        xs.extend(x);
        ys.extend(y);
    }
    // Standardise regressors for conditioning.
    let n = xs[0].len();
    let mean: Vec<f64> = (0..n)
        .map(|j| xs.iter().map(|r| r[j]).sum::<f64>() / xs.len() as f64)
        .collect();
    let scale: Vec<f64> = (0..n)
        .map(|j| {
            let v = xs.iter().map(|r| (r[j] - mean[j]).powi(2)).sum::<f64>() / xs.len() as f64;
            if v > 0.0 { v.sqrt() } else { 1.0 }
        })
        .collect();
    let z = |r: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|j| {
                if j + 1 == n {
                    1.0
                } else {
                    (r[j] - mean[j]) / scale[j]
                }
            })
            .collect()
    };
    let mut ata = vec![vec![0.0; n]; n];
    let mut aty = vec![0.0; n];
    for (r, y) in xs.iter().zip(&ys) {
        let r = z(r);
        for i in 0..n {
            aty[i] += r[i] * y;
            for j in 0..n {
                ata[i][j] += r[i] * r[j];
            }
        }
    }
    let beta = cholesky_solve(ata, aty);
    let (x, y) = rows(test, target);
    let my = y.iter().sum::<f64>() / y.len() as f64;
    let sd = (y.iter().map(|v| (v - my).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
    let mse = x
        .iter()
        .zip(&y)
        .map(|(r, y)| (z(r).iter().zip(&beta).map(|(a, b)| a * b).sum::<f64>() - y).powi(2))
        .sum::<f64>()
        / y.len() as f64;
    mse.sqrt() / sd
}

#[test]
fn sensors_are_linearly_predictable_from_the_others() {
    // Three 30-minute training flights and one validation flight of the default seed.
    let flights: Vec<Flight> = (0..4)
        .map(|i| simulate_flight(1, i, 1800.0).expect("flight"))
        .collect();
    let mut report = Vec::new();
    for (target, &name) in COLUMNS.iter().enumerate().take(15).skip(1) {
        let e = nrmse(&flights[..3], &flights[3], target);
        report.push(format!("{name}={e:.3}"));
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
            "alpha" | "tas" | "nx" | "zlaser" | "zgps" => 0.3,
            _ => 0.9,
        };
        assert!(e < limit, "{name} NRMSE {e} ≥ {limit}");
    }
    println!("validation NRMSE: {}", report.join(" "));
}
