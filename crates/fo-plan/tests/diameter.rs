//! Diameter plans of many-state parts (the irregular polygons of `tests/common` and the rough
//! discs of `parts/`): the optimal planner proves its plans within the default budget, they
//! replay in the push model, and their lengths are those of an exhaustive reference where
//! that finishes: the worst-case value of every state set reachable from the first push's
//! branches, by backward value iteration over all of them (paper §5.1), with nothing pruned
//! but actions no better than another.

mod common;

use std::collections::HashMap;

use common::{IRREGULAR, irregular};
use fo_geom::{Mechanics, Part};
use fo_plan::{Algorithm, Planner, SensorModel, StateSet, VerifyConfig, verify};

fn planner(part: &Part, delta_mm: f64) -> Planner {
    let sensor = SensorModel::diameter(delta_mm * 1e-3).expect("a tolerance");
    Planner::new(&Mechanics::new(part), sensor).expect("a planner")
}

fn library(name: &str) -> Part {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../parts")
        .join(format!("{name}.toml"));
    Part::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The branch sets of each action of `set` that is worth taking: goals left out (they need
/// no push), actions with a branch holding all of `set` dropped (L is monotone, so such an
/// action is never shorter than the set's own plan), and of two actions whose every branch
/// lies in a branch of the other only one kept.
fn actions(planner: &Planner, set: StateSet) -> Vec<Vec<StateSet>> {
    let mut reps = Vec::new();
    planner.representative_actions(set, &mut reps);
    let mut outcomes = Vec::new();
    let mut all: Vec<Vec<StateSet>> = reps
        .iter()
        .filter_map(|a| {
            planner.outcomes(a.cw, a.ccw, &mut outcomes);
            let mut branches: Vec<StateSet> = outcomes
                .iter()
                .map(|o| o.states)
                .filter(|&b| !planner.is_goal(b))
                .collect();
            branches.sort();
            branches.dedup();
            (!branches.iter().any(|&b| set.is_subset(b))).then_some(branches)
        })
        .collect();
    all.sort();
    all.dedup();
    // `b` is at least as good as `a` when each branch of `b` lies in a branch of `a`.
    let no_worse =
        |b: &[StateSet], a: &[StateSet]| b.iter().all(|&y| a.iter().any(|&x| y.is_subset(x)));
    (0..all.len())
        .filter(|&i| {
            !(0..all.len()).any(|j| {
                j != i && no_worse(&all[j], &all[i]) && (j < i || !no_worse(&all[i], &all[j]))
            })
        })
        .map(|i| all[i].clone())
        .collect()
}

/// The optimal worst-case pushes of each root (`None`: no plan), by value iteration over every
/// set reachable from them; `None` overall when there are more than `limit` such sets.
fn reference(planner: &Planner, roots: &[StateSet], limit: usize) -> Option<Vec<Option<u16>>> {
    let mut index: HashMap<StateSet, usize> = HashMap::new();
    let mut sets: Vec<StateSet> = Vec::new();
    let mut acts: Vec<Vec<Vec<usize>>> = Vec::new();
    for &r in roots {
        if !planner.is_goal(r) && !index.contains_key(&r) {
            index.insert(r, sets.len());
            sets.push(r);
        }
    }
    let mut k = 0;
    while k < sets.len() {
        if sets.len() > limit {
            return None;
        }
        let mut mine = Vec::new();
        for branches in actions(planner, sets[k]) {
            let ids = branches
                .into_iter()
                .map(|b| {
                    *index.entry(b).or_insert_with(|| {
                        sets.push(b);
                        sets.len() - 1
                    })
                })
                .collect();
            mine.push(ids);
        }
        acts.push(mine);
        k += 1;
    }
    // value[i] = d once set i has a plan of d pushes; an action with no branches left (all
    // goals) takes one push.
    let mut value = vec![u16::MAX; sets.len()];
    for d in 1..=u16::try_from(sets.len()).unwrap_or(u16::MAX) {
        let mut changed = false;
        for i in 0..sets.len() {
            if value[i] == u16::MAX && acts[i].iter().any(|a| a.iter().all(|&b| value[b] < d)) {
                value[i] = d;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    Some(
        roots
            .iter()
            .map(|r| match index.get(r) {
                None => Some(0),
                Some(&i) => (value[i] != u16::MAX).then_some(value[i]),
            })
            .collect(),
    )
}

/// The optimal plan of `part` at ±`delta_mm`: proven within the default budget, replayed in
/// the push model, and as long as the reference says where it finishes within `limit` sets.
/// Returns whether the reference finished.
fn check(name: &str, part: &Part, delta_mm: f64, limit: usize) -> bool {
    let planner = planner(part, delta_mm);
    assert!(planner.n() >= 20, "{name}: n = {}", planner.n());
    let plan = planner.plan(Algorithm::Optimal).expect("a plan");
    assert!(
        plan.optimal && plan.lower_bound == plan.length,
        "{name} ±{delta_mm} mm: {} pushes, optimum ≥ {}",
        plan.length,
        plan.lower_bound
    );
    let report = verify(&plan, &planner, &VerifyConfig::default()).expect("verifies");
    assert!(
        report.ok() && report.max_pushes <= plan.length,
        "{name} ±{delta_mm} mm: {:?}",
        report.failures
    );
    let mut first = Vec::new();
    planner.first_push_outcomes(&mut first);
    let roots: Vec<StateSet> = first.iter().map(|o| o.states).collect();
    let Some(values) = reference(&planner, &roots, limit) else {
        return false;
    };
    let worst = values
        .iter()
        .try_fold(0u16, |w, v| v.map(|v| w.max(v)))
        .expect("every branch has a plan");
    assert_eq!(plan.length, 1 + usize::from(worst), "{name} ±{delta_mm} mm");
    true
}

/// At most this many sets for the reference (its dominance test makes it quadratic in the
/// actions of each): a second or so.
const REFERENCE_SETS: usize = 5_000;

/// Every polygon has 20 or more stable states (each edge stable); every plan is proven and
/// replays, and where the reference finishes it agrees (it does at ±0.2 mm on three of them:
/// fewer states share widths there, so fewer sets are reachable).
#[test]
fn irregular_polygons_are_planned_exactly() {
    let mut compared = 0;
    for name in IRREGULAR {
        let part = irregular(name);
        for delta in [0.2, 0.3, 0.5] {
            compared += usize::from(check(name, &part, delta, REFERENCE_SETS));
        }
    }
    assert!(compared >= 3, "the reference finished {compared} times");
}

/// The rough discs at ±0.2, 0.3 and 0.5 mm (rough-disc-40 at ±0.3 mm is the longest to prove:
/// 8 pushes, a second or two; BENCHMARKS.md, "Diameter plans of many states").
#[test]
fn rough_discs_are_planned_exactly() {
    for (name, deltas) in [
        ("rough-disc-30", &[0.2, 0.3, 0.5][..]),
        ("rough-disc-40", &[0.2, 0.3, 0.5][..]),
    ] {
        let part = library(name);
        for &delta in deltas {
            check(name, &part, delta, REFERENCE_SETS);
        }
    }
}
