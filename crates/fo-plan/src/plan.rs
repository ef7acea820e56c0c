//! The plan format `fo-plan/1` (DESIGN.md "What a plan means"): a stable, versioned JSON tree
//! of push-align operations and reading conditions.
//!
//! A plan for several parts ([`crate::Planner::for_parts`]) is the same format with three
//! additions, all absent from a single part's plan (whose file is unchanged):
//!
//! - `parts`: the parts in planning order, each with `name`, `hash` (`Part::content_hash`),
//!   `first_state` and `n` (its states are the plan's `first_state..first_state + n`) and
//!   `goal` (`"state"` or `"symmetry-class"`, that part's goal). `part` then names them all:
//!   `name` their names joined by `" + "`, `hash` [`parts_hash`](crate::planner::parts_hash)
//!   of their names and hashes.
//! - each entry of `states`: `part`, the index of its part in `parts` (ψ is in that part's
//!   frame).
//! - each done node: `part`, the index of the part it ends with; its states are that part's.
//!
//! [`Plan::check`] holds the three to each other (contiguous ranges covering every state,
//! distinct names, the combined `part`), and plan replay ([`crate::verify()`]) and re-planning
//! refuse a planner of other parts (the combined hash differs).

use std::fmt;

use fo_geom::Rotation;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::algorithm::Algorithm;
use crate::error::PlanError;
use crate::intervals::ForceIntervals;
use crate::model::GoalKind;
use crate::sensor::{SensorKind, SensorModel};

/// The format tag of plan files written by this version.
pub const PLAN_FORMAT: &str = "fo-plan/1";

/// The margin of the first push from unknown orientation (degrees): any rotation will do, as
/// the orientation is unknown anyway. Also the smallest margin of a plan with no push.
pub const FIRST_PUSH_MARGIN_DEG: f64 = 180.0;

/// How much a plan's stated margins may fall short of its minimum margin (degrees): the
/// minimum is stated to nine decimals ([`nanodegrees`]).
const MARGIN_SLACK_DEG: f64 = 1e-9;

/// `deg` rounded to nine decimals: a minimum margin asked in degrees, turned into radians for
/// the planner and back, reads as it was asked (12°, not 12.000000000000002°).
pub(crate) fn nanodegrees(deg: f64) -> f64 {
    (deg * 1e9).round() / 1e9
}

/// A conditional orienting plan.
///
/// Files without `min_margin_deg` and `smallest_margin_deg` (written before plans had a
/// minimum margin) load with a minimum margin of 0 and the smallest margin of their tree;
/// files without `optimal` and `lower_bound` (written before plans had a budget) load as
/// optimal when the optimal planner made them (lower bound: the length), else with a lower
/// bound of 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "PlanFile")]
pub struct Plan {
    /// Always [`PLAN_FORMAT`].
    pub format: String,
    /// The part it was made for.
    pub part: PartRef,
    /// The sensor model it assumes.
    pub sensor: SensorSpec,
    /// The planner that made it (`"optimal"` or `"greedy"` in the file).
    pub planner: Algorithm,
    /// Worst-case number of pushes, the very first push included and every branch (the
    /// no-step branch of the first push too).
    pub length: usize,
    /// Worst-case number of pushes when the first push rotates the part (the no-step branch
    /// left out).
    pub length_if_first_push_rotates: usize,
    /// Whether `length` is proven to be the fewest pushes any plan needs (`lower_bound` equals
    /// it): always for an optimal plan searched to the end, not where the planner's budget
    /// ([`crate::Budget`]) ran out first, and for a greedy plan only where a lower bound meets
    /// its length.
    pub optimal: bool,
    /// A proven lower bound on the length of every plan for the same part, sensor and minimum
    /// margin (pushes, ≤ `length`; equal to it when `optimal`).
    pub lower_bound: usize,
    /// The smallest margin the plan's actions were allowed (degrees, ≥ 0, to nine decimals):
    /// the planner's [`Planner::with_min_margin_rad`](crate::Planner::with_min_margin_rad), 0
    /// for the paper's planner.
    pub min_margin_deg: f64,
    /// The smallest margin of the plan's actions (degrees): how far the manipulator's rotation
    /// may err at every push and still give the planned outcomes; at least `min_margin_deg`.
    /// [`FIRST_PUSH_MARGIN_DEG`] when the only push is the first one from unknown orientation.
    pub smallest_margin_deg: f64,
    /// What the done nodes reach (`"state"` or `"symmetry-class"` in the file); for several
    /// parts, `symmetry-class` when some part's goal is one (see [`PlanPart::goal`]).
    pub goal: GoalKind,
    /// For a plan of several parts, the parts in planning order; empty (and absent from the
    /// file) for one part.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<PlanPart>,
    /// For a plan made for a centre of mass known only to lie in a set
    /// ([`crate::Planner::for_variants`]), the centres of mass planned for, the part's own
    /// first; empty (and absent from the file) otherwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub centres_of_mass: Vec<PlanVariant>,
    /// The part's stable states (for several parts, every part's, numbered part by part; for
    /// centre-of-mass variants, every variant's, numbered variant by variant).
    pub states: Vec<StateEntry>,
    /// The first node: for a plan from unknown orientation, the first push with
    /// `rotate_ccw_deg: 0`.
    pub root: Node,
}

/// A plan as its file holds it: the margin fields may be missing (files written before plans
/// had a minimum margin).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    format: String,
    part: PartRef,
    sensor: SensorSpec,
    planner: Algorithm,
    length: usize,
    length_if_first_push_rotates: usize,
    #[serde(default)]
    optimal: Option<bool>,
    #[serde(default)]
    lower_bound: Option<usize>,
    #[serde(default)]
    min_margin_deg: f64,
    #[serde(default)]
    smallest_margin_deg: Option<f64>,
    goal: GoalKind,
    #[serde(default)]
    parts: Vec<PlanPart>,
    #[serde(default)]
    centres_of_mass: Vec<PlanVariant>,
    states: Vec<StateEntry>,
    root: Node,
}

impl From<PlanFile> for Plan {
    fn from(f: PlanFile) -> Self {
        // Before plans had a budget, optimal plans were optimal (the search failed otherwise)
        // and greedy ones claimed nothing.
        let optimal = f.optimal.unwrap_or(f.planner == Algorithm::Optimal);
        let lower_bound = f.lower_bound.unwrap_or(if optimal { f.length } else { 0 });
        Self {
            optimal,
            lower_bound,
            smallest_margin_deg: f
                .smallest_margin_deg
                .unwrap_or_else(|| f.root.smallest_margin_deg()),
            format: f.format,
            part: f.part,
            sensor: f.sensor,
            planner: f.planner,
            length: f.length,
            length_if_first_push_rotates: f.length_if_first_push_rotates,
            min_margin_deg: f.min_margin_deg,
            goal: f.goal,
            parts: f.parts,
            centres_of_mass: f.centres_of_mass,
            states: f.states,
            root: f.root,
        }
    }
}

/// The part a plan was made for.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartRef {
    /// Part name.
    pub name: String,
    /// `Part::content_hash()`: 16 hex digits.
    pub hash: String,
}

/// The sensor model of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// The model (`"none"`, `"direction"`, `"force"` or `"diameter"` in the file).
    pub kind: SensorKind,
    /// Relative force tolerance (for `force`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Width uncertainty (mm, for `diameter`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_mm: Option<f64>,
    /// Force intervals that replaced the tolerance's for some states and directions (for
    /// `force`; [`crate::Planner::with_force_intervals`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_intervals: Option<ForceIntervals>,
}

/// One centre of mass a plan was made for ([`Plan::centres_of_mass`]): the part with its
/// centre of mass moved, and where its stable states lie among the plan's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanVariant {
    /// The centre of mass's offset from the part's (mm, part frame; `[0, 0]` for the first).
    pub offset_mm: [f64; 2],
    /// `Part::content_hash()` of the part with its centre of mass there: 16 hex digits.
    pub hash: String,
    /// The plan's id of this variant's state 0.
    pub first_state: usize,
    /// The variant's number of stable states.
    pub n: usize,
}

/// One part of a plan for several parts.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanPart {
    /// Part name.
    pub name: String,
    /// `Part::content_hash()`: 16 hex digits.
    pub hash: String,
    /// The plan's id of the part's state 0.
    pub first_state: usize,
    /// The part's number of stable states.
    pub n: usize,
    /// What the plan's done nodes of this part reach.
    pub goal: GoalKind,
}

impl SensorSpec {
    /// The spec of a sensor model.
    #[must_use]
    pub fn of(model: SensorModel) -> Self {
        let (tolerance, delta_mm) = match model {
            SensorModel::Force { tolerance } => (Some(tolerance), None),
            SensorModel::Diameter { delta_m } => (None, Some(delta_m * 1e3)),
            _ => (None, None),
        };
        Self {
            kind: model.kind(),
            tolerance,
            delta_mm,
            force_intervals: None,
        }
    }

    /// The sensor model it describes, its parameters validated.
    pub fn model(&self) -> Result<SensorModel, PlanError> {
        let missing = |field| PlanError::MissingSensorParameter {
            kind: self.kind,
            field,
        };
        match self.kind {
            SensorKind::None => Ok(SensorModel::None),
            SensorKind::Direction => Ok(SensorModel::Direction),
            SensorKind::Force => {
                SensorModel::force(self.tolerance.ok_or_else(|| missing("tolerance"))?)
            }
            SensorKind::Diameter => {
                SensorModel::diameter(self.delta_mm.ok_or_else(|| missing("delta_mm"))? * 1e-3)
            }
        }
    }
}

// The goal kind is the planning model's (crate::model); its names in plan files live here,
// with the rest of the format.
const GOAL_NAMES: [&str; 2] = ["state", "symmetry-class"];

impl fmt::Display for GoalKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for GoalKind {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for GoalKind {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = std::borrow::Cow::<'de, str>::deserialize(deserializer)?;
        [GoalKind::State, GoalKind::SymmetryClass]
            .into_iter()
            .find(|g| g.as_str() == name)
            .ok_or_else(|| serde::de::Error::unknown_variant(&name, &GOAL_NAMES))
    }
}

/// A stable state as listed in a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateEntry {
    /// State id.
    pub id: usize,
    /// Stable facing angle ψ (degrees, [0, 360)).
    pub psi_deg: f64,
    /// For a plan of several parts, the index of the state's part in [`Plan::parts`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<usize>,
    /// For a plan of centre-of-mass variants, the index of the state's variant in
    /// [`Plan::centres_of_mass`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<usize>,
}

/// A node of the plan tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Node {
    /// Rotate, push, and follow the branch that matches the reading.
    Push(PushNode),
    /// The goal is reached.
    Done(DoneNode),
}

/// A node that pushes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushNode {
    /// States the part may be in before this push.
    pub states: Vec<usize>,
    /// The rotation before the push.
    pub action: Action,
    /// One branch per reading condition.
    pub branches: Vec<Branch>,
}

/// A goal node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoneNode {
    /// The state, or the symmetry class of states, the part is in.
    pub states: Vec<usize>,
    /// Always `true`.
    pub done: bool,
    /// For a plan of several parts, the index of the part that arrived in [`Plan::parts`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<usize>,
}

/// The rotation of a push-align operation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Action {
    /// Counter-clockwise rotation of the part before the push (degrees, [0, 360)).
    pub rotate_ccw_deg: f64,
    /// Half the width of the overlap range the action was taken from (degrees): how far the
    /// rotation may err and still give the planned outcomes.
    pub margin_deg: f64,
}

/// A reading condition and the node to go on with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Branch {
    /// Rotation direction read; `null` for "no step seen" (or, where the model reads no
    /// direction, for any direction).
    #[serde(default)]
    pub direction: Option<Rotation>,
    /// Force readings (N, closed interval) of this branch, for `force`.
    #[serde(default)]
    pub force_n: Option<[f64; 2]>,
    /// Width readings (mm, closed interval) of this branch, for `diameter`.
    #[serde(default)]
    pub width_mm: Option<[f64; 2]>,
    /// Where to go on.
    pub node: Node,
}

impl Node {
    /// States the part may be in at this node.
    #[must_use]
    pub fn states(&self) -> &[usize] {
        match self {
            Node::Push(p) => &p.states,
            Node::Done(d) => &d.states,
        }
    }

    /// Worst-case number of pushes from this node to a goal.
    #[must_use]
    pub fn depth(&self) -> usize {
        match self {
            Node::Done(_) => 0,
            Node::Push(p) => 1 + p.branches.iter().map(|b| b.node.depth()).max().unwrap_or(0),
        }
    }

    /// The smallest margin of the actions in the tree below and including this node
    /// (degrees); [`FIRST_PUSH_MARGIN_DEG`] for a done node (no push, no rotation to err).
    #[must_use]
    pub fn smallest_margin_deg(&self) -> f64 {
        match self {
            Node::Done(_) => FIRST_PUSH_MARGIN_DEG,
            Node::Push(p) => p
                .branches
                .iter()
                .map(|b| b.node.smallest_margin_deg())
                .fold(p.action.margin_deg, f64::min),
        }
    }

    /// Number of nodes in the tree below and including this one.
    #[must_use]
    pub fn size(&self) -> usize {
        match self {
            Node::Done(_) => 1,
            Node::Push(p) => 1 + p.branches.iter().map(|b| b.node.size()).sum::<usize>(),
        }
    }
}

impl Plan {
    /// The plan as pretty JSON.
    pub fn to_json(&self) -> Result<String, PlanError> {
        serde_json::to_string_pretty(self).map_err(|e| PlanError::BadPlan(e.to_string()))
    }

    /// Parses and checks a plan file's JSON: format tag, sensor, state ids, goal nodes.
    pub fn from_json(text: &str) -> Result<Self, PlanError> {
        let plan: Plan =
            serde_json::from_str(text).map_err(|e| PlanError::BadPlan(e.to_string()))?;
        plan.check()?;
        Ok(plan)
    }

    /// Checks the plan's consistency (as [`Plan::from_json`] does): format, sensor, state
    /// ids, goal nodes, the length and the margins (the smallest one stated is the tree's, and
    /// at least the minimum margin).
    pub fn check(&self) -> Result<(), PlanError> {
        if self.format != PLAN_FORMAT {
            return Err(PlanError::UnsupportedFormat(self.format.clone()));
        }
        self.sensor.model()?;
        let n = self.states.len();
        if n == 0 || n > 64 || self.states.iter().enumerate().any(|(k, s)| s.id != k) {
            return Err(PlanError::BadPlan(
                "states must list ids 0..n−1 in order, n ≤ 64".into(),
            ));
        }
        self.check_parts()?;
        self.check_variants()?;
        check_node(&self.root, n, 0)?;
        self.check_done_parts(&self.root)?;
        let depth = self.root.depth();
        if depth != self.length {
            return Err(PlanError::LengthMismatch {
                length: self.length,
                depth,
            });
        }
        if self.lower_bound > self.length || self.optimal != (self.lower_bound == self.length) {
            return Err(PlanError::BadPlan(format!(
                "lower_bound {} and optimal {} do not fit length {} (lower_bound ≤ length, optimal exactly when they are equal)",
                self.lower_bound, self.optimal, self.length
            )));
        }
        if !(self.min_margin_deg.is_finite() && self.min_margin_deg >= 0.0) {
            return Err(PlanError::BadPlan(format!(
                "min_margin_deg {} must be finite and ≥ 0",
                self.min_margin_deg
            )));
        }
        let smallest = self.root.smallest_margin_deg();
        if self.smallest_margin_deg != smallest {
            return Err(PlanError::BadPlan(format!(
                "smallest_margin_deg {} but the smallest margin of the tree is {smallest}",
                self.smallest_margin_deg
            )));
        }
        if smallest < self.min_margin_deg - MARGIN_SLACK_DEG {
            return Err(PlanError::BadPlan(format!(
                "an action's margin {smallest}° is below min_margin_deg {}",
                self.min_margin_deg
            )));
        }
        Ok(())
    }

    /// The ψ of a state (degrees).
    #[must_use]
    pub fn psi_deg(&self, id: usize) -> Option<f64> {
        self.states.get(id).map(|s| s.psi_deg)
    }

    /// Whether the plan is for several parts.
    #[must_use]
    pub fn is_multi_part(&self) -> bool {
        !self.parts.is_empty()
    }

    /// For a plan of several parts, the part of state `id` (`None` for one part's plan).
    #[must_use]
    pub fn part_of_state(&self, id: usize) -> Option<&PlanPart> {
        self.parts.get(self.states.get(id)?.part?)
    }

    /// The name of the part of state `id`: its part's for several parts, else the plan's.
    #[must_use]
    pub fn part_name_of_state(&self, id: usize) -> &str {
        self.part_of_state(id)
            .map_or(self.part.name.as_str(), |p| p.name.as_str())
    }

    /// `parts`, the states' and `part` against each other: no part fields in a single part's
    /// plan; for several parts, at least two of distinct names, contiguous state ranges from
    /// 0 covering every state, each state naming its part, and `part` naming them all.
    fn check_parts(&self) -> Result<(), PlanError> {
        let bad = |why: String| Err(PlanError::BadPlan(why));
        if self.parts.is_empty() {
            if self.states.iter().any(|s| s.part.is_some()) {
                return bad("a state names a part, but the plan lists no parts".into());
            }
            return Ok(());
        }
        if self.parts.len() < 2 {
            return bad("parts lists one part: a single part's plan has no parts".into());
        }
        let mut next = 0;
        for (k, p) in self.parts.iter().enumerate() {
            if self.parts[..k].iter().any(|q| q.name == p.name) {
                return bad(format!("parts name \"{}\" twice", p.name));
            }
            if p.first_state != next || p.n == 0 {
                return bad(format!(
                    "part \"{}\" has states {}..{}, but its states must follow the previous part's from {next}",
                    p.name,
                    p.first_state,
                    p.first_state + p.n
                ));
            }
            next += p.n;
            if let Some(s) = self.states[p.first_state.min(self.states.len())..]
                .iter()
                .take(p.n)
                .find(|s| s.part != Some(k))
            {
                return bad(format!(
                    "state {} lies in part \"{}\"'s range but names part {:?}",
                    s.id, p.name, s.part
                ));
            }
        }
        if next != self.states.len() {
            return bad(format!(
                "the parts have {next} states in all, the plan lists {}",
                self.states.len()
            ));
        }
        let symmetric = self.parts.iter().any(|p| p.goal == GoalKind::SymmetryClass);
        if symmetric != (self.goal == GoalKind::SymmetryClass) {
            return bad(format!(
                "goal {} does not fit its parts' goals (symmetry-class exactly when some part's is)",
                self.goal
            ));
        }
        let name = self
            .parts
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(" + ");
        let hash = crate::planner::parts_hash(
            self.parts
                .iter()
                .map(|p| (p.name.as_str(), p.hash.as_str())),
        );
        if self.part.name != name || self.part.hash != hash {
            return bad(format!(
                "part {:?} ({}) does not name its parts: expected {name:?} ({hash})",
                self.part.name, self.part.hash
            ));
        }
        Ok(())
    }

    /// `centres_of_mass` and the states' `variant` against each other: none in a plan without
    /// variants; otherwise no `parts`, at least two variants, the first the part itself (offset
    /// 0, the plan's hash), contiguous state ranges from 0 covering every state, and each state
    /// naming its variant.
    fn check_variants(&self) -> Result<(), PlanError> {
        let bad = |why: String| Err(PlanError::BadPlan(why));
        if self.centres_of_mass.is_empty() {
            if self.states.iter().any(|s| s.variant.is_some()) {
                return bad(
                    "a state names a variant, but the plan lists no centres_of_mass".into(),
                );
            }
            return Ok(());
        }
        if !self.parts.is_empty() {
            return bad("a plan lists both parts and centres_of_mass".into());
        }
        match self.centres_of_mass.as_slice() {
            [first, _, ..] if first.offset_mm == [0.0, 0.0] && first.hash == self.part.hash => {}
            _ => {
                return bad(
                    "centres_of_mass must list at least two, the first the part's own (offset_mm [0, 0], the plan's hash)"
                        .into(),
                );
            }
        }
        let mut next = 0usize;
        for (k, v) in self.centres_of_mass.iter().enumerate() {
            if !v.offset_mm.iter().all(|x| x.is_finite()) {
                return bad(format!(
                    "centres_of_mass[{k}].offset_mm {:?} is not finite",
                    v.offset_mm
                ));
            }
            if self.centres_of_mass[..k]
                .iter()
                .any(|o| o.offset_mm == v.offset_mm)
            {
                return bad(format!(
                    "centres_of_mass lists offset {:?} mm twice",
                    v.offset_mm
                ));
            }
            if v.first_state != next {
                return bad(format!(
                    "centres_of_mass[{k}].first_state is {}, but its states must follow the previous ones' from {next}",
                    v.first_state
                ));
            }
            next = match next.checked_add(v.n) {
                Some(end) if v.n > 0 && end <= self.states.len() => end,
                _ => {
                    return bad(format!(
                        "centres_of_mass[{k}].n is {}, but it must be at least 1 and fit in the plan's {} states",
                        v.n,
                        self.states.len()
                    ));
                }
            };
            if let Some(s) = self.states[v.first_state..next]
                .iter()
                .find(|s| s.variant != Some(k))
            {
                let named = s
                    .variant
                    .map_or_else(|| "none".to_owned(), |x| x.to_string());
                return bad(format!(
                    "state {} lies in centres_of_mass[{k}]'s range but names variant {named}",
                    s.id
                ));
            }
        }
        if next != self.states.len() {
            return bad(format!(
                "the centres of mass have {next} states in all, the plan lists {}",
                self.states.len()
            ));
        }
        Ok(())
    }

    /// Every done node of a plan for several parts names the part whose states it holds.
    fn check_done_parts(&self, node: &Node) -> Result<(), PlanError> {
        match node {
            Node::Push(p) => p
                .branches
                .iter()
                .try_for_each(|b| self.check_done_parts(&b.node)),
            Node::Done(d) => {
                let fits = match d.part {
                    None => self.parts.is_empty(),
                    Some(k) => self.parts.get(k).is_some_and(|p| {
                        d.states
                            .iter()
                            .all(|s| (p.first_state..p.first_state + p.n).contains(s))
                    }),
                };
                if fits {
                    Ok(())
                } else {
                    Err(PlanError::BadPlan(format!(
                        "done node {:?} names part {:?}, which does not hold its states",
                        d.states, d.part
                    )))
                }
            }
        }
    }
}

fn check_node(node: &Node, n: usize, level: usize) -> Result<(), PlanError> {
    if level > 4 * 64 {
        return Err(PlanError::BadPlan(
            "tree deeper than any plan can be".into(),
        ));
    }
    if node.states().is_empty() || node.states().iter().any(|&s| s >= n) {
        return Err(PlanError::BadPlan(format!(
            "node states {:?} are not ids below {n}",
            node.states()
        )));
    }
    let states = node.states();
    if (1..states.len()).any(|i| states[..i].contains(&states[i])) {
        return Err(PlanError::BadPlan(format!(
            "node states {states:?} repeat an id"
        )));
    }
    match node {
        Node::Done(d) if !d.done => {
            Err(PlanError::BadPlan("a goal node must say done: true".into()))
        }
        Node::Done(_) => Ok(()),
        Node::Push(p) => {
            if p.branches.is_empty() {
                return Err(PlanError::BadPlan("a push node has no branches".into()));
            }
            if !(p.action.rotate_ccw_deg.is_finite() && p.action.margin_deg.is_finite()) {
                return Err(PlanError::BadPlan("action angles must be finite".into()));
            }
            if p.action.margin_deg < 0.0 {
                return Err(PlanError::BadPlan(format!(
                    "an action's margin {}° is negative",
                    p.action.margin_deg
                )));
            }
            // Rotations are written in [0°, 360°); a margin is at most half a turn.
            if p.action.rotate_ccw_deg.abs() > 360.0 || p.action.margin_deg > 180.0 {
                return Err(PlanError::BadPlan(format!(
                    "action rotate_ccw_deg {}°, margin_deg {}°: a rotation lies within ±360°, a margin within 180°",
                    p.action.rotate_ccw_deg, p.action.margin_deg
                )));
            }
            let reading = |b: &Branch| (b.direction, b.force_n, b.width_mm);
            if (1..p.branches.len()).any(|i| {
                p.branches[..i]
                    .iter()
                    .any(|b| reading(b) == reading(&p.branches[i]))
            }) {
                return Err(PlanError::BadPlan(format!(
                    "two branches of the push from {:?} read the same",
                    p.states
                )));
            }
            p.branches
                .iter()
                .try_for_each(|b| check_node(&b.node, n, level + 1))
        }
    }
}
