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

/// A lifted arc of states: its first state and its length `L` in state steps (the arc runs
/// from `first` forward to `first + L`, mod n; `L` = 0 is one state).
type Arc = (usize, usize);
type ArcParents = HashMap<Arc, Option<(Arc, RepresentativeAction)>>;

/// Shortest sensorless sequence to one state, by arcs (after Goldberg; Eppstein's reset
/// sequences of monotone automata). A push is a monotone circle map of degree 1 on the states:
/// its lift F is non-decreasing with F(x + n) = F(x) + n, and so is every composition. Write
/// the members of `start` in increasing ψ as s_1 < … < s_k < s_1 + n. A sequence leaves one
/// state exactly when its lift takes every s_i to F(s_1) or F(s_1) + n, that is when for some
/// j it collapses the arc from s_(j+1) to s_j + n, the whole circle but the gap after s_j
/// (F(s_(j+1)) = F(s_1) + n = F(s_j + n)). An arc [a, a + L] goes to [F(a), F(a) + F(a + L) −
/// F(a)]: only its end states matter, so each push is tried at the overlap ranges of the two
/// end states (each range unmerged), on which both their images and the lifted length are
/// constant. An arc that
/// stretches to n or more steps can never collapse again (F(x + n) − F(x) = n) and is dropped.
/// Breadth-first from all k gap arcs at once gives the shortest sequence; there are at most
/// n² arcs. Returns the actions in order.
pub(crate) fn shortest_arc_sequence(
    planner: &Planner,
    start: StateSet,
    max_len: usize,
) -> Option<Vec<RepresentativeAction>> {
    let n = planner.n();
    let members = start.to_vec();
    let last = *members.last()?;
    let mut parent: ArcParents = HashMap::new();
    let mut frontier = Vec::with_capacity(members.len());
    // The gap arcs: from each member forward to the member before it, one lap on.
    let mut prev = last;
    for &m in &members {
        let arc = (m, (prev + n - m) % n);
        if parent.insert(arc, None).is_none() {
            frontier.push(arc);
        }
        prev = m;
    }
    let mut actions = Vec::new();
    for _ in 0..=max_len {
        let mut next = Vec::new();
        for &(head, len) in &frontier {
            if len == 0 {
                return Some(path_to(&parent, (head, len)));
            }
            let tail = (head + len) % n;
            // Every overlap range of the end states, unmerged: ranges with equal target sets
            // may still send the two ends to different states.
            actions.clear();
            planner.for_each_overlap_range(StateSet::single(head).with(tail), |a| actions.push(a));
            actions.sort_by(|a, b| b.margin_rad.total_cmp(&a.margin_rad));
            for a in &actions {
                let Some(stretch) = lifted_length(planner, head, len, a.theta_rad) else {
                    continue;
                };
                let Some((to, _)) = planner.transition(head, a.theta_rad) else {
                    continue;
                };
                let image = (to, stretch);
                if stretch < n && !parent.contains_key(&image) {
                    parent.insert(image, Some(((head, len), *a)));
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

/// The lifted length F(head + len) − F(head) of the image of an arc under the push at
/// `theta_rad`, by adding the forward steps (mod n) between the images of consecutive states.
/// Each step is below n except when one push takes every state to one state (a basin wider
/// than the rest of the circle); the sum then reads 0 for an arc that in fact wraps once, but
/// the set the arc stands for is one state then anyway.
fn lifted_length(planner: &Planner, head: usize, len: usize, theta_rad: f64) -> Option<usize> {
    let n = planner.n();
    let (first, _) = planner.transition(head, theta_rad)?;
    let (end, _) = planner.transition((head + len) % n, theta_rad)?;
    if first != end {
        // The lifted length lies in [0, n]; distinct end images fix it.
        return Some((end + n - first) % n);
    }
    let mut total = 0usize;
    let mut prev = first;
    for k in 1..=len {
        let (t, _) = planner.transition((head + k) % n, theta_rad)?;
        total += (t + n - prev) % n;
        prev = t;
    }
    Some(total)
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
