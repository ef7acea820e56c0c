//! Closed-loop trials (DESIGN.md "Closed-loop trials", paper §8.3–8.4): a part arrives at a
//! uniformly random orientation and a plan is executed push by push in the simulated cell
//! until a done node; the trial succeeds when the part's true final state is in that node's
//! goal. Every failure is classified. Trials run in parallel; each draws from its own seed, so
//! results do not depend on the number of threads. A plan for several parts
//! ([`run_multi_trials_with`]) draws the part of each trial at random too, and succeeds only
//! where the plan ends at that part and its state.

use std::collections::BTreeMap;
use std::f64::consts::TAU;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use fo_geom::{Mechanics, Rotation};
use fo_plan::{
    Algorithm, BranchCondition, Executor, FailedPush, Plan, Planner, Reading, RunConfig,
    RunOutcome, run_plan,
};
use fo_sense::Anomaly;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cell::{CellConfig, CellFailure, PushTruth, SimulatedCell};
use crate::error::SimError;
use crate::log::{CellLog, LoggedPush};
use crate::rng::Rng;

/// Most trials of one batch: every trial's record is kept for the report.
pub const MAX_TRIALS: usize = 1_000_000;

/// Settings of a batch of trials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialConfig {
    /// Number of trials, 1 to [`MAX_TRIALS`]. Default 20 (as the paper).
    pub trials: usize,
    /// Seed of all the randomness (orientations, the cell's imperfections, sensor noise).
    /// Default 1.
    pub seed: u64,
    /// Re-plan when a reading fits no branch (DESIGN.md): from the states still consistent
    /// with the readings. Default `true`.
    pub replan: bool,
    /// Pushes after which a trial is given up. Default [`fo_plan::DEFAULT_MAX_PUSHES`].
    pub max_pushes: usize,
    /// Failed pushes a trial carries on after ([`fo_plan::RunConfig::retries`]): a failed pick
    /// is made again, and a push whose reading the cell cannot trust is followed by a re-plan
    /// from every state it can have led to (when `replan`). Default 0: a failed pick or a
    /// sensing anomaly ends the trial, as in the paper's cell.
    pub retries: usize,
}

impl Default for TrialConfig {
    fn default() -> Self {
        Self {
            trials: 20,
            seed: 1,
            replan: true,
            max_pushes: fo_plan::DEFAULT_MAX_PUSHES,
            retries: 0,
        }
    }
}

/// Why a trial failed (the report's `failures` keys).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// A reading fit no branch of the plan (without re-planning).
    ReadingFitsNoBranch,
    /// The plan ended at a goal the part is not in.
    WrongFinalState,
    /// fo-sense reported something that makes the push's reading untrustworthy.
    SensingAnomaly,
    /// The part did not settle on the fence (or the simulation failed).
    DidNotSettle,
    /// The manipulator failed to pick the part up.
    PickFailed,
    /// Re-planning after an unexpected reading found no plan.
    ReplanFailed,
    /// The trial made more pushes than allowed.
    TooManyPushes,
}

impl FailureCause {
    /// The snake-case name, as in the JSON report.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::ReadingFitsNoBranch => "reading_fits_no_branch",
            Self::WrongFinalState => "wrong_final_state",
            Self::SensingAnomaly => "sensing_anomaly",
            Self::DidNotSettle => "did_not_settle",
            Self::PickFailed => "pick_failed",
            Self::ReplanFailed => "replan_failed",
            Self::TooManyPushes => "too_many_pushes",
        }
    }
}

/// How one trial ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TrialOutcome {
    /// Oriented, every reading as planned.
    Success,
    /// Oriented right after at least one re-plan or retried push.
    Recovered,
    /// A reading fit no branch.
    ReadingFitsNoBranch {
        /// The reading.
        reading: Reading,
        /// The node's branch conditions.
        expected: Vec<BranchCondition>,
    },
    /// Done, but the part is not in the goal.
    WrongFinalState,
    /// The sensed push was untrustworthy.
    SensingAnomaly {
        /// fo-sense's anomalies.
        anomalies: Vec<Anomaly>,
    },
    /// The part did not settle, or the simulation failed.
    DidNotSettle,
    /// The pick failed.
    PickFailed,
    /// Re-planning failed.
    ReplanFailed,
    /// Too many pushes.
    TooManyPushes,
}

impl TrialOutcome {
    /// The failure cause; `None` for a success or a recovery.
    #[must_use]
    pub fn cause(&self) -> Option<FailureCause> {
        match self {
            Self::Success | Self::Recovered => None,
            Self::ReadingFitsNoBranch { .. } => Some(FailureCause::ReadingFitsNoBranch),
            Self::WrongFinalState => Some(FailureCause::WrongFinalState),
            Self::SensingAnomaly { .. } => Some(FailureCause::SensingAnomaly),
            Self::DidNotSettle => Some(FailureCause::DidNotSettle),
            Self::PickFailed => Some(FailureCause::PickFailed),
            Self::ReplanFailed => Some(FailureCause::ReplanFailed),
            Self::TooManyPushes => Some(FailureCause::TooManyPushes),
        }
    }

    /// `"success"`, `"recovered"` or the failure cause's name.
    #[must_use]
    pub fn as_str(&self) -> &'static str {
        match (self, self.cause()) {
            (_, Some(c)) => c.as_str(),
            (Self::Recovered, None) => "recovered",
            _ => "success",
        }
    }
}

/// One push of a trial: what the plan asked, what the cell did and what was read.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialPush {
    /// The plan's rotation (degrees CCW).
    pub rotate_ccw_deg: f64,
    /// The rotation the manipulator applied (degrees CCW).
    pub applied_ccw_deg: f64,
    /// The state the part really came to rest on.
    pub true_state: Option<usize>,
    /// How the part really turned.
    pub direction_true: Option<Rotation>,
    /// The reading (`None` when the push failed).
    pub reading: Option<Reading>,
    /// Index of the branch taken (`None` where none fit).
    pub branch: Option<usize>,
    /// Whether the executor re-planned after this push.
    pub replanned: bool,
    /// Why the push failed (`None` for a push that gave a reading): for a failed push the
    /// trial carried on after ([`TrialConfig::retries`]) or the one that ended it.
    pub failure: Option<FailureCause>,
    /// Whether a conveyor jerk happened.
    pub jerked: bool,
    /// Simulated time of the push (s).
    pub sim_time_s: f64,
}

/// One trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRun {
    /// Trial index, from 0.
    pub trial: usize,
    /// Which part arrived (index into the planner's parts; 0 for a single part).
    pub part: usize,
    /// The facing angle the part arrived at (degrees, [0, 360)).
    pub initial_facing_deg: f64,
    /// How it ended.
    pub outcome: TrialOutcome,
    /// The state the part really lies on at the end (for several parts, the planner's id).
    pub true_final_state: Option<usize>,
    /// The goal states of the done node reached (`None` when none was).
    pub plan_final_states: Option<Vec<usize>>,
    /// The pushes, in order.
    pub pushes: Vec<TrialPush>,
}

/// The trials of one plan in one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialsReport {
    /// Every trial, in index order.
    pub runs: Vec<TrialRun>,
    /// Wall-clock time of all trials (s).
    pub wall_time_s: f64,
    /// Whether the run was stopped ([`TrialHooks::stop`]) before every trial had run: `runs`
    /// then holds the trials that finished.
    pub stopped: bool,
}

/// One part's trials of a plan for several parts ([`TrialsReport::per_part`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PartTally {
    /// Trials in which this part arrived.
    pub trials: usize,
    /// Of them, those oriented (right part, right state) with every reading as planned.
    pub successes: usize,
    /// Of them, those oriented right after a re-plan or a retried push.
    pub recovered: usize,
}

/// What a caller does while the trials run.
pub struct TrialHooks<'a> {
    /// Called once per finished trial (from any thread).
    pub progress: &'a (dyn Fn() + Sync),
    /// Once set (by Ctrl-C, say), trials not yet started are not started; those running
    /// finish.
    pub stop: Option<&'a AtomicBool>,
    /// A log of the first [`TrialHooks::log_trials`] trials, written in trial order.
    pub log: Option<&'a mut CellLog>,
    /// How many trials go into the log (from the first). Default all.
    pub log_trials: usize,
}

impl<'a> TrialHooks<'a> {
    /// Only a progress callback.
    #[must_use]
    pub fn progress(progress: &'a (dyn Fn() + Sync)) -> Self {
        Self {
            progress,
            stop: None,
            log: None,
            log_trials: usize::MAX,
        }
    }
}

impl std::fmt::Debug for TrialHooks<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrialHooks")
            .field("stop", &self.stop)
            .field("log", &self.log)
            .field("log_trials", &self.log_trials)
            .finish_non_exhaustive()
    }
}

impl TrialsReport {
    /// Trials oriented with every reading as planned.
    #[must_use]
    pub fn successes(&self) -> usize {
        self.count(|o| *o == TrialOutcome::Success)
    }

    /// Per part (index into the planner's parts, `parts` of them): trials, successes and
    /// recoveries.
    #[must_use]
    pub fn per_part(&self, parts: usize) -> Vec<PartTally> {
        let mut out = vec![PartTally::default(); parts];
        for r in &self.runs {
            if let Some(t) = out.get_mut(r.part) {
                t.trials += 1;
                t.successes += usize::from(r.outcome == TrialOutcome::Success);
                t.recovered += usize::from(r.outcome == TrialOutcome::Recovered);
            }
        }
        out
    }

    /// Trials oriented right after a re-plan or a retried push.
    #[must_use]
    pub fn recovered(&self) -> usize {
        self.count(|o| *o == TrialOutcome::Recovered)
    }

    fn count(&self, f: impl Fn(&TrialOutcome) -> bool) -> usize {
        self.runs.iter().filter(|r| f(&r.outcome)).count()
    }

    /// Failures by cause.
    #[must_use]
    pub fn failures(&self) -> BTreeMap<FailureCause, usize> {
        let mut out = BTreeMap::new();
        for cause in self.runs.iter().filter_map(|r| r.outcome.cause()) {
            *out.entry(cause).or_insert(0) += 1;
        }
        out
    }

    /// Pushes per trial: mean and max.
    #[must_use]
    pub fn pushes(&self) -> (f64, usize) {
        let counts = self.runs.iter().map(|r| r.pushes.len());
        let total: usize = counts.clone().sum();
        let max = counts.max().unwrap_or(0);
        (total as f64 / self.runs.len().max(1) as f64, max)
    }

    /// Simulated time of all pushes (s).
    #[must_use]
    pub fn sim_time_s(&self) -> f64 {
        self.runs
            .iter()
            .flat_map(|r| &r.pushes)
            .map(|p| p.sim_time_s)
            .sum()
    }
}

/// The seed of trial `k`: one SplitMix64 step from the batch seed (mixed with the part) and
/// the index, so every trial has its own stream whatever thread runs it.
fn trial_seed(seed: u64, k: usize) -> u64 {
    let mut r = Rng::new(seed ^ (k as u64).wrapping_mul(0xA24B_AED4_963E_E407));
    r.next_u64()
}

/// Runs `config.trials` trials of `plan` in the cell `cell`. `mechanics` is that of the part
/// as the cell carries it ([`CellConfig::loaded_part`]) and `planner` its planner for the
/// plan's sensor, used to re-plan. `progress` is called once per finished trial (from any
/// thread).
pub fn run_trials(
    mechanics: &Mechanics,
    plan: &Plan,
    planner: &Planner,
    cell: &CellConfig,
    config: &TrialConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<TrialsReport, SimError> {
    run_trials_with(
        mechanics,
        plan,
        planner,
        cell,
        config,
        TrialHooks::progress(progress),
    )
}

/// [`run_trials`] with a way to stop and a log ([`TrialHooks`]). Trials run in parallel in
/// batches of a few per thread; after each batch its logged trials are written in order
/// (so the log's memory is that of one batch) and the stop flag is looked at.
pub fn run_trials_with(
    mechanics: &Mechanics,
    plan: &Plan,
    planner: &Planner,
    cell: &CellConfig,
    config: &TrialConfig,
    hooks: TrialHooks<'_>,
) -> Result<TrialsReport, SimError> {
    run_batches(&[mechanics], plan, planner, cell, config, hooks)
}

/// Trials of a plan for several parts ([`Planner::for_parts`]): each trial draws which part
/// arrives (uniformly, from its own seed) and its orientation, and succeeds only where the
/// plan ends at that part's true state. `parts` are the parts as the cell carries them, in the
/// planner's order. A log ([`TrialHooks::log`]) is one part's and is refused here.
pub fn run_multi_trials_with(
    parts: &[&Mechanics],
    plan: &Plan,
    planner: &Planner,
    cell: &CellConfig,
    config: &TrialConfig,
    hooks: TrialHooks<'_>,
) -> Result<TrialsReport, SimError> {
    let same = parts.len() == planner.parts().len()
        && parts
            .iter()
            .zip(planner.parts())
            .all(|(m, p)| m.part().content_hash() == p.hash);
    if !same {
        return Err(SimError::InvalidConfig {
            field: "parts",
            value: parts.len() as f64,
            why: "must be the planner's parts, in its order",
        });
    }
    if hooks.log.is_some() && parts.len() > 1 {
        return Err(SimError::InvalidConfig {
            field: "log",
            value: parts.len() as f64,
            why: "a cell log holds one part's trials",
        });
    }
    run_batches(parts, plan, planner, cell, config, hooks)
}

fn run_batches(
    parts: &[&Mechanics],
    plan: &Plan,
    planner: &Planner,
    cell: &CellConfig,
    config: &TrialConfig,
    mut hooks: TrialHooks<'_>,
) -> Result<TrialsReport, SimError> {
    if config.trials == 0 || config.trials > MAX_TRIALS {
        return Err(SimError::InvalidConfig {
            field: "trials",
            value: config.trials as f64,
            why: "must be between 1 and 1 000 000",
        });
    }
    cell.validate()?;
    // The parts the cell really pushes (their centre of mass moved, where the cell says so).
    let moved: Vec<Mechanics>;
    let truths: Vec<&Mechanics> = if cell.moves_center_of_mass() {
        moved = parts
            .iter()
            .map(|m| Ok(Mechanics::new(&cell.true_part(m.part())?)))
            .collect::<Result<_, SimError>>()?;
        moved.iter().collect()
    } else {
        parts.to_vec()
    };
    // The ideal forces once, before the trials' cells each take a copy of the mechanics.
    for mechanics in &truths {
        mechanics.ideal_forces()?;
    }
    let executor = Executor::new(plan.clone()).map_err(SimError::Plan)?;
    let algorithm = plan.planner;
    let started = Instant::now();
    let stopped = || hooks.stop.is_some_and(|s| s.load(Ordering::SeqCst));
    let batch = (4 * rayon::current_num_threads()).max(8);
    let log_trials = if hooks.log.is_some() {
        hooks.log_trials
    } else {
        0
    };
    let mut runs = Vec::with_capacity(config.trials);
    let mut start = 0;
    while start < config.trials && !stopped() {
        let end = (start + batch).min(config.trials);
        let done = (start..end)
            .into_par_iter()
            .map(|k| {
                if stopped() {
                    return Ok(None);
                }
                let run = trial(
                    parts,
                    &truths,
                    &executor,
                    planner,
                    algorithm,
                    cell,
                    config,
                    k,
                    k < log_trials,
                );
                (hooks.progress)();
                run.map(Some)
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (run, logged) in done.into_iter().flatten() {
            if let (Some(log), Some(pushes)) = (hooks.log.as_deref_mut(), logged) {
                log.write_trial(&run, &pushes)?;
            }
            runs.push(run);
        }
        start = end;
    }
    Ok(TrialsReport {
        stopped: runs.len() < config.trials,
        runs,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// The plan's id of the state `local` of the part the cell pushes (`truth`, the planner's part
/// `part`): the planner's own id where the cell pushes the planned part; for a part whose
/// centre of mass the cell `moved`, the plan's state of part `part` at the same stable angle ψ
/// (for a plan of centres of mass, the lowest such id: they are one edge), `None` where the
/// plan has no such state.
fn plan_state(
    plan: &Plan,
    planner: &Planner,
    part: usize,
    truth: &Mechanics,
    local: usize,
    moved: bool,
) -> Option<usize> {
    let planned = planner.parts().get(part)?;
    if !moved {
        return Some(planned.states.first + local);
    }
    let psi = truth.push_model().states().get(local)?.psi_rad;
    let ids = if planner.is_variants() {
        0..plan.states.len()
    } else {
        planned.states.ids()
    };
    plan.states.get(ids)?.iter().find_map(|s| {
        (fo_geom::angle::circular_distance(s.psi_deg.to_radians(), psi) < 1e-9).then_some(s.id)
    })
}

/// One trial; with `record`, its pushes as the log writes them too.
#[allow(clippy::too_many_arguments)]
fn trial(
    parts: &[&Mechanics],
    truths: &[&Mechanics],
    executor: &Executor,
    planner: &Planner,
    algorithm: Algorithm,
    cell_config: &CellConfig,
    config: &TrialConfig,
    k: usize,
    record: bool,
) -> Result<(TrialRun, Option<Vec<LoggedPush>>), SimError> {
    // The part's content hash (for several parts, their combined hash) enters the seed: trials
    // of different parts with one seed draw independent imperfections.
    let hash = match parts {
        [one] => one.part().content_hash(),
        several => {
            let ids: Vec<(&str, String)> = several
                .iter()
                .map(|m| (m.part().name(), m.part().content_hash()))
                .collect();
            fo_plan::parts_hash(ids.iter().map(|(n, h)| (*n, h.as_str())))
        }
    };
    let part_bits = u64::from_str_radix(&hash, 16).unwrap_or(0);
    let mut rng = Rng::new(trial_seed(config.seed ^ part_bits, k));
    // Several parts: which one arrives is drawn first (a single part's trials draw as before).
    let part = if parts.len() > 1 {
        ((rng.uniform() * parts.len() as f64) as usize).min(parts.len() - 1)
    } else {
        0
    };
    let mechanics = truths[part];
    let moved = cell_config.moves_center_of_mass();
    let plan_id =
        |local: usize| plan_state(executor.plan(), planner, part, mechanics, local, moved);
    let facing = TAU * rng.uniform();
    let reads = executor.plan().sensor.kind;
    let mut cell = SimulatedCell::new(mechanics, cell_config, reads, facing, rng.next_u64())?;
    if record {
        cell = cell.recording();
    }
    let mut executor = executor.clone();
    let run = run_plan(
        &mut executor,
        &mut cell,
        config.replan.then_some(planner),
        &RunConfig {
            max_pushes: config.max_pushes,
            algorithm,
            retries: config.retries,
        },
    );
    let true_final_state = cell.true_state().and_then(plan_id);
    let mut plan_final_states = None;
    let outcome = match run.outcome {
        RunOutcome::Done { states, recovered } => {
            let right = true_final_state.is_some_and(|s| states.contains(&s));
            plan_final_states = Some(states);
            match (right, recovered) {
                (false, _) => TrialOutcome::WrongFinalState,
                (true, false) => TrialOutcome::Success,
                (true, true) => TrialOutcome::Recovered,
            }
        }
        RunOutcome::ReadingFitsNoBranch { reading, expected } => {
            TrialOutcome::ReadingFitsNoBranch { reading, expected }
        }
        RunOutcome::CellFailed(CellFailure::PickFailed) => TrialOutcome::PickFailed,
        RunOutcome::CellFailed(CellFailure::SensingAnomaly { anomalies }) => {
            TrialOutcome::SensingAnomaly { anomalies }
        }
        RunOutcome::CellFailed(CellFailure::DidNotSettle | CellFailure::Sim(_)) => {
            TrialOutcome::DidNotSettle
        }
        RunOutcome::TooManyPushes { .. } => TrialOutcome::TooManyPushes,
        // Re-planning failed, or (without a planner) the executor is lost: it cannot go on.
        _ => TrialOutcome::ReplanFailed,
    };
    let pushes = run
        .pushes
        .iter()
        .zip(&cell.truth)
        .map(|(record, truth)| TrialPush {
            rotate_ccw_deg: record.command.rotate_ccw_deg,
            applied_ccw_deg: truth.applied_ccw_deg,
            true_state: truth.true_state.and_then(plan_id),
            direction_true: truth.direction_true,
            reading: record.reading,
            branch: record.branch,
            replanned: record.replanned,
            failure: match record.retried {
                // The simulated cell carries on only after these two
                // (`SimulatedCell::failed_push`).
                Some(FailedPush::NotMade) => Some(FailureCause::PickFailed),
                Some(_) => Some(FailureCause::SensingAnomaly),
                // The failed push that ended the trial: its outcome.
                None if record.reading.is_none() => outcome.cause().filter(|c| {
                    matches!(
                        c,
                        FailureCause::PickFailed
                            | FailureCause::SensingAnomaly
                            | FailureCause::DidNotSettle
                    )
                }),
                None => None,
            },
            jerked: truth.jerked,
            sim_time_s: truth.sim_time_s,
        })
        .collect();
    let logged = record.then(|| {
        run.pushes
            .iter()
            .zip(&cell.truth)
            .map(|(record, truth)| LoggedPush {
                command: record.command.clone(),
                reading: record.reading,
                branch: record.branch,
                states_after: record.states_after.clone(),
                // The log speaks the plan's ids, as the report does.
                truth: PushTruth {
                    true_state: truth.true_state.and_then(plan_id),
                    ..truth.clone()
                },
            })
            .collect()
    });
    let run = TrialRun {
        trial: k,
        part,
        initial_facing_deg: facing.to_degrees(),
        outcome,
        true_final_state,
        plan_final_states,
        pushes,
    };
    Ok((run, logged))
}
