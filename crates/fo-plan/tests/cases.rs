//! Hand-checked small cases: a rectangle, a square, an equilateral triangle and a three-state
//! part in the manner of the paper's Figure 2.

mod common;

use common::{l_bracket, part_mm};
use fo_plan::{Algorithm, GoalKind, Node, Planner, SensorKind, SensorModel, VerifyConfig, verify};

fn plan(part: &fo_geom::Part, sensor: SensorModel) -> fo_plan::Plan {
    let planner = Planner::new(&fo_geom::Mechanics::new(part), sensor).expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    let report = verify(&plan, &planner, &VerifyConfig::default()).expect("verify");
    assert!(report.ok(), "{:?}", report.failures);
    plan
}

/// A 40 × 20 mm rectangle: p = 2, states 0°, 90°, 180°, 270°. Sensorless: after the first push
/// any state is possible; rotating 45° sends every state to a long side (basins of the long
/// sides span ±63.4° around their normals, the short sides only ±26.6°), so two pushes orient
/// it to symmetry (the long side on the fence, one of two states), as Goldberg's algorithm does.
/// Direction readings cannot tell a state from its 180° twin, so they do no better.
#[test]
fn rectangle() {
    let part = part_mm(
        "rect",
        &[[0.0, 0.0], [40.0, 0.0], [40.0, 20.0], [0.0, 20.0]],
        None,
    )
    .unwrap();
    for kind in [SensorKind::None, SensorKind::Direction] {
        let p = plan(&part, SensorModel::with_defaults(kind));
        assert_eq!(p.goal, GoalKind::SymmetryClass);
        assert_eq!(p.length, 2, "{kind}");
        let Node::Push(root) = &p.root else { panic!() };
        assert_eq!(root.action.rotate_ccw_deg, 0.0);
    }
    // The diameter sensor reads 40 mm or 20 mm after the first push: done at once.
    let p = plan(&part, SensorModel::with_defaults(SensorKind::Diameter));
    assert_eq!(p.length, 1);
    let Node::Push(root) = &p.root else { panic!() };
    assert_eq!(root.branches.len(), 2);
    assert!(
        root.branches
            .iter()
            .all(|b| b.direction.is_none() && b.width_mm.is_some())
    );
}

/// A 25 mm square: p = 4 and all four states are equivalent, so the first push already leaves
/// one symmetry class: one push, whatever the sensor.
#[test]
fn square() {
    let part = part_mm(
        "sq",
        &[[0.0, 0.0], [25.0, 0.0], [25.0, 25.0], [0.0, 25.0]],
        None,
    )
    .unwrap();
    for kind in SensorKind::ALL {
        let p = plan(&part, SensorModel::with_defaults(kind));
        assert_eq!(p.length, 1, "{kind}");
        assert_eq!(p.goal, GoalKind::SymmetryClass);
    }
}

/// An equilateral triangle: p = 3, every state equivalent: oriented to symmetry by the first
/// push (its readings are the same for all three states by symmetry).
#[test]
fn equilateral_triangle() {
    let h = 30.0 * 3f64.sqrt() / 2.0;
    let part = part_mm("tri", &[[0.0, 0.0], [30.0, 0.0], [15.0, h]], None).unwrap();
    for kind in SensorKind::ALL {
        let p = plan(&part, SensorModel::with_defaults(kind));
        assert_eq!(p.length, 1, "{kind}");
        assert_eq!(p.goal, GoalKind::SymmetryClass);
        assert_eq!(p.root.states().len(), 3);
    }
}

/// A scalene acute triangle: three stable states (every edge's foot point from the centroid is
/// inside it), no symmetry. Its stable angles are at least 100° apart while no half-basin is
/// wider than 90°, so no push lands two states on one state with the same direction: with
/// directions only, a push splits the possible states into at most two sets without merging.
/// After the first push all three are possible, so two more pushes are needed — 3 in all, the
/// bound n/p of Theorem 6.1. With forces (tolerance 5 %), the first push's force intervals
/// overlap for some pair (checked below), so the first push cannot always tell the state, but
/// a second push can: 2 pushes when the first rotates, as in the paper's Figure 2.
#[test]
fn three_state_part_direction_needs_three_force_two() {
    let part = part_mm("scalene", &[[0.0, 0.0], [40.0, 0.0], [17.0, 30.0]], None).unwrap();
    let model = fo_geom::PushModel::new(&part);
    assert_eq!((model.n(), model.period_count()), (3, 1));
    let s = model.states();
    for i in 0..3 {
        let gap = fo_geom::angle::wrap_2pi(s[(i + 1) % 3].psi_rad - s[i].psi_rad).to_degrees();
        assert!(gap >= 100.0, "gap {gap}");
        assert!((s[i].psi_rad - s[i].basin.lo_rad).to_degrees() < 90.0);
        assert!((s[i].basin.hi_rad - s[i].psi_rad).to_degrees() < 90.0);
    }
    let direction = plan(&part, SensorModel::Direction);
    assert_eq!((direction.length, direction.goal), (3, GoalKind::State));

    let tol = 0.05;
    let surface =
        fo_geom::LimitSurface::new(&part, &fo_geom::LimitSurfaceConfig::default()).unwrap();
    let forces = surface.ideal_forces(&model).unwrap();
    let overlap =
        |a: f64, b: f64| a * (1.0 - tol) <= b * (1.0 + tol) && b * (1.0 - tol) <= a * (1.0 + tol);
    let some_overlap = [fo_geom::Rotation::Cw, fo_geom::Rotation::Ccw]
        .iter()
        .any(|&d| {
            (0..3).any(|i| {
                (0..3).any(|j| {
                    i != j && overlap(forces[i].for_direction(d), forces[j].for_direction(d))
                })
            })
        });
    let force = plan(&part, SensorModel::force(tol).unwrap());
    assert!(some_overlap, "the first push can leave two states possible");
    assert_eq!(force.length_if_first_push_rotates, 2);
    assert!(force.length <= 3);
    assert!(force.length_if_first_push_rotates < direction.length);
}

/// The benchmark parts have the state counts the speed targets name.
#[test]
fn benchmark_parts() {
    let forty = common::irregular_40();
    assert_eq!(forty.hull().len(), 40);
    let model = fo_geom::PushModel::new(&common::sixty_four());
    assert_eq!((model.n(), model.period_count()), (64, 1));
}

/// Representative actions (paper §4.5) agree with fo-geom's push function: from every state of
/// the set, pushing after the action lands where the action's outcome says, with the direction
/// it says, and the action is never within the push model's tolerance of a basin boundary.
#[test]
fn representative_actions_agree_with_the_push_function() {
    let part = common::l_bracket();
    let forty = common::irregular_40();
    for part in [part, forty] {
        let planner =
            Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction).unwrap();
        let model = planner.push_model();
        let mut actions = Vec::new();
        for set in [planner.all_states(), fo_plan::StateSet::from_ids([0, 2])] {
            planner.representative_actions(set, &mut actions);
            assert!(!actions.is_empty());
            for a in &actions {
                assert!(a.margin_rad >= 0.5 * fo_plan::MIN_OVERLAP_WIDTH_RAD);
                for i in set.iter() {
                    let out = model
                        .push(model.facing_after_action(i, a.theta_rad).unwrap())
                        .unwrap();
                    let mask = match out.direction.expect("an action always rotates the part") {
                        fo_geom::Rotation::Cw => a.cw,
                        fo_geom::Rotation::Ccw => a.ccw,
                    };
                    assert!(
                        mask.contains(out.state),
                        "state {i} θ {} → {}",
                        a.theta_rad,
                        out.state
                    );
                }
                // Every target in the outcome is reached by some state of the set.
                let reached = set.iter().map(|i| {
                    model
                        .push(model.facing_after_action(i, a.theta_rad).unwrap())
                        .unwrap()
                        .state
                });
                assert_eq!(fo_plan::StateSet::from_ids(reached), a.cw | a.ccw);
            }
        }
    }
}

/// The L bracket's direction planner and its optimal plan.
fn l_bracket_direction_plan() -> (Planner, fo_plan::Plan) {
    let planner = Planner::new(
        &fo_geom::Mechanics::new(&l_bracket()),
        SensorModel::with_defaults(SensorKind::Direction),
    )
    .expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    (planner, plan)
}

/// Every done node's states widened to the whole root set: the part is still "in" each done
/// node, but the plan orients nothing, and the replay must say so; a plan claiming a
/// symmetry-class goal for a part whose goal is one state is refused outright.
#[test]
fn edited_plans_that_orient_nothing_are_refused() {
    let (planner, plan) = l_bracket_direction_plan();
    assert_eq!(plan.goal, GoalKind::State);
    let all = plan.root.states().to_vec();
    fn widen(node: &mut Node, all: &[usize]) {
        match node {
            Node::Done(d) => d.states = all.to_vec(),
            Node::Push(p) => p.branches.iter_mut().for_each(|b| widen(&mut b.node, all)),
        }
    }
    let mut widened = plan.clone();
    widen(&mut widened.root, &all);
    let report = verify(&widened, &planner, &VerifyConfig::default()).expect("replays");
    assert!(!report.ok(), "a plan that orients nothing passed");
    assert!(
        report.failures.iter().all(|f| f.contains("not one goal")),
        "{:?}",
        report.failures
    );
    let mut claimed = plan.clone();
    claimed.goal = GoalKind::SymmetryClass;
    assert!(verify(&claimed, &planner, &VerifyConfig::default()).is_err());
    assert!(
        verify(&plan, &planner, &VerifyConfig::default())
            .expect("replays")
            .ok()
    );
}

/// Hand edits that a replay alone could miss: a repeated state id, an absurd rotation, two
/// branches that read the same, a state's ψ moved.
#[test]
fn edited_plan_files_are_refused_by_their_check() {
    let (planner, plan) = l_bracket_direction_plan();
    plan.check().expect("as planned");
    let Node::Push(root) = &plan.root else {
        panic!("a push first")
    };
    assert!(root.branches.len() >= 2, "the L's first push branches");
    let mut repeated = plan.clone();
    if let Node::Push(p) = &mut repeated.root {
        let first = p.states[0];
        p.states.push(first);
    }
    let mut spun = plan.clone();
    if let Node::Push(p) = &mut spun.root {
        p.action.rotate_ccw_deg = 1e308;
    }
    let mut twin = plan.clone();
    if let Node::Push(p) = &mut twin.root {
        let (a, b) = (p.branches[0].clone(), &mut p.branches[1]);
        b.direction = a.direction;
        b.force_n = a.force_n;
        b.width_mm = a.width_mm;
    }
    for (what, edited) in [
        ("repeated id", repeated),
        ("rotation", spun),
        ("twin", twin),
    ] {
        assert!(edited.check().is_err(), "{what}");
    }
    let mut moved = plan.clone();
    moved.states[0].psi_deg += 1.0;
    assert!(verify(&moved, &planner, &VerifyConfig::default()).is_err());
}
