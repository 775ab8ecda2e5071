//! Which rows of a flight are used: the sample rule on each grid row, its flight phases
//! ([`phase`]), and the rows a missing sensor or input excludes. Builds the [`Flight`].

use crate::config::Config;
use crate::data::{Flight, Plan, Signals, phase};
use crate::error::{DataErrorKind, Error, MissingCell, Result};

/// How many bad cells an error message lists before it only counts.
const LISTED: usize = 5;

/// Applies the sample rule and its phases to the signals. In a table a missing value in a row
/// the rule selects is a defect of the file and an error naming it; in a resampled log such a
/// row is only excluded and counted.
pub(crate) fn flight_of(signals: Signals, config: &Config, plan: &Plan) -> Result<Flight> {
    let (flight, selected_missing) = assemble(&signals, config, plan);
    if let Some(label) = &signals.row_label {
        let mut count = 0usize;
        let mut cells = Vec::new();
        for k in (0..flight.rows()).filter(|&k| selected_missing[k]) {
            for (w, col) in plan.wanted[..plan.n_x + plan.n_u]
                .iter()
                .zip(&signals.columns)
            {
                if !col[k].is_finite() {
                    count += 1;
                    if cells.len() < LISTED {
                        cells.push(MissingCell {
                            row: label(k),
                            column: w.source_name().to_string(),
                            value: col[k],
                        });
                    }
                }
            }
        }
        if count > 0 {
            return Err(Error::data(
                &signals.path,
                DataErrorKind::MissingValues { count, cells },
            ));
        }
    }
    check_used(flight, config)
}

/// Builds the flight from the signals: the missing mask, the rule, its phases. Also returns the
/// rows that would be used but for a missing sensor or input.
fn assemble(signals: &Signals, config: &Config, plan: &Plan) -> (Flight, Vec<bool>) {
    let rows = signals.time.len();
    let cols = &signals.columns;
    let (n_x, n_u) = (plan.n_x, plan.n_u);
    let mut flight = Flight {
        path: signals.path.clone(),
        x: Vec::with_capacity(rows * n_x),
        u: Vec::with_capacity(rows * n_u),
        used: Vec::with_capacity(rows),
        missing: Vec::with_capacity(rows),
        time: signals.time.clone(),
        n_x,
        n_u,
    };
    let rule = config.data.use_when.as_ref();
    let mut rule_true = Vec::with_capacity(rows);
    for k in 0..rows {
        flight.x.extend(cols[..n_x].iter().map(|s| s[k]));
        flight.u.extend(cols[n_x..n_x + n_u].iter().map(|s| s[k]));
        let missing = cols[..n_x + n_u].iter().any(|s| !s[k].is_finite());
        flight.missing.push(missing);
        rule_true.push(rule.is_none_or(|r| r.holds(&plan.rule, |i| cols[i][k])));
    }
    let in_phase = phase::phases(
        &rule_true,
        config.data.sample_time,
        config.data.min_duration_s,
        config.data.bridge_gaps_s,
    );
    let mut selected_missing = Vec::with_capacity(rows);
    for k in 0..rows {
        let rule_values_finite = plan.rule.iter().all(|&i| cols[i][k].is_finite());
        let selected = in_phase[k] && rule_values_finite;
        flight.used.push(selected && !flight.missing[k]);
        selected_missing.push(selected && flight.missing[k]);
    }
    (flight, selected_missing)
}

/// A flight in which no row is used is an error.
fn check_used(flight: Flight, config: &Config) -> Result<Flight> {
    if flight.used_rows() > 0 {
        return Ok(flight);
    }
    let rule = config
        .data
        .use_when
        .as_ref()
        .map_or("(all rows)".to_string(), |r| r.to_string());
    Err(Error::data(
        &flight.path,
        DataErrorKind::NoUsedRows {
            rule,
            rows: flight.rows(),
            missing: flight.missing_rows(),
        },
    ))
}
