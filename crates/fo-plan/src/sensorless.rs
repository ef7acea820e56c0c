//! Sensorless search (Goldberg's setting, DESIGN.md: at most 2n − 1 pushes): breadth-first
//! search for the shortest action sequence when nothing is read.

use std::collections::HashMap;

use crate::arcs::{Arc, for_each_image, gap_arcs};
use crate::planner::{GoalKind, Planner, RepresentativeAction};
use crate::set::StateSet;

/// The shortest action sequence, ignoring readings, from `start` to a set for which `done`
/// holds: each step's action with the set it leaves. A set that contains one already reached
/// is pruned (a plan for it also orients the smaller set). `None` if none within `max_len`.
pub(crate) fn shortest_sequence(
    planner: &Planner,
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
            planner.representative_actions(set, &mut actions);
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
/// the shortest sensorless plan of any set is read off its gap arcs.
#[derive(Clone)]
pub(crate) struct ArcDistances {
    n: usize,
    /// `pushes[head · n + len]`: the fewest pushes that collapse arc (head, len);
    /// `u16::MAX` where none do.
    pushes: Vec<u16>,
}

impl std::fmt::Debug for ArcDistances {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The table itself (n² entries) is left out of the planner's debug output.
        f.debug_struct("ArcDistances")
            .field("n", &self.n)
            .finish_non_exhaustive()
    }
}

impl ArcDistances {
    pub fn new(planner: &Planner) -> Self {
        let n = planner.n();
        let index = |(head, len): Arc| head * n + len;
        // sources[i]: the arcs that one push takes to arc i.
        let mut sources: Vec<Vec<u32>> = vec![Vec::new(); n * n];
        for head in 0..n {
            for len in 1..n {
                let arc = (head, len);
                for_each_image(planner, arc, |_, image| {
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

    /// The shortest sensorless sequence that leaves one state of `start`, if at most
    /// `max_len` pushes: it collapses the gap arc nearest to one state, each push the one of
    /// largest margin among those that keep the rest shortest.
    pub fn sequence(
        &self,
        planner: &Planner,
        start: StateSet,
        max_len: usize,
    ) -> Option<Vec<RepresentativeAction>> {
        let mut arc = gap_arcs(start, self.n).min_by_key(|&a| self.pushes(a))?;
        let total = self.pushes(arc);
        if total == u16::MAX || usize::from(total) > max_len {
            return None;
        }
        let mut seq = Vec::with_capacity(usize::from(total));
        while arc.1 != 0 {
            let rest = self.pushes(arc) - 1;
            let mut best: Option<(RepresentativeAction, Arc)> = None;
            for_each_image(planner, arc, |a, image| {
                if self.pushes(image) == rest
                    && best.is_none_or(|(b, _)| a.margin_rad > b.margin_rad)
                {
                    best = Some((a, image));
                }
            });
            let (a, image) = best?;
            seq.push(a);
            arc = image;
        }
        Some(seq)
    }
}

/// The shortest sensorless action sequence from `start` to a goal: by arcs when the goal is one
/// state, by sets when it is a symmetry class.
pub(crate) fn sensorless_plan(
    planner: &Planner,
    start: StateSet,
    max_len: usize,
) -> Option<Vec<RepresentativeAction>> {
    if planner.goal_kind() == GoalKind::State {
        planner.arc_distances().sequence(planner, start, max_len)
    } else {
        shortest_sequence(planner, start, |s| planner.is_goal(s), max_len)
            .map(|seq| seq.into_iter().map(|(a, _)| a).collect())
    }
}

/// The action of `set`'s own representative actions with the same outcome on `set` as
/// `theta_rad` (the one of largest margin), so that the rotation sits in the middle of an
/// overlap range of every state of the set.
pub(crate) fn recenter(planner: &Planner, set: StateSet, theta_rad: f64) -> RepresentativeAction {
    let (mut cw, mut ccw) = (StateSet::EMPTY, StateSet::EMPTY);
    for i in set.iter() {
        if let Some((t, d)) = planner.transition(i, theta_rad) {
            match d {
                fo_geom::Rotation::Cw => cw = cw.with(t),
                fo_geom::Rotation::Ccw => ccw = ccw.with(t),
            }
        }
    }
    let mut actions = Vec::new();
    planner.representative_actions(set, &mut actions);
    actions
        .into_iter()
        .find(|a| a.cw == cw && a.ccw == ccw)
        .unwrap_or(RepresentativeAction {
            theta_rad,
            margin_rad: 0.0,
            cw,
            ccw,
        })
}
