//! One plan for several parts (after Akella and Mason's plans for a diameter sensor): plans over
//! the union of shipped parts' states, replayed in each part's push model from every
//! orientation and every state, must end at the part on the belt and its state (or symmetry
//! class); the bad inputs get their typed errors.

mod common;

use fo_geom::{Mechanics, Part};
use fo_plan::{
    Algorithm, GoalKind, ModelCell, Node, Plan, PlanError, Planner, RunConfig, RunOutcome,
    SensorKind, SensorModel, VerifyConfig, run_plan, verify,
};
use proptest::prelude::*;

fn shipped(name: &str) -> Part {
    let path = fo_testkit::part_files()
        .into_iter()
        .find(|p| p.file_stem().is_some_and(|s| s == name))
        .unwrap_or_else(|| panic!("parts/{name} is shipped"));
    Part::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn planner_of(names: &[&str], kind: SensorKind) -> Result<Planner, PlanError> {
    let mechanics: Vec<Mechanics> = names.iter().map(|n| Mechanics::new(&shipped(n))).collect();
    let refs: Vec<&Mechanics> = mechanics.iter().collect();
    Planner::for_parts(&refs, SensorModel::with_defaults(kind))
}

/// Every done node of `node` holds states of one part only and names that part.
fn leaves_name_their_part(plan: &Plan, node: &Node) {
    match node {
        Node::Push(p) => p
            .branches
            .iter()
            .for_each(|b| leaves_name_their_part(plan, &b.node)),
        Node::Done(d) => {
            let k = d.part.expect("a multi-part leaf names its part");
            for &s in &d.states {
                assert_eq!(plan.states[s].part, Some(k), "leaf {:?}", d.states);
            }
        }
    }
}

/// Plans `names` for `kind`, checks the plan in every part's push model (verify: 720 facing
/// angles and every ψ of every part), then runs it in the model cell from every state's ψ and
/// from facings in between (3.7° + 10° steps, off every basin boundary of the shipped parts),
/// part by part: each run must end at a leaf of its own part holding
/// the state the part lies on.
fn plan_and_replay(names: &[&str], kind: SensorKind) -> Plan {
    let planner = planner_of(names, kind).expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    assert_eq!(plan.parts.len(), names.len());
    leaves_name_their_part(&plan, &plan.root);
    let report = verify(&plan, &planner, &VerifyConfig::default()).expect("verify");
    assert!(report.ok(), "{names:?} {kind}: {:?}", report.failures);
    let back = Plan::from_json(&plan.to_json().expect("json")).expect("round trip");
    assert_eq!(back, plan);
    for (k, part) in planner.parts().iter().enumerate() {
        let model = &part.push_model;
        let facings = model
            .states()
            .iter()
            .map(|s| s.psi_rad)
            .chain((0..36).map(|j| (10.0 * f64::from(j) + 3.7).to_radians()));
        for facing in facings {
            let mut cell = ModelCell::of_part(&planner, k, facing);
            let mut exec = fo_plan::Executor::new(plan.clone()).expect("executor");
            let run = run_plan(&mut exec, &mut cell, None, &RunConfig::default());
            let RunOutcome::Done { states, .. } = run.outcome else {
                panic!("{} from {facing}: {:?}", part.name, run.outcome);
            };
            let truth = cell.state().expect("pushed");
            assert!(
                states.contains(&truth),
                "{}: {states:?} ∌ {truth}",
                part.name
            );
            assert_eq!(plan.part_name_of_state(states[0]), part.name);
            assert!(part.states.ids().contains(&truth));
            assert!(run.pushes.len() <= plan.length);
        }
    }
    plan
}

/// The single-part optimal length of `name` for `kind`.
fn single_length(name: &str, kind: SensorKind) -> usize {
    let planner = planner_of(&[name], kind).expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    assert!(plan.optimal);
    plan.length
}

#[test]
fn three_parts_are_told_apart_and_oriented_by_every_sensor_that_can() {
    let names = ["hammer", "l-bracket", "t-bar"];
    for kind in [SensorKind::Force, SensorKind::Diameter] {
        let plan = plan_and_replay(&names, kind);
        // Restricted to one part's states, the plan orients that part: never shorter than
        // the part's optimal plan.
        for name in names {
            assert!(plan.length >= single_length(name, kind), "{kind} {name}");
        }
        assert_eq!(plan.states.len(), 4 + 3 + 4);
    }
    // Direction readings alone may or may not tell these parts apart; if a plan exists it must
    // replay, and if not the planner must say which parts it cannot separate.
    match planner_of(&names, SensorKind::Direction)
        .expect("planner")
        .plan(Algorithm::Optimal)
    {
        Ok(_) => {
            plan_and_replay(&names, SensorKind::Direction);
        }
        Err(PlanError::PartsInseparable { sensor, .. }) => {
            assert_eq!(sensor, SensorKind::Direction);
        }
        Err(e) => panic!("direction: {e}"),
    }
}

#[test]
fn similar_parts_are_told_apart() {
    // Two rectangles (both p = 2: each part's goal is a symmetry class) and two triangles.
    for names in [
        ["block-40x20", "block-60x15"],
        ["triangle-obtuse", "triangle-right-30x40"],
    ] {
        for kind in [SensorKind::Force, SensorKind::Diameter] {
            let plan = plan_and_replay(&names, kind);
            if names[0] == "block-40x20" {
                assert!(plan.parts.iter().all(|p| p.goal == GoalKind::SymmetryClass));
                assert_eq!(plan.goal, GoalKind::SymmetryClass);
            }
        }
    }
}

#[test]
fn symmetric_parts_end_in_their_own_symmetry_classes() {
    // p = 4, 2, 6 and 8: each part's goal is a class of its own states under its own symmetry.
    let names = ["square-25", "block-30x24", "hex-nut-m10", "octagon-spacer"];
    for kind in [
        SensorKind::Direction,
        SensorKind::Force,
        SensorKind::Diameter,
    ] {
        let plan = plan_and_replay(&names, kind);
        let planner = planner_of(&names, kind).expect("planner");
        for (p, part) in plan.parts.iter().zip(planner.parts()) {
            // The classes are those of the part alone with the same readings.
            let alone = planner_of(&[p.name.as_str()], kind).expect("planner");
            assert_eq!(p.goal, alone.goal_kind(), "{kind} {}", p.name);
            for local in 0..p.n {
                let ids: Vec<usize> = planner.goal_class(p.first_state + local).iter().collect();
                let own: Vec<usize> = alone
                    .goal_class(local)
                    .iter()
                    .map(|j| j + p.first_state)
                    .collect();
                assert_eq!(ids, own, "{kind} {} state {local}", p.name);
            }
            assert_eq!(part.states.period_count, alone.push_model().period_count());
        }
    }
}

#[test]
fn the_greedy_planner_tells_parts_apart_too() {
    let planner = planner_of(&["hammer", "l-bracket", "t-bar"], SensorKind::Force).expect("p");
    let plan = planner.plan(Algorithm::Greedy).expect("plan");
    let optimal = planner.plan(Algorithm::Optimal).expect("plan");
    assert!(plan.length >= optimal.length);
    let report = verify(&plan, &planner, &VerifyConfig::default()).expect("verify");
    assert!(report.ok(), "{:?}", report.failures);
}

#[test]
fn bad_inputs_have_typed_errors() {
    // 32 + 23 + 6 + 8 = 69 states.
    let many = [
        "rough-disc-40",
        "rough-disc-30",
        "hex-nut-m10",
        "octagon-spacer",
    ];
    match planner_of(&many, SensorKind::Force) {
        Err(PlanError::TooManyStates { states }) => assert_eq!(states, vec![32, 23, 6, 8]),
        other => panic!("{other:?}"),
    }
    match planner_of(&["hammer", "t-bar", "hammer"], SensorKind::Force) {
        Err(PlanError::DuplicatePartName {
            name,
            first,
            second,
        }) => assert_eq!((name.as_str(), first, second), ("hammer", 1, 3)),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        planner_of(&["hammer", "t-bar"], SensorKind::None),
        Err(PlanError::PartsNeedReadings(SensorKind::None))
    ));
    // The same outline, mass and friction under two names: no reading tells them apart.
    let hammer = shipped("hammer");
    let mut spec = hammer.to_spec();
    spec.name = "hammer-copy".into();
    let copy = Part::new(spec).expect("part");
    let (a, b) = (Mechanics::new(&hammer), Mechanics::new(&copy));
    for kind in [
        SensorKind::Direction,
        SensorKind::Force,
        SensorKind::Diameter,
    ] {
        let planner = Planner::for_parts(&[&a, &b], SensorModel::with_defaults(kind)).expect("p");
        match planner.plan(Algorithm::Optimal) {
            Err(PlanError::PartsInseparable { first, second, .. }) => {
                assert_eq!((first.as_str(), second.as_str()), ("hammer", "hammer-copy"));
            }
            other => panic!("{kind}: {other:?}"),
        }
    }
    // Force intervals are one part's.
    let planner = planner_of(&["hammer", "t-bar"], SensorKind::Force).expect("planner");
    assert!(matches!(
        planner.with_force_intervals(fo_plan::ForceIntervals::default()),
        Err(PlanError::NotForSeveralParts { .. })
    ));
}

#[test]
fn a_plan_is_refused_with_other_parts() {
    let planner = planner_of(&["hammer", "l-bracket"], SensorKind::Force).expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    assert_eq!(plan.part.name, "hammer + l-bracket");
    for other in [
        planner_of(&["l-bracket", "hammer"], SensorKind::Force),
        planner_of(&["hammer", "t-bar"], SensorKind::Force),
        planner_of(&["hammer"], SensorKind::Force),
    ] {
        let other = other.expect("planner");
        assert!(matches!(
            verify(&plan, &other, &VerifyConfig::default()),
            Err(PlanError::WrongPart { .. })
        ));
    }
    // A file whose parts do not fit its states or its `part` is refused when loaded.
    let json = plan.to_json().expect("json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("json");
    let tamper = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = value.clone();
        f(&mut v);
        Plan::from_json(&v.to_string())
    };
    assert!(tamper(&|_| {}).is_ok());
    assert!(matches!(
        tamper(&|v| v["parts"][1]["name"] = "hammer".into()),
        Err(PlanError::BadPlan(_))
    ));
    assert!(matches!(
        tamper(&|v| v["parts"][0]["hash"] = "0000000000000000".into()),
        Err(PlanError::BadPlan(_))
    ));
    assert!(matches!(
        tamper(&|v| v["states"][0]["part"] = 1.into()),
        Err(PlanError::BadPlan(_))
    ));
    assert!(matches!(
        tamper(&|v| v["parts"][1]["first_state"] = 3.into()),
        Err(PlanError::BadPlan(_))
    ));
    assert!(matches!(
        tamper(&|v| v["goal"] = "symmetry-class".into()),
        Err(PlanError::BadPlan(_))
    ));
    // A done node naming no part, or another part than its states'.
    fn first_leaf(v: &mut serde_json::Value) -> Option<&mut serde_json::Value> {
        if v.get("done").is_some() {
            return Some(v);
        }
        v.get_mut("branches")?
            .as_array_mut()?
            .iter_mut()
            .find_map(|b| first_leaf(&mut b["node"]))
    }
    for no_part in [true, false] {
        let edited = tamper(&|v| {
            let leaf = first_leaf(&mut v["root"]).expect("a leaf");
            let k = leaf["part"].as_u64().expect("a part");
            leaf["part"] = if no_part {
                serde_json::Value::Null
            } else {
                (1 - k).into()
            };
        });
        assert!(matches!(edited, Err(PlanError::BadPlan(_))), "{no_part}");
    }
    let single = planner_of(&["hammer"], SensorKind::Force)
        .expect("planner")
        .plan(Algorithm::Optimal)
        .expect("plan");
    assert!(single.parts.is_empty() && single.states.iter().all(|s| s.part.is_none()));
    assert!(!single.to_json().expect("json").contains("\"part\": 0"));
}

/// Two random parts (convex and star-shaped outlines), force or diameter readings: either the
/// planner says which parts it cannot tell apart, or — where every pair of states of different
/// parts is told apart — it finds a plan (pairwise separation suffices, see
/// `Model::inseparable_parts`), which replays in both parts' push models, is no shorter than
/// identification alone nor than either part's own plan, and no longer than the greedy plan.
fn two_parts(a: &[[f64; 2]], b: &[[f64; 2]], diameter: bool) -> Result<(), TestCaseError> {
    let fail = |e: PlanError| TestCaseError::fail(e.to_string());
    let (Ok(pa), Ok(pb)) = (common::part_mm("a", a, None), common::part_mm("b", b, None)) else {
        return Ok(()); // degenerate outlines are fo-geom's to refuse
    };
    let (ma, mb) = (Mechanics::new(&pa), Mechanics::new(&pb));
    let sensor = if diameter {
        SensorModel::with_defaults(SensorKind::Diameter)
    } else {
        SensorModel::with_defaults(SensorKind::Force)
    };
    if ma.ideal_forces().is_err() || mb.ideal_forces().is_err() {
        return Ok(());
    }
    let planner = match Planner::for_parts(&[&ma, &mb], sensor) {
        Ok(p) => p,
        Err(PlanError::TooManyStates { .. }) => return Ok(()),
        Err(e) => return Err(fail(e)),
    };
    let plan = match planner.plan(Algorithm::Optimal) {
        Ok(plan) => plan,
        Err(PlanError::PartsInseparable { .. }) => return Ok(()),
        Err(e) => return Err(fail(e)),
    };
    let report = verify(&plan, &planner, &VerifyConfig { samples: 180 }).map_err(fail)?;
    prop_assert!(report.ok(), "{:?}", report.failures);
    let id = planner.identification(Algorithm::Optimal).map_err(fail)?;
    prop_assert!(plan.length >= id.length);
    for m in [&ma, &mb] {
        let own = Planner::new(m, sensor)
            .and_then(|p| p.plan(Algorithm::Optimal))
            .map_err(fail)?;
        prop_assert!(!own.optimal || plan.length >= own.length);
    }
    let greedy = planner.plan(Algorithm::Greedy).map_err(fail)?;
    prop_assert!(!plan.optimal || greedy.length >= plan.length);
    Ok(())
}

proptest! {
    #![proptest_config(common::config(24, 0x5eed_0a11))]
    #[test]
    fn two_random_parts_are_told_apart_where_any_plan_can(
        a in common::outline(false),
        b in common::outline(true),
        diameter in any::<bool>(),
    ) {
        two_parts(&a, &b, diameter)?;
    }
}
