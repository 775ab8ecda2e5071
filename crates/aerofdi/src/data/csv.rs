//! CSV flight logs: a header row, any column order, extra columns ignored.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::data::source::{LogSource, Samples};
use crate::data::{Plan, Table, unreadable};

use crate::error::{DataErrorKind, Error, Result, Row};

/// A CSV file, read when its description or samples are asked for.
pub(crate) struct CsvFile {
    path: PathBuf,
}

impl LogSource for CsvFile {
    fn open(path: &Path) -> Result<CsvFile> {
        Ok(CsvFile {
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

/// The time column and the raw columns of `plan`, by header name.
fn read_table(path: &Path, plan: &Plan) -> Result<Table> {
    let file = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .map_err(|e| csv_error(path, e))?;
    let mut rows = PlanRows::new(file, path, plan, csv_error)?;
    let mut time = Vec::new();
    let mut columns = vec![Vec::new(); plan.wanted.len()];
    let mut values = vec![0.0; plan.wanted.len()];
    let mut lines: Vec<u64> = Vec::new();
    while let Some((line, t)) = rows.next(&mut values)? {
        time.push(t);
        for (column, &v) in columns.iter_mut().zip(&values) {
            column.push(v);
        }
        lines.push(line);
    }
    if time.is_empty() {
        return Err(Error::data(
            path,
            DataErrorKind::NoRows { after_header: true },
        ));
    }
    Ok(Table {
        time,
        columns,
        time_name: rows.header.names[rows.time_col].clone(),
        row_label: Box::new(move |k| Row::Line(lines[k])),
    })
}

/// The rows of a CSV table as `plan` reads them, one at a time (a file, or a live pipe that is
/// never read whole): the time column and the raw cells of `plan.wanted`, found by header name.
/// The one CSV row reader of the flight reader and the streaming monitor.
pub(crate) struct PlanRows<R> {
    reader: ::csv::Reader<R>,
    header: Header,
    time_col: usize,
    cols: Vec<usize>,
    record: ::csv::StringRecord,
    path: PathBuf,
    /// How a reader's error becomes ours.
    on_error: fn(&Path, ::csv::Error) -> Error,
}

impl<R: std::io::Read> PlanRows<R> {
    /// Reads the header of `reader` and finds the columns of `plan`; `path` names the table in
    /// errors, `on_error` turns the reader's errors into ours.
    pub(crate) fn new(
        mut reader: ::csv::Reader<R>,
        path: &Path,
        plan: &Plan,
        on_error: fn(&Path, ::csv::Error) -> Error,
    ) -> Result<PlanRows<R>> {
        let header = Header::new(reader.headers().map_err(|e| on_error(path, e))?);
        let time_col = header.find(path, &plan.time_column, "time column")?;
        let cols: Vec<usize> = plan
            .wanted
            .iter()
            .map(|w| header.find(path, w.source_name(), w.role))
            .collect::<Result<_>>()?;
        Ok(PlanRows {
            reader,
            header,
            time_col,
            cols,
            record: ::csv::StringRecord::new(),
            path: path.to_path_buf(),
            on_error,
        })
    }

    /// The next row: its raw cells into `values` (`plan.wanted` order) and its line (the header
    /// is line 1) and time; `None` after the last row.
    pub(crate) fn next(&mut self, values: &mut [f64]) -> Result<Option<(u64, f64)>> {
        let path = self.path.as_path();
        match self.reader.read_record(&mut self.record) {
            Ok(true) => {}
            Ok(false) => return Ok(None),
            Err(e) => return Err((self.on_error)(path, e)),
        }
        let line = self.record.position().map_or(0, |p| p.line());
        let time = self.header.number(path, &self.record, self.time_col)?;
        for (v, &c) in values.iter_mut().zip(&self.cols) {
            *v = self.header.number(path, &self.record, c)?;
        }
        Ok(Some((line, time)))
    }
}

/// A CSV header row: finds columns by name and reads cells as numbers, with errors that name
/// the line and the column. Shared by the flight reader, the streaming monitor and injection.
pub struct Header {
    names: Vec<String>,
}

impl Header {
    /// The header of a CSV file: its first record, names trimmed.
    pub fn new(record: &::csv::StringRecord) -> Header {
        Header {
            names: record.iter().map(|h| h.trim().to_string()).collect(),
        }
    }

    /// The index of column `name` of the file `path`; `role` says what it is for, in the error.
    pub fn find(&self, path: &Path, name: &str, role: &str) -> Result<usize> {
        let mut hits = self.names.iter().enumerate().filter(|(_, h)| *h == name);
        let role = role.to_string();
        let kind = match (hits.next(), hits.next()) {
            (Some((k, _)), None) => return Ok(k),
            (Some(_), Some(_)) => DataErrorKind::DuplicateColumn {
                role,
                detail: "appears more than once in the header".into(),
            },
            (None, _) if self.names.iter().all(|h| h.is_empty()) => DataErrorKind::MissingColumn {
                role,
                detail: ": the file has no header row (it is empty or starts with an empty line)"
                    .into(),
            },
            (None, _) => DataErrorKind::MissingColumn {
                role,
                detail: format!(
                    "; the header has: {}{}",
                    excerpt(&self.names.join(", ")),
                    self.delimiter_hint()
                ),
            },
        };
        Err(Error::data_in_column(path, name, kind))
    }

    /// A hint when the header is one column holding another common delimiter.
    fn delimiter_hint(&self) -> &'static str {
        match self.names.as_slice() {
            [only] if only.contains(';') => {
                " (the file seems to be separated by `;`: aerofdi reads comma-separated files)"
            }
            [only] if only.contains('\t') => {
                " (the file seems to be separated by tabs: aerofdi reads comma-separated files)"
            }
            _ => "",
        }
    }

    /// The number in column `col` of `record` of the file `path`; an empty cell is a missing
    /// value (NaN).
    pub fn number(&self, path: &Path, record: &::csv::StringRecord, col: usize) -> Result<f64> {
        let text = record.get(col).unwrap_or("").trim();
        if text.is_empty() {
            return Ok(f64::NAN);
        }
        text.parse::<f64>().map_err(|_| {
            let line = record.position().map_or(0, |p| p.line());
            Error::data_at(
                path,
                Row::Line(line),
                Some(excerpt(self.names.get(col).map_or("?", String::as_str))),
                DataErrorKind::NotANumber {
                    text: excerpt(text),
                },
            )
        })
    }
}

/// Longest excerpt of a file's text that an error message quotes, in characters.
const EXCERPT_CHARS: usize = 200;

/// `text`, cut to [`EXCERPT_CHARS`] characters with its full length said, for error messages.
pub(crate) fn excerpt(text: &str) -> String {
    match text.char_indices().nth(EXCERPT_CHARS) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… ({} bytes in all)", &text[..end], text.len()),
    }
}

/// A CSV reader's error: an I/O error as such, anything else (a ragged row, bad UTF-8) as an
/// unreadable file.
pub(crate) fn csv_error(path: &Path, e: ::csv::Error) -> Error {
    match e.kind() {
        ::csv::ErrorKind::Io(_) => match e.into_kind() {
            ::csv::ErrorKind::Io(io) => Error::io(path, io),
            _ => unreachable!("kind checked above"),
        },
        _ => unreadable(path, e),
    }
}

/// The description of a CSV file: its columns, rows and first values.
fn description(path: &Path) -> Result<String> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::data::{Flight, read_csv};
    use std::io::Write;

    const CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.1
use_when = "speed > 10"

[[sensors]]
name = "a"

[[sensors]]
name = "b"

[[inputs]]
name = "c"
"#;

    fn config() -> Config {
        Config::parse(CONFIG, Path::new("c.toml")).unwrap()
    }

    fn write(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::Builder::new().suffix(".csv").tempfile().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    fn read(text: &str) -> Result<Flight> {
        let f = write(text);
        read_csv(f.path(), &config())
    }

    fn error_of(text: &str) -> String {
        read(text).unwrap_err().to_string()
    }

    /// The row, column and kind of the data error of `text`.
    fn kind_of(text: &str) -> (Option<Row>, Option<String>, DataErrorKind) {
        match read(text).unwrap_err() {
            Error::Data {
                row, column, kind, ..
            } => (row, column, kind),
            other => panic!("not a data error: {other:?}"),
        }
    }

    #[test]
    fn reads_columns_in_any_order_and_applies_the_rule() {
        let f =
            read("extra,c,b,t,a,speed\n9,1,2,0.0,3,5\n9,4,5,0.1,6,20\n9,7,8,0.2,9,30\n").unwrap();
        assert_eq!(f.time, vec![0.0, 0.1, 0.2]);
        assert_eq!(f.x, vec![3.0, 2.0, 6.0, 5.0, 9.0, 8.0]);
        assert_eq!(f.u, vec![1.0, 4.0, 7.0]);
        assert_eq!(f.used, vec![false, true, true]);
        assert_eq!(f.used_rows(), 2);
    }

    #[test]
    fn missing_values_in_unused_rows_are_allowed() {
        let f = read("t,a,b,c,speed\n0,,nan,1,0\n0.1,1,2,3,11\n").unwrap();
        assert!(f.x[0].is_nan() && f.x[1].is_nan());
    }

    #[test]
    fn missing_column_is_named() {
        let (row, column, kind) = kind_of("t,a,c,speed\n0,1,2,3\n");
        assert_eq!((row, column.as_deref()), (None, Some("b")));
        assert!(
            matches!(&kind, DataErrorKind::MissingColumn { role, .. } if role == "sensor"),
            "{kind:?}"
        );
        let msg = error_of("t,a,c,speed\n0,1,2,3\n");
        assert!(
            msg.contains(".csv: column `b` (sensor) not found; the header has: t, a, c, speed"),
            "{msg}"
        );
    }

    #[test]
    fn non_numeric_cell_is_located() {
        let (row, column, kind) = kind_of("t,a,b,c,speed\n0,1,2,3,20\n0.1,1,x2,3,20\n");
        assert_eq!((row, column.as_deref()), (Some(Row::Line(3)), Some("b")));
        assert_eq!(kind, DataErrorKind::NotANumber { text: "x2".into() });
        let msg = error_of("t,a,b,c,speed\n0,1,2,3,20\n0.1,1,x2,3,20\n");
        assert!(
            msg.contains("line 3, column `b`: `x2` is not a number"),
            "{msg}"
        );
    }

    #[test]
    fn non_finite_values_in_used_rows_are_counted_and_located() {
        let (_, _, kind) = kind_of("t,a,b,c,speed\n0,1,2,3,20\n0.1,inf,2,,20\n0.2,NaN,2,3,20\n");
        let DataErrorKind::MissingValues { count, cells } = kind else {
            panic!("not missing values: {kind:?}");
        };
        assert_eq!(count, 3);
        let cells: Vec<(Row, &str, String)> = cells
            .iter()
            .map(|c| (c.row, c.column.as_str(), c.value.to_string()))
            .collect();
        assert_eq!(
            cells,
            [
                (Row::Line(3), "a", "inf".to_string()),
                (Row::Line(3), "c", "NaN".to_string()),
                (Row::Line(4), "a", "NaN".to_string())
            ]
        );
        let msg = error_of("t,a,b,c,speed\n0,1,2,3,20\n0.1,inf,2,,20\n0.2,NaN,2,3,20\n");
        assert!(
            msg.contains(
                "3 missing or non-finite value(s) in rows the sample rule uses: line 3 column \
                 `a` (inf), line 3 column `c` (NaN), line 4 column `a` (NaN)"
            ),
            "{msg}"
        );
    }

    #[test]
    fn time_must_increase() {
        let (row, column, kind) =
            kind_of("t,a,b,c,speed\n0,1,2,3,20\n0.1,1,2,3,20\n0.1,1,2,3,20\n");
        assert_eq!((row, column.as_deref()), (Some(Row::Line(4)), Some("t")));
        assert_eq!(
            kind,
            DataErrorKind::TimeNotIncreasing {
                time: 0.1,
                previous: 0.1
            }
        );
    }

    #[test]
    fn time_step_must_match_the_config() {
        let (_, _, kind) = kind_of("t,a,b,c,speed\n0,1,2,3,20\n0.2,1,2,3,20\n0.4,1,2,3,20\n");
        assert_eq!(
            kind,
            DataErrorKind::TimeStep {
                median: 0.2,
                sample_time: 0.1
            }
        );
    }

    #[test]
    fn a_flight_without_used_rows_is_an_error() {
        let (_, _, kind) = kind_of("t,a,b,c,speed\n0,1,2,3,0\n0.1,1,2,3,0\n");
        assert_eq!(
            kind,
            DataErrorKind::NoUsedRows {
                rule: "speed > 10".into(),
                rows: 2,
                missing: 0
            }
        );
    }

    #[test]
    fn ragged_rows_are_reported() {
        let (_, _, kind) = kind_of("t,a,b,c,speed\n0,1,2,3,20\n0.1,1,2\n");
        assert!(
            matches!(&kind, DataErrorKind::Unreadable { detail }
                if detail.contains("line: 3") && detail.contains("3 fields")),
            "{kind:?}"
        );
    }

    #[test]
    fn missing_file_names_the_path() {
        let e = read_csv(Path::new("/nonexistent/f.csv"), &config()).unwrap_err();
        assert!(
            matches!(&e, Error::Io { path, .. } if path == Path::new("/nonexistent/f.csv")),
            "{e:?}"
        );
    }
}
