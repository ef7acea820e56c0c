//! Planning entry points: choose the planner, run it over the first push's outcomes (or a
//! given state subset), and build the plan tree in the `fo-plan/1` format.

use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::budget::Meter;
use crate::error::PlanError;
use crate::greedy::{no_plan_cap, plan_greedy};
use crate::levels::{LEVEL_BUDGET, Levels};
use crate::plan::{
    Action, Branch, DoneNode, FIRST_PUSH_MARGIN_DEG, Node, PLAN_FORMAT, PartRef, Plan, PushNode,
    SensorSpec, StateEntry,
};
use crate::planner::{Outcome, Planner, RepresentativeAction};
use crate::search::{Decisions, Search, Value};
use crate::sensorless::{Blind, recenter, sensorless_search};
use crate::set::StateSet;

/// Which planner to run (serde, as in plan files: `"optimal"`, `"greedy"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Minimal worst-case length (paper §5.1). The default.
    #[default]
    Optimal,
    /// The greedy polynomial planner (paper §6.4).
    Greedy,
}

impl Algorithm {
    /// `"optimal"` or `"greedy"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Optimal => "optimal",
            Self::Greedy => "greedy",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algorithm {
    type Err = PlanError;
    fn from_str(s: &str) -> Result<Self, PlanError> {
        match s {
            "optimal" => Ok(Self::Optimal),
            "greedy" => Ok(Self::Greedy),
            other => Err(PlanError::UnknownPlanner(other.to_owned())),
        }
    }
}

/// Decisions planning a list of root sets, with what was proven about each root.
struct Decided {
    /// An action per non-goal set of the plan.
    decisions: Decisions,
    /// Per root, a proven lower bound on its optimal number of pushes: the optimum where the
    /// search proved it.
    lower_bounds: HashMap<StateSet, u16>,
}

impl Decided {
    /// The proven lower bound of `root` (0 for a goal, which needs no decision).
    fn lower_bound(&self, root: StateSet) -> u16 {
        self.lower_bounds.get(&root).copied().unwrap_or(0)
    }
}

/// The lengths of a plan being wrapped (pushes).
struct Lengths {
    length: usize,
    length_if_first_push_rotates: usize,
    /// Proven: no plan is shorter.
    lower_bound: usize,
}

impl Planner {
    /// Plans from unknown orientation: the root is the first push (`rotate_ccw_deg: 0`) with
    /// its outcomes, the no-step branch included where the model reads the direction. The
    /// optimal planner searches within the planner's [`Budget`](crate::Budget): past it the plan
    /// is the best one found (never longer than the greedy plan) with `optimal: false` and the
    /// proven lower bound.
    pub fn plan(&self, algorithm: Algorithm) -> Result<Plan, PlanError> {
        let mut first = Vec::new();
        self.first_push_outcomes(&mut first);
        let roots: Vec<StateSet> = first.iter().map(|o| o.states).collect();
        let decided = self.decide(&roots, algorithm)?;
        let branches = first
            .iter()
            .map(|o| self.branch(o, &decided.decisions, 1))
            .collect::<Result<Vec<_>, _>>()?;
        let rotating = |b: &&Branch| !self.sensor.senses_direction() || b.direction.is_some();
        let worst =
            |bs: &mut dyn Iterator<Item = &Branch>| bs.map(|b| b.node.depth()).max().unwrap_or(0);
        let length = 1 + worst(&mut branches.iter());
        let length_if_first_push_rotates = 1 + worst(&mut branches.iter().filter(rotating));
        // The first push, then the worst of its branches.
        let lower_bound = 1 + roots
            .iter()
            .map(|&r| usize::from(decided.lower_bound(r)))
            .max()
            .unwrap_or(0);
        let root = Node::Push(PushNode {
            states: self.all_states().to_vec(),
            action: Action {
                rotate_ccw_deg: 0.0,
                margin_deg: FIRST_PUSH_MARGIN_DEG,
            },
            branches,
        });
        let lengths = Lengths {
            length,
            length_if_first_push_rotates,
            lower_bound,
        };
        Ok(self.wrap(algorithm, root, lengths))
    }

    /// Plans from a known subset of states (the part lies on one of them after a push), e.g.
    /// to re-plan from what the readings so far still allow; within the budget as
    /// [`Planner::plan`].
    pub fn plan_from(&self, states: StateSet, algorithm: Algorithm) -> Result<Plan, PlanError> {
        if states.is_empty() || !states.is_subset(self.all_states()) {
            return Err(PlanError::BadStates {
                states,
                n: self.n(),
            });
        }
        let decided = self.decide(&[states], algorithm)?;
        let root = self.node(states, &decided.decisions, 0)?;
        let length = root.depth();
        let lengths = Lengths {
            length,
            length_if_first_push_rotates: length,
            lower_bound: usize::from(decided.lower_bound(states)),
        };
        Ok(self.wrap(algorithm, root, lengths))
    }

    fn wrap(&self, algorithm: Algorithm, root: Node, lengths: Lengths) -> Plan {
        let smallest_margin_deg = root.smallest_margin_deg();
        // A lower bound is never above a plan's length; where they meet the plan is optimal.
        let lower_bound = lengths.lower_bound.min(lengths.length);
        Plan {
            format: PLAN_FORMAT.to_owned(),
            part: PartRef {
                name: self.part_name.clone(),
                hash: self.part_hash.clone(),
            },
            sensor: SensorSpec {
                force_intervals: self.force_intervals().cloned(),
                ..SensorSpec::of(self.sensor)
            },
            planner: algorithm,
            length: lengths.length,
            length_if_first_push_rotates: lengths.length_if_first_push_rotates,
            optimal: lower_bound == lengths.length,
            lower_bound,
            min_margin_deg: crate::plan::nanodegrees(self.min_margin_rad().to_degrees()),
            smallest_margin_deg,
            goal: self.goal_kind(),
            states: self
                .push_model()
                .states()
                .iter()
                .map(|s| StateEntry {
                    id: s.id,
                    psi_deg: s.psi_rad.to_degrees(),
                })
                .collect(),
            root,
        }
    }

    /// Decisions (an action per non-goal set) planning every set of `roots`. With a minimum
    /// margin, a set without a plan is reported as one that the margin leaves without a plan
    /// (every part has one when every overlap range is an action, paper §6).
    fn decide(&self, roots: &[StateSet], algorithm: Algorithm) -> Result<Decided, PlanError> {
        self.decide_any(roots, algorithm).map_err(|e| match e {
            PlanError::NoPlan { states, max_pushes } if self.min_margin_rad() > 0.0 => {
                PlanError::NoPlanWithinMargin {
                    states,
                    min_margin_rad: self.min_margin_rad(),
                    max_pushes,
                }
            }
            other => other,
        })
    }

    fn decide_any(&self, roots: &[StateSet], algorithm: Algorithm) -> Result<Decided, PlanError> {
        // The budget's clock starts with the planner call.
        let meter = Meter::start(&self.budget());
        if self.reads_nothing() && algorithm == Algorithm::Optimal {
            return self.decide_sensorless(roots, meter);
        }
        let cap = no_plan_cap(self);
        let levels = match algorithm {
            Algorithm::Optimal => Levels::build(self, roots, cap, LEVEL_BUDGET),
            Algorithm::Greedy => None,
        };
        // Levels that decide every root answer all the search would ask (its sets lie inside
        // the roots' plans); shallower ones, their budget spent, still answer its questions
        // about few pushes.
        let exact = levels.as_ref().is_some_and(|l| l.decide_within(roots, cap));
        let mut search = match levels {
            Some(levels) => Search::with_levels(self, levels),
            None => Search::new(self),
        };
        let mut depths: HashMap<StateSet, u16> = HashMap::new();
        let mut greedy = Decisions::new();
        if !exact {
            // The incumbent: the greedy plan, made in full with the search unlimited.
            for &r in roots {
                plan_greedy(self, r, &mut greedy, &mut depths, &mut search)?;
            }
            if algorithm == Algorithm::Greedy {
                let lower_bounds = roots.iter().map(|&r| (r, self.lower_bound(r))).collect();
                return Ok(Decided {
                    decisions: greedy,
                    lower_bounds,
                });
            }
            // The greedy plan bounds every set in it from above.
            for (&s, &d) in &depths {
                search.note_upper_bound(s, d);
            }
        }
        search.set_meter(meter);
        let mut optimal = Decisions::new();
        let mut lower_bounds = HashMap::new();
        // Roots the search did not plan in time: the greedy plan orients them.
        let mut unproven = Vec::new();
        let mut sorted: Vec<StateSet> = roots.to_vec();
        sorted.sort();
        sorted.dedup();
        for r in sorted {
            let cap = depths.get(&r).copied().unwrap_or(cap);
            match search.value(r, cap) {
                Value::Optimal(v) => {
                    lower_bounds.insert(r, v);
                    // Sets the roots before planned keep their decisions.
                    let mut sub = optimal.clone();
                    search.extract(r, v, &mut sub);
                    // An extraction the budget cut short leaves sets without a decision.
                    if self.decides_all(r, &sub) {
                        optimal = sub;
                    } else {
                        unproven.push(r);
                    }
                }
                Value::NoPlan => {
                    return Err(PlanError::NoPlan {
                        states: r,
                        max_pushes: usize::from(cap),
                    });
                }
                Value::BudgetSpent { lower_bound } => {
                    lower_bounds.insert(r, lower_bound.max(self.lower_bound(r)));
                    unproven.push(r);
                }
            }
        }
        if !unproven.is_empty() {
            if greedy.is_empty() {
                // Exact levels need no budget; should one run out anyway, plan greedily.
                let mut fresh = Search::new(self);
                for &r in &unproven {
                    plan_greedy(self, r, &mut greedy, &mut depths, &mut fresh)?;
                }
            }
            // Any set of the greedy plan that the search planned keeps the optimal decision
            // (no longer than the greedy one); the others take the greedy decision.
            for (s, a) in greedy {
                optimal.entry(s).or_insert(a);
            }
        }
        Ok(Decided {
            decisions: optimal,
            lower_bounds,
        })
    }

    /// Whether `decisions` hold an action for every non-goal set of the plan from `root`.
    fn decides_all(&self, root: StateSet, decisions: &Decisions) -> bool {
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![root];
        let mut children = Vec::new();
        while let Some(set) = stack.pop() {
            if self.is_goal(set) || !seen.insert(set) {
                continue;
            }
            let Some(a) = decisions.get(&set) else {
                return false;
            };
            children.clear();
            self.branch_sets(a.cw, a.ccw, &mut children);
            stack.extend_from_slice(&children);
        }
        true
    }

    /// Optimal decisions of a model whose pushes all have one branch (see
    /// [`Planner::reads_nothing`]): the shortest sequence, searched within `meter`; where it
    /// runs out, the greedy plan.
    fn decide_sensorless(
        &self,
        roots: &[StateSet],
        mut meter: Meter,
    ) -> Result<Decided, PlanError> {
        // One branch per push: the optimal plan is the shortest sequence.
        let mut optimal = Decisions::new();
        let mut lower_bounds = HashMap::new();
        let mut greedy = Decisions::new();
        let mut depths = HashMap::new();
        for &r in roots {
            let cap = usize::from(no_plan_cap(self));
            let seq = match sensorless_search(self, r, cap, &mut meter)? {
                Blind::Shortest(seq) => seq,
                Blind::BudgetSpent { lower_bound } => {
                    lower_bounds.insert(r, lower_bound);
                    plan_greedy(self, r, &mut greedy, &mut depths, &mut Search::new(self))?;
                    continue;
                }
            };
            lower_bounds.insert(r, u16::try_from(seq.len()).unwrap_or(u16::MAX));
            let mut cur = r;
            for action in seq {
                if self.is_goal(cur) {
                    break;
                }
                // The sequence's actions are overlap ranges of the sets they act on.
                let here = recenter(self, cur, action.theta_rad).ok_or(PlanError::NoPlan {
                    states: cur,
                    max_pushes: cap,
                })?;
                optimal.entry(cur).or_insert(here);
                cur = here.cw | here.ccw;
            }
        }
        for (s, a) in greedy {
            optimal.entry(s).or_insert(a);
        }
        Ok(Decided {
            decisions: optimal,
            lower_bounds,
        })
    }

    fn branch(
        &self,
        o: &Outcome,
        decisions: &Decisions,
        level: usize,
    ) -> Result<Branch, PlanError> {
        Ok(Branch {
            direction: o.direction,
            force_n: o.force_n,
            width_mm: o.width_m.map(|[lo, hi]| [lo * 1e3, hi * 1e3]),
            node: self.node(o.states, decisions, level)?,
        })
    }

    fn node(&self, set: StateSet, decisions: &Decisions, level: usize) -> Result<Node, PlanError> {
        if self.is_goal(set) {
            return Ok(Node::Done(DoneNode {
                states: set.to_vec(),
                done: true,
            }));
        }
        let internal = || PlanError::NoPlan {
            states: set,
            max_pushes: level,
        };
        if level > 4 * 64 {
            return Err(internal());
        }
        let action: RepresentativeAction = *decisions.get(&set).ok_or_else(internal)?;
        let mut outcomes = Vec::new();
        self.outcomes(action.cw, action.ccw, &mut outcomes);
        let branches = outcomes
            .iter()
            .map(|o| self.branch(o, decisions, level + 1))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Node::Push(PushNode {
            states: set.to_vec(),
            action: Action {
                rotate_ccw_deg: action.theta_rad.to_degrees(),
                margin_deg: action.margin_rad.to_degrees(),
            },
            branches,
        }))
    }
}
