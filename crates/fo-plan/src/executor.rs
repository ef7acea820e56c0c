//! The executor a cell controller embeds: it walks a [`Plan`] push by push, following the
//! branch whose reading condition holds; after a reading that fits none it is lost until it
//! re-plans from the states still possible or restarts.

use std::fmt;

use fo_geom::Rotation;

use crate::algorithm::Algorithm;
use crate::error::PlanError;
use crate::plan::{Branch, Node, Plan};
use crate::planner::Planner;
use crate::set::StateSet;

/// What the sensor reported for one push.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// Rotation direction; `None` when no step was seen (the part met the fence flat).
    pub direction: Option<Rotation>,
    /// Fence force just before the step (N).
    pub force_n: Option<f64>,
    /// Width across the fence after the push (mm).
    pub width_mm: Option<f64>,
}

impl Reading {
    /// A push in which no step was seen and nothing else was read.
    #[must_use]
    pub fn no_step() -> Self {
        Self::default()
    }

    /// A push that turned the part in `direction`.
    #[must_use]
    pub fn direction(direction: Rotation) -> Self {
        Self {
            direction: Some(direction),
            ..Self::default()
        }
    }

    /// This reading with a force (N).
    #[must_use]
    pub fn with_force_n(mut self, force_n: f64) -> Self {
        self.force_n = Some(force_n);
        self
    }

    /// This reading with a width (mm).
    #[must_use]
    pub fn with_width_mm(mut self, width_mm: f64) -> Self {
        self.width_mm = Some(width_mm);
        self
    }
}

/// The reading of an F/T observation (paper §7.1.2, §8.4): its rotation direction and the
/// force just before the final step. `direction: None` is "no step" only when the push saw no
/// step at all; a cell must treat an observation whose steps disagree (no direction, but steps)
/// or that has anomalies as a sensing failure, not as this reading. Widths come from a
/// diameter sensor, not from the F/T stream ([`Reading::with_width_mm`]).
impl From<&fo_sense::Observation> for Reading {
    fn from(obs: &fo_sense::Observation) -> Self {
        Self {
            direction: obs.direction,
            force_n: obs.force_before_step_n,
            width_mm: None,
        }
    }
}

impl fmt::Display for Reading {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.direction {
            Some(d) => write!(f, "{d}")?,
            None => f.write_str("no step")?,
        }
        if let Some(v) = self.force_n {
            write!(f, ", {v:.3} N")?;
        }
        if let Some(v) = self.width_mm {
            write!(f, ", {v:.3} mm")?;
        }
        Ok(())
    }
}

/// One push for the cell: rotate the part, put it upstream, let the belt push it into the fence.
#[derive(Debug, Clone, PartialEq)]
pub struct PushCommand {
    /// Counter-clockwise rotation of the part before the push (degrees, in [0, 360)).
    pub rotate_ccw_deg: f64,
    /// How far the rotation may err and still give the planned outcomes (degrees, ≥ 0): half
    /// the width of the overlap range the action was taken from.
    pub margin_deg: f64,
    /// States (ids) the part may be in before the push.
    pub states: Vec<usize>,
}

/// The next thing the cell should do.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Make this push, then report its reading with [`Executor::observe`].
    Push(PushCommand),
    /// Oriented.
    Done {
        /// The final state (the smallest id of the class for a symmetry-class goal).
        state: usize,
        /// Its stable facing angle ψ (degrees).
        psi_deg: f64,
        /// The final state's goal class (one id for a `state` goal).
        states: Vec<usize>,
    },
    /// A reading fit no branch: the plan no longer says what to do. Re-plan
    /// ([`Executor::replan`]) or restart ([`Executor::restart`]).
    Lost {
        /// The states (ids) still consistent with the readings so far.
        possible: Vec<usize>,
    },
}

/// The reading condition of a branch, as a value (see [`Branch`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchCondition {
    /// Whether the plan's sensor reads the direction. When `false` the condition says nothing
    /// about it and `direction` is ignored.
    pub senses_direction: bool,
    /// Rotation direction required; `None` for "no step seen".
    pub direction: Option<Rotation>,
    /// Force readings that fit (N, closed interval), for `force`.
    pub force_n: Option<[f64; 2]>,
    /// Width readings that fit (mm, closed interval), for `diameter`.
    pub width_mm: Option<[f64; 2]>,
}

impl BranchCondition {
    /// The condition of `branch` in a plan whose sensor reads the direction or not.
    #[must_use]
    pub fn of(branch: &Branch, senses_direction: bool) -> Self {
        Self {
            senses_direction,
            direction: branch.direction,
            force_n: branch.force_n,
            width_mm: branch.width_mm,
        }
    }

    /// Whether `reading` fits: the direction where sensed, and every interval the condition
    /// has holds the reading's value (a missing value fits no interval).
    #[must_use]
    pub fn admits(&self, reading: &Reading) -> bool {
        if self.senses_direction && self.direction != reading.direction {
            return false;
        }
        let within = |range: Option<[f64; 2]>, value: Option<f64>| match (range, value) {
            (None, _) => true,
            (Some([lo, hi]), Some(v)) => lo <= v && v <= hi,
            (Some(_), None) => false,
        };
        within(self.force_n, reading.force_n) && within(self.width_mm, reading.width_mm)
    }
}

impl fmt::Display for BranchCondition {
    /// E.g. `cw, force 1.200–2.400 N`, `no step`, `width 39.500–40.500 mm`, `any reading`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut sep = "";
        let mut part = |f: &mut fmt::Formatter<'_>, text: fmt::Arguments<'_>| {
            let r = write!(f, "{sep}{text}");
            sep = ", ";
            r
        };
        if self.senses_direction {
            match self.direction {
                Some(d) => part(f, format_args!("{d}"))?,
                None => part(f, format_args!("no step"))?,
            }
        }
        if let Some([lo, hi]) = self.force_n {
            part(f, format_args!("force {lo:.3}–{hi:.3} N"))?;
        }
        if let Some([lo, hi]) = self.width_mm {
            part(f, format_args!("width {lo:.3}–{hi:.3} mm"))?;
        }
        if sep.is_empty() {
            f.write_str("any reading")?;
        }
        Ok(())
    }
}

/// `a; b; c` for the error message.
fn conditions_text(expected: &[BranchCondition]) -> String {
    let text: Vec<String> = expected.iter().map(ToString::to_string).collect();
    text.join("; ")
}

/// State ids as a set, for messages (`{a,b}`).
fn id_set(ids: &[usize]) -> StateSet {
    StateSet::from_ids(ids.iter().copied())
}

/// The states of `branches`' nodes, together.
fn states_of<'a>(branches: impl Iterator<Item = &'a Branch>) -> StateSet {
    branches.fold(StateSet::EMPTY, |s, b| {
        s | StateSet::from_ids(b.node.states().iter().copied())
    })
}

/// Why the executor could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExecError {
    /// The reading fits no branch of the current node; the executor is now lost.
    #[error("reading ({reading}) fits no branch; expected one of: {}", conditions_text(.expected))]
    UnexpectedReading {
        /// The reading.
        reading: Reading,
        /// The branch conditions of the node, in branch order.
        expected: Vec<BranchCondition>,
    },
    /// The executor is lost (an earlier reading fit no branch): it takes no readings until it
    /// re-plans or restarts.
    #[error(
        "lost after a reading that fit no branch (possible states {}); re-plan or restart",
        id_set(.possible)
    )]
    Lost {
        /// The states (ids) still consistent with the readings so far.
        possible: Vec<usize>,
    },
    /// The plan is already done: there is nothing to push.
    #[error("the plan is done; no further reading is expected")]
    Finished,
}

/// Walks a plan for a cell controller.
#[derive(Debug, Clone)]
pub struct Executor {
    original: Plan,
    plan: Plan,
    path: Vec<usize>,
    senses_direction: bool,
    pushes: usize,
    recoveries: usize,
    /// After a reading that fit no branch: the states still possible.
    lost: Option<StateSet>,
}

impl Executor {
    /// An executor at the root of `plan`, after checking it ([`Plan::check`], which validates
    /// its sensor spec too).
    pub fn new(plan: Plan) -> Result<Self, PlanError> {
        plan.check()?;
        let senses_direction = plan.sensor.model()?.senses_direction();
        Ok(Self {
            original: plan.clone(),
            plan,
            path: Vec::new(),
            senses_direction,
            pushes: 0,
            recoveries: 0,
            lost: None,
        })
    }

    /// The plan being followed (after a re-plan, the new one).
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Pushes reported so far (since creation or the last restart), readings that fit no
    /// branch included.
    #[must_use]
    pub fn pushes(&self) -> usize {
        self.pushes
    }

    /// Re-plans made so far (since creation or the last restart).
    #[must_use]
    pub fn recoveries(&self) -> usize {
        self.recoveries
    }

    /// Whether a reading fit no branch and the executor has not re-planned or restarted since.
    #[must_use]
    pub fn is_lost(&self) -> bool {
        self.lost.is_some()
    }

    fn node(&self) -> &Node {
        let mut node = &self.plan.root;
        for &k in &self.path {
            match node {
                Node::Push(p) => match p.branches.get(k) {
                    Some(b) => node = &b.node,
                    None => break,
                },
                Node::Done(_) => break,
            }
        }
        node
    }

    /// The next command.
    #[must_use]
    pub fn next_step(&self) -> Step {
        if let Some(possible) = self.lost {
            return Step::Lost {
                possible: possible.to_vec(),
            };
        }
        match self.node() {
            Node::Push(p) => Step::Push(PushCommand {
                rotate_ccw_deg: p.action.rotate_ccw_deg,
                margin_deg: p.action.margin_deg,
                states: p.states.clone(),
            }),
            Node::Done(d) => {
                let state = d.states.first().copied().unwrap_or(0);
                Step::Done {
                    state,
                    psi_deg: self.plan.psi_deg(state).unwrap_or(f64::NAN),
                    states: d.states.clone(),
                }
            }
        }
    }

    /// The index of the branch of the current push node that `reading` fits (the first, in
    /// branch order); `None` when none fits, or the executor is lost or done.
    #[must_use]
    pub fn branch_for(&self, reading: &Reading) -> Option<usize> {
        if self.lost.is_some() {
            return None;
        }
        let Node::Push(p) = self.node() else {
            return None;
        };
        p.branches
            .iter()
            .position(|b| BranchCondition::of(b, self.senses_direction).admits(reading))
    }

    /// Reports the reading of the push just made and returns the next command.
    ///
    /// A reading that fits no branch returns [`ExecError::UnexpectedReading`] naming what was
    /// expected, and the executor becomes lost: [`Executor::next_step`] says
    /// [`Step::Lost`] and every further reading is refused with [`ExecError::Lost`] until
    /// [`Executor::replan`] or [`Executor::restart`].
    pub fn observe(&mut self, reading: &Reading) -> Result<Step, ExecError> {
        if let Some(possible) = self.lost {
            return Err(ExecError::Lost {
                possible: possible.to_vec(),
            });
        }
        let Node::Push(p) = self.node() else {
            return Err(ExecError::Finished);
        };
        if let Some(k) = self.branch_for(reading) {
            self.path.push(k);
            self.pushes += 1;
            return Ok(self.next_step());
        }
        // What the readings so far still allow: the states of the branches with the direction
        // read, or of all branches when none has it.
        let same_dir = states_of(
            p.branches
                .iter()
                .filter(|b| !self.senses_direction || b.direction == reading.direction),
        );
        let possible = if same_dir.is_empty() {
            states_of(p.branches.iter())
        } else {
            same_dir
        };
        let expected = p
            .branches
            .iter()
            .map(|b| BranchCondition::of(b, self.senses_direction))
            .collect();
        self.pushes += 1;
        self.lost = Some(possible);
        Err(ExecError::UnexpectedReading {
            reading: *reading,
            expected,
        })
    }

    /// Reports that the push just made gave no reading that can be trusted (a sensing anomaly:
    /// the part was pushed, but how it turned and what force it took are unknown). The executor
    /// becomes lost, as after a reading that fits no branch, with every state the push can have
    /// led to (the states of all of the node's branches), and returns [`Step::Lost`]; re-plan
    /// ([`Executor::replan`]) or restart to go on. Fails with [`ExecError::Lost`] when already
    /// lost and [`ExecError::Finished`] when the plan is done.
    pub fn observe_unread(&mut self) -> Result<Step, ExecError> {
        if let Some(possible) = self.lost {
            return Err(ExecError::Lost {
                possible: possible.to_vec(),
            });
        }
        let Node::Push(p) = self.node() else {
            return Err(ExecError::Finished);
        };
        let possible = states_of(p.branches.iter());
        self.pushes += 1;
        self.lost = Some(possible);
        Ok(self.next_step())
    }

    /// The states the readings so far still allow: when lost, the states the last push can
    /// have led to; otherwise the current node's states.
    #[must_use]
    pub fn possible_states(&self) -> Vec<usize> {
        match self.lost {
            Some(s) => s.to_vec(),
            None => self.node().states().to_vec(),
        }
    }

    /// Plans afresh from [`Executor::possible_states`] with `planner` (which must be for the
    /// plan's part) and follows the new plan, returning its first step; the executor is no
    /// longer lost and [`Executor::recoveries`] counts one more. Fails, leaving the executor as it was,
    /// when the planner is for another part ([`PlanError::WrongPart`]) or cannot plan those
    /// states ([`Planner::plan_from`]).
    pub fn replan(&mut self, planner: &Planner, algorithm: Algorithm) -> Result<Step, PlanError> {
        if planner.part_hash() != self.plan.part.hash {
            return Err(PlanError::WrongPart {
                plan_part: self.plan.part.name.clone(),
                plan_hash: self.plan.part.hash.clone(),
                part: planner.part_name().to_owned(),
                hash: planner.part_hash().to_owned(),
            });
        }
        let plan = planner.plan_from(id_set(&self.possible_states()), algorithm)?;
        self.senses_direction = planner.sensor().senses_direction();
        self.plan = plan;
        self.path.clear();
        self.lost = None;
        self.recoveries += 1;
        Ok(self.next_step())
    }

    /// Goes back to the root of the original plan (orientation unknown again, or the original
    /// plan's states); the counts of pushes and re-plans start again from 0.
    pub fn restart(&mut self) -> Step {
        self.plan = self.original.clone();
        self.senses_direction = self
            .original
            .sensor
            .model()
            .is_ok_and(|m| m.senses_direction());
        self.path.clear();
        self.pushes = 0;
        self.recoveries = 0;
        self.lost = None;
        self.next_step()
    }
}
