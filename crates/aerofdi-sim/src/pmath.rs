//! Portable elementary functions. The platform's C maths library may round
//! transcendental functions differently; `libm` (a pure-Rust port of musl's libm)
//! gives the same bits everywhere, so a seed gives byte-identical files on every
//! platform, not only on one machine.

/// `f64` methods backed by `libm`, named after their `std` counterparts with a `p`.
pub(crate) trait Portable {
    fn psin(self) -> f64;
    fn pcos(self) -> f64;
    fn psin_cos(self) -> (f64, f64);
    fn ptan(self) -> f64;
    fn pasin(self) -> f64;
    fn patan2(self, x: f64) -> f64;
    fn pexp(self) -> f64;
    fn ppowf(self, y: f64) -> f64;
}

impl Portable for f64 {
    fn psin(self) -> f64 {
        libm::sin(self)
    }
    fn pcos(self) -> f64 {
        libm::cos(self)
    }
    fn psin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    fn ptan(self) -> f64 {
        libm::tan(self)
    }
    fn pasin(self) -> f64 {
        libm::asin(self)
    }
    fn patan2(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
    fn pexp(self) -> f64 {
        libm::exp(self)
    }
    fn ppowf(self, y: f64) -> f64 {
        libm::pow(self, y)
    }
}

#[cfg(test)]
mod tests {
    use super::Portable;

    #[test]
    fn agrees_with_std_to_rounding() {
        for i in -50..50 {
            let x = i as f64 * 0.137;
            assert!((x.psin() - x.sin()).abs() < 1e-15);
            assert!((x.pcos() - x.cos()).abs() < 1e-15);
            assert_eq!(x.psin_cos(), (x.psin(), x.pcos()));
            assert!((x.pexp() - x.exp()).abs() <= 1e-15 * x.exp());
            assert!((x.patan2(0.7) - x.atan2(0.7)).abs() < 1e-15);
        }
        assert!((0.3f64.ptan() - 0.3f64.tan()).abs() < 1e-15);
        assert!((0.3f64.pasin() - 0.3f64.asin()).abs() < 1e-15);
        assert!((0.8f64.ppowf(5.2559) - 0.8f64.powf(5.2559)).abs() < 1e-15);
    }
}
