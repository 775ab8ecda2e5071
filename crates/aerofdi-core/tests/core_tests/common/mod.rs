//! Random well-conditioned models for the tests and the benchmark, with `W_t` computed
//! independently of the crate: nalgebra's Cholesky of `S_r` and symmetric eigen-decomposition of
//! `L⁻¹ W Wᵀ L⁻ᵀ` (eq 28–31: `W_t = Qᵀ L⁻¹`, so `W_t S_r W_tᵀ = I`).
#![allow(dead_code)] // each test binary uses its own subset

use aerofdi_core::ModelView;
use nalgebra::{DMatrix, DVector};

/// splitmix64: a small deterministic generator, so every model is a function of its seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// An owned model; [`TestModel::view`] borrows it as the crate's input.
#[derive(Debug, Clone)]
pub struct TestModel {
    pub n: usize,
    pub m: usize,
    pub mean_x: Vec<f64>,
    pub std_x: Vec<f64>,
    pub mean_u: Vec<f64>,
    pub std_u: Vec<f64>,
    pub w: Vec<f64>,
    pub wu: Vec<f64>,
    pub s_r: Vec<f64>,
    pub w_t: Vec<f64>,
}

impl TestModel {
    pub fn view(&self) -> ModelView<'_> {
        ModelView {
            n: self.n,
            m: self.m,
            mean_x: &self.mean_x,
            std_x: &self.std_x,
            mean_u: &self.mean_u,
            std_u: &self.std_u,
            w: &self.w,
            wu: &self.wu,
            s_r: &self.s_r,
            w_t: &self.w_t,
        }
    }

    pub fn w_mat(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.n, self.n, &self.w)
    }

    pub fn wu_mat(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.n, self.m, &self.wu)
    }

    pub fn s_mat(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.n, self.n, &self.s_r)
    }

    pub fn wt_mat(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.n, self.n, &self.w_t)
    }

    /// Raw sensor values whose z-scores are `z`.
    pub fn raw_x(&self, z: &[f64]) -> Vec<f64> {
        z.iter()
            .zip(&self.mean_x)
            .zip(&self.std_x)
            .map(|((z, mu), s)| mu + s * z)
            .collect()
    }

    /// Raw input values whose z-scores are `z`.
    pub fn raw_u(&self, z: &[f64]) -> Vec<f64> {
        z.iter()
            .zip(&self.mean_u)
            .zip(&self.std_u)
            .map(|((z, mu), s)| mu + s * z)
            .collect()
    }
}

/// `W_t` with `W_t S W_tᵀ = I` and `W_t W Wᵀ W_tᵀ` diagonal (eq 30–31).
pub fn whitening(w: &DMatrix<f64>, s: &DMatrix<f64>) -> DMatrix<f64> {
    let l = s.clone().cholesky().expect("test S_r is SPD").unpack();
    let l_inv = l
        .clone()
        .try_inverse()
        .expect("Cholesky factor is invertible");
    let c = &l_inv * w * w.transpose() * l_inv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let eig = c.symmetric_eigen();
    eig.eigenvectors.transpose() * l_inv
}

/// A random model: `W` with unit diagonal and off-diagonal entries in ±0.6/√n, `W_u` in ±1,
/// `S_r = A Aᵀ/n + 0.2 I` scaled by a random factor, `W_t` from [`whitening`].
pub fn random_model(n: usize, m: usize, seed: u64) -> TestModel {
    let mut rng = Rng::new(seed);
    let spread = 0.6 / (n as f64).sqrt();
    let mut w = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            w[i * n + j] = if i == j {
                1.0
            } else {
                rng.uniform(-spread, spread)
            };
        }
    }
    let wu = (0..n * m).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let a = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
    let scale = rng.uniform(0.01, 2.0);
    let s = (&a * a.transpose() / n as f64 + DMatrix::identity(n, n) * 0.2) * scale;
    let s = (&s + s.transpose()) * 0.5;
    let w_mat = DMatrix::from_row_slice(n, n, &w);
    let w_t = whitening(&w_mat, &s);
    TestModel {
        n,
        m,
        mean_x: (0..n).map(|_| rng.uniform(-10.0, 10.0)).collect(),
        std_x: (0..n).map(|_| rng.uniform(0.1, 10.0)).collect(),
        mean_u: (0..m).map(|_| rng.uniform(-10.0, 10.0)).collect(),
        std_u: (0..m).map(|_| rng.uniform(0.1, 10.0)).collect(),
        w,
        wu,
        s_r: row_major(&s),
        w_t: row_major(&w_t),
    }
}

pub fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(a.nrows() * a.ncols());
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            out.push(a[(i, j)]);
        }
    }
    out
}

/// Direct eq 13–14: the 2n Mahalanobis distances with an explicit `S_r⁻¹`, reduced per sensor
/// to `min(e_j⁺, e_j⁻)`.
pub fn direct_maha_pr(model: &TestModel, r: &[f64]) -> Vec<f64> {
    let s_inv = model.s_mat().try_inverse().expect("S_r invertible");
    let r = DVector::from_column_slice(r);
    let r_bar = &r / r.norm();
    let w = model.w_mat();
    let mut plus = Vec::new();
    let mut minus = Vec::new();
    for j in 0..model.n {
        let w_bar = w.column(j) / w.column(j).norm();
        let g_plus = &r_bar - &w_bar;
        let g_minus = &r_bar + &w_bar;
        plus.push((g_plus.transpose() * &s_inv * &g_plus)[(0, 0)].sqrt());
        minus.push((g_minus.transpose() * &s_inv * &g_minus)[(0, 0)].sqrt());
    }
    plus.iter().zip(&minus).map(|(p, q)| p.min(*q)).collect()
}
