//! The physics check (paper §4.1 push function against simulation): pushes from facing angles
//! spread over the circle, clear of basin boundaries and stable angles, each compared with the
//! push model; agreement rates and force-ratio statistics per stable state and direction.

use std::f64::consts::TAU;

use rayon::prelude::*;

use fo_geom::angle::{circular_distance, wrap_2pi};
use fo_geom::{PushModel, Rotation};

use crate::error::SimError;
use crate::push::{PushReport, Pusher};

/// Default distance kept from basin boundaries and stable angles (rad): 3°.
pub const DEFAULT_MARGIN_RAD: f64 = 3.0 * std::f64::consts::PI / 180.0;

/// Sub-intervals narrower than four times this (rad, 1°) between critical angles are skipped.
const MIN_MARGIN_RAD: f64 = std::f64::consts::PI / 180.0;

/// `count` facing angles (rad, [0, 2π)) spread evenly over the circle, kept `margin_rad` from
/// every critical angle (stable angles ψ and basin boundaries): an angle closer than that moves
/// to the nearest admissible angle. Where two critical angles are closer than 2·margin, the
/// sub-interval between them keeps a quarter of its width from both ends instead, or is skipped
/// when that would be under 1°.
#[must_use]
pub fn check_angles(model: &PushModel, count: usize, margin_rad: f64) -> Vec<f64> {
    let mut critical: Vec<f64> = model
        .states()
        .iter()
        .flat_map(|s| [wrap_2pi(s.psi_rad), wrap_2pi(s.basin.lo_rad)])
        .collect();
    critical.sort_by(f64::total_cmp);
    critical.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let k = critical.len();
    // Admissible closed intervals [a, b], unwrapped so that a ≤ b (b may pass 2π).
    let allowed: Vec<(f64, f64)> = (0..k)
        .filter_map(|j| {
            let lo = critical[j];
            let hi = if j + 1 < k {
                critical[j + 1]
            } else {
                critical[0] + TAU
            };
            let width = hi - lo;
            let m = if width >= 2.0 * margin_rad + 1e-9 {
                margin_rad
            } else {
                0.25 * width
            };
            (m >= MIN_MARGIN_RAD.min(margin_rad) || m == margin_rad).then_some((lo + m, hi - m))
        })
        .collect();
    (0..count)
        .map(|i| {
            let phi = (i as f64 + 0.5) * TAU / count as f64;
            let mut best = (f64::INFINITY, phi);
            for &(a, b) in &allowed {
                let offset = wrap_2pi(phi - a);
                if offset <= b - a {
                    return wrap_2pi(phi);
                }
                for end in [a, b] {
                    let d = circular_distance(phi, end);
                    if d < best.0 {
                        best = (d, end);
                    }
                }
            }
            wrap_2pi(best.1)
        })
        .collect()
}

/// One checked angle: the push's report, or why it could not be simulated.
#[derive(Debug, Clone)]
pub struct CheckRow {
    /// Facing angle (rad).
    pub facing_rad: f64,
    /// The push (its wrench samples dropped to keep the check small), or the error.
    pub result: Result<PushReport, SimError>,
}

impl CheckRow {
    /// Final state and true direction both as the model predicts.
    #[must_use]
    pub fn agrees(&self) -> bool {
        self.result
            .as_ref()
            .is_ok_and(|r| r.state_agrees() && r.direction_agrees())
    }
}

/// Force before the step ÷ ideal force over the pushes that landed on one state in one
/// direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceRatioStats {
    /// The state.
    pub state: usize,
    /// The arrival direction.
    pub direction: Rotation,
    /// Pushes counted.
    pub count: usize,
    /// Mean ratio.
    pub mean: f64,
    /// Smallest ratio.
    pub min: f64,
    /// Largest ratio.
    pub max: f64,
}

/// The result of a physics check.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// One row per facing angle, in the order checked.
    pub rows: Vec<CheckRow>,
}

impl CheckReport {
    fn fraction(&self, ok: impl Fn(&PushReport) -> bool) -> f64 {
        if self.rows.is_empty() {
            return 1.0;
        }
        let n = self
            .rows
            .iter()
            .filter(|r| r.result.as_ref().is_ok_and(&ok))
            .count();
        n as f64 / self.rows.len() as f64
    }

    /// Fraction of pushes whose final state is the model's.
    #[must_use]
    pub fn state_agreement(&self) -> f64 {
        self.fraction(PushReport::state_agrees)
    }

    /// Fraction of pushes whose true direction is the model's.
    #[must_use]
    pub fn direction_agreement(&self) -> f64 {
        self.fraction(PushReport::direction_agrees)
    }

    /// Fraction of pushes whose sensed direction is the model's.
    #[must_use]
    pub fn sensed_agreement(&self) -> f64 {
        self.fraction(|r| r.direction_sensed == r.expected.direction)
    }

    /// The smallest of the three agreement fractions.
    #[must_use]
    pub fn agreement(&self) -> f64 {
        self.state_agreement()
            .min(self.direction_agreement())
            .min(self.sensed_agreement())
    }

    /// Force-ratio statistics per (state, direction) that occurred, by state then CW first.
    #[must_use]
    pub fn force_ratio_stats(&self) -> Vec<ForceRatioStats> {
        let mut groups: Vec<((usize, Rotation), Vec<f64>)> = Vec::new();
        for r in self.rows.iter().filter_map(|r| r.result.as_ref().ok()) {
            let (Some(d), Some(q)) = (r.direction_true, r.force_ratio()) else {
                continue;
            };
            let key = (r.final_state, d);
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, v)) => v.push(q),
                None => groups.push((key, vec![q])),
            }
        }
        groups.sort_by_key(|(k, _)| *k);
        groups
            .into_iter()
            .map(|((state, direction), v)| ForceRatioStats {
                state,
                direction,
                count: v.len(),
                mean: v.iter().sum::<f64>() / v.len() as f64,
                min: v.iter().copied().fold(f64::INFINITY, f64::min),
                max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            })
            .collect()
    }
}

/// Pushes from each of `angles_rad` in parallel (each with the configured sensor seed) and
/// collects the reports, wrench samples dropped.
#[must_use]
pub fn run_check(pusher: &Pusher, angles_rad: &[f64]) -> CheckReport {
    let rows = angles_rad
        .par_iter()
        .map(|&facing_rad| CheckRow {
            facing_rad,
            result: pusher.push(facing_rad).map(|mut r| {
                r.samples = Vec::new();
                r.true_wrench = Vec::new();
                r
            }),
        })
        .collect();
    CheckReport { rows }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fo_geom::{Part, PartSpec};
    use nalgebra::Point2;

    #[test]
    fn angles_keep_clear_of_critical_angles() {
        let part = Part::new(PartSpec {
            name: "block".into(),
            outline_m: vec![
                Point2::new(0.0, 0.0),
                Point2::new(0.04, 0.0),
                Point2::new(0.04, 0.02),
                Point2::new(0.0, 0.02),
            ],
            center_of_mass_m: None,
            mass_kg: 0.2,
            friction: 0.37,
        })
        .expect("valid");
        let model = PushModel::new(&part);
        let angles = check_angles(&model, 72, DEFAULT_MARGIN_RAD);
        assert_eq!(angles.len(), 72);
        for phi in angles {
            for s in model.states() {
                for c in [s.psi_rad, s.basin.lo_rad, s.basin.hi_rad] {
                    assert!(
                        circular_distance(phi, c) >= DEFAULT_MARGIN_RAD - 1e-12,
                        "{phi} near {c}"
                    );
                }
            }
            assert!(model.push(phi).is_ok_and(|o| o.direction.is_some()));
        }
    }
}
