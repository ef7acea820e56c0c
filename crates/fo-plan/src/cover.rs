//! A family of state sets indexed for the one query backward induction asks of it: does some
//! member contain a given set? Members are kept largest first in blocks of 64; per block and
//! state, the members lacking that state form one bit mask, so one block answers with a word
//! operation per state of the query (and usually stops after a few: members lack states).
//! A family that is queried more than it grows is also split by state, rarest first: a query
//! scans only the members holding its rarest states.

/// How many of a query's rarest states a family is split by ([`Part::split`]).
const SPLIT_DEPTH: usize = 3;

/// A family (or a part of one) is split only when it fills more blocks of 64 than this.
const SPLIT_MIN_BLOCKS: usize = 4;

/// Copies of its members a family's splits may hold, per member (what bounds the index's
/// memory: a member of k states lies in up to C(k, 3) parts three states deep).
const SPLIT_COPIES_PER_MEMBER: usize = 64;

/// A family of sets (`u64` bitsets over at most 64 states), largest first, with its
/// superset index.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Cover {
    /// The members, largest first (the order they were added in, which must be that).
    members: Vec<u64>,
    /// `rank[s]`: the position of state s in increasing order of how many members hold it,
    /// once [`Cover::rarest_first`] fixed it (empty until then: each state is its own rank).
    /// A query tries its states by rank, the rarest first, which rule out the most members.
    rank: Vec<u8>,
    /// The members with each state moved to the bit of its rank, indexed.
    index: Part,
}

/// The index of a family, or of a part of a split family, over the members' ranks (see
/// [`Cover::rank`]).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
struct Part {
    /// How many members it holds.
    len: usize,
    /// Per block of 64 members, the size of its first (largest) member.
    block_size: Vec<u32>,
    /// `lacks[64·b + r]`: bit j set when member 64·b + j of block b lacks rank r (bits past
    /// the last member are set: those members lack everything).
    lacks: Vec<u64>,
    /// The ranks a split part copies its members to `holding` by: those from this one on.
    from: u32,
    /// `holding[r]`: the members holding rank r (r ≥ `from`), indexed alike, once the family
    /// is split (empty until then, and for small families): see [`Part::split`].
    holding: Vec<Part>,
}

impl Cover {
    /// The index of `members`, which must be sorted by decreasing size (as
    /// [`crate::levels`]' maximal sets are).
    pub fn new(members: Vec<u64>) -> Self {
        let mut cover = Self::default();
        for m in members {
            cover.push(m);
        }
        cover
    }

    /// `set` with each state moved to the bit of its rank.
    fn to_ranks(&self, set: u64) -> u64 {
        if self.rank.is_empty() {
            return set;
        }
        let mut ranks = 0;
        let mut states = set;
        while states != 0 {
            let s = states.trailing_zeros() as usize;
            states &= states - 1;
            ranks |= 1u64 << self.rank[s];
        }
        ranks
    }

    /// Adds `member`, which must be no larger than any member so far.
    pub fn push(&mut self, member: u64) {
        debug_assert!(
            self.members
                .last()
                .is_none_or(|m| m.count_ones() >= member.count_ones())
        );
        self.index.push(self.to_ranks(member));
        self.members.push(member);
    }

    /// The index of `members` (sorted by decreasing size) for a family that is mostly queried
    /// from now on: its queries try the states fewest members hold first, and it is split by
    /// state (see [`Part::split`]; a later [`Cover::push`] costs a push per split the member
    /// lies in).
    pub fn rarest_first(members: Vec<u64>) -> Self {
        let mut cover = Self {
            rank: rarest_first_ranks(&members),
            ..Self::default()
        };
        let ranked: Vec<u64> = members.iter().map(|&m| cover.to_ranks(m)).collect();
        for &m in &ranked {
            cover.index.push(m);
        }
        let mut budget = SPLIT_COPIES_PER_MEMBER.saturating_mul(ranked.len());
        cover.index.split(&ranked, SPLIT_DEPTH, &mut budget);
        cover.members = members;
        cover
    }

    /// An empty family to be grown by [`Cover::push`] and queried on the way, split by the
    /// rarest state of a query, states ranked as in `like` (the sets it will be built from;
    /// where they fit in [`SPLIT_MIN_BLOCKS`] blocks, not split).
    pub fn growing_like(like: &[u64]) -> Self {
        if like.len() <= 64 * SPLIT_MIN_BLOCKS {
            return Self::default();
        }
        Self {
            rank: rarest_first_ranks(like),
            index: Part {
                holding: vec![Part::default(); 64],
                ..Part::default()
            },
            ..Self::default()
        }
    }

    /// The members, largest first.
    pub fn members(&self) -> &[u64] {
        &self.members
    }

    /// The members, largest first, without the index.
    pub fn into_members(self) -> Vec<u64> {
        self.members
    }

    /// The number of blocks of 64 members (what a query costs at most, in blocks).
    pub fn blocks(&self) -> usize {
        self.index.blocks()
    }

    /// Whether some member contains `set` (the empty set lies in any member, so in a
    /// non-empty family): only the members holding its rarest states are tried, as deep as
    /// the family is split.
    pub fn covers(&self, set: u64) -> bool {
        if set == 0 {
            return !self.members.is_empty();
        }
        let ranks = self.to_ranks(set);
        let mut part = &self.index;
        let mut rest = ranks;
        while rest != 0
            && let Some(next) = part.holding.get(rest.trailing_zeros() as usize)
        {
            part = next;
            rest &= rest - 1;
        }
        // Every member of the part holds the states walked down to it.
        part.scan(rest, ranks.count_ones())
    }
}

impl Part {
    /// Adds a member given by its ranks, which must be no larger than any member so far, and
    /// copies it to the parts of its ranks from [`Part::from`] on where the part is split.
    fn push(&mut self, ranks: u64) {
        let j = self.len % 64;
        if j == 0 {
            self.block_size.push(ranks.count_ones());
            self.lacks.extend_from_slice(&[u64::MAX; 64]);
        }
        let base = self.lacks.len() - 64;
        let mut rest = ranks;
        while rest != 0 {
            let r = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            self.lacks[base + r] &= !(1u64 << j);
        }
        if !self.holding.is_empty() {
            let mut later = ranks & u64::MAX.checked_shl(self.from).unwrap_or(0);
            while later != 0 {
                let r = later.trailing_zeros() as usize;
                later &= later - 1;
                if let Some(part) = self.holding.get_mut(r) {
                    part.push(ranks);
                }
            }
        }
        self.len += 1;
    }

    /// The number of blocks of 64 members.
    fn blocks(&self) -> usize {
        self.block_size.len()
    }

    /// Splits the members (`members`, by rank, as pushed) by each rank from [`Part::from`] on
    /// they hold, and each part again by the ranks after that one, `depth` ranks deep, while
    /// the copies of members this takes fit in `budget`: a query then scans only the members
    /// holding its `depth` rarest states. Parts of at most [`SPLIT_MIN_BLOCKS`] blocks are not
    /// split (a scan of them costs no more than the lookup).
    fn split(&mut self, members: &[u64], depth: usize, budget: &mut usize) {
        if depth == 0 || self.blocks() <= SPLIT_MIN_BLOCKS || self.from >= 64 {
            return;
        }
        let later = u64::MAX << self.from;
        let copies: usize = members
            .iter()
            .map(|&m| (m & later).count_ones() as usize)
            .sum();
        let Some(left) = budget.checked_sub(copies) else {
            return;
        };
        *budget = left;
        let mut lists = vec![Vec::new(); 64];
        for &m in members {
            let mut ranks = m & later;
            while ranks != 0 {
                let r = ranks.trailing_zeros() as usize;
                ranks &= ranks - 1;
                lists[r].push(m);
            }
        }
        // A query's next state ranks after the one its part holds.
        self.holding = (1u32..)
            .zip(lists)
            .map(|(from, list)| {
                let mut part = Part {
                    from,
                    ..Part::default()
                };
                for &m in &list {
                    part.push(m);
                }
                part.split(&list, depth - 1, budget);
                part
            })
            .collect();
    }

    /// Whether some member of at least `size` states holds the ranks `ranks`, block by block,
    /// trying the rarest first. Blocks whose largest member is smaller than `size` are
    /// skipped: so is every later block.
    fn scan(&self, ranks: u64, size: u32) -> bool {
        for (b, &largest) in self.block_size.iter().enumerate() {
            if largest < size {
                return false;
            }
            let lacks = &self.lacks[64 * b..64 * b + 64];
            let mut candidates = u64::MAX;
            let mut rest = ranks;
            while rest != 0 && candidates != 0 {
                candidates &= !lacks[rest.trailing_zeros() as usize];
                rest &= rest - 1;
            }
            if candidates != 0 {
                return true;
            }
        }
        false
    }
}

/// `rank[s]`: the position of state s in increasing order of how many of `sets` hold it.
fn rarest_first_ranks(sets: &[u64]) -> Vec<u8> {
    let mut held = [0usize; 64];
    for &m in sets {
        let mut states = m;
        while states != 0 {
            let s = states.trailing_zeros() as usize;
            states &= states - 1;
            held[s] += 1;
        }
    }
    let mut order: Vec<u8> = (0..64u8).collect();
    order.sort_by_key(|&s| held[usize::from(s)]);
    let mut rank = vec![0u8; 64];
    for (r, &s) in (0u8..).zip(&order) {
        rank[usize::from(s)] = r;
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The linear scan the index replaces.
    fn scan(members: &[u64], set: u64) -> bool {
        members.iter().any(|&m| set & !m == 0)
    }

    #[test]
    fn answers_as_the_linear_scan() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        // The 3000 members are split (more than SPLIT_MIN_BLOCKS blocks), as deep as the
        // budget allows; the smaller families are not.
        for count in [0usize, 1, 5, 63, 64, 65, 200, 3000] {
            let n = 30;
            let all = (1u64 << n) - 1;
            let mut members: Vec<u64> = (0..count).map(|_| next() & next() & all).collect();
            members.sort_by_key(|m| std::cmp::Reverse(m.count_ones()));
            for cover in [
                Cover::new(members.clone()),
                Cover::rarest_first(members.clone()),
            ] {
                for k in 0..3000 {
                    // Sparse and dense queries, and subsets of members (which must be covered).
                    let set = match k % 3 {
                        0 => next() & next() & next() & all,
                        1 => next() & all,
                        _ => members.get(k % count.max(1)).map_or(0, |m| m & next()),
                    };
                    assert_eq!(
                        cover.covers(set),
                        scan(&members, set),
                        "{count} members, {set:#x}"
                    );
                }
                assert_eq!(cover.covers(0), !members.is_empty());
            }
            let split = split_depth(&Cover::rarest_first(members));
            assert_eq!(
                split >= 2,
                count == 3000,
                "{count} members, split {split} deep"
            );
        }
    }

    /// How many states deep a family is split at most.
    fn split_depth(cover: &Cover) -> usize {
        fn depth(part: &Part) -> usize {
            part.holding.iter().map(|p| 1 + depth(p)).max().unwrap_or(0)
        }
        depth(&cover.index)
    }
}
