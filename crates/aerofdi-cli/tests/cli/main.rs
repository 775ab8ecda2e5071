//! The integration tests of `aerofdi-cli`, one module per file, in one test binary: each
//! integration-test binary links the whole crate and its dependencies, so one binary
//! links once instead of once per file (issue O).

mod c_example;
mod cli;
mod docs;
mod python;
mod report_browser;
