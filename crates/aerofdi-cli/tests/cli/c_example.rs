//! The monitor flown from C: `examples/c/build.sh` exports a model fitted on the simulated
//! demo flights, builds the static library of aerofdi-ffi and compiles `examples/c/monitor.c`;
//! its output on a faulty demo flight (with missing cells, rows outside the sample rule and a
//! gap) is the same as `aerofdi monitor --summary`, line for line, for each method.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn aerofdi(dir: &Path, args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_aerofdi"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "aerofdi {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `flight` with cells of `alpha` emptied (missing values), rows where `tas` is under the
/// sample rule's 20 m/s, and a 10 s gap (a new segment).
fn damaged(flight: &str) -> String {
    let mut lines = flight.lines();
    let header = lines.next().expect("a header row");
    let names: Vec<&str> = header.split(',').collect();
    let column = |name: &str| names.iter().position(|n| *n == name).expect("the column");
    let (alpha, tas) = (column("alpha"), column("tas"));
    let mut out = format!("{header}\n");
    for (k, line) in lines.enumerate() {
        if (7000..7100).contains(&k) {
            continue;
        }
        let mut cells: Vec<&str> = line.split(',').collect();
        if (3000..3010).contains(&k) || (6200..6203).contains(&k) {
            cells[alpha] = "";
        }
        if (4000..4050).contains(&k) {
            cells[tas] = "5";
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

#[test]
fn the_c_example_declares_what_the_cli_declares() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    aerofdi(
        d,
        &["simulate", "--out", "sim", "--flights", "3", "--train", "2"],
    );
    aerofdi(
        d,
        &[
            "fit",
            "--config",
            "sim/p92.toml",
            "--train",
            "sim/train_01.csv",
            "--train",
            "sim/train_02.csv",
            "--validate",
            "sim/validate_01.csv",
            "--out",
            "m.json",
        ],
    );
    aerofdi(
        d,
        &[
            "inject",
            "--input",
            "sim/validate_01.csv",
            "--output",
            "faulty.csv",
            "--sensor",
            "alpha",
            "--amplitude",
            "1.5",
            "--at",
            "600",
            "--until",
            "900",
        ],
    );
    let flight = damaged(&std::fs::read_to_string(d.join("faulty.csv")).unwrap());
    std::fs::write(d.join("damaged.csv"), &flight).unwrap();

    let build_sh = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/c/build.sh");
    let build = Command::new("bash")
        .arg(&build_sh)
        .args(["m.json", "monitor"])
        .current_dir(d)
        .env("AEROFDI", env!("CARGO_BIN_EXE_aerofdi"))
        .output()
        .expect("bash runs");
    assert!(
        build.status.success(),
        "build.sh failed: {}{}",
        String::from_utf8_lossy(&build.stdout),
        String::from_utf8_lossy(&build.stderr)
    );

    let header = std::fs::read_to_string(d.join("monitor.model/aerofdi_model.h")).unwrap();
    let model = aerofdi::ModelFile::read(&d.join("m.json")).unwrap();
    let hash = aerofdi::report::model_hash(&model);
    assert!(
        header.contains(&format!("#define AEROFDI_MODEL_HASH \"{hash}\"")),
        "the report's hash {hash} is not in the header"
    );

    for method in ["rbe-tr", "maha-pr"] {
        let cli = aerofdi(
            d,
            &[
                "monitor",
                "--model",
                "m.json",
                "--method",
                method,
                "--input",
                "damaged.csv",
                "--summary",
            ],
        );
        let c = Command::new(d.join("monitor"))
            .args(["--method", method])
            .stdin(Stdio::from(
                std::fs::File::open(d.join("damaged.csv")).unwrap(),
            ))
            .output()
            .expect("the C program runs");
        assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
        let (cli, c) = (
            String::from_utf8(cli.stdout).unwrap(),
            String::from_utf8(c.stdout).unwrap(),
        );
        assert_eq!(
            c, cli,
            "{method}: the C program's lines differ from the CLI's"
        );
        // The flight exercised what it should: declarations, skipped samples, unused rows, and
        // three segments (the gap, and the 5 s of rows outside the sample rule).
        assert!(cli.contains("fault declared on alpha"), "{method}: {cli}");
        assert!(
            cli.contains("used by the sample rule in 3 segment(s), 13 skipped"),
            "{method}: {cli}"
        );
        assert!(
            cli.contains(&format!("{} rows, {} used", 18650, 18600)),
            "{cli}"
        );
    }
}
