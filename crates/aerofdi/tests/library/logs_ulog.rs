//! PX4 ULog reading on the real sample logs in ../shared/data/ulog, checked against pyulog.

use crate::common;

use std::path::{Path, PathBuf};

use aerofdi::data::read_flight;
use aerofdi::data::ulog::ULog;
use aerofdi::error::DataErrorKind;
use aerofdi::{Config, Error};
use common::Noise;

fn ulog_dir() -> Option<PathBuf> {
    common::shared("data/ulog")
}

/// Expected values written from pyulog 1.3.0 (`pip install pyulog`): a script ran once
/// `ULog(path)` on each file and printed, per (topic, multi_id), `len(data['timestamp'])`, the
/// first and last `timestamp` and `data[field][0]`. Columns: file, topic, multi-id, messages,
/// first timestamp (µs), last timestamp (µs), field, first value.
type Expected = (
    &'static str,
    &'static str,
    u8,
    usize,
    u64,
    u64,
    &'static str,
    f64,
);

const PYULOG: &[Expected] = &[
    (
        "sample_log_small.ulg",
        "airspeed",
        0,
        595,
        20319245,
        26822731,
        "true_airspeed_m_s",
        -2.4071693420410156,
    ),
    (
        "sample_log_small.ulg",
        "vehicle_attitude",
        0,
        1298,
        20326716,
        26822868,
        "q[0]",
        0.9926282167434692,
    ),
    (
        "sample_log_small.ulg",
        "sensor_combined",
        0,
        1298,
        20326716,
        26822868,
        "accelerometer_m_s2[2]",
        -9.63424301147461,
    ),
    (
        "sample_log_small.ulg",
        "battery_status",
        1,
        21,
        20630671,
        26630309,
        "voltage_v",
        49.74492645263672,
    ),
    (
        "sample_log_small.ulg",
        "actuator_controls_0",
        0,
        1812,
        20327133,
        26825730,
        "control[1]",
        0.0017852947348728776,
    ),
    (
        "sample_log_small.ulg",
        "sensor_accel",
        2,
        6,
        21311609,
        26311684,
        "x",
        0.6771600842475891,
    ),
    (
        "sample_appended_multiple.ulg",
        "sensor_combined",
        0,
        2373,
        12262822,
        21880422,
        "gyro_rad[0]",
        0.0032860368955880404,
    ),
    (
        "sample_appended_multiple.ulg",
        "actuator_outputs",
        1,
        96,
        12262584,
        21817040,
        "output[0]",
        1500.0,
    ),
    (
        "sample_appended_multiple.ulg",
        "vehicle_attitude",
        0,
        306,
        12263164,
        21872804,
        "q[3]",
        0.6455393433570862,
    ),
    (
        "sample_appended_multiple.ulg",
        "vehicle_local_position",
        0,
        95,
        12263164,
        21803961,
        "z",
        -0.232159823179245,
    ),
    (
        "sample_logging_tagged_and_default_params.ulg",
        "estimator_status",
        2,
        53,
        828000,
        11028000,
        "pos_horiz_accuracy",
        14.142135620117188,
    ),
    (
        "sample_logging_tagged_and_default_params.ulg",
        "estimator_states",
        0,
        1279,
        828000,
        11052000,
        "states[0]",
        0.9999972581863403,
    ),
    (
        "sample_logging_tagged_and_default_params.ulg",
        "vehicle_attitude",
        0,
        1730,
        1232000,
        11052000,
        "q[0]",
        0.9999971389770508,
    ),
    (
        "sample_logging_tagged_and_default_params.ulg",
        "ekf2_timestamps",
        0,
        2693,
        284000,
        11052000,
        "airspeed_timestamp_rel",
        32767.0,
    ),
];

/// Same provenance: file, topics with data, initial parameters, logged and tagged strings,
/// header start timestamp (µs).
const PYULOG_FILES: &[(&str, usize, usize, usize, usize, u64)] = &[
    ("sample_log_small.ulg", 70, 980, 3, 0, 20309082),
    ("sample_appended_multiple.ulg", 20, 750, 1, 0, 12100461),
    (
        "sample_logging_tagged_and_default_params.ulg",
        96,
        696,
        4,
        3,
        280000,
    ),
];

#[test]
fn topics_counts_and_first_values_agree_with_pyulog() {
    let Some(dir) = ulog_dir() else { return };
    for &(file, topics, params, logged, tagged, start) in PYULOG_FILES {
        let log = ULog::read(&dir.join(file)).unwrap();
        assert_eq!(log.topics.len(), topics, "{file}");
        assert_eq!(log.params.len(), params, "{file}");
        assert_eq!((log.logged, log.tagged), (logged, tagged), "{file}");
        assert_eq!(log.start_us, start, "{file}");
        assert!(
            !log.completeness.is_incomplete(),
            "{file}: {:?}",
            log.completeness
        );
    }
    for &(file, topic, multi, count, t0, t1, field, first) in PYULOG {
        let log = ULog::read(&dir.join(file)).unwrap();
        let t = log
            .topic(topic, multi)
            .unwrap_or_else(|| panic!("{file}: {topic}:{multi}"));
        assert_eq!(t.len(), count, "{file} {topic}:{multi}");
        assert_eq!(t.timestamps.first(), Some(&t0), "{file} {topic}:{multi}");
        assert_eq!(t.timestamps.last(), Some(&t1), "{file} {topic}:{multi}");
        let k = t.field(field).unwrap();
        assert_eq!(
            t.first_value(k),
            Some(first),
            "{file} {topic}:{multi}.{field}"
        );
        // The series of a source is the same data, in seconds.
        let source = if multi == 0 {
            format!("{topic}.{field}")
        } else {
            format!("{topic}:{multi}.{field}")
        };
        let s = log.series(&source).unwrap();
        assert_eq!(s.values.len(), count);
        assert_eq!(s.values[0], first);
        assert_eq!(s.time[0], t0 as f64 / 1e6);
    }
}

#[test]
fn dropouts_appended_data_and_tagged_logging() {
    let Some(dir) = ulog_dir() else { return };
    // pyulog: one dropout of 30 ms in the small log.
    let log = ULog::read(&dir.join("sample_log_small.ulg")).unwrap();
    assert_eq!(log.dropouts.len(), 1);
    assert_eq!(log.dropouts[0].1, 30);
    // Appended data (pyulog: appended offsets 434369, 451825, 469281) holds the crash dump,
    // multi-part info `hardfault_plain` (pyulog: 3 parts); the file cut at the first offset has
    // none of it and the same data messages.
    let path = dir.join("sample_appended_multiple.ulg");
    let log = ULog::read(&path).unwrap();
    let total = |l: &ULog| l.topics.iter().map(|t| t.len()).sum::<usize>();
    let bytes = std::fs::read(&path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let primary = tmp.path().join("primary.ulg");
    std::fs::write(&primary, &bytes[..434369]).unwrap();
    let cut = ULog::read(&primary).unwrap();
    assert!(cut.completeness.is_incomplete());
    assert_eq!(total(&cut), total(&log));
    let parts = |l: &ULog| {
        l.multi_info
            .iter()
            .find(|(k, _)| k == "hardfault_plain")
            .map_or(0, |(_, n)| *n)
    };
    assert_eq!((parts(&log), parts(&cut)), (3, 0));
    let s = log.topic("sensor_combined", 0).unwrap();
    assert_eq!(*s.timestamps.last().unwrap(), 21880422);
    // Tagged logging and default parameters.
    let log = ULog::read(&dir.join("sample_logging_tagged_and_default_params.ulg")).unwrap();
    assert_eq!(log.tagged, 3);
    assert!(log.default_params > 0);
    assert!(
        log.info
            .iter()
            .any(|(k, v)| k == "ver_hw" && v == "PX4_SITL")
    );
}

const CONFIG: &str = r#"
[data]
time_column = "time_s"
sample_time = 0.1
use_when = "airspeed.true_airspeed_m_s > -100"

[[sensors]]
name = "az"
source = "sensor_combined.accelerometer_m_s2[2]"
unit = "m/s2"

[[sensors]]
name = "q0"
source = "vehicle_attitude.q[0]"
resample = "hold"
max_gap_s = 0.5

[[sensors]]
name = "battery_mv"
source = "battery_status:1.voltage_v"
scale = 1000.0
max_gap_s = 0.5

[[inputs]]
name = "roll_cmd"
source = "actuator_controls_0.control[0]"
"#;

fn config(text: &str) -> Config {
    Config::parse(text, Path::new("ulog.toml")).unwrap()
}

#[test]
fn a_flight_is_resampled_from_the_topics() {
    let Some(dir) = ulog_dir() else { return };
    let path = dir.join("sample_log_small.ulg");
    let f = read_flight(&path, &config(CONFIG)).unwrap();
    // The grid starts at the earliest first sample (airspeed, read for the rule: 20319245 µs) and
    // steps by 0.1 s up to the last sample of any signal (26825730 µs, actuator_controls_0).
    assert_eq!(f.time[0], 20.319245);
    assert_eq!(f.rows(), 66);
    assert!((f.time[65] - (20.319245 + 6.5)).abs() < 1e-9);
    // Before sensor_combined starts (20.326716 s) the row is missing.
    assert!(f.missing[0] && !f.used[0]);
    // battery_status:1 runs from 20.630671 s to 26.630309 s: rows 0–3 (and row 0 for
    // sensor_combined) and 64–65 are outside its range, so missing; all others are used.
    let missing: Vec<usize> = (0..f.rows()).filter(|&k| f.missing[k]).collect();
    assert_eq!(missing, vec![0, 1, 2, 3, 64, 65], "{}", f.summary());
    assert_eq!(f.used_rows(), 60);
    // A used row holds the scaled battery voltage (V × 1000) and the resampled attitude.
    let k = f.used_indices().next().unwrap();
    let [az, q0, mv] = f.x_row(k) else { panic!() };
    assert!(
        (-11.0..-8.0).contains(az) && (0.9..=1.0).contains(q0),
        "{az} {q0}"
    );
    assert!((40_000.0..55_000.0).contains(mv), "{mv}");
    // Linear interpolation: a grid row between two sensor_combined samples lies between them.
    let log = ULog::read(&path).unwrap();
    let s = log.series("sensor_combined.accelerometer_m_s2[2]").unwrap();
    let t = f.time[10];
    let i = s.time.iter().rposition(|&x| x <= t).unwrap();
    let w = (t - s.time[i]) / (s.time[i + 1] - s.time[i]);
    let expected = s.values[i] + w * (s.values[i + 1] - s.values[i]);
    assert!((f.x_row(10)[0] - expected).abs() < 1e-12);
}

#[test]
fn bad_sources_are_named() {
    let Some(dir) = ulog_dir() else { return };
    let path = dir.join("sample_log_small.ulg");
    let err = |from: &str, to: &str| match read_flight(&path, &config(&CONFIG.replace(from, to)))
        .unwrap_err()
    {
        Error::Data {
            path: p,
            column: Some(source),
            kind,
            ..
        } if p == path && source.contains(to) => kind,
        other => panic!("not an error of the source `{to}`: {other:?}"),
    };
    let not_found = |kind: DataErrorKind| match kind {
        DataErrorKind::SourceNotFound { detail } => detail,
        other => panic!("not a missing source: {other:?}"),
    };
    let detail = not_found(err("vehicle_attitude.q[0]", "vehicle_atitude.q[0]"));
    assert!(
        detail.contains("no data for topic `vehicle_atitude`"),
        "{detail}"
    );
    let detail = not_found(err("vehicle_attitude.q[0]", "vehicle_attitude.q[7]"));
    assert!(
        detail.contains("has no field `q[7]`") && detail.contains("q[3]"),
        "{detail}"
    );
    let detail = not_found(err("battery_status:1", "battery_status:4"));
    assert!(
        detail.contains("has no multi-id 4; it has 0, 1"),
        "{detail}"
    );
    let kind = err("vehicle_attitude.q[0]", "vehicle_attitude");
    assert!(matches!(kind, DataErrorKind::BadSource { .. }), "{kind:?}");
    // The message quotes the source and the form sources take.
    let msg = read_flight(
        &path,
        &config(&CONFIG.replace("vehicle_attitude.q[0]", "vehicle_attitude")),
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("source `vehicle_attitude` is not of the form `topic.field`"),
        "{msg}"
    );
}

/// Random truncations and bit flips of a real log never panic; errors name the file.
#[test]
fn truncated_and_corrupted_logs_error_cleanly() {
    let Some(dir) = ulog_dir() else { return };
    let bytes = std::fs::read(dir.join("sample_appended_multiple.ulg")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("broken.ulg");
    let read = |data: &[u8]| {
        std::fs::write(&path, data).unwrap();
        ULog::read(&path)
    };
    let names_the_file = |e: &Error| matches!(e, Error::Data { path: p, .. } if *p == path);
    // Cut in the header or the definitions: an error naming the file.
    for cut in [0, 5, 15, 16, 100, 2000] {
        let e = read(&bytes[..cut]).unwrap_err();
        assert!(names_the_file(&e), "{e:?}");
    }
    // Cut in the data section (before the appended sections, or in the middle of a message of
    // a log without them): the complete messages before the cut, marked as truncated.
    let n = |l: &ULog| l.topics.iter().map(|t| t.len()).sum::<usize>();
    let full = ULog::read(&dir.join("sample_appended_multiple.ulg")).unwrap();
    let log = read(&bytes[..300_000]).unwrap();
    assert!(log.completeness.is_incomplete());
    assert!(n(&log) > 0 && n(&log) < n(&full));
    let small = std::fs::read(dir.join("sample_log_small.ulg")).unwrap();
    let log = read(&small[..500_001]).unwrap();
    assert!(log.completeness.is_incomplete(), "{:?}", log.completeness);

    let mut noise = Noise::new(7);
    let mut pick = |n: usize| ((noise.next() + 0.5) * n as f64) as usize % n;
    for _ in 0..40 {
        let cut = pick(bytes.len());
        if let Err(e) = read(&bytes[..cut]) {
            assert!(names_the_file(&e), "{e:?}");
        }
        let mut flipped = bytes.clone();
        for j in 0..4 {
            // Half of the flips in the definitions section, where they change the formats.
            let k = if j % 2 == 0 {
                pick(30_000)
            } else {
                pick(flipped.len())
            };
            flipped[k] ^= 1 << (k % 8);
        }
        match read(&flipped) {
            Err(e) => assert!(names_the_file(&e), "{e:?}"),
            Ok(log) => {
                // A readable log either ended cleanly or says why not; a source read from a log
                // with a malformed record is an error.
                if let px4_ulog::stream_parser::model::Completeness::MalformedRecord(_) =
                    log.completeness
                {
                    let e = log.series("sensor_combined.gyro_rad[0]").unwrap_err();
                    assert!(
                        matches!(&e, Error::Data { path: p, kind: DataErrorKind::Unreadable { detail }, .. }
                            if *p == path && detail.contains("damaged message")),
                        "{e:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn inspect_lists_topics_fields_types_and_counts() {
    let Some(dir) = ulog_dir() else { return };
    let text = aerofdi::data::inspect::inspect(&dir.join("sample_log_small.ulg")).unwrap();
    assert!(text.contains("70 topics"), "{text}");
    assert!(text.contains("dropouts: 1 (30 ms in total)"), "{text}");
    assert!(text.contains("parameters: 980 initial"), "{text}");
    assert!(text.contains("ver_hw: CUBEPILOT_CUBEORANGE"), "{text}");
    assert!(
        text.contains("battery_status:1  (multi-id 1): 21 messages"),
        "{text}"
    );
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("true_airspeed_m_s "))
        .unwrap();
    assert!(
        line.contains("float") && line.contains("first -2.4071693420410156"),
        "{line}"
    );
}

/// `examples/px4-sample.toml` (the ULog example of docs/log-formats.md) reads the small log.
#[test]
fn the_px4_example_configuration_reads_the_sample_log() {
    let Some(dir) = ulog_dir() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/px4-sample.toml");
    let config = Config::read(&path).unwrap();
    let f = read_flight(&dir.join("sample_log_small.ulg"), &config).unwrap();
    assert_eq!((f.rows(), f.n_x, f.n_u), (66, 3, 2));
    assert_eq!(f.missing_rows(), 1);
    // The rule holds from row 4 (batt_v's first sample) to 63 (its last) where tas > -3; tas dips
    // below -3 m/s at rows 5, 17–26, 40–41 and 56–58. Bridging (< 0.5 s) joins 4–16 and 27–63;
    // 4–16 lasts 1.3 s < min_duration_s = 2 and is dropped.
    assert_eq!(
        f.used_indices().collect::<Vec<_>>(),
        (27..=63).collect::<Vec<_>>()
    );
    let signals = aerofdi::data::read_signals(&dir.join("sample_log_small.ulg"), &config).unwrap();
    assert_eq!(
        signals.names,
        ["tas", "az", "q0", "roll_cmd", "throttle", "batt_v"]
    );
}
