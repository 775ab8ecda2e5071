//! Terrain elevation under the flight track: one region per data set (all its flights
//! start from the same area), a base elevation plus a sum of randomly oriented
//! sinusoidal ridges (wavelengths 1.5–25 km), a smooth stand-in for rolling
//! countryside that the laser altimeter sees and the GPS altitude does not.

use crate::pmath::Portable;
use crate::rng::{Stream, stream};
use rand::RngExt;

/// Number of sinusoidal components.
const WAVES: usize = 6;
/// Maximum total relief amplitude about the base elevation, m.
pub(crate) const MAX_RELIEF: f64 = 80.0;

/// A terrain elevation field over north/east coordinates.
#[derive(Clone, Debug)]
pub(crate) struct Terrain {
    /// Mean elevation above MSL, m.
    pub base: f64,
    /// (amplitude m, wavenumber north 1/m, wavenumber east 1/m, phase rad)
    waves: [(f64, f64, f64, f64); WAVES],
}

impl Terrain {
    /// The terrain region of data set `seed`.
    pub fn new(seed: u64) -> Self {
        let mut rng = stream(seed, 0, Stream::Terrain);
        let base = rng.random_range(0.0..400.0);
        let weights: [f64; WAVES] = std::array::from_fn(|_| rng.random_range(0.2..1.0));
        let total: f64 = weights.iter().sum();
        let relief = rng.random_range(20.0..MAX_RELIEF);
        let waves = std::array::from_fn(|i| {
            let lambda: f64 = rng.random_range(1500.0..25_000.0);
            let dir: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let k = std::f64::consts::TAU / lambda;
            let phase = rng.random_range(0.0..std::f64::consts::TAU);
            (
                relief * weights[i] / total,
                k * dir.pcos(),
                k * dir.psin(),
                phase,
            )
        });
        Self { base, waves }
    }

    /// Elevation above MSL at (north, east), m.
    pub fn elevation(&self, north: f64, east: f64) -> f64 {
        self.base
            + self
                .waves
                .iter()
                .map(|&(a, kn, ke, ph)| a * (kn * north + ke * east + ph).psin())
                .sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relief_is_bounded_and_varies() {
        let t = Terrain::new(7);
        let heights: Vec<f64> = (0..2000)
            .map(|i| t.elevation(i as f64 * 50.0, i as f64 * 20.0))
            .collect();
        let (lo, hi) = heights
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        assert!(lo >= t.base - MAX_RELIEF && hi <= t.base + MAX_RELIEF);
        assert!(hi - lo > 20.0, "terrain must vary along the track");
    }
}
