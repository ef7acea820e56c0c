//! The executor: every branch followed with the readings the push model predicts, readings
//! that fit no branch, re-planning and restarting; the plan's JSON round trip; bad input.

mod common;

use common::{l_bracket, part_mm};
use fo_geom::Rotation;
use fo_plan::{
    Algorithm, ExecError, Executor, Node, Plan, PlanError, Planner, Reading, SensorKind,
    SensorModel, Step,
};

/// A reading that satisfies `b`'s condition: the middle of its intervals.
fn reading_for(b: &fo_plan::Branch) -> Reading {
    Reading {
        direction: b.direction,
        force_n: b.force_n.map(|[lo, hi]| 0.5 * (lo + hi)),
        width_mm: b.width_mm.map(|[lo, hi]| 0.5 * (lo + hi)),
    }
}

/// Walks every root-to-leaf path of the plan through the executor.
fn walk(plan: &Plan, node: &Node, prefix: &[Reading], count: &mut usize) {
    match node {
        Node::Done(d) => {
            let mut exec = Executor::new(plan.clone());
            let mut step = exec.next_step();
            for r in prefix {
                step = exec.observe(r).expect("planned reading is accepted");
            }
            match step {
                Step::Done {
                    state,
                    states,
                    psi_deg,
                } => {
                    assert_eq!(states, d.states);
                    assert_eq!(state, d.states[0]);
                    assert_eq!(psi_deg, plan.states[state].psi_deg);
                }
                other => panic!("expected done, got {other:?}"),
            }
            assert_eq!(exec.pushes(), prefix.len());
            *count += 1;
        }
        Node::Push(p) => {
            for b in &p.branches {
                let mut next = prefix.to_vec();
                next.push(reading_for(b));
                walk(plan, &b.node, &next, count);
            }
        }
    }
}

#[test]
fn every_branch_is_followed() {
    let part = l_bracket();
    for kind in SensorKind::ALL {
        let planner = Planner::new(
            &fo_geom::Mechanics::new(&part),
            SensorModel::with_defaults(kind),
        )
        .unwrap();
        for algorithm in [Algorithm::Optimal, Algorithm::Greedy] {
            let plan = planner.plan(algorithm).unwrap();
            let mut leaves = 0;
            walk(&plan, &plan.root, &[], &mut leaves);
            assert!(leaves >= 1);
        }
    }
}

#[test]
fn predicted_readings_are_followed_with_ideal_forces() {
    // The verification replays with the ideal forces, directions and widths of the model.
    let part = l_bracket();
    for kind in SensorKind::ALL {
        let planner = Planner::new(
            &fo_geom::Mechanics::new(&part),
            SensorModel::with_defaults(kind),
        )
        .unwrap();
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let report = fo_plan::verify(&plan, &planner, &fo_plan::VerifyConfig::default()).unwrap();
        assert!(report.ok(), "{kind}: {:?}", report.failures);
        assert!(report.runs > 700);
    }
}

#[test]
fn bad_readings_give_an_error_value_and_replanning_recovers() {
    let part = l_bracket();
    let planner = Planner::new(
        &fo_geom::Mechanics::new(&part),
        SensorModel::force(0.2).unwrap(),
    )
    .unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let mut exec = Executor::new(plan.clone());
    // A force far outside every interval.
    let err = exec
        .observe(&Reading::direction(Rotation::Cw).with_force_n(1e6))
        .unwrap_err();
    let ExecError::UnexpectedReading { expected, reading } = &err else {
        panic!("{err:?}")
    };
    assert!(reading.contains("cw"));
    assert!(!expected.is_empty());
    assert!(err.to_string().contains("expected one of"), "{err}");
    // A direction reading with no force at all is unexpected too.
    assert!(exec.observe(&Reading::direction(Rotation::Ccw)).is_err());
    // Re-plan from what the readings still allow (CCW: any state reachable CCW).
    let possible = exec.possible_states();
    assert!(!possible.is_empty());
    let step = exec.replan(&planner, Algorithm::Optimal).unwrap();
    match step {
        Step::Push { states, .. } => assert_eq!(states, possible),
        Step::Done { states, .. } => assert_eq!(states, possible),
    }
    let sub = exec.plan().clone();
    let report = fo_plan::verify(&sub, &planner, &fo_plan::VerifyConfig::default()).unwrap();
    assert!(report.ok(), "{:?}", report.failures);
    // Restart from unknown orientation.
    let step = exec.restart();
    assert!(matches!(step, Step::Push { rotate_ccw_deg, .. } if rotate_ccw_deg == 0.0));
    assert_eq!(exec.plan(), &plan);
}

#[test]
fn direction_plan_rejects_unknown_direction_after_the_first_push() {
    let part = l_bracket();
    let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let mut exec = Executor::new(plan);
    let step = exec.observe(&Reading::direction(Rotation::Cw)).unwrap();
    assert!(matches!(step, Step::Push { .. }));
    // After the first push every push rotates: "no step" fits no branch.
    assert!(matches!(
        exec.observe(&Reading::no_step()),
        Err(ExecError::UnexpectedReading { .. })
    ));
}

#[test]
fn done_plan_refuses_more_readings() {
    let part = part_mm(
        "sq",
        &[[0.0, 0.0], [25.0, 0.0], [25.0, 25.0], [0.0, 25.0]],
        None,
    )
    .unwrap();
    let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::None).unwrap();
    let mut exec = Executor::new(planner.plan(Algorithm::Optimal).unwrap());
    assert!(matches!(
        exec.observe(&Reading::no_step()).unwrap(),
        Step::Done { .. }
    ));
    assert_eq!(exec.observe(&Reading::no_step()), Err(ExecError::Finished));
}

#[test]
fn json_round_trip_is_lossless() {
    let part = l_bracket();
    for kind in SensorKind::ALL {
        let planner = Planner::new(
            &fo_geom::Mechanics::new(&part),
            SensorModel::with_defaults(kind),
        )
        .unwrap();
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let text = plan.to_json().unwrap();
        assert!(text.contains("\"format\": \"fo-plan/1\""));
        assert!(text.contains(&part.content_hash()));
        let back = Plan::from_json(&text).unwrap();
        assert_eq!(back, plan);
        assert_eq!(back.to_json().unwrap(), text);
    }
}

#[test]
fn plan_json_has_the_documented_shape() {
    let part = l_bracket();
    let planner = Planner::new(
        &fo_geom::Mechanics::new(&part),
        SensorModel::force(0.4).unwrap(),
    )
    .unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let v: serde_json::Value = serde_json::from_str(&plan.to_json().unwrap()).unwrap();
    assert_eq!(v["format"], "fo-plan/1");
    assert_eq!(v["sensor"]["kind"], "force");
    assert_eq!(v["sensor"]["tolerance"], 0.4);
    assert_eq!(v["part"]["name"], "l");
    assert_eq!(v["root"]["action"]["rotate_ccw_deg"], 0.0);
    let branches = v["root"]["branches"].as_array().unwrap();
    let last = branches.last().unwrap();
    assert!(last["direction"].is_null() && last["force_n"].is_null() && last["width_mm"].is_null());
    assert!(branches[0]["force_n"].is_array());
    assert!(v["states"][0]["psi_deg"].is_number());
}

#[test]
fn bad_plan_files_are_refused() {
    let part = l_bracket();
    let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
    let text = planner.plan(Algorithm::Optimal).unwrap().to_json().unwrap();
    let bad = text.replace("fo-plan/1", "fo-plan/9");
    assert!(matches!(Plan::from_json(&bad), Err(PlanError::BadPlan(m)) if m.contains("fo-plan/9")));
    assert!(Plan::from_json("{").is_err());
    let other = part_mm(
        "other",
        &[[0.0, 0.0], [30.0, 0.0], [30.0, 10.0], [0.0, 10.0]],
        None,
    )
    .unwrap();
    let plan = Plan::from_json(&text).unwrap();
    let wrong = Planner::new(&fo_geom::Mechanics::new(&other), SensorModel::Direction).unwrap();
    assert!(matches!(
        fo_plan::verify(&plan, &wrong, &Default::default()),
        Err(PlanError::WrongPart { .. })
    ));
}

#[test]
fn bad_input_is_refused() {
    assert!(matches!(
        "sonar".parse::<SensorKind>(),
        Err(PlanError::UnknownSensor(_))
    ));
    assert!(matches!(
        "best".parse::<Algorithm>(),
        Err(PlanError::UnknownPlanner(_))
    ));
    assert!(matches!(
        SensorModel::force(0.0),
        Err(PlanError::BadTolerance(_))
    ));
    assert!(matches!(
        SensorModel::force(1.0),
        Err(PlanError::BadTolerance(_))
    ));
    assert!(matches!(
        SensorModel::diameter(-0.1e-3),
        Err(PlanError::BadDelta(_))
    ));
    // A bad model passed in directly is refused too.
    let part = l_bracket();
    let bad = SensorModel::Force { tolerance: 2.0 };
    assert!(matches!(
        Planner::new(&fo_geom::Mechanics::new(&part), bad),
        Err(PlanError::BadTolerance(_))
    ));
    // More than 64 stable states is refused by the part model already.
    let many = common::polygon("many", 70, |_| 0.0, |_| 50.0, None);
    assert!(matches!(many.map_err(|e| e.to_string()), Err(m) if m.contains("70")));
    // Re-planning from states the part does not have.
    let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
    assert!(matches!(
        planner.plan_from(fo_plan::StateSet::single(40), Algorithm::Optimal),
        Err(PlanError::BadStates { .. })
    ));
    assert!(matches!(
        planner.plan_from(fo_plan::StateSet::EMPTY, Algorithm::Greedy),
        Err(PlanError::BadStates { .. })
    ));
}

#[test]
fn printer_and_dot_show_the_tree() {
    let part = l_bracket();
    let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let text = fo_plan::render::tree_text(&plan);
    assert!(text.contains("no step"));
    assert!(text.contains("done: state"));
    assert_eq!(
        text.lines().filter(|l| l.contains("done")).count(),
        count_leaves(&plan.root)
    );
    let dot = fo_plan::render::dot(&plan);
    assert!(dot.starts_with("digraph plan {"));
    assert_eq!(dot.matches(" -> ").count(), plan.root.size() - 1);
}

fn count_leaves(node: &Node) -> usize {
    match node {
        Node::Done(_) => 1,
        Node::Push(p) => p.branches.iter().map(|b| count_leaves(&b.node)).sum(),
    }
}
