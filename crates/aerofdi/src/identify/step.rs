//! The map steps of identification (`stages.rs` runs them; the errors name them).

use serde::{Deserialize, Serialize};

/// A map step of identification, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Step {
    Extent,
    Moments,
    Gram,
    Residuals,
    FaultFree,
    FalseAlarms,
}

impl Step {
    /// The step's name, as in the JSON of its summaries (`extent`, `moments`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Step::Extent => "extent",
            Step::Moments => "moments",
            Step::Gram => "gram",
            Step::Residuals => "residuals",
            Step::FaultFree => "fault-free",
            Step::FalseAlarms => "false-alarms",
        }
    }

    /// Whether the step reads the validation flights (all but the z-score's two).
    pub fn reads_validation(self) -> bool {
        !matches!(self, Step::Extent | Step::Moments)
    }
}
