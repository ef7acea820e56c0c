//! Plan verification: replay a plan in the push model (fo-geom `push`) from many initial
//! orientations, feeding the readings the model predicts, and check every run reaches the goal
//! within the plan's length. A plan for several parts is replayed from every orientation of
//! every part, and a run succeeds only where it ends at the part on the belt and its state.

use std::f64::consts::TAU;

use fo_geom::angle::wrap_2pi;

use crate::error::PlanError;
use crate::executor::{Executor, PushCommand, Step};
use crate::plan::Plan;
use crate::planner::Planner;
use crate::set::StateSet;

/// Initial orientations closer than this to a basin boundary are skipped (rad): there the push
/// model has no defined outcome.
const BOUNDARY_CLEARANCE_RAD: f64 = 1e-6;

/// Settings of [`verify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerifyConfig {
    /// Initial facing angles tried for a plan from unknown orientation, evenly spaced (plus
    /// every stable angle ψ exactly, for the no-step branch). Default 720.
    pub samples: usize,
}

impl Default for VerifyConfig {
    fn default() -> Self {
        Self { samples: 720 }
    }
}

/// What a replay found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VerifyReport {
    /// Runs replayed.
    pub runs: usize,
    /// Most pushes any run took.
    pub max_pushes: usize,
    /// One line per failed run.
    pub failures: Vec<String>,
}

impl VerifyReport {
    /// Whether every run reached the goal within the plan's length.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.failures.is_empty()
    }
}

/// Replays `plan` with the push model of `planner` (which must be for the same part, or the
/// same parts in the same order). A plan whose root holds every state and rotates by 0 starts
/// from unknown orientation (evenly spaced facing angles and every ψ exactly, of each part);
/// any other plan starts from each of its root's states.
pub fn verify(
    plan: &Plan,
    planner: &Planner,
    config: &VerifyConfig,
) -> Result<VerifyReport, PlanError> {
    if plan.part.hash != planner.part_hash() {
        return Err(PlanError::WrongPart {
            plan_part: plan.part.name.clone(),
            plan_hash: plan.part.hash.clone(),
            part: planner.part_name().to_owned(),
            hash: planner.part_hash().to_owned(),
        });
    }
    plan.check()?;
    if plan.goal != planner.goal_kind() {
        return Err(PlanError::BadPlan(format!(
            "goal {:?}, but the part's plans reach a {:?}",
            plan.goal.as_str(),
            planner.goal_kind().as_str()
        )));
    }
    // Each part's goal as the planner's readings make it (the hash holds the parts, not the
    // sensor's parameters).
    if let Some((p, m)) = plan
        .parts
        .iter()
        .zip(planner.parts())
        .find(|(p, m)| p.goal != m.states.goal)
    {
        return Err(PlanError::BadPlan(format!(
            "part \"{}\": goal {:?}, but its plans reach a {:?}",
            p.name,
            p.goal.as_str(),
            m.states.goal.as_str()
        )));
    }
    // The plan's states must be the parts', ψ for ψ (they were written from their push
    // models).
    let psis: Vec<f64> = planner
        .parts()
        .iter()
        .flat_map(|p| p.push_model.states().iter().map(|s| s.psi_rad))
        .collect();
    let states_agree = plan.states.len() == psis.len()
        && plan.states.iter().zip(&psis).all(|(p, &m)| {
            fo_geom::angle::circular_distance(p.psi_deg.to_radians(), m) < PSI_SLACK_RAD
        });
    if !states_agree {
        return Err(PlanError::BadPlan(
            "its states (ψ) are not the part's stable states".into(),
        ));
    }
    let unknown = plan.root.states().len() == planner.n()
        && matches!(&plan.root, crate::plan::Node::Push(p) if p.action.rotate_ccw_deg == 0.0);
    // (part, facing angle in its frame, or the state it lies on).
    let starts: Vec<(usize, f64, Option<usize>)> = if unknown {
        let k = config.samples.max(1);
        planner
            .parts()
            .iter()
            .enumerate()
            .flat_map(|(part, p)| {
                (0..k)
                    .map(move |s| (part, TAU * (s as f64 + 0.37) / k as f64, None))
                    .chain(
                        p.push_model
                            .states()
                            .iter()
                            .map(move |s| (part, s.psi_rad, None)),
                    )
            })
            .collect()
    } else {
        plan.root
            .states()
            .iter()
            .map(|&id| {
                (
                    planner.part_of(id).map_or(0, |(k, _)| k),
                    f64::NAN,
                    Some(id),
                )
            })
            .collect()
    };
    let start = Executor::new(plan.clone())?;
    let mut report = VerifyReport::default();
    for (part, phi0, lying_on) in starts {
        let Some(planned) = planner.parts().get(part) else {
            continue;
        };
        let (model, first) = (&planned.push_model, planned.states.first);
        if lying_on.is_none() && near_boundary(model, phi0) {
            continue;
        }
        report.runs += 1;
        let mut exec = start.clone();
        let mut state = lying_on;
        let mut step = exec.next_step();
        let mut pushes = 0;
        let outcome: Result<(), String> = loop {
            match step {
                Step::Done { states, .. } => {
                    // A done node orients the part: its states are one goal (one state, or
                    // one symmetry class), not merely a set the part is in.
                    break match state {
                        _ if !planner.is_goal(StateSet::from_ids(states.iter().copied())) => {
                            Err(format!("ends in {states:?}, which is not one goal"))
                        }
                        Some(s) if states.contains(&s) => Ok(()),
                        Some(s) => Err(format!("ended in {states:?} but the part is in state {s}")),
                        None => Err(format!("ended in {states:?} before any push")),
                    };
                }
                Step::Lost { possible } => {
                    break Err(format!(
                        "lost after {pushes} pushes, in one of {possible:?}"
                    ));
                }
                Step::Push(PushCommand { rotate_ccw_deg, .. }) => {
                    if pushes >= plan.length {
                        break Err(format!("not done after {pushes} pushes"));
                    }
                    let phi = match state.and_then(|s| model.states().get(s - first)) {
                        Some(s) => wrap_2pi(s.psi_rad - rotate_ccw_deg.to_radians()),
                        None => phi0,
                    };
                    let out = match model.push(phi) {
                        Ok(o) => o,
                        Err(e) => break Err(format!("push {}: {e}", pushes + 1)),
                    };
                    pushes += 1;
                    state = Some(first + out.state);
                    let reading = planner.predicted_reading(first + out.state, out.direction);
                    match exec.observe(&reading) {
                        Ok(next) => step = next,
                        Err(e) => break Err(format!("push {pushes}: {e}")),
                    }
                }
            }
        };
        report.max_pushes = report.max_pushes.max(pushes);
        if let Err(why) = outcome {
            let start = match lying_on {
                Some(s) => format!("from state {s}"),
                None if planner.is_multi_part() => {
                    format!("{} from facing {:.4}°", planned.name, phi0.to_degrees())
                }
                None => format!("from facing {:.4}°", phi0.to_degrees()),
            };
            report.failures.push(format!("{start}: {why}"));
        }
    }
    Ok(report)
}

/// How far a plan file's ψ may be from the push model's (rad): written with full precision,
/// it differs only by the degree conversion's round-off.
const PSI_SLACK_RAD: f64 = 1e-9;

fn near_boundary(model: &fo_geom::PushModel, phi: f64) -> bool {
    model.states().iter().any(|s| {
        [s.basin.lo_rad, s.basin.hi_rad]
            .iter()
            .any(|&b| fo_geom::angle::circular_distance(phi, b) < BOUNDARY_CLEARANCE_RAD)
    })
}
