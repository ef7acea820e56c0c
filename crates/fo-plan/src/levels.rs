//! Exact optimal plan lengths by backward induction, for models with one reading channel
//! (`none`, `diameter`): the L(S) of the AND/OR search (paper §5.1) computed bottom-up for all
//! state sets at once.
//!
//! Let G_k be the sets with a plan of at most k pushes. G_k is closed under subsets (a plan
//! for a set orients each of its subsets), so it is kept as its maximal sets, an antichain.
//! G_0 is the goal classes' subsets. A set S lies in G_{k+1} when it lies in G_k or some
//! action's image f(S) is *k-solvable*: every branch of f(S), a maximal set of states with
//! shared readings (paper §4.2), lies in G_k. Each such branch lies in f(S) ∩ Q for a
//! maximal set Q of all states' readings, and each f(S) ∩ Q lies in a branch; G_k being
//! closed under subsets, f(S) is k-solvable exactly when f(S) ∩ Q ∈ G_k for every such Q.
//! The k-solvable images are again closed under subsets; their maximal ones are the sets
//! ⋂_Q (M_Q ∪ ¬Q) over choices of maximal sets M_Q of G_k. The largest S whose image under
//! one action fits such an image I is the preimage f⁻¹(I), so the maximal sets of G_{k+1}
//! are the maximal ones among G_k's and these preimages.
//!
//! The actions of a set S are its overlap ranges (paper §4.5) at least as wide as the model
//! asks (twice its minimum margin): across one, each state of S goes to the same state. They
//! are found as windows of that width starting at the endpoints of all states' sensor action
//! ranges (see [`Sweep`]). As the angle sweeps, one state's target changes per endpoint, so the
//! preimages of one image over all actions cost one bit update each.
//!
//! Near-blind sensors (a few states with separable widths) keep these antichains small where
//! top-down search is slowest: plans are long and few sets can be refuted by small subsets.
//! A work budget stops the induction where the antichains grow (a level it could not pay for
//! at the rate the last ones grew is not begun); the search then answers the deeper questions,
//! and the induction can be resumed with more work ([`Levels::grow`]). The antichains are kept
//! in a [`Cover`] index, which answers "does some maximal set contain this one" a block of 64
//! sets at a time.

use std::f64::consts::TAU;

use crate::cover::Cover;
use crate::model::{Endpoint, Model};
use crate::set::StateSet;

/// Work (candidate sets, preimage bit updates and subset tests, a unit per block of 64 sets
/// tested against) the first round of induction may spend (what it costs in time, and how
/// much of it the many-state parts use: BENCHMARKS.md, "The many-state rough discs").
pub(crate) const LEVEL_BUDGET: u64 = 10_000_000;

/// Work a second round of induction may spend, where a short search with the first round's
/// levels did not settle the plan ([`crate::optimal`]): deeper levels cost more to build and
/// save the search far more (BENCHMARKS.md, "Diameter plans of many states").
pub(crate) const DEEP_LEVEL_BUDGET: u64 = 100_000_000;

/// The exact families G_0, G_1, … of one planning model, each as its maximal sets.
#[derive(Debug, Clone)]
pub(crate) struct Levels {
    /// `levels[k]`: the maximal sets with a plan of at most k pushes, largest first, indexed
    /// for the superset query.
    levels: Vec<Cover>,
    /// Whether the last level is closed: no set outside it has a plan of any length.
    closed: bool,
}

impl Levels {
    /// Builds the levels until every set of `targets` lies in one, the family stops growing,
    /// `max_pushes` levels past G_0 are built or `budget` is spent (the levels built so far
    /// are kept: the search can take their exact answers for its shallow questions). `None`
    /// for models with more than one reading channel (`direction`, `force`: the images of the
    /// two directions combine, and the antichains grow with their product).
    pub fn build(
        model: &Model,
        targets: &[StateSet],
        max_pushes: u16,
        budget: u64,
    ) -> Option<Self> {
        // The sweep follows each state's own transitions; centre-of-mass variants close their
        // images over hull edges, which it does not.
        if model.is_variants() {
            return None;
        }
        model.single_channel_cliques()?;
        Sweep::new(model)?;
        let goals: Vec<u64> = (0..model.n()).map(|i| model.goal_class(i).0).collect();
        let mut levels = Self {
            levels: vec![Cover::rarest_first(maximal(goals, &mut Work(u64::MAX))?)],
            closed: false,
        };
        levels.grow(model, targets, max_pushes, budget);
        Some(levels)
    }

    /// Whether [`Levels::grow`] could add a level: the last one is not closed, does not hold
    /// every set of `targets` and is not `max_pushes` deep.
    pub fn may_grow(&self, targets: &[StateSet], max_pushes: u16) -> bool {
        !self.closed
            && self.levels.len() <= usize::from(max_pushes)
            && self
                .levels
                .last()
                .is_some_and(|last| !targets.iter().all(|t| last.covers(t.0)))
    }

    /// Builds further levels (see [`Levels::build`]) within `budget` more work.
    pub fn grow(&mut self, model: &Model, targets: &[StateSet], max_pushes: u16, budget: u64) {
        let (Some(cliques), Some(sweep)) = (model.single_channel_cliques(), Sweep::new(model))
        else {
            return;
        };
        let all = model.all_states().0;
        let mut work = Work(budget);
        let levels = &mut self.levels;
        // The work the last two levels took. A level costs at least as many times more than
        // the one before as that one cost more than its predecessor, or as the family grew
        // (the last level's sets are what the next one is built from); a level the budget left
        // cannot pay for at that rate is not begun (its work would be lost).
        let mut costs: [Option<u64>; 2] = [None, None];
        while let Some(last) = levels.last() {
            if self.closed
                || targets.iter().all(|t| last.covers(t.0))
                || levels.len() > usize::from(max_pushes)
            {
                break;
            }
            if let Some(cost) = costs[1] {
                let before = levels.len().checked_sub(2).and_then(|k| levels.get(k));
                let grew = before.map_or(1, |b| {
                    (last.members().len() as u64).div_ceil(b.members().len().max(1) as u64)
                });
                let rate = costs[0].map_or(1, |c| cost.div_ceil(c.max(1)));
                if cost.saturating_mul(grew.max(rate).max(1)) > work.0 {
                    break;
                }
            }
            let left = work.0;
            let Some(next) = next_level(last, &cliques, &sweep, all, &mut work) else {
                break; // the budget is spent: the levels so far stay exact
            };
            costs = [costs[1], Some(left - work.0)];
            if next == last.members() {
                self.closed = true;
                break;
            }
            levels.push(Cover::rarest_first(next));
        }
    }

    /// Whether the levels give the optimal number of pushes of each of `sets`, or tell that
    /// it has no plan of at most `depth` pushes (the induction got that far, or closed,
    /// before its budget was spent).
    pub fn decide_within(&self, sets: &[StateSet], depth: u16) -> bool {
        sets.iter()
            .all(|&s| self.value(s).is_some() || self.solves(s, depth).is_some())
    }

    /// Whether `set` has a plan of at most `depth` pushes; `None` where the levels built do
    /// not tell (deeper than the last one, which is not closed) and for the empty set (no
    /// branch is empty; the search does not call it a goal).
    pub fn solves(&self, set: StateSet, depth: u16) -> Option<bool> {
        if set.is_empty() {
            return None;
        }
        let k = usize::from(depth);
        match self.levels.get(k) {
            Some(level) => Some(level.covers(set.0)),
            None if self.closed => self.levels.last().map(|l| l.covers(set.0)),
            None => None,
        }
    }

    /// Whether [`Levels::solves`] answers for every non-empty set at `depth` pushes: the
    /// levels reach that deep, or the last one is closed.
    pub fn answers(&self, depth: u16) -> bool {
        self.closed || usize::from(depth) < self.levels.len()
    }

    /// The optimal number of pushes of `set` when the levels built hold it (never for the
    /// empty set).
    pub fn value(&self, set: StateSet) -> Option<u16> {
        if set.is_empty() {
            return None;
        }
        let k = self.levels.partition_point(|l| !l.covers(set.0));
        (k < self.levels.len()).then(|| u16::try_from(k).unwrap_or(u16::MAX))
    }
}

/// The maximal sets of G_{k+1} from those of G_k (`last`); `None` when `work` runs out.
fn next_level(
    last: &Cover,
    cliques: &[u64],
    sweep: &Sweep,
    all: u64,
    work: &mut Work,
) -> Option<Vec<u64>> {
    let mut candidates = last.members().to_vec();
    for image in solvable_images(last, cliques, all, work)? {
        sweep.preimages(image, &mut candidates, work)?;
    }
    maximal(candidates, work)
}

/// Whether `set` lies inside one of the sets of `level` (sorted largest first).
#[cfg(test)]
fn covers(level: &[u64], set: u64) -> bool {
    let size = set.count_ones();
    level
        .iter()
        .take_while(|m| m.count_ones() >= size)
        .any(|&m| set & !m == 0)
}

/// The work left of a budget; spending past it ends the induction.
struct Work(u64);

impl Work {
    fn spend(&mut self, units: usize) -> Option<()> {
        self.0 = self.0.checked_sub(units as u64)?;
        Some(())
    }
}

/// The maximal sets among `sets`, largest first (ties by value, so equal families compare
/// equal). Each set is kept unless one kept before (at least as large) contains it, found
/// through the [`Cover`] index; a query costs a unit of work per block of 64 kept sets.
fn maximal(sets: Vec<u64>, work: &mut Work) -> Option<Vec<u64>> {
    work.spend(sets.len())?;
    let mut kept = Cover::growing_like(&sets);
    // By size, largest first (a set can only lie inside one at least as large), then by
    // value: one key per set, its size counted once.
    let mut keyed: Vec<u128> = sets
        .into_iter()
        .map(|s| u128::from(64 - s.count_ones()) << 64 | u128::from(s))
        .collect();
    keyed.sort_unstable();
    keyed.dedup();
    for key in keyed {
        let s = key as u64;
        work.spend(kept.blocks())?;
        if !kept.covers(s) {
            kept.push(s);
        }
    }
    Some(kept.into_members())
}

/// The maximal k-solvable images given G_k's maximal sets `level`: ⋂_Q (M_Q ∪ ¬Q) over the
/// maximal reading sets Q of all states (`cliques`), built one Q at a time; G_k's own sets
/// are solvable images too (their parts M ∩ Q lie in M), and candidates inside any of them are
/// dropped on the way (what is built from such a candidate stays inside it). A partial image
/// A is refined by Q into (A \ Q) ∪ (A ∩ Q ∩ M) for each M; only the maximal sets among the
/// A ∩ Q ∩ M give maximal refinements, so those are found first.
fn solvable_images(level: &Cover, cliques: &[u64], all: u64, work: &mut Work) -> Option<Vec<u64>> {
    let members = level.members();
    if cliques.iter().all(|&q| q == all) {
        return Some(members.to_vec());
    }
    let mut acc = vec![all];
    let mut parts = Vec::new();
    for &q in cliques {
        // The parts of G_k's sets inside Q: A ∩ Q ∩ M is inside A ∩ Q ∩ M' when M ∩ Q is
        // inside M' ∩ Q, so the maximal parts are enough.
        let traces = Cover::new(maximal(members.iter().map(|&m| m & q).collect(), work)?);
        let mut next = Vec::new();
        for &a in &acc {
            let inside = a & q;
            work.spend(traces.blocks())?;
            parts.clear();
            if traces.covers(inside) {
                // A ∩ Q lies in a part of G_k: A is its own refinement.
                parts.push(inside);
            } else {
                work.spend(traces.members().len())?;
                parts.extend(traces.members().iter().map(|&t| t & inside));
                parts.sort_unstable();
                parts.dedup();
            }
            for part in maximal(std::mem::take(&mut parts), work)? {
                let image = a & !q | part;
                work.spend(level.blocks())?;
                if !level.covers(image) {
                    next.push(image);
                }
            }
        }
        acc = maximal(next, work)?;
    }
    acc.extend_from_slice(members);
    maximal(acc, work)
}

/// The actions of the induction as windows: an action of a set S is an overlap range of S at
/// least w wide (w = [`Model::min_overlap_width_rad`]), across which every state of S keeps
/// its target. Such a range starts at an endpoint p of some state's ranges and holds the window
/// (p, p + w); conversely the states without an endpoint inside (p, p + w) share an overlap
/// range that holds it. So the preimage of an image I under the actions of all sets is, at each
/// endpoint p, {s : no endpoint of s inside (p, p + w), s's target after p in I}: a set S has
/// an action whose image lies in I exactly when S lies in one of them. (A window that starts
/// between endpoints can slide back to the one before it without taking in an endpoint.)
struct Sweep {
    /// Where each state goes in the range that wraps through 2π (the sweep's start).
    start: Vec<u8>,
    /// Per endpoint in increasing angle, the sweep's step there.
    steps: Vec<SweepStep>,
}

/// One endpoint of the [`Sweep`]: a state's target changes, and a window may start.
#[derive(Debug, Clone, Copy)]
struct SweepStep {
    /// The state whose target changes here.
    state: u8,
    /// Its new target.
    to: u8,
    /// At the last endpoint of each angle, the window that starts there: the states with an
    /// endpoint inside it, which do not keep their target across it (`None` elsewhere).
    window: Option<u64>,
}

impl Sweep {
    /// The windows of `model`'s range endpoints.
    fn new(model: &Model) -> Option<Self> {
        let n = model.n();
        let start: Vec<u8> = (0..n)
            .map(|s| model.wrap_target(s))
            .collect::<Option<_>>()?;
        let events = model.endpoints();
        let m = events.len();
        if m == 0 {
            return None;
        }
        let width = model.min_overlap_width_rad();
        let angle = |k: usize| events[k % m].angle_rad + if k >= m { TAU } else { 0.0 };
        // inside[s]: the endpoints of s inside the current window, the indices k + 1 .. end of
        // the endpoint list run twice round (the window may wrap through 2π).
        let mut inside = [0u16; 64];
        let mut moving = 0u64;
        let mut end = 0usize;
        let mut steps = Vec::with_capacity(m);
        for k in 0..m {
            let Endpoint {
                angle_rad: p,
                state,
                to,
            } = events[k];
            // The endpoint itself is the window's start, not inside it.
            if end > k {
                let s = usize::from(state);
                inside[s] -= 1;
                if inside[s] == 0 {
                    moving &= !(1u64 << s);
                }
            } else {
                end = k + 1;
            }
            let last_of_angle = k + 1 == m || events[k + 1].angle_rad > p;
            if last_of_angle {
                // Take in the endpoints after p and less than `width` past it (at most one lap).
                // (Past the last endpoint of p, every angle is above p.)
                while end < k + m && angle(end) - p < width {
                    let s = usize::from(events[end % m].state);
                    inside[s] += 1;
                    moving |= 1u64 << s;
                    end += 1;
                }
            }
            steps.push(SweepStep {
                state,
                to,
                window: last_of_angle.then_some(moving),
            });
        }
        Some(Self { start, steps })
    }

    /// Appends the preimages of `image` at every window (see [`Sweep`]) to `out`, leaving out
    /// each one that lies inside the next window's (the chain of those around the circle ends
    /// in one that is kept).
    fn preimages(&self, image: u64, out: &mut Vec<u64>, work: &mut Work) -> Option<()> {
        work.spend(self.steps.len())?;
        let mut mask = self
            .start
            .iter()
            .enumerate()
            .fold(0u64, |m, (s, &to)| m | (image >> to & 1) << s);
        let (mut first, mut prev): (Option<u64>, Option<u64>) = (None, None);
        let mut kept_any = false;
        for &SweepStep { state, to, window } in &self.steps {
            let bit = 1u64 << state;
            mask = mask & !bit | (image >> to & 1) << state;
            let Some(moving) = window else {
                continue;
            };
            let pre = mask & !moving;
            match prev {
                Some(p) if p & !pre != 0 => {
                    out.push(p);
                    kept_any = true;
                }
                Some(_) => {}
                None => first = Some(pre),
            }
            prev = Some(pre);
        }
        if let (Some(p), Some(f)) = (prev, first)
            && (p & !f != 0 || !kept_any)
        {
            out.push(p);
        }
        Some(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use std::f64::consts::TAU;

    use fo_geom::{Part, PartSpec};
    use nalgebra::Point2;

    use super::*;
    use crate::sensor::SensorModel;

    /// A disc of `vertices` corners with radius `radius_m` roughened by a few per cent and
    /// its centre of mass off centre, so that its stable states are many and its widths
    /// differ by fractions of a millimetre.
    pub(crate) fn rough_disc(vertices: u32, radius_m: f64, seed: u32) -> Part {
        let outline = (0..vertices)
            .map(|j| {
                let wobble = f64::from((j * 7 + seed * 3) % 5) - 2.0;
                let a = TAU * (f64::from(j) + 0.15 * wobble) / f64::from(vertices);
                let r = radius_m * (1.0 + 0.012 * wobble);
                Point2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        Part::new(PartSpec {
            name: "rough disc".into(),
            outline_m: outline,
            center_of_mass_m: Some(Point2::new(0.0006, -0.0003)),
            mass_kg: 0.2,
            friction: 0.4,
        })
        .expect("a valid part")
    }

    /// Pseudo-random subsets of all `n` states with at least two states, the same on every run.
    pub(crate) fn subsets(n: usize, count: u64) -> impl Iterator<Item = StateSet> {
        let all = StateSet::all(n).0;
        (1..=count)
            .map(move |k| {
                let mut x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
                x ^= x >> 29;
                StateSet(x.wrapping_mul(0xBF58_476D_1CE4_E5B9) & all)
            })
            .filter(|s| s.len() >= 2)
    }

    pub(crate) fn model(part: &Part, sensor: SensorModel) -> Model {
        Model::new(&fo_geom::Mechanics::new(part), sensor).expect("a model")
    }

    /// The sweep's preimages of an image are, up to sets inside others, those of every
    /// overlap range of all states taken one by one (the push model's transitions at its
    /// midpoint).
    #[test]
    fn sweep_preimages_are_those_of_every_action() {
        let p = model(&rough_disc(12, 0.02, 1), SensorModel::None);
        let n = p.n();
        let sweep = Sweep::new(&p).expect("no wide runs of narrow ranges");
        let mut work = Work(u64::MAX);
        for image in subsets(n, 30) {
            let mut swept = Vec::new();
            sweep
                .preimages(image.0, &mut swept, &mut work)
                .expect("work");
            let mut direct = Vec::new();
            p.for_each_overlap_range(p.all_states(), |a| {
                let pre = (0..n)
                    .filter(|&s| {
                        p.transition(s, a.theta_rad)
                            .is_some_and(|(t, _)| image.contains(t))
                    })
                    .fold(StateSet::EMPTY, StateSet::with);
                direct.push(pre.0);
            });
            assert_eq!(
                maximal(swept, &mut work),
                maximal(direct, &mut work),
                "image {image}"
            );
        }
    }

    /// A set has an action (an overlap range of its own at least twice the minimum margin
    /// wide) whose image lies in I exactly when it lies in one of the sweep's preimages of I:
    /// checked against each set's own overlap ranges, for images that some of its ranges give
    /// (so that both answers occur).
    #[test]
    fn sweep_preimages_hold_the_sets_with_a_wide_enough_action() {
        let part = rough_disc(12, 0.02, 1);
        let every = model(&part, SensorModel::None);
        let n = every.n();
        let pairs = (0..n).flat_map(|a| (a + 1..n).map(move |b| StateSet::single(a).with(b)));
        let sets: Vec<StateSet> = subsets(n, 40).chain(pairs).collect();
        let mut work = Work(u64::MAX);
        let (mut with, mut without) = (0, 0);
        for margin_deg in [0.0, 0.3, 1.0, 3.0, 8.0] {
            let p = model(&part, SensorModel::None)
                .with_min_margin_rad(f64::to_radians(margin_deg))
                .expect("a margin");
            let sweep = Sweep::new(&p).expect("a sweep");
            for &set in &sets {
                let mut images = Vec::new();
                every.for_each_overlap_range(set, |a| images.push(a.cw | a.ccw));
                images.sort();
                images.dedup();
                for image in images.into_iter().step_by(3) {
                    let mut swept = Vec::new();
                    sweep
                        .preimages(image.0, &mut swept, &mut work)
                        .expect("work");
                    let swept = maximal(swept, &mut work).expect("work");
                    let mut direct = false;
                    p.for_each_overlap_range(set, |a| direct |= (a.cw | a.ccw).is_subset(image));
                    assert_eq!(
                        covers(&swept, set.0),
                        direct,
                        "±{margin_deg}°, set {set}, image {image}"
                    );
                    if direct {
                        with += 1;
                    } else {
                        without += 1;
                    }
                }
            }
        }
        assert!(
            with > 100 && without > 100,
            "{with} with, {without} without"
        );
    }

    /// The solvable images are exactly the sets whose branches (maximal sets of shared
    /// widths, as the planner splits an image) all lie in the level: checked over every set.
    #[test]
    fn solvable_images_are_those_whose_branches_fit_the_level() {
        let p = model(
            &rough_disc(12, 0.02, 2),
            SensorModel::Diameter { delta_m: 0.0001 },
        );
        let n = p.n();
        assert!(n <= 16, "n = {n}");
        let all = p.all_states().0;
        let cliques = p.single_channel_cliques().expect("one channel");
        let mut work = Work(u64::MAX);
        // A level: the maximal sets among some pairs and triples.
        let level = maximal(
            subsets(n, 25)
                .map(|s| s.0 & (s.0 << 1 | s.0 >> 1))
                .collect(),
            &mut work,
        )
        .expect("work");
        let images =
            solvable_images(&Cover::new(level.clone()), &cliques, all, &mut work).expect("work");
        let mut branches = Vec::new();
        for set in 1..=all {
            branches.clear();
            p.branch_sets(StateSet(set), StateSet::EMPTY, &mut branches);
            let fits = branches.iter().all(|b| covers(&level, b.0));
            assert_eq!(covers(&images, set), fits, "image {}", StateSet(set));
        }
    }

    /// Direction readings split images by direction as well: the levels leave them to the
    /// search. An induction past its budget keeps the levels it finished, exact as far as
    /// they go.
    #[test]
    fn two_channel_models_and_spent_budgets() {
        let part = rough_disc(16, 0.03, 0);
        let direction = model(&part, SensorModel::Direction);
        let all = direction.all_states();
        assert!(Levels::build(&direction, &[all], 64, LEVEL_BUDGET).is_none());
        let none = model(&part, SensorModel::None);
        let full = Levels::build(&none, &[all], 64, LEVEL_BUDGET).expect("levels");
        let v = full.value(all).expect("a sensorless plan");
        assert!(v >= 3, "v = {v}");
        assert!(full.decide_within(&[all], 64));
        // The deepest induction cut short by a budget of 1000·2^i.
        let cut = (0..40)
            .map_while(|i| Levels::build(&none, &[all], 64, 1000 << i))
            .take_while(|l| !l.decide_within(&[all], 64))
            .last()
            .expect("some budgets are too small");
        assert!(cut.solves(all, 1).is_some(), "cut before G_1");
        assert_eq!(cut.solves(all, 0), Some(false));
        for set in subsets(none.n(), 40) {
            for depth in 0..v {
                if let Some(solved) = cut.solves(set, depth) {
                    assert_eq!(Some(solved), full.solves(set, depth), "{set} in {depth}");
                }
            }
        }
    }

    /// Levels grown in rounds are the levels built at once: each G_k they both hold is the
    /// same family, growing never loses a level, and a grown induction decides what a full
    /// one decides.
    #[test]
    fn grown_levels_are_the_levels_built_at_once() {
        let p = model(
            &rough_disc(17, 0.03, 1),
            SensorModel::Diameter { delta_m: 0.0004 },
        );
        let all = p.all_states();
        let full = Levels::build(&p, &[all], 64, u64::MAX).expect("levels");
        assert!(full.decide_within(&[all], 64));
        let mut grown = Levels::build(&p, &[all], 64, 2_000).expect("levels");
        let mut rounds = 0;
        while grown.may_grow(&[all], 64) {
            let before = grown.levels.len();
            grown.grow(&p, &[all], 64, 20_000);
            assert!(grown.levels.len() >= before);
            rounds += 1;
            assert!(rounds < 10_000, "never done");
        }
        assert!(rounds > 1, "{rounds} rounds");
        assert!(grown.decide_within(&[all], 64));
        for (k, (g, f)) in grown.levels.iter().zip(&full.levels).enumerate() {
            assert_eq!(g.members(), f.members(), "G_{k}");
        }
        for set in subsets(p.n(), 60).chain([all]) {
            assert_eq!(grown.value(set), full.value(set), "{set}");
        }
    }
}
