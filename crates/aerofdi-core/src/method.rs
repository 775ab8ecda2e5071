//! The four isolation methods, by name.

use core::fmt;
use core::str::FromStr;

use crate::Error;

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
    /// All four, in the order of [`Method::index`].
    pub const ALL: [Method; 4] = [Method::MahaPr, Method::MahaTr, Method::RbePr, Method::RbeTr];

    /// The method's name: `maha-pr`, `maha-tr`, `rbe-pr` or `rbe-tr`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Method::MahaPr => "maha-pr",
            Method::MahaTr => "maha-tr",
            Method::RbePr => "rbe-pr",
            Method::RbeTr => "rbe-tr",
        }
    }

    /// Position in [`Method::ALL`] (0..4).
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
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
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
