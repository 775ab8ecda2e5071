//! Flights from columns in memory (a pandas DataFrame, a NumPy record array): the same checks,
//! conversions and sample rule as a table file with those columns, so a frame and the CSV file
//! it was read from give the same [`Flight`].

use std::path::Path;

use super::{Flight, Header, Plan, Table, flight_of, table_signals};
use crate::config::Config;
use crate::error::{DataErrorKind, Error, Result, Row};

/// A flight from named columns of equal length: the time column (`data.time_column`) and every
/// configured source, found by name as in a CSV header (extra columns are ignored); NaN is a
/// missing value. `name` stands for the flight's path in the flight and in error messages, which
/// name rows from 1.
pub fn flight_from_columns(
    name: &Path,
    config: &Config,
    columns: &[(String, Vec<f64>)],
) -> Result<Flight> {
    let plan = Plan::of(config);
    let header = Header::new(&::csv::StringRecord::from(
        columns.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
    ));
    let rows = columns.first().map_or(0, |(_, c)| c.len());
    if let Some((other, c)) = columns.iter().find(|(_, c)| c.len() != rows) {
        return Err(Error::data_in_column(
            name,
            other,
            DataErrorKind::UnequalLengths {
                rows: c.len(),
                first: columns[0].0.clone(),
                first_rows: rows,
            },
        ));
    }
    let find = |wanted: &str, role: &str| header.find(name, wanted, role);
    let time_col = find(&plan.time_column, "time column")?;
    let wanted: Vec<usize> = plan
        .wanted
        .iter()
        .map(|w| find(w.source_name(), w.role))
        .collect::<Result<_>>()?;
    let table = Table {
        time: columns[time_col].1.clone(),
        columns: wanted.iter().map(|&c| columns[c].1.clone()).collect(),
        time_name: columns[time_col].0.clone(),
        row_label: Box::new(|k| Row::Number(k + 1)),
    };
    let signals = table_signals(name, config, &plan, table)?;
    flight_of(signals, config, &plan)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONFIG: &str = r#"
[data]
time_column = "t"
sample_time = 0.1
use_when = "a > 0"
[[sensors]]
name = "a"
[[sensors]]
name = "b"
scale = 2.0
[[inputs]]
name = "u"
"#;

    fn config() -> Config {
        Config::parse(CONFIG, "c.toml".as_ref()).expect("the test configuration is valid")
    }

    fn frame(t: Vec<f64>, a: Vec<f64>) -> Vec<(String, Vec<f64>)> {
        let rows = t.len();
        vec![
            ("t".into(), t),
            ("extra".into(), vec![7.0; rows]),
            ("u".into(), (0..rows).map(|k| k as f64).collect()),
            ("b".into(), vec![1.5; rows]),
            ("a".into(), a),
        ]
    }

    #[test]
    fn columns_give_the_flight_a_csv_file_gives() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join("f.csv");
        std::fs::write(
            &path,
            "t,extra,u,b,a\n0,7,0,1.5,1\n0.1,7,1,1.5,-1\n0.2,7,2,1.5,3\n",
        )
        .expect("written");
        let from_file = crate::data::read_flight(&path, &config()).expect("read");
        let from_columns = flight_from_columns(
            &path,
            &config(),
            &frame(vec![0.0, 0.1, 0.2], vec![1.0, -1.0, 3.0]),
        )
        .expect("built");
        assert_eq!(from_file, from_columns);
        assert_eq!(from_columns.used, vec![true, false, true]);
        assert_eq!(from_columns.x_row(0), &[1.0, 3.0]);
    }

    #[test]
    fn bad_columns_are_named() {
        let mut missing = frame(vec![0.0, 0.1], vec![1.0, 1.0]);
        missing.retain(|(n, _)| n != "b");
        let e = flight_from_columns("frame".as_ref(), &config(), &missing).unwrap_err();
        assert!(
            matches!(&e, Error::Data { column: Some(c), kind: DataErrorKind::MissingColumn { role, .. }, .. }
                if c == "b" && role == "sensor"),
            "{e:?}"
        );
        let e = flight_from_columns(
            "frame".as_ref(),
            &config(),
            &frame(vec![0.0, f64::NAN], vec![1.0, 1.0]),
        )
        .unwrap_err();
        assert!(
            matches!(&e, Error::Data { row: Some(Row::Number(2)), column: Some(c), kind: DataErrorKind::TimeNotFinite, .. } if c == "t"),
            "{e:?}"
        );
        assert!(e.to_string().contains("row 2, column `t`"), "{e}");
        let mut hole = frame(vec![0.0, 0.1], vec![1.0, 1.0]);
        hole[3].1[1] = f64::NAN;
        let e = flight_from_columns("frame".as_ref(), &config(), &hole).unwrap_err();
        assert!(
            matches!(e.data_kind(), Some(DataErrorKind::MissingValues { count: 1, cells })
                if cells[0].row == Row::Number(2) && cells[0].column == "b"),
            "{e:?}"
        );
        let mut short = frame(vec![0.0, 0.1], vec![1.0, 1.0]);
        short[2].1.pop();
        let e = flight_from_columns("frame".as_ref(), &config(), &short).unwrap_err();
        assert!(
            matches!(&e, Error::Data { column: Some(c), kind: DataErrorKind::UnequalLengths { rows: 1, first_rows: 2, .. }, .. } if c == "u"),
            "{e:?}"
        );
    }
}
