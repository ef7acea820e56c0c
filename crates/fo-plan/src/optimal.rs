//! The optimal strategy (paper §5.1): the minimal worst-case plans of a list of root sets
//! within a budget. Models whose pushes have one branch take the shortest sensorless sequence;
//! the others the exact [`Levels`] where they decide the roots, else the AND/OR [`Search`]
//! with the greedy plan as incumbent. Levels cut by their first work budget get a short
//! search first; where it does not settle the roots, they are built deeper (a second, larger
//! budget) before the search goes on, in rounds of doubling budgets per root that alternate
//! iterative deepening (raising the proven lower bound) with a depth-first search for a plan
//! one push shorter than the best known (lowering the upper bound), the longest plans first.
//! Once the plan's worst case is proven the other roots get a quarter as much again. Where
//! the budget runs out, the best plan found (never longer than the greedy one) with the lower
//! bounds proven.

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

/// Expansions of the short search that decides whether deeper levels are worth building (the
/// attempts of its failing cores count as expansions too: BENCHMARKS.md, "Diameter plans of
/// many states").
const TRIAL_EXPANSIONS: u64 = 2_000;

/// Expansions of each root's first round of search; each further round doubles them.
const FIRST_ROUND_EXPANSIONS: u64 = 2_000;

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
    // Each root's search, in rounds of doubling budgets: iterative deepening raises its lower
    // bound, and between rounds a depth-first search for a plan one push shorter than the best
    // known lowers its upper bound, so a root the budget cuts short keeps the shortest plan
    // found (the greedy plan can be far longer than optimal where readings tell few states
    // apart: BENCHMARKS.md, "Anytime planning").
    let mut values: Vec<(StateSet, Value)> = sorted
        .iter()
        .map(|&r| (r, Value::BudgetSpent { lower_bound: 0 }))
        .collect();
    let mut round = FIRST_ROUND_EXPANSIONS;
    // Once the worst case is proven, the other roots are searched on for at most a quarter as
    // many expansions again, and at least a first round's (their own optimal plans make the
    // average plan shorter, and most are proven by then).
    let mut stop_at: Option<u64> = None;
    'rounds: loop {
        // The longest known plans first: they decide the plan's length.
        values.sort_by_key(|(r, _)| std::cmp::Reverse(search.known_plan_length(*r)));
        for i in 0..values.len() {
            let (r, value) = values[i];
            if !matches!(value, Value::BudgetSpent { .. }) {
                continue;
            }
            let left = stop_at.map_or(u64::MAX, |s| s.saturating_sub(meter.expansions()));
            if left == 0 {
                break 'rounds;
            }
            search.set_meter(meter.capped(round.min(left)));
            let value = search.value(r, cap_of(&r));
            meter.absorb(&search.take_meter());
            values[i].1 = value;
            if let Value::BudgetSpent { lower_bound } = value {
                search.set_meter(meter.capped(round / 2));
                shorten(&mut search, r, lower_bound);
                meter.absorb(&search.take_meter());
            }
            if meter.is_spent() {
                break 'rounds;
            }
            if stop_at.is_none() && worst_case_proven(&search, &values) {
                let spent = meter.expansions();
                stop_at = Some(spent.saturating_add((spent / 4).max(FIRST_ROUND_EXPANSIONS)));
            }
        }
        if values
            .iter()
            .all(|(_, v)| !matches!(v, Value::BudgetSpent { .. }))
        {
            break;
        }
        round = round.saturating_mul(2);
    }
    values.sort_by_key(|(r, _)| *r);
    // Optimal plans of the roots proven, each branch planned optimally in turn: within as
    // many expansions as the search took where it settled every root, else within those of a
    // first round. Where the branches' optima are not known yet (the search stopped once the
    // worst case was proven) they can cost far more than the proof, and past the budget the
    // plan the search found, as long, is given.
    let settled = values
        .iter()
        .all(|(_, v)| !matches!(v, Value::BudgetSpent { .. }));
    let extraction = if settled {
        FIRST_ROUND_EXPANSIONS.max(meter.expansions())
    } else {
        FIRST_ROUND_EXPANSIONS
    };
    search.set_meter(meter.capped(extraction));
    let mut optimal = Decisions::new();
    let mut lower_bounds = HashMap::new();
    // Roots the search did not plan optimally in time: the best plan it knows orients them.
    let mut unproven = Vec::new();
    for &(r, value) in &values {
        match value {
            Value::Optimal(v) => {
                lower_bounds.insert(r, v);
                // Sets the roots before planned keep their decisions.
                let mut sub = optimal.clone();
                search.extract(r, v, &mut sub);
                // An extraction the budget cut short leaves sets without a decision.
                if plan_depth(model, r, &sub).is_some() {
                    optimal = sub;
                } else {
                    unproven.push(r);
                }
            }
            Value::NoPlan => {
                return Err(PlanError::NoPlan {
                    states: r,
                    max_pushes: usize::from(cap_of(&r)),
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
        // The plans the search found (all of them or none, so that they never mix with the
        // greedy or the blind plan), where their worst case is shorter than the greedy one's.
        let mut known = optimal.clone();
        let lengths: Option<HashMap<StateSet, u16>> = unproven
            .iter()
            .map(|&r| {
                search
                    .extract_known(r, &mut known)
                    .then(|| plan_depth(model, r, &known))
                    .flatten()
                    .map(|d| (r, d))
            })
            .collect();
        let worst = |d: &HashMap<StateSet, u16>| {
            unproven
                .iter()
                .map(|r| d.get(r).copied().unwrap_or(u16::MAX))
                .max()
        };
        let greedy_worst = worst(&depths);
        // The worst case of the plans found, where it beats the greedy one's.
        let shorter = lengths.as_ref().map(worst).filter(|&w| w < greedy_worst);
        let best = shorter.unwrap_or(greedy_worst);
        // Where the blind plan of the sensorless sequence is shorter still (a sensor that
        // barely tells states apart), it is the plan of those roots.
        match plan_blind(model, arcs, &unproven) {
            Some((blind, blind_depths)) if worst(&blind_depths) < best => greedy = blind,
            _ if shorter.is_some() => optimal = known,
            _ => {}
        }
        // Any set of the greedy plan that the search planned keeps the search's decision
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

/// Whether the longest known plan of the roots is proven optimal: some root needs as many
/// pushes. The plan's worst case is then its optimum, whichever roots are left unsettled
/// (their plans stay the shortest found, no longer than the worst case).
fn worst_case_proven(search: &Search<'_>, values: &[(StateSet, Value)]) -> bool {
    let longest = values
        .iter()
        .map(|(r, _)| search.known_plan_length(*r).unwrap_or(u16::MAX))
        .max();
    let proven = values
        .iter()
        .map(|(_, v)| match *v {
            Value::Optimal(v) => v,
            Value::NoPlan => u16::MAX,
            Value::BudgetSpent { lower_bound } => lower_bound,
        })
        .max();
    longest.is_some() && longest == proven
}

/// Lowers the best known plan length of `root` while the search finds a plan one push
/// shorter within its meter, down to one above `lower_bound` (a plan of `lower_bound` pushes
/// is what the iterative deepening looks for next).
fn shorten(search: &mut Search<'_>, root: StateSet, lower_bound: u16) {
    while let Some(ub) = search.known_plan_length(root) {
        if ub <= lower_bound.saturating_add(1) || !search.solve(root, ub - 1) {
            return;
        }
    }
}

/// The worst-case pushes of the plan `decisions` make from `root`; `None` where a set of it
/// has no decision or the decisions lead round in a cycle.
fn plan_depth(model: &Model, root: StateSet, decisions: &Decisions) -> Option<u16> {
    fn depth(
        model: &Model,
        set: StateSet,
        decisions: &Decisions,
        memo: &mut HashMap<StateSet, Option<u16>>,
    ) -> Option<u16> {
        if model.is_goal(set) {
            return Some(0);
        }
        if let Some(&d) = memo.get(&set) {
            return d; // `None` while the set is being measured: a cycle
        }
        memo.insert(set, None);
        let a = decisions.get(&set)?;
        let mut children = Vec::new();
        model.branch_sets(a.cw, a.ccw, &mut children);
        let mut worst = 0;
        for c in children {
            worst = worst.max(depth(model, c, decisions, memo)?);
        }
        let d = worst.checked_add(1);
        memo.insert(set, d);
        d
    }
    depth(model, root, decisions, &mut HashMap::new())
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
