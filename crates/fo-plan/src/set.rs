//! State sets as `u64` bitsets: bit `i` set means stable state `i` is possible (n ≤ 64).

use std::fmt;

/// A set of stable-state ids `0..64`, one bit per state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct StateSet(pub u64);

impl StateSet {
    /// The empty set.
    pub const EMPTY: StateSet = StateSet(0);

    /// All states `0..n` (n ≤ 64).
    #[must_use]
    pub fn all(n: usize) -> Self {
        if n >= 64 {
            StateSet(u64::MAX)
        } else {
            StateSet((1u64 << n) - 1)
        }
    }

    /// The set holding only `id` (`id` < 64; larger ids give the empty set).
    #[must_use]
    pub fn single(id: usize) -> Self {
        if id < 64 {
            StateSet(1u64 << id)
        } else {
            StateSet::EMPTY
        }
    }

    /// The set of the given ids (ids ≥ 64 are ignored).
    #[must_use]
    pub fn from_ids(ids: impl IntoIterator<Item = usize>) -> Self {
        ids.into_iter().fold(StateSet::EMPTY, |s, id| s.with(id))
    }

    /// This set with `id` added.
    #[must_use]
    pub fn with(self, id: usize) -> Self {
        self | StateSet::single(id)
    }

    /// Whether `id` is in the set.
    #[must_use]
    pub fn contains(self, id: usize) -> bool {
        id < 64 && self.0 >> id & 1 == 1
    }

    /// Number of states in the set.
    #[must_use]
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    #[must_use]
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The smallest id in the set.
    #[must_use]
    pub fn first(self) -> Option<usize> {
        (self.0 != 0).then(|| self.0.trailing_zeros() as usize)
    }

    /// Whether every state of `self` is in `other`.
    #[must_use]
    pub fn is_subset(self, other: StateSet) -> bool {
        self.0 & !other.0 == 0
    }

    /// The ids in increasing order.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        let mut bits = self.0;
        std::iter::from_fn(move || {
            (bits != 0).then(|| {
                let id = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                id
            })
        })
    }

    /// The ids as a vector, increasing.
    #[must_use]
    pub fn to_vec(self) -> Vec<usize> {
        self.iter().collect()
    }
}

impl std::ops::BitOr for StateSet {
    type Output = StateSet;
    fn bitor(self, rhs: StateSet) -> StateSet {
        StateSet(self.0 | rhs.0)
    }
}

impl std::ops::BitOrAssign for StateSet {
    fn bitor_assign(&mut self, rhs: StateSet) {
        self.0 |= rhs.0;
    }
}

impl std::ops::BitAnd for StateSet {
    type Output = StateSet;
    fn bitand(self, rhs: StateSet) -> StateSet {
        StateSet(self.0 & rhs.0)
    }
}

impl fmt::Display for StateSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("{")?;
        for (k, id) in self.iter().enumerate() {
            if k > 0 {
                f.write_str(",")?;
            }
            write!(f, "{id}")?;
        }
        f.write_str("}")
    }
}

/// A fast hash of state sets for the search tables (a multiply-rotate mix of the 64 bits; the
/// keys are not adversarial).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SetHash;

impl std::hash::BuildHasher for SetHash {
    type Hasher = SetHasher;
    fn build_hasher(&self) -> SetHasher {
        SetHasher(0)
    }
}

/// The hasher of [`SetHash`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct SetHasher(u64);

impl std::hash::Hasher for SetHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(26) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
    fn finish(&self) -> u64 {
        self.0 ^ self.0 >> 29
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_operations() {
        let s = StateSet::from_ids([0, 3, 63]);
        assert_eq!(s.len(), 3);
        assert!(s.contains(3) && !s.contains(2) && !s.contains(64));
        assert_eq!(s.to_vec(), vec![0, 3, 63]);
        assert_eq!(s.first(), Some(0));
        assert_eq!(StateSet::all(64).len(), 64);
        assert_eq!(StateSet::all(5).to_vec(), vec![0, 1, 2, 3, 4]);
        assert!(StateSet::from_ids([1, 2]).is_subset(StateSet::all(3)));
        assert!(!StateSet::from_ids([1, 5]).is_subset(StateSet::all(3)));
        assert_eq!(StateSet::from_ids([2, 4]).to_string(), "{2,4}");
        assert_eq!(StateSet::EMPTY.first(), None);
    }
}
