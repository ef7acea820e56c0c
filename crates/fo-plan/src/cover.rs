//! A family of state sets indexed for the one query backward induction asks of it: does some
//! member contain a given set? Members are kept largest first in blocks of 64; per block and
//! state, the members lacking that state form one bit mask, so one block answers with a word
//! operation per state of the query (and usually stops after a few: members lack states).

/// A family of sets (`u64` bitsets over at most 64 states), largest first, with its
/// superset index.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Cover {
    /// The members, largest first (the order they were added in, which must be that).
    members: Vec<u64>,
    /// Per block of 64 members, the size of its first (largest) member.
    block_size: Vec<u32>,
    /// `lacks[64·b + s]`: bit j set when member 64·b + j of block b lacks state s (bits past
    /// the last member are set: those members lack everything).
    lacks: Vec<u64>,
    /// The states in increasing order of how many members hold them, once
    /// [`Cover::rarest_first`] fixed it (empty until then): a query tries the rarest states
    /// first, which rule out the most members.
    order: Vec<u8>,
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
        let mut states = member;
        while states != 0 {
            let s = states.trailing_zeros() as usize;
            states &= states - 1;
            self.lacks[base + s] &= !(1u64 << j);
        }
        self.members.push(member);
    }

    /// This index with its queries trying the states fewest members hold first (for a family
    /// that is only queried from now on; a later [`Cover::push`] keeps the order, which stays
    /// correct, only slower).
    pub fn rarest_first(mut self) -> Self {
        let mut held = [0usize; 64];
        for &m in &self.members {
            let mut states = m;
            while states != 0 {
                let s = states.trailing_zeros() as usize;
                states &= states - 1;
                held[s] += 1;
            }
        }
        let mut order: Vec<u8> = (0..64u8).collect();
        order.sort_by_key(|&s| held[usize::from(s)]);
        self.order = order;
        self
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
    /// non-empty family). Blocks whose largest member is smaller than `set` are skipped: so is
    /// every later block.
    pub fn covers(&self, set: u64) -> bool {
        if set == 0 {
            return !self.members.is_empty();
        }
        let size = set.count_ones();
        // The query's states, the rarest first where that order is known.
        let mut states = [0u8; 64];
        let mut len = 0;
        if self.order.is_empty() {
            let mut rest = set;
            while rest != 0 {
                states[len] = rest.trailing_zeros() as u8;
                rest &= rest - 1;
                len += 1;
            }
        } else {
            for &s in &self.order {
                if set >> s & 1 == 1 {
                    states[len] = s;
                    len += 1;
                }
            }
        }
        let states = &states[..len];
        for (b, &largest) in self.block_size.iter().enumerate() {
            if largest < size {
                return false;
            }
            let lacks = &self.lacks[64 * b..64 * b + 64];
            let mut candidates = u64::MAX;
            for &s in states {
                candidates &= !lacks[usize::from(s)];
                if candidates == 0 {
                    break;
                }
            }
            if candidates != 0 {
                return true;
            }
        }
        false
    }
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
        for count in [0usize, 1, 5, 63, 64, 65, 200] {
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
        }
    }
}
