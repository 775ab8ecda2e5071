//! A log format outside the crate: a user implements `aerofdi::data::LogSource` for a format
//! aerofdi does not know and reads flights through it with `read_flight_from`, with the grid,
//! the conversions and the sample rule of the crate's own formats.

use std::path::{Path, PathBuf};

use aerofdi::data::{
    LogSource, Plan, Samples, Series, Table, read_flight, read_flight_from, series_of,
};
use aerofdi::error::{DataErrorKind, Row};
use aerofdi::{Config, Error, Result};

const CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.1
use_when = "c > 0"

[[sensors]]
name = "a"
source = "A"
scale = 2.0

[[sensors]]
name = "b"
source = "B"
offset = -1.0

[[inputs]]
name = "c"
source = "C"
"#;

/// A made-up text format: `signal time value` per line, any order; `#` starts a comment.
struct Triples {
    path: PathBuf,
    samples: Vec<(String, f64, f64)>,
}

impl LogSource for Triples {
    fn open(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut samples = Vec::new();
        for (k, line) in text.lines().enumerate() {
            if line.starts_with('#') || line.trim().is_empty() {
                continue;
            }
            let words: Vec<&str> = line.split_whitespace().collect();
            let number = |w: &str| {
                w.parse::<f64>().map_err(|_| Error::Data {
                    path: path.to_path_buf(),
                    row: Some(Row::Line(k as u64 + 1)),
                    column: None,
                    kind: DataErrorKind::NotANumber {
                        text: w.to_string(),
                    },
                })
            };
            let [name, time, value] = words[..] else {
                return Err(Error::Data {
                    path: path.to_path_buf(),
                    row: Some(Row::Line(k as u64 + 1)),
                    column: None,
                    kind: DataErrorKind::Unreadable {
                        detail: format!("line {} is not `signal time value`", k + 1),
                    },
                });
            };
            samples.push((name.to_string(), number(time)?, number(value)?));
        }
        Ok(Triples {
            path: path.to_path_buf(),
            samples,
        })
    }

    fn describe(&self) -> Result<String> {
        let mut names: Vec<&str> = self.samples.iter().map(|s| s.0.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        Ok(names.join(", "))
    }

    fn samples(&self, plan: &Plan) -> Result<Samples> {
        series_of(plan, |source| {
            let mut own: Vec<(f64, f64)> = self
                .samples
                .iter()
                .filter(|s| s.0 == source)
                .map(|s| (s.1, s.2))
                .collect();
            if own.is_empty() {
                return Err(Error::Data {
                    path: self.path.clone(),
                    row: None,
                    column: Some(source.to_string()),
                    kind: DataErrorKind::SourceNotFound {
                        detail: format!("the log has {}", self.describe()?),
                    },
                });
            }
            own.sort_by(|x, y| x.0.total_cmp(&y.0));
            Ok(Series {
                time: own.iter().map(|s| s.0).collect(),
                values: own.iter().map(|s| s.1).collect(),
            })
        })
    }
}

/// The same format, delivering a table on the sample grid (the rows are the grid).
struct TriplesTable(Triples);

impl LogSource for TriplesTable {
    fn open(path: &Path) -> Result<Self> {
        Triples::open(path).map(TriplesTable)
    }

    fn describe(&self) -> Result<String> {
        self.0.describe()
    }

    fn samples(&self, plan: &Plan) -> Result<Samples> {
        let Samples::Series(series) = self.0.samples(plan)? else {
            unreachable!("Triples delivers series");
        };
        Ok(Samples::Table(Table {
            time: series[0].time.clone(),
            columns: series.into_iter().map(|s| s.values).collect(),
            time_name: "t".into(),
            row_label: Box::new(|k| Row::Number(k + 1)),
        }))
    }
}

/// Rows on the grid t = k·0.1: a, b, c with c <= 0 in some rows (unused by the rule).
fn rows() -> Vec<[f64; 4]> {
    (0..40)
        .map(|k| {
            let t = k as f64 * 0.1;
            let c = if k % 7 == 3 {
                -1.0
            } else {
                1.0 + (k as f64 * 0.3).sin()
            };
            [t, (k as f64 * 0.2).cos(), 0.5 * k as f64, c]
        })
        .collect()
}

fn write_files(dir: &Path) -> (PathBuf, PathBuf) {
    let csv = dir.join("f.csv");
    let mut text = String::from("t,A,B,C\n");
    let mut triples = String::from("# signal time value\n");
    for r in rows() {
        text.push_str(&format!("{},{},{},{}\n", r[0], r[1], r[2], r[3]));
        // Out of order on purpose: the reader sorts each signal's samples.
        for (name, v) in [("C", r[3]), ("A", r[1]), ("B", r[2])] {
            triples.push_str(&format!("{name} {} {v}\n", r[0]));
        }
    }
    std::fs::write(&csv, text).unwrap();
    let own = dir.join("f.triples");
    std::fs::write(&own, triples).unwrap();
    (csv, own)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A flight on the grid read through the user's table reader is the crate's CSV reading of the
/// same rows, bit for bit (conversions and sample rule included).
#[test]
fn a_table_of_ones_own_format_reads_as_the_same_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, own) = write_files(dir.path());
    let config = Config::parse(CONFIG, Path::new("t.toml")).unwrap();
    let from_csv = read_flight(&csv, &config).unwrap();
    let source = TriplesTable::open(&own).unwrap();
    let from_own = read_flight_from(&source, &own, &config).unwrap();
    assert_eq!(from_own.path, own);
    assert_eq!(bits(&from_own.time), bits(&from_csv.time));
    assert_eq!(bits(&from_own.x), bits(&from_csv.x));
    assert_eq!(bits(&from_own.u), bits(&from_csv.u));
    assert_eq!(from_own.used, from_csv.used);
    // The rule dropped the rows with c <= 0, and the conversions were applied.
    assert!(from_own.used_rows() < from_own.rows());
    let r = rows();
    assert_eq!(from_own.x_row(1), &[2.0 * r[1][1], r[1][2] - 1.0]);
}

/// A log of one's own whose signals have their own timestamps is resampled onto the grid: at
/// samples already on the grid the values are the samples, converted.
#[test]
fn a_log_of_ones_own_format_is_resampled_onto_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let (_, own) = write_files(dir.path());
    let config = Config::parse(CONFIG, Path::new("t.toml")).unwrap();
    let source = Triples::open(&own).unwrap();
    let flight = read_flight_from(&source, &own, &config).unwrap();
    assert_eq!(flight.n_x, 2);
    assert_eq!(flight.n_u, 1);
    let r = rows();
    for k in flight.used_indices() {
        let t = flight.time[k];
        let row = r
            .iter()
            .find(|row| (row[0] - t).abs() < 1e-9)
            .expect("a grid time of the samples");
        assert!(
            (flight.x_row(k)[0] - 2.0 * row[1]).abs() < 1e-9,
            "a at t = {t}"
        );
        assert!(
            (flight.x_row(k)[1] - (row[2] - 1.0)).abs() < 1e-9,
            "b at t = {t}"
        );
        assert!(flight.u_row(k)[0] > 0.0, "the sample rule c > 0 at t = {t}");
    }
    assert!(flight.used_rows() > 0);
}

/// The user's errors reach the caller as they were made, naming the file.
#[test]
fn the_errors_of_ones_own_reader_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (_, own) = write_files(dir.path());
    let config = Config::parse(&CONFIG.replace("\"C\"", "\"D\""), Path::new("t.toml")).unwrap();
    let source = Triples::open(&own).unwrap();
    let e = read_flight_from(&source, &own, &config).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}: source `D`: the log has A, B, C", own.display())
    );
    let bad = dir.path().join("bad.triples");
    std::fs::write(&bad, "A 0.0 x\n").unwrap();
    let e = Triples::open(&bad).err().expect("not a number");
    assert!(
        matches!(&e, Error::Data { path, row: Some(Row::Line(1)), kind: DataErrorKind::NotANumber { text }, .. } if *path == bad && text == "x")
    );
}
