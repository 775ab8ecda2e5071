//! The integration tests of `aerofdi-ffi`, one module per file, in one test binary: each
//! integration-test binary links the whole crate and its dependencies, so one binary
//! links once instead of once per file (issue O).

mod common;

mod abi;
mod header;
mod no_alloc;
