//! Force readings per state and direction that replace the paper's flat f_ideal·(1 ± tol)
//! (§7.2.3 leaves the bounds to be "determined empirically based on experimentation"): from
//! pushes recorded in the cell (`fo calibrate`) or from a model of what the cell does not
//! know. A plan records the intervals it was planned with.

use fo_geom::Rotation;
use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// The force readings of one stable state reached by one rotation direction (N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceInterval {
    /// The stable state (id).
    pub state: usize,
    /// The direction the part turned to reach it.
    pub direction: Rotation,
    /// Lowest force read just before the step (N).
    pub lo_n: f64,
    /// Highest force read just before the step (N).
    pub hi_n: f64,
}

/// Force intervals for some states and directions; the others keep the model's
/// f_ideal·(1 ± tolerance).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceIntervals {
    /// Where the intervals come from (a file, a calibration), for the plan's reader.
    pub source: String,
    /// The intervals, at most one per state and direction.
    pub intervals: Vec<ForceInterval>,
    /// The uncertainty model they were computed from, if they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<crate::uncertainty::Uncertainty>,
}

impl ForceIntervals {
    /// Checks the intervals against a part of `n` states: each state exists, each pair of
    /// state and direction once, 0 ≤ lo ≤ hi, finite.
    pub fn validate(&self, n: usize) -> Result<(), PlanError> {
        for (k, iv) in self.intervals.iter().enumerate() {
            let bad = |why: &'static str| PlanError::BadForceInterval {
                state: iv.state,
                direction: iv.direction,
                lo_n: iv.lo_n,
                hi_n: iv.hi_n,
                why,
            };
            if iv.state >= n {
                return Err(bad("the part has no such state"));
            }
            if !(iv.lo_n.is_finite() && iv.hi_n.is_finite()) {
                return Err(bad("the bounds must be finite"));
            }
            if !(0.0 <= iv.lo_n && iv.lo_n <= iv.hi_n) {
                return Err(bad("the bounds must satisfy 0 ≤ lo ≤ hi"));
            }
            if self.intervals[..k]
                .iter()
                .any(|o| o.state == iv.state && o.direction == iv.direction)
            {
                return Err(bad("given twice"));
            }
        }
        Ok(())
    }

    /// The interval of `state` reached by `direction`, if given.
    #[must_use]
    pub fn get(&self, state: usize, direction: Rotation) -> Option<[f64; 2]> {
        self.intervals
            .iter()
            .find(|iv| iv.state == state && iv.direction == direction)
            .map(|iv| [iv.lo_n, iv.hi_n])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(state: usize, lo_n: f64, hi_n: f64) -> ForceInterval {
        ForceInterval {
            state,
            direction: Rotation::Cw,
            lo_n,
            hi_n,
        }
    }

    #[test]
    fn bad_intervals_are_named() {
        for (ivs, why) in [
            (vec![iv(3, 0.1, 0.2)], "no such state"),
            (vec![iv(0, 0.3, 0.2)], "0 ≤ lo ≤ hi"),
            (vec![iv(0, -0.1, 0.2)], "0 ≤ lo ≤ hi"),
            (vec![iv(0, 0.1, f64::NAN)], "finite"),
            (vec![iv(1, 0.1, 0.2), iv(1, 0.1, 0.3)], "twice"),
        ] {
            let f = ForceIntervals {
                source: "t".into(),
                intervals: ivs,
                uncertainty: None,
            };
            let err = f.validate(3).unwrap_err().to_string();
            assert!(err.contains(why), "{err}");
        }
        let ok = ForceIntervals {
            source: "t".into(),
            intervals: vec![iv(0, 0.1, 0.2), iv(2, 0.0, 0.0)],
            uncertainty: None,
        };
        assert!(ok.validate(3).is_ok());
        assert_eq!(ok.get(2, Rotation::Cw), Some([0.0, 0.0]));
        assert_eq!(ok.get(2, Rotation::Ccw), None);
    }
}
