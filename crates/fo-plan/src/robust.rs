//! Force intervals from an uncertainty model ([`crate::Uncertainty`]): each state's and
//! direction's interval is the range of its ideal force over the set of cells the model
//! allows, widened by the sensor's noise and a safety margin.
//!
//! The ideal force is linear in μ (every patch's friction is μ times its normal force, so the
//! limit surface and the fence force it balances scale with μ): the friction range scales the
//! nominal forces exactly. The centre of mass is sampled at the square's corners, edge
//! midpoints and centre, and the pressure's uniform share at 0, ½ and 1 where it is unknown
//! ([`crate::PressureRange`]); a state is matched across samples by its hull edge.

use std::f64::consts::TAU;

use fo_geom::angle::wrap_2pi;
use fo_geom::{LimitSurfaceConfig, Mechanics, Part, PushModel, Rotation};
use nalgebra::Vector2;

use crate::error::PlanError;
use crate::intervals::{ForceInterval, ForceIntervals};
use crate::uncertainty::Uncertainty;

/// What the uncertainty does to the part beyond its forces.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UncertaintyReport {
    /// Nominal states that are not stable for some centre of mass in the set (their interval
    /// is over the centres for which they are).
    pub unstable_somewhere: Vec<usize>,
    /// Centres of mass of the set that make a stable state the nominal part lacks (mm,
    /// offsets): such a state may appear, and the plan does not know it.
    pub new_states_at_mm: Vec<[f64; 2]>,
    /// The farthest any end of a state's sensor action range (paper §4.3) moves over the
    /// centres of mass of the set (rad; 0 without a centre-of-mass range), ranges matched by
    /// the hull edges of their states and their direction. An action at least this far from
    /// every end of its overlap range (a plan with this minimum margin,
    /// [`crate::Planner::with_min_margin_rad`]) stays in the range for every centre of mass of
    /// the set: it holds in the intersection of their ranges.
    pub range_shift_rad: f64,
}

impl Uncertainty {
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
        let solve = *mechanics.limit_surface_config();
        for off in &offsets {
            let moved = if *off == Vector2::zeros() {
                part.clone()
            } else {
                let mut spec = part.to_spec();
                spec.center_of_mass_m = Some(part.center_of_mass() + off);
                Part::new(spec).map_err(|_| PlanError::BadUncertainty {
                    field: "center_of_mass_mm",
                    why: "moves the centre of mass out of the part",
                })?
            };
            for &uniform_share in self.pressure.uniform_shares() {
                let variant = if *off == Vector2::zeros() && uniform_share == 0.0 {
                    mechanics.clone()
                } else {
                    let config = LimitSurfaceConfig {
                        uniform_share,
                        ..solve
                    };
                    Mechanics::with_limit_surface(&moved, &config)
                };
                let forces = variant.ideal_forces()?;
                let states = variant.push_model().states();
                if uniform_share == 0.0 && *off != Vector2::zeros() {
                    report.range_shift_rad = report
                        .range_shift_rad
                        .max(range_shift_rad(model, variant.push_model())?);
                }
                if uniform_share == 0.0 {
                    for st in states {
                        if !model.states().iter().any(|s| s.hull_edge == st.hull_edge) {
                            report.new_states_at_mm.push([off.x * 1e3, off.y * 1e3]);
                        }
                    }
                }
                for (i, nominal) in model.states().iter().enumerate() {
                    let Some(k) = states.iter().position(|s| s.hull_edge == nominal.hull_edge)
                    else {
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

/// The farthest an end of a sensor action range of `nominal` moves in `moved` (the same part
/// with its centre of mass elsewhere; rad): states matched by hull edge, and ranges by the
/// matched state they reach and their direction. Ranges with no match (a state that is stable
/// in one and not the other) are left out: [`UncertaintyReport`] names those states.
fn range_shift_rad(nominal: &PushModel, moved: &PushModel) -> Result<f64, PlanError> {
    let to_nominal: Vec<Option<usize>> = moved
        .states()
        .iter()
        .map(|m| {
            nominal
                .states()
                .iter()
                .position(|s| s.hull_edge == m.hull_edge)
        })
        .collect();
    let apart = |a: f64, b: f64| {
        let d = wrap_2pi(a - b);
        d.min(TAU - d)
    };
    let mut shift: f64 = 0.0;
    for (k, matched) in to_nominal.iter().enumerate() {
        let Some(i) = *matched else { continue };
        let ours = nominal.action_ranges(i)?;
        for r in moved.action_ranges(k)? {
            let Some(to) = to_nominal.get(r.to_state).copied().flatten() else {
                continue;
            };
            let Some(n) = ours
                .iter()
                .find(|n| n.to_state == to && n.direction == r.direction)
            else {
                continue;
            };
            shift = shift
                .max(apart(n.start_rad, r.start_rad))
                .max(apart(n.start_rad + n.width_rad, r.start_rad + r.width_rad));
        }
    }
    Ok(shift)
}
