//! What a flight file contains, as text for a person writing a configuration (`aerofdi inspect`).

use std::fmt::Write as _;
use std::path::Path;

use crate::data::dataflash::DataFlash;
use crate::data::ulog::ULog;
use crate::data::{Format, unreadable};
use crate::error::Result;

/// How many parameters are listed.
const PARAMS_LISTED: usize = 20;

/// A description of `path`: for ULog its topics (multi-ids, fields with types, message counts,
/// rates, first values), info, parameters and dropouts; for DataFlash its messages and fields;
/// for CSV and Parquet its columns, rows and first values.
pub fn inspect(path: &Path) -> Result<String> {
    Format::of(path)?.open(path)?.describe()
}

fn num(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v}"))
}

/// The description of a ULog file.
pub(crate) fn ulog(log: &ULog) -> String {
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
        crate::data::ulog::describe(&log.completeness)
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

/// The description of a DataFlash log.
pub(crate) fn dataflash(log: &DataFlash) -> String {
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

/// The description of a CSV file: its columns, rows and first values.
pub(crate) fn csv(path: &Path) -> Result<String> {
    let fail = |e: ::csv::Error| unreadable(path, e);
    let mut reader = ::csv::Reader::from_path(path).map_err(fail)?;
    let header: Vec<String> = reader
        .headers()
        .map_err(fail)?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    let mut rows = 0usize;
    let mut first: Option<Vec<String>> = None;
    for record in reader.records() {
        let record = record.map_err(fail)?;
        if first.is_none() {
            first = Some(record.iter().map(|c| c.trim().to_string()).collect());
        }
        rows += 1;
    }
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: CSV, {} columns, {rows} rows",
        path.display(),
        header.len()
    );
    let first = first.unwrap_or_default();
    for (k, h) in header.iter().enumerate() {
        let _ = writeln!(
            o,
            "  {h:<40} first {}",
            first.get(k).map_or("-", String::as_str)
        );
    }
    Ok(o)
}

/// The description of a Parquet file: its columns with their types, rows, row groups and first
/// values.
#[cfg(feature = "parquet")]
pub(crate) fn parquet(path: &Path) -> Result<String> {
    crate::data::parquet::guarded(path, || parquet_unguarded(path))
}

#[cfg(feature = "parquet")]
fn parquet_unguarded(path: &Path) -> Result<String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let fail = |e: parquet::errors::ParquetError| unreadable(path, format!("Parquet: {e}"));
    let file = std::fs::File::open(path).map_err(|e| crate::error::Error::io(path, e))?;
    let pages = file
        .try_clone()
        .map_err(|e| crate::error::Error::io(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(fail)?;
    crate::data::parquet::check_footer(path, reader.metadata())?;
    let columns: Vec<usize> = (0..reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .num_columns())
        .collect();
    crate::data::parquet_pages::check_pages(path, &pages, reader.metadata(), &columns)?;
    let meta = reader.metadata().file_metadata();
    let schema = meta.schema_descr();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: Parquet, {} columns, {} rows, {} row groups",
        path.display(),
        schema.num_columns(),
        meta.num_rows(),
        reader.num_row_groups()
    );
    let mut rows = reader.get_row_iter(None).map_err(fail)?;
    let first = rows.next().transpose().map_err(fail)?;
    for (k, c) in schema.columns().iter().enumerate() {
        let value = first
            .as_ref()
            .and_then(|r| r.get_column_iter().nth(k))
            .map_or("-".to_string(), |(_, f)| f.to_string());
        let _ = writeln!(
            o,
            "  {:<40} {:<8} first {value}",
            c.path().string(),
            c.physical_type().to_string()
        );
    }
    Ok(o)
}
