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
    /// `failed[d]`: sets proven to need more than `d` pushes (kept as an antichain of minimal
    /// ones). A set containing one of them needs more than `d` too: a plan for the superset
    /// would orient the subset (monotonicity, L(S) ≤ L(T) for S ⊆ T), and a failure at a
    /// larger depth implies one at every smaller depth.
    failed: Vec<Vec<u64>>,
    /// `solved[d]`: sets proven to have a plan of at most `d` pushes (kept as an antichain of
    /// maximal ones). Every subset of one of them has such a plan too (the same plan orients
    /// it, by monotonicity), and at every larger depth.
    solved: Vec<Vec<u64>>,
    /// `far[a][k]`: the states `b` with L({a, b}) > k, for k < [`PAIR_DEPTHS`] (empty until
    /// [`Search::init_pairs`] ran). A set holding `a` and some such `b` needs more than `k`
    /// pushes: it contains the pair, and L is monotone under inclusion (a plan for the set
    /// orients the pair).
    far: Vec<[u64; PAIR_DEPTHS]>,
    pairs_ready: bool,
    /// Sets expanded so far (candidates tried at some depth).
    pub expansions: u64,
    /// Expanding more sets than this gives up (see [`SEARCH_LIMIT_EXPANSIONS`]).
    pub limit: u64,
}

/// Default bound on set expansions of one optimal search (tens of seconds on a 2-core VM):
/// beyond it the search reports [`crate::PlanError::SearchLimit`] instead of running on.
pub const SEARCH_LIMIT_EXPANSIONS: u64 = 2_000_000;

/// At most this many failed (and solved) sets are remembered per depth for the dominance
/// tests; beyond it new ones are only kept in the exact table (a cap only loses pruning).
const DOMINANCE_MAX_COUNT: usize = 4096;
/// Pair lower bounds are kept for depths `0..PAIR_DEPTHS`.
const PAIR_DEPTHS: usize = 32;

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
            solved: Vec::new(),
            far: Vec::new(),
            pairs_ready: false,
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
        self.note_solved(set, ub);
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
        if b.lb > depth || self.pair_fails(set, depth) || self.contains_failed(set, depth) {
            return false;
        }
        if self.within_solved(set, depth) {
            self.set_ub(set, depth);
            return true;
        }
        if self.expansions >= self.limit {
            return false;
        }
        self.expansions += 1;
        if depth == 1 {
            // One push left: some action all of whose branches are goals. Scanning the actions
            // directly gives the same answer as the candidate list (which only drops actions
            // with a branch equal to the non-goal `set`, or dominated by a kept one) without
            // building and caching it.
            let solved = self.one_push(set);
            if solved {
                self.set_ub(set, 1);
                self.note_solved(set, 1);
            } else {
                let b = self.bounds(set);
                self.bounds.insert(set, Bounds { lb: 2, ub: b.ub });
                self.note_failed(set, 1);
            }
            return solved;
        }
        if depth == 2 && !self.cache.contains_key(&set) {
            // Two pushes left: scan the actions directly (no candidate list built); the
            // candidate list only drops actions that cannot do better than a kept one, so the
            // answer is the same.
            let solved = self.two_pushes(set);
            if solved {
                self.set_ub(set, 2);
                self.note_solved(set, 2);
                return true;
            }
            if self.expansions >= self.limit {
                return false;
            }
            let b = self.bounds(set);
            self.bounds.insert(set, Bounds { lb: 3, ub: b.ub });
            self.note_failed(set, 2);
            return false;
        }
        let candidates = self.candidates(set);
        'actions: for c in candidates.iter() {
            // Cheap rejection from the table first.
            for &child in &c.children {
                if !self.planner.is_goal(child)
                    && (self.bounds(child).lb > depth - 1
                        || self.pair_fails(child, depth - 1)
                        || self.contains_failed(child, depth - 1))
                {
                    continue 'actions;
                }
            }
            for &child in &c.children {
                if !self.solve(child, depth - 1) {
                    continue 'actions;
                }
            }
            self.set_ub(set, depth);
            self.note_solved(set, depth);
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
        self.note_failed(set, depth);
        false
    }

    /// Whether some pair inside `set` is known to need more than `depth` pushes (see `far`).
    fn pair_fails(&self, set: StateSet, depth: u16) -> bool {
        let k = usize::from(depth);
        if k >= PAIR_DEPTHS || self.far.is_empty() {
            return false;
        }
        set.iter()
            .any(|a| self.far.get(a).is_some_and(|f| f[k] & set.0 != 0))
    }

    /// Computes the optimal value of every pair of states up to depth `PAIR_DEPTHS - 1` and
    /// fills `far`. A pair with no plan within that depth gets L > `PAIR_DEPTHS - 1` (proven by
    /// the exhaustive search); a search cut short by the expansion limit proves nothing and
    /// only its table lower bound is used.
    fn init_pairs(&mut self) {
        if self.pairs_ready {
            return;
        }
        self.pairs_ready = true;
        let n = self.planner.n().min(64);
        let mut far = vec![[0u64; PAIR_DEPTHS]; n];
        for a in 0..n {
            for b in a + 1..n {
                let pair = StateSet::single(a).with(b);
                let cap = (PAIR_DEPTHS - 1) as u16;
                let lb = match self.value(pair, cap) {
                    Some(v) => v,
                    None if self.expansions < self.limit => cap + 1,
                    None => self.bounds(pair).lb,
                };
                for (k, row) in far[a].iter_mut().enumerate() {
                    if usize::from(lb) > k {
                        *row |= 1u64 << b;
                    }
                }
                for (k, row) in far[b].iter_mut().enumerate() {
                    if usize::from(lb) > k {
                        *row |= 1u64 << a;
                    }
                }
            }
        }
        self.far = far;
    }

    /// Whether one push brings `set` to goals in every branch.
    fn one_push(&mut self, set: StateSet) -> bool {
        self.planner.representative_actions(set, &mut self.actions);
        for i in 0..self.actions.len() {
            let a = self.actions[i];
            self.planner.outcomes(a.cw, a.ccw, &mut self.outcomes);
            if self.outcomes.iter().all(|o| self.planner.is_goal(o.states)) {
                return true;
            }
        }
        false
    }

    /// Whether some action brings every branch of `set` to a goal within one more push.
    fn two_pushes(&mut self, set: StateSet) -> bool {
        self.planner.representative_actions(set, &mut self.actions);
        let actions = std::mem::take(&mut self.actions);
        let mut branches: Vec<StateSet> = Vec::new();
        let mut found = false;
        'actions: for a in &actions {
            self.planner.outcomes(a.cw, a.ccw, &mut self.outcomes);
            branches.clear();
            branches.extend(self.outcomes.iter().map(|o| o.states));
            for &child in &branches {
                if child == set
                    || (!self.planner.is_goal(child)
                        && (self.bounds(child).lb > 1
                            || self.pair_fails(child, 1)
                            || self.contains_failed(child, 1)))
                {
                    continue 'actions;
                }
            }
            for &child in &branches {
                if !self.solve(child, 1) {
                    continue 'actions;
                }
            }
            found = true;
            break;
        }
        self.actions = actions;
        found
    }

    fn set_ub(&mut self, set: StateSet, depth: u16) {
        let b = self.bounds(set);
        self.bounds.insert(
            set,
            Bounds {
                lb: b.lb,
                ub: b.ub.min(depth),
            },
        );
    }

    /// Remembers that `set` needs more than `depth` pushes, for the superset test.
    fn note_failed(&mut self, set: StateSet, depth: u16) {
        let d = usize::from(depth);
        if self.failed.len() <= d {
            self.failed.resize(d + 1, Vec::new());
        }
        // Entries at depths ≤ d that contain `set` are implied by it now.
        for list in &mut self.failed[..=d] {
            list.retain(|&f| set.0 & !f != 0);
        }
        if self.failed[d].len() < DOMINANCE_MAX_COUNT {
            self.failed[d].push(set.0);
        }
    }

    /// Remembers that `set` has a plan of at most `depth` pushes, for the subset test.
    fn note_solved(&mut self, set: StateSet, depth: u16) {
        if self.within_solved(set, depth) {
            return;
        }
        let d = usize::from(depth);
        if self.solved.len() <= d {
            self.solved.resize(d + 1, Vec::new());
        }
        // Entries at depths ≥ d inside `set` are implied by it now.
        for list in &mut self.solved[d..] {
            list.retain(|&s| s & !set.0 != 0);
        }
        if self.solved[d].len() < DOMINANCE_MAX_COUNT {
            self.solved[d].push(set.0);
        }
    }

    /// Whether `set` contains a set known to need more than `depth` pushes.
    fn contains_failed(&self, set: StateSet, depth: u16) -> bool {
        self.failed
            .iter()
            .skip(usize::from(depth))
            .any(|list| list.iter().any(|&f| f & !set.0 == 0))
    }

    /// Whether `set` lies inside a set known to have a plan of at most `depth` pushes.
    fn within_solved(&self, set: StateSet, depth: u16) -> bool {
        self.solved
            .iter()
            .take(usize::from(depth) + 1)
            .any(|list| list.iter().any(|&s| set.0 & !s == 0))
    }

    /// The optimal number of pushes L(set), searching depths up to `cap`; `None` when no plan
    /// of at most `cap` pushes exists.
    pub fn value(&mut self, set: StateSet, cap: u16) -> Option<u16> {
        if self.planner.is_goal(set) {
            return Some(0);
        }
        if !self.pairs_ready {
            self.init_pairs();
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
///
/// Candidates with exactly the same branch sets as an earlier one are dropped first by hashing
/// (they dominate each other). Before the full test, the union of a kept candidate's branches
/// must lie inside the union of the new one's: if every branch of `k` is inside some branch of
/// `c`, so is their union (a necessary condition, so the filter drops nothing extra).
pub(crate) fn undominated(list: Vec<Candidate>) -> Vec<Candidate> {
    let mut seen: std::collections::HashSet<Vec<StateSet>> =
        std::collections::HashSet::with_capacity(list.len());
    let mut kept: Vec<Candidate> = Vec::with_capacity(list.len());
    let mut unions: Vec<u64> = Vec::with_capacity(list.len());
    for c in list {
        if seen.contains(&c.children) {
            continue;
        }
        let u = c.children.iter().fold(0u64, |acc, s| acc | s.0);
        if !kept
            .iter()
            .zip(&unions)
            .any(|(k, &ku)| ku & !u == 0 && dominates(k, &c))
        {
            seen.insert(c.children.clone());
            kept.push(c);
            unions.push(u);
        }
    }
    kept
}
