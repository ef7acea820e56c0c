//! The optimal strategy (paper §5.1): the minimal worst-case plans of a list of root sets
//! within a budget. Models whose pushes have one branch take the shortest sensorless sequence;
//! the others the exact [`Levels`] where they decide the roots, else the AND/OR [`Search`]
//! with the greedy plan as incumbent. Levels cut by their first work budget get a short
//! search first; where it does not settle the roots, they are built deeper (a second, larger
//! budget) before the search goes on. Where the budget runs out, the best plan found (never
//! longer than the greedy one) with the lower bounds proven.

use std::collections::HashMap;

use crate::budget::Meter;
use crate::decisions::{Decided, Decisions};
use crate::error::PlanError;
use crate::greedy::{no_plan_cap, plan_blind, plan_greedy};
use crate::levels::{DEEP_LEVEL_BUDGET, LEVEL_BUDGET, Levels};
use crate::model::Model;
use crate::search::{Search, Value};
use crate::sensorless::{ArcCache, Blind, recenter, sensorless_search};
use crate::set::StateSet;

/// Expansions of the short search that decides whether deeper levels are worth building.
const TRIAL_EXPANSIONS: u64 = 500;

/// Optimal decisions (an action per non-goal set) planning every set of `roots`, searched
/// within `meter` (started when the planner was called).
pub(crate) fn decide(
    model: &Model,
    arcs: &ArcCache,
    roots: &[StateSet],
    meter: Meter,
) -> Result<Decided, PlanError> {
    if model.reads_nothing() {
        return decide_sensorless(model, arcs, roots, meter);
    }
    let cap = no_plan_cap(model);
    let levels = Levels::build(model, roots, cap, LEVEL_BUDGET);
    // Levels that decide every root answer all the search would ask (its sets lie inside
    // the roots' plans); shallower ones, their budget spent, still answer its questions
    // about few pushes.
    let exact = levels.as_ref().is_some_and(|l| l.decide_within(roots, cap));
    let mut search = match levels {
        Some(levels) => Search::with_levels(model, levels),
        None => Search::new(model),
    };
    let mut depths: HashMap<StateSet, u16> = HashMap::new();
    let mut greedy = Decisions::new();
    if !exact {
        // The incumbent: the greedy plan, made in full with the search unlimited.
        for &r in roots {
            plan_greedy(model, arcs, r, &mut greedy, &mut depths, &mut search)?;
        }
        // The greedy plan bounds every set in it from above.
        for (&s, &d) in &depths {
            search.note_upper_bound(s, d);
        }
    }
    let mut sorted: Vec<StateSet> = roots.to_vec();
    sorted.sort();
    sorted.dedup();
    let cap_of = |r: &StateSet| depths.get(r).copied().unwrap_or(cap);
    let mut meter = meter;
    if !exact && search.levels_may_grow(roots, cap) {
        // Levels cut by their first budget: a short search tries to settle the roots with
        // them; where it does not, deeper levels are built (they cost more than such a
        // search, and save a long one far more), and the search goes on with them.
        search.set_meter(meter);
        if let Some(r) = sorted
            .iter()
            .find(|r| !search.levels_decide(**r, cap_of(r)))
        {
            search.prepare(cap_of(r));
        }
        meter = search.take_meter();
        search.set_meter(meter.capped(TRIAL_EXPANSIONS));
        let settled = sorted
            .iter()
            .all(|r| !matches!(search.value(*r, cap_of(r)), Value::BudgetSpent { .. }));
        meter.absorb(&search.take_meter());
        if !settled && !meter.is_spent() {
            search.grow_levels(roots, cap, DEEP_LEVEL_BUDGET);
        }
    }
    search.set_meter(meter);
    let mut optimal = Decisions::new();
    let mut lower_bounds = HashMap::new();
    // Roots the search did not plan in time: the greedy plan orients them.
    let mut unproven = Vec::new();
    for r in sorted {
        let cap = cap_of(&r);
        match search.value(r, cap) {
            Value::Optimal(v) => {
                lower_bounds.insert(r, v);
                // Sets the roots before planned keep their decisions.
                let mut sub = optimal.clone();
                search.extract(r, v, &mut sub);
                // An extraction the budget cut short leaves sets without a decision.
                if decides_all(model, r, &sub) {
                    optimal = sub;
                } else {
                    unproven.push(r);
                }
            }
            Value::NoPlan => {
                return Err(PlanError::NoPlan {
                    states: r,
                    max_pushes: usize::from(cap),
                });
            }
            Value::BudgetSpent { lower_bound } => {
                lower_bounds.insert(r, lower_bound.max(model.lower_bound(r)));
                unproven.push(r);
            }
        }
    }
    if !unproven.is_empty() {
        if greedy.is_empty() {
            // Exact levels need no budget; should one run out anyway, plan greedily.
            let mut fresh = Search::new(model);
            for &r in &unproven {
                plan_greedy(model, arcs, r, &mut greedy, &mut depths, &mut fresh)?;
            }
        }
        // Where the blind plan of the sensorless sequence is shorter than the greedy one (a
        // sensor that barely tells states apart), it is the plan of those roots: all of them,
        // so that the two never mix.
        let worst = |d: &HashMap<StateSet, u16>| {
            unproven
                .iter()
                .map(|r| d.get(r).copied().unwrap_or(u16::MAX))
                .max()
        };
        if let Some((blind, blind_depths)) = plan_blind(model, arcs, &unproven)
            && worst(&blind_depths) < worst(&depths)
        {
            greedy = blind;
        }
        // Any set of the greedy plan that the search planned keeps the optimal decision
        // (no longer than the greedy one); the others take the greedy decision.
        for (s, a) in greedy {
            optimal.entry(s).or_insert(a);
        }
    }
    Ok(Decided {
        decisions: optimal,
        lower_bounds,
    })
}

/// Whether `decisions` hold an action for every non-goal set of the plan from `root`.
fn decides_all(model: &Model, root: StateSet, decisions: &Decisions) -> bool {
    let mut seen = std::collections::HashSet::new();
    let mut stack = vec![root];
    let mut children = Vec::new();
    while let Some(set) = stack.pop() {
        if model.is_goal(set) || !seen.insert(set) {
            continue;
        }
        let Some(a) = decisions.get(&set) else {
            return false;
        };
        children.clear();
        model.branch_sets(a.cw, a.ccw, &mut children);
        stack.extend_from_slice(&children);
    }
    true
}

/// Optimal decisions of a model whose pushes all have one branch (see
/// [`Model::reads_nothing`]): the shortest sequence, searched within `meter`; where it runs
/// out, the greedy plan.
fn decide_sensorless(
    model: &Model,
    arcs: &ArcCache,
    roots: &[StateSet],
    mut meter: Meter,
) -> Result<Decided, PlanError> {
    // One branch per push: the optimal plan is the shortest sequence.
    let mut optimal = Decisions::new();
    let mut lower_bounds = HashMap::new();
    let mut greedy = Decisions::new();
    let mut depths = HashMap::new();
    for &r in roots {
        let cap = usize::from(no_plan_cap(model));
        let seq = match sensorless_search(model, arcs, r, cap, &mut meter)? {
            Blind::Shortest(seq) => seq,
            Blind::BudgetSpent { lower_bound } => {
                lower_bounds.insert(r, lower_bound);
                plan_greedy(
                    model,
                    arcs,
                    r,
                    &mut greedy,
                    &mut depths,
                    &mut Search::new(model),
                )?;
                continue;
            }
        };
        lower_bounds.insert(r, u16::try_from(seq.len()).unwrap_or(u16::MAX));
        let mut cur = r;
        for action in seq {
            if model.is_goal(cur) {
                break;
            }
            // The sequence's actions are overlap ranges of the sets they act on.
            let here = recenter(model, cur, action.theta_rad).ok_or(PlanError::NoPlan {
                states: cur,
                max_pushes: cap,
            })?;
            optimal.entry(cur).or_insert(here);
            cur = here.cw | here.ccw;
        }
    }
    for (s, a) in greedy {
        optimal.entry(s).or_insert(a);
    }
    Ok(Decided {
        decisions: optimal,
        lower_bounds,
    })
}
