//! The integration tests of `aerofdi`, one module per file, in one test binary: each
//! integration-test binary links the whole crate and its dependencies, so one binary
//! links once instead of once per file (issue O).

mod common;

mod bad_input;
mod evaluate_campaign;
mod fit_citation;
mod fit_synthetic;
mod floors;
mod log_source;
mod logs_dataflash;
mod logs_tables;
mod logs_ulog;
mod monitor_citation;
mod online_monitor;
mod report_findings;
