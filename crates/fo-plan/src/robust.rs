//! Force intervals from an uncertainty model ([`crate::Uncertainty`]): each state's and
//! direction's interval is the range of its ideal force over the set of cells the model
//! allows, widened by the sensor's noise and a safety margin.
//!
//! The ideal force is linear in μ (every patch's friction is μ times its normal force, so the
//! limit surface and the fence force it balances scale with μ): the friction range scales the
//! nominal forces exactly. The centre of mass is sampled at the square's corners, edge
//! midpoints and centre, and the pressure's uniform share at 0, ½ and 1 where it is unknown
//! ([`crate::PressureRange`]); a state is matched across samples by its hull edge.

use fo_geom::{LimitSurfaceConfig, Mechanics, Part, Rotation};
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
