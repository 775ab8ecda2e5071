//! What the library does with bad input: time axes, gaps and segments, absurd values, damaged
//! logs, awkward CSV files. Each test is named after the behaviour it checks.

use std::path::{Path, PathBuf};

use aerofdi::error::{Allowed, ConfigErrorKind, DataErrorKind, Row};
use aerofdi::{Config, Error, Flight};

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
        let e = config(&with(bad)).unwrap_err();
        assert!(
            matches!(&e, Error::Config {
                key,
                kind: ConfigErrorKind::OutOfRange { allowed: Allowed::LongerThanSampleTime(dt), .. },
                ..
            } if key == "data.segment_gap_s" && *dt == 0.1),
            "{bad}: {e:?}"
        );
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
    assert_eq!(f.gap_seconds(5.0).to_bits(), 0.0f64.to_bits());
    assert!(flight(&[0.0, 0.1], &[0, 1]).used_segments(1.0).is_empty());
    // Unused rows in between make a gap between used samples.
    let g = flight(&[0.0, 0.5, 1.0, 1.5, 2.0, 2.5], &[1, 2, 3]);
    assert_eq!(g.used_segments(1.0), vec![0..1, 1..3]);
    assert!((g.gap_seconds(1.0) - 2.0).abs() < 1e-12);
}

/// Writes `bytes` into `dir` as `name`.
fn file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn read_error(path: &Path, text: &str) -> String {
    read_err(path, text).to_string()
}

fn read_err(path: &Path, text: &str) -> Error {
    aerofdi::data::read_flight(path, &config(text).unwrap()).unwrap_err()
}

/// The file, row, column and kind of a data error.
fn data_error(e: Error) -> (PathBuf, Option<Row>, Option<String>, DataErrorKind) {
    match e {
        Error::Data {
            path,
            row,
            column,
            kind,
        } => (path, row, column, kind),
        other => panic!("not a data error: {other:?}"),
    }
}

/// The detail of an unreadable file's error, checking that it names the file.
fn unreadable(path: &Path, text: &str) -> String {
    match data_error(read_err(path, text)) {
        (p, None, None, DataErrorKind::Unreadable { detail }) if p == path => detail,
        other => panic!(
            "not an unreadable-file error of {}: {other:?}",
            path.display()
        ),
    }
}

/// The detail of a corrupt-timestamp error, checking that it names the file.
fn corrupt_timestamp(path: &Path, text: &str) -> String {
    match data_error(read_err(path, text)) {
        (p, None, None, DataErrorKind::CorruptTimestamp { detail }) if p == path => detail,
        other => panic!(
            "not a corrupt-timestamp error of {}: {other:?}",
            path.display()
        ),
    }
}

#[test]
fn an_empty_csv_says_it_has_no_header() {
    let dir = tempfile::tempdir().unwrap();
    let path = file(dir.path(), "empty.csv", b"");
    let (p, _, column, kind) = data_error(read_err(&path, CONFIG));
    assert_eq!((p, column.as_deref()), (path.clone(), Some("t")));
    assert!(
        matches!(&kind, DataErrorKind::MissingColumn { role, detail }
            if role == "time column" && detail.contains("no header row")),
        "{kind:?}"
    );
}

#[test]
fn a_semicolon_or_tab_separated_csv_gets_a_hint() {
    let dir = tempfile::tempdir().unwrap();
    let hint = |path: &Path| match data_error(read_err(path, CONFIG)) {
        (_, _, _, DataErrorKind::MissingColumn { detail, .. }) => detail,
        other => panic!("not a missing column: {other:?}"),
    };
    let path = file(dir.path(), "semi.csv", b"t;a;b\n0;1;2\n0.1;1;2\n");
    let detail = hint(&path);
    assert!(detail.contains("separated by `;`"), "{detail}");
    let path = file(dir.path(), "tab.csv", b"t\ta\tb\n0\t1\t2\n");
    let detail = hint(&path);
    assert!(detail.contains("separated by tabs"), "{detail}");
}

#[test]
fn a_huge_line_is_not_echoed_whole() {
    let dir = tempfile::tempdir().unwrap();
    // A header of one 1 MB name, and a 1 MB cell that is not a number.
    let huge = "x".repeat(1 << 20);
    let path = file(dir.path(), "wide.csv", format!("{huge}\n1\n").as_bytes());
    let msg = read_error(&path, CONFIG);
    assert!(
        msg.len() < 1000 && msg.contains("bytes in all"),
        "{}",
        msg.len()
    );
    let path = file(
        dir.path(),
        "cell.csv",
        format!("t,a,b\n0,1,2\n0.1,{huge},2\n").as_bytes(),
    );
    let msg = read_error(&path, CONFIG);
    assert!(
        msg.len() < 1000 && msg.contains("line 3, column `a`"),
        "{msg:.300}"
    );
    let (_, row, column, kind) = data_error(read_err(&path, CONFIG));
    assert_eq!((row, column.as_deref()), (Some(Row::Line(3)), Some("a")));
    assert!(
        matches!(&kind, DataErrorKind::NotANumber { text } if text.len() < 300),
        "{kind:.300?}"
    );
}

#[test]
fn unsorted_or_duplicate_csv_times_are_errors_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = file(
        dir.path(),
        "dup.csv",
        b"t,a,b\n0,1,2\n0.1,1,3\n0.1,2,3\n0.2,1,2\n",
    );
    let (p, row, column, kind) = data_error(read_err(&path, CONFIG));
    assert_eq!(
        (p, row, column.as_deref()),
        (path, Some(Row::Line(4)), Some("t"))
    );
    assert_eq!(
        kind,
        DataErrorKind::TimeNotIncreasing {
            time: 0.1,
            previous: 0.1
        }
    );
    let path = file(
        dir.path(),
        "back.csv",
        b"t,a,b\n0,1,2\n0.2,1,3\n0.1,2,3\n0.3,1,2\n",
    );
    let msg = read_error(&path, CONFIG);
    assert!(
        msg.contains("line 4, column `t`: time 0.1 does not increase"),
        "{msg}"
    );
}

/// A Parquet copy of a table with times `times`, through the library's own writer.
#[cfg(feature = "parquet")]
fn parquet_with_times(dir: &Path, times: &[f64]) -> PathBuf {
    // The CSV reader refuses unsorted times: read a sorted copy, then replace the times.
    let sorted: String = std::iter::once("t,a,b\n".to_string())
        .chain((0..times.len()).map(|k| format!("{},{k},{}\n", k as f64 * 0.1, k * k)))
        .collect();
    let src = file(dir, "sorted.csv", sorted.as_bytes());
    let config = config(CONFIG).unwrap();
    let mut signals = aerofdi::data::read_signals(&src, &config).unwrap();
    signals.time = times.to_vec();
    let out = dir.join("f.parquet");
    aerofdi::data::write::write_signals(&signals, "t", &out).unwrap();
    out
}

#[cfg(feature = "parquet")]
#[test]
fn unsorted_parquet_times_are_errors_naming_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let path = parquet_with_times(dir.path(), &[0.0, 0.1, 0.2, 0.2, 0.3]);
    let (p, row, column, kind) = data_error(read_err(&path, CONFIG));
    assert_eq!(
        (p, row, column.as_deref()),
        (path, Some(Row::Number(4)), Some("t"))
    );
    assert!(
        matches!(kind, DataErrorKind::TimeNotIncreasing { time, previous } if time == previous),
        "{kind:?}"
    );
}

#[cfg(feature = "parquet")]
#[test]
fn a_damaged_parquet_file_gets_a_message_not_a_dump() {
    let dir = tempfile::tempdir().unwrap();
    let path = parquet_with_times(dir.path(), &[0.0, 0.1, 0.2, 0.3]);
    let mut bytes = std::fs::read(&path).unwrap();
    // Cut off: the footer is gone.
    bytes.truncate(bytes.len() / 2);
    std::fs::write(&path, &bytes).unwrap();
    let detail = unreadable(&path, CONFIG);
    assert!(detail.contains("not a readable Parquet file"), "{detail}");
}

/// A minimal ULog: topic `t` (timestamp, a, b) with one data message per time (µs).
fn ulog(times_us: &[u64]) -> Vec<u8> {
    let mut out = b"ULog\x01\x12\x35\x01".to_vec();
    out.extend(0u64.to_le_bytes());
    let mut msg = |kind: u8, payload: &[u8]| {
        out.extend((payload.len() as u16).to_le_bytes());
        out.push(kind);
        out.extend_from_slice(payload);
    };
    msg(b'B', &[0u8; 40]);
    msg(b'F', b"t:uint64_t timestamp;float a;float b;");
    msg(b'A', &[0, 1, 0, b't']);
    for (k, &t) in times_us.iter().enumerate() {
        let mut p = 1u16.to_le_bytes().to_vec();
        p.extend(t.to_le_bytes());
        p.extend((k as f32).to_le_bytes());
        p.extend(((k * k) as f32).to_le_bytes());
        msg(b'D', &p);
    }
    out
}

const ULOG_CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.1

[[sensors]]
name = "a"
source = "t.a"

[[sensors]]
name = "b"
source = "t.b"
"#;

#[test]
fn a_clean_synthetic_ulog_reads() {
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<u64> = (0..50).map(|k| 1_000_000 + 100_000 * k).collect();
    let path = file(dir.path(), "f.ulg", &ulog(&times));
    let f = aerofdi::data::read_flight(&path, &config(ULOG_CONFIG).unwrap()).unwrap();
    assert_eq!(f.rows(), 50);
}

#[test]
fn a_corrupt_ulog_timestamp_is_named_instead_of_a_huge_grid() {
    let dir = tempfile::tempdir().unwrap();
    let mut times: Vec<u64> = (0..50).map(|k| 1_000_000 + 100_000 * k).collect();
    // The last sample 2^44 µs late: a grid over it would have 176 M rows.
    let bad = times[49] + (1 << 44);
    times[49] = bad;
    let path = file(dir.path(), "f.ulg", &ulog(&times));
    let detail = corrupt_timestamp(&path, ULOG_CONFIG);
    assert!(
        detail.contains("`t.a`") && detail.contains("sample 50"),
        "{detail}"
    );
    // The timestamp is named (in seconds).
    assert!(
        detail.contains(&format!("at {:.3}", bad as f64 * 1e-6)),
        "{detail}"
    );
}

#[test]
fn a_damaged_ulog_gets_a_message_not_a_debug_dump() {
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<u64> = (0..50).map(|k| 1_000_000 + 100_000 * k).collect();
    let mut bytes = ulog(&times);
    // A format message whose type cannot be parsed.
    let at = bytes.windows(8).position(|w| w == b"float a;").unwrap();
    bytes[at..at + 5].copy_from_slice(b"flo@t");
    let path = file(dir.path(), "f.ulg", &bytes);
    let detail = unreadable(&path, ULOG_CONFIG);
    assert!(
        !detail.contains("UlogParseError") && !detail.contains("error_type"),
        "{detail}"
    );
}

/// DataFlash: an FMT for FMT, one for `T` (TimeUS, A, B floats), one `T` message per time.
fn dataflash(times_us: &[u64]) -> Vec<u8> {
    let text = |s: &str, n: usize| {
        let mut b = s.as_bytes().to_vec();
        b.resize(n, 0);
        b
    };
    let fmt = |type_id: u8, name: &str, format: &str, labels: &str, length: u8| {
        let mut m = vec![0xA3, 0x95, 128, type_id, length];
        m.extend(text(name, 4));
        m.extend(text(format, 16));
        m.extend(text(labels, 64));
        m
    };
    let mut b = fmt(128, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns", 89);
    b.extend(fmt(129, "T", "Qff", "TimeUS,A,B", 19));
    for (k, &t) in times_us.iter().enumerate() {
        b.extend([0xA3, 0x95, 129]);
        b.extend(t.to_le_bytes());
        b.extend((k as f32).to_le_bytes());
        b.extend(((k * k) as f32).to_le_bytes());
    }
    b
}

#[test]
fn a_corrupt_dataflash_timestamp_is_named_instead_of_a_huge_grid() {
    let dir = tempfile::tempdir().unwrap();
    let mut times: Vec<u64> = (0..50).map(|k| 1_000_000 + 100_000 * k).collect();
    times[0] += 1 << 44;
    let path = file(dir.path(), "f.bin", &dataflash(&times));
    let text = ULOG_CONFIG.replace("t.a", "T.A").replace("t.b", "T.B");
    let detail = corrupt_timestamp(&path, &text);
    assert!(detail.contains("`T.A`"), "{detail}");
    // Found by the `dataflash` fuzz target (a timeout): a few samples and one 22 h later, a
    // grid of 800 000 rows, is refused too.
    let times = [1_000_000, 1_100_000, 1_200_000, 80_000_000_000];
    let path = file(dir.path(), "late.bin", &dataflash(&times));
    let detail = corrupt_timestamp(&path, &text);
    assert!(detail.contains("sample 4 at 80000"), "{detail}");
}

#[test]
fn the_same_flight_twice_is_refused_by_its_canonical_path() {
    let dir = tempfile::tempdir().unwrap();
    let a = file(dir.path(), "a.csv", b"t,a,b\n");
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let again = dir.path().join("sub/../a.csv");
    let other = file(dir.path(), "b.csv", b"t,a,b\n");
    aerofdi::data::refuse_repeated_flights(&[&a, &other]).unwrap();
    let e = aerofdi::data::refuse_repeated_flights(&[&a, &other, &again]).unwrap_err();
    assert!(
        matches!(&e, Error::Data { path, kind: DataErrorKind::RepeatedFlight { first }, .. }
            if *path == again && *first == a),
        "{e:?}"
    );
}

#[test]
fn a_ulog_message_shorter_than_its_fields_is_an_error_at_its_byte_offset() {
    // Found by the `ulog` fuzz target: an empty subscription (`A`) message made the third-party
    // parser index out of bounds (a panic, caught, but its message printed).
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<u64> = (0..5).map(|k| 1_000_000 + 100_000 * k).collect();
    let mut bytes = ulog(&times);
    let at = bytes.len();
    bytes.extend([0, 0, b'A']);
    let path = file(dir.path(), "short.ulg", &bytes);
    let detail = unreadable(&path, ULOG_CONFIG);
    assert!(
        detail.contains(&format!("`A` message at byte {at}")),
        "{detail}"
    );
}

#[test]
fn a_grid_far_denser_than_the_samples_is_refused() {
    // Found by the `dataflash` fuzz target (a timeout): samples spread evenly over days, each
    // gap too short to be out of line alone, made a grid of millions of rows per sample.
    let dir = tempfile::tempdir().unwrap();
    // 60 samples 3500 s apart: 2 M rows at 0.1 s, 17 000 per sample.
    let times: Vec<u64> = (0..60).map(|k| 1_000_000 + 3_500_000_000 * k).collect();
    let path = file(dir.path(), "sparse.bin", &dataflash(&times));
    let text = ULOG_CONFIG.replace("t.a", "T.A").replace("t.b", "T.B");
    let detail = corrupt_timestamp(&path, &text);
    assert!(
        detail.contains("120 samples") && detail.contains("per sample"),
        "{detail}"
    );
}

#[cfg(feature = "parquet")]
#[test]
fn a_parquet_footer_with_a_negative_offset_is_an_error_not_a_panic() {
    // Found by the `parquet` fuzz target (kept as one of its seeds): the parquet crate asserts
    // on a negative column offset.
    let bytes = include_bytes!("../../../../fuzz/seeds/parquet/negative_offset.parquet");
    let dir = tempfile::tempdir().unwrap();
    let path = file(dir.path(), "neg.parquet", bytes);
    let text = CONFIG.replace("time_column = \"t\"", "time_column = \"time_s\"");
    let detail = unreadable(&path, &text);
    assert!(detail.contains("damaged Parquet footer"), "{detail}");
}

#[test]
fn a_parquet_page_that_overflows_the_decoder_is_an_error_not_a_panic() {
    // Found by the `parquet` fuzz target (kept as one of its seeds): a run-length header in a
    // data page makes the parquet crate shift left with overflow (a panic where overflow checks
    // are on, as in tests and fuzzing); the reader's guard names the file instead.
    let bytes = include_bytes!("../../../../fuzz/seeds/parquet/rle_shift_overflow.parquet");
    let dir = tempfile::tempdir().unwrap();
    let path = file(dir.path(), "rle.parquet", bytes);
    let text = CONFIG.replace("time_column = \"t\"", "time_column = \"time_s\"");
    let detail = unreadable(&path, &text);
    assert!(detail.contains("Parquet"), "{detail}");
    // `inspect` reads the first row's values, through the same guard (found by the next run).
    let e = aerofdi::data::inspect::inspect(&path).unwrap_err();
    assert!(
        matches!(&e, Error::Data { path: p, kind: DataErrorKind::Unreadable { detail }, .. }
            if *p == path && detail.contains("Parquet")),
        "{e:?}"
    );
}

#[test]
fn a_parquet_page_that_declares_gigabytes_is_an_error_before_any_allocation() {
    // Found by the `parquet` fuzz target (kept as one of its seeds): a 747-byte file whose data
    // page declares 1.7 GB uncompressed in a 12-byte varint (the parquet crate wraps its bits
    // around) and allocated that before Snappy failed. The page headers are checked first.
    let bytes = include_bytes!("../../../../fuzz/seeds/parquet/declared_page_size.parquet");
    let dir = tempfile::tempdir().unwrap();
    let path = file(dir.path(), "big.parquet", bytes);
    let text = CONFIG.replace("time_column = \"t\"", "time_column = \"time_s\"");
    let inspected = match aerofdi::data::inspect::inspect(&path).unwrap_err() {
        Error::Data {
            path: p,
            kind: DataErrorKind::Unreadable { detail },
            ..
        } if p == path => detail,
        other => panic!("not an unreadable-file error: {other:?}"),
    };
    for detail in [unreadable(&path, &text), inspected] {
        assert!(
            detail.starts_with("damaged Parquet file")
                && detail.contains("column `a`: page header at byte 207"),
            "{detail}"
        );
    }
}

#[test]
fn a_parquet_column_shorter_than_the_time_column_is_an_error_not_a_panic() {
    // Found by the `parquet` fuzz target (kept as one of its seeds): a column chunk with fewer
    // values than the time column's made the assembly of the rows index past its end.
    let bytes = include_bytes!("../../../../fuzz/seeds/parquet/column_shorter_than_time.parquet");
    let dir = tempfile::tempdir().unwrap();
    let path = file(dir.path(), "short.parquet", bytes);
    let text = CONFIG.replace("time_column = \"t\"", "time_column = \"time_s\"");
    let detail = unreadable(&path, &text);
    assert!(
        detail.contains("values and the time column `time_s`"),
        "{detail}"
    );
}

#[test]
fn a_short_ulog_message_after_an_unknown_one_is_still_found() {
    // Found by the `ulog` fuzz target: the parser skips messages of unknown types, then indexed
    // an empty parameter (`P`) message out of bounds.
    let dir = tempfile::tempdir().unwrap();
    let times: Vec<u64> = (0..5).map(|k| 1_000_000 + 100_000 * k).collect();
    let mut bytes = ulog(&times);
    bytes.extend([2, 0, b'z', 7, 7]);
    let at = bytes.len();
    bytes.extend([0, 0, b'P']);
    let path = file(dir.path(), "skip.ulg", &bytes);
    let detail = unreadable(&path, ULOG_CONFIG);
    assert!(
        detail.contains(&format!("`P` message at byte {at}")),
        "{detail}"
    );
}
