//! Optimal plan lengths against a plain reference search: depth-bounded AND/OR over every
//! representative action with nothing pruned but goals (paper §5.1), memoised on (set,
//! depth). The planner's bounds and tables must never change a length, only the time; with a
//! minimum margin the reference takes the representative actions of at least that margin, and
//! finds no plan exactly where the planner reports none.

mod common;

use std::collections::HashMap;
use std::f64::consts::TAU;

use common::{config, hash01, outline, part_mm, polygon};
use fo_plan::{Algorithm, PlanError, Planner, SensorKind, SensorModel, StateSet};
use proptest::prelude::*;

/// The reference: whether `set` reaches a goal within `depth` pushes whatever is read.
struct Reference<'a> {
    planner: &'a Planner,
    memo: HashMap<(StateSet, usize), bool>,
}

impl Reference<'_> {
    fn solvable(&mut self, set: StateSet, depth: usize) -> bool {
        if self.planner.is_goal(set) {
            return true;
        }
        if depth == 0 {
            return false;
        }
        if let Some(&known) = self.memo.get(&(set, depth)) {
            return known;
        }
        let mut actions = Vec::new();
        self.planner.representative_actions(set, &mut actions);
        let mut outcomes = Vec::new();
        let found = actions.iter().any(|a| {
            self.planner.outcomes(a.cw, a.ccw, &mut outcomes);
            let branches: Vec<StateSet> = outcomes.iter().map(|o| o.states).collect();
            branches.iter().all(|&b| self.solvable(b, depth - 1))
        });
        self.memo.insert((set, depth), found);
        found
    }

    /// The optimal number of pushes of `set`, searching up to `cap`.
    fn value(&mut self, set: StateSet, cap: usize) -> Option<usize> {
        (0..=cap).find(|&d| self.solvable(set, d))
    }
}

/// Plan lengths of every sensor model against the reference, from unknown orientation (the
/// first push and its branches) and from a few state subsets, with every action's margin at
/// least `margin_rad`.
fn compare(part: &fo_geom::Part, margin_rad: f64) -> Result<(), TestCaseError> {
    let n = fo_geom::PushModel::new(part).n();
    for kind in SensorKind::ALL {
        let sensor = match kind {
            // A tight tolerance, so that forces split states.
            SensorKind::Force => match SensorModel::force(0.02) {
                Ok(s) => s,
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            },
            other => SensorModel::with_defaults(other),
        };
        let Ok(planner) = Planner::new(&fo_geom::Mechanics::new(part), sensor) else {
            continue; // no limit surface for this random part
        };
        let planner = planner
            .with_min_margin_rad(margin_rad)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut reference = Reference {
            planner: &planner,
            memo: HashMap::new(),
        };
        let cap = 2 * n + 2;
        let mut first = Vec::new();
        planner.first_push_outcomes(&mut first);
        let worst = first
            .iter()
            .map(|o| reference.value(o.states, cap))
            .try_fold(0, |w, v| v.map(|v| w.max(v)));
        match (planner.plan(Algorithm::Optimal), worst) {
            (Ok(plan), Some(worst)) => {
                prop_assert_eq!(plan.length, 1 + worst, "{}: n = {}", kind, n);
            }
            (Err(PlanError::NoPlanWithinMargin { .. }), None) if margin_rad > 0.0 => {}
            (plan, worst) => {
                return Err(TestCaseError::fail(format!(
                    "{kind} at {margin_rad} rad: planner {:?}, reference {worst:?}",
                    plan.map(|p| p.length)
                )));
            }
        }
        for k in 0..4u64 {
            let subset = StateSet(
                (0..n)
                    .filter(|&j| hash01(j, k + 17) < 0.5)
                    .fold(0u64, |acc, j| acc | 1 << j),
            );
            if subset.is_empty() {
                continue;
            }
            let sub = match planner.plan_from(subset, Algorithm::Optimal) {
                Ok(sub) => Some(sub.length),
                Err(PlanError::NoPlanWithinMargin { .. }) if margin_rad > 0.0 => None,
                Err(e) => return Err(TestCaseError::fail(format!("{kind} from {subset}: {e}"))),
            };
            prop_assert_eq!(
                sub,
                reference.value(subset, cap),
                "{} from {}",
                kind,
                subset
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(24, 0x5eed_0011))]
    #[test]
    fn optimal_lengths_match_the_reference_on_random_polygons(points in outline(true)) {
        if let Ok(part) = part_mm("random", &points, None) {
            compare(&part, 0.0)?;
        }
    }

    /// With a minimum margin of up to 12°: fewer actions, longer plans, and some parts that
    /// cannot be oriented at all.
    #[test]
    fn optimal_lengths_with_a_margin_match_the_reference_on_random_polygons(
        points in outline(true),
        margin_deg in 0.0f64..12.0,
    ) {
        if let Ok(part) = part_mm("random", &points, None) {
            compare(&part, margin_deg.to_radians())?;
        }
    }
}

proptest! {
    #![proptest_config(config(24, 0x5eed_0012))]
    /// Rough discs: many close stable states whose pushes merge, where the leaf-counting and
    /// pair bounds of the search do most of the pruning.
    #[test]
    fn optimal_lengths_match_the_reference_on_rough_discs(
        k in 10usize..=14,
        seed in 0u64..1_000_000,
        com in (-1.0f64..1.0, -1.0f64..1.0),
    ) {
        let part = polygon(
            "rough-disc",
            k,
            |j| (hash01(j, seed) - 0.5) * 0.5 * TAU / k as f64,
            |j| 30.0 * (1.0 + 0.03 * (hash01(j, seed + 1) - 0.5)),
            Some([com.0, com.1]),
        );
        if let Ok(part) = part {
            compare(&part, 0.0)?;
        }
    }

    /// Rough discs with a minimum margin of up to 1°: their overlap ranges are a fraction of a
    /// degree to a few degrees wide.
    #[test]
    fn optimal_lengths_with_a_margin_match_the_reference_on_rough_discs(
        k in 10usize..=14,
        seed in 0u64..1_000_000,
        com in (-1.0f64..1.0, -1.0f64..1.0),
        margin_deg in 0.0f64..1.0,
    ) {
        let part = polygon(
            "rough-disc",
            k,
            |j| (hash01(j, seed) - 0.5) * 0.5 * TAU / k as f64,
            |j| 30.0 * (1.0 + 0.03 * (hash01(j, seed + 1) - 0.5)),
            Some([com.0, com.1]),
        );
        if let Ok(part) = part {
            compare(&part, margin_deg.to_radians())?;
        }
    }
}
