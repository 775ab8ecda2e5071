//! The four isolation methods, by name.

use core::fmt;
use core::str::FromStr;

use crate::{DEFAULT_ALPHA, Error, Scaling};

/// An isolation method of the paper (§3.1, §3.2, §4.1, §4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Mahalanobis distance on primary residuals (eq 13–19).
    MahaPr,
    /// Euclidean distance on transformed residuals (eq 32–35).
    MahaTr,
    /// Reconstruction-based errors on primary residuals (eq 20–23).
    RbePr,
    /// Reconstruction-based errors on transformed residuals (eq 36–39).
    RbeTr,
}

impl Method {
    /// How many methods there are: the length of every per-method array.
    pub const COUNT: usize = 4;

    /// All of them, in the order of [`Method::index`].
    pub const ALL: [Method; Method::COUNT] =
        [Method::MahaPr, Method::MahaTr, Method::RbePr, Method::RbeTr];

    /// The method's name: `maha-pr`, `maha-tr`, `rbe-pr` or `rbe-tr`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Method::MahaPr => "maha-pr",
            Method::MahaTr => "maha-tr",
            Method::RbePr => "rbe-pr",
            Method::RbeTr => "rbe-tr",
        }
    }

    /// Position in [`Method::ALL`] (`0..Method::COUNT`).
    pub const fn index(self) -> usize {
        match self {
            Method::MahaPr => 0,
            Method::MahaTr => 1,
            Method::RbePr => 2,
            Method::RbeTr => 3,
        }
    }

    /// Distance-based (Maha-Pr, Maha-Tr) rather than reconstruction-based (RBE-Pr, RBE-Tr).
    pub const fn is_distance(self) -> bool {
        matches!(self, Method::MahaPr | Method::MahaTr)
    }

    /// The α of this method's Bayesian bank (eq 42): `distance_alpha` (the model's
    /// `bayes.alpha_distance`) for the distance methods, [`DEFAULT_ALPHA`] for the
    /// reconstruction-based ones, whose scaled errors are used as the paper's §5 gives them.
    pub const fn bank_alpha(self, distance_alpha: f64) -> f64 {
        if self.is_distance() {
            distance_alpha
        } else {
            DEFAULT_ALPHA
        }
    }

    /// How this method's errors are scaled before the bank (eq 41, docs/method.md): the
    /// distances of Maha-Pr and Maha-Tr by their mean fault-free values (`n` each), the
    /// reconstruction errors by the sample's second-smallest error.
    pub const fn scaling<'a>(
        self,
        mean_distance_maha_pr: &'a [f64],
        mean_distance_maha_tr: &'a [f64],
    ) -> Scaling<'a> {
        match self {
            Method::MahaPr => Scaling::ByMean(mean_distance_maha_pr),
            Method::MahaTr => Scaling::ByMean(mean_distance_maha_tr),
            Method::RbePr | Method::RbeTr => Scaling::BySecondSmallest,
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A method is written as its name ([`Method::as_str`]) and read back by it.
#[cfg(feature = "serde")]
impl serde::Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Method, D::Error> {
        struct Name;
        impl serde::de::Visitor<'_> for Name {
            type Value = Method;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a method: maha-pr, maha-tr, rbe-pr or rbe-tr")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Method, E> {
                v.parse()
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Str(v), &self))
            }
        }
        d.deserialize_str(Name)
    }
}

impl FromStr for Method {
    type Err = Error;

    /// Parses the names given by [`Method::as_str`] (exactly, lower case).
    fn from_str(s: &str) -> Result<Self, Error> {
        Method::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or(Error::UnknownMethod)
    }
}
