//! Plans for a centre of mass known only to lie in a square (issue: states that may appear):
//! the planner of the square's samples ([`Uncertainty::planner`]) orients every sample, and
//! parts whose centre of mass lies anywhere in the square, between the samples too, pushed by
//! their own push model and read with their own forces.

mod common;

use common::library;
use fo_geom::{Mechanics, Part};
use fo_plan::{
    Algorithm, Cell, Executor, Plan, PlanError, Planner, PushCommand, Reading, RunConfig,
    RunOutcome, SensorModel, Uncertainty, VerifyConfig, run_plan, verify,
};
use nalgebra::Vector2;

/// The uncertainty of the paper's testbed (§8.2) with the centre of mass within ± `mm`.
fn uncertainty(mm: f64) -> Uncertainty {
    Uncertainty {
        friction: Some([0.30, 0.44]),
        center_of_mass_mm: mm,
        force_noise_n: 0.02,
        ..Uncertainty::default()
    }
}

fn force() -> SensorModel {
    SensorModel::Force { tolerance: 0.2 }
}

/// The shipped part of that name.
fn shipped(name: &str) -> Part {
    library()
        .into_iter()
        .find(|p| p.name() == name)
        .unwrap_or_else(|| panic!("parts/ has no {name}"))
}

/// `part` with its centre of mass moved by `offset_mm`.
fn moved(part: &Part, offset_mm: [f64; 2]) -> Part {
    let mut spec = part.to_spec();
    spec.center_of_mass_m =
        Some(part.center_of_mass() + Vector2::new(offset_mm[0], offset_mm[1]) * 1e-3);
    Part::new(spec).expect("inside the hull")
}

/// A cell carrying the part with its centre of mass somewhere in the set: it pushes with that
/// part's own push model and reads its direction and its ideal force at friction `mu`, and
/// reports states as the plan's ids of the same stable angle ψ.
struct Elsewhere<'a> {
    mechanics: &'a Mechanics,
    plan: &'a Plan,
    mu_scale: f64,
    facing_rad: f64,
    /// The true ψ after each push (rad).
    psi: Vec<f64>,
}

impl Cell for Elsewhere<'_> {
    type Failure = fo_geom::GeomError;

    fn push(&mut self, command: &PushCommand) -> Result<Reading, fo_geom::GeomError> {
        let model = self.mechanics.push_model();
        let out = model.push(fo_geom::angle::wrap_2pi(
            self.facing_rad - command.rotate_ccw_deg.to_radians(),
        ))?;
        let psi = model.state(out.state)?.psi_rad;
        self.facing_rad = psi;
        self.psi.push(psi);
        let forces = self.mechanics.ideal_forces()?;
        Ok(Reading {
            direction: out.direction,
            force_n: out
                .direction
                .map(|d| forces[out.state].for_direction(d) * self.mu_scale),
            width_mm: None,
        })
    }
}

impl Elsewhere<'_> {
    /// Whether the plan's goal states include the stable angle the part truly lies on.
    fn in_goal(&self, states: &[usize]) -> bool {
        let Some(&psi) = self.psi.last() else {
            return false;
        };
        states.iter().any(|&s| {
            self.plan
                .psi_deg(s)
                .is_some_and(|p| fo_geom::angle::circular_distance(p.to_radians(), psi) < 1e-9)
        })
    }
}

/// Runs `plan` on the part with its centre of mass at `offset_mm`, from `starts` facing
/// angles and friction scales 0.30/0.37 and 0.44/0.37: the runs that do not end in the goal.
fn misses(part: &Part, plan: &Plan, offset_mm: [f64; 2], starts: usize) -> Vec<String> {
    let m = Mechanics::new(&moved(part, offset_mm));
    let exec = Executor::new(plan.clone()).expect("plan");
    let mut out = Vec::new();
    for k in 0..starts {
        for mu_scale in [0.30 / 0.37, 1.0, 0.44 / 0.37] {
            let facing = std::f64::consts::TAU * (k as f64 + 0.31) / starts as f64;
            let mut cell = Elsewhere {
                mechanics: &m,
                plan,
                mu_scale,
                facing_rad: facing,
                psi: Vec::new(),
            };
            let run = run_plan(&mut exec.clone(), &mut cell, None, &RunConfig::default());
            let ok = match &run.outcome {
                RunOutcome::Done { states, .. } => cell.in_goal(states),
                _ => false,
            };
            if !ok {
                out.push(format!(
                    "offset {offset_mm:?} mm, from {:.2}°, μ × {mu_scale:.3}: {:?}",
                    facing.to_degrees(),
                    run.outcome
                ));
            }
        }
    }
    out
}

/// Offsets inside the square of half-side `mm` that are not samples: a grid of 6 × 6.
fn between_samples(mm: f64) -> Vec<[f64; 2]> {
    let at = |k: i32| mm * (f64::from(k) - 2.5) / 2.5 * 0.93;
    (0..6)
        .flat_map(|i| (0..6).map(move |j| [at(i), at(j)]))
        .collect()
}

/// Every plan node's states are closed over stable angles: with one variant's state on an
/// edge, every variant's on that edge (the part is one part; where it lies is an edge).
fn assert_closed(plan: &Plan, what: &str) {
    fn walk(node: &fo_plan::Node, plan: &Plan, what: &str) {
        let states = node.states();
        for &s in states {
            let psi = plan.psi_deg(s).expect("state");
            for other in &plan.states {
                if (other.psi_deg - psi).abs() < 1e-9 {
                    assert!(
                        states.contains(&other.id),
                        "{what}: {states:?} has {s}, not {}",
                        other.id
                    );
                }
            }
        }
        if let fo_plan::Node::Push(p) = node {
            for b in &p.branches {
                walk(&b.node, plan, what);
            }
        }
    }
    walk(&plan.root, plan, what);
}

#[test]
fn every_centre_of_mass_in_the_square_is_oriented() {
    let mut planned = 0;
    for part in library() {
        let mechanics = Mechanics::new(&part);
        for mm in [1.0, 2.0, 3.0] {
            let what = format!("{} ±{mm} mm", part.name());
            let planner = match uncertainty(mm).planner(&mechanics, force(), "u") {
                Ok((planner, _)) => planner,
                // The rough discs' samples have more than 64 states; a square leaving a
                // triangle's hull is refused.
                Err(PlanError::TooManyVariantStates { .. } | PlanError::BadUncertainty { .. }) => {
                    continue;
                }
                Err(e) => panic!("{what}: {e}"),
            };
            assert!(planner.is_variants(), "{what}");
            let plan = match planner.plan(Algorithm::Optimal) {
                Ok(plan) => plan,
                // Proven: no plan holds for every centre of mass (the near-square block and
                // the U-channel past ±2 mm); at ±1 mm every part has one.
                Err(PlanError::NoPlan { .. }) if mm > 1.0 => continue,
                Err(e) => panic!("{what}: {e}"),
            };
            planned += 1;
            assert_eq!(plan.centres_of_mass.len(), planner.parts().len(), "{what}");
            assert_closed(&plan, &what);
            // Each sample replayed alone ...
            let report = verify(&plan, &planner, &VerifyConfig { samples: 180 }).expect("verify");
            assert!(
                report.ok(),
                "{what}: {:?}",
                &report.failures[..report.failures.len().min(3)]
            );
            // ... and centres of mass between them, at the friction range's ends.
            let missed: Vec<String> = between_samples(mm)
                .into_iter()
                .flat_map(|off| misses(&part, &plan, off, 24))
                .collect();
            assert!(
                missed.is_empty(),
                "{what}: {} runs, first {:?}",
                missed.len(),
                missed.first()
            );
        }
    }
    assert!(planned >= 50, "{planned} plans");
}

/// On the L-bracket a centre of mass 2 mm off makes a short edge stable. The earlier way, one
/// part's states with the square's range shift as a margin, does not know that state and
/// misses runs at centres of mass between the samples; the plan of the samples misses none.
#[test]
fn a_state_that_may_appear_is_planned_for() {
    let part = shipped("l-bracket");
    let mechanics = Mechanics::new(&part);
    let u = uncertainty(2.0);
    let (planner, report) = u.planner(&mechanics, force(), "u").expect("planner");
    assert!(!report.new_states_at_mm.is_empty(), "{report:?}");
    assert!(
        planner.n() > 9 * mechanics.push_model().n(),
        "the new state is planned for"
    );
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    let (intervals, _) = u.intervals(&mechanics, "u").expect("intervals");
    let one_part = Planner::new(&mechanics, force())
        .and_then(|p| p.with_force_intervals(intervals))
        .and_then(|p| p.with_min_margin_rad(report.range_shift_rad))
        .and_then(|p| p.plan(Algorithm::Optimal))
        .expect("one part's plan");
    let count = |plan: &Plan| -> usize {
        between_samples(2.0)
            .into_iter()
            .map(|off| misses(&part, plan, off, 24).len())
            .sum()
    };
    assert!(
        count(&one_part) > 0,
        "the one-part plan orients every centre of mass"
    );
    assert_eq!(count(&plan), 0);
}

#[test]
fn a_plan_of_centres_of_mass_round_trips_and_tampering_is_refused() {
    let part = shipped("hammer");
    let mechanics = Mechanics::new(&part);
    let (planner, _) = uncertainty(1.0)
        .planner(&mechanics, force(), "u")
        .expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    // The plan names the part itself, so it re-plans and replays with the planner.
    assert_eq!(plan.part.hash, part.content_hash());
    assert!(plan.parts.is_empty() && !plan.is_multi_part());
    assert_eq!(plan.centres_of_mass[0].offset_mm, [0.0, 0.0]);
    let json = serde_json::to_string(&plan).expect("json");
    let back: Plan = serde_json::from_str(&json).expect("parse");
    assert_eq!(back, plan);
    back.check().expect("check");
    let tampered = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
        edit(&mut v);
        let p: Plan = serde_json::from_value(v).expect("still a plan file");
        p.check()
    };
    for edit in [
        &(|v: &mut serde_json::Value| v["centres_of_mass"][0]["offset_mm"][0] = 1.0.into())
            as &dyn Fn(&mut serde_json::Value),
        &|v| v["states"][5]["variant"] = 0.into(),
        &|v| v["centres_of_mass"][1]["first_state"] = 3.into(),
        &|v| {
            let first = v["centres_of_mass"][0].clone();
            v["centres_of_mass"] = serde_json::Value::Array(vec![first]);
        },
        &|v| v["states"][0]["part"] = 0.into(),
        &|v| v["centres_of_mass"][2]["offset_mm"] = v["centres_of_mass"][1]["offset_mm"].clone(),
        &|v| v["centres_of_mass"][8]["n"] = u64::MAX.into(),
    ] {
        assert!(matches!(tampered(edit), Err(PlanError::BadPlan(_))));
    }
    // A plan made without the centre-of-mass range is another plan of the same part.
    let nominal = Planner::new(&mechanics, force()).expect("planner");
    assert!(
        nominal
            .plan(Algorithm::Optimal)
            .expect("plan")
            .centres_of_mass
            .is_empty()
    );
}

#[test]
fn variants_that_are_not_one_part_moved_are_refused() {
    let part = shipped("hammer");
    let m = Mechanics::new(&part);
    let moved = Mechanics::new(&moved(&part, [1.0, 0.0]));
    let t = Mechanics::new(&shipped("t-bar"));
    let bad = |variants: &[(&Mechanics, [f64; 2])]| match Planner::for_variants(variants, force()) {
        Err(PlanError::BadVariants { variant, .. }) => variant,
        other => panic!("{other:?}"),
    };
    assert_eq!(bad(&[(&m, [0.0, 0.0])]), 1);
    assert_eq!(bad(&[(&moved, [1.0, 0.0]), (&m, [0.0, 0.0])]), 0);
    assert_eq!(bad(&[(&m, [0.0, 0.0]), (&t, [1.0, 0.0])]), 1);
    assert!(Planner::for_variants(&[(&m, [0.0, 0.0]), (&moved, [1.0, 0.0])], force()).is_ok());
    // An offset leaving the hull (the hammer's handle is 12 mm wide).
    assert!(matches!(
        Planner::for_offsets(&m, &[[0.0, 0.0], [0.0, 40.0]], force()),
        Err(PlanError::BadVariants { variant: 1, .. })
    ));
}
