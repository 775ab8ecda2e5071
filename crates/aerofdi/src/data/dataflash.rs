//! ArduPilot DataFlash logs (`.bin`): self-describing through `FMT` messages.
//!
//! This is a reader of the documented format rather than the `ardupilot-binlog` crate (0.2.0,
//! evaluated): that crate recovers *silently* from a malformed FMT (the type's messages are then
//! skipped without a word), from a cut-off last message and from garbage, and does not count what
//! it skipped; aerofdi must name a bad FMT and report skipped bytes.
//!
//! The format, as ArduPilot's `LogStructure.h` and pymavlink's `DFReader` define it: every message
//! is `0xA3 0x95 type payload`; `FMT` (type 128, 89 bytes) defines a type's name, total length,
//! field types and labels. Field types: `b B h H i I f d q Q` (integers, floats), `n N Z` (text of
//! 4, 16, 64 chars), `M` (mode, u8), `a` (16-bit array of 32), and the scaled `c C` (16-bit ×
//! 0.01), `e E` (32-bit × 0.01), `L` (32-bit × 1e-7, latitude/longitude), scaled as pymavlink
//! does.
//!
//! A source is `MSG.Field` or `MSG[instance].Field`, where the instance selects the messages whose
//! instance field (`I`, `Instance` or `C`, the first that exists) has that value. Time is the
//! message's `TimeUS` (µs). Bytes that do not start a known message (ArduPilot logs can hold
//! partly written blocks) are skipped to the next message header and counted; a truncated last
//! message is dropped. A malformed `FMT` (unknown type letter, length that does not match its
//! types, labels that do not match) is an error naming it.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::data::resample::sort_samples;
use crate::data::source::{LogSource, Samples, series_of};
use crate::data::{Plan, Series, unreadable};
use crate::error::{DataErrorKind, Error, Result};

const HEAD: [u8; 2] = [0xA3, 0x95];
const FMT_TYPE: u8 = 128;
const FMT_LEN: usize = 89;

/// A parsed DataFlash log: message definitions and the raw payloads of each type.
#[derive(Debug, Clone)]
pub struct DataFlash {
    pub path: PathBuf,
    /// Message types by name, in the order they were defined.
    pub messages: Vec<MessageType>,
    /// Bytes skipped because they did not start a known message.
    pub skipped_bytes: usize,
    /// True when the file ended inside a message.
    pub truncated: bool,
}

/// One message type and its messages.
#[derive(Debug, Clone)]
pub struct MessageType {
    pub type_id: u8,
    pub name: String,
    /// The format letters, one per field.
    pub format: String,
    pub labels: Vec<String>,
    /// Total length of a message, header included.
    pub length: usize,
    /// Payloads (`length − 3` bytes each), concatenated.
    payloads: Vec<u8>,
}

impl MessageType {
    /// Number of messages.
    pub fn len(&self) -> usize {
        self.payloads.len() / (self.length - 3).max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Values of field `k` in all messages (text fields are NaN).
    pub fn values(&self, k: usize) -> Vec<f64> {
        let (offset, letter) = self.layout(k);
        self.payloads
            .chunks_exact((self.length - 3).max(1))
            .map(|p| decode(letter, &p[offset..]))
            .collect()
    }

    /// Text of field `k` of message `row` for `n N Z` fields, else the number.
    pub fn text(&self, k: usize, row: usize) -> String {
        let (offset, letter) = self.layout(k);
        let size = self.length - 3;
        let p = &self.payloads[row * size..(row + 1) * size];
        match letter {
            'n' | 'N' | 'Z' => {
                let b = &p[offset..offset + field_size(letter).unwrap_or(0)];
                String::from_utf8_lossy(b)
                    .trim_end_matches('\0')
                    .to_string()
            }
            'a' => "[32 × int16]".to_string(),
            _ => decode(letter, &p[offset..]).to_string(),
        }
    }

    /// Byte offset in the payload and letter of field `k`.
    fn layout(&self, k: usize) -> (usize, char) {
        let mut offset = 0;
        let mut letters = self.format.chars();
        for c in letters.by_ref().take(k) {
            offset += field_size(c).unwrap_or(0);
        }
        (offset, letters.next().unwrap_or('B'))
    }

    /// Index of the field labelled `label`.
    pub fn field(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

/// Size in bytes of a field of type `letter`, `None` for an unknown letter.
fn field_size(letter: char) -> Option<usize> {
    Some(match letter {
        'b' | 'B' | 'M' => 1,
        'h' | 'H' | 'c' | 'C' => 2,
        'i' | 'I' | 'f' | 'e' | 'E' | 'L' | 'n' => 4,
        'd' | 'q' | 'Q' => 8,
        'N' => 16,
        'Z' | 'a' => 64,
        _ => return None,
    })
}

/// The numeric value of a field of type `letter` at the start of `b` (long enough by
/// construction: every payload has the length its FMT declares, checked against the letters).
fn decode(letter: char, b: &[u8]) -> f64 {
    let a2 = || [b[0], b[1]];
    let a4 = || [b[0], b[1], b[2], b[3]];
    let a8 = || [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
    match letter {
        'b' => b[0] as i8 as f64,
        'B' | 'M' => b[0] as f64,
        'h' => i16::from_le_bytes(a2()) as f64,
        'H' => u16::from_le_bytes(a2()) as f64,
        'c' => i16::from_le_bytes(a2()) as f64 * 0.01,
        'C' => u16::from_le_bytes(a2()) as f64 * 0.01,
        'i' => i32::from_le_bytes(a4()) as f64,
        'I' => u32::from_le_bytes(a4()) as f64,
        'e' => i32::from_le_bytes(a4()) as f64 * 0.01,
        'E' => u32::from_le_bytes(a4()) as f64 * 0.01,
        'L' => i32::from_le_bytes(a4()) as f64 * 1e-7,
        'f' => f32::from_le_bytes(a4()) as f64,
        'd' => f64::from_le_bytes(a8()),
        'q' => i64::from_le_bytes(a8()) as f64,
        'Q' => u64::from_le_bytes(a8()) as f64,
        _ => f64::NAN,
    }
}

/// NUL-terminated text of a fixed-size char field.
fn text_of(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).trim().to_string()
}

impl DataFlash {
    /// Reads and parses a whole DataFlash log.
    pub fn read(path: &Path) -> Result<DataFlash> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        DataFlash::parse(&bytes, path)
    }

    /// Parses DataFlash bytes; `path` names the file in errors.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<DataFlash> {
        let err = |message: String| unreadable(path, message);
        if bytes.len() < 3 || bytes[..2] != HEAD || bytes[2] != FMT_TYPE {
            return Err(err(
                "not a DataFlash log: it does not start with an FMT message (0xA3 0x95 0x80)"
                    .into(),
            ));
        }
        let mut log = DataFlash {
            path: path.to_path_buf(),
            messages: Vec::new(),
            skipped_bytes: 0,
            truncated: false,
        };
        // type id → index in `messages`.
        let mut by_type: [Option<usize>; 256] = [None; 256];
        let mut pos = 0usize;
        while pos < bytes.len() {
            let rest = &bytes[pos..];
            if rest.len() < 3 {
                log.truncated = true;
                break;
            }
            let type_id = rest[2];
            let length = if rest[..2] != HEAD {
                None
            } else if type_id == FMT_TYPE {
                Some(FMT_LEN)
            } else {
                by_type[type_id as usize].map(|k| log.messages[k].length)
            };
            let Some(length) = length else {
                log.skipped_bytes += 1;
                pos += 1;
                continue;
            };
            if rest.len() < length {
                log.truncated = true;
                break;
            }
            let payload = &rest[3..length];
            if type_id == FMT_TYPE {
                let def = parse_fmt(payload).map_err(|m| err(format!("byte {pos}: {m}")))?;
                if def.type_id == FMT_TYPE && def.length != FMT_LEN {
                    return Err(err(format!(
                        "byte {pos}: the FMT message redefines FMT with length {}",
                        def.length
                    )));
                }
                if let Some(k) = by_type[def.type_id as usize] {
                    let old = &log.messages[k];
                    if old.format != def.format || old.length != def.length {
                        return Err(err(format!(
                            "byte {pos}: FMT redefines message type {} (`{}`) differently",
                            def.type_id, old.name
                        )));
                    }
                } else {
                    if log.messages.iter().any(|m| m.name == def.name) {
                        return Err(err(format!(
                            "byte {pos}: FMT defines message `{}` a second time with another type \
                             id",
                            def.name
                        )));
                    }
                    by_type[def.type_id as usize] = Some(log.messages.len());
                    log.messages.push(def);
                }
            }
            if let Some(k) = by_type[type_id as usize] {
                log.messages[k].payloads.extend_from_slice(payload);
            }
            pos += length;
        }
        Ok(log)
    }

    /// The message type called `name`.
    pub fn message(&self, name: &str) -> Option<&MessageType> {
        self.messages.iter().find(|m| m.name == name)
    }

    /// The samples of `source` (`MSG.Field` or `MSG[instance].Field`): time from `TimeUS`.
    pub fn series(&self, source: &str) -> Result<Series> {
        let err = |detail: String| {
            Error::data_in_column(&self.path, source, DataErrorKind::SourceNotFound { detail })
        };
        let (name, instance, field) = parse_source(source).ok_or_else(|| {
            Error::data_in_column(
                &self.path,
                source,
                DataErrorKind::BadSource {
                    expected: "`MSG.Field` or `MSG[instance].Field` (DataFlash)".into(),
                },
            )
        })?;
        let msg = self.message(name).ok_or_else(|| {
            err(format!(
                "the log defines no message `{name}` (see `aerofdi inspect`)"
            ))
        })?;
        let k = msg.field(field).ok_or_else(|| {
            err(format!(
                "message `{name}` has no field `{field}`; its fields are: {}",
                msg.labels.join(", ")
            ))
        })?;
        let t = msg
            .field("TimeUS")
            .ok_or_else(|| err(format!("message `{name}` has no `TimeUS` field")))?;
        let mut time: Vec<f64> = msg.values(t).iter().map(|us| us / 1e6).collect();
        let mut values = msg.values(k);
        if let Some(i) = instance {
            let col = ["I", "Instance", "C"]
                .iter()
                .find_map(|l| msg.field(l))
                .ok_or_else(|| {
                    err(format!(
                        "message `{name}` has no instance field (I, Instance \
                         or C)"
                    ))
                })?;
            let keep: Vec<bool> = msg.values(col).iter().map(|&v| v == i as f64).collect();
            let pick = |v: Vec<f64>| -> Vec<f64> {
                v.into_iter()
                    .zip(&keep)
                    .filter(|(_, k)| **k)
                    .map(|(v, _)| v)
                    .collect()
            };
            time = pick(time);
            values = pick(values);
            if time.is_empty() {
                return Err(err(format!(
                    "message `{name}` has no messages of instance {i}"
                )));
            }
        }
        sort_samples(&mut time, &mut values);
        Ok(Series { time, values })
    }

    /// Message counts by name (for inspection).
    pub fn counts(&self) -> BTreeMap<&str, usize> {
        self.messages
            .iter()
            .map(|m| (m.name.as_str(), m.len()))
            .collect()
    }
}

/// Parses an FMT payload (86 bytes) into an empty message type.
fn parse_fmt(p: &[u8]) -> std::result::Result<MessageType, String> {
    let type_id = p[0];
    let length = p[1] as usize;
    let name = text_of(&p[2..6]);
    let format = text_of(&p[6..22]);
    let labels: Vec<String> = text_of(&p[22..86])
        .split(',')
        .filter(|l| !l.is_empty())
        .map(str::to_string)
        .collect();
    let what = format!("FMT of message type {type_id} (`{name}`)");
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(format!("{what}: the name is not a message name"));
    }
    let mut size = 3;
    for c in format.chars() {
        size += field_size(c).ok_or_else(|| format!("{what}: unknown field type `{c}`"))?;
    }
    if size != length {
        return Err(format!(
            "{what}: length {length} does not match its field types `{format}` ({size} bytes)"
        ));
    }
    if labels.len() != format.chars().count() {
        return Err(format!(
            "{what}: {} labels for {} field types `{format}`",
            labels.len(),
            format.chars().count()
        ));
    }
    Ok(MessageType {
        type_id,
        name,
        format,
        labels,
        length,
        payloads: Vec::new(),
    })
}

/// `MSG.Field` or `MSG[i].Field` → (message, instance, field).
fn parse_source(source: &str) -> Option<(&str, Option<u8>, &str)> {
    let (msg, field) = source.split_once('.')?;
    let (name, instance) = match msg.split_once('[') {
        Some((name, rest)) => {
            let i = rest.strip_suffix(']')?;
            (name, Some(i.parse::<u8>().ok()?))
        }
        None => (msg, None),
    };
    if name.is_empty() || field.is_empty() {
        return None;
    }
    Some((name, instance, field))
}

impl LogSource for DataFlash {
    fn open(path: &Path) -> Result<DataFlash> {
        DataFlash::read(path)
    }

    fn describe(&self) -> Result<String> {
        Ok(description(self))
    }

    fn samples(&self, plan: &Plan) -> Result<Samples> {
        series_of(plan, |source| self.series(source))
    }
}

/// The description of a DataFlash log.
fn description(log: &DataFlash) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: ArduPilot DataFlash log, {} message types, {} bytes skipped{}",
        log.path.display(),
        log.messages.len(),
        log.skipped_bytes,
        if log.truncated {
            ", last message cut off"
        } else {
            ""
        }
    );
    let _ = writeln!(o, "(source = \"MSG.Field\", or \"MSG[instance].Field\")");
    for m in &log.messages {
        let time = m.field("TimeUS").map(|k| m.values(k));
        let rate = match time.as_deref() {
            Some([a, .., b]) if b > a => {
                format!(", {:.1} Hz", (m.len() - 1) as f64 / ((b - a) * 1e-6))
            }
            _ => String::new(),
        };
        let _ = writeln!(
            o,
            "\n{} (type {}): {} messages{rate}",
            m.name,
            m.type_id,
            m.len()
        );
        for (k, (label, letter)) in m.labels.iter().zip(m.format.chars()).enumerate() {
            let first = if m.is_empty() {
                "-".into()
            } else {
                m.text(k, 0)
            };
            let _ = writeln!(o, "  {label:<20} {letter}  first {first}");
        }
    }
    o
}
