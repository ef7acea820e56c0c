//! Reading intervals and their maximal indistinguishable sets (paper §4.2, Definitions 4.5–4.6):
//! a sweep over interval endpoints, because overlap of intervals is not transitive.

use crate::set::StateSet;

/// Widening of every reading interval (in its unit) so that readings equal up to round-off
/// (e.g. of a symmetric part) count as equal even with a zero sensor uncertainty.
pub(crate) const READING_EPSILON: f64 = 1e-12;

/// The closed reading intervals of the states on one sensor channel (a rotation direction for
/// `force`, the whole sensor for `diameter`), with the endpoints pre-sorted for sweeps.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Channel {
    /// `[lo, hi]` per state (N or m).
    pub intervals: Vec<[f64; 2]>,
    /// Endpoint events `(value, is_end, state)` sorted by value, starts before ends at ties
    /// (touching closed intervals share a value).
    events: Vec<(f64, bool, u8)>,
    /// `disjoint[j]`: the states whose intervals miss state `j`'s.
    disjoint: Vec<u64>,
    /// The states whose interval misses some other state's.
    separable: u64,
    /// The maximal sets of all states with a common reading, in increasing reading order.
    /// Each state lies in a run of consecutive ones (its interval holds a stretch of the
    /// reading axis).
    all_cliques: Vec<u64>,
}

/// One maximal set of states whose readings share a value, with the interval of readings that
/// is assigned to it (readings whose consistent states all lie in the set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Clique {
    /// The states.
    pub set: StateSet,
    /// The readings assigned to this set, `[lo, hi]`.
    pub range: [f64; 2],
}

impl Channel {
    /// A channel from per-state intervals.
    pub fn new(intervals: Vec<[f64; 2]>) -> Self {
        let intervals: Vec<[f64; 2]> = intervals
            .into_iter()
            .map(|[lo, hi]| [lo - READING_EPSILON, hi + READING_EPSILON])
            .collect();
        let mut events: Vec<(f64, bool, u8)> = intervals
            .iter()
            .enumerate()
            .flat_map(|(j, &[lo, hi])| [(lo, false, j as u8), (hi, true, j as u8)])
            .collect();
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let overlap = |x: [f64; 2], y: [f64; 2]| x[0] <= y[1] && y[0] <= x[1];
        let disjoint: Vec<u64> = intervals
            .iter()
            .map(|&x| {
                intervals
                    .iter()
                    .enumerate()
                    .filter(|&(_, &y)| !overlap(x, y))
                    .fold(0u64, |acc, (k, _)| acc | 1u64 << k)
            })
            .collect();
        let separable = disjoint
            .iter()
            .enumerate()
            .filter(|&(_, &d)| d != 0)
            .fold(0u64, |acc, (j, _)| acc | 1u64 << j);
        let mut channel = Self {
            intervals,
            events,
            disjoint,
            separable,
            all_cliques: Vec::new(),
        };
        let all = StateSet::all(channel.intervals.len());
        let mut cliques = Vec::new();
        channel.cliques(all, &mut cliques);
        channel.all_cliques = cliques.iter().map(|c| c.set.0).collect();
        channel
    }

    /// Whether the intervals of `members` pairwise overlap, so that they are one clique (on the
    /// line, pairwise overlapping intervals share a point: Helly's theorem).
    pub fn is_one_clique(&self, members: StateSet) -> bool {
        let mut check = members.0 & self.separable;
        while check != 0 {
            let j = check.trailing_zeros() as usize;
            check &= check - 1;
            if self.disjoint[j] & members.0 != 0 {
                return false;
            }
        }
        true
    }

    /// Whether all intervals share a reading (every set of states is then one clique).
    pub fn is_common(&self) -> bool {
        self.separable == 0
    }

    /// Whether the intervals of states `a` and `b` overlap.
    pub fn overlap(&self, a: usize, b: usize) -> bool {
        let (x, y) = (self.intervals[a], self.intervals[b]);
        x[0] <= y[1] && y[0] <= x[1]
    }

    /// The maximal sets of all states with a common reading, in increasing reading order.
    pub fn all_cliques(&self) -> &[u64] {
        &self.all_cliques
    }

    /// The size of the largest set of `members` with a common reading (the largest clique),
    /// capped at `cap`. Every clique of `members` lies in one of all states' maximal cliques Q,
    /// and each `members ∩ Q` is a clique, so the largest is the largest of those.
    pub fn max_clique_up_to(&self, members: StateSet, cap: usize) -> usize {
        if self.is_one_clique(members) {
            return members.len().min(cap);
        }
        let best = self
            .all_cliques
            .iter()
            .map(|&q| (members.0 & q).count_ones() as usize)
            .max()
            .unwrap_or(0);
        best.min(cap)
    }

    /// The sets of [`Channel::cliques`] (the maximal sets of `members` with a common reading,
    /// in increasing reading order) without their reading ranges, appended to `out`. They are
    /// the maximal ones among `members ∩ Q` over all states' maximal cliques Q in reading
    /// order; since each state's cliques are consecutive, one of those lies inside another
    /// only if it lies inside a neighbour (skipping empty and repeated ones).
    pub fn clique_sets(&self, members: StateSet, out: &mut Vec<StateSet>) {
        let (mut before, mut current) = (0u64, 0u64);
        for &q in &self.all_cliques {
            let next = members.0 & q;
            if next == 0 || next == current {
                continue;
            }
            if current != 0 && current & !before != 0 && current & !next != 0 {
                out.push(StateSet(current));
            }
            before = current;
            current = next;
        }
        if current != 0 && current & !before != 0 {
            out.push(StateSet(current));
        }
    }

    /// The distinct maximal sets of states of `members` with a common reading, in increasing
    /// reading order, each with the readings assigned to it. A sweep: the set of intervals alive
    /// just before an end that follows a start is maximal (interval graphs); between two such
    /// peaks the alive set first shrinks (still inside the earlier set) and then grows (inside
    /// the later one), so the assigned ranges are contiguous and cover every reading that some
    /// member's interval contains.
    pub fn cliques(&self, members: StateSet, out: &mut Vec<Clique>) {
        out.clear();
        if self.is_one_clique(members) {
            // One clique, assigned every reading from the first start to the last end (what
            // the sweep gives for it).
            if !members.is_empty() {
                let (lo, hi) = members
                    .iter()
                    .filter_map(|j| self.intervals.get(j))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
                        (lo.min(i[0]), hi.max(i[1]))
                    });
                out.push(Clique {
                    set: members,
                    range: [lo, hi],
                });
            }
            return;
        }
        let mut alive = 0u64;
        let mut last_was_start = false;
        let mut phase_lo = f64::NAN;
        let mut open: Option<usize> = None; // index in `out` of the clique whose range is open
        for &(value, is_end, j) in &self.events {
            let bit = 1u64 << j;
            if members.0 & bit == 0 {
                continue;
            }
            if is_end {
                if last_was_start {
                    out.push(Clique {
                        set: StateSet(alive),
                        range: [phase_lo, f64::NAN],
                    });
                    open = Some(out.len() - 1);
                }
                alive &= !bit;
                last_was_start = false;
                if alive == 0
                    && let Some(k) = open.take()
                {
                    out[k].range[1] = value;
                }
            } else {
                if !last_was_start {
                    // A new growth phase: from `value` on, readings belong to the next clique,
                    // so the open range ends just below it (ranges stay disjoint).
                    if let Some(k) = open.take() {
                        out[k].range[1] = value.next_down();
                    }
                    phase_lo = value;
                }
                alive |= bit;
                last_was_start = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sets(ch: &Channel, members: StateSet) -> Vec<(Vec<usize>, [f64; 2])> {
        let mut out = Vec::new();
        ch.cliques(members, &mut out);
        out.iter()
            .map(|c| (c.set.to_vec(), [c.range[0].round(), c.range[1].round()]))
            .collect()
    }

    #[test]
    fn one_clique_exactly_when_intervals_pairwise_overlap() {
        let ch = Channel::new(vec![
            [0.0, 1.0],
            [2.0, 4.0],
            [3.0, 6.0],
            [5.0, 7.0],
            [0.5, 5.5],
        ]);
        for bits in 1u64..32 {
            let m = StateSet(bits);
            let pairwise = m.iter().all(|a| m.iter().all(|b| ch.overlap(a, b)));
            assert_eq!(ch.is_one_clique(m), pairwise, "{m}");
            let mut out = Vec::new();
            ch.cliques(m, &mut out);
            assert_eq!(out.len() == 1, pairwise, "{m}: {out:?}");
        }
        assert!(!ch.is_common());
        assert!(Channel::new(vec![[0.0, 2.0], [1.0, 3.0]]).is_common());
    }

    #[test]
    fn overlap_is_not_transitive() {
        // Paper Figure 7: s1 alone; s2–s3 and s3–s4 overlap but s2, s4 do not.
        let ch = Channel::new(vec![[0.0, 1.0], [2.0, 4.0], [3.0, 6.0], [5.0, 7.0]]);
        let got = sets(&ch, StateSet::all(4));
        assert_eq!(
            got,
            vec![
                (vec![0], [0.0, 1.0]),
                (vec![1, 2], [2.0, 5.0]),
                (vec![2, 3], [5.0, 7.0])
            ]
        );
        let mut out = Vec::new();
        ch.cliques(StateSet::all(4), &mut out);
        assert!(
            out[1].range[1] < out[2].range[0],
            "assigned ranges are disjoint"
        );
        // Without s3, s2 and s4 are apart.
        let got = sets(&ch, StateSet::from_ids([1, 3]));
        assert_eq!(got, vec![(vec![1], [2.0, 4.0]), (vec![3], [5.0, 7.0])]);
    }

    #[test]
    fn nested_and_touching_intervals() {
        let ch = Channel::new(vec![[0.0, 10.0], [2.0, 3.0], [3.0, 4.0], [20.0, 21.0]]);
        let got = sets(&ch, StateSet::all(4));
        // Touching closed intervals share the reading 3.
        assert_eq!(
            got,
            vec![(vec![0, 1, 2], [0.0, 10.0]), (vec![3], [20.0, 21.0])]
        );
    }

    #[test]
    fn every_reading_of_a_member_maps_to_a_superset_of_its_consistent_states() {
        let ch = Channel::new(vec![[1.0, 2.0], [1.5, 10.0], [5.0, 6.0], [0.0, 1.2]]);
        let mut out = Vec::new();
        ch.cliques(StateSet::all(4), &mut out);
        for k in 0..=1100 {
            let f = f64::from(k) * 0.01;
            let consistent = StateSet::from_ids(
                (0..4).filter(|&j| ch.intervals[j][0] <= f && f <= ch.intervals[j][1]),
            );
            if consistent.is_empty() {
                continue;
            }
            let mut fits = out.iter().filter(|c| c.range[0] <= f && f <= c.range[1]);
            let branch = fits.next();
            assert!(fits.next().is_none(), "reading {f} fits two branches");
            let branch = branch.unwrap_or_else(|| panic!("reading {f} fits no branch"));
            assert!(
                consistent.is_subset(branch.set),
                "reading {f}: {consistent} ⊄ {}",
                branch.set
            );
        }
    }

    /// The neighbour test of `clique_sets` and the largest-clique count give what the sweep
    /// gives, for every subset of random interval families (integer endpoints, so that
    /// intervals touch, nest and repeat).
    #[test]
    fn clique_sets_and_largest_clique_match_the_sweep() {
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut next = |m: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x % m
        };
        for _ in 0..60 {
            let n = 2 + next(9) as usize;
            let intervals: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    let lo = next(12) as f64;
                    [lo, lo + next(5) as f64]
                })
                .collect();
            let ch = Channel::new(intervals);
            let mut swept = Vec::new();
            let mut fast = Vec::new();
            for members in 1..1u64 << n {
                let members = StateSet(members);
                ch.cliques(members, &mut swept);
                fast.clear();
                ch.clique_sets(members, &mut fast);
                let expected: Vec<StateSet> = swept.iter().map(|c| c.set).collect();
                assert_eq!(fast, expected, "{:?}, members {members}", ch.intervals);
                let largest = expected.iter().map(|c| c.len()).max().unwrap_or(0);
                assert_eq!(ch.max_clique_up_to(members, 64), largest);
                assert_eq!(ch.max_clique_up_to(members, 2), largest.min(2));
            }
        }
    }
}
