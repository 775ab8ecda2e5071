//! What a configuration reads from a flight file: the [`Plan`] of [`Wanted`] signals, in the
//! order every reader delivers them.

use crate::config::{Config, Source};

/// One signal a reader must deliver.
#[derive(Debug, Clone)]
pub struct Wanted {
    /// The configured name (or, for a sample-rule column that names no signal, the column).
    pub name: String,
    /// `sensor`, `input`, `signal` or `sample rule`, for error messages.
    pub role: &'static str,
    pub source: Source,
}

impl Wanted {
    /// The field to read: `source`, or the name.
    pub fn source_name(&self) -> &str {
        self.source.source.as_deref().unwrap_or(&self.name)
    }
}

/// What a configuration reads: sensors, inputs, `[[signals]]`, then sample-rule columns that name
/// none of them (read raw, with the default conversion and resampling).
#[derive(Debug, Clone)]
pub struct Plan {
    /// The time column of tables (`data.time_column`).
    pub time_column: String,
    pub wanted: Vec<Wanted>,
    pub n_x: usize,
    pub n_u: usize,
    /// For each condition of the sample rule, its signal in `wanted`.
    pub rule: Vec<usize>,
}

impl Plan {
    pub fn of(config: &Config) -> Plan {
        let role = |table: &str| match table {
            "sensors" => "sensor",
            "inputs" => "input",
            _ => "signal",
        };
        let mut wanted: Vec<Wanted> = config
            .named_sources()
            .into_iter()
            .map(|(table, name, source)| Wanted {
                name: name.to_string(),
                role: role(table),
                source,
            })
            .collect();
        let mut rule = Vec::new();
        for column in config.data.use_when.iter().flat_map(|r| r.columns()) {
            let k = match wanted.iter().position(|w| w.name == column) {
                Some(k) => k,
                None => {
                    wanted.push(Wanted {
                        name: column.to_string(),
                        role: "sample rule",
                        source: Source::default(),
                    });
                    wanted.len() - 1
                }
            };
            rule.push(k);
        }
        Plan {
            time_column: config.data.time_column.clone(),
            wanted,
            n_x: config.sensors.len(),
            n_u: config.inputs.len(),
            rule,
        }
    }
}
