//! Tables (CSV, Parquet) and conversion: the same flight in either format gives the same model;
//! missing samples of a resampled log are excluded from fitting and counted.

use crate::common;

use std::path::{Path, PathBuf};

use aerofdi::data::{read_flight, read_signals, write::write_signals};
use aerofdi::error::{DataErrorKind, Row};
use aerofdi::{Config, Error, Flight, ModelFile};

/// The file and kind of a data error.
fn data_error(e: Error) -> (PathBuf, Option<String>, DataErrorKind) {
    match e {
        Error::Data {
            path, column, kind, ..
        } => (path, column, kind),
        other => panic!("not a data error: {other:?}"),
    }
}

/// The model with the flight file paths blanked (they differ by construction).
fn without_paths(mut m: ModelFile) -> ModelFile {
    for f in m
        .training_files
        .iter_mut()
        .chain(m.validation_files.iter_mut())
    {
        f.path = PathBuf::new();
    }
    for f in &mut m.detection.calibration_flights {
        f.path = PathBuf::new();
    }
    m
}

fn same_data(a: &Flight, b: &Flight) {
    assert_eq!(a.time, b.time);
    assert_eq!(a.used, b.used);
    assert_eq!(a.missing, b.missing);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.x), bits(&b.x));
    assert_eq!(bits(&a.u), bits(&b.u));
}

/// The Citation flights converted to CSV and (with the `parquet` feature) Parquet read back to
/// the same rows, bit for bit, and fit to the same model as the original CSV files.
#[test]
fn converted_citation_flights_give_identical_models() {
    let Some((a, b)) = common::citation() else {
        return;
    };
    let config = common::citation_config();
    let dir = tempfile::tempdir().unwrap();
    let formats: &[&str] = if cfg!(feature = "parquet") {
        &["csv", "parquet"]
    } else {
        &["csv"]
    };
    let read = |p: &Path| read_flight(p, &config).unwrap();
    let (fa, fb) = (read(&a), read(&b));
    let original = aerofdi::fit(
        &config,
        std::slice::from_ref(&fa),
        std::slice::from_ref(&fb),
    )
    .unwrap();
    assert_eq!(original.training_files[0].used_rows, 42_400);
    for ext in formats {
        let convert = |csv: &Path| -> PathBuf {
            let out = dir
                .path()
                .join(csv.file_stem().unwrap())
                .with_extension(ext);
            let signals = read_signals(csv, &config).unwrap();
            write_signals(&signals, &config.data.time_column, &out).unwrap();
            out
        };
        let (ca, cb) = (read(&convert(&a)), read(&convert(&b)));
        same_data(&fa, &ca);
        same_data(&fb, &cb);
        let model = aerofdi::fit(&config, &[ca], &[cb]).unwrap();
        assert_eq!(
            without_paths(model),
            without_paths(original.clone()),
            "{ext}"
        );
    }
}

const TABLE_CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.1
use_when = "speed > 10"
[[sensors]]
name = "a"
[[sensors]]
name = "b"
source = "b_raw"
scale = 2.0
offset = -1.0
[[inputs]]
name = "c"
"#;

fn table_config() -> Config {
    Config::parse(TABLE_CONFIG, Path::new("t.toml")).unwrap()
}

#[test]
fn table_columns_are_found_by_source_and_converted() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.csv");
    std::fs::write(&path, "t,a,b_raw,c,speed\n0,1,2,3,20\n0.1,4,5,6,5\n").unwrap();
    let f = read_flight(&path, &table_config()).unwrap();
    assert_eq!(f.x, vec![1.0, 3.0, 4.0, 9.0]);
    assert_eq!(f.used, vec![true, false]);
    std::fs::write(&path, "t,a,b,c,speed\n0,1,2,3,20\n").unwrap();
    let (_, column, kind) = data_error(read_flight(&path, &table_config()).unwrap_err());
    assert_eq!(column.as_deref(), Some("b_raw"));
    assert!(
        matches!(&kind, DataErrorKind::MissingColumn { role, .. } if role == "sensor"),
        "{kind:?}"
    );
}

#[cfg(feature = "parquet")]
#[test]
fn parquet_errors_name_the_file_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.parquet");
    let names = ["a", "b_raw", "c", "speed"].map(String::from);
    let nan = f64::NAN;
    let columns = vec![
        vec![1.0, nan, 3.0],
        vec![1.0, 2.0, 3.0],
        vec![0.0, 1.0, 0.5],
        vec![20.0, 20.0, nan],
    ];
    aerofdi::data::parquet::write(&path, "t", &[0.0, 0.1, 0.2], &names, &columns).unwrap();
    let e = read_flight(&path, &table_config()).unwrap_err();
    // The message lists the cells by row and column.
    let msg = e.to_string();
    assert!(msg.contains("1 missing or non-finite value(s)") && msg.contains("row 2 column `a`"));
    let (p, _, kind) = data_error(e);
    assert_eq!(p, path);
    assert!(
        matches!(&kind, DataErrorKind::MissingValues { count: 1, cells }
            if cells[0].row == Row::Number(2) && cells[0].column == "a" && cells[0].value.is_nan()),
        "{kind:?}"
    );
    let text = aerofdi::data::inspect::inspect(&path).unwrap();
    assert!(
        text.contains("5 columns, 3 rows") && text.contains("b_raw"),
        "{text}"
    );
    // Not a Parquet file.
    let bad = dir.path().join("bad.parquet");
    std::fs::write(&bad, "t,a\n0,1\n").unwrap();
    let (p, _, kind) = data_error(read_flight(&bad, &table_config()).unwrap_err());
    assert_eq!(p, bad);
    assert!(
        matches!(&kind, DataErrorKind::Unreadable { detail } if detail.contains("Parquet")),
        "{kind:?}"
    );
    // A truncated Parquet file.
    let bytes = std::fs::read(&path).unwrap();
    for cut in [0, 4, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&bad, &bytes[..cut]).unwrap();
        let (p, _, kind) = data_error(read_flight(&bad, &table_config()).unwrap_err());
        assert_eq!(p, bad);
        assert!(matches!(kind, DataErrorKind::Unreadable { .. }), "{kind:?}");
    }
}

#[test]
fn an_unknown_extension_is_an_error() {
    let (p, _, kind) =
        data_error(read_flight(Path::new("flight.txt"), &table_config()).unwrap_err());
    assert_eq!(p, Path::new("flight.txt"));
    assert_eq!(kind, DataErrorKind::UnknownFormat);
}

/// Flight phases through a whole read: short rule-false runs bridged, short runs dropped, a row
/// whose rule column is missing never used even inside a bridged run.
#[test]
fn flight_phases_choose_the_used_rows() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.csv");
    // speed by row: ..#######..####_##... (`_` = empty cell, rule false).
    let pattern = "..#######..####_##...";
    let mut text = String::from("t,a,b_raw,c,speed\n");
    for (k, ch) in pattern.chars().enumerate() {
        let speed = match ch {
            '#' => "20",
            '.' => "5",
            _ => "",
        };
        text.push_str(&format!("{},{k},{},1,{speed}\n", k as f64 / 10.0, k * k));
    }
    std::fs::write(&path, text).unwrap();
    let with = |extra: &str| {
        let c = TABLE_CONFIG.replace("use_when", &format!("{extra}\nuse_when"));
        Config::parse(&c, Path::new("p.toml")).unwrap()
    };
    let used = |config: &Config| -> String {
        let f = read_flight(&path, config).unwrap();
        f.used.iter().map(|&u| if u { '#' } else { '.' }).collect()
    };
    assert_eq!(used(&with("")), "..#######..####.##...");
    // Gaps of 0.2 s and 0.1 s are bridged; the row with no speed stays unused.
    assert_eq!(used(&with("bridge_gaps_s = 0.25")), "..#############.##...");
    // Without bridging, runs shorter than 0.5 s (0.4 s, 0.2 s) are dropped.
    assert_eq!(used(&with("min_duration_s = 0.5")), "..#######............");
    // Bridged, the phase lasts 1.6 s: kept at 1.6 s, dropped at 1.7 s.
    assert_eq!(
        used(&with("bridge_gaps_s = 0.25\nmin_duration_s = 1.6")),
        "..#############.##..."
    );
    let e = read_flight(&path, &with("bridge_gaps_s = 0.25\nmin_duration_s = 1.7")).unwrap_err();
    assert!(
        matches!(
            e.data_kind(),
            Some(DataErrorKind::NoUsedRows { missing: 0, .. })
        ),
        "{e:?}"
    );
}

/// Random bit flips and truncations of a Parquet file never panic.
#[cfg(feature = "parquet")]
#[test]
fn damaged_parquet_files_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("good.parquet");
    let names = ["a", "b_raw", "c", "speed"].map(String::from);
    let time: Vec<f64> = (0..200).map(|k| k as f64 / 10.0).collect();
    let columns: Vec<Vec<f64>> = (0..4)
        .map(|j| time.iter().map(|t| t * (j + 1) as f64 + 11.0).collect())
        .collect();
    aerofdi::data::parquet::write(&path, "t", &time, &names, &columns).unwrap();
    let good = std::fs::read(&path).unwrap();
    assert_eq!(
        read_flight(&path, &table_config()).unwrap().used_rows(),
        200
    );
    let bad = dir.path().join("bad.parquet");
    let mut noise = common::Noise::new(5);
    let mut pick = |n: usize| ((noise.next() + 0.5) * n as f64) as usize % n.max(1);
    for _ in 0..300 {
        let mut b = good.clone();
        for _ in 0..1 + pick(3) {
            let k = pick(b.len());
            b[k] ^= 1 << pick(8);
        }
        if pick(4) == 0 {
            b.truncate(pick(b.len()));
        }
        std::fs::write(&bad, &b).unwrap();
        if let Err(e) = read_flight(&bad, &table_config()) {
            assert!(
                matches!(&e, Error::Data { path, .. } if *path == bad),
                "{e:?}"
            );
        }
        let _ = aerofdi::data::inspect::inspect(&bad);
    }
}
