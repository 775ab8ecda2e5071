//! ArduPilot DataFlash logs built here with the FMT mechanism, read back; corrupted ones error.

use crate::common;

use std::path::Path;

use aerofdi::data::dataflash::DataFlash;
use aerofdi::data::read_flight;
use aerofdi::error::DataErrorKind;
use aerofdi::{Config, Error};
use common::Noise;

const HEAD: [u8; 2] = [0xA3, 0x95];

/// Text padded with NULs to `n` bytes.
fn text(s: &str, n: usize) -> Vec<u8> {
    let mut b = s.as_bytes().to_vec();
    b.resize(n, 0);
    b
}

/// An FMT message defining `type_id` as `name` with `format` letters and comma-separated labels.
fn fmt(type_id: u8, name: &str, format: &str, labels: &str, length: u8) -> Vec<u8> {
    let mut m = HEAD.to_vec();
    m.push(128);
    m.push(type_id);
    m.push(length);
    m.extend(text(name, 4));
    m.extend(text(format, 16));
    m.extend(text(labels, 64));
    m
}

fn message(type_id: u8, payload: &[u8]) -> Vec<u8> {
    let mut m = HEAD.to_vec();
    m.push(type_id);
    m.extend_from_slice(payload);
    m
}

/// IMU (two instances, uneven times) and ARSP (scaled `c` temperature, `L` latitude).
fn log() -> Vec<u8> {
    let mut b = fmt(128, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns", 89);
    // IMU: TimeUS Q, I B, GyrX f, AccZ f → 3 + 8 + 1 + 4 + 4 = 20 bytes.
    b.extend(fmt(129, "IMU", "QBff", "TimeUS,I,GyrX,AccZ", 20));
    // ARSP: TimeUS Q, Airspeed f, Temp c, Lat L → 3 + 8 + 4 + 2 + 4 = 21 bytes.
    b.extend(fmt(130, "ARSP", "QfcL", "TimeUS,Airspeed,Temp,Lat", 21));
    let imu = |t: u64, i: u8, gyr: f32, acc: f32| {
        let mut p = t.to_le_bytes().to_vec();
        p.push(i);
        p.extend(gyr.to_le_bytes());
        p.extend(acc.to_le_bytes());
        message(129, &p)
    };
    let arsp = |t: u64, v: f32| {
        let mut p = t.to_le_bytes().to_vec();
        p.extend(v.to_le_bytes());
        p.extend(2512i16.to_le_bytes());
        p.extend(523_456_789i32.to_le_bytes());
        message(130, &p)
    };
    // IMU[0] at uneven times, gyro = t in s; IMU[1] = −t. ARSP at 1 Hz, 10 + t.
    for (k, t_us) in [
        0u64, 40_000, 100_000, 230_000, 300_000, 410_000, 500_000, 600_000,
    ]
    .iter()
    .enumerate()
    {
        let t = *t_us as f32 * 1e-6;
        b.extend(imu(1_000_000 + t_us, 0, t, -9.8));
        b.extend(imu(1_000_000 + t_us + 5, 1, -t, -9.7));
        if k % 4 == 0 {
            b.extend(arsp(1_000_000 + t_us, 10.0 + t));
        }
    }
    b
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn messages_fields_instances_and_scaled_types_read_back() {
    let log = DataFlash::parse(&log(), Path::new("t.bin")).unwrap();
    assert_eq!(log.skipped_bytes, 0);
    assert!(!log.truncated);
    let counts = log.counts();
    assert_eq!(counts["IMU"], 16);
    assert_eq!(counts["ARSP"], 2);
    assert_eq!(counts["FMT"], 3);
    let s = log.series("IMU[1].GyrX").unwrap();
    assert_eq!(s.time.len(), 8);
    assert_eq!(s.time[1], 1.040005);
    assert_eq!(s.values[1], -0.04f32 as f64);
    let all = log.series("IMU.AccZ").unwrap();
    assert_eq!(all.values.len(), 16);
    let arsp = log.message("ARSP").unwrap();
    // `c` is centi-units, `L` is 1e-7 degrees, as in pymavlink.
    assert!((arsp.values(2)[0] - 25.12).abs() < 1e-12);
    assert!((arsp.values(3)[0] - 52.3456789).abs() < 1e-12);
    assert_eq!(arsp.text(0, 1), "1300000");
}

const CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.05
use_when = "ARSP.Airspeed > 10.17"
[[sensors]]
name = "p0"
source = "IMU[0].GyrX"
[[sensors]]
name = "p1"
source = "IMU[1].GyrX"
scale = -2.0
offset = 1.0
[[inputs]]
name = "tas"
source = "ARSP.Airspeed"
resample = "hold"
"#;

#[test]
fn a_flight_is_resampled_from_the_messages() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "f.bin", &log());
    let config = Config::parse(CONFIG, Path::new("df.toml")).unwrap();
    let f = read_flight(&path, &config).unwrap();
    // Grid from 1.0 s (first IMU[0]) to 1.600005 s (last IMU[1]) by 0.05 s: 13 rows.
    assert_eq!(f.rows(), 13);
    // IMU[0] gyro = t − 1 interpolated linearly on its uneven times.
    for k in 0..f.rows() {
        let t = f.time[k] - 1.0;
        assert!(
            (f.x_row(k)[0] - t).abs() < 1e-6,
            "row {k}: {}",
            f.x_row(k)[0]
        );
    }
    // IMU[1] starts 5 µs later: row 0 is missing; later rows are −2·(−t) + 1.
    assert!(f.missing[0] && f.x_row(0)[1].is_nan());
    assert!((f.x_row(4)[1] - (2.0 * 0.2 + 1.0)).abs() < 1e-4);
    // The rule column names no signal, so it is read raw with linear resampling (ARSP: 10 at
    // 1.0 s, 10.3 at 1.3 s, its last sample): > 10.17 at 1.2, 1.25 and 1.3 s.
    let used: Vec<usize> = f.used_indices().collect();
    assert_eq!(used, vec![4, 5, 6]);
    // The input `tas` holds the latest ARSP sample.
    assert_eq!(f.u_row(5)[0], 10.0);
    assert_eq!(f.u_row(6)[0], (10.0f32 + 0.3) as f64);
}

#[test]
fn garbage_between_messages_is_skipped_and_counted() {
    let mut bytes = log();
    let at = 89 * 3 + 20 * 2; // after the FMTs and two IMU messages
    bytes.splice(at..at, [0x00, 0xA3, 0x11, 0x95, 0x42]);
    let log = DataFlash::parse(&bytes, Path::new("g.bin")).unwrap();
    assert_eq!(log.skipped_bytes, 5);
    assert_eq!(log.counts()["IMU"], 16);
}

#[test]
fn a_truncated_last_message_is_dropped() {
    let bytes = log();
    let log = DataFlash::parse(&bytes[..bytes.len() - 4], Path::new("t.bin")).unwrap();
    assert!(log.truncated);
    assert_eq!(log.counts()["IMU"], 15);
}

/// The reader's account of why `bytes` are not a readable log, checking that it names the file.
fn error_of(bytes: &[u8]) -> String {
    match DataFlash::parse(bytes, Path::new("bad.bin")).unwrap_err() {
        Error::Data {
            path,
            kind: DataErrorKind::Unreadable { detail },
            ..
        } if path == Path::new("bad.bin") => detail,
        other => panic!("not an unreadable-log error: {other:?}"),
    }
}

#[test]
fn corrupted_definitions_are_errors_naming_the_message() {
    let good = log();
    let imu_fmt = 89 + 3; // payload of the second FMT
    // An unknown type letter.
    let mut b = good.clone();
    b[imu_fmt + 2 + 4 + 1] = b'X';
    let msg = error_of(&b);
    assert!(
        msg.contains("`IMU`") && msg.contains("unknown field type `X`"),
        "{msg}"
    );
    // A length that does not match the letters.
    let mut b = good.clone();
    b[imu_fmt + 1] = 21;
    let msg = error_of(&b);
    assert!(msg.contains("length 21 does not match"), "{msg}");
    // Labels that do not match.
    let mut b = good.clone();
    let labels = imu_fmt + 2 + 4 + 16;
    b[labels..labels + 64].copy_from_slice(&text("TimeUS,I,GyrX", 64));
    let msg = error_of(&b);
    assert!(msg.contains("3 labels for 4 field types"), "{msg}");
    // Not a DataFlash log at all.
    let msg = error_of(b"ULog\x01\x12\x35");
    assert!(msg.contains("not a DataFlash log"), "{msg}");
}

#[test]
fn bad_sources_are_named() {
    let log = DataFlash::parse(&log(), Path::new("s.bin")).unwrap();
    let kind = |s: &str| match log.series(s).unwrap_err() {
        Error::Data {
            path,
            column: Some(source),
            kind,
            ..
        } if path == Path::new("s.bin") && source == s => kind,
        other => panic!("not an error of the source `{s}`: {other:?}"),
    };
    let e = |s: &str| match kind(s) {
        DataErrorKind::SourceNotFound { detail } => detail,
        other => panic!("not a missing source: {other:?}"),
    };
    assert!(e("GPS.Lat").contains("no message `GPS`"));
    assert!(e("IMU.GyrZ").contains("no field `GyrZ`; its fields are: TimeUS, I, GyrX, AccZ"));
    assert!(e("IMU[3].GyrX").contains("no messages of instance 3"));
    assert!(e("ARSP[0].Airspeed").contains("no instance field"));
    assert!(matches!(kind("IMU"), DataErrorKind::BadSource { .. }));
    let msg = log.series("IMU").unwrap_err().to_string();
    assert!(
        msg.contains("source `IMU` is not of the form `MSG.Field`"),
        "{msg}"
    );
}

/// Random truncations and bit flips never panic.
#[test]
fn random_damage_never_panics() {
    let good = log();
    let mut noise = Noise::new(11);
    let mut pick = |n: usize| ((noise.next() + 0.5) * n as f64) as usize % n.max(1);
    for _ in 0..500 {
        let mut b = good[..pick(good.len() + 1)].to_vec();
        for _ in 0..pick(4) {
            if !b.is_empty() {
                let k = pick(b.len());
                b[k] ^= 1 << pick(8);
            }
        }
        if let Ok(log) = DataFlash::parse(&b, Path::new("r.bin")) {
            for m in &log.messages {
                for k in 0..m.labels.len() {
                    let _ = m.values(k);
                    if !m.is_empty() {
                        let _ = m.text(k, 0);
                    }
                }
            }
            let _ = log.series("IMU[0].GyrX");
        }
    }
}

/// A flight whose `GAP` message stops for 5 s: those grid rows are missing, excluded from the
/// fit and counted; the model equals a fit on the flight with those rows removed.
#[test]
fn missing_samples_are_excluded_from_fitting_and_counted() {
    let mut b = fmt(128, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns", 89);
    b.extend(fmt(131, "SIG", "Qfff", "TimeUS,A,B,U", 23));
    b.extend(fmt(132, "GAP", "Qf", "TimeUS,D", 15));
    let mut noise = Noise::new(3);
    for k in 0..600u64 {
        let t = k * 100_000 + 3_000 * (k % 3); // uneven: 0, 3, 6 ms late
        let u = noise.next() as f32;
        let a = u + 0.1 * noise.next() as f32;
        let bb = 2.0 * a - u + 0.1 * noise.next() as f32;
        let mut p = t.to_le_bytes().to_vec();
        for v in [a, bb, u] {
            p.extend(v.to_le_bytes());
        }
        b.extend(message(131, &p));
        if !(200..250).contains(&k) {
            let mut p = t.to_le_bytes().to_vec();
            p.extend((a - bb + 0.1 * noise.next() as f32).to_le_bytes());
            b.extend(message(132, &p));
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "gap.bin", &b);
    let config = Config::parse(
        r#"
[data]
time_column = "t"
sample_time = 0.1
[[sensors]]
name = "a"
source = "SIG.A"
[[sensors]]
name = "b"
source = "SIG.B"
[[sensors]]
name = "d"
source = "GAP.D"
max_gap_s = 0.5
[[inputs]]
name = "u"
source = "SIG.U"
"#,
        Path::new("gap.toml"),
    )
    .unwrap();
    let f = read_flight(&path, &config).unwrap();
    assert_eq!(f.rows(), 600);
    // GAP's samples around the hole, at 19.903 s and 25.003 s, are 5.1 s apart: the grid rows
    // from 20.0 s to 25.0 s (200–250) are missing.
    let missing: Vec<usize> = (0..f.rows()).filter(|&k| f.missing[k]).collect();
    assert_eq!(missing, (200..=250).collect::<Vec<_>>());
    assert_eq!((f.missing_rows(), f.used_rows()), (51, 549));
    assert!(
        f.summary()
            .contains("600 rows, 549 used, 51 with a missing")
    );
    let model = aerofdi::fit(&config, std::slice::from_ref(&f), &[]).unwrap();
    assert_eq!(model.training_files[0].used_rows, 549);
    assert!(
        model
            .residual_covariance
            .iter()
            .flatten()
            .all(|v| v.is_finite())
    );
    // The same fit on the flight with the missing rows cut out.
    let keep: Vec<usize> = f.used_indices().collect();
    let cut = aerofdi::Flight {
        path: f.path.clone(),
        time: keep.iter().map(|&k| f.time[k]).collect(),
        x: keep.iter().flat_map(|&k| f.x_row(k).to_vec()).collect(),
        u: keep.iter().flat_map(|&k| f.u_row(k).to_vec()).collect(),
        used: vec![true; keep.len()],
        missing: vec![false; keep.len()],
        n_x: f.n_x,
        n_u: f.n_u,
    };
    let mut again = aerofdi::fit(&config, &[cut], &[]).unwrap();
    again.training_files[0].rows = 600;
    assert_eq!(model, again);
}

#[test]
fn inspect_lists_messages_fields_and_counts() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "i.bin", &log());
    let text = aerofdi::data::inspect::inspect(&path).unwrap();
    assert!(text.contains("3 message types, 0 bytes skipped"), "{text}");
    assert!(text.contains("IMU (type 129): 16 messages"), "{text}");
    assert!(
        text.contains("ARSP (type 130): 2 messages, 3.3 Hz"),
        "{text}"
    );
    assert!(
        text.contains("Temp                 c  first 25.12"),
        "{text}"
    );
}
