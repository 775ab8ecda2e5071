//! The campaign's CSV files (`offline.csv`, `online.csv`, `endtoend.csv`, `false_alarms.csv`,
//! `traces.csv`, `min_amplitude.csv`, `table1.csv`), written through `csv::Writer`.

use std::path::{Path, PathBuf};

use aerofdi_core::Method;

use crate::error::{Error, Result};
use crate::evaluate::Evaluation;

/// `f64` formatted for the CSV files: shortest round-trip text, deterministic.
fn num(v: f64) -> String {
    format!("{v}")
}

/// An optional number: empty when absent.
fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// A CSV table with `header` and `rows`, `\n`-terminated, fields quoted only where needed.
fn table(header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing into a `Vec` cannot fail (the only errors of `csv::Writer` are those of the
    // underlying writer), and every record has the header's length by construction below.
    writer
        .write_record(header)
        .expect("writing to a Vec cannot fail");
    for row in rows {
        writer
            .write_record(&row)
            .expect("writing to a Vec cannot fail");
    }
    let bytes = writer
        .into_inner()
        .expect("flushing into a Vec cannot fail");
    // The fields are `String`s and the writer adds only ASCII quotes, commas and newlines.
    String::from_utf8(bytes).expect("CSV of UTF-8 fields is UTF-8")
}

impl Evaluation {
    /// `offline.csv`: `method,sensor,amplitude,fip_percent,rfre_percent`.
    pub fn offline_csv(&self) -> String {
        table(
            &[
                "method",
                "sensor",
                "amplitude",
                "fip_percent",
                "rfre_percent",
            ],
            self.offline.iter().map(|p| {
                vec![
                    p.method.to_string(),
                    self.sensor_name(p.sensor).to_string(),
                    num(p.amplitude),
                    num(p.fip_percent()),
                    opt(p.rfre_percent()),
                ]
            }),
        )
    }

    /// `online.csv`: `method,sensor,amplitude,mean_delay_s,isolated_percent,wrong_percent`.
    pub fn online_csv(&self) -> Option<String> {
        let points = self.online.as_ref()?;
        Some(table(
            &[
                "method",
                "sensor",
                "amplitude",
                "mean_delay_s",
                "isolated_percent",
                "wrong_percent",
            ],
            points.iter().map(|p| {
                vec![
                    p.method.to_string(),
                    self.sensor_name(p.sensor).to_string(),
                    num(p.amplitude),
                    opt(p.mean_delay_s()),
                    num(p.isolated_percent()),
                    num(p.wrong_percent()),
                ]
            }),
        ))
    }

    /// `endtoend.csv`: `method,sensor,amplitude,onsets,correct_percent,wrong_percent,
    /// missed_percent,mean_detection_delay_s,mean_delay_s` (delays empty when none).
    pub fn endtoend_csv(&self) -> Option<String> {
        let points = self.endtoend.as_ref()?;
        Some(table(
            &[
                "method",
                "sensor",
                "amplitude",
                "onsets",
                "correct_percent",
                "wrong_percent",
                "missed_percent",
                "mean_detection_delay_s",
                "mean_delay_s",
            ],
            points.iter().map(|p| {
                vec![
                    p.method.to_string(),
                    self.sensor_name(p.sensor).to_string(),
                    num(p.amplitude),
                    p.onsets.to_string(),
                    num(p.correct_percent()),
                    num(p.wrong_percent()),
                    num(p.missed_percent()),
                    opt(p.mean_detection_delay_s()),
                    opt(p.mean_delay_s()),
                ]
            }),
        ))
    }

    /// `false_alarms.csv`: `method,flight_hours,detections,declarations,declarations_per_hour`.
    pub fn false_alarms_csv(&self) -> Option<String> {
        let rows = self.false_alarms.as_ref()?;
        Some(table(
            &[
                "method",
                "flight_hours",
                "detections",
                "declarations",
                "declarations_per_hour",
            ],
            rows.iter().map(|r| {
                vec![
                    r.method.to_string(),
                    num(r.flight_hours),
                    r.detections.to_string(),
                    r.declarations.to_string(),
                    num(r.declarations_per_hour()),
                ]
            }),
        ))
    }

    /// `traces.csv`: `method,sensor,amplitude,onset_time_s,time_s,belief` (time since the onset).
    pub fn traces_csv(&self) -> String {
        table(
            &[
                "method",
                "sensor",
                "amplitude",
                "onset_time_s",
                "time_s",
                "belief",
            ],
            self.traces.iter().flat_map(|t| {
                t.points.iter().map(move |&(time, belief)| {
                    vec![
                        t.method.to_string(),
                        self.sensor_name(t.sensor).to_string(),
                        num(t.amplitude),
                        num(t.onset_time),
                        num(time),
                        num(belief),
                    ]
                })
            }),
        )
    }

    /// `min_amplitude.csv`: `sensor,method,level_percent,negative,positive` (empty: never).
    pub fn min_amplitude_csv(&self, level: f64) -> String {
        table(
            &["sensor", "method", "level_percent", "negative", "positive"],
            self.min_amplitudes(level)
                .into_iter()
                .map(|(i, method, neg, pos)| {
                    vec![
                        self.sensor_name(i).to_string(),
                        method.to_string(),
                        num(level),
                        opt(neg.map(|a| -a)),
                        opt(pos),
                    ]
                }),
        )
    }

    /// `table1.csv`: `method,model_storage_f64,state_f64,ns_per_sample` (empty without timing).
    pub fn table1_csv(&self) -> String {
        table(
            &["method", "model_storage_f64", "state_f64", "ns_per_sample"],
            Method::ALL.into_iter().map(|method| {
                let ns = self
                    .timings
                    .as_ref()
                    .map(|t| format!("{:.1}", t.per_sample_ns[method.index()]));
                vec![
                    method.to_string(),
                    self.storage.0.to_string(),
                    self.storage.1.to_string(),
                    ns.unwrap_or_default(),
                ]
            }),
        )
    }

    /// Writes the CSV files into `dir` (created if needed) and returns their paths.
    pub fn write_csv(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let mut files = vec![
            ("offline.csv", Some(self.offline_csv())),
            ("online.csv", self.online_csv()),
            ("endtoend.csv", self.endtoend_csv()),
            ("false_alarms.csv", self.false_alarms_csv()),
            ("min_amplitude.csv", Some(self.min_amplitude_csv(80.0))),
            ("table1.csv", Some(self.table1_csv())),
        ];
        if self.online.is_some() {
            files.push(("traces.csv", Some(self.traces_csv())));
        }
        let mut written = Vec::new();
        for (name, text) in files {
            if let Some(text) = text {
                let path = dir.join(name);
                std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
                written.push(path);
            }
        }
        Ok(written)
    }
}
