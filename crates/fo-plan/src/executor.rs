//! The executor a cell controller embeds: it walks a [`Plan`] push by push, following the
//! branch whose reading condition holds, and can re-plan or restart when a reading fits none.

use std::fmt;

use fo_geom::Rotation;

use crate::build::Algorithm;
use crate::error::PlanError;
use crate::plan::{Branch, Node, Plan};
use crate::planner::Planner;
use crate::sensor::SensorModel;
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

/// The next thing the cell should do.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Rotate the part CCW by this angle and push it; then report the reading.
    Push {
        /// CCW rotation before the push (degrees).
        rotate_ccw_deg: f64,
        /// How far the rotation may err (degrees).
        margin_deg: f64,
        /// States the part may be in now.
        states: Vec<usize>,
    },
    /// Oriented.
    Done {
        /// The final state (the smallest id of the class for a symmetry-class goal).
        state: usize,
        /// Its stable facing angle ψ (degrees).
        psi_deg: f64,
        /// The final state's goal class (one id for a `state` goal).
        states: Vec<usize>,
    },
}

/// Why the executor could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExecError {
    /// The reading fits no branch of the current node.
    #[error("reading ({reading}) fits no branch; expected one of: {}", expected.join("; "))]
    UnexpectedReading {
        /// The reading, as text.
        reading: String,
        /// The branch conditions of the current node, as text.
        expected: Vec<String>,
    },
    /// The plan is already done: there is nothing to push.
    #[error("the plan is done; no further reading is expected")]
    Finished,
    /// Re-planning failed (the planner's error is the source).
    #[error("re-planning failed")]
    Replan(#[from] PlanError),
}

/// Walks a plan for a cell controller.
#[derive(Debug, Clone)]
pub struct Executor {
    original: Plan,
    plan: Plan,
    path: Vec<usize>,
    senses_direction: bool,
    pushes: usize,
    possible_after_failure: Option<StateSet>,
}

impl Executor {
    /// An executor at the root of `plan`.
    #[must_use]
    pub fn new(plan: Plan) -> Self {
        let senses_direction = plan.sensor.model().is_ok_and(SensorModel::senses_direction);
        Self {
            original: plan.clone(),
            plan,
            path: Vec::new(),
            senses_direction,
            pushes: 0,
            possible_after_failure: None,
        }
    }

    /// The plan being followed (after a re-plan, the new one).
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Pushes reported so far (since creation or the last restart).
    #[must_use]
    pub fn pushes(&self) -> usize {
        self.pushes
    }

    fn node(&self) -> &Node {
        let mut node = &self.plan.root;
        for &k in &self.path {
            match node {
                Node::Push(p) => node = &p.branches[k].node,
                Node::Done(_) => break,
            }
        }
        node
    }

    /// The next command.
    #[must_use]
    pub fn next_step(&self) -> Step {
        match self.node() {
            Node::Push(p) => Step::Push {
                rotate_ccw_deg: p.action.rotate_ccw_deg,
                margin_deg: p.action.margin_deg,
                states: p.states.clone(),
            },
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

    fn matches(&self, b: &Branch, r: &Reading) -> bool {
        if self.senses_direction && b.direction != r.direction {
            return false;
        }
        let within = |range: Option<[f64; 2]>, value: Option<f64>| match (range, value) {
            (None, _) => true,
            (Some([lo, hi]), Some(v)) => lo <= v && v <= hi,
            (Some(_), None) => false,
        };
        within(b.force_n, r.force_n) && within(b.width_mm, r.width_mm)
    }

    /// Reports the reading of the push just made and returns the next command. A reading that
    /// fits no branch returns [`ExecError::UnexpectedReading`] naming what was expected; the
    /// executor stays where it was (see [`Executor::possible_states`], [`Executor::replan`]).
    pub fn observe(&mut self, reading: &Reading) -> Result<Step, ExecError> {
        let Node::Push(p) = self.node() else {
            return Err(ExecError::Finished);
        };
        if let Some(k) = p.branches.iter().position(|b| self.matches(b, reading)) {
            self.path.push(k);
            self.pushes += 1;
            self.possible_after_failure = None;
            return Ok(self.next_step());
        }
        // What the readings so far still allow: the states of the branches with the direction
        // read, or of all branches when none has it.
        let union = |bs: &mut dyn Iterator<Item = &Branch>| {
            bs.fold(StateSet::EMPTY, |s, b| {
                s | StateSet::from_ids(b.node.states().iter().copied())
            })
        };
        let same_dir = union(
            &mut p
                .branches
                .iter()
                .filter(|b| !self.senses_direction || b.direction == reading.direction),
        );
        let possible = if same_dir.is_empty() {
            union(&mut p.branches.iter())
        } else {
            same_dir
        };
        let expected = p
            .branches
            .iter()
            .map(|b| describe(b, self.senses_direction))
            .collect();
        self.pushes += 1;
        self.possible_after_failure = Some(possible);
        Err(ExecError::UnexpectedReading {
            reading: reading.to_string(),
            expected,
        })
    }

    /// The states the readings so far still allow: after an unexpected reading, the states the
    /// last push can have led to; otherwise the current node's states.
    #[must_use]
    pub fn possible_states(&self) -> Vec<usize> {
        match self.possible_after_failure {
            Some(s) => s.to_vec(),
            None => self.node().states().to_vec(),
        }
    }

    /// Plans afresh from [`Executor::possible_states`] with `planner` (which must be for the
    /// plan's part) and follows the new plan.
    pub fn replan(&mut self, planner: &Planner, algorithm: Algorithm) -> Result<Step, ExecError> {
        if planner.part_hash() != self.plan.part.hash {
            return Err(ExecError::Replan(PlanError::WrongPart {
                plan_part: self.plan.part.name.clone(),
                plan_hash: self.plan.part.hash.clone(),
                part: planner.part_name().to_owned(),
                hash: planner.part_hash().to_owned(),
            }));
        }
        let set = StateSet::from_ids(self.possible_states());
        self.plan = planner.plan_from(set, algorithm)?;
        self.path.clear();
        self.possible_after_failure = None;
        Ok(self.next_step())
    }

    /// Goes back to the root of the original plan (orientation unknown again).
    pub fn restart(&mut self) -> Step {
        self.plan = self.original.clone();
        self.path.clear();
        self.pushes = 0;
        self.possible_after_failure = None;
        self.next_step()
    }
}

/// A branch condition as text, e.g. `cw, force 1.20–2.40 N`.
pub(crate) fn describe(b: &Branch, senses_direction: bool) -> String {
    let mut parts = Vec::new();
    if senses_direction {
        parts.push(match b.direction {
            Some(d) => d.as_str().to_owned(),
            None => "no step".to_owned(),
        });
    }
    if let Some([lo, hi]) = b.force_n {
        parts.push(format!("force {lo:.3}–{hi:.3} N"));
    }
    if let Some([lo, hi]) = b.width_mm {
        parts.push(format!("width {lo:.3}–{hi:.3} mm"));
    }
    if parts.is_empty() {
        parts.push("any reading".to_owned());
    }
    parts.join(", ")
}
