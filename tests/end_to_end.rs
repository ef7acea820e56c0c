//! The whole chain through the `fo` facade: a part file, its mechanics, a plan for every sensor
//! model and planner, and the plan run on `fo::plan::ModelCell`, which answers as the model
//! predicts, from every stable state and from unknown orientations spread over the circle.
//! Every run must end done, without a reading that fits no branch, with the part really in the
//! goal.

use std::f64::consts::TAU;
use std::path::PathBuf;

use fo::geom::{Mechanics, Part};
use fo::plan::{
    Algorithm, Executor, ModelCell, Planner, RunConfig, RunOutcome, SensorKind, SensorModel,
    run_plan,
};

/// Shipped parts with different shapes: a hammer with its centre of mass near the head, a
/// non-convex L, a rectangle (two periods), an obtuse triangle that rolls over an unstable
/// edge, and a T.
const PARTS: [&str; 5] = [
    "hammer.toml",
    "l-bracket.toml",
    "block-40x20.toml",
    "triangle-obtuse.toml",
    "t-bar.toml",
];

/// Facing angles the unknown-orientation runs start from.
const UNKNOWN_STARTS: usize = 72;

fn part(name: &str) -> Part {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("parts")
        .join(name);
    Part::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every stable angle ψ (the part already lies flat: the first push sees no step), then
/// unknown orientations, offset so that none lies on a basin boundary of these parts.
fn starts(mechanics: &Mechanics) -> Vec<f64> {
    let stable = mechanics.push_model().states().iter().map(|s| s.psi_rad);
    let unknown = (0..UNKNOWN_STARTS).map(|k| (k as f64 + 0.3) * TAU / UNKNOWN_STARTS as f64);
    stable.chain(unknown).collect()
}

#[test]
fn plans_for_every_sensor_orient_a_model_truthful_cell_from_every_start() {
    for name in PARTS {
        let part = part(name);
        let mechanics = Mechanics::new(&part);
        for kind in SensorKind::ALL {
            let planner = Planner::new(&mechanics, SensorModel::with_defaults(kind))
                .unwrap_or_else(|e| panic!("{name} {kind}: {e}"));
            for algorithm in [Algorithm::Optimal, Algorithm::Greedy] {
                let plan = planner
                    .plan(algorithm)
                    .unwrap_or_else(|e| panic!("{name} {kind} {}: {e}", algorithm.as_str()));
                let length = plan.length;
                let executor = Executor::new(plan).expect("a planner's plan is valid");
                for facing_rad in starts(&mechanics) {
                    let case = format!(
                        "{name}, sensor {kind}, {} planner, from facing {:.2}°",
                        algorithm.as_str(),
                        facing_rad.to_degrees()
                    );
                    let mut cell = ModelCell::new(&planner, facing_rad);
                    let run = run_plan(
                        &mut executor.clone(),
                        &mut cell,
                        None,
                        &RunConfig::default(),
                    );
                    let RunOutcome::Done { states, recovered } = &run.outcome else {
                        panic!("{case}: {:?}", run.outcome);
                    };
                    let truth = cell.state().expect("at least one push");
                    assert!(
                        states.contains(&truth),
                        "{case}: done in {states:?}, part in state {truth}"
                    );
                    assert!(!recovered, "{case}");
                    let pushes = cell.history().len();
                    assert_eq!(run.pushes.len(), pushes, "{case}");
                    assert!(
                        pushes <= length,
                        "{case}: {pushes} pushes, plan length {length}"
                    );
                }
            }
        }
    }
}

/// The whole chain in the rapier cell: part file → plan → trials → report. In the ideal cell
/// every trial of every sensor's plan ends in the goal; in the paper's cell with re-planning
/// every trial is accounted for (a success, a recovery or a classified failure) and the
/// direction plan orients most of them.
#[test]
fn part_file_to_plan_to_trials_to_report() {
    use fo::sim::{CellConfig, CellPreset, TrialConfig, TrialOutcome, run_trials};
    let part = part("l-bracket.toml");
    for (preset, kinds) in [
        (CellPreset::Ideal, SensorKind::ALL.to_vec()),
        (CellPreset::Paper, vec![SensorKind::Direction]),
    ] {
        let cell = CellConfig::preset(preset);
        let loaded = cell.loaded_part(&part).expect("loaded part");
        let mechanics = Mechanics::new(&loaded);
        for kind in kinds {
            let planner =
                Planner::new(&mechanics, SensorModel::with_defaults(kind)).expect("planner");
            let plan = planner.plan(Algorithm::Optimal).expect("plan");
            let config = TrialConfig {
                trials: 10,
                seed: 21,
                ..TrialConfig::default()
            };
            let report =
                run_trials(&mechanics, &plan, &planner, &cell, &config, &|| {}).expect("trials");
            assert_eq!(report.runs.len(), 10);
            let failed: usize = report.failures().values().sum();
            assert_eq!(report.successes() + report.recovered() + failed, 10);
            for run in &report.runs {
                let pushes_ok = run.pushes.len() <= plan.length;
                match preset {
                    CellPreset::Ideal => assert!(
                        run.outcome == TrialOutcome::Success && pushes_ok,
                        "{kind}: {run:?}"
                    ),
                    _ => assert!(run.pushes.iter().all(|p| p.applied_ccw_deg.is_finite())),
                }
                if run.outcome == TrialOutcome::Success {
                    let goal = run.plan_final_states.as_deref().unwrap_or_default();
                    assert!(goal.contains(&run.true_final_state.expect("state")));
                }
            }
            if preset == CellPreset::Paper {
                assert!(
                    report.successes() + report.recovered() >= 8,
                    "{:?}",
                    report.failures()
                );
            }
        }
    }
}
