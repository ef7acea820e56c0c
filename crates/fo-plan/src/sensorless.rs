//! Sensorless search (Goldberg's setting, DESIGN.md: at most 2n − 1 pushes): the shortest
//! action sequence when nothing is read, by iterative deepening bounded by the collapse
//! distances of arcs (to one state) or breadth-first over sets (to a symmetry class).

use std::collections::HashMap;
use std::sync::OnceLock;

use crate::arcs::{Arc, for_each_image, gap_arcs};
use crate::budget::Meter;
use crate::error::PlanError;
use crate::model::{GoalKind, Model, RepresentativeAction};
use crate::set::StateSet;

/// The shortest action sequence, ignoring readings, from `start` to a set for which `done`
/// holds: each step's action with the set it leaves. A set that contains one already reached
/// is pruned (a plan for it also orients the smaller set). `None` if none within `max_len`.
pub(crate) fn shortest_sequence(
    model: &Model,
    start: StateSet,
    done: impl Fn(StateSet) -> bool,
    max_len: usize,
) -> Option<Vec<(RepresentativeAction, StateSet)>> {
    if done(start) {
        return Some(Vec::new());
    }
    let mut parent: HashMap<StateSet, (StateSet, RepresentativeAction)> = HashMap::new();
    let mut visited: Vec<u64> = vec![start.0];
    let mut frontier = vec![start];
    let mut actions = Vec::new();
    for _ in 0..max_len {
        let mut next = Vec::new();
        for &set in &frontier {
            model.representative_actions(set, &mut actions);
            actions.sort_by(|a, b| b.margin_rad.total_cmp(&a.margin_rad));
            for a in &actions {
                let image = a.cw | a.ccw;
                if visited.iter().any(|&v| v & !image.0 == 0) {
                    continue; // contains (or equals) a set already reached
                }
                visited.push(image.0);
                parent.insert(image, (set, *a));
                if done(image) {
                    let mut path = vec![(*a, image)];
                    let mut cur = set;
                    while cur != start {
                        let (prev, act) = *parent.get(&cur)?;
                        path.push((act, cur));
                        cur = prev;
                    }
                    path.reverse();
                    return Some(path);
                }
                next.push(image);
            }
        }
        if next.is_empty() {
            return None;
        }
        frontier = next;
    }
    None
}

/// The fewest blind pushes that collapse each arc of states to one state (see
/// [`crate::arcs`]): one backward breadth-first search from the single states over the graph
/// of arc images, at most n² arcs with the overlap ranges of their two end states each. A
/// sequence leaves one state of a set exactly when it collapses one of the set's gap arcs, so
/// the set's gap arcs bound its shortest sensorless plan from below (and give it, where the
/// set's own overlap ranges are as good as those of the arcs' end states).
#[derive(Clone)]
pub(crate) struct ArcDistances {
    n: usize,
    /// `pushes[head · n + len]`: the fewest pushes that collapse arc (head, len);
    /// `u16::MAX` where none do.
    pushes: Vec<u16>,
}

impl std::fmt::Debug for ArcDistances {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The table itself (n² entries) is left out of the debug output.
        f.debug_struct("ArcDistances")
            .field("n", &self.n)
            .finish_non_exhaustive()
    }
}

impl ArcDistances {
    pub fn new(model: &Model) -> Self {
        let n = model.n();
        let index = |(head, len): Arc| head * n + len;
        // sources[i]: the arcs that one push takes to arc i.
        let mut sources: Vec<Vec<u32>> = vec![Vec::new(); n * n];
        for head in 0..n {
            for len in 1..n {
                let arc = (head, len);
                for_each_image(model, arc, |_, image| {
                    sources[index(image)].push(index(arc) as u32);
                });
            }
        }
        let mut pushes = vec![u16::MAX; n * n];
        let mut frontier: Vec<usize> = (0..n).map(|head| index((head, 0))).collect();
        for &i in &frontier {
            pushes[i] = 0;
        }
        let mut d = 0;
        while !frontier.is_empty() {
            d += 1;
            let mut next = Vec::new();
            for &t in &frontier {
                for &s in &sources[t] {
                    let s = s as usize;
                    if pushes[s] == u16::MAX {
                        pushes[s] = d;
                        next.push(s);
                    }
                }
            }
            frontier = next;
        }
        Self { n, pushes }
    }

    fn pushes(&self, (head, len): Arc) -> u16 {
        self.pushes
            .get(head * self.n + len)
            .copied()
            .unwrap_or(u16::MAX)
    }

    /// The fewest pushes that collapse some gap arc of `set` (see [`gap_arcs`]): a lower bound
    /// on its blind plans to one state, `u16::MAX` when no gap arc collapses. A sequence whose
    /// actions are overlap ranges of `set` (and of its images) at least as wide as the model
    /// asks is one of actions on the two end states of a gap arc too (their overlap ranges hold
    /// those of the whole set), so no such sequence is shorter.
    pub fn lower_bound(&self, set: StateSet) -> u16 {
        gap_arcs(set, self.n)
            .map(|a| self.pushes(a))
            .min()
            .unwrap_or(u16::MAX)
    }
}

/// The arc distances of one model, built when first needed and then shared by every
/// sensorless search of that model (its owner keeps one per model, and a fresh one when the
/// model changes).
#[derive(Debug, Clone, Default)]
pub(crate) struct ArcCache(OnceLock<ArcDistances>);

impl ArcCache {
    /// The arc distances of `model`, built on first use.
    pub fn get(&self, model: &Model) -> &ArcDistances {
        self.0.get_or_init(|| ArcDistances::new(model))
    }
}

/// Iterative-deepening search for the shortest blind sequence from a set to one state, with
/// [`ArcDistances::lower_bound`] as its admissible bound. Where the set's own overlap ranges are
/// as wide as its arcs' (always when every range is an action, up to ranges narrower than
/// [`crate::MIN_OVERLAP_WIDTH_RAD`]) the bound is met and the search runs straight down; a
/// minimum margin can leave a set fewer actions than its gap arcs, and then the search looks
/// further.
struct ToOneState<'a> {
    model: &'a Model,
    arcs: &'a ArcDistances,
    /// Per set, the largest budget it was proven not to reach one state within.
    failed: HashMap<StateSet, u16>,
    /// The search budget: each set expanded spends an expansion.
    meter: &'a mut Meter,
    path: Vec<RepresentativeAction>,
}

/// Why a blind search stopped without a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct OutOfBudget;

/// What a budgeted blind search found.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Blind {
    /// The shortest sequence (proven).
    Shortest(Vec<RepresentativeAction>),
    /// The budget ran out: no sequence is shorter than `lower_bound` pushes (proven).
    BudgetSpent {
        /// A proven lower bound on the sequence's length.
        lower_bound: u16,
    },
}

impl ToOneState<'_> {
    /// Whether `set` reaches one state within `budget` pushes; the actions taken are pushed on
    /// `path`. Among the images the bound still allows, those of larger margin are tried first.
    fn reaches(&mut self, set: StateSet, budget: u16) -> Result<bool, OutOfBudget> {
        if set.len() <= 1 {
            return Ok(true);
        }
        if self.arcs.lower_bound(set) > budget
            || self.failed.get(&set).is_some_and(|&b| b >= budget)
        {
            return Ok(false);
        }
        if !self.meter.spend() {
            return Err(OutOfBudget);
        }
        // One action per image (the largest margin of it); an image holding all of `set` is no
        // progress (a plan for it would orient `set` as well, L being monotone).
        let mut actions: Vec<RepresentativeAction> = Vec::new();
        self.model
            .for_each_overlap_range(set, |a| match actions.last_mut() {
                // Neighbouring ranges often share their image.
                Some(last) if last.cw | last.ccw == a.cw | a.ccw => {
                    if a.margin_rad > last.margin_rad {
                        *last = a;
                    }
                }
                _ => actions.push(a),
            });
        actions.sort_by(|a, b| {
            (a.cw | a.ccw)
                .cmp(&(b.cw | b.ccw))
                .then(b.margin_rad.total_cmp(&a.margin_rad))
        });
        actions.dedup_by(|later, earlier| later.cw | later.ccw == earlier.cw | earlier.ccw);
        actions.retain(|a| {
            let image = a.cw | a.ccw;
            !set.is_subset(image) && self.arcs.lower_bound(image) < budget
        });
        actions.sort_by(|a, b| b.margin_rad.total_cmp(&a.margin_rad));
        for a in actions {
            self.path.push(a);
            if self.reaches(a.cw | a.ccw, budget - 1)? {
                return Ok(true);
            }
            self.path.pop();
        }
        self.failed.insert(set, budget);
        Ok(false)
    }
}

/// The shortest blind sequence from `start` to one state whose every action is an overlap
/// range of the set it acts on (so its margin is at least the model's minimum); `None` if
/// none within `max_len` pushes. Iterative deepening: when `meter` runs out at some length,
/// every shorter one is refuted.
fn to_one_state(
    model: &Model,
    arcs: &ArcCache,
    start: StateSet,
    max_len: usize,
    meter: &mut Meter,
) -> Option<Blind> {
    let arcs = arcs.get(model);
    let mut search = ToOneState {
        model,
        arcs,
        failed: HashMap::new(),
        meter,
        path: Vec::new(),
    };
    let max_len = u16::try_from(max_len).unwrap_or(u16::MAX);
    let mut budget = arcs.lower_bound(start);
    while budget <= max_len {
        search.path.clear();
        match search.reaches(start, budget) {
            Ok(true) => return Some(Blind::Shortest(search.path)),
            Ok(false) => budget += 1,
            Err(OutOfBudget) => {
                return Some(Blind::BudgetSpent {
                    lower_bound: budget,
                });
            }
        }
    }
    None
}

/// The shortest sensorless action sequence from `start` to a goal, each action an overlap range
/// of the set it acts on: by sets bounded by arcs when the goal is one state, by sets
/// breadth-first when it is a symmetry class (that search takes no budget: its frontier is an
/// antichain of sets, each a push's image). [`PlanError::NoPlan`] when there is none within
/// `max_len` pushes; [`Blind::BudgetSpent`] when `meter` ran out first.
pub(crate) fn sensorless_search(
    model: &Model,
    arcs: &ArcCache,
    start: StateSet,
    max_len: usize,
    meter: &mut Meter,
) -> Result<Blind, PlanError> {
    let found = if model.goal_kind() == GoalKind::State {
        to_one_state(model, arcs, start, max_len, meter)
    } else {
        shortest_sequence(model, start, |s| model.is_goal(s), max_len)
            .map(|seq| Blind::Shortest(seq.into_iter().map(|(a, _)| a).collect()))
    };
    found.ok_or(PlanError::NoPlan {
        states: start,
        max_pushes: max_len,
    })
}

/// The shortest sensorless action sequence from `start` to a goal (see [`sensorless_search`]),
/// searched without a budget.
pub(crate) fn sensorless_plan(
    model: &Model,
    arcs: &ArcCache,
    start: StateSet,
    max_len: usize,
) -> Result<Vec<RepresentativeAction>, PlanError> {
    match sensorless_search(model, arcs, start, max_len, &mut Meter::unlimited())? {
        Blind::Shortest(seq) => Ok(seq),
        // An unlimited meter never runs out; were it to, there is no sequence to give.
        Blind::BudgetSpent { .. } => Err(PlanError::NoPlan {
            states: start,
            max_pushes: max_len,
        }),
    }
}

/// The action of `set`'s own representative actions with the same outcome on `set` as
/// `theta_rad` (the one of largest margin), so that the rotation sits in the middle of an
/// overlap range of every state of the set; `None` when no overlap range of `set` with that
/// outcome is an action (narrower than the model's minimum width). A subset of a set that
/// `theta_rad` is an action of always has one: its overlap ranges hold the set's.
pub(crate) fn recenter(
    model: &Model,
    set: StateSet,
    theta_rad: f64,
) -> Option<RepresentativeAction> {
    let (mut cw, mut ccw) = (StateSet::EMPTY, StateSet::EMPTY);
    for i in set.iter() {
        if let Some((t, d)) = model.transition(i, theta_rad) {
            match d {
                fo_geom::Rotation::Cw => cw = cw.with(t),
                fo_geom::Rotation::Ccw => ccw = ccw.with(t),
            }
        }
    }
    let mut actions = Vec::new();
    model.representative_actions(set, &mut actions);
    actions.into_iter().find(|a| a.cw == cw && a.ccw == ccw)
}
