//! The crate is `no_std` and allocation-free: `#![no_std]` at its root, no `std`/`alloc`
//! anywhere in its source, and nothing but `libm` in its normal dependency graph.
//!
//! Only the host target is installed where this is developed, so the crate is not built for an
//! embedded target here; `#![no_std]` plus these checks are what rule `std` and `alloc` out.

use std::path::Path;
use std::process::Command;

fn sources(dir: &Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            out.push((path.display().to_string(), text));
        }
    }
}

#[test]
fn source_is_no_std_without_alloc() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    assert!(
        lib.lines().any(|l| l.trim() == "#![no_std]"),
        "lib.rs must be #![no_std]"
    );
    assert!(!lib.contains("cfg_attr(not(test), no_std)"));
    let mut files = Vec::new();
    sources(&src, &mut files);
    assert!(files.len() >= 8);
    for (path, text) in files {
        for needle in [
            "extern crate",
            "std::",
            "alloc::",
            "Vec<",
            "Box<",
            "vec!",
            "String",
        ] {
            // `core::error::Error` and docs mentioning `std` are fine; code paths are not.
            let code: String = text
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n");
            assert!(!code.contains(needle), "{path} contains `{needle}`");
        }
    }
}

/// The core's normal dependencies with `features`, as (name, enabled features) pairs.
fn dependency_graph(features: &[&str]) -> Vec<(String, String)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let mut command = Command::new(cargo);
    command
        .args([
            "tree",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--format",
            "{p} [{f}]",
        ])
        .arg("--manifest-path")
        .arg(&manifest)
        .args(["-p", "aerofdi-core"]);
    if !features.is_empty() {
        command.args(["--features", &features.join(",")]);
    }
    let out = command.output().expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut packages: Vec<(String, String)> = text
        .lines()
        .filter_map(|l| {
            let name = l.split_whitespace().next()?;
            let features = l.rsplit_once('[')?.1.trim_end_matches(']');
            Some((name.to_string(), features.to_string()))
        })
        .collect();
    packages.sort_unstable();
    packages.dedup();
    packages
}

#[test]
fn dependency_graph_is_only_libm() {
    let names: Vec<String> = dependency_graph(&[]).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["aerofdi-core", "libm"]);
}

#[test]
fn the_serde_feature_adds_serde_without_std() {
    let packages = dependency_graph(&["serde"]);
    let names: Vec<&str> = packages.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["aerofdi-core", "libm", "serde", "serde_core"]);
    for (name, features) in &packages {
        assert!(
            !features.split(',').any(|f| f == "std"),
            "{name} is built with `std`: {features}"
        );
    }
}
