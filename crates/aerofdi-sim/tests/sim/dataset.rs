//! Writing the data set: file names, roles, the configuration, and byte-identical
//! output for the same seed.

use aerofdi_sim::{COLUMNS, DatasetOptions, Role, write_dataset};
use std::path::PathBuf;

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aerofdi-sim-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read(path: &std::path::Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn same_seed_writes_identical_bytes_and_the_expected_files() {
    // 2 % of the paper's length: flights of 30–40 s keep the test quick.
    let opts = DatasetOptions {
        duration_scale: 0.02,
        ..Default::default()
    };
    let (a, b, c) = (temp_dir("a"), temp_dir("b"), temp_dir("c"));
    let sa = write_dataset(&a, &opts).expect("dataset a");
    let sb = write_dataset(&b, &opts).expect("dataset b");
    let sc = write_dataset(&c, &DatasetOptions { seed: 2, ..opts }).expect("dataset c");

    let names: Vec<String> = sa
        .files
        .iter()
        .map(|f| {
            f.path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let expected: Vec<String> = (1..=5)
        .map(|i| format!("train_{i:02}.csv"))
        .chain((1..=4).map(|i| format!("validate_{i:02}.csv")))
        .collect();
    assert_eq!(names, expected);
    assert_eq!(sa.config, a.join("p92.toml"));
    assert!((sa.total_duration_s(Role::Train) - 0.02 * 8400.0).abs() < 1e-6);
    assert!((sa.total_duration_s(Role::Validate) - 0.02 * 7500.0).abs() < 1e-6);

    let mut any_different = false;
    for ((fa, fb), fc) in sa.files.iter().zip(&sb.files).zip(&sc.files) {
        let bytes = read(&fa.path);
        assert_eq!(
            bytes,
            read(&fb.path),
            "{} differs between runs",
            fa.path.display()
        );
        any_different |= bytes != read(&fc.path);
        let text = String::from_utf8(bytes).expect("utf-8");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(COLUMNS.join(",").as_str()));
        assert_eq!(lines.count(), fa.samples);
        assert_eq!(fa.samples as f64 / 10.0, fa.duration_s);
    }
    assert!(any_different, "a different seed must give different data");
    assert_eq!(read(&sa.config), read(&sb.config));
    let config = String::from_utf8(read(&sa.config)).expect("utf-8");
    assert!(config.starts_with(
        "# aerofdi configuration: simulated Tecnam P92-class aircraft (aerofdi-sim, seed 1)\n"
    ));
    for dir in [a, b, c] {
        let _ = std::fs::remove_dir_all(dir);
    }
}
