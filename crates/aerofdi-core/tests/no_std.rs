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

#[test]
fn dependency_graph_is_only_libm() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let out = Command::new(cargo)
        .args([
            "tree",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .arg("--manifest-path")
        .arg(&manifest)
        .args(["-p", "aerofdi-core"])
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names, ["aerofdi-core", "libm"], "{text}");
}
