//! The integration tests of `aerofdi-core`, one module per file, in one test binary: each
//! integration-test binary links the whole crate and its dependencies, so one binary
//! links once instead of once per file (issue O).

mod common;

mod belief;
mod detect;
mod isolation;
mod model;
mod monitor;
mod no_std;
mod online;
mod robustness;
