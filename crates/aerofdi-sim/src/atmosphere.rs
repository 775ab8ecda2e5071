//! International Standard Atmosphere, troposphere (ICAO Doc 7488/3, ISO 2533:1975),
//! with an optional uniform temperature offset (ISA + ΔT), as used for hot/cold days.

use crate::pmath::Portable;

/// Sea-level standard temperature, K.
const T0: f64 = 288.15;
/// Sea-level standard pressure, Pa.
const P0: f64 = 101_325.0;
/// Tropospheric temperature lapse rate, K/m.
const LAPSE: f64 = 0.0065;
/// Specific gas constant of dry air, J/(kg K).
const R_AIR: f64 = 287.052_87;
/// Standard gravity, m/s².
pub const G0: f64 = 9.806_65;
/// Sea-level standard density, kg/m³.
pub const RHO0: f64 = 1.225;

/// An ISA atmosphere shifted by a constant temperature deviation.
#[derive(Clone, Copy, Debug)]
pub struct Atmosphere {
    /// Temperature deviation from ISA, K.
    pub isa_deviation_k: f64,
}

impl Atmosphere {
    /// Air density (kg/m³) at geopotential altitude `h` (m above MSL, clamped to the
    /// troposphere 0–11 km). Pressure follows the standard lapse-rate law; the density
    /// uses the actual (offset) temperature, so a hot day gives thinner air.
    pub fn density(&self, h: f64) -> f64 {
        let h = h.clamp(0.0, 11_000.0);
        let t_std = T0 - LAPSE * h;
        let p = P0 * (t_std / T0).ppowf(G0 / (LAPSE * R_AIR));
        p / (R_AIR * (t_std + self.isa_deviation_k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sea_level_and_tropopause_match_the_standard() {
        let isa = Atmosphere {
            isa_deviation_k: 0.0,
        };
        assert!((isa.density(0.0) - RHO0).abs() < 1e-3);
        // ISA table: 0.36392 kg/m³ at 11 km, 0.90925 kg/m³ at 3 km.
        assert!((isa.density(11_000.0) - 0.36392).abs() < 1e-3);
        assert!((isa.density(3_000.0) - 0.90925).abs() < 1e-3);
        let hot = Atmosphere {
            isa_deviation_k: 15.0,
        };
        assert!(hot.density(1000.0) < isa.density(1000.0));
    }
}
