//! Which planning strategy to run: the optimal planner or the greedy one (as named in plan
//! files).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// Which planner to run (serde, as in plan files: `"optimal"`, `"greedy"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Minimal worst-case length (paper §5.1). The default.
    #[default]
    Optimal,
    /// The greedy polynomial planner (paper §6.4).
    Greedy,
}

impl Algorithm {
    /// `"optimal"` or `"greedy"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Optimal => "optimal",
            Self::Greedy => "greedy",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algorithm {
    type Err = PlanError;
    fn from_str(s: &str) -> Result<Self, PlanError> {
        match s {
            "optimal" => Ok(Self::Optimal),
            "greedy" => Ok(Self::Greedy),
            other => Err(PlanError::UnknownPlanner(other.to_owned())),
        }
    }
}
