//! Arcs of states under pushes read blind (after Goldberg; Eppstein's reset sequences of
//! monotone automata): the image of an arc under a push, and the gap arcs of a set whose
//! collapse to one state is what a sensorless plan must achieve.
//!
//! A push is a monotone circle map of degree 1 on the states (in increasing ψ): its lift F is
//! non-decreasing with F(x + n) = F(x) + n, and so is every composition. An arc is a lifted
//! interval [a, a + L] of states, `L` < n; it goes to [F(a), F(a) + F(a + L) − F(a)], so only
//! its end states matter, and a push is tried at each overlap range of the two end states (on
//! which both images and the lifted length are constant). An arc stretched to n or more steps
//! never collapses again (F(x + n) − F(x) = n) and is dropped.

use crate::model::{Model, RepresentativeAction};
use crate::set::StateSet;

/// A lifted arc: its first state and its length in state steps (the arc runs from `first`
/// forward to `first + len`, mod n; length 0 is one state).
pub(crate) type Arc = (usize, usize);

/// Calls `visit` with each overlap range of the end states of `arc` (unmerged: ranges with
/// equal target sets may still send the two ends to different states; see
/// [`Model::for_each_pair_range`]) and the arc it leads to, when that arc can still
/// collapse.
pub(crate) fn for_each_image(
    model: &Model,
    arc: Arc,
    mut visit: impl FnMut(RepresentativeAction, Arc),
) {
    let n = model.n();
    let (head, len) = arc;
    model.for_each_pair_range(head, (head + len) % n, |a, (to, _), _| {
        if let Some(stretch) = lifted_length(model, arc, a.theta_rad)
            && stretch < n
        {
            visit(a, (to, stretch));
        }
    });
}

/// The lifted length F(a + L) − F(a) of the image of arc (a, L) under the push at `theta_rad`,
/// adding the forward steps (mod n) between the images of consecutive states. Each step is
/// below n except when one push takes every state to one state (a basin wider than the rest of
/// the circle); the sum then reads 0 for an arc that in fact wraps once, but every state is on
/// one state then anyway.
fn lifted_length(model: &Model, (head, len): Arc, theta_rad: f64) -> Option<usize> {
    let n = model.n();
    let (first, _) = model.transition(head, theta_rad)?;
    let (end, _) = model.transition((head + len) % n, theta_rad)?;
    if first != end {
        // The lifted length lies in [0, n]; distinct end images fix it.
        return Some((end + n - first) % n);
    }
    let mut total = 0usize;
    let mut prev = first;
    for k in 1..=len {
        let (t, _) = model.transition((head + k) % n, theta_rad)?;
        total += (t + n - prev) % n;
        prev = t;
    }
    Some(total)
}

/// The gap arcs of a non-empty set: from each member forward to the member before it, one lap
/// on. A push sequence leaves one state of the set exactly when it collapses one of them: with
/// members s_1 < … < s_k < s_1 + n, every s_i must go to F(s_1) or F(s_1) + n, so for some j
/// F(s_(j+1)) = F(s_1) + n = F(s_j + n).
pub(crate) fn gap_arcs(set: StateSet, n: usize) -> impl Iterator<Item = Arc> {
    let last = if set.is_empty() {
        0
    } else {
        63 - set.0.leading_zeros() as usize
    };
    let mut prev = last;
    set.iter().map(move |m| {
        let arc = (m, (prev + n - m) % n);
        prev = m;
        arc
    })
}
