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

type ArcParents = HashMap<Arc, Option<(Arc, RepresentativeAction)>>;

/// Shortest sensorless sequence to one state, by arcs (see [`crate::arcs`]): a sequence leaves
/// one state of `start` exactly when it collapses one of its gap arcs, so a breadth-first
/// search from all of them at once over arc images gives the shortest; there are at most n²
/// arcs. Returns the actions in order.
pub(crate) fn shortest_arc_sequence(
    planner: &Planner,
    start: StateSet,
    max_len: usize,
) -> Option<Vec<RepresentativeAction>> {
    let mut parent: ArcParents = HashMap::new();
    let mut frontier = Vec::new();
    for arc in gap_arcs(start, planner.n()) {
        if parent.insert(arc, None).is_none() {
            frontier.push(arc);
        }
    }
    let mut images = Vec::new();
    for _ in 0..=max_len {
        let mut next = Vec::new();
        for &arc in &frontier {
            if arc.1 == 0 {
                return Some(path_to(&parent, arc));
            }
            images.clear();
            for_each_image(planner, arc, |a, image| images.push((a, image)));
            // Larger margins first, so that they win among equally short sequences.
            images.sort_by(|x, y| y.0.margin_rad.total_cmp(&x.0.margin_rad));
            for &(a, image) in &images {
                if let std::collections::hash_map::Entry::Vacant(e) = parent.entry(image) {
                    e.insert(Some((arc, a)));
                    next.push(image);
                }
            }
        }
        if next.is_empty() {
            return None;
        }
        frontier = next;
    }
    None
}

/// The actions that led from a gap arc to `end`, recorded in `parent`.
fn path_to(parent: &ArcParents, end: Arc) -> Vec<RepresentativeAction> {
    let mut path = Vec::new();
    let mut cur = end;
    while let Some(Some((prev, act))) = parent.get(&cur) {
        path.push(*act);
        cur = *prev;
    }
    path.reverse();
    path
}

/// The shortest sensorless action sequence from `start` to a goal: by arcs when the goal is one
/// state, by sets when it is a symmetry class.
pub(crate) fn sensorless_plan(
    planner: &Planner,
    start: StateSet,
    max_len: usize,
) -> Option<Vec<RepresentativeAction>> {
    if planner.goal_kind() == GoalKind::State {
        shortest_arc_sequence(planner, start, max_len)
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
