//! Force intervals from a model of what the cell does not know (paper §7.2.3: the flat
//! f_ideal·(1 ± tol) of §7.2.2 failed in §8.4 for a force just above every interval): the
//! belt's friction coefficient within a range, the centre of mass within a square around its
//! nominal place, and the sensor's noise. Each state's and direction's interval is the range of
//! its ideal force over that set, widened by a safety margin.
//!
//! The ideal force is linear in μ (every patch's friction is μ times its normal force, so the
//! limit surface and the fence force it balances scale with μ): the friction range scales the
//! nominal forces exactly. The centre of mass is sampled at the square's corners, edge
//! midpoints and centre; a state is matched across samples by its hull edge.

use fo_geom::{Mechanics, Part, Rotation};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::intervals::{ForceInterval, ForceIntervals};

/// What the cell does not know about a push. Every field has a default
/// ([`Uncertainty::default`]: nothing unknown but a 5 % margin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Uncertainty {
    /// The belt's friction coefficient lies in `[lo, hi]` (the paper's testbed: 0.30–0.44);
    /// `None`: the part's own μ.
    #[serde(deserialize_with = "lo_hi")]
    pub friction: Option<[f64; 2]>,
    /// The centre of mass lies within ± this of its nominal place along each axis (mm).
    pub center_of_mass_mm: f64,
    /// The sensor's force noise (standard deviation, N): intervals are widened by three.
    pub force_noise_n: f64,
    /// Relative safety margin on both ends. Default 0.05.
    pub margin: f64,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Self {
            friction: None,
            center_of_mass_mm: 0.0,
            force_noise_n: 0.0,
            margin: 0.05,
        }
    }
}

/// What the uncertainty does to the part beyond its forces.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UncertaintyReport {
    /// Nominal states that are not stable for some centre of mass in the set (their interval
    /// is over the centres for which they are).
    pub unstable_somewhere: Vec<usize>,
    /// Centres of mass of the set that make a stable state the nominal part lacks (mm,
    /// offsets): such a state may appear, and the plan does not know it.
    pub new_states_at_mm: Vec<[f64; 2]>,
}

/// A `[lo, hi]` pair, refusing any other number of elements (serde's fixed arrays would drop
/// the extra ones).
fn lo_hi<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
    let Some(values) = Option::<Vec<f64>>::deserialize(d)? else {
        return Ok(None);
    };
    match values[..] {
        [lo, hi] => Ok(Some([lo, hi])),
        _ => Err(serde::de::Error::invalid_length(
            values.len(),
            &"two numbers, [lo, hi]",
        )),
    }
}

impl Uncertainty {
    /// Checks the ranges: 0 < lo ≤ hi ≤ 2, the rest finite and ≥ 0, the margin below 1.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field: &'static str, why: &'static str| PlanError::BadUncertainty { field, why };
        if let Some([lo, hi]) = self.friction
            && !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi && hi <= 2.0)
        {
            return Err(bad("friction", "must be [lo, hi] with 0 < lo ≤ hi ≤ 2"));
        }
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !ok(self.center_of_mass_mm) {
            return Err(bad("center_of_mass_mm", "must be a finite number ≥ 0"));
        }
        if !ok(self.force_noise_n) {
            return Err(bad("force_noise_n", "must be a finite number ≥ 0"));
        }
        if !(ok(self.margin) && self.margin < 1.0) {
            return Err(bad("margin", "must be at least 0 and less than 1"));
        }
        Ok(())
    }

    /// The force intervals of the part of `mechanics` under this uncertainty, and what it
    /// does to the states. Fails when a centre of mass of the set leaves the part's hull.
    pub fn intervals(
        &self,
        mechanics: &Mechanics,
        source: &str,
    ) -> Result<(ForceIntervals, UncertaintyReport), PlanError> {
        self.validate()?;
        let part = mechanics.part();
        let model = mechanics.push_model();
        let nominal_mu = part.friction();
        let [mu_lo, mu_hi] = self.friction.unwrap_or([nominal_mu, nominal_mu]);
        let d = self.center_of_mass_mm * 1e-3;
        let offsets: Vec<Vector2<f64>> = if d > 0.0 {
            (-1..=1)
                .flat_map(|i| {
                    (-1..=1).map(move |j| Vector2::new(f64::from(i) * d, f64::from(j) * d))
                })
                .collect()
        } else {
            vec![Vector2::zeros()]
        };
        let n = model.n();
        let mut range = vec![[[f64::INFINITY, f64::NEG_INFINITY]; 2]; n];
        let mut report = UncertaintyReport::default();
        for off in &offsets {
            let variant = if *off == Vector2::zeros() {
                mechanics.clone()
            } else {
                let mut spec = part.to_spec();
                spec.center_of_mass_m = Some(part.center_of_mass() + off);
                let moved = Part::new(spec).map_err(|_| PlanError::BadUncertainty {
                    field: "center_of_mass_mm",
                    why: "moves the centre of mass out of the part",
                })?;
                Mechanics::new(&moved)
            };
            let forces = variant.ideal_forces()?;
            let states = variant.push_model().states();
            for st in states {
                if !model.states().iter().any(|s| s.hull_edge == st.hull_edge) {
                    report.new_states_at_mm.push([off.x * 1e3, off.y * 1e3]);
                }
            }
            for (i, nominal) in model.states().iter().enumerate() {
                let Some(k) = states.iter().position(|s| s.hull_edge == nominal.hull_edge) else {
                    if !report.unstable_somewhere.contains(&i) {
                        report.unstable_somewhere.push(i);
                    }
                    continue;
                };
                for (di, dir) in Rotation::BOTH.into_iter().enumerate() {
                    let f = forces[k].for_direction(dir) / nominal_mu;
                    let r = &mut range[i][di];
                    r[0] = r[0].min(f * mu_lo);
                    r[1] = r[1].max(f * mu_hi);
                }
            }
        }
        report.new_states_at_mm.dedup();
        let noise = 3.0 * self.force_noise_n;
        let intervals = (0..n)
            .flat_map(|i| {
                Rotation::BOTH
                    .into_iter()
                    .enumerate()
                    .map(move |(di, d)| (i, di, d))
            })
            .filter(|&(i, di, _)| range[i][di][0].is_finite())
            .map(|(i, di, direction)| {
                let [lo, hi] = range[i][di];
                ForceInterval {
                    state: i,
                    direction,
                    lo_n: ((lo - noise) * (1.0 - self.margin)).max(0.0),
                    hi_n: (hi + noise) * (1.0 + self.margin),
                }
            })
            .collect();
        Ok((
            ForceIntervals {
                source: source.to_owned(),
                intervals,
                uncertainty: Some(*self),
            },
            report,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_ranges_are_named() {
        for (u, field) in [
            (
                Uncertainty {
                    friction: Some([0.4, 0.3]),
                    ..Uncertainty::default()
                },
                "friction",
            ),
            (
                Uncertainty {
                    friction: Some([0.0, 0.3]),
                    ..Uncertainty::default()
                },
                "friction",
            ),
            (
                Uncertainty {
                    center_of_mass_mm: -1.0,
                    ..Uncertainty::default()
                },
                "center_of_mass_mm",
            ),
            (
                Uncertainty {
                    margin: 1.0,
                    ..Uncertainty::default()
                },
                "margin",
            ),
        ] {
            let err = u.validate().unwrap_err().to_string();
            assert!(err.contains(field), "{err}");
        }
    }

    #[test]
    fn a_friction_range_is_exactly_two_numbers() {
        let parse = |text: &str| serde_json::from_str::<Uncertainty>(text).map(|u| u.friction);
        assert_eq!(
            parse(r#"{"friction": [0.3, 0.44]}"#).ok(),
            Some(Some([0.3, 0.44]))
        );
        assert_eq!(parse(r#"{"margin": 0.1}"#).ok(), Some(None));
        assert_eq!(parse(r#"{"friction": null}"#).ok(), Some(None));
        for text in [
            r#"{"friction": [0.3, 0.44, 0.5]}"#,
            r#"{"friction": [0.3]}"#,
            r#"{"friction": []}"#,
        ] {
            let err = parse(text).unwrap_err().to_string();
            assert!(err.contains("[lo, hi]"), "{text}: {err}");
        }
    }
}
