//! Sensorless search (Goldberg's setting, DESIGN.md: at most 2n − 1 pushes): breadth-first
//! search for the shortest action sequence when nothing is read.

use std::collections::HashMap;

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

type Arc = (usize, usize);
type ArcParents = HashMap<Arc, (Arc, RepresentativeAction)>;

/// Shortest sensorless sequence to one state, tracking arcs (after Goldberg): the push function
/// is a monotone circle map of degree 1, so the states a push leaves from an arc of states lie
/// on the forward arc between the images of its two end states, and those are possible states
/// themselves. An arc is `(first state, span)` in increasing ψ; the possible set is one state
/// exactly when the span is 1. There are at most n² arcs. Returns the actions in order.
pub(crate) fn shortest_arc_sequence(
    planner: &Planner,
    start: StateSet,
    max_len: usize,
) -> Option<Vec<RepresentativeAction>> {
    let n = planner.n();
    let origin = arc_hull(start, n)?;
    let mut parent: ArcParents = HashMap::new();
    let mut frontier = vec![origin];
    let mut actions = Vec::new();
    for _ in 0..=max_len {
        let mut next = Vec::new();
        for &(f, s) in &frontier {
            if s == 1 {
                return Some(path_to(&parent, (f, s), origin));
            }
            let mut reach = |image: Arc, a: RepresentativeAction, next: &mut Vec<Arc>| {
                if image.1 < n && image != origin && !parent.contains_key(&image) {
                    parent.insert(image, ((f, s), a));
                    next.push(image);
                }
            };
            if s >= n {
                // The whole circle has no end states: take the hull of each image set.
                planner.representative_actions(StateSet::all(n), &mut actions);
                for a in &actions {
                    if let Some(image) = arc_hull(a.cw | a.ccw, n) {
                        reach(image, *a, &mut next);
                    }
                }
                continue;
            }
            // Only the end states decide the image arc, so their overlap ranges suffice.
            let last = (f + s - 1) % n;
            planner.representative_actions(StateSet::single(f).with(last), &mut actions);
            actions.sort_by(|a, b| b.margin_rad.total_cmp(&a.margin_rad));
            for a in &actions {
                let (head, _) = planner.transition(f, a.theta_rad)?;
                let (tail, _) = planner.transition(last, a.theta_rad)?;
                // The lifted image spans (tail − head) mod n steps unless head = tail, where it
                // is one state or wraps the circle: add up the steps of all the arc's states.
                let total = if head != tail {
                    (tail + n - head) % n
                } else {
                    let mut total = 0usize;
                    let mut prev = head;
                    for k in 1..s {
                        let (t, _) = planner.transition((f + k) % n, a.theta_rad)?;
                        total += (t + n - prev) % n;
                        prev = t;
                    }
                    total
                };
                reach((head, (1 + total).min(n)), *a, &mut next);
            }
        }
        if next.is_empty() {
            return None;
        }
        frontier = next;
    }
    None
}

/// The actions from `start` to `end` recorded in `parent`.
fn path_to(parent: &ArcParents, end: Arc, start: Arc) -> Vec<RepresentativeAction> {
    let mut path = Vec::new();
    let mut cur = end;
    while cur != start {
        let Some(&(prev, act)) = parent.get(&cur) else {
            break;
        };
        path.push(act);
        cur = prev;
    }
    path.reverse();
    path
}

/// The smallest arc `(first, span)` of states (in increasing ψ, cyclic) containing `set`.
fn arc_hull(set: StateSet, n: usize) -> Option<Arc> {
    let ids = set.to_vec();
    let last = *ids.last()?;
    // The largest gap between cyclically consecutive members is left out.
    let mut best = (ids[0] + n - last, ids[0]);
    for w in ids.windows(2) {
        if w[1] - w[0] > best.0 {
            best = (w[1] - w[0], w[1]);
        }
    }
    Some((best.1, n - best.0 + 1))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_hull_leaves_out_the_largest_gap() {
        assert_eq!(arc_hull(StateSet::from_ids([0, 1, 2]), 10), Some((0, 3)));
        assert_eq!(arc_hull(StateSet::from_ids([9, 0, 1]), 10), Some((9, 3)));
        assert_eq!(arc_hull(StateSet::from_ids([4]), 10), Some((4, 1)));
        assert_eq!(arc_hull(StateSet::all(10), 10).map(|a| a.1), Some(10));
    }
}
