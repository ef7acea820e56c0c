//! The planner's budget: past it a plan is still given, valid (replayed in the push model),
//! never longer than the greedy plan, with a lower bound that no plan beats; an expansion
//! limit gives the same plan on every run; an unlimited budget proves the optimum.

mod common;

use fo_geom::{Mechanics, Part};
use fo_plan::{
    Algorithm, Budget, Plan, Planner, SensorKind, SensorModel, StateSet, VerifyConfig, verify,
};

fn rough_disc_40() -> Part {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../parts/rough-disc-40.toml"
    );
    Part::from_path(std::path::Path::new(path)).expect("parts/rough-disc-40.toml")
}

fn planner(part: &Part, sensor: SensorModel, budget: Budget) -> Planner {
    Planner::new(&Mechanics::new(part), sensor)
        .and_then(|p| p.with_budget(budget))
        .expect("a planner")
}

fn assert_replays(plan: &Plan, planner: &Planner, what: &str) {
    let report = verify(plan, planner, &VerifyConfig { samples: 180 }).expect("verifies");
    assert!(
        report.ok() && report.max_pushes <= plan.length,
        "{what}: {:?}",
        &report.failures[..report.failures.len().min(3)]
    );
}

/// Every budget gives a valid plan between the proven optimum and the greedy plan, with a
/// lower bound at most the optimum; the same budget of expansions gives the same plan twice.
#[test]
fn every_expansion_budget_gives_a_valid_plan_bounded_by_greedy_and_optimum() {
    let part = rough_disc_40();
    for kind in [SensorKind::None, SensorKind::Direction, SensorKind::Force] {
        let sensor = SensorModel::with_defaults(kind);
        let full = planner(&part, sensor, Budget::UNLIMITED);
        let optimum = full.plan(Algorithm::Optimal).expect("an optimal plan");
        assert!(optimum.optimal && optimum.lower_bound == optimum.length);
        let greedy = full.plan(Algorithm::Greedy).expect("a greedy plan");
        assert!(greedy.lower_bound <= optimum.length, "{kind}");
        let mut unproven = 0;
        for limit in [0, 1, 3, 10, 30, 100, 300, 1000] {
            let p = planner(&part, sensor, Budget::expansions(limit));
            let plan = p
                .plan(Algorithm::Optimal)
                .expect("a plan within any budget");
            let what = format!("{kind}, {limit} expansions");
            plan.check().expect("a consistent plan");
            assert_replays(&plan, &p, &what);
            assert!(plan.length <= greedy.length, "{what}");
            assert!(plan.length >= optimum.length, "{what}");
            assert!(plan.lower_bound <= optimum.length, "{what}");
            assert_eq!(plan.optimal, plan.lower_bound == plan.length, "{what}");
            if !plan.optimal {
                unproven += 1;
            }
            assert_eq!(
                p.plan(Algorithm::Optimal).as_ref(),
                Ok(&plan),
                "{what}: twice"
            );
        }
        assert!(unproven > 0, "{kind}: some budget should be too small");
    }
}

/// No budget at all (0 expansions, 0 s) gives the greedy plan with the bounds that need no
/// search; the blind search, whose plans are sequences, runs out as well.
#[test]
fn a_spent_budget_gives_the_greedy_plan() {
    let part = rough_disc_40();
    for kind in [SensorKind::None, SensorKind::Direction] {
        let sensor = SensorModel::with_defaults(kind);
        let greedy = planner(&part, sensor, Budget::UNLIMITED)
            .plan(Algorithm::Greedy)
            .expect("a greedy plan");
        for budget in [Budget::expansions(0), Budget::seconds(0.0)] {
            let p = planner(&part, sensor, budget);
            let plan = p.plan(Algorithm::Optimal).expect("a plan");
            assert!(!plan.optimal, "{kind} {budget:?}");
            assert!(plan.lower_bound >= 1 && plan.lower_bound < plan.length);
            assert_eq!(plan.length, greedy.length, "{kind} {budget:?}");
            assert_replays(&plan, &p, &format!("{kind} {budget:?}"));
        }
    }
}

/// Re-planning from a subset keeps to the budget as well, and a time limit ends the search
/// (a generous bound: the greedy plan and the tables take milliseconds).
#[test]
fn plans_from_subsets_and_time_limits() {
    let part = rough_disc_40();
    let sensor = SensorModel::Direction;
    let p = planner(&part, sensor, Budget::expansions(5));
    let full = planner(&part, sensor, Budget::UNLIMITED);
    let subset = StateSet::from_ids((0..p.n()).step_by(2));
    let sub = p.plan_from(subset, Algorithm::Optimal).expect("a plan");
    let best = full.plan_from(subset, Algorithm::Optimal).expect("a plan");
    assert!(best.optimal);
    assert!(sub.lower_bound <= best.length && best.length <= sub.length);
    assert_replays(&sub, &p, "from a subset");
    let quick = planner(&part, sensor, Budget::seconds(0.05));
    let t = std::time::Instant::now();
    let plan = quick.plan(Algorithm::Optimal).expect("a plan");
    assert!(
        t.elapsed() < std::time::Duration::from_secs(20),
        "{:?}",
        t.elapsed()
    );
    let optimum = full.plan(Algorithm::Optimal).expect("a plan");
    assert!(plan.lower_bound <= optimum.length && optimum.length <= plan.length);
    assert_replays(&plan, &quick, "within 50 ms");
}

#[test]
fn bad_budgets_are_refused() {
    let part = rough_disc_40();
    for bad in [-0.5, f64::NAN, f64::INFINITY] {
        let p = Planner::new(&Mechanics::new(&part), SensorModel::Direction).expect("a planner");
        assert!(matches!(
            p.with_budget(Budget::seconds(bad)),
            Err(fo_plan::PlanError::BadTimeLimit { .. })
        ));
    }
}

/// Plan files without the two fields (written before plans had a budget) load as optimal
/// when the optimal planner made them; a lower bound above the length, or `optimal` that
/// does not match it, is refused.
#[test]
fn plan_files_state_their_bound_consistently() {
    let part = rough_disc_40();
    let p = planner(&part, SensorModel::Direction, Budget::expansions(3));
    let plan = p.plan(Algorithm::Optimal).expect("a plan");
    assert!(!plan.optimal);
    let json = plan.to_json().expect("json");
    assert_eq!(Plan::from_json(&json).as_ref(), Ok(&plan));
    let mut value: serde_json::Value = serde_json::from_str(&json).expect("json");
    let object = value.as_object_mut().expect("an object");
    object.remove("optimal");
    object.remove("lower_bound");
    let old = Plan::from_json(&value.to_string()).expect("an old file loads");
    assert!(old.optimal && old.lower_bound == old.length);
    for (optimal, lower_bound) in [(false, plan.length + 1), (true, 1), (false, plan.length)] {
        let mut bad = plan.clone();
        bad.optimal = optimal;
        bad.lower_bound = lower_bound;
        assert!(bad.check().is_err(), "{optimal} {lower_bound}");
    }
}

/// A sensor that barely tells states apart (the rough disc's widths span 0.8 mm, and a ±0.35 mm
/// reading leaves 26 to 29 of its 32 states in every group): where the budget runs out, the
/// plan is never longer than the first push and the blind plan, which ignores the readings.
#[test]
fn a_plan_the_budget_cuts_short_is_never_longer_than_the_blind_plan() {
    let part = rough_disc_40();
    let blind = planner(&part, SensorModel::None, Budget::default())
        .plan(Algorithm::Optimal)
        .expect("blind plan");
    assert!(blind.optimal);
    for delta_mm in [0.3, 0.35] {
        let p = planner(
            &part,
            SensorModel::Diameter {
                delta_m: delta_mm * 1e-3,
            },
            Budget::expansions(200),
        );
        let plan = p.plan(Algorithm::Optimal).expect("plan");
        let greedy = p.plan(Algorithm::Greedy).expect("greedy plan");
        assert!(!plan.optimal, "±{delta_mm} mm");
        assert!(
            plan.length <= blind.length + 1 && plan.length <= greedy.length,
            "±{delta_mm} mm: {} pushes, blind {}, greedy {}",
            plan.length,
            blind.length,
            greedy.length
        );
        assert_replays(&plan, &p, &format!("±{delta_mm} mm"));
    }
}

/// Where readings tell few states apart the greedy plan is far from optimal (the rough disc
/// at ±0.3 mm: the greedy plan takes 19 pushes, the blind one 20): between rounds of
/// iterative deepening the search looks for a plan one push shorter than the best known, so a
/// budget that cannot prove the optimum still gives a plan far shorter than both, replayed,
/// the same on every run; a larger one proves it.
#[test]
fn a_budget_too_small_to_prove_the_optimum_gives_the_shortest_plan_found() {
    let part = rough_disc_40();
    let sensor = SensorModel::Diameter { delta_m: 0.3e-3 };
    let greedy = planner(&part, sensor, Budget::UNLIMITED)
        .plan(Algorithm::Greedy)
        .expect("greedy plan");
    let blind = planner(&part, SensorModel::None, Budget::default())
        .plan(Algorithm::Optimal)
        .expect("blind plan");
    let p = planner(&part, sensor, Budget::expansions(12_000));
    let plan = p.plan(Algorithm::Optimal).expect("a plan");
    assert!(
        2 * plan.length <= greedy.length.min(blind.length),
        "{} pushes, greedy {}, blind {}",
        plan.length,
        greedy.length,
        blind.length
    );
    assert!(plan.lower_bound <= plan.length);
    assert_eq!(plan.optimal, plan.lower_bound == plan.length);
    assert_replays(&plan, &p, "±0.3 mm within 12 000 expansions");
    let again = p.plan(Algorithm::Optimal).expect("a plan");
    assert_eq!(again.to_json().ok(), plan.to_json().ok());
    let large = planner(&part, sensor, Budget::expansions(200_000));
    let best = large.plan(Algorithm::Optimal).expect("a plan");
    assert!(best.optimal && best.lower_bound == best.length);
    assert!(plan.lower_bound <= best.length && best.length <= plan.length);
    assert_replays(&best, &large, "±0.3 mm, proven");
}

/// Plans cut short on many-state parts the rounds were not tuned on (the irregular 24- and
/// 40-gons, whose widths a diameter sensor barely tells apart): every one replays, within the
/// greedy plan's length and above its own lower bound.
#[test]
fn plans_cut_short_on_irregular_polygons_replay() {
    for name in common::IRREGULAR {
        let part = common::irregular(name);
        for delta_mm in [0.25, 0.4] {
            let sensor = SensorModel::Diameter {
                delta_m: delta_mm * 1e-3,
            };
            let greedy = planner(&part, sensor, Budget::UNLIMITED)
                .plan(Algorithm::Greedy)
                .expect("a greedy plan");
            for limit in [1, 50, 400] {
                let p = planner(&part, sensor, Budget::expansions(limit));
                let plan = p
                    .plan(Algorithm::Optimal)
                    .expect("a plan within any budget");
                let what = format!("{name} ±{delta_mm} mm, {limit} expansions");
                plan.check().expect("a consistent plan");
                assert!(plan.length <= greedy.length, "{what}");
                assert!(plan.lower_bound <= plan.length, "{what}");
                assert_replays(&plan, &p, &what);
            }
        }
    }
}
