//! Dryden continuous turbulence, MIL-F-8785C §3.7.2 (translational components, body axes).
//!
//! Spectra, with scale length L and intensity σ (equal for all axes above 2000 ft):
//! Φ_u(Ω) = σ² (2L/π) / (1 + (LΩ)²),  Φ_v,w(Ω) = σ² (L/π) (1 + 3(LΩ)²) / (1 + (LΩ)²)².
//! In time at air speed V (T = L/V) these are the outputs of
//! H_u(s) = σ √(2T) / (1 + Ts) and H_v,w(s) = σ √T (1 + √3 T s) / (1 + Ts)², driven by
//! unit-intensity white noise. Each first-order lag is discretised exactly
//! (Gauss–Markov form), so the variances hold for any step. L = 1750 ft (533 m), the
//! MIL-F-8785C medium/high-altitude scale; σ ∈ [0.3, 1.8] m/s covers light to moderate
//! turbulence (at low altitude MIL-F-8785C gives σ_w = 0.1 W₂₀ with W₂₀ = 15 kt light,
//! 30 kt moderate, i.e. 0.77 and 1.54 m/s).

use crate::pmath::Portable;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Turbulence scale length, m.
const SCALE_LENGTH: f64 = 533.4;

/// State of the three Dryden filters.
#[derive(Clone, Debug)]
pub(crate) struct Dryden {
    sigma: f64,
    /// u filter state, and for v and w: first stage x1 and second stage x2.
    xu: f64,
    xv: [f64; 2],
    xw: [f64; 2],
}

impl Dryden {
    /// Turbulence of intensity `sigma` (m/s), starting from calm.
    pub fn new(sigma: f64) -> Self {
        Self {
            sigma,
            xu: 0.0,
            xv: [0.0; 2],
            xw: [0.0; 2],
        }
    }

    /// Advances the filters by `dt` at air speed `tas`; returns the gust velocity in body
    /// axes (u_g, v_g, w_g), m/s.
    pub fn step<R: Rng>(&mut self, dt: f64, tas: f64, rng: &mut R) -> [f64; 3] {
        let t = SCALE_LENGTH / tas.max(10.0);
        let a = (-dt / t).pexp();
        // Unit-intensity white noise through 1/(1+Ts) has variance 1/(2T).
        let drive = ((1.0 - a * a) / (2.0 * t)).sqrt();
        let sigma = self.sigma;
        let mut n = || -> f64 { StandardNormal.sample(rng) };
        self.xu = a * self.xu + drive * n();
        let u = sigma * (2.0 * t).sqrt() * self.xu;
        let second = |x: &mut [f64; 2], noise: f64| {
            let x1_old = x[0];
            x[0] = a * x[0] + drive * noise;
            // Second lag driven by x1 (trapezoidal input over the step).
            x[1] = a * x[1] + (1.0 - a) * 0.5 * (x1_old + x[0]);
            // (1 + √3 T s)/(1 + T s) = √3 + (1 − √3)/(1 + T s)
            let s3 = 3f64.sqrt();
            sigma * t.sqrt() * (s3 * x[0] + (1.0 - s3) * x[1])
        };
        let v = second(&mut self.xv, n());
        let w = second(&mut self.xw, n());
        [u, v, w]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream};

    #[test]
    fn variances_match_the_dryden_intensity() {
        let sigma = 1.5;
        let mut d = Dryden::new(sigma);
        let mut rng = stream(3, 0, Stream::Turbulence);
        let (mut su, mut sv, mut sw) = (0.0, 0.0, 0.0);
        let n = 400_000;
        for i in 0..n + 5000 {
            let g = d.step(0.05, 50.0, &mut rng);
            if i >= 5000 {
                su += g[0] * g[0];
                sv += g[1] * g[1];
                sw += g[2] * g[2];
            }
        }
        // 20 000 s of 10.7-s correlation time ≈ 1900 independent samples: ±10 %.
        for s in [su, sv, sw] {
            let std = (s / n as f64).sqrt();
            assert!((std - sigma).abs() < 0.15 * sigma, "std {std}");
        }
    }
}
