//! Optimal plans (paper §5.1): the minimal worst-case number of pushes by AND/OR search over
//! state sets, by iterative deepening (a depth bound makes cycles between sets harmless), with
//! the greedy plan as upper bounds; where the exact [`Levels`] of backward induction are
//! built, their answers come first. Proven bounds are shared between sets: a table per set,
//! and by monotonicity (L(S) ≤ L(T) for S ⊆ T) families of failed and solved sets. Admissible
//! lower bounds reject actions without search: the exact values of pairs, and leaf counting
//! ([`LeafBound`]). Each expansion scans the set's overlap ranges once and searches only the
//! actions no cheap test sinks, those with the smallest largest branch first. Where the
//! levels answer every branch, a set is decided in one scan, and a set that fails is
//! recorded by a failing core: a subset that fails too, and so refutes more sets.

use std::collections::HashMap;
use std::ops::ControlFlow;

use crate::budget::Meter;
use crate::decisions::Decisions;
use crate::family::SetFamily;
use crate::leaves::LeafBound;
use crate::levels::Levels;
use crate::model::{Model, RangeStart, RepresentativeAction};
use crate::set::{SetHash, StateSet};

/// An action that passed the cheap tests at some set and depth; its branch sets lie in a
/// buffer beside it.
#[derive(Debug, Clone, Copy)]
struct Viable {
    action: RepresentativeAction,
    /// Where its distinct branch sets start in the buffer, and how many there are.
    first: usize,
    count: usize,
    /// Size of the largest branch and sum of the branch sizes (the search order).
    max_child: usize,
    total: usize,
}

/// Buffers of the scans that answer from the levels ([`Search::fails_by_levels`]): the range
/// starts of the set being decided (its failing core's scans only look at its subsets), the
/// branches of an action, and each branch's answer (within one failing core's scans, most
/// branches recur).
#[derive(Debug, Default)]
struct LevelScan {
    starts: Vec<RangeStart>,
    branches: Vec<StateSet>,
    /// Whether a branch lies in the level asked.
    answers: HashMap<StateSet, bool, SetHash>,
    /// Angles of the last actions that solved a subset: where one of them is an action of the
    /// next subset, it is tried first (leaving out a state the core needs mostly lets the
    /// same action solve the rest).
    hints: Vec<f64>,
}

impl LevelScan {
    /// Empties the buffers for the scans of `set` and its subsets.
    fn reset(&mut self, model: &Model, set: StateSet) {
        self.answers.clear();
        self.hints.clear();
        self.starts.clear();
        model.range_starts(set, &mut self.starts);
    }
}

/// The sets an extraction decided so far, in order, those still being planned (on the path
/// from the root to the set at hand), and those it could not plan, with the most pushes tried
/// (not tried again with as many or fewer, so that an extraction never backtracks far).
#[derive(Debug, Default)]
struct Journal {
    added: Vec<StateSet>,
    open: std::collections::HashSet<StateSet, SetHash>,
    failed: HashMap<StateSet, u16, SetHash>,
}

/// Bounds on the optimal remaining number of pushes of a set: `lb ≤ L(set) ≤ ub`.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lb: u16,
    ub: u16,
}

/// Memoised optimal search over the state sets of one planning model.
pub(crate) struct Search<'a> {
    model: &'a Model,
    bounds: HashMap<StateSet, Bounds, SetHash>,
    /// Sets proven to need more than `d` pushes, with strength `d`. A set containing one of
    /// them needs more than `d` too: a plan for the superset would orient the subset
    /// (monotonicity, L(S) ≤ L(T) for S ⊆ T), and a failure at a depth implies one at every
    /// smaller depth.
    failed: SetFamily,
    /// Complements (within all states) of sets proven to have a plan of at most `d` pushes,
    /// with strength `u16::MAX − d`. Every subset of such a set has such a plan too (the same
    /// plan orients it), at every larger depth; `S ⊆ T` exactly when the complement of `T`
    /// lies inside the complement of `S`.
    solved: SetFamily,
    /// `far[a][k]`: the states `b` with L({a, b}) > k, for k < [`PAIR_DEPTHS`] (empty until
    /// [`Search::init_small_sets`] ran). A set holding `a` and some such `b` needs more than
    /// `k` pushes: it contains the pair, and L is monotone under inclusion (a plan for the set
    /// orients the pair).
    far: Vec<[u64; PAIR_DEPTHS]>,
    /// `far3[n·a + b][k]` (a < b): the states `c` with L({a, b, c}) > k, the same for triples
    /// (empty unless the search is deep, see [`DEEP_SEARCH_PUSHES`]).
    far3: Vec<[u64; PAIR_DEPTHS]>,
    /// `far4[n²·a + n·b + c][k]` (a < b < c): the states `d` with L({a, b, c, d}) > k, the
    /// same for quadruples (empty unless the search is deep and n is small).
    far4: Vec<[u64; PAIR_DEPTHS]>,
    small_sets_ready: bool,
    /// `small_max[k]`: the largest value tabulated in `far` (k = 0), `far3` (1) and `far4` (2):
    /// no pair (triple, quadruple) needs more than `depth` pushes once `depth` reaches it, so
    /// the scans of that table are skipped.
    small_max: [u16; 3],
    /// The leaf-counting bound (see [`LeafBound`]), built with the small-set tables when the
    /// first optimal value is asked for (the greedy planner never needs it).
    leaves: Option<LeafBound>,
    /// Exact values of sets from backward induction, where built (see
    /// [`Search::with_levels`]): complete ones answer every question the search would ask,
    /// ones cut by their budget those about few pushes.
    exact: Option<Levels>,
    /// The buffers of [`Search::fails_by_levels`], kept between expansions.
    level_scan: LevelScan,
    /// How many of the sets [`Search::solve_from_levels`] decided held each state (the order
    /// of [`Search::failing_core`]).
    seen: [u32; 64],
    /// The budget being spent: each set expanded (candidates tried at some depth) spends one
    /// expansion. Unlimited until [`Search::set_meter`].
    meter: Meter,
}

/// What the search found out about the optimal number of pushes L(set) (paper §5.1) below a
/// cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Value {
    /// L(set), proven.
    Optimal(u16),
    /// No plan of at most the cap's pushes exists (proven).
    NoPlan,
    /// The budget ran out first: L(set) is at least `lower_bound` (proven), and more is not
    /// known.
    BudgetSpent {
        /// A proven lower bound on L(set).
        lower_bound: u16,
    },
}

/// How many angles of solving actions a failing core's scans try first ([`LevelScan::hints`]).
const HINTS: usize = 4;
/// How many states a failing core tries to leave out at once first ([`Search::failing_core`];
/// how often the first ones are left out: BENCHMARKS.md, "Diameter plans of many states").
const CORE_BLOCK: usize = 4;
/// At most this many failed (and solved) sets are remembered for the monotonicity tests;
/// beyond it new ones are only kept in the exact table (a cap only loses pruning).
const FAMILY_MAX_LEN: usize = 1 << 18;
/// Pair and triple lower bounds are kept for depths `0..PAIR_DEPTHS`.
const PAIR_DEPTHS: usize = 32;
/// A search whose plans may be this long (its greedy plan is) also tabulates the exact values
/// of all triples and quadruples of states: deep refutations are where the search spends its
/// time, and small subsets bound them well (how well on the many-state parts: BENCHMARKS.md,
/// "The many-state rough discs").
const DEEP_SEARCH_PUSHES: u16 = 8;
/// Triples (quadruples) are tabulated only when there are at most this many.
const MAX_SMALL_SETS: usize = 12_000;

impl<'a> Search<'a> {
    pub fn new(model: &'a Model) -> Self {
        Self {
            model,
            bounds: HashMap::default(),
            failed: SetFamily::new(FAMILY_MAX_LEN),
            solved: SetFamily::new(FAMILY_MAX_LEN),
            far: Vec::new(),
            far3: Vec::new(),
            far4: Vec::new(),
            small_sets_ready: false,
            small_max: [0; 3],
            leaves: None,
            exact: None,
            level_scan: LevelScan::default(),
            seen: [0; 64],
            meter: Meter::unlimited(),
        }
    }

    /// Searches from now on within `meter`'s budget (what was proven so far stays).
    pub fn set_meter(&mut self, meter: Meter) {
        self.meter = meter;
    }

    /// The meter being spent, replaced by an unlimited one.
    pub fn take_meter(&mut self) -> Meter {
        std::mem::replace(&mut self.meter, Meter::unlimited())
    }

    /// Whether the exact levels tell the value of `set` up to `cap` (what [`Search::value`]
    /// answers from them without searching).
    pub fn levels_decide(&self, set: StateSet, cap: u16) -> bool {
        self.model.is_goal(set)
            || self
                .exact
                .as_ref()
                .is_some_and(|l| l.value(set).is_some() || l.solves(set, cap) == Some(false))
    }

    /// Whether the exact levels could be built deeper (see [`Levels::may_grow`]).
    pub fn levels_may_grow(&self, targets: &[StateSet], max_pushes: u16) -> bool {
        self.exact
            .as_ref()
            .is_some_and(|l| l.may_grow(targets, max_pushes))
    }

    /// Builds the exact levels deeper within `budget` more work ([`Levels::grow`]); what the
    /// search proved stays.
    pub fn grow_levels(&mut self, targets: &[StateSet], max_pushes: u16, budget: u64) {
        if let Some(levels) = &mut self.exact {
            levels.grow(self.model, targets, max_pushes, budget);
        }
    }

    /// The budget being spent.
    #[cfg(test)]
    pub fn meter(&self) -> &Meter {
        &self.meter
    }

    /// A search that answers from the exact `levels` wherever they tell, and searches only
    /// sets and depths beyond them.
    pub fn with_levels(model: &'a Model, levels: Levels) -> Self {
        Self {
            exact: Some(levels),
            ..Self::new(model)
        }
    }

    /// Whether the levels answer "does `set` have a plan of at most `depth` pushes".
    fn exactly(&self, set: StateSet, depth: u16) -> Option<bool> {
        self.exact.as_ref()?.solves(set, depth)
    }

    fn bounds(&self, set: StateSet) -> Bounds {
        self.bounds.get(&set).copied().unwrap_or_else(|| Bounds {
            lb: self.model.lower_bound(set),
            ub: u16::MAX,
        })
    }

    /// Records that `set` has a plan of at most `ub` pushes (e.g. from the greedy model).
    pub fn note_upper_bound(&mut self, set: StateSet, ub: u16) {
        if self.model.is_goal(set) {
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
        if let Some(solved) = self.known_answer(set, depth) {
            return solved;
        }
        if !self.meter.spend() {
            return false;
        }
        if let Some(below) = depth.checked_sub(1)
            && self.exact.as_ref().is_some_and(|l| l.answers(below))
        {
            return self.solve_from_levels(set, depth);
        }
        let mut children = Vec::new();
        let mut viable = self.viable_actions(set, depth, &mut children);
        viable.sort_by(|a, b| {
            (a.max_child, a.total)
                .cmp(&(b.max_child, b.total))
                .then(b.action.margin_rad.total_cmp(&a.action.margin_rad))
        });
        let mut solved = false;
        for v in &viable {
            if self.branches_solve(&children[v.first..v.first + v.count], depth - 1) {
                solved = true;
                break;
            }
        }
        viable.clear();
        if solved {
            self.set_ub(set, depth);
            self.note_solved(set, depth);
            return true;
        }
        if self.meter.is_spent() {
            return false; // not a proof: the search was cut short
        }
        self.note_failure(set, set, depth);
        false
    }

    /// [`Search::solve`] where the levels answer for every branch (`depth − 1` pushes): `set`
    /// has a plan of at most `depth` pushes exactly when some action's branches all lie in
    /// G_(depth−1). Where none does, a failing core of `set` is remembered
    /// ([`Search::failing_core`], which tells whether `set` fails).
    fn solve_from_levels(&mut self, set: StateSet, depth: u16) -> bool {
        for s in set.iter() {
            self.seen[s] += 1;
        }
        let mut scan = std::mem::take(&mut self.level_scan);
        scan.reset(self.model, set);
        let core = self.failing_core(set, depth, &mut scan);
        self.level_scan = scan;
        let Some(core) = core else {
            self.set_ub(set, depth);
            self.note_solved(set, depth);
            return true;
        };
        self.note_failure(set, core, depth);
        false
    }

    /// Whether no action of `set` has all its branches in G_(depth−1), which the levels must
    /// answer for (`scan` set up for `set` or a superset, [`LevelScan::reset`]): `set` needs
    /// more than `depth` pushes (paper §5.1: L(S) = 1 + min over actions of the largest L of
    /// a branch; an action with a branch holding all of `set` needs no exception, as it only
    /// decides when `set` is solved anyway). The actions at the angles of `scan`'s hints come
    /// first, then the sweep, which stops at the first action that solves `set` (its angle
    /// becomes a hint). Branches, the largest (likeliest to fail) first, are looked up in
    /// `scan` before the levels.
    fn fails_by_levels(&self, set: StateSet, depth: u16, scan: &mut LevelScan) -> bool {
        let model = self.model;
        let LevelScan {
            starts,
            branches,
            answers,
            hints,
        } = scan;
        let mut solves = |a: &RepresentativeAction| {
            branches.clear();
            model.branch_sets(a.cw, a.ccw, branches);
            if let Some(largest) = (0..branches.len()).max_by_key(|&i| branches[i].len()) {
                branches.swap(0, largest);
            }
            branches.iter().all(|&x| {
                model.is_goal(x)
                    || *answers
                        .entry(x)
                        .or_insert_with(|| self.exactly(x, depth - 1) == Some(true))
            })
        };
        if hints
            .iter()
            .any(|&h| model.overlap_range_at(set, h).is_some_and(|a| solves(&a)))
        {
            return false;
        }
        let mut last = None;
        let solved = model.try_for_each_overlap_range(starts, set, |a| {
            let key = model.branch_key(a.cw, a.ccw);
            if last == Some(key) {
                return ControlFlow::Continue(());
            }
            last = Some(key);
            if solves(&a) {
                ControlFlow::Break(a.theta_rad)
            } else {
                ControlFlow::Continue(())
            }
        });
        match solved {
            ControlFlow::Break(theta) => {
                hints.truncate(HINTS - 1);
                hints.insert(0, theta);
                false
            }
            ControlFlow::Continue(()) => true,
        }
    }

    /// A subset of `set` that needs more than `depth` pushes with the levels answering for
    /// `depth − 1`, where `set` does (`None` where it does not, [`Search::fails_by_levels`]):
    /// each state in turn is left out where the rest still fails (known, or by a scan, an
    /// expansion of the budget each). Any set holding the core fails too (monotonicity), so
    /// the failed family refutes far more sets with it than with `set` (BENCHMARKS.md,
    /// "Diameter plans of many states"). Smaller cores than those of the small-set tables are
    /// not sought.
    ///
    /// The first states tried are mostly left out, so they are tried [`CORE_BLOCK`] at a time
    /// first (fewer on each block that does not fail): where the rest fails without all of a
    /// block, it fails without each of them in turn (it holds the rest), and the core is the
    /// one the states tried one at a time give, found with one scan. Where the rest fails
    /// without the first block, so does `set`, which then needs no scan of its own.
    fn failing_core(
        &mut self,
        set: StateSet,
        depth: u16,
        scan: &mut LevelScan,
    ) -> Option<StateSet> {
        let tabulated = self.tabulated_size();
        let mut core = set;
        // The states the levels' expansions meet least often are left out first: a core of
        // common states lies in more of the sets searched later.
        let mut order: Vec<usize> = set.iter().collect();
        order.sort_by_key(|&s| self.seen[s]);
        let mut block = CORE_BLOCK;
        let mut i = 0;
        let first = &order[..CORE_BLOCK.min(order.len())];
        if first.len() < 2 || !self.fails_without(core, first, depth, tabulated, scan) {
            if !self.fails_by_levels(set, depth, scan) {
                return None;
            }
            block = CORE_BLOCK / 2;
        }
        while i < order.len() {
            if block > 1 && i + 1 < order.len() {
                let tried = &order[i..(i + block).min(order.len())];
                if !self.fails_without(core, tried, depth, tabulated, scan) {
                    block /= 2;
                    continue;
                }
                // The budget is spent as if the states were tried one at a time.
                for &s in tried {
                    let smaller = StateSet(core.0 & !(1u64 << s));
                    if !self.known_to_fail(smaller, depth) && !self.meter.spend() {
                        return Some(core);
                    }
                    core = smaller;
                }
                i += tried.len();
                continue;
            }
            let smaller = StateSet(core.0 & !(1u64 << order[i]));
            i += 1;
            // A goal, or a set with a plan one push shorter, does not fail.
            if smaller.len() <= tabulated
                || self.model.is_goal(smaller)
                || self.exactly(smaller, depth - 1) == Some(true)
            {
                continue;
            }
            if self.known_to_fail(smaller, depth) {
                core = smaller;
                continue;
            }
            if !self.meter.spend() {
                break;
            }
            if self.fails_by_levels(smaller, depth, scan) {
                core = smaller;
            }
        }
        Some(core)
    }

    /// Whether `core` without the states `tried` is larger than the small-set tables' sets
    /// (`tabulated` states), no goal, and needs more than `depth` pushes (known, or by a scan).
    fn fails_without(
        &self,
        core: StateSet,
        tried: &[usize],
        depth: u16,
        tabulated: usize,
        scan: &mut LevelScan,
    ) -> bool {
        let rest = StateSet(tried.iter().fold(core.0, |c, &s| c & !(1u64 << s)));
        rest.len() > tabulated
            && !self.model.is_goal(rest)
            && (self.known_to_fail(rest, depth) || self.fails_by_levels(rest, depth, scan))
    }

    /// Whether every branch set can be brought to a goal within `depth` pushes; sets a cheap
    /// test rejects are looked at first, so no search runs for an action that one of them sinks.
    fn branches_solve(&mut self, children: &[StateSet], depth: u16) -> bool {
        !children.iter().any(|&x| self.known_to_fail(x, depth))
            && children.iter().all(|&x| self.solve(x, depth))
    }

    /// The actions of `set` worth searching at `depth` pushes left, one per distinct outcome
    /// (the largest margin of it), their branch sets appended to `children`. Dropped without
    /// search: actions with a branch holding all of `set` (its plan would be at least as long
    /// as `set`'s, L being monotone, so no shortest plan takes it) and actions with a branch
    /// that a cheap test proves needs more than `depth − 1` pushes.
    fn viable_actions(
        &mut self,
        set: StateSet,
        depth: u16,
        children: &mut Vec<StateSet>,
    ) -> Vec<Viable> {
        let model = self.model;
        let mut viable: Vec<Viable> = Vec::new();
        // The outcome of the previous overlap range (as far as it decides the branches, see
        // `Model::branch_key`) and whether it was kept: neighbouring ranges often share it.
        let mut last: Option<((StateSet, StateSet), bool)> = None;
        model.for_each_overlap_range(set, |a| {
            let key = model.branch_key(a.cw, a.ccw);
            if let Some((k, kept)) = last
                && k == key
            {
                if kept
                    && let Some(v) = viable.last_mut()
                    && a.margin_rad > v.action.margin_rad
                {
                    v.action = a;
                }
                return;
            }
            let first = children.len();
            model.branch_sets(a.cw, a.ccw, children);
            // Distinct branches, largest first: the likeliest to sink the action is searched
            // first.
            children[first..].sort_unstable_by(|x, y| y.len().cmp(&x.len()).then(x.cmp(y)));
            let mut k = first;
            for i in first..children.len() {
                if k == first || children[i] != children[k - 1] {
                    children[k] = children[i];
                    k += 1;
                }
            }
            children.truncate(k);
            let branches = &children[first..];
            let kept = !branches
                .iter()
                .any(|&x| set.is_subset(x) || self.known_to_fail(x, depth - 1));
            if kept {
                viable.push(Viable {
                    action: a,
                    first,
                    count: branches.len(),
                    max_child: branches.iter().map(|x| x.len()).max().unwrap_or(0),
                    total: branches.iter().map(|x| x.len()).sum(),
                });
            } else {
                children.truncate(first);
            }
            last = Some((key, kept));
        });
        // Actions with the same branch sets (from overlap ranges that are not neighbours, or,
        // without direction readings, from different CW/CCW splits of one image) lead to the
        // same plans: keep the largest margin of each.
        let branches = |v: &Viable| &children[v.first..v.first + v.count];
        viable.sort_by(|x, y| {
            branches(x)
                .cmp(branches(y))
                .then(y.action.margin_rad.total_cmp(&x.action.margin_rad))
        });
        viable.dedup_by(|later, earlier| branches(later) == branches(earlier));
        viable
    }

    /// Whether `set` is known to need more than `depth` pushes without searching it: from the
    /// table, the pair bound, the leaf-counting bound or a failed subset.
    fn known_to_fail(&self, set: StateSet, depth: u16) -> bool {
        if self.model.is_goal(set) {
            return false;
        }
        match self.exactly(set, depth) {
            Some(solved) => !solved,
            None => self.bounds(set).lb > depth || self.bound_fails(set, depth),
        }
    }

    /// Whether a bound proves that `set` needs more than `depth` pushes: a pair, triple or
    /// quadruple inside it that does, too many states no `depth` pushes can merge, or a larger
    /// subset known to.
    fn bound_fails(&self, set: StateSet, depth: u16) -> bool {
        self.small_set_fails(set, depth)
            || self.leaves.as_ref().is_some_and(|l| l.fails(set, depth))
            || self.contains_failed(set, depth)
    }

    /// Whether some pair, triple or quadruple inside `set` is known to need more than `depth`
    /// pushes (see `far`, `far3`, `far4`).
    fn small_set_fails(&self, set: StateSet, depth: u16) -> bool {
        let k = usize::from(depth);
        if k >= PAIR_DEPTHS || self.far.is_empty() {
            return false;
        }
        if depth < self.small_max[0]
            && set
                .iter()
                .any(|a| self.far.get(a).is_some_and(|f| f[k] & set.0 != 0))
        {
            return true;
        }
        if self.far3.is_empty() || depth >= self.small_max[1].max(self.small_max[2]) {
            return false;
        }
        let n = self.model.n();
        let mut firsts = set.0;
        while firsts != 0 {
            let a = firsts.trailing_zeros() as usize;
            firsts &= firsts - 1;
            let mut seconds = firsts;
            while seconds != 0 {
                let b = seconds.trailing_zeros() as usize;
                seconds &= seconds - 1;
                if self.far3[a * n + b][k] & set.0 != 0 {
                    return true;
                }
                if self.far4.is_empty() {
                    continue;
                }
                let mut thirds = seconds;
                while thirds != 0 {
                    let c = thirds.trailing_zeros() as usize;
                    thirds &= thirds - 1;
                    if self.far4[(a * n + b) * n + c][k] & set.0 != 0 {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// The exact value of `set` if found within [`PAIR_DEPTHS`] − 1 pushes, else a proven
    /// lower bound: L > `PAIR_DEPTHS − 1` when the exhaustive search found no plan, the bound
    /// proven so far when the budget cut it short.
    fn small_set_bound(&mut self, set: StateSet) -> u16 {
        let cap = (PAIR_DEPTHS - 1) as u16;
        match self.value(set, cap) {
            Value::Optimal(v) => v,
            Value::NoPlan => cap + 1,
            Value::BudgetSpent { lower_bound } => lower_bound,
        }
    }

    /// Tabulates the optimal values of every pair of states (`far`) and, for a search that
    /// may go `deep` pushes ([`DEEP_SEARCH_PUSHES`] or more), of every triple (`far3`) and
    /// quadruple (`far4`), where there are at most [`MAX_SMALL_SETS`] of them. Their searches only meet sets of their own size or smaller,
    /// so the work stays polynomial: C(n, k) small sets.
    fn init_small_sets(&mut self, deep: bool) {
        if self.small_sets_ready {
            return;
        }
        self.small_sets_ready = true;
        let n = self.model.n().min(64);
        let mark = |rows: &mut [u64; PAIR_DEPTHS], lb: u16, bit: usize| {
            for (k, row) in rows.iter_mut().enumerate() {
                if usize::from(lb) > k {
                    *row |= 1u64 << bit;
                }
            }
        };
        let mut far = vec![[0u64; PAIR_DEPTHS]; n];
        for a in 0..n {
            for b in a + 1..n {
                let lb = self.small_set_bound(StateSet::single(a).with(b));
                self.small_max[0] = self.small_max[0].max(lb);
                mark(&mut far[a], lb, b);
                mark(&mut far[b], lb, a);
            }
        }
        self.far = far;
        let choose = |k: usize| (0..k).fold(1usize, |c, i| c * (n - i) / (i + 1));
        if !deep || n < 3 || choose(3) > MAX_SMALL_SETS {
            return;
        }
        // Rows filled so far already bound the later triple searches.
        self.far3 = vec![[0u64; PAIR_DEPTHS]; n * n];
        for a in 0..n {
            for b in a + 1..n {
                for c in b + 1..n {
                    let lb = self.small_set_bound(StateSet::from_ids([a, b, c]));
                    self.small_max[1] = self.small_max[1].max(lb);
                    mark(&mut self.far3[a * n + b], lb, c);
                    mark(&mut self.far3[a * n + c], lb, b);
                    mark(&mut self.far3[b * n + c], lb, a);
                }
            }
        }
        if choose(4) > MAX_SMALL_SETS {
            return;
        }
        self.far4 = vec![[0u64; PAIR_DEPTHS]; n * n * n];
        for a in 0..n {
            for b in a + 1..n {
                for c in b + 1..n {
                    for d in c + 1..n {
                        let lb = self.small_set_bound(StateSet::from_ids([a, b, c, d]));
                        self.small_max[2] = self.small_max[2].max(lb);
                        mark(&mut self.far4[(a * n + b) * n + c], lb, d);
                        mark(&mut self.far4[(a * n + b) * n + d], lb, c);
                        mark(&mut self.far4[(a * n + c) * n + d], lb, b);
                        mark(&mut self.far4[(b * n + c) * n + d], lb, a);
                    }
                }
            }
        }
    }

    /// Records that `set` needs more than `depth` pushes: its own lower bound, and `core` (a
    /// subset that needs as many, `set` itself or a failing core) for the superset test.
    fn note_failure(&mut self, set: StateSet, core: StateSet, depth: u16) {
        let b = self.bounds(set);
        self.bounds.insert(
            set,
            Bounds {
                lb: depth + 1,
                ub: b.ub,
            },
        );
        self.note_failed(core, depth);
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
    /// Sets as small as the tabulated ones are left out: their tables (or, while they are
    /// filled, the exact table of bounds) already answer for them.
    fn note_failed(&mut self, set: StateSet, depth: u16) {
        if set.len() > self.tabulated_size() {
            self.failed.insert(set.0, depth);
        }
    }

    /// The size of the largest sets the small-set tables hold (quadruples, triples or pairs).
    fn tabulated_size(&self) -> usize {
        if !self.far4.is_empty() {
            4
        } else if !self.far3.is_empty() {
            3
        } else {
            2
        }
    }

    /// Remembers that `set` has a plan of at most `depth` pushes, for the subset test.
    fn note_solved(&mut self, set: StateSet, depth: u16) {
        let outside = self.model.all_states().0 & !set.0;
        self.solved.insert(outside, u16::MAX - depth);
    }

    /// Whether `set` contains a set known to need more than `depth` pushes.
    fn contains_failed(&self, set: StateSet, depth: u16) -> bool {
        self.failed.any_inside(set.0, depth)
    }

    /// Whether `set` lies inside a set known to have a plan of at most `depth` pushes.
    fn within_solved(&self, set: StateSet, depth: u16) -> bool {
        let outside = self.model.all_states().0 & !set.0;
        self.solved.any_inside(outside, u16::MAX - depth)
    }

    /// Builds the bounds the search takes from small sets (the leaf-counting bound and the
    /// tables of pairs, and for a search whose plans may be `cap` ≥ [`DEEP_SEARCH_PUSHES`]
    /// pushes long, triples and quadruples), within the current meter; the first
    /// [`Search::value`] does it otherwise.
    pub fn prepare(&mut self, cap: u16) {
        if !self.small_sets_ready {
            self.leaves = Some(LeafBound::new(self.model));
            self.init_small_sets(cap >= DEEP_SEARCH_PUSHES);
        }
    }

    /// The optimal number of pushes L(set), searching depths up to `cap` by iterative
    /// deepening: every depth below the one being searched is refuted, so when the budget runs
    /// out that depth is a proven lower bound.
    pub fn value(&mut self, set: StateSet, cap: u16) -> Value {
        if self.model.is_goal(set) {
            return Value::Optimal(0);
        }
        if let Some(levels) = &self.exact {
            if let Some(v) = levels.value(set) {
                return if v <= cap {
                    Value::Optimal(v)
                } else {
                    Value::NoPlan
                };
            }
            if levels.solves(set, cap) == Some(false) {
                return Value::NoPlan;
            }
        }
        self.prepare(cap);
        let mut d = self.bounds(set).lb;
        while d <= cap {
            if self.solve(set, d) {
                return Value::Optimal(d);
            }
            if self.meter.is_spent() {
                return Value::BudgetSpent { lower_bound: d };
            }
            d = self.bounds(set).lb.max(d + 1);
        }
        Value::NoPlan
    }

    /// The length of the shortest plan for `set` that the search knows of (pushes): 0 for a
    /// goal, else the smaller of its proven upper bound (from a solved search or the greedy
    /// plan) and the levels' exact value; `None` where neither is known.
    pub fn known_plan_length(&self, set: StateSet) -> Option<u16> {
        if self.model.is_goal(set) {
            return Some(0);
        }
        let ub = self.bounds(set).ub;
        let exact = self.exact.as_ref().and_then(|l| l.value(set));
        let known = exact.map_or(ub, |v| v.min(ub));
        (known != u16::MAX).then_some(known)
    }

    /// Whether `set` has a plan of at most `depth` pushes, where that is known without
    /// searching it: a goal, the levels, its bounds, the small-set and leaf-counting bounds, a
    /// failed subset or a solved superset (whose bound is then recorded as `set`'s own).
    fn known_answer(&mut self, set: StateSet, depth: u16) -> Option<bool> {
        if self.model.is_goal(set) {
            return Some(true);
        }
        if let Some(solved) = self.exactly(set, depth) {
            return Some(solved);
        }
        let b = self.bounds(set);
        if b.ub <= depth {
            return Some(true);
        }
        if b.lb > depth || self.bound_fails(set, depth) {
            return Some(false);
        }
        if self.within_solved(set, depth) {
            self.set_ub(set, depth);
            return Some(true);
        }
        None
    }

    /// Fills `decisions` with a plan for `set` no longer than its known plan length
    /// ([`Search::known_plan_length`]), from what the search proved so far and without
    /// searching: at each set the action of largest margin whose every branch is known to have
    /// a plan one push shorter. Sets already in `decisions` keep their action. `false` (and
    /// `decisions` as before) where some set of the plan has no such action, which only
    /// happens where a bound came from a superset the search no longer remembers.
    pub fn extract_known(&mut self, set: StateSet, decisions: &mut Decisions) -> bool {
        let Some(depth) = self.known_plan_length(set) else {
            return false;
        };
        let mut journal = Journal::default();
        self.extract_within(set, depth, decisions, &mut journal)
    }

    /// [`Search::extract_known`] for a set known to have a plan of at most `depth` pushes.
    fn extract_within(
        &mut self,
        set: StateSet,
        depth: u16,
        decisions: &mut Decisions,
        journal: &mut Journal,
    ) -> bool {
        if self.model.is_goal(set) {
            return true;
        }
        if decisions.contains_key(&set) {
            // A set still being planned further up would make the plan a cycle.
            return !journal.open.contains(&set);
        }
        // Each set is planned within its own best known length, however much its parent left:
        // another branch may reach it with less.
        let depth = self.known_plan_length(set).map_or(depth, |k| k.min(depth));
        if depth == 0 || journal.failed.get(&set).is_some_and(|&d| d >= depth) {
            return false;
        }
        let mut children = Vec::new();
        let mut viable = self.viable_actions(set, depth, &mut children);
        viable.sort_by(|a, b| b.action.margin_rad.total_cmp(&a.action.margin_rad));
        for v in viable {
            let branches = children[v.first..v.first + v.count].to_vec();
            if branches.iter().any(|b| journal.open.contains(b))
                || !branches
                    .iter()
                    .all(|&b| self.known_answer(b, depth - 1) == Some(true))
            {
                continue;
            }
            let mark = journal.added.len();
            decisions.insert(set, v.action);
            journal.added.push(set);
            journal.open.insert(set);
            let planned = branches
                .iter()
                .all(|&b| self.extract_within(b, depth - 1, decisions, journal));
            journal.open.remove(&set);
            if planned {
                return true;
            }
            // Undo what this attempt decided: a set left half planned would look planned.
            for s in journal.added.drain(mark..) {
                decisions.remove(&s);
            }
        }
        journal.failed.insert(set, depth);
        false
    }

    /// Fills `decisions` with an optimal plan for `set`, whose optimal length is `depth`: at
    /// each set the action of largest margin among those that achieve its optimal length, and
    /// each branch planned optimally in turn.
    pub fn extract(&mut self, set: StateSet, depth: u16, decisions: &mut Decisions) {
        if self.model.is_goal(set) || decisions.contains_key(&set) {
            return;
        }
        let mut children = Vec::new();
        let mut viable = self.viable_actions(set, depth, &mut children);
        // Among equally short actions the largest margin wins.
        viable.sort_by(|a, b| b.action.margin_rad.total_cmp(&a.action.margin_rad));
        for v in viable {
            let branches = &children[v.first..v.first + v.count];
            if self.branches_solve(branches, depth - 1) {
                decisions.insert(set, v.action);
                for &child in branches {
                    if let Value::Optimal(d) = self.value(child, depth - 1) {
                        self.extract(child, d, decisions);
                    }
                }
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::levels::LEVEL_BUDGET;
    use crate::levels::tests::{model, rough_disc, subsets};
    use crate::sensor::SensorModel;

    /// What the search remembers of a set that fails where the levels answer for its branches
    /// is a failing core: it lies inside the set, needs as many pushes by the complete levels
    /// (backward induction, which never searches), is often smaller, and is the core that
    /// leaving its states out one at a time by those levels gives.
    #[test]
    fn failing_cores_fail_too() {
        let sensor = SensorModel::Diameter { delta_m: 0.0004 };
        let p = model(&rough_disc(19, 0.03, 2), sensor);
        let all = p.all_states();
        // ok: a test of a generated part, whose levels always build.
        let full = Levels::build(&p, &[all], 64, u64::MAX).expect("levels");
        // G_0 and G_1 only: they answer for the branches of a set at two pushes.
        // ok: as above.
        let cut = Levels::build(&p, &[all], 1, LEVEL_BUDGET).expect("levels");
        let mut search = Search::with_levels(&p, cut);
        search.prepare(8);
        let (mut failing, mut smaller) = (0, 0);
        for set in subsets(p.n(), 400) {
            if p.is_goal(set) {
                continue;
            }
            let mut scan = LevelScan::default();
            scan.reset(&p, set);
            let fails = search.fails_by_levels(set, 2, &mut scan);
            assert_eq!(fails, full.solves(set, 2) == Some(false), "{set}");
            let core = search.failing_core(set, 2, &mut scan);
            assert_eq!(core.is_some(), fails, "{set}");
            let Some(core) = core else {
                continue;
            };
            failing += 1;
            assert!(core.is_subset(set), "{core} ⊄ {set}");
            assert_eq!(full.solves(core, 2), Some(false), "core {core} of {set}");
            smaller += usize::from(core != set);
            // Leaving states out several at a time gives the core of leaving them out one at a
            // time, in the same order, as the complete levels tell.
            let mut order: Vec<usize> = set.iter().collect();
            order.sort_by_key(|&s| search.seen[s]);
            let one_at_a_time = order.into_iter().fold(set, |core, s| {
                let without = StateSet(core.0 & !(1u64 << s));
                let fails = without.len() > search.tabulated_size()
                    && !p.is_goal(without)
                    && full.solves(without, 2) == Some(false);
                if fails { without } else { core }
            });
            assert_eq!(core, one_at_a_time, "core of {set}");
        }
        assert!(
            failing > 20 && smaller > failing / 2,
            "{smaller} of {failing}"
        );
    }
}
