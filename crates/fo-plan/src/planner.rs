//! The planner facade: a part's identity and mechanics (or several parts', for one plan that
//! tells them apart and orients each), its planning [`Model`], the search budget, and the
//! entry points that pick a strategy (sensorless, greedy, optimal) and turn its decisions into
//! a plan tree in the `fo-plan/1` format.

use fo_geom::{IdealForces, Mechanics, PushModel, Rotation};

use crate::algorithm::Algorithm;
use crate::budget::{Budget, Meter};
use crate::decisions::{Decided, Decisions};
use crate::error::PlanError;
use crate::intervals::ForceIntervals;
use crate::model::{GoalKind, Model, Outcome, PartStates, RepresentativeAction};
use crate::plan::{
    Action, Branch, DoneNode, FIRST_PUSH_MARGIN_DEG, Node, PLAN_FORMAT, PartRef, Plan, PlanPart,
    PlanVariant, PushNode, SensorSpec, StateEntry,
};
use crate::sensor::SensorModel;
use crate::sensorless::ArcCache;
use crate::set::StateSet;
use crate::{greedy, optimal};

/// One part of a planner: its identity and push model, and where its states lie among the
/// planner's.
#[derive(Debug, Clone)]
pub struct PlannedPart {
    /// Part name.
    pub name: String,
    /// `Part::content_hash()`.
    pub hash: String,
    /// The part's push model (its own state ids, from 0).
    pub push_model: PushModel,
    /// Where its states lie among the planner's.
    pub states: PartStates,
    /// For a centre-of-mass variant ([`Planner::for_variants`]), its centre of mass's offset
    /// from the nominal part's (mm, part frame); `None` for a part of its own.
    pub center_of_mass_offset_mm: Option<[f64; 2]>,
}

/// A part's planner: its planning model, built once per part and sensor model, with what the
/// plans record of the part and how long the optimal strategy may search. A planner of several
/// parts ([`Planner::for_parts`]) plans over the union of their states.
#[derive(Debug, Clone)]
pub struct Planner {
    /// The part's name; for several parts, their names joined by " + ".
    part_name: String,
    /// The part's content hash; for several parts, [`parts_hash`] of them.
    part_hash: String,
    parts: Vec<PlannedPart>,
    model: Model,
    /// How long the optimal planners may search (see [`Budget`]).
    budget: Budget,
    /// Force intervals replacing the tolerance model's where given.
    force_intervals: Option<ForceIntervals>,
    /// The blind collapse distances of the model's arcs, built when first needed.
    arcs: ArcCache,
}

impl Planner {
    /// Builds the planning model of a part for `sensor` from its mechanics (push model, and
    /// for `force` the ideal forces, computed there on first use).
    pub fn new(mechanics: &Mechanics, sensor: SensorModel) -> Result<Self, PlanError> {
        Self::for_parts(&[mechanics], sensor)
    }

    /// The planner of several parts for `sensor` (one part: as [`Planner::new`]): its plans
    /// start with any of the parts on the belt and end, in every leaf, knowing which part
    /// arrived and its state (or symmetry class). Fails as [`Model::for_parts`], and with
    /// [`PlanError::DuplicatePartName`] when two parts have one name. Whether the sensor
    /// tells the parts apart at all is found when planning ([`PlanError::PartsInseparable`]).
    pub fn for_parts(parts: &[&Mechanics], sensor: SensorModel) -> Result<Self, PlanError> {
        for (j, b) in parts.iter().enumerate() {
            if let Some(i) = parts[..j]
                .iter()
                .position(|a| a.part().name() == b.part().name())
            {
                return Err(PlanError::DuplicatePartName {
                    name: b.part().name().to_owned(),
                    first: i + 1,
                    second: j + 1,
                });
            }
        }
        let model = Model::for_parts(parts, sensor)?;
        let planned: Vec<PlannedPart> = parts
            .iter()
            .zip(model.parts())
            .map(|(m, states)| PlannedPart {
                name: m.part().name().to_owned(),
                hash: m.part().content_hash(),
                push_model: m.push_model().clone(),
                states: *states,
                center_of_mass_offset_mm: None,
            })
            .collect();
        let (part_name, part_hash) = match planned.as_slice() {
            [one] => (one.name.clone(), one.hash.clone()),
            several => (
                several
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(" + "),
                parts_hash(several.iter().map(|p| (p.name.as_str(), p.hash.as_str()))),
            ),
        };
        Ok(Self {
            part_name,
            part_hash,
            parts: planned,
            model,
            budget: Budget::default(),
            force_intervals: None,
            arcs: ArcCache::default(),
        })
    }

    /// The planner of one part whose centre of mass is known only to lie in a set, from the
    /// part with its centre of mass at samples of the set: `variants` are each such part's
    /// mechanics with its centre of mass's offset from the nominal one (mm), the nominal part
    /// first (offset 0). Plans start with any variant on the belt and end where the readings
    /// have told the state's hull edge (or its symmetry class), whichever variant it is
    /// ([`Model::for_variants`]). The planner's part is the nominal one (its name and hash), so
    /// plans made with it re-plan and replay with it alone. Fails as [`Model::for_variants`],
    /// and with [`PlanError::BadVariants`] for fewer than two variants or a first one that is
    /// not the nominal part (offset 0).
    pub fn for_variants(
        variants: &[(&Mechanics, [f64; 2])],
        sensor: SensorModel,
    ) -> Result<Self, PlanError> {
        let mechanics: Vec<&Mechanics> = variants.iter().map(|(m, _)| *m).collect();
        match variants {
            [] | [_] => {
                return Err(PlanError::BadVariants {
                    variant: variants.len(),
                    why: "a plan of centres of mass needs at least two",
                });
            }
            [(_, first), ..] if *first != [0.0, 0.0] => {
                return Err(PlanError::BadVariants {
                    variant: 0,
                    why: "must be the part itself (offset [0, 0])",
                });
            }
            _ => {}
        }
        let model = Model::for_variants(&mechanics, sensor)?;
        let planned: Vec<PlannedPart> = variants
            .iter()
            .zip(model.parts())
            .map(|((m, offset_mm), states)| PlannedPart {
                name: m.part().name().to_owned(),
                hash: m.part().content_hash(),
                push_model: m.push_model().clone(),
                states: *states,
                center_of_mass_offset_mm: Some(*offset_mm),
            })
            .collect();
        Ok(Self {
            part_name: planned[0].name.clone(),
            part_hash: planned[0].hash.clone(),
            parts: planned,
            model,
            budget: Budget::default(),
            force_intervals: None,
            arcs: ArcCache::default(),
        })
    }

    /// The planner of the part of `mechanics` with its centre of mass at each of `offsets_mm`
    /// (mm, part frame, from its own; the first must be `[0, 0]`), as
    /// [`Planner::for_variants`]: how a plan's [`Plan::centres_of_mass`] are planned for
    /// again. Fails with [`PlanError::BadVariants`] where an offset leaves the hull.
    pub fn for_offsets(
        mechanics: &Mechanics,
        offsets_mm: &[[f64; 2]],
        sensor: SensorModel,
    ) -> Result<Self, PlanError> {
        let moved = offsets_mm
            .iter()
            .enumerate()
            .map(|(k, &o)| {
                crate::robust::moved_mechanics(mechanics, o).map_err(|_| PlanError::BadVariants {
                    variant: k,
                    why: "its offset moves the centre of mass out of the part",
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let variants: Vec<(&Mechanics, [f64; 2])> =
            moved.iter().zip(offsets_mm.iter().copied()).collect();
        Self::for_variants(&variants, sensor)
    }

    /// Whether this planner plans for centre-of-mass variants of one part
    /// ([`Planner::for_variants`]).
    #[must_use]
    pub fn is_variants(&self) -> bool {
        self.model.is_variants()
    }

    /// The parts planned for, in the order given (one for [`Planner::new`]).
    #[must_use]
    pub fn parts(&self) -> &[PlannedPart] {
        &self.parts
    }

    /// Whether this planner plans for several parts (centre-of-mass variants of one part are
    /// not several parts).
    #[must_use]
    pub fn is_multi_part(&self) -> bool {
        self.parts.len() > 1 && !self.is_variants()
    }

    /// The part that state `id` belongs to and the state's id in that part's push model.
    #[must_use]
    pub fn part_of(&self, id: usize) -> Option<(usize, usize)> {
        let k = self.model.part_of(id)?;
        Some((k, id - self.parts[k].states.first))
    }

    /// This planner reading forces within `intervals` where they give a state and direction,
    /// and within the model's f_ideal·(1 ± tolerance) elsewhere (paper §7.2.3: the bounds
    /// "could be determined empirically"). Only for the force sensor model; the intervals are
    /// checked against the part ([`ForceIntervals::validate`]). The plans record them.
    pub fn with_force_intervals(mut self, intervals: ForceIntervals) -> Result<Self, PlanError> {
        // Fails for several parts (PlanError::NotForSeveralParts).
        self.model = self.model.with_force_intervals(&intervals)?;
        self.arcs = ArcCache::default();
        self.force_intervals = Some(intervals);
        Ok(self)
    }

    /// The force intervals this planner reads with, if not the model's alone.
    #[must_use]
    pub fn force_intervals(&self) -> Option<&ForceIntervals> {
        self.force_intervals.as_ref()
    }

    /// This planner taking only actions whose margin is at least `margin_rad` (rad): the
    /// midpoints of overlap ranges at least 2·`margin_rad` wide (paper §4.5: an action from
    /// the middle of an overlap range gives the planned outcome as long as the rotation errs by
    /// less than half the range's width). Set it to the manipulator's rotation error. The
    /// default, 0, is the paper's planner: every overlap range (wider than
    /// [`MIN_OVERLAP_WIDTH_RAD`](crate::MIN_OVERLAP_WIDTH_RAD)) is an action. Every planner
    /// honours it, re-planning ([`Planner::plan_from`]) too; the first push from unknown
    /// orientation needs no margin. Fails with [`PlanError::BadMinMargin`] when `margin_rad` is
    /// negative or not finite.
    pub fn with_min_margin_rad(mut self, margin_rad: f64) -> Result<Self, PlanError> {
        self.model = self.model.with_min_margin_rad(margin_rad)?;
        // The blind collapse distances depend on which actions there are.
        self.arcs = ArcCache::default();
        Ok(self)
    }

    /// The smallest margin an action of this planner's plans may have (rad; 0 by default).
    #[must_use]
    pub fn min_margin_rad(&self) -> f64 {
        self.model.min_margin_rad()
    }

    /// This planner searching for optimal plans within `budget` (default [`Budget::default`]:
    /// 10 s, no expansion limit). Past it [`Planner::plan`] returns the best plan found, never
    /// longer than the greedy plan, with `optimal: false` and the lower bound it proved.
    /// Fails with [`PlanError::BadTimeLimit`] when the time limit is negative or not finite.
    pub fn with_budget(mut self, budget: Budget) -> Result<Self, PlanError> {
        self.budget = budget.validate()?;
        Ok(self)
    }

    /// The optimal planners' search budget.
    #[must_use]
    pub fn budget(&self) -> Budget {
        self.budget
    }

    /// The planning model the strategies read.
    #[must_use]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Number of stable states n.
    #[must_use]
    pub fn n(&self) -> usize {
        self.model.n()
    }

    /// The sensor model.
    #[must_use]
    pub fn sensor(&self) -> SensorModel {
        self.model.sensor()
    }

    /// The push model (for several parts, the first part's: see [`Planner::parts`]).
    #[must_use]
    pub fn push_model(&self) -> &PushModel {
        &self.parts[0].push_model
    }

    /// The ideal forces per state (N), when known.
    #[must_use]
    pub fn ideal_forces(&self) -> Option<&[IdealForces]> {
        self.model.ideal_forces()
    }

    /// Name of the part (for several parts, their names joined by " + ").
    #[must_use]
    pub fn part_name(&self) -> &str {
        &self.part_name
    }

    /// Content hash of the part (`Part::content_hash`; for several parts, [`parts_hash`]).
    #[must_use]
    pub fn part_hash(&self) -> &str {
        &self.part_hash
    }

    /// All states.
    #[must_use]
    pub fn all_states(&self) -> StateSet {
        self.model.all_states()
    }

    /// What the goal is: one state, or one symmetry class.
    #[must_use]
    pub fn goal_kind(&self) -> GoalKind {
        self.model.goal_kind()
    }

    /// The goal class of state `id` (just `{id}` when the goal is one state).
    #[must_use]
    pub fn goal_class(&self, id: usize) -> StateSet {
        self.model.goal_class(id)
    }

    /// Whether `set` is a goal: non-empty and inside one goal class.
    #[must_use]
    pub fn is_goal(&self, set: StateSet) -> bool {
        self.model.is_goal(set)
    }

    /// Size m of the largest set of states with indistinguishable readings (paper §6.3): for
    /// `force` the largest maximal set over both directions, for `diameter` over widths (m_d),
    /// otherwise n.
    #[must_use]
    pub fn largest_indistinguishable_set(&self) -> usize {
        self.model.largest_indistinguishable_set()
    }

    /// Where state `from` goes under action θ (rad): `(state, direction)` (see
    /// [`Model::transition`]).
    #[must_use]
    pub fn transition(&self, from: usize, theta_rad: f64) -> Option<(usize, Rotation)> {
        self.model.transition(from, theta_rad)
    }

    /// The distinct representative actions of `set` (paper §4.5; see
    /// [`Model::representative_actions`]).
    pub fn representative_actions(&self, set: StateSet, out: &mut Vec<RepresentativeAction>) {
        self.model.representative_actions(set, out);
    }

    /// The outcomes of an action whose CW and CCW target sets are `cw` and `ccw` (see
    /// [`Model::outcomes`]).
    pub fn outcomes(&self, cw: StateSet, ccw: StateSet, out: &mut Vec<Outcome>) {
        self.model.outcomes(cw, ccw, out);
    }

    /// The outcomes of the first push of a part in unknown orientation (see
    /// [`Model::first_push_outcomes`]).
    pub fn first_push_outcomes(&self, out: &mut Vec<Outcome>) {
        self.model.first_push_outcomes(out);
    }
}

/// The length of a plan that only tells parts apart ([`Planner::identification`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IdentificationLength {
    /// Worst-case pushes from unknown part and orientation until the readings name the part
    /// (the first push and its no-step branch included, as a plan's length).
    pub length: usize,
    /// A proven lower bound on it (equal to `length` when proven optimal).
    pub lower_bound: usize,
}

/// The lengths of a plan being wrapped (pushes).
struct Lengths {
    length: usize,
    length_if_first_push_rotates: usize,
    /// Proven: no plan is shorter.
    lower_bound: usize,
}

impl Planner {
    /// Plans from unknown orientation: the root is the first push (`rotate_ccw_deg: 0`) with
    /// its outcomes, the no-step branch included where the model reads the direction. The
    /// optimal planner searches within the planner's [`Budget`]: past it the plan
    /// is the best one found (never longer than the greedy plan) with `optimal: false` and the
    /// proven lower bound.
    pub fn plan(&self, algorithm: Algorithm) -> Result<Plan, PlanError> {
        let mut first = Vec::new();
        self.first_push_outcomes(&mut first);
        let roots: Vec<StateSet> = first.iter().map(|o| o.states).collect();
        let decided = self.decide(&roots, algorithm)?;
        let branches = first
            .iter()
            .map(|o| self.branch(o, &decided.decisions, 1))
            .collect::<Result<Vec<_>, _>>()?;
        let rotating = |b: &&Branch| !self.sensor().senses_direction() || b.direction.is_some();
        let worst =
            |bs: &mut dyn Iterator<Item = &Branch>| bs.map(|b| b.node.depth()).max().unwrap_or(0);
        let length = 1 + worst(&mut branches.iter());
        let length_if_first_push_rotates = 1 + worst(&mut branches.iter().filter(rotating));
        // The first push, then the worst of its branches.
        let lower_bound = 1 + roots
            .iter()
            .map(|&r| usize::from(decided.lower_bound(r)))
            .max()
            .unwrap_or(0);
        let root = Node::Push(PushNode {
            states: self.all_states().to_vec(),
            action: Action {
                rotate_ccw_deg: 0.0,
                margin_deg: FIRST_PUSH_MARGIN_DEG,
            },
            branches,
        });
        let lengths = Lengths {
            length,
            length_if_first_push_rotates,
            lower_bound,
        };
        Ok(self.wrap(algorithm, root, lengths))
    }

    /// For a planner of several parts: the shortest plan that only tells which part arrived
    /// (every leaf one part, in any of its states), from unknown part and orientation, by
    /// `algorithm` within the budget. What a plan for several parts must at least do; it
    /// prices identification against orienting each part alone. For one part: 0 pushes.
    pub fn identification(&self, algorithm: Algorithm) -> Result<IdentificationLength, PlanError> {
        if !self.is_multi_part() {
            return Ok(IdentificationLength {
                length: 0,
                lower_bound: 0,
            });
        }
        let mut only = self.clone();
        only.model = self.model.identifying_parts_only();
        only.arcs = ArcCache::default();
        let plan = only.plan(algorithm)?;
        Ok(IdentificationLength {
            length: plan.length,
            lower_bound: plan.lower_bound,
        })
    }

    /// Plans from a known subset of states (the part lies on one of them after a push), e.g.
    /// to re-plan from what the readings so far still allow; within the budget as
    /// [`Planner::plan`].
    pub fn plan_from(&self, states: StateSet, algorithm: Algorithm) -> Result<Plan, PlanError> {
        if states.is_empty() || !states.is_subset(self.all_states()) {
            return Err(PlanError::BadStates {
                states,
                n: self.n(),
            });
        }
        let decided = self.decide(&[states], algorithm)?;
        let root = self.node(states, &decided.decisions, 0)?;
        let length = root.depth();
        let lengths = Lengths {
            length,
            length_if_first_push_rotates: length,
            lower_bound: usize::from(decided.lower_bound(states)),
        };
        Ok(self.wrap(algorithm, root, lengths))
    }

    fn wrap(&self, algorithm: Algorithm, root: Node, lengths: Lengths) -> Plan {
        let smallest_margin_deg = root.smallest_margin_deg();
        // A lower bound is never above a plan's length; where they meet the plan is optimal.
        let lower_bound = lengths.lower_bound.min(lengths.length);
        Plan {
            format: PLAN_FORMAT.to_owned(),
            part: PartRef {
                name: self.part_name.clone(),
                hash: self.part_hash.clone(),
            },
            sensor: SensorSpec {
                force_intervals: self.force_intervals().cloned(),
                ..SensorSpec::of(self.sensor())
            },
            planner: algorithm,
            length: lengths.length,
            length_if_first_push_rotates: lengths.length_if_first_push_rotates,
            optimal: lower_bound == lengths.length,
            lower_bound,
            min_margin_deg: crate::plan::nanodegrees(self.min_margin_rad().to_degrees()),
            smallest_margin_deg,
            goal: self.goal_kind(),
            parts: if self.is_multi_part() {
                self.parts
                    .iter()
                    .map(|p| PlanPart {
                        name: p.name.clone(),
                        hash: p.hash.clone(),
                        first_state: p.states.first,
                        n: p.states.n,
                        goal: p.states.goal,
                    })
                    .collect()
            } else {
                Vec::new()
            },
            centres_of_mass: self
                .parts
                .iter()
                .filter_map(|p| {
                    Some(PlanVariant {
                        offset_mm: p.center_of_mass_offset_mm?,
                        hash: p.hash.clone(),
                        first_state: p.states.first,
                        n: p.states.n,
                    })
                })
                .collect(),
            states: self
                .parts
                .iter()
                .enumerate()
                .flat_map(|(k, p)| {
                    let multi = self.is_multi_part();
                    let variant = self.is_variants();
                    p.push_model.states().iter().map(move |s| StateEntry {
                        id: p.states.first + s.id,
                        psi_deg: s.psi_rad.to_degrees(),
                        part: multi.then_some(k),
                        variant: variant.then_some(k),
                    })
                })
                .collect(),
            root,
        }
    }

    /// Decisions (an action per non-goal set) planning every set of `roots` with the
    /// strategy `algorithm` picks. With a minimum margin, a set without a plan is reported as
    /// one that the margin leaves without a plan (every part has one when every overlap range
    /// is an action, paper §6).
    fn decide(&self, roots: &[StateSet], algorithm: Algorithm) -> Result<Decided, PlanError> {
        // The budget's clock starts with the planner call.
        let meter = Meter::start(&self.budget);
        // Several parts: every pair of states of different parts must be told apart, or no
        // plan exists (and the search would only find that out at its depth cap).
        if let Some((a, b)) = self.model.inseparable_parts() {
            return Err(PlanError::PartsInseparable {
                first: self.parts[a].name.clone(),
                second: self.parts[b].name.clone(),
                sensor: self.sensor().kind(),
            });
        }
        let decided = match algorithm {
            Algorithm::Optimal => optimal::decide(&self.model, &self.arcs, roots, meter),
            Algorithm::Greedy => greedy::decide(&self.model, &self.arcs, roots),
        };
        decided.map_err(|e| match e {
            PlanError::NoPlan { states, max_pushes } if self.min_margin_rad() > 0.0 => {
                PlanError::NoPlanWithinMargin {
                    states,
                    min_margin_rad: self.min_margin_rad(),
                    max_pushes,
                }
            }
            other => other,
        })
    }

    fn branch(
        &self,
        o: &Outcome,
        decisions: &Decisions,
        level: usize,
    ) -> Result<Branch, PlanError> {
        Ok(Branch {
            direction: o.direction,
            force_n: o.force_n,
            width_mm: o.width_m.map(|[lo, hi]| [lo * 1e3, hi * 1e3]),
            node: self.node(o.states, decisions, level)?,
        })
    }

    fn node(&self, set: StateSet, decisions: &Decisions, level: usize) -> Result<Node, PlanError> {
        if self.is_goal(set) {
            return Ok(Node::Done(DoneNode {
                states: set.to_vec(),
                done: true,
                part: if self.is_multi_part() {
                    set.first().and_then(|f| self.model.part_of(f))
                } else {
                    None
                },
            }));
        }
        let internal = || PlanError::NoPlan {
            states: set,
            max_pushes: level,
        };
        if level > 4 * 64 {
            return Err(internal());
        }
        let action: RepresentativeAction = *decisions.get(&set).ok_or_else(internal)?;
        let mut outcomes = Vec::new();
        self.outcomes(action.cw, action.ccw, &mut outcomes);
        let branches = outcomes
            .iter()
            .map(|o| self.branch(o, decisions, level + 1))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Node::Push(PushNode {
            states: set.to_vec(),
            action: Action {
                rotate_ccw_deg: action.theta_rad.to_degrees(),
                margin_deg: action.margin_rad.to_degrees(),
            },
            branches,
        }))
    }
}

/// The content hash of several parts together (16 hex digits): FNV-1a (64 bit, as
/// `Part::content_hash`) over each part's name and content hash in order, so that a plan for
/// several parts names them all in its `part.hash`.
#[must_use]
pub fn parts_hash<'a>(parts: impl IntoIterator<Item = (&'a str, &'a str)>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for (name, hash) in parts {
        feed(name.as_bytes());
        feed(&[0]);
        feed(hash.as_bytes());
        feed(&[0]);
    }
    format!("{h:016x}")
}
