//! Sensor action ranges (paper §4.4, eq. 3): for a state i, the contiguous ranges of CCW
//! rotations θ that take it to the same state with the same rotation direction.

use std::f64::consts::TAU;

use crate::angle::wrap_2pi;
use crate::error::GeomError;
use crate::push::{PushModel, Rotation};

/// An open interval of actions θ ∈ (start, start + width) (rad, CCW rotation of the part before
/// the next push) that all take one state to `to_state` via `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionRange {
    /// Start of the range (rad, in [0, 2π)).
    pub start_rad: f64,
    /// Width of the range (rad, > 0); the range may wrap past 2π.
    pub width_rad: f64,
    /// State reached.
    pub to_state: usize,
    /// Rotation direction sensed.
    pub direction: Rotation,
}

impl ActionRange {
    /// The midpoint of the range (rad, in [0, 2π)).
    #[must_use]
    pub fn midpoint_rad(&self) -> f64 {
        wrap_2pi(self.start_rad + self.width_rad / 2.0)
    }

    /// Whether θ (rad) lies strictly inside the range.
    #[must_use]
    pub fn contains(&self, theta_rad: f64) -> bool {
        let offset = wrap_2pi(theta_rad - self.start_rad);
        offset > 0.0 && offset < self.width_rad
    }
}

impl PushModel {
    /// The 2n sensor action ranges of state `from` (paper eq. 3), ordered by start angle. From
    /// state i the push starts at φ = ψ_i − θ, so the CW resting range (lo_j, ψ_j) of state j maps
    /// to θ ∈ (ψ_i − ψ_j, ψ_i − lo_j) and the CCW range (ψ_j, hi_j) to θ ∈ (ψ_i − hi_j, ψ_i − ψ_j).
    /// Together they tile the circle.
    pub fn action_ranges(&self, from: usize) -> Result<Vec<ActionRange>, GeomError> {
        let psi_i = self.state(from)?.psi_rad;
        let mut ranges: Vec<ActionRange> = self
            .states()
            .iter()
            .flat_map(|s| {
                Rotation::BOTH.map(|direction| {
                    let (lo, hi) = s.resting_range(direction);
                    ActionRange {
                        start_rad: wrap_2pi(psi_i - hi),
                        width_rad: (hi - lo).min(TAU),
                        to_state: s.id,
                        direction,
                    }
                })
            })
            .collect();
        ranges.sort_by(|a, b| a.start_rad.total_cmp(&b.start_rad));
        Ok(ranges)
    }
}
