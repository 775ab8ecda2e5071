//! `no_std`, allocation-free core of aerofdi: data-driven sensor fault detection, isolation and
//! amplitude estimation after Cartocci et al., *Sensors* 21 (2021) 1645, §3–5.
//!
//! The steps of the method, one module each:
//!
//! 1. [`ModelView`] → [`Model`]: validate the identified model and precompute, into
//!    caller-owned storage, everything the per-sample steps need (O(n³), once).
//! 2. [`Model::load`] → [`Frame`]: z-scoring (eq 44), primary residual `r = W x − W_u u`
//!    (eq 6), transformed residual `ρ = W_t r` (eq 25).
//! 3. [`Model::isolate`]: Maha-Pr, Maha-Tr, RBE-Pr, RBE-Tr ([`Method`]), each O(n²) per sample,
//!    giving per-sensor errors, `i_F` and `Â` ([`Isolation`], de-normalised by eq 45);
//!    [`Model::isolation`] without the errors, [`Model::isolate_all`] all four at once.
//! 4. [`BeliefBank`]: the Bayesian filters of §5 (eq 40–43) in log-odds.
//! 5. [`Detector`]: `‖ρ‖²` against a threshold with M-of-N persistence.
//! 6. [`Monitor`]: all of the above per raw sample, giving a [`Diagnosis`].
//!
//! Storage is always the caller's: `storage_len(n, m)` functions give the sizes (they are
//! `const fn`, and [`Storage`] wraps a fixed array for a `static`). No call allocates and no call
//! panics, whatever the sizes and values it is given: wrong sizes and invalid models are
//! [`Error`]s, non-finite samples are skipped and reported.
//!
//! The crate is `#![no_std]` with `libm` as its only dependency; a test checks this with
//! `cargo tree`. Only the host target is installed where it is developed, so it has not been
//! built for an embedded target (e.g. `thumbv7em-none-eabihf`).
#![no_std]

mod belief;
mod detect;
mod error;
mod isolate;
mod linalg;
mod method;
mod model;
mod monitor;
mod residual;

pub use belief::{BELIEF_FLOOR, BeliefBank, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD, Scaling};
pub use detect::{Detector, DetectorConfig, MAX_WINDOW};
pub use error::Error;
pub use isolate::Isolation;
pub use method::Method;
pub use model::{
    Model, ModelView, SYMMETRY_TOLERANCE, Storage, UNIT_DIAGONAL_TOLERANCE, WHITENING_TOLERANCE,
};
pub use monitor::{Activation, Calibration, Declared, Diagnosis, Monitor, MonitorConfig};
pub use residual::{Frame, Validity};
