//! The push-align cell a plan runs on: the [`Cell`] trait a cell controller implements, and
//! [`run_plan`], which walks an [`Executor`] over a cell push by push (DESIGN.md "Closed-loop
//! trials").
//!
//! ```
//! use fo_geom::Part;
//! use fo_plan::{
//!     Algorithm, Cell, Executor, Planner, PushCommand, Reading, RunConfig, RunOutcome,
//!     SensorModel, run_plan,
//! };
//!
//! /// A cell without sensing: every push reads nothing.
//! struct Blind {
//!     rotations_deg: Vec<f64>,
//! }
//!
//! impl Cell for Blind {
//!     type Failure = std::io::Error;
//!     fn push(&mut self, command: &PushCommand) -> Result<Reading, std::io::Error> {
//!         // A real cell turns the part, lets the belt push it and reads its F/T sensor here.
//!         self.rotations_deg.push(command.rotate_ccw_deg);
//!         Ok(Reading::no_step())
//!     }
//! }
//!
//! let part = Part::from_toml_str(
//!     r#"
//!     name = "square"
//!     mass_kg = 0.1
//!     friction = 0.37
//!     outline = [[0, 0], [25, 0], [25, 25], [0, 25]]
//!     "#,
//!     "square.toml",
//! )?;
//! let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::None)?;
//! let mut executor = Executor::new(planner.plan(Algorithm::Optimal)?)?;
//! let mut cell = Blind { rotations_deg: Vec::new() };
//! let run = run_plan(&mut executor, &mut cell, Some(&planner), &RunConfig::default());
//! // All four sides of a square are alike: one push orients it.
//! assert!(matches!(run.outcome, RunOutcome::Done { recovered: false, .. }));
//! assert_eq!(cell.rotations_deg, [0.0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use fo_geom::angle::wrap_2pi;
use fo_geom::{GeomError, Rotation};

use crate::algorithm::Algorithm;
use crate::error::PlanError;
use crate::executor::{BranchCondition, ExecError, Executor, PushCommand, Reading, Step};
use crate::planner::Planner;
use crate::sensor::SensorModel;

/// A push-align cell: a manipulator that turns the part and a belt and fence that push it.
pub trait Cell {
    /// Why a push could not give a reading (pick failed, sensing anomaly, no contact, …).
    type Failure: std::error::Error;

    /// Rotate the part CCW by `command.rotate_ccw_deg` (degrees), put it upstream, let the belt
    /// push it into the fence, and return the push's reading.
    fn push(&mut self, command: &PushCommand) -> Result<Reading, Self::Failure>;

    /// What a push that failed with `failure` did to the part, which decides whether
    /// [`run_plan`] can carry on ([`RunConfig::retries`]). Default [`FailedPush::Unknown`]:
    /// every failure ends the run.
    fn failed_push(&self, failure: &Self::Failure) -> FailedPush {
        let _ = failure;
        FailedPush::Unknown
    }
}

/// What a push that gave no reading did to the part ([`Cell::failed_push`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FailedPush {
    /// The part was not moved (a pick that failed): it lies as before, and the same push can
    /// be made again.
    NotMade,
    /// The part was pushed but its reading cannot be trusted (a sensing anomaly): it lies in
    /// one of the states the push can lead to, and a re-plan from all of them goes on.
    Unread,
    /// Where the part is, is unknown (it did not settle, the cell broke): the run ends.
    Unknown,
}

/// Default [`RunConfig::max_pushes`]: 4 × 64 = 256 pushes, four per state of the largest part
/// a plan can be made for (64 states). Sensorless plans need at most 2n − 1 pushes and
/// readings only shorten plans, so this leaves room for several re-plans.
pub const DEFAULT_MAX_PUSHES: usize = 4 * 64;

/// Settings of [`run_plan`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunConfig {
    /// The run stops with [`RunOutcome::TooManyPushes`] once this many pushes (readings that
    /// fit no branch and failed pushes included) have been made without reaching a goal.
    /// Default [`DEFAULT_MAX_PUSHES`].
    pub max_pushes: usize,
    /// The planner that re-plans (when [`run_plan`] is given one). Default
    /// [`Algorithm::Optimal`].
    pub algorithm: Algorithm,
    /// Failed pushes a run carries on after ([`Cell::failed_push`]): a push not made
    /// ([`FailedPush::NotMade`]) is made again, and after a push whose reading cannot be
    /// trusted ([`FailedPush::Unread`]) the runner re-plans from every state the push can have
    /// led to (only when [`run_plan`] is given a planner). The next failure, or any
    /// [`FailedPush::Unknown`], ends the run with [`RunOutcome::CellFailed`]. Default 0: the
    /// first failed push ends the run, as in the paper's cell (§8.3).
    pub retries: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            max_pushes: DEFAULT_MAX_PUSHES,
            algorithm: Algorithm::Optimal,
            retries: 0,
        }
    }
}

/// One push of a run, as the runner saw it.
#[derive(Debug, Clone, PartialEq)]
pub struct PushRecord {
    /// The push the cell was asked to make.
    pub command: PushCommand,
    /// The reading; `None` when the cell failed.
    pub reading: Option<Reading>,
    /// Index of the branch taken in the node; `None` where the reading fit none (or the cell
    /// failed).
    pub branch: Option<usize>,
    /// The states (ids) the part may be in after the push: the states of the node the branch
    /// leads to or, when the reading fit no branch, the states still possible. After a failed
    /// push, the states before it.
    pub states_after: Vec<usize>,
    /// Whether the runner re-planned after this push (its reading fit no branch, or could not
    /// be trusted).
    pub replanned: bool,
    /// For a failed push the runner carried on after, what it did to the part (`None` for a
    /// push that gave a reading, and for the failure that ended the run).
    pub retried: Option<FailedPush>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum RunOutcome<F> {
    /// The executor reached a goal.
    Done {
        /// The goal's states (ids): the part is in one of them.
        states: Vec<usize>,
        /// Whether at least one re-plan or retried push happened on the way.
        recovered: bool,
    },
    /// A reading fit no branch and no planner was given to re-plan.
    ReadingFitsNoBranch {
        /// The reading.
        reading: Reading,
        /// The branch conditions of the node, in branch order.
        expected: Vec<BranchCondition>,
    },
    /// The executor was already lost when the run began and no planner was given to re-plan.
    Lost {
        /// The states (ids) still possible.
        possible: Vec<usize>,
    },
    /// The cell could not make a push.
    CellFailed(F),
    /// Re-planning failed.
    ReplanFailed(PlanError),
    /// [`RunConfig::max_pushes`] pushes were made without reaching a goal.
    TooManyPushes {
        /// Pushes made.
        pushes: usize,
    },
}

/// A run of a plan on a cell: every push and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Run<F> {
    /// The pushes, in order.
    pub pushes: Vec<PushRecord>,
    /// How the run ended.
    pub outcome: RunOutcome<F>,
}

/// Walks `executor` over `cell` from its current step until a goal, a failure or
/// `config.max_pushes` pushes.
///
/// With `recovery = Some(planner)` (a planner for the plan's part), a reading that fits no
/// branch makes the executor lost; the runner re-plans from the states still possible
/// ([`Executor::replan`] with `config.algorithm`) and carries on, and a run that then reaches a
/// goal is `Done { recovered: true, .. }`. Without it such a reading ends the run with
/// [`RunOutcome::ReadingFitsNoBranch`]. A push the cell fails ends the run with
/// [`RunOutcome::CellFailed`], unless [`RunConfig::retries`] allows carrying on (a run that
/// then reaches a goal is `recovered` too).
#[must_use]
pub fn run_plan<C: Cell>(
    executor: &mut Executor,
    cell: &mut C,
    recovery: Option<&Planner>,
    config: &RunConfig,
) -> Run<C::Failure> {
    let mut pushes: Vec<PushRecord> = Vec::new();
    let mut recovered = false;
    let mut retries_left = config.retries;
    let outcome = loop {
        let command = match executor.next_step() {
            Step::Done { states, .. } => break RunOutcome::Done { states, recovered },
            Step::Lost { possible } => {
                let Some(planner) = recovery else {
                    break RunOutcome::Lost { possible };
                };
                if let Err(e) = executor.replan(planner, config.algorithm) {
                    break RunOutcome::ReplanFailed(e);
                }
                recovered = true;
                if let Some(last) = pushes.last_mut() {
                    last.replanned = true;
                }
                continue;
            }
            Step::Push(command) => command,
        };
        if pushes.len() >= config.max_pushes {
            break RunOutcome::TooManyPushes {
                pushes: pushes.len(),
            };
        }
        let reading = match cell.push(&command) {
            Ok(reading) => reading,
            Err(failure) => {
                let effect = cell.failed_push(&failure);
                let carry_on = retries_left > 0
                    && match effect {
                        FailedPush::NotMade => true,
                        FailedPush::Unread => recovery.is_some(),
                        FailedPush::Unknown => false,
                    };
                if carry_on && effect == FailedPush::Unread {
                    // Lost with every state the push can lead to: re-planned at the top.
                    let _ = executor.observe_unread();
                }
                pushes.push(PushRecord {
                    command,
                    reading: None,
                    branch: None,
                    states_after: executor.possible_states(),
                    replanned: false,
                    retried: carry_on.then_some(effect),
                });
                if !carry_on {
                    break RunOutcome::CellFailed(failure);
                }
                retries_left -= 1;
                recovered = true;
                continue;
            }
        };
        let branch = executor.branch_for(&reading);
        let observed = executor.observe(&reading);
        pushes.push(PushRecord {
            command,
            reading: Some(reading),
            branch,
            states_after: executor.possible_states(),
            replanned: false,
            retried: None,
        });
        match observed {
            // The next step (a push, done or lost) is taken at the top of the loop.
            Ok(_) | Err(ExecError::Lost { .. } | ExecError::Finished) => {}
            Err(ExecError::UnexpectedReading { reading, expected }) => {
                if recovery.is_none() {
                    break RunOutcome::ReadingFitsNoBranch { reading, expected };
                }
            }
        }
    };
    Run { pushes, outcome }
}

/// A cell that behaves exactly as the push model says (paper §4.1, §7.2): it holds the part's
/// true orientation, pushes it with the push function and reads what the planner's sensor
/// model predicts (direction, ideal force, width). A dry run of a plan, and the reference a
/// real cell's readings are compared with.
#[derive(Debug, Clone)]
pub struct ModelCell<'a> {
    planner: &'a Planner,
    /// Which of the planner's parts is on the belt.
    part: usize,
    /// The part's true facing angle now (rad).
    facing_rad: f64,
    /// The state after each push.
    history: Vec<usize>,
}

impl<'a> ModelCell<'a> {
    /// The part of `planner` at facing angle `facing_rad` (rad), orientation unknown to the
    /// plan.
    #[must_use]
    pub fn new(planner: &'a Planner, facing_rad: f64) -> Self {
        Self::of_part(planner, 0, facing_rad)
    }

    /// Part `part` of a planner of several parts (index into [`Planner::parts`]; past the
    /// last, the last part) at facing angle `facing_rad` (rad, in that part's frame), part
    /// and orientation unknown to the plan. The states it reports are the planner's ids.
    #[must_use]
    pub fn of_part(planner: &'a Planner, part: usize, facing_rad: f64) -> Self {
        Self {
            planner,
            part: part.min(planner.parts().len().saturating_sub(1)),
            facing_rad,
            history: Vec::new(),
        }
    }

    /// The state the part lies on after the last push (`None` before the first).
    #[must_use]
    pub fn state(&self) -> Option<usize> {
        self.history.last().copied()
    }

    /// The state after each push, in order.
    #[must_use]
    pub fn history(&self) -> &[usize] {
        &self.history
    }
}

impl Cell for ModelCell<'_> {
    type Failure = GeomError;

    fn push(&mut self, command: &PushCommand) -> Result<Reading, GeomError> {
        let planned = &self.planner.parts()[self.part];
        let model = &planned.push_model;
        // DESIGN.md: an action θ turns the part CCW, so the push starts at φ − θ.
        let out = model.push(wrap_2pi(
            self.facing_rad - command.rotate_ccw_deg.to_radians(),
        ))?;
        self.facing_rad = model.state(out.state)?.psi_rad;
        // The planner's id: the part's states follow the previous parts'.
        let state = planned.states.first + out.state;
        self.history.push(state);
        Ok(self.planner.predicted_reading(state, out.direction))
    }
}

impl Planner {
    /// The reading the model predicts for a push that lands on `state` via `direction`: what
    /// this planner's sensor reads of it — the direction where sensed, the ideal force just
    /// before the step (for `force`, when the part turned, paper §7.2) and the width across
    /// the fence (for `diameter`, mm).
    #[must_use]
    pub fn predicted_reading(&self, state: usize, direction: Option<Rotation>) -> Reading {
        match self.sensor() {
            SensorModel::None => Reading::no_step(),
            SensorModel::Direction => Reading {
                direction,
                ..Reading::default()
            },
            SensorModel::Force { .. } => Reading {
                direction,
                force_n: direction.and_then(|d| {
                    self.ideal_forces()
                        .and_then(|f| f.get(state))
                        .map(|f| f.for_direction(d))
                }),
                width_mm: None,
            },
            SensorModel::Diameter { .. } => Reading {
                direction,
                force_n: None,
                width_mm: self.part_of(state).and_then(|(k, local)| {
                    let model = &self.parts()[k].push_model;
                    model.state_width(local).ok().map(|w| w * 1e3)
                }),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use std::fmt;

    use fo_geom::Part;

    use super::*;
    use crate::sensor::SensorKind;

    const L_BRACKET: &str = r#"
        name = "l-bracket"
        mass_kg = 0.2
        friction = 0.37
        outline = [[0.0, 0.0], [60.0, 0.0], [60.0, 10.0], [10.0, 10.0], [10.0, 40.0], [0.0, 40.0]]
    "#;
    const HAMMER: &str = r#"
        name = "hammer"
        mass_kg = 0.5
        friction = 0.37
        outline = [[0.0, -6.0], [120.0, -6.0], [120.0, -25.0], [150.0, -25.0], [150.0, 25.0],
                   [120.0, 25.0], [120.0, 6.0], [0.0, 6.0]]
        center_of_mass = [118.0, 0.0]
    "#;

    fn part(toml: &str) -> Part {
        Part::from_toml_str(toml, "part.toml").unwrap()
    }

    /// The planner of `part` for the default sensor model of `kind`.
    fn default_planner(part: &Part, kind: SensorKind) -> Planner {
        Planner::new(
            &fo_geom::Mechanics::new(part),
            SensorModel::with_defaults(kind),
        )
        .unwrap()
    }

    /// The model cell, except that push number `corrupt` (0-based) answers `bad`.
    struct Corrupting<'a> {
        cell: ModelCell<'a>,
        corrupt: Option<(usize, Reading)>,
    }

    impl<'a> Corrupting<'a> {
        fn new(planner: &'a Planner, facing_rad: f64) -> Self {
            Self {
                cell: ModelCell::new(planner, facing_rad),
                corrupt: None,
            }
        }

        fn pushes(&self) -> usize {
            self.cell.history().len()
        }
    }

    impl Cell for Corrupting<'_> {
        type Failure = GeomError;
        fn push(&mut self, command: &PushCommand) -> Result<Reading, GeomError> {
            let reading = self.cell.push(command)?;
            Ok(match self.corrupt {
                Some((at, bad)) if at + 1 == self.pushes() => bad,
                _ => reading,
            })
        }
    }

    /// Every state lying flat (ψ exactly: no step) and the middles of both halves of its
    /// basin (arriving CW and CCW).
    fn starts(planner: &Planner) -> Vec<f64> {
        planner
            .push_model()
            .states()
            .iter()
            .flat_map(|s| {
                [
                    0.5 * (s.basin.lo_rad + s.psi_rad),
                    s.psi_rad,
                    0.5 * (s.psi_rad + s.basin.hi_rad),
                ]
            })
            .map(wrap_2pi)
            .collect()
    }

    /// A reading that fits no branch of a push after the first, for a model that reads
    /// something (`None` for `none`, whose single branch takes any reading).
    fn bad_reading(sensor: SensorModel) -> Option<Reading> {
        match sensor.kind() {
            SensorKind::None => None,
            SensorKind::Direction => Some(Reading::no_step()),
            SensorKind::Force => Some(Reading::direction(Rotation::Cw).with_force_n(1e6)),
            SensorKind::Diameter => Some(Reading::no_step().with_width_mm(1e6)),
        }
    }

    fn assert_done_in_true_state(run: &Run<GeomError>, cell: &Corrupting<'_>, recovered: bool) {
        let RunOutcome::Done {
            states,
            recovered: r,
        } = &run.outcome
        else {
            panic!("{:?}", run.outcome)
        };
        let truth = cell.cell.state().unwrap();
        assert!(
            states.contains(&truth),
            "done in {states:?}, part in {truth}"
        );
        assert_eq!(*r, recovered);
    }

    #[test]
    fn truthful_cells_end_done_in_the_true_state_for_every_sensor_and_start() {
        for toml in [L_BRACKET, HAMMER] {
            let part = part(toml);
            for kind in SensorKind::ALL {
                let planner = default_planner(&part, kind);
                for algorithm in [Algorithm::Optimal, Algorithm::Greedy] {
                    let plan = planner.plan(algorithm).unwrap();
                    for phi in starts(&planner) {
                        let mut exec = Executor::new(plan.clone()).unwrap();
                        let mut cell = Corrupting::new(&planner, phi);
                        let run = run_plan(&mut exec, &mut cell, None, &RunConfig::default());
                        assert_done_in_true_state(&run, &cell, false);
                        assert_eq!(run.pushes.len(), cell.pushes());
                        assert!(run.pushes.len() <= plan.length);
                        assert!(
                            run.pushes
                                .iter()
                                .all(|p| p.branch.is_some() && !p.replanned)
                        );
                        let last = run.pushes.last().unwrap();
                        let RunOutcome::Done { states, .. } = &run.outcome else {
                            unreachable!()
                        };
                        assert_eq!(&last.states_after, states);
                    }
                }
            }
        }
    }

    #[test]
    fn a_reading_outside_every_branch_is_recovered_by_replanning() {
        for toml in [L_BRACKET, HAMMER] {
            let part = part(toml);
            for kind in SensorKind::ALL {
                let planner = default_planner(&part, kind);
                let Some(bad) = bad_reading(planner.sensor()) else {
                    continue;
                };
                let plan = planner.plan(Algorithm::Optimal).unwrap();
                // Every reading fits one of the first push's branches of a direction plan
                // (the no-step branch included), so corrupt its second push.
                let at = usize::from(kind == SensorKind::Direction);
                let mut recovered = 0;
                for phi in starts(&planner) {
                    let mut exec = Executor::new(plan.clone()).unwrap();
                    let mut cell = Corrupting::new(&planner, phi);
                    cell.corrupt = Some((at, bad));
                    let run = run_plan(&mut exec, &mut cell, Some(&planner), &RunConfig::default());
                    if cell.pushes() <= at {
                        // Done before the corrupted push.
                        assert_done_in_true_state(&run, &cell, false);
                        continue;
                    }
                    assert_done_in_true_state(&run, &cell, true);
                    assert_eq!(run.pushes.len(), cell.pushes());
                    let lost = &run.pushes[at];
                    assert_eq!(
                        (lost.reading, lost.branch, lost.replanned),
                        (Some(bad), None, true)
                    );
                    // The states still possible hold the state the part really landed on.
                    assert!(lost.states_after.contains(&cell.cell.history()[at]));
                    assert_eq!(run.pushes.iter().filter(|p| p.replanned).count(), 1);
                    assert_eq!(exec.recoveries(), 1);
                    recovered += 1;
                }
                assert!(recovered > 0, "{kind}: no run got to the corrupted push");
            }
        }
    }

    #[test]
    fn without_recovery_a_reading_outside_every_branch_ends_the_run() {
        let part = part(L_BRACKET);
        let planner = default_planner(&part, SensorKind::Force);
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let bad = Reading::direction(Rotation::Ccw).with_force_n(1e6);
        let mut exec = Executor::new(plan.clone()).unwrap();
        let mut cell = Corrupting::new(&planner, 1.0);
        cell.corrupt = Some((0, bad));
        let run = run_plan(&mut exec, &mut cell, None, &RunConfig::default());
        let RunOutcome::ReadingFitsNoBranch { reading, expected } = &run.outcome else {
            panic!("{:?}", run.outcome)
        };
        assert_eq!(*reading, bad);
        let crate::plan::Node::Push(root) = &plan.root else {
            panic!("the root pushes")
        };
        assert_eq!(expected.len(), root.branches.len());
        assert_eq!(run.pushes.len(), 1);
        assert_eq!(run.pushes[0].branch, None);
        assert!(exec.is_lost());
        // The lost executor, run again without a planner, stays lost; with one it recovers.
        let again = run_plan(&mut exec, &mut cell, None, &RunConfig::default());
        assert!(
            matches!(again.outcome, RunOutcome::Lost { .. }),
            "{again:?}"
        );
        assert!(again.pushes.is_empty());
        let again = run_plan(&mut exec, &mut cell, Some(&planner), &RunConfig::default());
        assert_done_in_true_state(&again, &cell, true);
    }

    #[derive(Debug)]
    struct PickFailed;

    impl fmt::Display for PickFailed {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("pick failed")
        }
    }

    impl std::error::Error for PickFailed {}

    struct FailingCell;

    impl Cell for FailingCell {
        type Failure = PickFailed;
        fn push(&mut self, _: &PushCommand) -> Result<Reading, PickFailed> {
            Err(PickFailed)
        }
    }

    /// The model cell, except that push number `fail` (0-based) fails with `effect`: a push
    /// not made leaves the part as it was, an unread one moves it and hides the reading.
    struct Flaky<'a> {
        cell: ModelCell<'a>,
        fail: usize,
        effect: FailedPush,
        attempts: usize,
    }

    impl Cell for Flaky<'_> {
        type Failure = GeomError;
        fn push(&mut self, command: &PushCommand) -> Result<Reading, GeomError> {
            self.attempts += 1;
            if self.attempts != self.fail + 1 {
                return self.cell.push(command);
            }
            match self.effect {
                FailedPush::NotMade => {}
                _ => {
                    self.cell.push(command)?;
                }
            }
            Err(GeomError::NonFiniteAngle(f64::NAN))
        }

        fn failed_push(&self, _: &GeomError) -> FailedPush {
            self.effect
        }
    }

    #[test]
    fn a_failed_push_is_made_again_or_re_planned_from_where_it_can_have_led() {
        let part = part(HAMMER);
        for kind in [
            SensorKind::Direction,
            SensorKind::Force,
            SensorKind::Diameter,
        ] {
            let planner = default_planner(&part, kind);
            let plan = planner.plan(Algorithm::Optimal).unwrap();
            let exec = Executor::new(plan).unwrap();
            let retrying = RunConfig {
                retries: 1,
                ..RunConfig::default()
            };
            for effect in [FailedPush::NotMade, FailedPush::Unread, FailedPush::Unknown] {
                for phi in starts(&planner) {
                    let pushes = run_plan(
                        &mut exec.clone(),
                        &mut ModelCell::new(&planner, phi),
                        None,
                        &RunConfig::default(),
                    )
                    .pushes
                    .len();
                    for fail in 0..pushes {
                        let mut cell = Flaky {
                            cell: ModelCell::new(&planner, phi),
                            fail,
                            effect,
                            attempts: 0,
                        };
                        let run = run_plan(&mut exec.clone(), &mut cell, Some(&planner), &retrying);
                        let failed = &run.pushes[fail];
                        assert_eq!(failed.reading, None);
                        if effect == FailedPush::Unknown {
                            assert!(matches!(run.outcome, RunOutcome::CellFailed(_)));
                            assert_eq!(failed.retried, None);
                            continue;
                        }
                        // The part ends in the goal reached, after a retry or a re-plan.
                        let RunOutcome::Done { states, recovered } = &run.outcome else {
                            panic!("{kind} {effect:?} at push {fail}: {:?}", run.outcome);
                        };
                        assert!(recovered);
                        let truth = cell.cell.history().last().copied().unwrap();
                        assert!(
                            states.contains(&truth),
                            "{kind} {effect:?}: {truth} ∉ {states:?}"
                        );
                        assert_eq!(failed.retried, Some(effect));
                        assert_eq!(failed.replanned, effect == FailedPush::Unread);
                        if effect == FailedPush::NotMade {
                            // The same push again, and the rest of the plan as planned.
                            assert_eq!(run.pushes[fail + 1].command, failed.command);
                            assert_eq!(run.pushes.len(), pushes + 1);
                        }
                        // Only one failure is carried on after: a second ends the run.
                        let mut twice = Flaky {
                            cell: ModelCell::new(&planner, phi),
                            fail,
                            effect,
                            attempts: 0,
                        };
                        let no_retries = run_plan(
                            &mut exec.clone(),
                            &mut twice,
                            Some(&planner),
                            &RunConfig::default(),
                        );
                        assert!(matches!(no_retries.outcome, RunOutcome::CellFailed(_)));
                        assert_eq!(no_retries.pushes.len(), fail + 1);
                    }
                }
            }
            // Without a planner an unread push cannot be carried on after.
            let mut cell = Flaky {
                cell: ModelCell::new(&planner, 0.3),
                fail: 0,
                effect: FailedPush::Unread,
                attempts: 0,
            };
            let run = run_plan(&mut exec.clone(), &mut cell, None, &retrying);
            assert!(matches!(run.outcome, RunOutcome::CellFailed(_)));
        }
    }

    #[test]
    fn an_unread_push_leaves_every_state_of_the_branches_possible() {
        let part = part(L_BRACKET);
        let planner = default_planner(&part, SensorKind::Direction);
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let crate::plan::Node::Push(root) = &plan.root else {
            panic!("the l-bracket needs a push");
        };
        let mut all: Vec<usize> = root
            .branches
            .iter()
            .flat_map(|b| b.node.states().to_vec())
            .collect();
        all.sort_unstable();
        all.dedup();
        let mut exec = Executor::new(plan.clone()).unwrap();
        assert_eq!(
            exec.observe_unread().unwrap(),
            Step::Lost {
                possible: all.clone()
            }
        );
        assert!(exec.is_lost());
        assert_eq!(exec.possible_states(), all);
        assert!(matches!(exec.observe_unread(), Err(ExecError::Lost { .. })));
        exec.replan(&planner, Algorithm::Optimal).unwrap();
        assert!(!exec.is_lost());
    }

    #[test]
    fn a_failing_cell_ends_the_run_and_a_push_cap_stops_it() {
        let part = part(L_BRACKET);
        let planner =
            Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let mut exec = Executor::new(plan.clone()).unwrap();
        let run = run_plan(&mut exec, &mut FailingCell, None, &RunConfig::default());
        assert!(matches!(run.outcome, RunOutcome::CellFailed(PickFailed)));
        assert_eq!(run.pushes.len(), 1);
        assert_eq!(run.pushes[0].reading, None);
        assert_eq!(run.pushes[0].states_after, plan.root.states());
        // A start the plan needs more than one push from, capped at one push.
        let fresh = Executor::new(plan).unwrap();
        let config = RunConfig {
            max_pushes: 1,
            ..RunConfig::default()
        };
        let phi = starts(&planner)
            .into_iter()
            .find(|&phi| {
                let mut cell = Corrupting::new(&planner, phi);
                run_plan(&mut fresh.clone(), &mut cell, None, &RunConfig::default())
                    .pushes
                    .len()
                    > 1
            })
            .unwrap();
        let mut cell = Corrupting::new(&planner, phi);
        let run = run_plan(&mut fresh.clone(), &mut cell, None, &config);
        assert_eq!(run.outcome, RunOutcome::TooManyPushes { pushes: 1 });
        assert_eq!(run.pushes.len(), 1);
    }
}
