//! Regression: the executor kept walking a plan after a reading that fit no branch.
//!
//! `Executor::observe` used to answer a reading outside every branch of the current node with
//! `ExecError::UnexpectedReading` and then stay on that node, so the next reading was matched
//! against the same node's branches as if the part were still among its states. A controller
//! that simply went on pushing could so be led down a branch the part never took and end at a
//! `Step::Done` naming a state the part is not in. After such a reading the executor must be
//! lost: no further reading may move it, and it must never report `Done` until it re-plans or
//! restarts.

mod common;

use common::l_bracket;
use fo_geom::Rotation;
use fo_plan::{Algorithm, ExecError, Executor, Node, Plan, Planner, Reading, SensorModel, Step};

/// A reading that satisfies `b`'s condition: the middle of its intervals.
fn reading_for(b: &fo_plan::Branch) -> Reading {
    Reading {
        direction: b.direction,
        force_n: b.force_n.map(|[lo, hi]| 0.5 * (lo + hi)),
        width_mm: b.width_mm.map(|[lo, hi]| 0.5 * (lo + hi)),
    }
}

/// Feeds `bad` at `node` (reached with `prefix`), then the readings that walk the stale
/// node's first branches down to a goal, and checks the executor never says `Done`: it stays
/// lost with the same possible states and refuses every reading.
fn never_done_after(plan: &Plan, prefix: &[Reading], node: &Node, bad: Reading) {
    let mut exec = Executor::new(plan.clone()).unwrap();
    for r in prefix {
        exec.observe(r).unwrap();
    }
    assert!(
        matches!(exec.observe(&bad), Err(ExecError::UnexpectedReading { .. })),
        "{bad} fits a branch"
    );
    let possible = exec.possible_states();
    let lost = Step::Lost {
        possible: possible.clone(),
    };
    assert_eq!(exec.next_step(), lost);
    let mut stale = node;
    while let Node::Push(p) = stale {
        let b = &p.branches[0];
        let answer = exec.observe(&reading_for(b));
        assert!(
            !matches!(answer, Ok(Step::Done { .. })),
            "a stale reading led to {answer:?}"
        );
        assert!(
            !matches!(exec.next_step(), Step::Done { .. }),
            "lost executor reports {:?}",
            exec.next_step()
        );
        assert_eq!(
            answer,
            Err(ExecError::Lost {
                possible: possible.clone()
            })
        );
        assert_eq!(exec.next_step(), lost);
        stale = &b.node;
    }
}

#[test]
fn a_force_outside_every_branch_of_the_first_push_never_ends_done() {
    let planner = Planner::new(
        &fo_geom::Mechanics::new(&l_bracket()),
        SensorModel::force(0.2).unwrap(),
    )
    .unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let bad = Reading::direction(Rotation::Cw).with_force_n(1e6);
    never_done_after(&plan, &[], &plan.root, bad);
}

#[test]
fn no_step_after_the_first_push_never_ends_done() {
    let planner = Planner::new(
        &fo_geom::Mechanics::new(&l_bracket()),
        SensorModel::Direction,
    )
    .unwrap();
    let plan = planner.plan(Algorithm::Optimal).unwrap();
    let Node::Push(root) = &plan.root else {
        panic!("the root pushes")
    };
    for b in root.branches.iter().filter(|b| b.direction.is_some()) {
        if matches!(b.node, Node::Push(_)) {
            never_done_after(&plan, &[reading_for(b)], &b.node, Reading::no_step());
        }
    }
}
