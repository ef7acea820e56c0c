//! A family of state sets indexed for the one query backward induction asks of it: does some
//! member contain a given set? Members are kept largest first in blocks of 64; per block and
//! state, the members lacking that state form one bit mask, so one block answers with a word
//! operation per state of the query (and usually stops after a few: members lack states).
//! A family that is queried more than it grows is also split by state, rarest first: a query
//! scans only the members holding its rarest states.

/// How many of a query's rarest states a family is split by ([`Cover::split`]).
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
    /// Per block of 64 members, the size of its first (largest) member.
    block_size: Vec<u32>,
    /// `lacks[64·b + r]`: bit j set when member 64·b + j of block b lacks the state of rank r
    /// (bits past the last member are set: those members lack everything).
    lacks: Vec<u64>,
    /// `rank[s]`: the position of state s in increasing order of how many members hold it,
    /// once [`Cover::rarest_first`] fixed it (empty until then: each state is its own rank).
    /// A query tries its states by rank, the rarest first, which rule out the most members.
    rank: Vec<u8>,
    /// `holding[r]`: the members holding the state of rank r (for a part of a split family,
    /// ranks after those the part holds), indexed alike, once [`Cover::rarest_first`] split
    /// the family (empty until then, and for small families): see [`Cover::split`].
    holding: Vec<Cover>,
}

impl Cover {
    /// The index of `members`, which must be sorted by decreasing size (as
    /// [`crate::levels`]' maximal sets are).
    pub fn new(members: Vec<u64>) -> Self {
        Self::ranked(members, Vec::new())
    }

    /// The index of `members` (sorted by decreasing size) with states ranked by `rank`.
    fn ranked(members: Vec<u64>, rank: Vec<u8>) -> Self {
        let mut cover = Self {
            rank,
            ..Self::default()
        };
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
        let j = self.members.len() % 64;
        if j == 0 {
            self.block_size.push(member.count_ones());
            self.lacks.extend_from_slice(&[u64::MAX; 64]);
        }
        let base = self.lacks.len() - 64;
        let mut ranks = self.to_ranks(member);
        while ranks != 0 {
            let r = ranks.trailing_zeros() as usize;
            ranks &= ranks - 1;
            self.lacks[base + r] &= !(1u64 << j);
            if let Some(holding) = self.holding.get_mut(r) {
                holding.push(member);
            }
        }
        self.members.push(member);
    }

    /// This index with its queries trying the states fewest members hold first, and split by
    /// state (see [`Cover::split`]), for a family that is mostly queried from now on (a later
    /// [`Cover::push`] costs a push per split the member lies in).
    pub fn rarest_first(self) -> Self {
        let rank = rarest_first_ranks(&self.members);
        let mut budget = SPLIT_COPIES_PER_MEMBER.saturating_mul(self.members.len());
        let mut ranked = Cover::ranked(self.members, rank);
        ranked.split(0, SPLIT_DEPTH, &mut budget);
        ranked
    }

    /// An empty family to be grown by [`Cover::push`] and queried on the way, split by the
    /// rarest state of a query, states ranked as in `like` (the sets it will be built from;
    /// where they fit in [`SPLIT_MIN_BLOCKS`] blocks, not split).
    pub fn growing_like(like: &[u64]) -> Self {
        if like.len() <= 64 * SPLIT_MIN_BLOCKS {
            return Self::default();
        }
        let rank = rarest_first_ranks(like);
        Self {
            holding: vec![Cover::ranked(Vec::new(), rank.clone()); 64],
            ..Cover::ranked(Vec::new(), rank)
        }
    }

    /// Splits the members by each state of rank `from` or later they hold, and each part
    /// again by the states ranked after that one, `depth` states deep, while the copies of
    /// members this takes fit in `budget`: a query then scans only the members holding its
    /// `depth` rarest states. Families of at most [`SPLIT_MIN_BLOCKS`] blocks are not split
    /// (a scan of them costs no more than the lookup).
    fn split(&mut self, from: usize, depth: usize, budget: &mut usize) {
        if depth == 0 || self.blocks() <= SPLIT_MIN_BLOCKS || from >= 64 {
            return;
        }
        let later = u64::MAX << from;
        let copies: usize = self
            .members
            .iter()
            .map(|&m| (self.to_ranks(m) & later).count_ones() as usize)
            .sum();
        let Some(left) = budget.checked_sub(copies) else {
            return;
        };
        *budget = left;
        let mut holding = vec![Cover::ranked(Vec::new(), self.rank.clone()); 64];
        for &m in &self.members {
            let mut ranks = self.to_ranks(m) & later;
            while ranks != 0 {
                let r = ranks.trailing_zeros() as usize;
                ranks &= ranks - 1;
                holding[r].push(m);
            }
        }
        // A query's next state ranks after the one its part holds.
        for (r, part) in holding.iter_mut().enumerate() {
            part.split(r + 1, depth - 1, budget);
        }
        self.holding = holding;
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
        self.block_size.len()
    }

    /// Whether some member contains `set` (the empty set lies in any member, so in a
    /// non-empty family): only the members holding its rarest states are tried, as deep as
    /// the family is split.
    pub fn covers(&self, set: u64) -> bool {
        if set == 0 {
            return !self.members.is_empty();
        }
        let ranks = self.to_ranks(set);
        let mut part = self;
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

    /// Whether some member of at least `size` states holds the states whose ranks are `ranks`,
    /// block by block, trying the states rarest first. Blocks whose largest member is smaller
    /// than `size` are skipped: so is every later block.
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
                Cover::new(members.clone()).rarest_first(),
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
            let split = split_depth(&Cover::new(members).rarest_first());
            assert_eq!(
                split >= 2,
                count == 3000,
                "{count} members, split {split} deep"
            );
        }
    }

    /// How many states deep a family is split at most.
    fn split_depth(cover: &Cover) -> usize {
        cover
            .holding
            .iter()
            .map(|part| 1 + split_depth(part))
            .max()
            .unwrap_or(0)
    }
}
