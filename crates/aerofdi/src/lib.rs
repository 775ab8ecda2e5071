//! aerofdi: data-driven sensor fault isolation and estimation for aircraft, after Cartocci et al.,
//! "A Comprehensive Case Study of Data-Driven Methods for Robust Aircraft Sensor Fault Isolation",
//! Sensors 21 (2021) 1645.
//!
//! The modules follow the method: [`config`] and [`data`] (flight logs in) → [`identify`] (linear
//! sensor models, residual covariance and transformation, §7 and §4) → [`model`] (the model file)
//! → [`evaluate`] (fault-injection campaigns, §8–9) → [`report`] (tables, figures, the HTML
//! report). Per-sample residuals, isolation and belief live in the
//! `no_std` crate `aerofdi-core`.

pub mod bridge;
pub mod config;
pub mod crossval;
pub mod data;
pub mod error;
pub mod evaluate;
pub mod export;
pub mod fleet;
pub mod identify;
pub mod model;
pub mod output;
pub mod owned_monitor;
mod place;
pub mod report;
pub mod stream;

/// The isolation methods, as the `no_std` core names them.
pub use aerofdi_core::Method;
pub use config::Config;
pub use data::{Flight, inject};
pub use error::{Error, Result};
pub use identify::{FitParams, fit};
pub use model::ModelFile;
