//! PX4 ULog files (`.ulg`), read with PX4's own `px4-ulog` crate, which follows the format's
//! definitions, multi-id subscriptions, nested and padded types, appended data sections (crash
//! dumps) and tagged logging, and stops at a broken record instead of guessing.
//!
//! A signal's source is `topic.field` or `topic:multi_id.field`, with the flattened field names
//! that pyulog and `aerofdi inspect` print: `accelerometer_m_s2[0]`, `esc[3].esc_rpm`. Its time
//! is the topic's `timestamp` field (µs, converted to seconds). A log cut off in the middle of
//! its last record (power loss) is read up to it; a malformed record is an error, since
//! everything after it would be silently lost.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use px4_ulog::stream_parser::file_reader::{
    Message, SimpleCallbackResult, read_file_with_simple_callback,
};
use px4_ulog::stream_parser::model::Completeness;
use px4_ulog::stream_parser::model::FlattenedFieldType as Kind;
use px4_ulog::stream_parser::model::{ParameterDefaultMessage, ParameterMessage};

use crate::data::resample::sort_samples;
use crate::data::source::{LogSource, Samples, series_of};
use crate::data::{Plan, Series, unreadable};
use crate::error::{DataErrorKind, Error, Result};

/// The 7 bytes every ULog file starts with (then the version byte and the start time).
const MAGIC: [u8; 7] = [0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35];

/// A whole ULog file in memory: topics with their raw records, info, parameters, dropouts.
#[derive(Debug, Clone)]
pub struct ULog {
    pub path: PathBuf,
    /// Format version from the header.
    pub version: u8,
    /// Start of logging, µs (header).
    pub start_us: u64,
    /// Topics with at least one data message, sorted by name and multi-id.
    pub topics: Vec<Topic>,
    /// Information messages (`I`), key and printable value, in file order.
    pub info: Vec<(String, String)>,
    /// Multi-information keys (`M`) with their number of parts.
    pub multi_info: Vec<(String, usize)>,
    /// Initial parameters (definitions section), name and value.
    pub params: Vec<(String, f64)>,
    /// Parameter changes during logging.
    pub param_changes: usize,
    /// Default-parameter messages (`Q`).
    pub default_params: usize,
    /// Logged strings (`L`) and tagged logged strings (`C`).
    pub logged: usize,
    pub tagged: usize,
    /// Dropouts: timestamp of the data message just before it (µs) and duration (ms). (pyulog
    /// gives the largest timestamp seen so far instead, which need not be near the dropout.)
    pub dropouts: Vec<(u64, u16)>,
    /// Whether the data section ended cleanly, was cut off or hit a malformed record.
    pub completeness: Completeness,
}

/// One subscription (topic and multi-id) and its data messages.
#[derive(Debug, Clone)]
pub struct Topic {
    pub name: String,
    pub multi_id: u8,
    /// Flattened fields (padding excluded), in format order.
    pub fields: Vec<Field>,
    /// `timestamp` of each message, µs; empty when the format has none.
    pub timestamps: Vec<u64>,
    /// Raw messages, `record_len` bytes each (including the 2-byte msg_id).
    records: Vec<u8>,
    record_len: usize,
}

/// A flattened field: name, scalar type and byte offset in a record.
#[derive(Debug, Clone)]
pub struct Field {
    pub name: String,
    pub kind: Kind,
    offset: usize,
}

impl Field {
    /// The C type name of the field, as in the format definition.
    pub fn type_name(&self) -> &'static str {
        match self.kind {
            Kind::Int8 => "int8_t",
            Kind::UInt8 => "uint8_t",
            Kind::Int16 => "int16_t",
            Kind::UInt16 => "uint16_t",
            Kind::Int32 => "int32_t",
            Kind::UInt32 => "uint32_t",
            Kind::Int64 => "int64_t",
            Kind::UInt64 => "uint64_t",
            Kind::Float => "float",
            Kind::Double => "double",
            Kind::Bool => "bool",
            Kind::Char => "char",
        }
    }

    fn size(&self) -> usize {
        match self.kind {
            Kind::Int8 | Kind::UInt8 | Kind::Bool | Kind::Char => 1,
            Kind::Int16 | Kind::UInt16 => 2,
            Kind::Int32 | Kind::UInt32 | Kind::Float => 4,
            Kind::Int64 | Kind::UInt64 | Kind::Double => 8,
        }
    }

    /// The field's value in `record`, as f64; `None` when the record is too short.
    fn decode(&self, record: &[u8]) -> Option<f64> {
        let b = record.get(self.offset..self.offset + self.size())?;
        let a = |n: usize| -> [u8; 8] {
            let mut out = [0u8; 8];
            out[..n].copy_from_slice(&b[..n]);
            out
        };
        Some(match self.kind {
            Kind::Int8 => b[0] as i8 as f64,
            Kind::UInt8 | Kind::Bool | Kind::Char => b[0] as f64,
            Kind::Int16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Kind::UInt16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Kind::Int32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Kind::UInt32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Kind::Float => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Kind::Int64 => i64::from_le_bytes(a(8)) as f64,
            Kind::UInt64 => u64::from_le_bytes(a(8)) as f64,
            Kind::Double => f64::from_le_bytes(a(8)),
        })
    }
}

impl Topic {
    /// Number of data messages.
    pub fn len(&self) -> usize {
        self.records.len().checked_div(self.record_len).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `name` or `name:multi_id` (multi-id 0 is the default).
    pub fn label(&self) -> String {
        if self.multi_id == 0 {
            self.name.clone()
        } else {
            format!("{}:{}", self.name, self.multi_id)
        }
    }

    /// Values of field `k` in all messages.
    pub fn values(&self, k: usize) -> Vec<f64> {
        let field = &self.fields[k];
        self.records
            .chunks_exact(self.record_len.max(1))
            .map(|r| field.decode(r).unwrap_or(f64::NAN))
            .collect()
    }

    /// Value of field `k` in the first message.
    pub fn first_value(&self, k: usize) -> Option<f64> {
        self.fields[k].decode(self.records.get(..self.record_len)?)
    }

    /// Index of the field called `name`.
    pub fn field(&self, name: &str) -> Option<usize> {
        self.fields.iter().position(|f| f.name == name)
    }
}

impl ULog {
    /// Reads a whole ULog file. Errors name the file: not a ULog file, a broken header or
    /// definitions section, an unreadable file.
    pub fn read(path: &Path) -> Result<ULog> {
        let err = |message: String| unreadable(path, message);
        // Header (16 bytes) and the flag-bits message that follows it (3 + 40 bytes).
        let mut header = [0u8; 59];
        let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let got = read_up_to(&mut file, &mut header).map_err(|e| Error::io(path, e))?;
        let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        if got < 16 || header[..7] != MAGIC {
            return Err(err(format!(
                "not a ULog file: it does not start with the 16-byte ULog header ({got} bytes \
                 read)"
            )));
        }
        let version = header[7];
        let start_us = u64::from_le_bytes([
            header[8], header[9], header[10], header[11], header[12], header[13], header[14],
            header[15],
        ]);
        check_message_sizes(path).map_err(err)?;
        let text_path = path
            .to_str()
            .ok_or_else(|| err("the ULog reader needs a path that is valid UTF-8".into()))?;

        let mut log = ULog {
            path: path.to_path_buf(),
            version,
            start_us,
            topics: Vec::new(),
            info: Vec::new(),
            multi_info: Vec::new(),
            params: Vec::new(),
            param_changes: 0,
            default_params: 0,
            logged: 0,
            tagged: 0,
            dropouts: Vec::new(),
            completeness: Completeness::Complete,
        };
        let mut index: HashMap<(String, u8), usize> = HashMap::new();
        // msg_id → topic index, re-checked by name since a msg_id can be reused after removal.
        let mut by_id: Vec<Option<usize>> = Vec::new();
        let mut last_timestamp = 0u64;
        let mut data_messages = 0usize;
        let mut problem: Option<String> = None;
        let mut callback = |message: &Message| {
            match message {
                Message::Data(d) => {
                    let format = d.flattened_format;
                    let id = d.msg_id as usize;
                    let multi = d.multi_id.value();
                    let cached = by_id.get(id).copied().flatten().filter(|&k| {
                        let t: &Topic = &log.topics[k];
                        t.multi_id == multi && t.name == format.message_name
                    });
                    let k = match cached {
                        Some(k) => k,
                        None => {
                            let key = (format.message_name.clone(), multi);
                            let k = *index.entry(key).or_insert_with(|| {
                                log.topics.push(new_topic(format, multi, d.data.len()));
                                log.topics.len() - 1
                            });
                            if by_id.len() <= id {
                                by_id.resize(id + 1, None);
                            }
                            by_id[id] = Some(k);
                            k
                        }
                    };
                    let topic = &mut log.topics[k];
                    if d.data.len() != topic.record_len {
                        problem.get_or_insert_with(|| {
                            format!(
                                "topic `{}`: a message of {} bytes where the format has {}",
                                topic.label(),
                                d.data.len(),
                                topic.record_len
                            )
                        });
                        return SimpleCallbackResult::Stop;
                    }
                    if let Some(ts) = &format.timestamp_field {
                        let t = ts.parse_timestamp(d.data);
                        topic.timestamps.push(t);
                        last_timestamp = t;
                    }
                    topic.records.extend_from_slice(d.data);
                    data_messages += 1;
                }
                Message::InfoMessage(m) => log
                    .info
                    .push((m.key.to_string(), info_value(m.type_str, m.value))),
                Message::MultiInfoMessage(m) => {
                    match log.multi_info.iter_mut().find(|(k, _)| k == m.key) {
                        Some((_, n)) => *n += 1,
                        None => log.multi_info.push((m.key.to_string(), 1)),
                    }
                }
                Message::ParameterMessage(p) => {
                    let (name, value, stage) = match p {
                        ParameterMessage::Float(n, v, s) => (*n, *v as f64, s),
                        ParameterMessage::Int32(n, v, s) => (*n, *v as f64, s),
                    };
                    if matches!(stage, px4_ulog::stream_parser::model::LogStage::Definitions) {
                        log.params.push((name.to_string(), value));
                    } else {
                        log.param_changes += 1;
                    }
                }
                Message::ParameterDefaultMessage(
                    ParameterDefaultMessage::Float(..) | ParameterDefaultMessage::Int32(..),
                ) => log.default_params += 1,
                Message::LoggedMessage(_) => log.logged += 1,
                Message::TaggedLoggedMessage(_) => log.tagged += 1,
                Message::DropoutMessage(m) => log.dropouts.push((last_timestamp, m.duration_ms)),
                Message::SyncMessage(_) | Message::RemoveLoggedMessage(_) => {}
            }
            SimpleCallbackResult::KeepReading
        };
        // A guard for the third-party parser on untrusted bytes: should it ever panic on a
        // corrupt file, that becomes this file's error instead of ending the program.
        let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            read_file_with_simple_callback(text_path, &mut callback)
        }))
        .map_err(|_| err("the ULog parser failed on this file (corrupt data)".into()))?;
        let completeness = parsed.map_err(|e| {
            err(format!(
                "not a readable ULog file (damaged or cut off{}): {}",
                position(data_messages, last_timestamp),
                short(&parser_message(&e.to_string()))
            ))
        })?;
        if let Some(p) = problem {
            return Err(err(p));
        }
        if log.topics.is_empty() {
            return Err(err(format!(
                "no data message: the file ends in its header or definitions section ({}); \
                 it is cut off or not a flight log",
                describe(&completeness)
            )));
        }
        // The crate reads each appended section up to the end of the file: a file cut before an
        // appended offset still ends "cleanly" there, so check the offsets against its length.
        let appended_beyond_end = got == header.len()
            && header[18] == b'B'
            && (0..3).any(|k| {
                let at = 16 + 3 + 16 + 8 * k;
                let mut b = [0u8; 8];
                b.copy_from_slice(&header[at..at + 8]);
                let offset = u64::from_le_bytes(b);
                offset != 0 && offset >= file_len
            });
        log.completeness = match completeness {
            Completeness::Complete if appended_beyond_end => Completeness::Truncated,
            other => other,
        };
        log.topics
            .sort_by(|a, b| (&a.name, a.multi_id).cmp(&(&b.name, b.multi_id)));
        Ok(log)
    }

    /// The topic `name` with multi-id `multi`.
    pub fn topic(&self, name: &str, multi: u8) -> Option<&Topic> {
        self.topics
            .iter()
            .find(|t| t.name == name && t.multi_id == multi)
    }

    /// The samples of `source` (`topic[:multi_id].field`), time in seconds, values as logged.
    /// Errors name the source and list what exists instead. A malformed record is an error.
    pub fn series(&self, source: &str) -> Result<Series> {
        if let Completeness::MalformedRecord(what) = &self.completeness {
            return Err(unreadable(
                &self.path,
                format!(
                    "the data section has a damaged message, the rest of the log is unreadable: {}",
                    short(&parser_message(what))
                ),
            ));
        }
        let err = |detail: String| {
            Error::data_in_column(&self.path, source, DataErrorKind::SourceNotFound { detail })
        };
        let (name, multi, field) = parse_source(source).ok_or_else(|| {
            Error::data_in_column(
                &self.path,
                source,
                DataErrorKind::BadSource {
                    expected: "`topic.field` or `topic:multi_id.field` (ULog)".into(),
                },
            )
        })?;
        let topic = self.topic(name, multi).ok_or_else(|| {
            let ids: Vec<String> = self
                .topics
                .iter()
                .filter(|t| t.name == name)
                .map(|t| t.multi_id.to_string())
                .collect();
            if ids.is_empty() {
                err(format!(
                    "the log has no data for topic `{name}` (see `aerofdi inspect`)"
                ))
            } else {
                err(format!(
                    "topic `{name}` has no multi-id {multi}; it has {}",
                    ids.join(", ")
                ))
            }
        })?;
        let k = topic.field(field).ok_or_else(|| {
            let names: Vec<&str> = topic.fields.iter().map(|f| f.name.as_str()).collect();
            err(format!(
                "topic `{}` has no field `{field}`; its fields are: {}",
                topic.label(),
                names.join(", ")
            ))
        })?;
        if topic.timestamps.len() != topic.len() {
            return Err(err(format!(
                "topic `{}` has no uint64 `timestamp` field",
                topic.label()
            )));
        }
        let mut time: Vec<f64> = topic.timestamps.iter().map(|&t| t as f64 / 1e6).collect();
        let mut values = topic.values(k);
        sort_samples(&mut time, &mut values);
        Ok(Series { time, values })
    }
}

/// `topic.field` or `topic:multi.field` → (topic, multi, field).
fn parse_source(source: &str) -> Option<(&str, u8, &str)> {
    let (topic, field) = source.split_once('.')?;
    let (name, multi) = match topic.split_once(':') {
        Some((name, multi)) => (name, multi.parse::<u8>().ok()?),
        None => (topic, 0),
    };
    if name.is_empty() || field.is_empty() {
        return None;
    }
    Some((name, multi, field))
}

fn new_topic(
    format: &px4_ulog::stream_parser::model::FlattenedFormat,
    multi: u8,
    len: usize,
) -> Topic {
    Topic {
        name: format.message_name.clone(),
        multi_id: multi,
        fields: format
            .field_iter()
            .map(|f| Field {
                name: f.flattened_field_name.clone(),
                kind: f.field_type.clone(),
                offset: f.offset as usize,
            })
            .collect(),
        timestamps: Vec::new(),
        records: Vec::new(),
        record_len: len,
    }
}

/// A printable information value: text for `char[n]`, a number for scalar types.
fn info_value(type_str: &str, value: &[u8]) -> String {
    let le = |n: usize| -> Option<[u8; 8]> {
        let mut out = [0u8; 8];
        out[..n].copy_from_slice(value.get(..n)?);
        Some(out)
    };
    let number = match type_str {
        "int32_t" => le(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]).to_string()),
        "uint32_t" => le(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]).to_string()),
        "int64_t" => le(8).map(|b| i64::from_le_bytes(b).to_string()),
        "uint64_t" => le(8).map(|b| u64::from_le_bytes(b).to_string()),
        "float" => le(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]).to_string()),
        "double" => le(8).map(|b| f64::from_le_bytes(b).to_string()),
        _ => None,
    };
    number.unwrap_or_else(|| {
        String::from_utf8_lossy(value)
            .trim_end_matches('\0')
            .to_string()
    })
}

/// The first 300 characters of a (possibly huge) parser message.
/// The fixed fields of each ULog message type, bytes (a message must be at least this long),
/// and where a key length byte sits in it (the key must fit in the message).
fn fixed_fields(kind: u8) -> Option<(usize, Option<usize>)> {
    Some(match kind {
        b'B' => (40, None),
        b'A' => (3, None),
        b'R' | b'D' | b'O' => (2, None),
        b'I' | b'P' => (1, Some(0)),
        b'M' | b'Q' => (2, Some(1)),
        b'L' => (9, None),
        b'C' => (11, None),
        b'S' => (8, None),
        b'F' => (0, None),
        _ => return None,
    })
}

/// Walks the messages after the header and refuses one shorter than its fixed fields (the
/// third-party parser indexes such a message out of bounds), naming its byte offset. The walk
/// stops quietly at a message that runs past the end (the parser judges the rest).
fn check_message_sizes(path: &Path) -> std::result::Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let mut pos = 16usize;
    while let Some(head) = bytes.get(pos..pos + 3) {
        let size = u16::from_le_bytes([head[0], head[1]]) as usize;
        let kind = head[2];
        let Some(payload) = bytes.get(pos + 3..pos + 3 + size) else {
            break;
        };
        // The parser skips a message of an unknown type: so does the walk.
        let (min, key_at) = fixed_fields(kind).unwrap_or((0, None));
        let key_end = key_at.map_or(0, |k| {
            payload
                .get(k)
                .map_or(usize::MAX, |&len| k + 1 + len as usize)
        });
        if size < min || key_end > size {
            return Err(format!(
                "damaged ULog file: the `{}` message at byte {pos} has {size} bytes, too few \
                 for its fields",
                kind as char
            ));
        }
        pos += 3 + size;
    }
    Ok(())
}

/// Where the parser was: after how many data messages, at which timestamp.
fn position(data_messages: usize, last_timestamp: u64) -> String {
    if data_messages == 0 {
        ", before the first data message".into()
    } else {
        format!(", after {data_messages} data messages, the last at timestamp {last_timestamp} µs")
    }
}

/// The parser's description out of its error text (which is a `Debug` dump of its error).
fn parser_message(text: &str) -> String {
    match text.split_once("description: \"") {
        Some((_, rest)) => rest
            .rsplit_once("\" }")
            .map_or(rest, |(d, _)| d)
            .replace("\\\"", "\""),
        None => text.trim_start_matches("err: ").to_string(),
    }
}

/// How a ULog data section ended, in words.
pub fn describe(completeness: &Completeness) -> String {
    match completeness {
        Completeness::Complete => "it ends on a whole message".into(),
        Completeness::Truncated => "it ends in the middle of a message: cut off".into(),
        Completeness::MalformedRecord(what) => {
            format!("a damaged message: {}", short(&parser_message(what)))
        }
    }
}

fn short(text: &str) -> String {
    match text.char_indices().nth(300) {
        Some((k, _)) => format!("{} …", &text[..k]),
        None => text.to_string(),
    }
}

fn read_up_to(file: &mut std::fs::File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match file.read(&mut buf[got..])? {
            0 => break,
            n => got += n,
        }
    }
    Ok(got)
}

impl LogSource for ULog {
    fn open(path: &Path) -> Result<ULog> {
        ULog::read(path)
    }

    fn describe(&self) -> Result<String> {
        Ok(description(self))
    }

    fn samples(&self, plan: &Plan) -> Result<Samples> {
        series_of(plan, |source| self.series(source))
    }
}

/// How many parameters are listed.
const PARAMS_LISTED: usize = 20;

fn num(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v}"))
}

/// The description of a ULog file.
fn description(log: &ULog) -> String {
    let mut o = String::new();
    let (first, last) = log
        .topics
        .iter()
        .filter_map(|t| Some((*t.timestamps.first()?, *t.timestamps.last()?)))
        .fold((u64::MAX, 0), |(a, b), (s, e)| (a.min(s), b.max(e)));
    let duration = if first <= last {
        (last - first) as f64 * 1e-6
    } else {
        0.0
    };
    let _ = writeln!(
        o,
        "{}: PX4 ULog version {}",
        log.path.display(),
        log.version
    );
    let _ = writeln!(
        o,
        "logging start {:.6} s, data from {:.6} s to {:.6} s ({duration:.1} s), {}",
        log.start_us as f64 * 1e-6,
        first as f64 * 1e-6,
        last as f64 * 1e-6,
        describe(&log.completeness)
    );
    let total: u32 = log.dropouts.iter().map(|d| d.1 as u32).sum();
    let _ = writeln!(
        o,
        "dropouts: {} ({} ms in total)",
        log.dropouts.len(),
        total
    );
    for (t, ms) in &log.dropouts {
        let _ = writeln!(o, "  after {:.6} s: {ms} ms", *t as f64 * 1e-6);
    }
    let _ = writeln!(o, "\ninfo:");
    for (k, v) in &log.info {
        let _ = writeln!(o, "  {k}: {v}");
    }
    for (k, n) in &log.multi_info {
        let _ = writeln!(o, "  {k}: (multi-part info, {n} parts)");
    }
    let _ = writeln!(
        o,
        "\nparameters: {} initial, {} changed while logging, {} default values; logged messages: \
         {} plain, {} tagged",
        log.params.len(),
        log.param_changes,
        log.default_params,
        log.logged,
        log.tagged
    );
    for (name, value) in log.params.iter().take(PARAMS_LISTED) {
        let _ = writeln!(o, "  {name} = {value}");
    }
    if log.params.len() > PARAMS_LISTED {
        let _ = writeln!(o, "  … ({} more)", log.params.len() - PARAMS_LISTED);
    }
    let _ = writeln!(
        o,
        "\n{} topics (source = \"topic.field\", or \"topic:multi_id.field\" for multi-id > 0):",
        log.topics.len()
    );
    for t in &log.topics {
        let span = match (t.timestamps.first(), t.timestamps.last()) {
            (Some(&a), Some(&b)) if b > a => (b - a) as f64 * 1e-6,
            _ => 0.0,
        };
        let rate = if span > 0.0 {
            format!("{:.1} Hz", (t.len() - 1) as f64 / span)
        } else {
            "-".into()
        };
        let _ = writeln!(
            o,
            "\n{}  (multi-id {}): {} messages, {rate}, {:.1} s",
            t.label(),
            t.multi_id,
            t.len(),
            span
        );
        for (k, f) in t.fields.iter().enumerate() {
            let _ = writeln!(
                o,
                "  {:<40} {:<9} first {}",
                f.name,
                f.type_name(),
                num(t.first_value(k))
            );
        }
    }
    o
}
