//! `no_std`, allocation-free core of aerofdi: data-driven sensor fault detection, isolation and
//! amplitude estimation after Cartocci et al., *Sensors* 21 (2021) 1645, §3–5.
//!
//! The steps of the method, one module each:
//!
//! 1. [`ModelView`] → [`PreparedModel`]: validate the identified model and precompute, into
//!    caller-owned storage, everything the per-sample steps need (O(n³), once).
//! 2. [`PreparedModel::load`] → [`Frame`]: z-scoring (eq 44), primary residual `r = W x − W_u u`
//!    (eq 6), transformed residual `ρ = W_t r` (eq 25).
//! 3. [`PreparedModel::isolate`]: Maha-Pr, Maha-Tr, RBE-Pr, RBE-Tr ([`Method`]), each O(n²) per sample,
//!    giving per-sensor errors, `i_F` and `Â` ([`Isolation`], de-normalised by eq 45);
//!    [`PreparedModel::isolation`] without the errors, [`PreparedModel::isolate_all`] all four at once.
//!    The isolators read the fault directions through a [`Directions`] view: the model's constant
//!    ones ([`PreparedModel::directions`]) or per-sample ones ([`PreparedModel::derive_directions`],
//!    [`PreparedModel::isolate_with`]).
//! 4. [`BeliefBank`]: the Bayesian filters of §5 (eq 40–43) in log-odds.
//! 5. [`Detector`]: M-of-N persistence of a statistic over a threshold.
//! 6. [`Monitor`]: all of the above per raw sample, with bias tracking, sequential directional
//!    detection, reconstruction of declared sensors and clearing, giving a [`Diagnosis`].
//! 7. [`Session`]: the monitor fed timed rows, with the per-row rules (time order, used rows,
//!    segments at gaps, the trigger, the detection time), giving a [`Step`].
//!
//! Storage is always the caller's: `storage_len(n, m)` functions give the sizes (they are
//! `const fn`, and [`Storage`] wraps a fixed array for a `static`). No call allocates and no call
//! panics, whatever the sizes and values it is given: wrong sizes and invalid models are
//! [`Error`]s, non-finite samples are skipped and reported.
//!
//! ```
//! use aerofdi_core::{Calibration, DetectorConfig, Method, Monitor, MonitorConfig, ModelView, Storage};
//!
//! // Two sensors, no inputs: W = I − W_x, S_r = I, so W_t = I whitens it.
//! let (w, eye) = ([1.0, 0.3, 0.3, 1.0], [1.0, 0.0, 0.0, 1.0]);
//! let view = ModelView {
//!     n: 2, m: 0,
//!     mean_x: &[0.0, 0.0], std_x: &[1.0, 2.0], mean_u: &[], std_u: &[],
//!     w: &w, wu: &[], s_r: &eye, w_t: &eye,
//! };
//! let calibration = Calibration {
//!     mean_distance_maha_pr: &[0.5, 0.5],
//!     mean_distance_maha_tr: &[0.5, 0.5],
//!     direction_thresholds: &[1.0, 1.0],
//!     slow_direction_thresholds: &[1.0, 1.0],
//! };
//! let detector = DetectorConfig { threshold: 1.0, persistence: 1, window: 1 };
//! let config = MonitorConfig::new(Method::RbePr, detector);
//! let mut storage = Storage::<{ Monitor::storage_len(2, 0) }>::new();
//! let mut monitor = Monitor::new(&view, &calibration, config, storage.as_mut_slice())?;
//!
//! // Sensor 0 reads 3 units too high: r = 3·w_0.
//! let d = monitor.step(&[3.0, 0.0], &[])?;
//! assert!(d.detected && d.events.detected);
//! let declared = d.declared.unwrap();
//! assert_eq!(declared.sensor, 0);
//! assert!((declared.amplitude.unwrap() - 3.0).abs() < 1e-12);
//! assert_eq!(d.isolation(Method::MahaTr).map(|i| i.sensor), Some(0));
//! # Ok::<(), aerofdi_core::Error>(())
//! ```
//!
//! The crate is `#![no_std]` with `libm` as its only dependency; a test checks this with
//! `cargo tree`. Only the host target is installed where it is developed, so it has not been
//! built for an embedded target (e.g. `thumbv7em-none-eabihf`).
#![no_std]
#![forbid(unsafe_code)]

mod belief;
mod detect;
mod directions;
mod error;
mod isolate;
mod linalg;
mod method;
mod model;
mod monitor;
mod residual;
mod session;

pub use belief::{BELIEF_FLOOR, BeliefBank, DEFAULT_ALPHA, DEFAULT_BELIEF_THRESHOLD, Scaling};
pub use detect::{Detector, DetectorConfig, MAX_WINDOW};
pub use directions::Directions;
pub use error::Error;
pub use isolate::Isolation;
pub use method::Method;
pub use model::{
    ModelView, PreparedModel, SYMMETRY_TOLERANCE, Storage, UNIT_DIAGONAL_TOLERANCE,
    WHITENING_TOLERANCE,
};
pub use monitor::{
    Activation, Calibration, Declarations, Declared, Diagnosis, Events, MAX_DECLARED, Monitor,
    MonitorConfig, Statistic,
};
pub use residual::{Frame, MAX_STANDARD_SCORE, Validity};
pub use session::{Segments, Session, SessionConfig, Step};
