//! The planning model: immutable tables built once from a part's mechanics and a sensor model —
//! per state its sensor action ranges with their transitions (sorted), the reading channels
//! with their cliques, the goal classes under symmetry — and what the strategies read from them:
//! representative actions (paper §4.4–4.5) with the smallest margin a plan may take, and the
//! outcomes of an action. It knows nothing of search, budgets or plan trees.
//!
//! A model may hold several parts ([`Model::for_parts`], after Akella and Mason's plans for a
//! diameter sensor): their states numbered part by part, each part's own push transitions (a
//! push never changes which part is on the belt), readings over the union, and goal classes
//! that are one part's state or symmetry class. A plan over such a model tells which part
//! arrived as well as orienting it.

use std::f64::consts::TAU;
use std::ops::ControlFlow;

use fo_geom::{IdealForces, Mechanics, PushModel, Rotation};

use crate::error::PlanError;
use crate::intervals::ForceIntervals;
use crate::readings::{Channel, Clique};
use crate::sensor::SensorModel;
use crate::set::StateSet;

/// Overlap ranges narrower than this are dropped (rad): their midpoint would sit within the
/// push model's boundary tolerance (1e-9 rad) of a range endpoint. A planner with a minimum
/// margin ([`Model::with_min_margin_rad`]) drops every range narrower than twice it as well.
pub const MIN_OVERLAP_WIDTH_RAD: f64 = 1e-8;

/// What a plan's goal is (DESIGN.md "What a plan means").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GoalKind {
    /// One state.
    State,
    /// One class of states equivalent under the push function's symmetry that the model's
    /// readings can never separate.
    SymmetryClass,
}

impl GoalKind {
    /// `"state"` or `"symmetry-class"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::State => "state",
            Self::SymmetryClass => "symmetry-class",
        }
    }
}

/// A sensor representative action (paper §4.5): the midpoint of an overlap range of the
/// sensor action ranges of a state set, with the outcome it leads to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepresentativeAction {
    /// CCW rotation before the push (rad, in [0, 2π)): the overlap range's midpoint.
    pub theta_rad: f64,
    /// Half the overlap range's width (rad): how far the rotation may err.
    pub margin_rad: f64,
    /// States reached with CW rotation.
    pub cw: StateSet,
    /// States reached with CCW rotation.
    pub ccw: StateSet,
}

/// One outcome (branch) of a push: the reading condition and the states it leaves possible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Rotation direction read; `None` where the model reads none or no step was seen.
    pub direction: Option<Rotation>,
    /// Force readings assigned to this branch (N), for `force`.
    pub force_n: Option<[f64; 2]>,
    /// Width readings assigned to this branch (m), for `diameter`.
    pub width_m: Option<[f64; 2]>,
    /// States possible after this reading.
    pub states: StateSet,
}

/// One sensor action range of a state (paper §4.3): where it starts and where the state goes
/// from there on, until the next range's start (the last range wraps through 2π).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Transition {
    /// Start of the range (rad, in [0, 2π)).
    start_rad: f64,
    /// The state reached.
    to: u8,
    /// The rotation direction, as an index: 0 = CW, 1 = CCW.
    dir: u8,
}

impl Transition {
    /// The state reached and the direction.
    fn target(self) -> (usize, Rotation) {
        (usize::from(self.to), DIRS[usize::from(self.dir)])
    }
}

/// The start of one sensor action range, in the table of all states' range starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RangeStart {
    /// Where the range starts (rad, in [0, 2π)).
    angle_rad: f64,
    /// The state whose range it is.
    state: u8,
    /// The range's index among that state's ranges (see [`Transition`]).
    range: u8,
}

/// An endpoint of a state's sensor action ranges, where its target changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Endpoint {
    /// Where it lies (rad, in [0, 2π)).
    pub angle_rad: f64,
    /// The state whose target changes there.
    pub state: u8,
    /// The state's target from there on.
    pub to: u8,
}

/// Where one part's states lie among a model's states, and what its goal is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PartStates {
    /// The model's id of the part's state 0 (the part's states are `first..first + n`).
    pub first: usize,
    /// The part's number of stable states.
    pub n: usize,
    /// The number of periods of the part's push function (its rotational symmetry).
    pub period_count: usize,
    /// What the part's plans reach: one state, or one symmetry class.
    pub goal: GoalKind,
    /// Whether no push can land two distinct states of the part on one state with the same
    /// direction (see `no_merge`).
    no_merge: bool,
}

impl PartStates {
    /// The model's state ids of this part.
    #[must_use]
    pub fn ids(&self) -> std::ops::Range<usize> {
        self.first..self.first + self.n
    }

    /// The model's states of this part.
    #[must_use]
    pub fn set(&self) -> StateSet {
        StateSet::from_ids(self.ids())
    }
}

/// The planning model of one part (or several, [`Model::for_parts`]) and a sensor model, built
/// once ([`Model::new`]) and only read by the strategies (sensorless, greedy, optimal). Its
/// states, transitions and readings are tables it owns, indexed by state id (at most 64
/// states over all parts).
#[derive(Debug, Clone)]
pub struct Model {
    sensor: SensorModel,
    ideal_forces: Option<Vec<IdealForces>>,
    n: usize,
    /// Per part, its states (one entry for a single part).
    parts: Vec<PartStates>,
    /// Per state, its sensor action ranges sorted by start.
    transitions: Vec<Vec<Transition>>,
    /// All range starts of all states sorted by angle.
    starts: Vec<RangeStart>,
    /// Reading channels: `force` has CW and CCW, `diameter` one.
    channels: Vec<Channel>,
    /// Per state, the goal class it belongs to.
    class_of: Vec<StateSet>,
    goal: GoalKind,
    /// Per state, the index of its goal class (classes numbered part by part; for one part,
    /// the residue of the state id modulo the class step).
    class_index: Vec<u8>,
    /// Whether no push can ever land two distinct states on the same state with the same
    /// direction (every two stable angles of each part are at least its widest half-basin
    /// apart; states of different parts never land together).
    no_merge: bool,
    /// The smallest margin an action may have (rad, ≥ 0; 0 by default).
    min_margin_rad: f64,
    /// For a model of one part's centre-of-mass variants ([`Model::for_variants`]), the hull
    /// edge each state lies on: goal classes join the variants' states by it. `None` for
    /// parts that are different parts.
    hull_edges: Option<Vec<usize>>,
    /// For centre-of-mass variants, per state the states of every variant on the same hull
    /// edge (itself included); empty otherwise. See [`Model::for_variants`].
    mates: Vec<u64>,
}

const DIRS: [Rotation; 2] = [Rotation::Cw, Rotation::Ccw];

impl Model {
    /// Builds the planning model of a part for `sensor` from its mechanics (push model, and
    /// for `force` the ideal forces, computed there on first use), taking every overlap range
    /// as an action.
    pub fn new(mechanics: &Mechanics, sensor: SensorModel) -> Result<Self, PlanError> {
        Self::for_parts(&[mechanics], sensor)
    }

    /// Builds the planning model of several parts for `sensor` (one part: as [`Model::new`]):
    /// the union of their stable states, numbered part by part (part k's state j is state
    /// `first_k + j`), each with its own part's sensor action ranges (a push never changes
    /// which part lies on the belt), readings over the union — the force intervals of each
    /// part's ideal forces (§4.2), the widths of each part's states (§5.1) — and goal classes
    /// that are one part's state or symmetry class. Fails with [`PlanError::TooManyStates`]
    /// past 64 states in all, with [`PlanError::PartsNeedReadings`] for several parts and
    /// `none` (a blind plan never learns which part it orients).
    pub fn for_parts(parts: &[&Mechanics], sensor: SensorModel) -> Result<Self, PlanError> {
        let sensor = sensor.validate()?;
        let counts: Vec<usize> = parts.iter().map(|m| m.push_model().n()).collect();
        let n: usize = counts.iter().sum();
        if parts.len() > 1 && n > 64 {
            return Err(PlanError::TooManyStates { states: counts });
        }
        if n == 0 || n > 64 || counts.contains(&0) {
            return Err(PlanError::BadStates {
                states: StateSet::EMPTY,
                n,
            });
        }
        if parts.len() > 1 && sensor == SensorModel::None {
            return Err(PlanError::PartsNeedReadings(sensor.kind()));
        }
        let mut transitions = Vec::with_capacity(n);
        let mut spans = Vec::with_capacity(parts.len());
        let mut widths: Vec<f64> = Vec::with_capacity(n);
        let mut forces: Vec<IdealForces> = Vec::new();
        for mechanics in parts {
            let model = mechanics.push_model();
            let first = transitions.len();
            for i in 0..model.n() {
                let mut r: Vec<Transition> = model
                    .action_ranges(i)?
                    .iter()
                    .map(|a| Transition {
                        start_rad: a.start_rad,
                        to: (first + a.to_state) as u8,
                        dir: u8::from(a.direction == Rotation::Ccw),
                    })
                    .collect();
                r.sort_by(|a, b| a.start_rad.total_cmp(&b.start_rad));
                transitions.push(r);
            }
            if let SensorModel::Force { .. } = sensor {
                forces.extend_from_slice(mechanics.ideal_forces()?);
            }
            if let SensorModel::Diameter { .. } = sensor {
                widths.extend(model.states().iter().map(|s| model.width(s.psi_rad)));
            }
            spans.push(PartStates {
                first,
                n: model.n(),
                period_count: model.period_count(),
                goal: GoalKind::State,
                no_merge: no_merge(model),
            });
        }
        let mut starts: Vec<RangeStart> = transitions
            .iter()
            .enumerate()
            .flat_map(|(i, r)| {
                r.iter().enumerate().map(move |(k, e)| RangeStart {
                    angle_rad: e.start_rad,
                    state: i as u8,
                    range: k as u8,
                })
            })
            .collect();
        starts.sort_by(|a, b| a.angle_rad.total_cmp(&b.angle_rad));
        let ideal_forces = match sensor {
            SensorModel::Force { .. } => Some(forces),
            _ => None,
        };
        let channels = match sensor {
            SensorModel::Force { tolerance } => {
                force_channels(ideal_forces.as_deref().unwrap_or(&[]), tolerance, None)
            }
            SensorModel::Diameter { delta_m } => vec![Channel::new(
                widths.iter().map(|w| [w - delta_m, w + delta_m]).collect(),
            )],
            _ => Vec::new(),
        };
        let classes = goal_classes(&mut spans, &channels);
        let no_merge = spans.iter().all(|p| p.no_merge);
        Ok(Self {
            sensor,
            ideal_forces,
            n,
            parts: spans,
            transitions,
            starts,
            channels,
            class_of: classes.class_of,
            goal: classes.goal,
            class_index: classes.index,
            no_merge,
            min_margin_rad: 0.0,
            hull_edges: None,
            mates: Vec::new(),
        })
    }

    /// Builds the planning model of one part whose centre of mass is known only to lie in a
    /// set, from the part with its centre of mass at samples of the set (`variants`, the
    /// nominal part first; paper §7.2.3's parameter uncertainty, DESIGN.md "What a plan
    /// means"). As [`Model::for_parts`], each variant keeps its own push function (its stable
    /// states, basins and sensor action ranges), so a state stable for only some centres of
    /// mass is a state of those variants only, and an overlap range of a set of several
    /// variants' states is an action that holds for each of them: the intersection of their
    /// action ranges. But the part is one part: where it lies is a hull edge, not a variant.
    /// Every image is closed over hull edges — a push that can land the part on an edge for
    /// one variant leaves it possible on that edge for every variant where it is stable — so
    /// a plan holds for a centre of mass that behaves like one sample in one push and like
    /// another in the next, as one between the samples does. (The outcome of one push from
    /// an edge for a centre of mass inside the square is one of the samples' outcomes: a
    /// basin ends where a vertex faces the fence, at an angle that is extreme over the square
    /// at its corners.) The variants need not be told apart: a goal class joins the states of
    /// every variant that lie on the same hull edge, or on edges of one symmetry class of the
    /// nominal part. Every variant must be
    /// the same outline; fails as [`Model::for_parts`], and with
    /// [`PlanError::BadVariants`] when a variant's outline differs from the nominal part's.
    pub fn for_variants(variants: &[&Mechanics], sensor: SensorModel) -> Result<Self, PlanError> {
        let mut model = Self::for_parts(variants, sensor)?;
        let edges: Vec<usize> = variants
            .iter()
            .flat_map(|m| m.push_model().states().iter().map(|s| s.hull_edge))
            .collect();
        if let Some(variant) = variants
            .iter()
            .position(|m| m.part().outline() != variants[0].part().outline())
        {
            return Err(PlanError::BadVariants {
                variant,
                why: "has another outline than the part",
            });
        }
        // States of different variants can land on two states of one class, so the count of
        // classes may fall in a push: no bound from it.
        model.no_merge = false;
        model.mates = edges
            .iter()
            .map(|e| StateSet::from_ids((0..edges.len()).filter(|&j| edges[j] == *e)).0)
            .collect();
        model.hull_edges = Some(edges);
        model.set_goal_classes();
        Ok(model)
    }

    /// `set` with, for each of its states, the states of every variant on the same hull edge
    /// (for centre-of-mass variants; otherwise `set` itself).
    #[inline]
    fn closed(&self, set: u64) -> u64 {
        if self.mates.is_empty() {
            return set;
        }
        StateSet(set)
            .iter()
            .fold(set, |acc, i| acc | self.mates.get(i).copied().unwrap_or(0))
    }

    /// Whether the model is of one part's centre-of-mass variants ([`Model::for_variants`]).
    #[must_use]
    pub fn is_variants(&self) -> bool {
        self.hull_edges.is_some()
    }

    /// Sets the goal classes from the parts and the reading channels: part by part, or for
    /// centre-of-mass variants joined by hull edge.
    fn set_goal_classes(&mut self) {
        let mut classes = goal_classes(&mut self.parts, &self.channels);
        if let Some(edges) = &self.hull_edges {
            classes = join_by_hull_edge(&mut self.parts, &classes, edges);
        }
        self.class_of = classes.class_of;
        self.goal = classes.goal;
        self.class_index = classes.index;
    }

    /// This model reading forces within `intervals` where they give a state and direction,
    /// and within the model's f_ideal·(1 ± tolerance) elsewhere (paper §7.2.3). Only for the
    /// force sensor model; the intervals are checked against the part
    /// ([`ForceIntervals::validate`]).
    pub fn with_force_intervals(mut self, intervals: &ForceIntervals) -> Result<Self, PlanError> {
        let SensorModel::Force { tolerance } = self.sensor else {
            return Err(PlanError::IntervalsWithoutForce(self.sensor.kind()));
        };
        if self.parts.len() > 1 && !self.is_variants() {
            return Err(PlanError::NotForSeveralParts {
                what: "force intervals",
            });
        }
        intervals.validate(self.n)?;
        let forces = self.ideal_forces.as_deref().unwrap_or(&[]);
        self.channels = force_channels(forces, tolerance, Some(intervals));
        self.set_goal_classes();
        Ok(self)
    }

    /// This model taking only actions whose margin is at least `margin_rad` (rad): the
    /// midpoints of overlap ranges at least 2·`margin_rad` wide (paper §4.5: an action from
    /// the middle of an overlap range gives the planned outcome as long as the rotation errs by
    /// less than half the range's width). 0 takes every overlap range (wider than
    /// [`MIN_OVERLAP_WIDTH_RAD`]). Fails with [`PlanError::BadMinMargin`] when `margin_rad`
    /// is negative or not finite.
    pub fn with_min_margin_rad(mut self, margin_rad: f64) -> Result<Self, PlanError> {
        if !(margin_rad.is_finite() && margin_rad >= 0.0) {
            return Err(PlanError::BadMinMargin { margin_rad });
        }
        self.min_margin_rad = margin_rad;
        Ok(self)
    }

    /// This model with one goal class per part: its plans only tell which part arrived, in
    /// whatever state (the identification a plan for several parts needs at least).
    #[must_use]
    pub fn identifying_parts_only(&self) -> Self {
        let mut m = self.clone();
        m.class_of = (0..self.n)
            .map(|i| {
                self.part_of(i)
                    .map_or(StateSet::EMPTY, |k| self.parts[k].set())
            })
            .collect();
        m.class_index = (0..self.n)
            .map(|i| self.part_of(i).unwrap_or(0) as u8)
            .collect();
        m.goal = GoalKind::SymmetryClass;
        m
    }

    /// The smallest margin an action may have (rad; 0 by default).
    #[must_use]
    pub fn min_margin_rad(&self) -> f64 {
        self.min_margin_rad
    }

    /// The narrowest overlap range that is an action (rad): [`MIN_OVERLAP_WIDTH_RAD`], or twice
    /// the minimum margin when that is wider. A range of width w gives the margin w/2, and
    /// w ≥ 2·m exactly when w/2 ≥ m (halving is exact in floating point).
    pub(crate) fn min_overlap_width_rad(&self) -> f64 {
        MIN_OVERLAP_WIDTH_RAD.max(2.0 * self.min_margin_rad)
    }

    /// Number of stable states n.
    #[must_use]
    #[inline]
    pub fn n(&self) -> usize {
        self.n
    }

    /// The sensor model.
    #[must_use]
    pub fn sensor(&self) -> SensorModel {
        self.sensor
    }

    /// Per part, where its states lie (one entry for a single part).
    #[must_use]
    pub fn parts(&self) -> &[PartStates] {
        &self.parts
    }

    /// The part (index into [`Model::parts`]) that state `id` belongs to.
    #[must_use]
    pub fn part_of(&self, id: usize) -> Option<usize> {
        self.parts.iter().position(|p| p.ids().contains(&id))
    }

    /// The ideal forces per state (N), when known.
    #[must_use]
    pub fn ideal_forces(&self) -> Option<&[IdealForces]> {
        self.ideal_forces.as_deref()
    }

    /// All states.
    #[must_use]
    #[inline]
    pub fn all_states(&self) -> StateSet {
        StateSet::all(self.n)
    }

    /// What the goal is: one state, or one symmetry class.
    #[must_use]
    pub fn goal_kind(&self) -> GoalKind {
        self.goal
    }

    /// The goal class of state `id` (just `{id}` when the goal is one state).
    #[must_use]
    #[inline]
    pub fn goal_class(&self, id: usize) -> StateSet {
        self.class_of.get(id).copied().unwrap_or(StateSet::EMPTY)
    }

    /// Whether `set` is a goal: non-empty and inside one goal class.
    #[must_use]
    #[inline]
    pub fn is_goal(&self, set: StateSet) -> bool {
        set.first()
            .is_some_and(|f| self.class_of.get(f).is_some_and(|c| set.is_subset(*c)))
    }

    /// A lower bound on the pushes `set` needs (0 for a goal). With direction readings only and
    /// no merges possible (see `no_merge`), a push splits the goal classes present into at most
    /// two branches without losing any, so at least ⌈log₂(classes)⌉ pushes remain (classes of
    /// different parts never merge: a push keeps the part).
    #[inline]
    pub(crate) fn lower_bound(&self, set: StateSet) -> u16 {
        if self.is_goal(set) {
            return 0;
        }
        if self.no_merge && self.sensor == SensorModel::Direction {
            let mut residues = 0u64;
            for id in set.iter() {
                residues |= 1u64 << self.class_index[id];
            }
            let classes = residues.count_ones();
            return (u32::BITS - (classes - 1).leading_zeros()).max(1) as u16;
        }
        1
    }

    /// Size m of the largest set of states with indistinguishable readings (paper §6.3): for
    /// `force` the largest maximal set over both directions, for `diameter` over widths (m_d),
    /// otherwise n.
    #[must_use]
    pub fn largest_indistinguishable_set(&self) -> usize {
        let largest = self
            .channels
            .iter()
            .flat_map(Channel::all_cliques)
            .map(|q| q.count_ones() as usize)
            .max();
        largest.unwrap_or(self.n)
    }

    /// Whether every push has exactly one branch: `none`, and `diameter` when all width
    /// intervals overlap (then the readings never separate states, and plans are sensorless
    /// action sequences).
    pub(crate) fn reads_nothing(&self) -> bool {
        match self.sensor {
            SensorModel::None => true,
            SensorModel::Diameter { .. } => self.channels.iter().all(Channel::is_common),
            SensorModel::Direction | SensorModel::Force { .. } => false,
        }
    }

    /// The most branches one push can have (B): 1 for `none`, 2 for `direction`, the number
    /// of maximal indistinguishable sets of all states summed over both directions for `force`
    /// and over widths for `diameter`. A set's maximal sets map one-to-one into maximal sets of
    /// any superset (a clique of the subset lies in one of the superset, and two distinct ones
    /// cannot lie in the same), so no action on any set has more.
    pub(crate) fn max_branches(&self) -> usize {
        match self.sensor {
            SensorModel::None => 1,
            SensorModel::Direction => 2,
            SensorModel::Force { .. } | SensorModel::Diameter { .. } => {
                self.channels.iter().map(|ch| ch.all_cliques().len()).sum()
            }
        }
    }

    /// Whether two states reached by one push, `(state, direction)` each, can have readings in
    /// a common branch: always for `none`; the same direction for `direction`; the same
    /// direction and overlapping force intervals for `force`; overlapping widths for `diameter`.
    #[inline]
    pub(crate) fn may_share_branch(&self, a: (usize, Rotation), b: (usize, Rotation)) -> bool {
        match self.sensor {
            SensorModel::None => true,
            SensorModel::Direction => a.1 == b.1,
            SensorModel::Force { .. } => {
                a.1 == b.1 && self.channels[usize::from(a.1 == Rotation::Ccw)].overlap(a.0, b.0)
            }
            SensorModel::Diameter { .. } => self.channels[0].overlap(a.0, b.0),
        }
    }

    /// Where state `from` goes under action θ (rad): `(state, direction)`, from the cached
    /// sensor action ranges. θ must not be a range endpoint (representative actions never are).
    #[must_use]
    #[inline]
    pub fn transition(&self, from: usize, theta_rad: f64) -> Option<(usize, Rotation)> {
        let r = self.transitions.get(from)?;
        let t = fo_geom::angle::wrap_2pi(theta_rad);
        let k = r.partition_point(|e| e.start_rad <= t);
        let e = if k == 0 { r.last()? } else { &r[k - 1] };
        Some(e.target())
    }

    /// For a model of several parts, two parts (indices into [`Model::parts`]) that no plan
    /// tells apart with this model's readings and actions, if any. A pair of states of
    /// different parts is told apart when some action sends the two where their readings
    /// cannot share a branch, or to a pair that is told apart (a least fixed point over the
    /// pairs, each action one overlap range of the pair's sensor action ranges, §4.5). Every
    /// set of states has a plan when every such pair is told apart and each part alone has
    /// one: following a pair's plan either separates or merges the pair's goal classes, so
    /// the number of goal classes in every branch falls.
    pub(crate) fn inseparable_parts(&self) -> Option<(usize, usize)> {
        if self.parts.len() < 2 || self.is_variants() {
            return None;
        }
        let n = self.n;
        let part: Vec<usize> = (0..n).map(|i| self.part_of(i).unwrap_or(0)).collect();
        // told[a]: the states b of other parts that the pair (a, b) is told apart from.
        let mut told = vec![0u64; n];
        loop {
            let mut changed = false;
            for a in 0..n {
                for b in a + 1..n {
                    if part[a] == part[b] || told[a] & (1u64 << b) != 0 {
                        continue;
                    }
                    let mut apart = false;
                    self.for_each_pair_range(a, b, |_, ta, tb| {
                        apart = apart
                            || !self.may_share_branch(ta, tb)
                            || told[ta.0] & (1u64 << tb.0) != 0;
                    });
                    if apart {
                        told[a] |= 1u64 << b;
                        told[b] |= 1u64 << a;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .find(|&(a, b)| part[a] != part[b] && told[a] & (1u64 << b) == 0)
            .map(|(a, b)| (part[a], part[b]))
    }

    /// Every endpoint of every state's sensor action ranges in increasing angle.
    pub(crate) fn endpoints(&self) -> Vec<Endpoint> {
        self.starts
            .iter()
            .map(|s| Endpoint {
                angle_rad: s.angle_rad,
                state: s.state,
                to: self.transitions[usize::from(s.state)][usize::from(s.range)].to,
            })
            .collect()
    }

    /// Where `state` goes in its range that wraps through 2π (the last one to start).
    pub(crate) fn wrap_target(&self, state: usize) -> Option<u8> {
        self.transitions.get(state)?.last().map(|e| e.to)
    }

    /// For models whose branches split one image by readings alone (`none`, `diameter`):
    /// the maximal sets of all states with shared readings (just all states for `none`).
    /// `None` for `direction` and `force`, whose branches also split by direction.
    pub(crate) fn single_channel_cliques(&self) -> Option<Vec<u64>> {
        match self.sensor {
            SensorModel::None => Some(vec![self.all_states().0]),
            SensorModel::Diameter { .. } => Some(self.channels.first()?.all_cliques().to_vec()),
            SensorModel::Direction | SensorModel::Force { .. } => None,
        }
    }

    /// Calls `visit(action, to_a, to_b)` with every overlap range of the sensor action ranges
    /// of the two states `a` and `b` (unmerged: ranges with equal target sets may still send
    /// the two to different states) and where each of them goes there. A merge of the two
    /// sorted range lists, so O(ranges of a + ranges of b), where
    /// [`Model::for_each_overlap_range`] scans the ranges of all states.
    pub(crate) fn for_each_pair_range(
        &self,
        a: usize,
        b: usize,
        mut visit: impl FnMut(RepresentativeAction, (usize, Rotation), (usize, Rotation)),
    ) {
        let (Some(ra), Some(rb)) = (self.transitions.get(a), self.transitions.get(b)) else {
            return;
        };
        if ra.is_empty() || rb.is_empty() {
            return;
        }
        let min_width = self.min_overlap_width_rad();
        let mut emit = |lo: f64, hi: f64, ea: &Transition, eb: &Transition| {
            if hi - lo < min_width {
                return;
            }
            let (ta, tb) = (ea.target(), eb.target());
            let (mut cw, mut ccw) = (StateSet::EMPTY, StateSet::EMPTY);
            for (state, dir) in [ta, tb] {
                match dir {
                    Rotation::Cw => cw = cw.with(state),
                    Rotation::Ccw => ccw = ccw.with(state),
                }
            }
            let action = RepresentativeAction {
                theta_rad: fo_geom::angle::wrap_2pi(0.5 * (lo + hi)),
                margin_rad: 0.5 * (hi - lo),
                cw: StateSet(self.closed(cw.0)),
                ccw: StateSet(self.closed(ccw.0)),
            };
            visit(action, ta, tb);
        };
        // Before the first start of either list, both are in their last (wrapping) range.
        let (mut ia, mut ib) = (ra.len() - 1, rb.len() - 1);
        let (mut i, mut j) = (0, 0);
        let first = ra[0].start_rad.min(rb[0].start_rad);
        let mut prev = first;
        while i < ra.len() || j < rb.len() {
            let next = match (ra.get(i), rb.get(j)) {
                (Some(x), Some(y)) => x.start_rad.min(y.start_rad),
                (Some(x), None) => x.start_rad,
                (None, Some(y)) => y.start_rad,
                (None, None) => break,
            };
            emit(prev, next, &ra[ia], &rb[ib]);
            while ra.get(i).is_some_and(|x| x.start_rad <= next) {
                ia = i;
                i += 1;
            }
            while rb.get(j).is_some_and(|y| y.start_rad <= next) {
                ib = j;
                j += 1;
            }
            prev = next;
        }
        // The range wrapping through 2π.
        emit(prev, first + TAU, &ra[ia], &rb[ib]);
    }

    /// Calls `visit` with every overlap range of `set`'s sensor action ranges (midpoint,
    /// half-width and outcome) at least [`Model::min_overlap_width_rad`] wide, unmerged, in
    /// increasing angle after the one wrapping through 0.
    pub(crate) fn for_each_overlap_range(
        &self,
        set: StateSet,
        mut visit: impl FnMut(RepresentativeAction),
    ) {
        let _ = self.try_for_each_overlap_range(&self.starts, set, |a| {
            visit(a);
            ControlFlow::<()>::Continue(())
        });
    }

    /// The range starts of the states of `set`, in increasing angle, appended to `out`: what
    /// [`Model::try_for_each_overlap_range`] needs of `set` and of each of its subsets.
    pub(crate) fn range_starts(&self, set: StateSet, out: &mut Vec<RangeStart>) {
        out.extend(
            self.starts
                .iter()
                .filter(|s| set.contains(usize::from(s.state))),
        );
    }

    /// [`Model::for_each_overlap_range`] until `visit` breaks, with what it broke with, over
    /// `starts`, which hold the range starts of every state of `set` in increasing angle (all
    /// of the model's, or those [`Model::range_starts`] gave for a superset).
    pub(crate) fn try_for_each_overlap_range<B>(
        &self,
        starts: &[RangeStart],
        set: StateSet,
        mut visit: impl FnMut(RepresentativeAction) -> ControlFlow<B>,
    ) -> ControlFlow<B> {
        let set = set & self.all_states();
        let min_width = self.min_overlap_width_rad();
        // count[2·to + dir]: how many states of `set` currently go to `to` via `dir`.
        let mut count = [0u16; 128];
        let mut masks = [0u64; 2];
        let mut current = [0u8; 64];
        for i in set.iter() {
            let k = self.transitions[i].len() - 1; // the range wrapping past 2π
            current[i] = k as u8;
            let Transition { to, dir: d, .. } = self.transitions[i][k];
            let c = 2 * usize::from(to) + usize::from(d);
            count[c] += 1;
            masks[usize::from(d)] |= 1u64 << to;
        }
        let mut first_angle = f64::NAN;
        let mut last_angle = f64::NAN;
        let wrap_masks = masks;
        let mut pending: Option<f64> = None;
        for &RangeStart {
            angle_rad: angle,
            state: i,
            range: k,
        } in starts
        {
            if !set.contains(usize::from(i)) {
                continue;
            }
            if let Some(prev) = pending {
                if angle - prev >= min_width {
                    visit(RepresentativeAction {
                        theta_rad: 0.5 * (prev + angle),
                        margin_rad: 0.5 * (angle - prev),
                        cw: StateSet(self.closed(masks[0])),
                        ccw: StateSet(self.closed(masks[1])),
                    })?;
                }
            } else {
                first_angle = angle;
            }
            let i = usize::from(i);
            let Transition {
                to: old_to,
                dir: old_d,
                ..
            } = self.transitions[i][usize::from(current[i])];
            let c = 2 * usize::from(old_to) + usize::from(old_d);
            count[c] -= 1;
            if count[c] == 0 {
                masks[usize::from(old_d)] &= !(1u64 << old_to);
            }
            current[i] = k;
            let Transition { to, dir: d, .. } = self.transitions[i][usize::from(k)];
            let c = 2 * usize::from(to) + usize::from(d);
            count[c] += 1;
            masks[usize::from(d)] |= 1u64 << to;
            pending = Some(angle);
            last_angle = angle;
        }
        // The range wrapping through 2π.
        if pending.is_some() {
            let width = first_angle + TAU - last_angle;
            if width >= min_width {
                visit(RepresentativeAction {
                    theta_rad: fo_geom::angle::wrap_2pi(last_angle + 0.5 * width),
                    margin_rad: 0.5 * width,
                    cw: StateSet(self.closed(wrap_masks[0])),
                    ccw: StateSet(self.closed(wrap_masks[1])),
                })?;
            }
        }
        ControlFlow::Continue(())
    }

    /// The overlap range of `set` that holds the angle `theta_rad` (in [0, 2π)), as
    /// [`Model::for_each_overlap_range`] gives it (the same width, midpoint and targets),
    /// or `None` where it is narrower than [`Model::min_overlap_width_rad`] (no action) or
    /// `set` is empty. Each state's range there is found by bisection.
    pub(crate) fn overlap_range_at(
        &self,
        set: StateSet,
        theta_rad: f64,
    ) -> Option<RepresentativeAction> {
        let set = set & self.all_states();
        // The set's range starts nearest below (at most) and above θ, and its first and last
        // ones (for the range that wraps through 2π).
        let (mut below, mut above) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut first, mut last) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut masks = [0u64; 2];
        for i in set.iter() {
            let r = &self.transitions[i];
            let k = r.partition_point(|e| e.start_rad <= theta_rad);
            if k > 0 {
                below = below.max(r[k - 1].start_rad);
            }
            if let Some(next) = r.get(k) {
                above = above.min(next.start_rad);
            }
            first = first.min(r.first()?.start_rad);
            last = last.max(r.last()?.start_rad);
            let Transition { to, dir, .. } = if k == 0 { *r.last()? } else { r[k - 1] };
            masks[usize::from(dir)] |= 1u64 << to;
        }
        if set.is_empty() {
            return None;
        }
        let (theta_rad, width) = if below.is_finite() && above.is_finite() {
            (0.5 * (below + above), above - below)
        } else {
            // θ lies in the range wrapping through 2π, from the last start to the first.
            let width = first + TAU - last;
            (fo_geom::angle::wrap_2pi(last + 0.5 * width), width)
        };
        (width >= self.min_overlap_width_rad()).then(|| RepresentativeAction {
            theta_rad,
            margin_rad: 0.5 * width,
            cw: StateSet(self.closed(masks[0])),
            ccw: StateSet(self.closed(masks[1])),
        })
    }

    /// The distinct representative actions of `set` (paper §4.5): the endpoints of the action
    /// ranges of all its states are merged; each overlap range between consecutive distinct
    /// endpoints gives its midpoint as action and half its width as margin. Actions with the
    /// same outcome are merged, keeping the largest margin. Never an endpoint: ranges narrower
    /// than [`MIN_OVERLAP_WIDTH_RAD`] are dropped, and so are those whose margin is below the
    /// model's minimum ([`Model::with_min_margin_rad`]).
    pub fn representative_actions(&self, set: StateSet, out: &mut Vec<RepresentativeAction>) {
        out.clear();
        let set = set & self.all_states();
        self.for_each_overlap_range(set, |a| out.push(a));
        // Merge actions with the same outcome, keeping the largest margin.
        out.sort_unstable_by(|a, b| {
            (a.cw, a.ccw)
                .cmp(&(b.cw, b.ccw))
                .then(b.margin_rad.total_cmp(&a.margin_rad))
        });
        out.dedup_by(|later, earlier| (later.cw, later.ccw) == (earlier.cw, earlier.ccw));
    }

    /// The outcomes of an action whose CW and CCW target sets are `cw` and `ccw`: one for
    /// `none`, one per direction for `direction`, per direction the maximal sets of
    /// indistinguishable forces for `force`, the maximal sets of indistinguishable widths for
    /// `diameter` (paper §4.2, §5.1).
    pub fn outcomes(&self, cw: StateSet, ccw: StateSet, out: &mut Vec<Outcome>) {
        out.clear();
        let mut cliques: Vec<Clique> = Vec::new();
        match self.sensor {
            SensorModel::None => {
                let all = cw | ccw;
                if !all.is_empty() {
                    out.push(Outcome {
                        direction: None,
                        force_n: None,
                        width_m: None,
                        states: all,
                    });
                }
            }
            SensorModel::Direction => {
                for (d, set) in [(Rotation::Cw, cw), (Rotation::Ccw, ccw)] {
                    if !set.is_empty() {
                        out.push(Outcome {
                            direction: Some(d),
                            force_n: None,
                            width_m: None,
                            states: set,
                        });
                    }
                }
            }
            SensorModel::Force { .. } => {
                for (k, (d, set)) in [(Rotation::Cw, cw), (Rotation::Ccw, ccw)]
                    .into_iter()
                    .enumerate()
                {
                    self.channels[k].cliques(set, &mut cliques);
                    out.extend(cliques.iter().map(|c| Outcome {
                        direction: Some(d),
                        force_n: Some(c.range),
                        width_m: None,
                        states: c.set,
                    }));
                }
            }
            SensorModel::Diameter { .. } => {
                self.channels[0].cliques(cw | ccw, &mut cliques);
                out.extend(cliques.iter().map(|c| Outcome {
                    direction: None,
                    force_n: None,
                    width_m: Some(c.range),
                    states: c.set,
                }));
            }
        }
    }

    /// What of an action's CW and CCW target sets decides its branches ([`Model::branch_sets`]):
    /// both for `direction` and `force`, only their union for `none` and `diameter` (which read
    /// no direction).
    #[inline]
    pub(crate) fn branch_key(&self, cw: StateSet, ccw: StateSet) -> (StateSet, StateSet) {
        match self.sensor {
            SensorModel::None | SensorModel::Diameter { .. } => (cw | ccw, StateSet::EMPTY),
            SensorModel::Direction | SensorModel::Force { .. } => (cw, ccw),
        }
    }

    /// The state sets of the outcomes of an action with CW and CCW target sets `cw`, `ccw`
    /// (those of [`Model::outcomes`], without their reading ranges), appended to `out`; a
    /// set whose intervals pairwise overlap needs no sweep.
    #[inline]
    pub(crate) fn branch_sets(&self, cw: StateSet, ccw: StateSet, out: &mut Vec<StateSet>) {
        let push_cliques = |ch: &Channel, set: StateSet, out: &mut Vec<StateSet>| {
            if ch.is_one_clique(set) {
                if !set.is_empty() {
                    out.push(set);
                }
            } else {
                ch.clique_sets(set, out);
            }
        };
        match self.sensor {
            SensorModel::None => out.extend([cw | ccw].into_iter().filter(|s| !s.is_empty())),
            SensorModel::Direction => out.extend([cw, ccw].into_iter().filter(|s| !s.is_empty())),
            SensorModel::Force { .. } => {
                push_cliques(&self.channels[0], cw, out);
                push_cliques(&self.channels[1], ccw, out);
            }
            SensorModel::Diameter { .. } => push_cliques(&self.channels[0], cw | ccw, out),
        }
    }

    /// The size of the largest outcome of an action with CW and CCW target sets `cw`, `ccw`
    /// (as [`Model::outcomes`] would give, without building them).
    /// Capped at `cap`: the exact size when it is below `cap`, else `cap` (the sweeps stop early
    /// once a branch that large is seen).
    #[inline]
    pub(crate) fn largest_outcome_up_to(&self, cw: StateSet, ccw: StateSet, cap: usize) -> usize {
        match self.sensor {
            SensorModel::None => (cw | ccw).len().min(cap),
            SensorModel::Direction => cw.len().max(ccw.len()).min(cap),
            SensorModel::Force { .. } => {
                let first = self.channels[0].max_clique_up_to(cw, cap);
                if first >= cap {
                    cap
                } else {
                    first.max(self.channels[1].max_clique_up_to(ccw, cap))
                }
            }
            SensorModel::Diameter { .. } => self.channels[0].max_clique_up_to(cw | ccw, cap),
        }
    }

    /// The outcomes of the first push of a part in unknown orientation (DESIGN.md "What a plan
    /// means"): every state can be reached with either direction, split by the readings the
    /// model takes, plus — where the model reads the direction — the no-step branch (the part
    /// met the fence flat: all states, no information). The diameter sensor reads the width
    /// whether or not the part turned, so it has no separate no-step branch.
    pub fn first_push_outcomes(&self, out: &mut Vec<Outcome>) {
        let all = self.all_states();
        match self.sensor {
            SensorModel::None => self.outcomes(all, StateSet::EMPTY, out),
            SensorModel::Diameter { .. } => self.outcomes(all, all, out),
            SensorModel::Direction | SensorModel::Force { .. } => {
                self.outcomes(all, all, out);
                out.push(Outcome {
                    direction: None,
                    force_n: None,
                    width_m: None,
                    states: all,
                });
            }
        }
    }
}

/// The force reading channels, one per direction: f_ideal·(1 ± tolerance) (paper §4.2,
/// §7.2.2), or the interval given for the state and direction.
fn force_channels(
    forces: &[IdealForces],
    tolerance: f64,
    intervals: Option<&ForceIntervals>,
) -> Vec<Channel> {
    DIRS.iter()
        .map(|&d| {
            Channel::new(
                forces
                    .iter()
                    .enumerate()
                    .map(|(i, f)| {
                        intervals.and_then(|iv| iv.get(i, d)).unwrap_or_else(|| {
                            let v = f.for_direction(d);
                            [v * (1.0 - tolerance), v * (1.0 + tolerance)]
                        })
                    })
                    .collect(),
            )
        })
        .collect()
}

/// The goal classes of a model's states: per state its class, the class's index, and the
/// model-wide goal kind (one state when every part's goal is one state).
struct GoalClasses {
    class_of: Vec<StateSet>,
    index: Vec<u8>,
    goal: GoalKind,
}

/// Goal classes (paper §4.1, Lemmas 6.2 and 6.4; DESIGN.md "What a plan means"), part by part
/// (states of different parts are never one goal: the plan must tell the parts apart), setting
/// each part's goal kind in `parts`. A symmetry shift s of a part (a multiple of n/p, p its
/// period count) maps every state j to j + s and commutes with the push function, so states
/// j and j + s always reach equivalent states with the same direction; the readings can
/// separate them only if for some state and channel the reading intervals of j and j + s are
/// disjoint. The shifts that never separate generate a subgroup of the rotations; its orbits
/// are the goal classes. With no readings (`none`) or directions only, that is every shift, so
/// the classes are those of `fo_geom::symmetry::equivalent`.
fn goal_classes(parts: &mut [PartStates], channels: &[Channel]) -> GoalClasses {
    let total: usize = parts.iter().map(|p| p.n).sum();
    let mut class_of = Vec::with_capacity(total);
    let mut index = Vec::with_capacity(total);
    let mut base = 0usize;
    for part in parts.iter_mut() {
        let (n, o) = (part.n, part.first);
        let p = part.period_count.max(1);
        let unit = n / p;
        let mut step = n; // generator of the subgroup of inseparable shifts
        for k in 1..p {
            let s = k * unit;
            let inseparable = channels
                .iter()
                .all(|ch| (0..n).all(|j| ch.overlap(o + j, o + (j + s) % n)));
            if inseparable {
                step = gcd(step, s);
            }
        }
        for i in 0..n {
            class_of.push(StateSet::from_ids(
                (0..n)
                    .filter(|&j| (j + n - i).is_multiple_of(step))
                    .map(|j| o + j),
            ));
            index.push((base + i % step) as u8);
        }
        base += step;
        part.goal = if step == n {
            GoalKind::State
        } else {
            GoalKind::SymmetryClass
        };
    }
    let goal = if parts.iter().all(|p| p.goal == GoalKind::State) {
        GoalKind::State
    } else {
        GoalKind::SymmetryClass
    };
    GoalClasses {
        class_of,
        index,
        goal,
    }
}

/// The goal classes of centre-of-mass variants (the parts of `parts`, the nominal one first):
/// a state's class is every state, of any variant, on a hull edge of the nominal class of its
/// own edge (`classes`, computed part by part); an edge stable for no nominal state is a class
/// of its own. Every variant takes the nominal part's goal kind.
fn join_by_hull_edge(
    parts: &mut [PartStates],
    classes: &GoalClasses,
    edges: &[usize],
) -> GoalClasses {
    let nominal = parts.first().map_or(0..0, PartStates::ids);
    // The key of an edge: the smallest edge of its nominal class, or itself.
    let key = |edge: usize| {
        nominal
            .clone()
            .find(|&i| edges[i] == edge)
            .map_or(edge, |i| {
                classes.class_of[i]
                    .iter()
                    .map(|j| edges[j])
                    .min()
                    .unwrap_or(edge)
            })
    };
    let keys: Vec<usize> = edges.iter().map(|&e| key(e)).collect();
    let mut distinct: Vec<usize> = keys.clone();
    distinct.sort_unstable();
    distinct.dedup();
    let class_of = keys
        .iter()
        .map(|k| StateSet::from_ids((0..keys.len()).filter(|&j| keys[j] == *k)))
        .collect();
    let index = keys
        .iter()
        .map(|k| distinct.partition_point(|d| d < k) as u8)
        .collect();
    let goal = parts.first().map_or(GoalKind::State, |p| p.goal);
    for p in parts.iter_mut() {
        p.goal = goal;
    }
    GoalClasses {
        class_of,
        index,
        goal,
    }
}

/// Whether no action can ever take two distinct states to the same state with the same
/// direction: two sources land together only if their facing angles ψ_i − θ, ψ_j − θ lie in one
/// open half-basin (a sensor resting range, paper §4.3), so that needs |ψ_i − ψ_j| below the
/// widest half-basin.
fn no_merge(model: &PushModel) -> bool {
    let states = model.states();
    let widest = states
        .iter()
        .map(|s| (s.psi_rad - s.basin.lo_rad).max(s.basin.hi_rad - s.psi_rad))
        .fold(0.0_f64, f64::max);
    let n = states.len();
    (0..n).all(|i| {
        let next = states[(i + 1) % n].psi_rad;
        let gap = fo_geom::angle::wrap_2pi(next - states[i].psi_rad);
        n == 1 || gap >= widest
    })
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direction model of an 11-sided near-disc whose centre of mass is off its centre.
    fn disc_model() -> Model {
        let outline: Vec<nalgebra::Point2<f64>> = (0..11)
            .map(|j| {
                let a = TAU * f64::from(j) / 11.0 + 0.07 * f64::from(j % 3);
                let r = 0.03 * (1.0 + 0.02 * f64::from(j % 4));
                nalgebra::Point2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let part = fo_geom::Part::new(fo_geom::PartSpec {
            name: "disc".into(),
            outline_m: outline,
            center_of_mass_m: Some(nalgebra::Point2::new(0.0004, -0.0002)),
            mass_kg: 0.2,
            friction: 0.4,
        })
        .expect("a valid part"); // ok: a fixed convex outline, a valid part with a model.
        let model = Model::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction);
        model.expect("a model") // ok: as above.
    }

    /// The pair sweep gives the overlap ranges of the general sweep over the pair's set, with
    /// each state's transition at the midpoint.
    #[test]
    fn pair_ranges_match_the_general_sweep() {
        let model = disc_model();
        let n = model.n();
        assert!(n >= 8, "n = {n}");
        for a in 0..n {
            for b in 0..n {
                let mut general = Vec::new();
                model.for_each_overlap_range(StateSet::single(a).with(b), |x| general.push(x));
                let mut pair = Vec::new();
                model.for_each_pair_range(a, b, |x, ta, tb| pair.push((x, ta, tb)));
                general.sort_by(|x, y| x.theta_rad.total_cmp(&y.theta_rad));
                pair.sort_by(|x, y| x.0.theta_rad.total_cmp(&y.0.theta_rad));
                assert_eq!(general.len(), pair.len(), "pair ({a}, {b})");
                for (g, (p, ta, tb)) in general.iter().zip(&pair) {
                    assert!((g.theta_rad - p.theta_rad).abs() < 1e-12, "({a}, {b})");
                    assert!((g.margin_rad - p.margin_rad).abs() < 1e-12, "({a}, {b})");
                    assert_eq!((g.cw, g.ccw), (p.cw, p.ccw), "({a}, {b})");
                    assert_eq!(model.transition(a, p.theta_rad), Some(*ta));
                    assert_eq!(model.transition(b, p.theta_rad), Some(*tb));
                }
            }
        }
    }

    /// The overlap range found at an angle is the one of the general sweep that holds it, the
    /// same in every field, and none where no action of the sweep holds it.
    #[test]
    fn overlap_range_at_matches_the_sweep() {
        let model = disc_model();
        let n = model.n();
        // Sets and angles spread evenly by multiplicative hashing and the golden ratio.
        let mut angles = (1..).map(|k: u32| (f64::from(k) * 0.618_033_988_749_895).fract() * TAU);
        for k in 1..=300u64 {
            let set = StateSet(k.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 7 & StateSet::all(n).0);
            let mut sweep = Vec::new();
            model.for_each_overlap_range(set, |a| sweep.push(a));
            for a in &sweep {
                assert_eq!(model.overlap_range_at(set, a.theta_rad), Some(*a), "{set}");
            }
            for theta in angles.by_ref().take(20) {
                let holding = sweep.iter().find(|a| {
                    let d = fo_geom::angle::wrap_pi(theta - a.theta_rad);
                    -a.margin_rad <= d && d < a.margin_rad
                });
                assert_eq!(
                    model.overlap_range_at(set, theta),
                    holding.copied(),
                    "{set} at {theta}"
                );
            }
        }
    }
}
