//! What a strategy returns: an action per non-goal state set of the plan, and per root set a
//! proven lower bound on its optimal number of pushes. The planner facade turns it into a plan
//! tree.

use std::collections::HashMap;

use crate::model::RepresentativeAction;
use crate::set::StateSet;

/// The decisions of a plan: for each non-goal set in it, the action taken.
pub(crate) type Decisions = HashMap<StateSet, RepresentativeAction>;

/// Decisions planning a list of root sets, with what was proven about each root.
pub(crate) struct Decided {
    /// An action per non-goal set of the plan.
    pub decisions: Decisions,
    /// Per root, a proven lower bound on its optimal number of pushes: the optimum where the
    /// search proved it.
    pub lower_bounds: HashMap<StateSet, u16>,
}

impl Decided {
    /// The proven lower bound of `root` (0 for a goal, which needs no decision).
    pub fn lower_bound(&self, root: StateSet) -> u16 {
        self.lower_bounds.get(&root).copied().unwrap_or(0)
    }
}
