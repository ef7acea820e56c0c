//! The greedy polynomial planner (paper §6.4): at each set, the representative action whose
//! largest branch is smallest (ties to the larger margin); branches are planned the same way.
//! With direction or force readings an action always removes at least one state (Lemmas 6.3,
//! 6.4), so the plan has at most n levels. Where no single action shrinks a set (possible
//! without direction readings, where states only merge, and with a minimum margin, which leaves
//! fewer actions), and where a greedy choice leads to a set that the minimum margin leaves
//! without a plan, that set is planned by the optimal search instead, so the planner is
//! complete. It is the optimal planner's incumbent, made in full (those searches without
//! limit) before the budgeted search runs (see [`crate::Budget`]).

use std::collections::HashMap;

use crate::decisions::{Decided, Decisions};
use crate::error::PlanError;
use crate::model::{Model, RepresentativeAction};
use crate::search::{Search, Value};
use crate::sensorless::{ArcCache, recenter, sensorless_plan};
use crate::set::StateSet;

/// The greedy strategy: a greedy plan from each of `roots`, with the model's cheap lower bound
/// of each root (the greedy planner proves nothing more).
pub(crate) fn decide(
    model: &Model,
    arcs: &ArcCache,
    roots: &[StateSet],
) -> Result<Decided, PlanError> {
    let mut search = Search::new(model);
    let mut depths: HashMap<StateSet, u16> = HashMap::new();
    let mut decisions = Decisions::new();
    for &r in roots {
        plan_greedy(model, arcs, r, &mut decisions, &mut depths, &mut search)?;
    }
    let lower_bounds = roots.iter().map(|&r| (r, model.lower_bound(r))).collect();
    Ok(Decided {
        decisions,
        lower_bounds,
    })
}

/// The size of the largest branch of an action with CW and CCW target sets `cw` and `ccw`,
/// as a sweep capped at some size found it.
#[derive(Debug, Clone, Copy)]
struct LargestBranch {
    cw: StateSet,
    ccw: StateSet,
    /// The largest branch's size, or the cap where the sweep stopped there.
    size: usize,
    /// Whether `size` is exact (below the cap).
    exact: bool,
}

/// Plans greedily from `set`, adding decisions; returns the plan's length (pushes).
pub(crate) fn plan_greedy(
    model: &Model,
    arcs: &ArcCache,
    set: StateSet,
    decisions: &mut Decisions,
    depths: &mut HashMap<StateSet, u16>,
    search: &mut Search<'_>,
) -> Result<u16, PlanError> {
    greedy(model, arcs, set, decisions, depths, search)
}

fn greedy(
    model: &Model,
    arcs: &ArcCache,
    set: StateSet,
    decisions: &mut Decisions,
    depths: &mut HashMap<StateSet, u16>,
    search: &mut Search<'_>,
) -> Result<u16, PlanError> {
    if model.is_goal(set) {
        return Ok(0);
    }
    if let Some(&d) = depths.get(&set) {
        return Ok(d);
    }
    // The action whose largest branch is smallest, ties to the larger margin, scanning the
    // overlap ranges directly (no merging needed to pick the best).
    let mut best: Option<(usize, RepresentativeAction)> = None;
    // The last action's largest branch. Consecutive overlap ranges often share their target
    // sets.
    let mut last: Option<LargestBranch> = None;
    model.for_each_overlap_range(set, |a| {
        // Only a largest branch below `cap` can beat the best so far (or, for the first
        // action, shrink the set), so the sweeps may stop at `cap`.
        let cap = match &best {
            None => set.len(),
            Some((l, b)) if a.margin_rad > b.margin_rad => (*l + 1).min(set.len()),
            Some((l, _)) => *l,
        };
        let known = match last {
            Some(l) if (l.cw, l.ccw) == (a.cw, a.ccw) && (l.exact || l.size >= cap) => Some(l.size),
            _ => None,
        };
        let largest = known.unwrap_or_else(|| {
            let v = model.largest_outcome_up_to(a.cw, a.ccw, cap);
            last = Some(LargestBranch {
                cw: a.cw,
                ccw: a.ccw,
                size: v,
                exact: v < cap,
            });
            v
        });
        if largest < cap {
            best = Some((largest, a));
        }
    });
    let best = best.map(|(_, action)| {
        let mut children = Vec::new();
        model.branch_sets(action.cw, action.ccw, &mut children);
        children.sort();
        children.dedup();
        (action, children)
    });
    let planned = match best {
        Some((action, children)) => {
            // A decision the search made for this set earlier comes back if this one fails.
            let previous = decisions.insert(set, action);
            let mut worst = Ok(0);
            for child in children {
                match greedy(model, arcs, child, decisions, depths, search) {
                    Ok(d) => worst = worst.map(|w: u16| w.max(d)),
                    Err(e) => {
                        worst = Err(e);
                        break;
                    }
                }
            }
            if worst.is_err() {
                restore(decisions, set, previous);
            }
            worst.map(|w| w + 1)
        }
        None if !model.sensor().senses_direction() && model.parts().len() == 1 => {
            // No single push shrinks the set (states only merge without direction readings):
            // follow the shortest sensorless sequence from it; every branch lies inside the
            // sensorless image, so the rest of the sequence orients it too. (A blind sequence
            // never tells parts apart, and the arcs it is searched on are one part's: for
            // several parts the search below plans the set.)
            let cap = usize::from(no_plan_cap(model));
            sensorless_plan(model, arcs, set, cap)
                .and_then(|seq| follow(model, set, &seq, decisions, depths))
        }
        // With direction readings Lemmas 6.3/6.4 promise progress when every overlap range is
        // an action; where it is missing anyway, the search below plans the set.
        None => Err(PlanError::NoPlan {
            states: set,
            max_pushes: 0,
        }),
    };
    let depth = match planned {
        Ok(depth) => depth,
        // No push shrinks the set, or (with a minimum margin) the greedy choice led to a set
        // that no plan orients while another action might not: the complete optimal search
        // plans the set.
        Err(PlanError::NoPlan { .. }) => {
            // The greedy plan is the incumbent of the budgeted search: it is made with the
            // search unlimited (see `Search::set_meter`).
            let cap = no_plan_cap(model);
            let Value::Optimal(v) = search.value(set, cap) else {
                return Err(PlanError::NoPlan {
                    states: set,
                    max_pushes: usize::from(cap),
                });
            };
            let mut sub = Decisions::new();
            search.extract(set, v, &mut sub);
            for (s, a) in sub {
                decisions.entry(s).or_insert(a);
            }
            v
        }
        Err(e) => return Err(e),
    };
    depths.insert(set, depth);
    Ok(depth)
}

/// The longest plan searched before a set is declared impossible: sensorless plans need at
/// most 2n − 1 pushes (DESIGN.md), and readings only shorten plans; with margin. For several
/// parts n counts all their states: there the cap is a search limit, not a theorem (their
/// plans exist exactly when every pair of parts is told apart, see
/// `Model::inseparable_parts`, and are far shorter on the shipped parts).
pub(crate) fn no_plan_cap(model: &Model) -> u16 {
    2 * model.n() as u16 + 2
}

/// A plan of every set of `roots` that follows the shortest sensorless sequence of all states
/// (paper §3: a blind plan orients from any orientation), branching on the readings but
/// never choosing by them: every branch lies inside the sequence's image, so the rest of the
/// sequence orients it. Its decisions and each set's depth; `None` for models that read the
/// direction (their greedy plans make progress at every push, Lemmas 6.3/6.4) or of several
/// parts (a blind sequence never tells parts apart), and where no sequence exists.
pub(crate) fn plan_blind(
    model: &Model,
    arcs: &ArcCache,
    roots: &[StateSet],
) -> Option<(Decisions, HashMap<StateSet, u16>)> {
    if model.sensor().senses_direction() || model.parts().len() != 1 {
        return None;
    }
    let cap = usize::from(no_plan_cap(model));
    let seq = sensorless_plan(model, arcs, model.all_states(), cap).ok()?;
    let mut decisions = Decisions::new();
    let mut depths = HashMap::new();
    for &r in roots {
        follow(model, r, &seq, &mut decisions, &mut depths).ok()?;
    }
    Some((decisions, depths))
}

/// Plans `set` by the fixed action sequence `seq`, branching on the readings; returns the
/// length. Sets already decided keep their decision.
fn follow(
    model: &Model,
    set: StateSet,
    seq: &[RepresentativeAction],
    decisions: &mut Decisions,
    depths: &mut HashMap<StateSet, u16>,
) -> Result<u16, PlanError> {
    if model.is_goal(set) {
        return Ok(0);
    }
    if let Some(&d) = depths.get(&set) {
        return Ok(d);
    }
    let Some((first, rest)) = seq.split_first() else {
        return Err(PlanError::NoPlan {
            states: set,
            max_pushes: 0,
        });
    };
    // `set` lies inside the set the sequence's action was planned for, so its overlap range
    // there is at least as wide.
    let action = recenter(model, set, first.theta_rad).ok_or(PlanError::NoPlan {
        states: set,
        max_pushes: seq.len(),
    })?;
    let (cw, ccw) = (action.cw, action.ccw);
    let previous = decisions.insert(set, action);
    let mut children = Vec::new();
    model.branch_sets(cw, ccw, &mut children);
    let mut worst = 0;
    for child in children {
        match follow(model, child, rest, decisions, depths) {
            Ok(d) => worst = worst.max(d),
            Err(e) => {
                restore(decisions, set, previous);
                return Err(e);
            }
        }
    }
    depths.insert(set, worst + 1);
    Ok(worst + 1)
}

/// Puts back the decision `set` had before a failed attempt replaced it (none: removes it).
fn restore(decisions: &mut Decisions, set: StateSet, previous: Option<RepresentativeAction>) {
    match previous {
        Some(action) => {
            decisions.insert(set, action);
        }
        None => {
            decisions.remove(&set);
        }
    }
}
