//! The sample rule of `[data] sample_rule`: conditions on columns joined by `and`, parsed from
//! and written as text (e.g. `"Dadc1_tas > 100 and Dadc1_alt >= 1000"`).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::RuleError;

/// Comparison operator of a [`Condition`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Comparison {
    Greater,
    GreaterEqual,
    Less,
    LessEqual,
}

impl Comparison {
    fn symbol(self) -> &'static str {
        match self {
            Comparison::Greater => ">",
            Comparison::GreaterEqual => ">=",
            Comparison::Less => "<",
            Comparison::LessEqual => "<=",
        }
    }
}

/// `column op value`, e.g. `Dadc1_tas > 100`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    pub column: String,
    pub comparison: Comparison,
    pub value: f64,
}

impl Condition {
    /// True when `x` satisfies the condition; a non-finite comparison (NaN) is false.
    pub fn holds(&self, x: f64) -> bool {
        match self.comparison {
            Comparison::Greater => x > self.value,
            Comparison::GreaterEqual => x >= self.value,
            Comparison::Less => x < self.value,
            Comparison::LessEqual => x <= self.value,
        }
    }
}

/// The sample rule: conditions joined by `and`; a row is used when all of them hold.
///
/// Written and read as text, e.g. `"Dadc1_tas > 100 and Dadc1_alt >= 1000"`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRule {
    pub conditions: Vec<Condition>,
}

impl SampleRule {
    /// Whether a row is used: every condition holds on its column's value. `columns[k]` is
    /// where the column of condition `k` is, `value(c)` the row's value in column `c`.
    pub fn holds(&self, columns: &[usize], value: impl Fn(usize) -> f64) -> bool {
        self.conditions
            .iter()
            .zip(columns)
            .all(|(condition, &c)| condition.holds(value(c)))
    }

    /// Parses `column op number [and column op number ...]`.
    pub fn parse(text: &str) -> Result<SampleRule, RuleError> {
        let mut conditions = Vec::new();
        let rule = || text.to_string();
        for part in split_and(text) {
            let tokens: Vec<&str> = part.split_whitespace().collect();
            let [column, op, value] = tokens[..] else {
                return Err(RuleError::NotACondition { rule: rule(), part });
            };
            let comparison = match op {
                ">" => Comparison::Greater,
                ">=" => Comparison::GreaterEqual,
                "<" => Comparison::Less,
                "<=" => Comparison::LessEqual,
                _ => {
                    return Err(RuleError::UnknownComparison {
                        rule: rule(),
                        comparison: op.to_string(),
                    });
                }
            };
            let value: f64 = value.parse().map_err(|_| RuleError::NotANumber {
                rule: rule(),
                value: value.to_string(),
            })?;
            if !value.is_finite() {
                return Err(RuleError::NotFinite {
                    rule: rule(),
                    value,
                });
            }
            conditions.push(Condition {
                column: column.to_string(),
                comparison,
                value,
            });
        }
        if conditions.is_empty() {
            return Err(RuleError::Empty);
        }
        Ok(SampleRule { conditions })
    }

    /// The columns the rule reads.
    pub fn columns(&self) -> impl Iterator<Item = &str> {
        self.conditions.iter().map(|c| c.column.as_str())
    }
}

/// Splits on the word `and` (whitespace-separated), keeping empty parts so that they error.
fn split_and(text: &str) -> Vec<String> {
    let mut parts = vec![String::new()];
    for token in text.split_whitespace() {
        if token == "and" {
            parts.push(String::new());
        } else if let Some(last) = parts.last_mut() {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(token);
        }
    }
    if parts.len() == 1 && parts[0].is_empty() {
        parts.clear();
    }
    parts
}

impl fmt::Display for SampleRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, c) in self.conditions.iter().enumerate() {
            if k > 0 {
                f.write_str(" and ")?;
            }
            write!(f, "{} {} {}", c.column, c.comparison.symbol(), c.value)?;
        }
        Ok(())
    }
}

impl Serialize for SampleRule {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for SampleRule {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        SampleRule::parse(&text).map_err(serde::de::Error::custom)
    }
}
