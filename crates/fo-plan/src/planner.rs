//! The planner facade: a part's identity and mechanics, its planning [`Model`], the search
//! budget, and the entry points that pick a strategy (sensorless, greedy, optimal) and turn its
//! decisions into a plan tree in the `fo-plan/1` format.

use fo_geom::{IdealForces, Mechanics, PushModel, Rotation};

use crate::algorithm::Algorithm;
use crate::budget::{Budget, Meter};
use crate::decisions::{Decided, Decisions};
use crate::error::PlanError;
use crate::intervals::ForceIntervals;
use crate::model::{GoalKind, Model, Outcome, RepresentativeAction};
use crate::plan::{
    Action, Branch, DoneNode, FIRST_PUSH_MARGIN_DEG, Node, PLAN_FORMAT, PartRef, Plan, PushNode,
    SensorSpec, StateEntry,
};
use crate::sensor::SensorModel;
use crate::sensorless::ArcCache;
use crate::set::StateSet;
use crate::{greedy, optimal};

/// A part's planner: its planning model, built once per part and sensor model, with what the
/// plans record of the part and how long the optimal strategy may search.
#[derive(Debug, Clone)]
pub struct Planner {
    part_name: String,
    part_hash: String,
    push_model: PushModel,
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
        let model = Model::new(mechanics, sensor)?;
        Ok(Self {
            part_name: mechanics.part().name().to_owned(),
            part_hash: mechanics.part().content_hash(),
            push_model: mechanics.push_model().clone(),
            model,
            budget: Budget::default(),
            force_intervals: None,
            arcs: ArcCache::default(),
        })
    }

    /// This planner reading forces within `intervals` where they give a state and direction,
    /// and within the model's f_ideal·(1 ± tolerance) elsewhere (paper §7.2.3: the bounds
    /// "could be determined empirically"). Only for the force sensor model; the intervals are
    /// checked against the part ([`ForceIntervals::validate`]). The plans record them.
    pub fn with_force_intervals(mut self, intervals: ForceIntervals) -> Result<Self, PlanError> {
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

    /// The push model.
    #[must_use]
    pub fn push_model(&self) -> &PushModel {
        &self.push_model
    }

    /// The ideal forces per state (N), when known.
    #[must_use]
    pub fn ideal_forces(&self) -> Option<&[IdealForces]> {
        self.model.ideal_forces()
    }

    /// Name of the part.
    #[must_use]
    pub fn part_name(&self) -> &str {
        &self.part_name
    }

    /// Content hash of the part (`Part::content_hash`).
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
            states: self
                .push_model()
                .states()
                .iter()
                .map(|s| StateEntry {
                    id: s.id,
                    psi_deg: s.psi_rad.to_degrees(),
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
