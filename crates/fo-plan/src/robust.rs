//! Force intervals from an uncertainty model ([`crate::Uncertainty`]): each state's and
//! direction's interval is the range of its ideal force over the set of cells the model
//! allows, widened by the sensor's noise and a safety margin.
//!
//! The ideal force is linear in μ (every patch's friction is μ times its normal force, so the
//! limit surface and the fence force it balances scale with μ): the friction range scales the
//! nominal forces exactly. The centre of mass is sampled at the square's corners, edge
//! midpoints and centre, and the pressure's uniform share at 0, ½ and 1 where it is unknown
//! ([`crate::PressureRange`]); a state is matched across samples by its hull edge.

use std::collections::BTreeMap;
use std::f64::consts::TAU;

use fo_geom::angle::wrap_2pi;
use fo_geom::{LimitSurfaceConfig, Mechanics, Part, PushModel, Rotation};
use nalgebra::Vector2;

use crate::error::PlanError;
use crate::intervals::{ForceInterval, ForceIntervals};
use crate::planner::Planner;
use crate::sensor::SensorModel;
use crate::sensor_kind::SensorKind;
use crate::uncertainty::Uncertainty;

/// What the uncertainty does to the part beyond its forces.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UncertaintyReport {
    /// Nominal states that are not stable for some centre of mass in the set (their interval
    /// is over the centres for which they are).
    pub unstable_somewhere: Vec<usize>,
    /// Centres of mass of the set that make a stable state the nominal part lacks (mm,
    /// offsets): such a state may appear ([`Uncertainty::planner`] plans for it).
    pub new_states_at_mm: Vec<[f64; 2]>,
    /// The farthest any end of a state's sensor action range (paper §4.3) moves over the
    /// centres of mass of the set (rad; 0 without a centre-of-mass range), ranges matched by
    /// the hull edges of their states and their direction. An action at least this far from
    /// every end of its overlap range (a plan with this minimum margin,
    /// [`crate::Planner::with_min_margin_rad`]) stays in the range for every centre of mass of
    /// the set: it holds in the intersection of their ranges. A conservative form of what
    /// [`Uncertainty::planner`] does exactly (its plans need no such margin), for a plan of the
    /// nominal part's states alone; it knows nothing of states that appear.
    pub range_shift_rad: f64,
}

/// The force range of one hull edge, per direction (index 0 = CW, 1 = CCW; N, before noise
/// and margin): its ideal forces over every sample of the set for which the edge is stable.
type EdgeRange = [[f64; 2]; 2];

/// Most centre-of-mass samples a plan for them is made with (the square's corners, edge
/// midpoints and centre).
const SAMPLES: usize = 9;

impl Uncertainty {
    /// The force intervals of the part of `mechanics` under this uncertainty, and what it
    /// does to the states. Fails when a centre of mass of the set leaves the part's hull.
    pub fn intervals(
        &self,
        mechanics: &Mechanics,
        source: &str,
    ) -> Result<(ForceIntervals, UncertaintyReport), PlanError> {
        let (ranges, report) = self.edge_ranges(mechanics)?;
        let edges: Vec<usize> = mechanics
            .push_model()
            .states()
            .iter()
            .map(|s| s.hull_edge)
            .collect();
        Ok((self.intervals_of(&edges, &ranges, source), report))
    }

    /// The centres of mass of the set as the part with its centre of mass there, each with its
    /// offset (mm), the part itself first: the square's corners and centre, and its edge
    /// midpoints when all nine samples have at most 64 stable states in all. The corners hold
    /// the extremes of what moves: a basin ends where a vertex faces the fence, at the angle of
    /// (vertex − centre of mass), and such an angle is extreme over a square at its corners
    /// (its level sets are lines through the vertex); an edge is stable in a strip, so it is
    /// stable over the square when it is at all four corners. Without a centre-of-mass range,
    /// only the part itself. Fails with [`PlanError::TooManyVariantStates`] past 64 states
    /// with the corners and the centre alone.
    pub fn centres_of_mass(
        &self,
        mechanics: &Mechanics,
    ) -> Result<Vec<([f64; 2], Mechanics)>, PlanError> {
        self.validate()?;
        let d = self.center_of_mass_mm;
        if d == 0.0 {
            return Ok(vec![([0.0, 0.0], mechanics.clone())]);
        }
        // The centre first, then the corners, then the edge midpoints.
        let offsets = [
            [0.0, 0.0],
            [-d, -d],
            [d, -d],
            [d, d],
            [-d, d],
            [0.0, -d],
            [d, 0.0],
            [0.0, d],
            [-d, 0.0],
        ];
        let mut variants = offsets[..SAMPLES]
            .iter()
            .map(|&offset| Ok((offset, moved_mechanics(mechanics, offset)?)))
            .collect::<Result<Vec<_>, PlanError>>()?;
        let count = |v: &[([f64; 2], Mechanics)]| -> usize {
            v.iter().map(|(_, m)| m.push_model().n()).sum()
        };
        if count(&variants) > 64 {
            variants.truncate(5);
        }
        if count(&variants) > 64 {
            return Err(PlanError::TooManyVariantStates {
                states: variants.iter().map(|(_, m)| m.push_model().n()).collect(),
            });
        }
        Ok(variants)
    }

    /// The planner of the part of `mechanics` for `sensor` under this uncertainty (paper
    /// §7.2.3), with force intervals (for `force`) from it. With a centre-of-mass range, it is
    /// the planner of the centres of mass of [`Uncertainty::centres_of_mass`]
    /// ([`Planner::for_variants`]): each state's interval is that of its hull edge over every
    /// centre of mass of the set, so a reading tells the edge whatever the centre of mass, and
    /// states stable for only some centres of mass are planned for where they are. Without
    /// one, the part's own planner. Fails as [`Uncertainty::intervals`] and
    /// [`Uncertainty::centres_of_mass`].
    pub fn planner(
        &self,
        mechanics: &Mechanics,
        sensor: SensorModel,
        source: &str,
    ) -> Result<(Planner, UncertaintyReport), PlanError> {
        let (ranges, report) = self.edge_ranges(mechanics)?;
        let variants = self.centres_of_mass(mechanics)?;
        let planner = if variants.len() > 1 {
            let refs: Vec<(&Mechanics, [f64; 2])> = variants.iter().map(|(o, m)| (m, *o)).collect();
            Planner::for_variants(&refs, sensor)?
        } else {
            Planner::new(mechanics, sensor)?
        };
        if sensor.kind() != SensorKind::Force {
            return Ok((planner, report));
        }
        let edges: Vec<usize> = variants
            .iter()
            .flat_map(|(_, m)| m.push_model().states().iter().map(|s| s.hull_edge))
            .collect();
        let intervals = self.intervals_of(&edges, &ranges, source);
        Ok((planner.with_force_intervals(intervals)?, report))
    }

    /// The intervals of states on hull edges `edges` (per state id): their edge's range,
    /// widened by three times the noise and the relative margin.
    fn intervals_of(
        &self,
        edges: &[usize],
        ranges: &BTreeMap<usize, EdgeRange>,
        source: &str,
    ) -> ForceIntervals {
        let noise = 3.0 * self.force_noise_n;
        let intervals = edges
            .iter()
            .enumerate()
            .filter_map(|(i, e)| Some((i, ranges.get(e)?)))
            .flat_map(|(i, range)| {
                Rotation::BOTH
                    .into_iter()
                    .zip(range)
                    .map(move |(direction, r)| (i, direction, *r))
            })
            .filter(|(_, _, [lo, _])| lo.is_finite())
            .map(|(state, direction, [lo, hi])| ForceInterval {
                state,
                direction,
                lo_n: ((lo - noise) * (1.0 - self.margin)).max(0.0),
                hi_n: (hi + noise) * (1.0 + self.margin),
            })
            .collect();
        ForceIntervals {
            source: source.to_owned(),
            intervals,
            uncertainty: Some(*self),
        }
    }

    /// Per hull edge stable somewhere in the set, its force range over the set, and what the
    /// set does to the nominal part's states.
    fn edge_ranges(
        &self,
        mechanics: &Mechanics,
    ) -> Result<(BTreeMap<usize, EdgeRange>, UncertaintyReport), PlanError> {
        self.validate()?;
        let part = mechanics.part();
        let model = mechanics.push_model();
        let nominal_mu = part.friction();
        let [mu_lo, mu_hi] = self.friction.unwrap_or([nominal_mu, nominal_mu]);
        let d = self.center_of_mass_mm;
        let offsets: Vec<[f64; 2]> = if d > 0.0 {
            (-1..=1)
                .flat_map(|i| (-1..=1).map(move |j| [f64::from(i) * d, f64::from(j) * d]))
                .collect()
        } else {
            vec![[0.0, 0.0]]
        };
        let mut ranges: BTreeMap<usize, EdgeRange> = BTreeMap::new();
        let mut report = UncertaintyReport::default();
        let solve = *mechanics.limit_surface_config();
        for &off in &offsets {
            let nominal_place = off == [0.0, 0.0];
            let moved = if nominal_place {
                part.clone()
            } else {
                moved_part(part, off)?
            };
            for &uniform_share in self.pressure.uniform_shares() {
                let variant = if nominal_place && uniform_share == 0.0 {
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
                if uniform_share == 0.0 && !nominal_place {
                    report.range_shift_rad = report
                        .range_shift_rad
                        .max(range_shift_rad(model, variant.push_model())?);
                    if states
                        .iter()
                        .any(|st| !model.states().iter().any(|s| s.hull_edge == st.hull_edge))
                    {
                        report.new_states_at_mm.push(off);
                    }
                }
                for (i, nominal) in model.states().iter().enumerate() {
                    let stable = states.iter().any(|s| s.hull_edge == nominal.hull_edge);
                    if !stable && !report.unstable_somewhere.contains(&i) {
                        report.unstable_somewhere.push(i);
                    }
                }
                for (st, f) in states.iter().zip(forces) {
                    let r = ranges
                        .entry(st.hull_edge)
                        .or_insert([[f64::INFINITY, f64::NEG_INFINITY]; 2]);
                    for (dir, r) in Rotation::BOTH.into_iter().zip(r.iter_mut()) {
                        let f = f.for_direction(dir) / nominal_mu;
                        r[0] = r[0].min(f * mu_lo);
                        r[1] = r[1].max(f * mu_hi);
                    }
                }
            }
        }
        report.unstable_somewhere.sort_unstable();
        Ok((ranges, report))
    }
}

/// The mechanics of the part of `mechanics` with its centre of mass moved by `offset_mm` (mm),
/// solved as `mechanics` is (itself for no offset); fails when the offset leaves the hull.
pub(crate) fn moved_mechanics(
    mechanics: &Mechanics,
    offset_mm: [f64; 2],
) -> Result<Mechanics, PlanError> {
    if offset_mm == [0.0, 0.0] {
        return Ok(mechanics.clone());
    }
    let moved = moved_part(mechanics.part(), offset_mm)?;
    Ok(Mechanics::with_limit_surface(
        &moved,
        mechanics.limit_surface_config(),
    ))
}

/// `part` with its centre of mass moved by `offset_mm` (mm); fails when that leaves the hull.
pub(crate) fn moved_part(part: &Part, offset_mm: [f64; 2]) -> Result<Part, PlanError> {
    let mut spec = part.to_spec();
    spec.center_of_mass_m =
        Some(part.center_of_mass() + Vector2::new(offset_mm[0], offset_mm[1]) * 1e-3);
    Part::new(spec).map_err(|_| PlanError::BadUncertainty {
        field: "center_of_mass_mm",
        why: "moves the centre of mass out of the part",
    })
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
