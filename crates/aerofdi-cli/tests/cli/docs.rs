//! The README and the guides in `docs/` against the program they describe: every `aerofdi`
//! command line in their code samples names a real subcommand and real flags, every `cargo`
//! sample a real package, bench or test, and every repository path they mention exists. The
//! samples that take minutes (the release demo, benchmarks, `pip install`) are checked this way
//! rather than run.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// README.md and docs/*.md, with their paths relative to the repository.
fn documents() -> Vec<(String, String)> {
    let root = root();
    let mut docs = vec![("README.md".to_string(), read(&root.join("README.md")))];
    let mut guides: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    guides.sort();
    for p in guides {
        let name = format!(
            "docs/{}",
            p.file_name().unwrap_or_default().to_string_lossy()
        );
        docs.push((name, read(&p)));
    }
    docs
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The command lines of a document's code samples (indented blocks and ``` fences), with
/// continuation lines joined and comments removed.
fn samples(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    let mut pending = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        let code = if fenced {
            line
        } else if let Some(code) = line.strip_prefix("    ") {
            code
        } else {
            continue;
        };
        let code = code.split(" # ").next().unwrap_or("").trim_end();
        if let Some(head) = code.strip_suffix('\\') {
            pending.push_str(head.trim());
            pending.push(' ');
            continue;
        }
        pending.push_str(code.trim());
        out.push(std::mem::take(&mut pending).trim().to_string());
    }
    out
}

/// `aerofdi SUB --help` (or `aerofdi --help` for `None`), cached.
fn help(cache: &mut HashMap<Option<String>, String>, sub: Option<&str>) -> String {
    cache
        .entry(sub.map(str::to_string))
        .or_insert_with(|| {
            let out = Command::new(env!("CARGO_BIN_EXE_aerofdi"))
                .args(sub.into_iter().chain(["--help"]))
                .output()
                .expect("the binary runs");
            String::from_utf8_lossy(&out.stdout).into_owned()
        })
        .clone()
}

fn flags(words: &[&str]) -> Vec<String> {
    words
        .iter()
        .filter_map(|w| w.trim_matches(|c| "[]()`,;".contains(c)).strip_prefix("--"))
        .filter(|f| !f.is_empty())
        .map(|f| format!("--{}", f.split('=').next().unwrap_or(f)))
        .collect()
}

#[test]
fn every_aerofdi_and_cargo_sample_names_what_exists() {
    let mut cache = HashMap::new();
    let commands = help(&mut cache, None);
    let root = root();
    let mut checked = 0;
    let mut problems = Vec::new();
    for (doc, text) in documents() {
        for sample in samples(&text) {
            let words: Vec<&str> = sample.split_whitespace().collect();
            match words.first().copied() {
                Some("aerofdi") => {
                    let Some(sub) = words.get(1).copied() else {
                        continue;
                    };
                    checked += 1;
                    if !commands
                        .lines()
                        .any(|l| l.trim_start().starts_with(&format!("{sub} ")))
                    {
                        problems.push(format!("{doc}: `{sample}`: no subcommand `{sub}`"));
                        continue;
                    }
                    let usage = help(&mut cache, Some(sub));
                    for flag in flags(&words[2..]) {
                        if !usage.contains(&format!("{flag} "))
                            && !usage.contains(&format!("{flag}\n"))
                        {
                            problems
                                .push(format!("{doc}: `{sample}`: `aerofdi {sub}` has no {flag}"));
                        }
                    }
                }
                Some("cargo") => {
                    checked += 1;
                    for pair in words.windows(2) {
                        let (key, value) = (pair[0], pair[1].trim_matches('"'));
                        let exists = match key {
                            "-p" => root.join("crates").join(value).join("Cargo.toml").is_file(),
                            "--bench" => glob_exists(&root, "benches", value),
                            "--test" => glob_exists(&root, "tests", value),
                            _ => true,
                        };
                        if !exists {
                            problems.push(format!("{doc}: `{sample}`: no {key} {value}"));
                        }
                    }
                }
                _ => {}
            }
        }
    }
    assert!(
        checked >= 20,
        "only {checked} samples found: is the parser right?"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Whether some crate has `dir/NAME.rs` or `dir/NAME/main.rs`.
fn glob_exists(root: &Path, dir: &str, name: &str) -> bool {
    std::fs::read_dir(root.join("crates"))
        .into_iter()
        .flatten()
        .flatten()
        .any(|c| {
            let d = c.path().join(dir);
            d.join(format!("{name}.rs")).is_file() || d.join(name).join("main.rs").is_file()
        })
}

#[test]
fn every_repository_path_in_the_docs_exists() {
    let root = root();
    let mut missing = BTreeSet::new();
    let mut checked = 0;
    for (doc, text) in documents() {
        for word in text.split(|c: char| c.is_whitespace() || "`()[]<>'\"|,;".contains(c)) {
            let word = word.trim_end_matches(['.', ':']);
            let top = word.split('/').next().unwrap_or("");
            let is_path = [
                "crates", "docs", "examples", "scripts", "bench", "fuzz", ".ci",
            ]
            .contains(&top)
                && word.contains('/');
            // Placeholders and patterns (`crates/*/tests`, `docs/NAME.md`) are not paths.
            if !is_path
                || word.contains(['*', '{', '$', '…'])
                || word.split('/').any(|part| {
                    !part.is_empty()
                        && part == part.to_uppercase()
                        && part.chars().any(char::is_alphabetic)
                        && !part.contains('.')
                })
            {
                continue;
            }
            checked += 1;
            // A path in a guide under docs/ may be relative to docs/ (a link) or to the root.
            let base = Path::new(&doc).parent().unwrap_or(Path::new(""));
            if !root.join(word).exists() && !root.join(base).join(word).exists() {
                missing.insert(format!("{doc}: {word}"));
            }
        }
    }
    assert!(
        checked >= 20,
        "only {checked} paths found: is the scan right?"
    );
    assert!(
        missing.is_empty(),
        "{}",
        missing.into_iter().collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn the_sample_parser_joins_continuations_and_drops_comments() {
    let text = "text\n\n    aerofdi fit --config c.toml \\\n        --out m.json   # a comment\n```\naerofdi demo\n```\n";
    assert_eq!(
        samples(text),
        ["aerofdi fit --config c.toml --out m.json", "aerofdi demo"]
    );
    assert_eq!(
        flags(&["[--seed", "1]", "--out=x", "-p"]),
        ["--seed", "--out"]
    );
}
