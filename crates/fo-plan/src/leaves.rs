//! A lower bound on a state set's optimal plan length by counting leaves: a plan of `d` pushes
//! has at most `B^d` leaves (B = the most branches one push can have), and states that no `d`
//! pushes can bring together need a leaf each.
//!
//! Two states of a set end in the same leaf of a plan only if the plan's pushes take both into
//! one goal class with readings that fit the same branch at every push (their actual readings
//! share a branch). Call two states *apart within `d`* when no sequence of at most `d` pushes
//! does that. If a set holds `k` states pairwise apart within `d`, every plan of at most `d`
//! pushes has at least `k` leaves, so `k > B^d` proves the set needs more than `d` pushes.
//! This is admissible for every sensor model; it complements the exact pair values of the
//! search (a pair that can be split by a reading is never apart in this sense).

use crate::model::Model;
use crate::set::StateSet;

/// Merge distances are tabulated up to this many pushes (deeper ones count as "never").
const MAX_DEPTH: usize = 32;

/// The apart-within-`d` relation of one planning model, for the leaf-counting bound.
#[derive(Debug, Clone)]
pub(crate) struct LeafBound {
    /// `apart[d][v]`: the states `w` such that no `d` pushes bring `v` and `w` into one goal
    /// class with shared branches (`d` < `apart.len()`).
    apart: Vec<Vec<u64>>,
    /// `leaves[d]` = B^d, saturated at 65 (more leaves than any set has states).
    leaves: Vec<u32>,
}

impl LeafBound {
    /// Tabulates the merge distance of every pair of states by relaxation over pairs: a pair
    /// is merged in 0 pushes when it lies in one goal class, and in `k` when some action sends
    /// both with readings that can share a branch to a pair merged in `k − 1`.
    pub fn new(model: &Model) -> Self {
        let n = model.n();
        let branching = model.max_branches().max(1) as u64;
        let mut leaves = Vec::with_capacity(MAX_DEPTH);
        let mut l = 1u64;
        for _ in 0..MAX_DEPTH {
            leaves.push(l.min(65) as u32);
            l = (l * branching).min(65);
        }
        // The depths where the bound can prove anything: some set of n states has more than
        // B^d of them.
        let useful = leaves.iter().take_while(|&&l| (l as usize) < n).count();
        // Centre-of-mass variants close every image over hull edges, so a state's path may
        // change variant at every push: pairs that single paths never bring together may
        // still meet. No bound from pairs there.
        if useful == 0 || model.is_variants() {
            return Self {
                apart: Vec::new(),
                leaves,
            };
        }
        const UNKNOWN: u8 = u8::MAX;
        let mut dist = vec![UNKNOWN; n * n];
        let mut successors: Vec<Vec<(u8, u8)>> = vec![Vec::new(); n * n];
        for a in 0..n {
            for b in a..n {
                if model.goal_class(a).contains(b) {
                    dist[a * n + b] = 0;
                    dist[b * n + a] = 0;
                    continue;
                }
                let list = &mut successors[a * n + b];
                model.for_each_pair_range(a, b, |_, ta, tb| {
                    if model.may_share_branch(ta, tb) {
                        list.push((ta.0 as u8, tb.0 as u8));
                    }
                });
            }
        }
        for k in 1..=useful.min(MAX_DEPTH - 1) {
            let mut changed = false;
            for a in 0..n {
                for b in a + 1..n {
                    if dist[a * n + b] != UNKNOWN {
                        continue;
                    }
                    let merges = successors[a * n + b].iter().any(|&(x, y)| {
                        let d = dist[usize::from(x) * n + usize::from(y)];
                        d != UNKNOWN && usize::from(d) < k
                    });
                    if merges {
                        dist[a * n + b] = k as u8;
                        dist[b * n + a] = k as u8;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let apart = (0..useful)
            .map(|d| {
                (0..n)
                    .map(|v| {
                        (0..n)
                            .filter(|&w| {
                                let m = dist[v * n + w];
                                m == UNKNOWN || usize::from(m) > d
                            })
                            .fold(0u64, |acc, w| acc | 1u64 << w)
                    })
                    .collect()
            })
            .collect();
        Self { apart, leaves }
    }

    /// Whether `set` provably needs more than `depth` pushes: it holds more states pairwise
    /// apart within `depth` than a plan of `depth` pushes has leaves. The pairwise-apart states
    /// are found greedily from each start state (any such set is a proof).
    pub fn fails(&self, set: StateSet, depth: u16) -> bool {
        let d = usize::from(depth);
        let Some(apart) = self.apart.get(d) else {
            return false;
        };
        let need = self.leaves[d] as usize + 1;
        if set.len() < need {
            return false;
        }
        set.iter().any(|start| {
            let mut count = 1;
            let mut open = set.0 & apart[start];
            while open != 0 {
                count += 1;
                if count >= need {
                    return true;
                }
                let v = open.trailing_zeros() as usize;
                open &= apart[v];
            }
            false
        })
    }
}
