//! The executor: every branch followed with the readings the push model predicts, readings
//! that fit no branch, re-planning and restarting; the plan's JSON round trip; bad input.

mod common;

use common::{l_bracket, part_mm};
use fo_geom::Rotation;
use fo_plan::{
    Algorithm, ExecError, Executor, GoalKind, Node, Plan, PlanError, Planner, PushCommand, Reading,
    SensorKind, SensorModel, Step,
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
            let mut exec = Executor::new(plan.clone()).unwrap();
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
    let mut exec = Executor::new(plan.clone()).unwrap();
    // A force far outside every interval.
    let bad = Reading::direction(Rotation::Ccw).with_force_n(1e6);
    assert_eq!(exec.branch_for(&bad), None);
    let err = exec.observe(&bad).unwrap_err();
    let ExecError::UnexpectedReading { expected, reading } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(*reading, bad);
    let Node::Push(root) = &plan.root else {
        panic!("the root pushes")
    };
    assert_eq!(expected.len(), root.branches.len());
    for (condition, branch) in expected.iter().zip(&root.branches) {
        assert_eq!(condition.direction, branch.direction);
        assert_eq!(condition.force_n, branch.force_n);
        assert!(condition.senses_direction);
    }
    let text = err.to_string();
    assert!(
        text.starts_with(
            "reading (ccw, 1000000.000 N) fits no branch; expected one of: cw, force "
        ),
        "{text}"
    );
    assert!(text.ends_with("; no step"), "{text}");
    // Lost: what the readings still allow is every state a CCW push reaches; nothing more is
    // taken until a re-plan.
    let ccw: Vec<usize> = {
        let mut ids: Vec<usize> = root
            .branches
            .iter()
            .filter(|b| b.direction == Some(Rotation::Ccw))
            .flat_map(|b| b.node.states().to_vec())
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    };
    let possible = exec.possible_states();
    assert_eq!(possible, ccw);
    assert!(exec.is_lost());
    assert_eq!(
        exec.next_step(),
        Step::Lost {
            possible: possible.clone()
        }
    );
    let refused = exec.observe(&Reading::direction(Rotation::Ccw));
    assert_eq!(
        refused,
        Err(ExecError::Lost {
            possible: possible.clone()
        })
    );
    assert!(
        refused
            .unwrap_err()
            .to_string()
            .contains("re-plan or restart")
    );
    assert_eq!(exec.pushes(), 1);
    // Re-plan from what the readings still allow.
    // A planner for another part is refused and leaves the executor lost.
    let other = part_mm(
        "other",
        &[[0.0, 0.0], [30.0, 0.0], [30.0, 10.0], [0.0, 10.0]],
        None,
    )
    .unwrap();
    let wrong = Planner::new(
        &fo_geom::Mechanics::new(&other),
        SensorModel::force(0.2).unwrap(),
    )
    .unwrap();
    assert!(matches!(
        exec.replan(&wrong, Algorithm::Optimal),
        Err(PlanError::WrongPart { .. })
    ));
    assert!(exec.is_lost());
    let step = exec.replan(&planner, Algorithm::Optimal).unwrap();
    assert_eq!((exec.recoveries(), exec.is_lost()), (1, false));
    match step {
        Step::Push(command) => assert_eq!(command.states, possible),
        Step::Done { states, .. } => assert_eq!(states, possible),
        Step::Lost { .. } => panic!("still lost after a re-plan"),
    }
    let sub = exec.plan().clone();
    let report = fo_plan::verify(&sub, &planner, &fo_plan::VerifyConfig::default()).unwrap();
    assert!(report.ok(), "{:?}", report.failures);
    // Restart from unknown orientation.
    let step = exec.restart();
    assert!(
        matches!(step, Step::Push(PushCommand { rotate_ccw_deg, .. }) if rotate_ccw_deg == 0.0)
    );
    assert_eq!(exec.plan(), &plan);
    assert_eq!((exec.pushes(), exec.recoveries()), (0, 0));
}

#[test]
fn direction_plan_rejects_unknown_direction_after_the_first_push() {
    let part = l_bracket();
    let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let mut exec = Executor::new(plan).unwrap();
    let step = exec.observe(&Reading::direction(Rotation::Cw)).unwrap();
    assert!(matches!(step, Step::Push(_)));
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
    let mut exec = Executor::new(planner.plan(Algorithm::Optimal).unwrap()).unwrap();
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
    assert_eq!(
        Plan::from_json(&bad),
        Err(PlanError::UnsupportedFormat("fo-plan/9".into()))
    );
    assert!(Plan::from_json("{").is_err());
    // Unknown names of closed sets are refused by the parser, which says what it expected.
    for (from, to, expected) in [
        (
            "\"planner\": \"optimal\"",
            "\"planner\": \"best\"",
            "`optimal` or `greedy`",
        ),
        (
            "\"goal\": \"state\"",
            "\"goal\": \"states\"",
            "`state` or `symmetry-class`",
        ),
        (
            "\"kind\": \"direction\"",
            "\"kind\": \"sonar\"",
            "`none`, `direction`, `force`",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let err = Plan::from_json(&text.replace(from, to)).unwrap_err();
        let message = err.to_string();
        assert!(matches!(err, PlanError::BadPlan(_)), "{err:?}");
        assert!(
            message.contains("unknown variant") && message.contains(expected),
            "{message}"
        );
    }
    let mut short: Plan = Plan::from_json(&text).unwrap();
    short.length -= 1;
    assert!(matches!(
        short.check(),
        Err(PlanError::LengthMismatch { .. })
    ));
    assert!(matches!(
        Executor::new(short),
        Err(PlanError::LengthMismatch { .. })
    ));
    // The margins stated must be the tree's: its smallest, and at least the minimum asked.
    let good: Plan = Plan::from_json(&text).unwrap();
    let mut wrong_smallest = good.clone();
    wrong_smallest.smallest_margin_deg += 1.0;
    let mut above_smallest = good.clone();
    above_smallest.min_margin_deg = good.smallest_margin_deg + 1e-6;
    let mut negative = good.clone();
    negative.min_margin_deg = -1.0;
    for bad in [wrong_smallest, above_smallest, negative] {
        let err = bad.check().unwrap_err();
        assert!(matches!(err, PlanError::BadPlan(_)), "{err:?}");
        assert!(err.to_string().contains("margin"), "{err}");
        assert!(Plan::from_json(&bad.to_json().unwrap()).is_err());
    }
    let mut at_smallest = good.clone();
    at_smallest.min_margin_deg = good.smallest_margin_deg;
    assert_eq!(at_smallest.check(), Ok(()));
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

/// A `fo-plan/1` file as written before the plan's closed sets became enums: a 4-state part,
/// force sensor, greedy planner, symmetry-class goal.
const PLAN_V1: &str = r#"{
  "format": "fo-plan/1",
  "part": {
    "name": "block",
    "hash": "0123456789abcdef"
  },
  "sensor": {
    "kind": "force",
    "tolerance": 0.4
  },
  "planner": "greedy",
  "length": 2,
  "length_if_first_push_rotates": 1,
  "goal": "symmetry-class",
  "states": [
    { "id": 0, "psi_deg": 0.0 },
    { "id": 1, "psi_deg": 90.0 },
    { "id": 2, "psi_deg": 180.0 },
    { "id": 3, "psi_deg": 270.0 }
  ],
  "root": {
    "states": [0, 1, 2, 3],
    "action": { "rotate_ccw_deg": 0.0, "margin_deg": 180.0 },
    "branches": [
      {
        "direction": "cw",
        "force_n": [0.5, 1.25],
        "width_mm": null,
        "node": { "states": [0, 2], "done": true }
      },
      {
        "direction": "ccw",
        "force_n": [0.5, 1.25],
        "width_mm": null,
        "node": { "states": [1, 3], "done": true }
      },
      {
        "direction": null,
        "force_n": null,
        "width_mm": null,
        "node": {
          "states": [0, 1, 2, 3],
          "action": { "rotate_ccw_deg": 45.0, "margin_deg": 18.43 },
          "branches": [
            {
              "direction": "cw",
              "force_n": [0.5, 1.25],
              "width_mm": null,
              "node": { "states": [0, 2], "done": true }
            }
          ]
        }
      }
    ]
  }
}"#;

#[test]
fn plan_files_of_today_load_and_round_trip() {
    let plan = Plan::from_json(PLAN_V1).unwrap();
    assert_eq!(plan.planner, Algorithm::Greedy);
    assert_eq!(plan.goal, GoalKind::SymmetryClass);
    assert_eq!(plan.sensor.kind, SensorKind::Force);
    assert_eq!(plan.sensor.model(), SensorModel::force(0.4));
    // A file from before plans had a minimum margin: planned for none, and its smallest margin
    // is its tree's (the second push's ±18.43°; the first push from unknown orientation may
    // err by any angle).
    assert_eq!(plan.min_margin_deg, 0.0);
    assert_eq!(plan.smallest_margin_deg, 18.43);
    // Same field names and values when written back, the margins and bounds added, and lossless again
    // from there.
    let text = plan.to_json().unwrap();
    let mut written: serde_json::Value = serde_json::from_str(&text).unwrap();
    let original: serde_json::Value = serde_json::from_str(PLAN_V1).unwrap();
    let fields = written.as_object_mut().unwrap();
    assert_eq!(
        fields.remove("min_margin_deg"),
        Some(serde_json::json!(0.0))
    );
    assert_eq!(
        fields.remove("smallest_margin_deg"),
        Some(serde_json::json!(18.43))
    );
    // From before plans had a budget: a greedy plan claims no optimum and no bound.
    assert_eq!(fields.remove("optimal"), Some(serde_json::json!(false)));
    assert_eq!(fields.remove("lower_bound"), Some(serde_json::json!(0)));
    assert_eq!(written, original);
    assert_eq!(Plan::from_json(&text).unwrap(), plan);
    // And it runs: the no-step branch, then CW.
    let mut exec = Executor::new(plan).unwrap();
    let Step::Push(push) = exec.observe(&Reading::no_step()).unwrap() else {
        panic!("the no-step branch pushes again")
    };
    assert_eq!((push.rotate_ccw_deg, push.margin_deg), (45.0, 18.43));
    let step = exec
        .observe(&Reading::direction(Rotation::Cw).with_force_n(1.0))
        .unwrap();
    assert!(matches!(step, Step::Done { state: 0, ref states, .. } if states == &[0, 2]));
    // The typed names print as in the file.
    assert_eq!(
        (
            Algorithm::Greedy.to_string(),
            GoalKind::SymmetryClass.to_string(),
            SensorKind::Force.to_string()
        ),
        ("greedy".into(), "symmetry-class".into(), "force".into())
    );
    assert_eq!("greedy".parse::<Algorithm>(), Ok(Algorithm::Greedy));
    assert_eq!("force".parse::<SensorKind>(), Ok(SensorKind::Force));
}
