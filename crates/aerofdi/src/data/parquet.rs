//! Parquet flight files (cargo feature `parquet`, on by default): a table like CSV, one column
//! per signal, read and written with the `parquet` crate's column API (no Arrow, for build time).
//!
//! Readable column types: DOUBLE, FLOAT, INT32, INT64, BOOLEAN, flat (not nested or repeated);
//! nulls are missing values. Written files hold one DOUBLE column per signal (null where missing),
//! Snappy-compressed; other codecs on reading give the parquet crate's error, naming the file.

use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{Compression, Repetition, Type as PhysicalType};
use parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use parquet::data_type::{DataType, DoubleType};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::data::parquet_pages::check_pages;
use crate::data::source::{LogSource, Samples};
use crate::data::{Plan, Table, unreadable};
use crate::error::{DataErrorKind, Error, Result, Row};

/// Records read per batch.
const BATCH: usize = 8192;

fn pq_error(path: &Path, e: parquet::errors::ParquetError) -> Error {
    unreadable(
        path,
        format!("not a readable Parquet file (damaged or cut off): {e}"),
    )
}

/// The parquet crate panics on a negative column offset or size in the footer: refuse such a
/// footer first, naming the row group and the column.
pub(crate) fn check_footer(
    path: &Path,
    meta: &parquet::file::metadata::ParquetMetaData,
) -> Result<()> {
    for (g, group) in meta.row_groups().iter().enumerate() {
        for chunk in group.columns() {
            let start = chunk
                .dictionary_page_offset()
                .unwrap_or(chunk.data_page_offset());
            if start < 0 || chunk.compressed_size() < 0 {
                return Err(unreadable(
                    path,
                    format!(
                        "damaged Parquet footer: row group {} (from 1), column `{}` starts at \
                         byte {start} with {} bytes",
                        g + 1,
                        chunk.column_path().string(),
                        chunk.compressed_size()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A reading error inside the data: names the row group and the column.
fn pq_data_error(
    path: &Path,
    group: usize,
    column: &str,
    e: parquet::errors::ParquetError,
) -> Error {
    unreadable(
        path,
        format!(
            "damaged Parquet data in row group {} (from 1), column `{column}`: {e}",
            group + 1
        ),
    )
}

/// The time column and the raw columns of `plan`, by column name.
pub(crate) fn read_table(path: &Path, plan: &Plan) -> Result<Table> {
    guarded(path, || read_columns(path, plan))
}

/// Runs `read` on the untrusted bytes of `path` with a guard for the third-party decoder: a
/// panic inside it (the parquet crate asserts, or overflows with overflow checks on, on some
/// corrupt files) becomes this file's error instead of ending the program.
pub(crate) fn guarded<T>(path: &Path, read: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(read)).unwrap_or_else(|_| {
        Err(unreadable(
            path,
            "the Parquet reader failed on this file (corrupt data)",
        ))
    })
}

fn read_columns(path: &Path, plan: &Plan) -> Result<Table> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let pages = file.try_clone().map_err(|e| Error::io(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(|e| pq_error(path, e))?;
    let meta = reader.metadata();
    check_footer(path, meta)?;
    let schema = meta.file_metadata().schema_descr();
    let names: Vec<String> = schema.columns().iter().map(|c| c.path().string()).collect();
    let find = |name: &str, role: &str| -> Result<usize> {
        let mut hits = names.iter().enumerate().filter(|(_, h)| *h == name);
        let role = role.to_string();
        let kind = match (hits.next(), hits.next()) {
            (Some((k, _)), None) => return Ok(k),
            (Some(_), Some(_)) => DataErrorKind::DuplicateColumn {
                role,
                detail: "appears twice".into(),
            },
            (None, _) => DataErrorKind::MissingColumn {
                role,
                detail: format!("; the file has: {}", names.join(", ")),
            },
        };
        Err(Error::data_in_column(path, name, kind))
    };
    let time_col = find(&plan.time_column, "time column")?;
    let cols: Vec<usize> = plan
        .wanted
        .iter()
        .map(|w| find(w.source_name(), w.role))
        .collect::<Result<_>>()?;
    for &c in cols.iter().chain([&time_col]) {
        if schema.column(c).max_rep_level() > 0 {
            return Err(Error::data_in_column(
                path,
                &names[c],
                DataErrorKind::UnreadableColumn {
                    detail: "is repeated (a list); only flat columns can be read".into(),
                },
            ));
        }
    }
    let read: Vec<usize> = [time_col].into_iter().chain(cols.iter().copied()).collect();
    check_pages(path, &pages, meta, &read)?;
    let read_column = |c: usize| -> Result<Vec<f64>> {
        // The row count comes from the file: a hint only (bounded, a corrupt footer may lie).
        let hint = meta.file_metadata().num_rows().clamp(0, 1 << 24) as usize;
        let mut out = Vec::with_capacity(hint);
        for g in 0..reader.num_row_groups() {
            let fail = |e| pq_data_error(path, g, &names[c], e);
            let group = reader.get_row_group(g).map_err(fail)?;
            let column = group.get_column_reader(c).map_err(fail)?;
            let max_def = schema.column(c).max_def_level();
            match column {
                ColumnReader::DoubleColumnReader(r) => read_all(r, max_def, &mut out, |v| v),
                ColumnReader::FloatColumnReader(r) => read_all(r, max_def, &mut out, f64::from),
                ColumnReader::Int32ColumnReader(r) => read_all(r, max_def, &mut out, f64::from),
                ColumnReader::Int64ColumnReader(r) => read_all(r, max_def, &mut out, |v| v as f64),
                ColumnReader::BoolColumnReader(r) => {
                    read_all(r, max_def, &mut out, |v| f64::from(u8::from(v)))
                }
                _ => {
                    return Err(Error::data_in_column(
                        path,
                        &names[c],
                        DataErrorKind::UnreadableColumn {
                            detail: format!(
                                "has type {}; readable are DOUBLE, FLOAT, INT32, INT64, BOOLEAN",
                                schema.column(c).physical_type()
                            ),
                        },
                    ));
                }
            }
            .map_err(fail)?;
        }
        Ok(out)
    };
    let time = read_column(time_col)?;
    let columns = cols
        .iter()
        .map(|&c| read_column(c))
        .collect::<Result<Vec<_>>>()?;
    // Each row group holds the same rows in every column; a damaged file may not.
    for (&c, column) in cols.iter().zip(&columns) {
        if column.len() != time.len() {
            return Err(unreadable(
                path,
                format!(
                    "damaged Parquet file: column `{}` holds {} values and the time column `{}` {}",
                    names[c],
                    column.len(),
                    names[time_col],
                    time.len()
                ),
            ));
        }
    }
    Ok(Table {
        time,
        columns,
        time_name: names[time_col].clone(),
        row_label: Box::new(|k| Row::Number(k + 1)),
    })
}

/// Appends every value of a column chunk to `out` (NaN for nulls).
fn read_all<T: DataType>(
    mut r: ColumnReaderImpl<T>,
    max_def: i16,
    out: &mut Vec<f64>,
    to_f64: impl Fn(T::T) -> f64,
) -> parquet::errors::Result<()>
where
    T::T: Copy,
{
    loop {
        let mut def = Vec::new();
        let mut values = Vec::new();
        let (records, _, _) = r.read_records(BATCH, Some(&mut def), None, &mut values)?;
        if records == 0 {
            return Ok(());
        }
        if max_def == 0 {
            out.extend(values.iter().map(|&v| to_f64(v)));
        } else {
            let mut next = values.iter();
            for &d in &def {
                let v = if d == max_def {
                    next.next().map(|&v| to_f64(v))
                } else {
                    None
                };
                out.push(v.unwrap_or(f64::NAN));
            }
        }
    }
}

/// Writes `time` (REQUIRED DOUBLE `time_name`) and the `columns` (OPTIONAL DOUBLE, null where not
/// finite) to a Parquet file.
pub fn write(
    path: &Path,
    time_name: &str,
    time: &[f64],
    names: &[String],
    columns: &[Vec<f64>],
) -> Result<()> {
    let fail = |e| pq_error(path, e);
    let mut fields = vec![Arc::new(
        Type::primitive_type_builder(time_name, PhysicalType::DOUBLE)
            .with_repetition(Repetition::REQUIRED)
            .build()
            .map_err(fail)?,
    )];
    for name in names {
        fields.push(Arc::new(
            Type::primitive_type_builder(name, PhysicalType::DOUBLE)
                .with_repetition(Repetition::OPTIONAL)
                .build()
                .map_err(fail)?,
        ));
    }
    let schema = Arc::new(
        Type::group_type_builder("flight")
            .with_fields(fields)
            .build()
            .map_err(fail)?,
    );
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build(),
    );
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    let mut writer = SerializedFileWriter::new(file, schema, props).map_err(fail)?;
    let mut group = writer.next_row_group().map_err(fail)?;
    let mut k = 0;
    while let Some(mut column) = group.next_column().map_err(fail)? {
        let typed = column.typed::<DoubleType>();
        if k == 0 {
            typed.write_batch(time, None, None).map_err(fail)?;
        } else {
            let col = &columns[k - 1];
            let values: Vec<f64> = col.iter().copied().filter(|v| v.is_finite()).collect();
            let def: Vec<i16> = col.iter().map(|v| i16::from(v.is_finite())).collect();
            typed.write_batch(&values, Some(&def), None).map_err(fail)?;
        }
        column.close().map_err(fail)?;
        k += 1;
    }
    group.close().map_err(fail)?;
    writer.close().map_err(fail)?;
    Ok(())
}

/// A Parquet file, read when its description or samples are asked for (through [`guarded`]).
pub(crate) struct ParquetFile {
    path: PathBuf,
}

impl LogSource for ParquetFile {
    fn open(path: &Path) -> Result<ParquetFile> {
        Ok(ParquetFile {
            path: path.to_path_buf(),
        })
    }

    fn describe(&self) -> Result<String> {
        description(&self.path)
    }

    fn samples(&self, plan: &Plan) -> Result<Samples> {
        read_table(&self.path, plan).map(Samples::Table)
    }
}

/// The description of a Parquet file: its columns with their types, rows, row groups and first
/// values.
fn description(path: &Path) -> Result<String> {
    guarded(path, || parquet_unguarded(path))
}

fn parquet_unguarded(path: &Path) -> Result<String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let fail = |e: parquet::errors::ParquetError| unreadable(path, format!("Parquet: {e}"));
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let pages = file.try_clone().map_err(|e| Error::io(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(fail)?;
    check_footer(path, reader.metadata())?;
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
