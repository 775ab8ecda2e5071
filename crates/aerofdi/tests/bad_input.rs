//! What the library does with bad input: time axes, gaps and segments, absurd values, damaged
//! logs, awkward CSV files. Each test is named after the behaviour it checks.

mod common;

use std::path::{Path, PathBuf};

use aerofdi::{Config, Flight};

const CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.1

[[sensors]]
name = "a"

[[sensors]]
name = "b"
"#;

fn config(text: &str) -> aerofdi::Result<Config> {
    Config::parse(text, Path::new("test.toml"))
}

/// A flight of `times` with every row used except those in `unused`.
fn flight(times: &[f64], unused: &[usize]) -> Flight {
    let rows = times.len();
    Flight {
        path: PathBuf::from("f.csv"),
        time: times.to_vec(),
        x: vec![0.0; 2 * rows],
        u: Vec::new(),
        used: (0..rows).map(|k| !unused.contains(&k)).collect(),
        missing: vec![false; rows],
        n_x: 2,
        n_u: 0,
    }
}

#[test]
fn segment_gap_defaults_to_one_second_and_is_validated() {
    assert_eq!(config(CONFIG).unwrap().data.segment_gap_s, 1.0);
    let with = |v: &str| {
        CONFIG.replace(
            "sample_time = 0.1",
            &format!("sample_time = 0.1\nsegment_gap_s = {v}"),
        )
    };
    assert_eq!(config(&with("2.5")).unwrap().data.segment_gap_s, 2.5);
    for bad in ["0", "-1", "nan", "inf", "0.05"] {
        let msg = config(&with(bad)).unwrap_err().to_string();
        assert!(msg.contains("data.segment_gap_s"), "{bad}: {msg}");
    }
}

#[test]
fn used_segments_split_at_gaps_longer_than_the_limit() {
    // Rows at 0.0..0.4, a 2 s gap, rows at 2.4..2.6; row 6 (2.5) unused: not a gap of 1 s.
    let f = flight(&[0.0, 0.1, 0.2, 0.3, 0.4, 2.4, 2.5, 2.6], &[6]);
    let segments = f.used_segments(1.0);
    assert_eq!(segments, vec![0..5, 5..7]);
    // The ranges cover the used samples once, in order.
    let covered: usize = segments.iter().map(|r| r.len()).sum();
    assert_eq!(covered, f.used_rows());
    assert!((f.gap_seconds(1.0) - 2.0).abs() < 1e-12);
    // A limit longer than every gap keeps one segment; no used row, no segment.
    assert_eq!(f.used_segments(5.0), vec![0..7]);
    assert_eq!(f.gap_seconds(5.0), 0.0);
    assert!(flight(&[0.0, 0.1], &[0, 1]).used_segments(1.0).is_empty());
    // Unused rows in between make a gap between used samples.
    let g = flight(&[0.0, 0.5, 1.0, 1.5, 2.0, 2.5], &[1, 2, 3]);
    assert_eq!(g.used_segments(1.0), vec![0..1, 1..3]);
    assert!((g.gap_seconds(1.0) - 2.0).abs() < 1e-12);
}
