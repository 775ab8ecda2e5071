//! The Python package's tests (`crates/aerofdi-py/run-tests.sh`: a fresh venv, `pip install
//! ./crates/aerofdi-py`, pytest against this binary), so that `cargo test --workspace` runs them.
//! Without a Python 3 that has `venv` they are skipped with the reason printed, except under
//! `CI=true`, where that fails.

use std::path::Path;
use std::process::Command;

#[test]
fn the_python_package_passes_its_tests() {
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let venv = Command::new(&python)
        .args([
            "-c",
            "import sys, venv, ensurepip; assert sys.version_info >= (3, 9)",
        ])
        .output();
    if !venv.as_ref().is_ok_and(|o| o.status.success()) {
        let why = match &venv {
            Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
            Err(e) => e.to_string(),
        };
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but `{python}` with venv (Python ≥ 3.9) is not available: {why}"
        );
        eprintln!("skipped: the Python tests need `{python}` (≥ 3.9) with venv: {why}");
        return;
    }
    let cli = Path::new(env!("CARGO_BIN_EXE_aerofdi"));
    // target/<profile>/aerofdi: the extension is built in the same target folder.
    let target = cli
        .parent()
        .and_then(Path::parent)
        .expect("the binary is in target/<profile>/");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../aerofdi-py/run-tests.sh");
    let status = Command::new("bash")
        .arg(&script)
        .arg("-q")
        .env("AEROFDI_CLI", cli)
        .env("PYTHON", &python)
        .env("CARGO_TARGET_DIR", target)
        .status()
        .expect("bash runs");
    assert!(status.success(), "{} failed: {status}", script.display());
}
