//! Optimal plans (paper §5.1): the minimal worst-case number of pushes by AND/OR search over
//! state sets, memoised in a table of lower and upper bounds per set, searched by iterative
//! deepening (a depth bound makes cycles between sets of equal size harmless), with the action
//! order of the greedy rule and its plan as upper bounds.

use std::collections::HashMap;
use std::rc::Rc;

use crate::planner::{Outcome, Planner, RepresentativeAction};
use crate::set::StateSet;

/// A representative action with the distinct state sets of its branches.
#[derive(Debug, Clone)]
pub(crate) struct Candidate {
    /// The action.
    pub action: RepresentativeAction,
    /// Distinct branch sets, largest first.
    pub children: Vec<StateSet>,
    /// Size of the largest branch.
    pub max_child: usize,
}

/// Caching more candidate children than this stops (memory bound, ~8 bytes each).
const CACHE_LIMIT_CHILDREN: usize = 16_000_000;

/// The decisions of a plan: for each non-goal set in it, the action taken.
pub(crate) type Decisions = HashMap<StateSet, RepresentativeAction>;

/// Bounds on the optimal remaining number of pushes of a set: `lb ≤ L(set) ≤ ub`.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lb: u16,
    ub: u16,
}

/// Memoised optimal search over the state sets of one planning model.
/// The optimal search's state.
pub(crate) struct Search<'a> {
    planner: &'a Planner,
    bounds: HashMap<StateSet, Bounds>,
    cache: HashMap<StateSet, Rc<[Candidate]>>,
    cached_children: usize,
    actions: Vec<RepresentativeAction>,
    outcomes: Vec<Outcome>,
    /// `failed[d]`: small sets proven to need more than `d` pushes. A set containing one of
    /// them needs more than `d` too (a plan for it would orient the subset).
    failed: Vec<Vec<u64>>,
    /// Sets expanded so far (candidates tried at some depth).
    pub expansions: u64,
    /// Expanding more sets than this gives up (see [`SEARCH_LIMIT_EXPANSIONS`]).
    pub limit: u64,
}

/// Default bound on set expansions of one optimal search (tens of seconds on a 2-core VM):
/// beyond it the search reports [`crate::PlanError::SearchLimit`] instead of running on.
pub const SEARCH_LIMIT_EXPANSIONS: u64 = 2_000_000;

/// Failed sets up to this size are remembered for the subset test.
const FAILED_MAX_SIZE: usize = 10;
/// At most this many failed sets are remembered per depth.
const FAILED_MAX_COUNT: usize = 4096;

impl<'a> Search<'a> {
    pub fn new(planner: &'a Planner) -> Self {
        Self {
            planner,
            bounds: HashMap::new(),
            cache: HashMap::new(),
            cached_children: 0,
            actions: Vec::new(),
            outcomes: Vec::new(),
            failed: Vec::new(),
            expansions: 0,
            limit: SEARCH_LIMIT_EXPANSIONS,
        }
    }

    /// The candidates of `set`: every distinct representative action that leaves no branch
    /// equal to `set` itself (such an action cannot be part of a shortest plan), ordered by
    /// largest branch, then total branch size, then larger margin.
    pub fn candidates(&mut self, set: StateSet) -> Rc<[Candidate]> {
        if let Some(c) = self.cache.get(&set) {
            return Rc::clone(c);
        }
        let list: Rc<[Candidate]> = undominated(compute_candidates(
            self.planner,
            set,
            &mut self.actions,
            &mut self.outcomes,
        ))
        .into();
        let size: usize = list.iter().map(|c| c.children.len() + 4).sum();
        if self.cached_children + size <= CACHE_LIMIT_CHILDREN {
            self.cached_children += size;
            self.cache.insert(set, Rc::clone(&list));
        }
        list
    }

    fn bounds(&self, set: StateSet) -> Bounds {
        self.bounds.get(&set).copied().unwrap_or_else(|| Bounds {
            lb: self.planner.lower_bound(set),
            ub: u16::MAX,
        })
    }

    /// Records that `set` has a plan of at most `ub` pushes (e.g. from the greedy planner).
    pub fn note_upper_bound(&mut self, set: StateSet, ub: u16) {
        if self.planner.is_goal(set) {
            return;
        }
        let b = self.bounds(set);
        self.bounds.insert(
            set,
            Bounds {
                lb: b.lb,
                ub: b.ub.min(ub),
            },
        );
    }

    /// Whether `set` can be brought to a goal within `depth` pushes (AND/OR: some action all of
    /// whose branches can).
    pub fn solve(&mut self, set: StateSet, depth: u16) -> bool {
        if self.planner.is_goal(set) {
            return true;
        }
        let b = self.bounds(set);
        if b.ub <= depth {
            return true;
        }
        if b.lb > depth || self.contains_failed(set, depth) || self.expansions >= self.limit {
            return false;
        }
        self.expansions += 1;
        let candidates = self.candidates(set);
        'actions: for c in candidates.iter() {
            // Cheap rejection from the table first.
            for &child in &c.children {
                if !self.planner.is_goal(child)
                    && (self.bounds(child).lb > depth - 1 || self.contains_failed(child, depth - 1))
                {
                    continue 'actions;
                }
            }
            for &child in &c.children {
                if !self.solve(child, depth - 1) {
                    continue 'actions;
                }
            }
            let b = self.bounds(set);
            self.bounds.insert(
                set,
                Bounds {
                    lb: b.lb,
                    ub: depth,
                },
            );
            return true;
        }
        if self.expansions >= self.limit {
            return false; // not a proof: the search was cut short
        }
        let b = self.bounds(set);
        self.bounds.insert(
            set,
            Bounds {
                lb: depth + 1,
                ub: b.ub,
            },
        );
        if set.len() <= FAILED_MAX_SIZE {
            let d = usize::from(depth);
            if self.failed.len() <= d {
                self.failed.resize(d + 1, Vec::new());
            }
            if self.failed[d].len() < FAILED_MAX_COUNT {
                self.failed[d].push(set.0);
            }
        }
        false
    }

    /// Whether `set` contains a small set known to need more than `depth` pushes.
    fn contains_failed(&self, set: StateSet, depth: u16) -> bool {
        self.failed
            .iter()
            .skip(usize::from(depth))
            .any(|list| list.iter().any(|&f| f & !set.0 == 0))
    }

    /// The optimal number of pushes L(set), searching depths up to `cap`; `None` when no plan
    /// of at most `cap` pushes exists.
    pub fn value(&mut self, set: StateSet, cap: u16) -> Option<u16> {
        if self.planner.is_goal(set) {
            return Some(0);
        }
        let mut d = self.bounds(set).lb;
        while d <= cap {
            if self.solve(set, d) {
                return Some(d);
            }
            if self.expansions >= self.limit {
                return None;
            }
            d = self.bounds(set).lb.max(d + 1);
        }
        None
    }

    /// Fills `decisions` with an optimal plan for `set`, whose optimal length is `depth`: at
    /// each set the action of largest margin among those that achieve its optimal length, and
    /// each branch planned optimally in turn.
    pub fn extract(&mut self, set: StateSet, depth: u16, decisions: &mut Decisions) {
        if self.planner.is_goal(set) || decisions.contains_key(&set) {
            return;
        }
        // All actions, dominated ones too: among equally short ones the largest margin wins.
        let mut by_margin =
            compute_candidates(self.planner, set, &mut self.actions, &mut self.outcomes);
        by_margin.sort_by(|a, b| b.action.margin_rad.total_cmp(&a.action.margin_rad));
        for c in by_margin {
            if c.children.iter().all(|&child| self.solve(child, depth - 1)) {
                decisions.insert(set, c.action);
                for &child in &c.children {
                    if let Some(v) = self.value(child, depth - 1) {
                        self.extract(child, v, decisions);
                    }
                }
                return;
            }
        }
    }
}

/// The candidates of `set` (see [`Search::candidates`]), freshly computed.
pub(crate) fn compute_candidates(
    planner: &Planner,
    set: StateSet,
    actions: &mut Vec<RepresentativeAction>,
    outcomes: &mut Vec<Outcome>,
) -> Vec<Candidate> {
    planner.representative_actions(set, actions);
    let mut list = Vec::with_capacity(actions.len());
    for a in actions.iter() {
        planner.outcomes(a.cw, a.ccw, outcomes);
        let mut children: Vec<StateSet> = outcomes.iter().map(|o| o.states).collect();
        children.sort_by(|x, y| y.len().cmp(&x.len()).then(x.cmp(y)));
        children.dedup();
        if children.contains(&set) {
            continue;
        }
        let max_child = children.first().map_or(0, |c| c.len());
        list.push(Candidate {
            action: *a,
            children,
            max_child,
        });
    }
    list.sort_by(|a, b| {
        let total = |c: &Candidate| c.children.iter().map(|s| s.len()).sum::<usize>();
        a.max_child
            .cmp(&b.max_child)
            .then(total(a).cmp(&total(b)))
            .then(b.action.margin_rad.total_cmp(&a.action.margin_rad))
    });
    list
}

/// Whether action `b` is at least as good as `a` for every plan: each branch of `b` lies inside
/// some branch of `a`, and a plan for a set also orients every subset of it, so `b`'s optimal
/// length is at most `a`'s.
pub(crate) fn dominates(b: &Candidate, a: &Candidate) -> bool {
    b.children
        .iter()
        .all(|&x| a.children.iter().any(|&y| x.is_subset(y)))
}

/// The candidates of `set` with dominated ones removed (see [`dominates`]); a candidate is only
/// dropped for one kept earlier, so at least one of every group of equivalent actions stays.
/// Only earlier candidates (in the order of [`compute_candidates`]) are checked, which may
/// keep some dominated ones but never drops one that nothing kept dominates.
pub(crate) fn undominated(list: Vec<Candidate>) -> Vec<Candidate> {
    let mut kept: Vec<Candidate> = Vec::with_capacity(list.len());
    for c in list {
        if !kept.iter().any(|k| dominates(k, &c)) {
            kept.push(c);
        }
    }
    kept
}
