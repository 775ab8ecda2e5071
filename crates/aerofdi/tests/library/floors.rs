//! The import rules of docs/architecture.md ("Floors"), checked on the source: every module of
//! `crates/aerofdi/src` is on a floor, and a module imports only modules of lower floors (or
//! itself), so that no import runs up a floor and no circle can form. The crates of the
//! workspace obey the same rule with their dependencies.
//!
//! An import is any `crate::`, `super::` or `self::` path in the code (doc comments, comments
//! and the `#[cfg(test)]` modules excepted: tests may import what they check). A path is
//! followed through the re-exports (`pub use`) to the file that defines the item, so that
//! `crate::error::Row` is an import of `place`, where `Row` lives, not of the error union.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MANIFEST: &str = env!("CARGO_MANIFEST_DIR");

/// A module path from the crate root: `["data", "csv"]`.
type ModPath = Vec<String>;

/// The floors table of docs/architecture.md: floor number, then its modules (or crates).
fn floors_table(heading: &str) -> Vec<(u32, Vec<String>)> {
    let doc = Path::new(MANIFEST).join("../../docs/architecture.md");
    let text = std::fs::read_to_string(&doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
    let start = text
        .find(heading)
        .unwrap_or_else(|| panic!("docs/architecture.md has no `{heading}` section"));
    let mut rows = Vec::new();
    for line in text[start..].lines().skip(1) {
        if line.starts_with('#') {
            break;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 {
            continue;
        }
        let Ok(floor) = cells[1].parse::<u32>() else {
            continue;
        };
        let names: Vec<String> = cells[2]
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        assert!(
            !names.is_empty(),
            "floor {floor} of `{heading}` lists nothing"
        );
        rows.push((floor, names));
    }
    assert!(!rows.is_empty(), "`{heading}` has no floors table");
    rows
}

/// Every `.rs` file under `dir`, with its module path.
fn modules(dir: &Path, prefix: &ModPath, out: &mut BTreeMap<ModPath, PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("")
            .to_string();
        if path.is_dir() {
            let mut p = prefix.clone();
            p.push(name);
            modules(&path, &p, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let mut p = prefix.clone();
            if name != "mod" && name != "lib" {
                p.push(name);
            }
            out.insert(p, path);
        }
    }
}

/// The code of a file without comments and without its `#[cfg(test)]` modules.
fn code_of(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim_start();
        if t.starts_with("//") {
            continue;
        }
        if t.starts_with("#[cfg(test)]")
            && lines
                .peek()
                .is_some_and(|l| l.trim_start().starts_with("mod "))
        {
            // Skip the module: up to its closing brace.
            let mut depth = 0i32;
            let mut opened = false;
            for l in lines.by_ref() {
                depth += l.matches('{').count() as i32 - l.matches('}').count() as i32;
                opened |= l.contains('{');
                if opened && depth <= 0 {
                    break;
                }
            }
            continue;
        }
        let code = match line.find("//") {
            Some(k) if !line[..k].contains('"') => &line[..k],
            _ => line,
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// The paths a use tree starting at `s` names (after `crate::`, `super::` or `self::`), each as
/// its segments; `s` is advanced past the tree.
fn use_tree(s: &str) -> (Vec<Vec<String>>, usize) {
    let bytes = s.as_bytes();
    let mut i = 0;
    let mut prefix: Vec<String> = Vec::new();
    loop {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == b'{' {
            // A group: split at depth-1 commas.
            let mut paths = Vec::new();
            i += 1;
            loop {
                let (sub, used) = use_tree(&s[i..]);
                i += used;
                for p in sub {
                    let mut full = prefix.clone();
                    full.extend(p);
                    paths.push(full);
                }
                while i < bytes.len() && bytes[i].is_ascii_whitespace() {
                    i += 1;
                }
                if i < bytes.len() && bytes[i] == b',' {
                    i += 1;
                    continue;
                }
                if i < bytes.len() && bytes[i] == b'}' {
                    i += 1;
                }
                return (paths, i);
            }
        }
        let start = i;
        while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
            i += 1;
        }
        if start == i {
            // `*`, a `}` of an empty group, or the end.
            if i < bytes.len() && bytes[i] == b'*' {
                i += 1;
            }
            return (vec![prefix], i);
        }
        prefix.push(s[start..i].to_string());
        if s[i..].starts_with("::") {
            i += 2;
        } else {
            // `as name`, `;`, `,`, `}`, `(`, …: the path ends here.
            let rest = s[i..].trim_start();
            if let Some(r) = rest.strip_prefix("as ") {
                let skip = s.len() - rest.len() + 3 - i;
                let ident = r.trim_start();
                let n = ident
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(ident.len());
                i += skip + (r.len() - ident.len()) + n;
            }
            return (vec![prefix], i);
        }
    }
}

/// The absolute paths of a file's code, with whether each comes from a re-export (`pub use`).
fn paths_of(
    code: &str,
    module: &ModPath,
    is_module: impl Fn(&ModPath) -> bool,
) -> Vec<(ModPath, bool)> {
    let mut out = Vec::new();
    for (k, _) in code.match_indices("::") {
        let before = &code[..k];
        let word_start = before
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .map_or(0, |p| p + 1);
        let root = &before[word_start..];
        // Only the first segment of a path: the character before it is not `::`.
        if before[..word_start].ends_with("::") {
            continue;
        }
        let base: ModPath = match root {
            "crate" => Vec::new(),
            "super" => {
                // `super` of a `mod.rs`/`x.rs` module is its parent module.
                let mut p = module.clone();
                p.pop();
                p
            }
            "self" => module.clone(),
            // A child module named without `self::` (`pub use csv::Header;`, `grid::Table`).
            child => {
                let mut p = module.clone();
                p.push(child.to_string());
                if child.is_empty() || !is_module(&p) {
                    continue;
                }
                p
            }
        };
        let line_start = before.rfind('\n').map_or(0, |p| p + 1);
        let line = code[line_start..k].trim_start();
        let reexport = line.starts_with("pub use") || line.starts_with("pub(crate) use");
        let (trees, _) = use_tree(&code[k + 2..]);
        for tree in trees {
            let mut p = base.clone();
            // `super::super::x`
            let mut segs = tree.into_iter().peekable();
            while segs.peek().is_some_and(|s| s == "super") {
                segs.next();
                p.pop();
            }
            p.extend(segs.filter(|s| s != "self"));
            out.push((p, reexport));
        }
    }
    out
}

/// How often `word` occurs in `code` as a whole identifier.
fn words(code: &str, word: &str) -> usize {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    code.match_indices(word)
        .filter(|(k, _)| {
            let before = code[..*k].chars().next_back();
            let after = code[k + word.len()..].chars().next();
            !before.is_some_and(ident) && !after.is_some_and(ident)
        })
        .count()
}

#[derive(Clone)]
struct Crate {
    files: BTreeMap<ModPath, PathBuf>,
    /// For each module, the names it re-exports and their absolute paths.
    reexports: BTreeMap<ModPath, BTreeMap<String, ModPath>>,
    /// For each module, its imports (absolute paths, not re-exports).
    imports: BTreeMap<ModPath, Vec<ModPath>>,
}

impl Crate {
    fn read() -> Crate {
        let mut files = BTreeMap::new();
        modules(&Path::new(MANIFEST).join("src"), &Vec::new(), &mut files);
        let mut reexports = BTreeMap::new();
        let mut imports = BTreeMap::new();
        for (module, path) in &files {
            let text =
                std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let code = code_of(&text);
            let mut re: BTreeMap<String, ModPath> = BTreeMap::new();
            let mut im = Vec::new();
            for (p, is_re) in paths_of(&code, module, |m| files.contains_key(m)) {
                if is_re {
                    if let Some(last) = p.last() {
                        re.insert(last.clone(), p.clone());
                        // A name the file re-exports and also uses is an import of it.
                        if words(&code, last) > 1 {
                            im.push(p.clone());
                        }
                    }
                } else {
                    im.push(p);
                }
            }
            reexports.insert(module.clone(), re);
            imports.insert(module.clone(), im);
        }
        Crate {
            files,
            reexports,
            imports,
        }
    }

    /// The module (file) that defines the item of the absolute path `p`.
    fn defining_module(&self, p: &ModPath, depth: usize) -> ModPath {
        let mut module: ModPath = Vec::new();
        for (k, seg) in p.iter().enumerate() {
            let mut next = module.clone();
            next.push(seg.clone());
            if self.files.contains_key(&next) {
                module = next;
                continue;
            }
            // Not a file: an item of `module`, or one it re-exports.
            if depth < 16
                && let Some(target) = self.reexports.get(&module).and_then(|r| r.get(seg))
                && target != p
            {
                let mut full = target.clone();
                full.extend(p[k + 1..].iter().cloned());
                return self.defining_module(&full, depth + 1);
            }
            return module;
        }
        module
    }
}

/// The unit of a module: the longest module of the floors table it is in.
fn unit_of<'a>(module: &ModPath, units: &'a BTreeMap<ModPath, u32>) -> Option<(&'a ModPath, u32)> {
    units
        .iter()
        .filter(|(u, _)| module.starts_with(u))
        .max_by_key(|(u, _)| u.len())
        .map(|(u, f)| (u, *f))
}

fn show(m: &ModPath) -> String {
    if m.is_empty() {
        "crate".to_string()
    } else {
        m.join("::")
    }
}

/// The modules of the floors table of the std crate and their floors.
fn std_units(krate: &Crate) -> BTreeMap<ModPath, u32> {
    let mut units: BTreeMap<ModPath, u32> = BTreeMap::new();
    for (floor, names) in floors_table("## Floors of the std crate") {
        for name in names {
            let m: ModPath = name.split("::").map(str::to_string).collect();
            assert!(
                krate.files.contains_key(&m),
                "docs/architecture.md names `{name}`, which is no module of crates/aerofdi/src"
            );
            assert!(
                units.insert(m, floor).is_none(),
                "`{name}` is on two floors"
            );
        }
    }
    units
}

/// The imports against `units`: up a floor, across one floor, or of a module on no floor.
fn faults(krate: &Crate, units: &BTreeMap<ModPath, u32>) -> BTreeSet<String> {
    let mut faults = BTreeSet::new();
    for (module, imports) in &krate.imports {
        if module.is_empty() {
            // lib.rs: the crate's top, declares the modules and re-exports.
            continue;
        }
        let Some((unit, floor)) = unit_of(module, units) else {
            faults.insert(format!(
                "`{}` is on no floor of docs/architecture.md",
                show(module)
            ));
            continue;
        };
        for p in imports {
            let target = krate.defining_module(p, 0);
            if target.is_empty() {
                faults.insert(format!(
                    "`{}` imports `{}` of the crate root",
                    show(module),
                    show(p)
                ));
                continue;
            }
            let Some((tunit, tfloor)) = unit_of(&target, units) else {
                continue;
            };
            if tunit != unit && tfloor >= floor {
                faults.insert(format!(
                    "`{}` (floor {floor}) imports `{}` of `{}` (floor {tfloor})",
                    show(module),
                    show(p),
                    show(tunit)
                ));
            }
        }
    }
    faults
}

#[test]
fn no_module_imports_one_above_its_floor() {
    let krate = Crate::read();
    let list: Vec<String> = faults(&krate, &std_units(&krate)).into_iter().collect();
    assert!(
        list.is_empty(),
        "imports against the floors:\n{}",
        list.join("\n")
    );
}

/// The check fails when the table is changed against the source: the union moved above the
/// readers, the ground floor above a kind, or a module left out.
#[test]
fn the_check_finds_imports_up_a_floor() {
    let krate = Crate::read();
    let units = std_units(&krate);
    let path = |s: &str| -> ModPath { s.split("::").map(str::to_string).collect() };
    let mut moved = units.clone();
    moved.insert(path("error"), 100);
    let found = faults(&krate, &moved);
    assert!(
        found
            .iter()
            .any(|f| f.starts_with("`data::csv` (floor 6) imports `error::Error`")),
        "{found:?}"
    );
    let mut moved = units.clone();
    moved.insert(path("place"), 1);
    let found = faults(&krate, &moved);
    assert!(
        found
            .iter()
            .any(|f| f.starts_with("`data::error` (floor 1) imports `place::Row`")),
        "{found:?}"
    );
    let mut left_out = units.clone();
    left_out.remove(&path("fleet"));
    assert!(faults(&krate, &left_out).contains("`fleet` is on no floor of docs/architecture.md"));
}

/// A module that defines nothing it is said to re-export would let the check miss imports: the
/// resolver must find every re-exported path's file.
#[test]
fn the_check_resolves_the_crate_s_own_reexports() {
    let krate = Crate::read();
    // `crate::error::Row` is re-exported from the ground floor.
    assert_eq!(
        krate.defining_module(&vec!["error".into(), "Row".into()], 0),
        vec!["place".to_string()]
    );
    // `crate::Error` is the union's.
    assert_eq!(
        krate.defining_module(&vec!["Error".into()], 0),
        vec!["error".to_string()]
    );
    assert_eq!(
        krate.defining_module(&vec!["data".into(), "Header".into()], 0),
        vec!["data".to_string(), "csv".to_string()]
    );
    // A use tree with groups, renames and `self`.
    let (trees, _) = use_tree("a::{b, c::{d as e, self}, f::*};");
    assert_eq!(
        trees,
        vec![
            vec!["a".to_string(), "b".into()],
            vec!["a".into(), "c".into(), "d".into()],
            vec!["a".into(), "c".into(), "self".into()],
            vec!["a".into(), "f".into()],
        ]
    );
}

/// The workspace's crates and their floors, from docs/architecture.md.
fn crate_floors() -> BTreeMap<String, u32> {
    let mut floor_of: BTreeMap<String, u32> = BTreeMap::new();
    for (floor, names) in floors_table("## Floors of the workspace") {
        for name in names {
            floor_of.insert(name, floor);
        }
    }
    floor_of
}

/// The dependencies against `floor_of` (normal and build dependencies: tests of a crate may
/// compare it with another).
fn crate_faults(floor_of: &BTreeMap<String, u32>) -> Vec<String> {
    let crates = Path::new(MANIFEST).join("..");
    let mut faults = Vec::new();
    for (name, floor) in floor_of {
        let manifest = crates.join(name).join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest)
            .unwrap_or_else(|e| panic!("{}: {e}", manifest.display()));
        let mut section = String::new();
        for line in text.lines() {
            let t = line.trim();
            if t.starts_with('[') {
                section = t.to_string();
                continue;
            }
            if !section.ends_with("dependencies]") || section.contains("dev-dependencies") {
                continue;
            }
            let dep = t.split(['=', ' ', '.']).next().unwrap_or("");
            if let Some(dfloor) = floor_of.get(dep)
                && dep != name
                && *dfloor >= *floor
            {
                faults.push(format!(
                    "{name} (floor {floor}) depends on {dep} (floor {dfloor})"
                ));
            }
        }
    }
    faults
}

/// The workspace's crates depend only on crates of lower floors (the core on none), and the
/// check finds a dependency up a floor when the table puts the core above the library.
#[test]
fn no_crate_depends_on_one_above_its_floor() {
    let floor_of = crate_floors();
    let faults = crate_faults(&floor_of);
    assert!(
        faults.is_empty(),
        "dependencies against the floors:\n{}",
        faults.join("\n")
    );
    let mut moved = floor_of.clone();
    moved.insert("aerofdi-core".into(), 5);
    let faults = crate_faults(&moved);
    assert!(
        faults
            .iter()
            .any(|f| f.starts_with("aerofdi (floor 1) depends on aerofdi-core")),
        "{faults:?}"
    );
}

/// The circles of the file graph: imports between files, re-exports followed (a `mod.rs`
/// that only re-exports a child is no dependency), each circle once, by its smallest file.
fn circles(krate: &Crate) -> BTreeSet<Vec<String>> {
    let mut edges: BTreeMap<ModPath, BTreeSet<ModPath>> = BTreeMap::new();
    for (module, imports) in &krate.imports {
        let to = edges.entry(module.clone()).or_default();
        for p in imports {
            let target = krate.defining_module(p, 0);
            if target != *module && !target.is_empty() {
                to.insert(target);
            }
        }
    }
    // A path back from each edge's target to its source closes a circle.
    let mut found = BTreeSet::new();
    for (from, tos) in &edges {
        for to in tos {
            let mut stack = vec![(to.clone(), vec![to.clone()])];
            let mut seen = BTreeSet::new();
            while let Some((at, trail)) = stack.pop() {
                if at == *from {
                    let mut circle: Vec<String> = std::iter::once(from)
                        .chain(trail.iter())
                        .map(show)
                        .collect();
                    circle.pop();
                    let k = (0..circle.len())
                        .min_by_key(|&k| circle[k].clone())
                        .unwrap_or(0);
                    circle.rotate_left(k);
                    found.insert(circle);
                    break;
                }
                if !seen.insert(at.clone()) {
                    continue;
                }
                for next in edges.get(&at).into_iter().flatten() {
                    let mut t = trail.clone();
                    t.push(next.clone());
                    stack.push((next.clone(), t));
                }
            }
        }
    }
    found
}

#[test]
fn no_circle_between_files() {
    let krate = Crate::read();
    let list: Vec<String> = circles(&krate)
        .into_iter()
        .map(|c| c.join(" -> "))
        .collect();
    assert!(
        list.is_empty(),
        "circles between files:\n{}",
        list.join("\n")
    );
}

/// The circle check finds a circle made by one import back down (a kind importing a reader).
#[test]
fn the_check_finds_a_circle() {
    let krate = Crate::read();
    let mut bent = krate.clone();
    let path = |s: &str| -> ModPath { s.split("::").map(str::to_string).collect() };
    bent.imports
        .get_mut(&path("data::error"))
        .expect("data/error.rs")
        .push(path("data::csv::CsvFile"));
    let found = circles(&bent);
    assert!(
        found.iter().any(|c| c.contains(&"data::error".to_string()) && c.contains(&"data::csv".to_string())),
        "{found:?}"
    );
    assert!(circles(&krate).is_empty());
}
