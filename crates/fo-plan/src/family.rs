//! A family of state sets, each with a strength, that answers "is some member of at least this
//! strength inside this set?" quickly: the monotonicity tables of the optimal search.
//!
//! Members are bucketed by their three lowest states, so a query only looks at the buckets of
//! triples inside the queried set that hold members (found through masks of the non-empty
//! ones), not at every member.

use std::collections::HashMap;

use crate::set::SetHash;

/// Members of a family of `u64` state sets with strengths.
#[derive(Debug, Clone)]
pub(crate) struct SetFamily {
    /// Members by the key of their three lowest states (see [`SetFamily::key`]).
    buckets: HashMap<u32, Vec<(u64, u16)>, SetHash>,
    /// `seconds[a]`: the second keys `b` (≥ a) of non-empty buckets with first key `a`.
    seconds: [u64; 64],
    /// `thirds[64·a + b]`: the third keys `c` (≥ b) of non-empty buckets `(a, b, ·)`.
    thirds: Vec<u64>,
    /// The strongest empty member, if any (the empty set lies inside every set).
    empty: Option<u16>,
    len: usize,
    max_len: usize,
}

impl SetFamily {
    /// An empty family that stops taking members beyond `max_len` (a cap only loses pruning).
    pub fn new(max_len: usize) -> Self {
        Self {
            buckets: HashMap::default(),
            seconds: [0; 64],
            thirds: vec![0; 64 * 64],
            empty: None,
            len: 0,
            max_len,
        }
    }

    /// The three lowest states of a non-empty set, the last one repeated when it has fewer.
    fn key(set: u64) -> Option<(usize, usize, usize)> {
        if set == 0 {
            return None;
        }
        let a = set.trailing_zeros() as usize;
        let rest = set & (set - 1);
        let b = if rest == 0 {
            a
        } else {
            rest.trailing_zeros() as usize
        };
        let rest = rest & rest.wrapping_sub(1);
        let c = if rest == 0 {
            b
        } else {
            rest.trailing_zeros() as usize
        };
        Some((a, b, c))
    }

    /// Whether some member of strength at least `strength` lies inside `set`.
    pub fn any_inside(&self, set: u64, strength: u16) -> bool {
        if self.empty.is_some_and(|s| s >= strength) {
            return true;
        }
        let mut firsts = set;
        while firsts != 0 {
            let a = firsts.trailing_zeros() as usize;
            firsts &= firsts - 1;
            let mut seconds = self.seconds[a] & set;
            while seconds != 0 {
                let b = seconds.trailing_zeros() as usize;
                seconds &= seconds - 1;
                let mut thirds = self.thirds[a * 64 + b] & set;
                while thirds != 0 {
                    let c = thirds.trailing_zeros() as usize;
                    thirds &= thirds - 1;
                    let key = (a << 12 | b << 6 | c) as u32;
                    if self.buckets.get(&key).is_some_and(|bucket| {
                        bucket.iter().any(|&(m, s)| s >= strength && m & !set == 0)
                    }) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Adds `set` with `strength`, unless a member already implies it or the family is full.
    /// Members it makes redundant stay: they cost query time but never a wrong answer.
    pub fn insert(&mut self, set: u64, strength: u16) {
        if self.any_inside(set, strength) {
            return;
        }
        let Some((a, b, c)) = Self::key(set) else {
            self.empty = Some(self.empty.map_or(strength, |s| s.max(strength)));
            return;
        };
        if self.len >= self.max_len {
            return;
        }
        self.buckets
            .entry((a << 12 | b << 6 | c) as u32)
            .or_default()
            .push((set, strength));
        self.seconds[a] |= 1u64 << b;
        self.thirds[a * 64 + b] |= 1u64 << c;
        self.len += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The family's answers against a plain list of everything inserted.
    #[test]
    fn agrees_with_a_plain_scan() {
        let mut family = SetFamily::new(usize::MAX);
        let mut all: Vec<(u64, u16)> = Vec::new();
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..3000 {
            // Sparse random sets over 20 states, a few of them empty or single.
            let set = next() & next() & next() & 0xf_ffff;
            let strength = (next() % 5) as u16;
            family.insert(set, strength);
            all.push((set, strength));
            let q = next() & 0xf_ffff | next() & 0xf_ffff;
            let need = (next() % 5) as u16;
            let expected = all.iter().any(|&(m, s)| s >= need && m & !q == 0);
            assert_eq!(
                family.any_inside(q, need),
                expected,
                "query {q:#x} ≥ {need}"
            );
        }
    }
}
