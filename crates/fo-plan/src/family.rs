//! A family of state sets, each with a strength, that answers "is some member of at least this
//! strength inside this set?" quickly: the monotonicity tables of the optimal search.
//!
//! Members are bucketed by their two lowest states, so a query only looks at the buckets of
//! pairs inside the queried set that hold members. Only minimal members are kept: a member
//! inside another one with at least its strength makes the other redundant.

/// Buckets are indexed by `64 · lowest + second lowest` (a one-state member uses its state
/// twice).
const BUCKETS: usize = 64 * 64;

/// Minimal members of a family of `u64` state sets with strengths.
#[derive(Debug, Clone)]
pub(crate) struct SetFamily {
    buckets: Vec<Vec<(u64, u16)>>,
    /// `seconds[a]`: the second states `b` whose bucket `(a, b)` is non-empty.
    seconds: [u64; 64],
    /// The strongest empty member, if any (the empty set lies inside every set).
    empty: Option<u16>,
    len: usize,
    max_len: usize,
}

impl SetFamily {
    /// An empty family that stops taking members beyond `max_len` (a cap only loses pruning).
    pub fn new(max_len: usize) -> Self {
        Self {
            buckets: vec![Vec::new(); BUCKETS],
            seconds: [0; 64],
            empty: None,
            len: 0,
            max_len,
        }
    }

    fn key(set: u64) -> Option<usize> {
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
        Some(a * 64 + b)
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
                if self.buckets[a * 64 + b]
                    .iter()
                    .any(|&(m, s)| s >= strength && m & !set == 0)
                {
                    return true;
                }
            }
        }
        false
    }

    /// Adds `set` with `strength`, dropping the members it makes redundant (those holding it
    /// with no greater strength). Does nothing if a member already implies it.
    pub fn insert(&mut self, set: u64, strength: u16) {
        if self.any_inside(set, strength) {
            return;
        }
        // Members holding `set` have their lowest state at or below `set`'s lowest.
        let mut firsts = if set == 0 {
            u64::MAX
        } else {
            (set & set.wrapping_neg()).wrapping_shl(1).wrapping_sub(1)
        };
        while firsts != 0 {
            let a = firsts.trailing_zeros() as usize;
            firsts &= firsts - 1;
            let mut seconds = self.seconds[a];
            while seconds != 0 {
                let b = seconds.trailing_zeros() as usize;
                seconds &= seconds - 1;
                let bucket = &mut self.buckets[a * 64 + b];
                let before = bucket.len();
                bucket.retain(|&(m, s)| !(set & !m == 0 && s <= strength));
                self.len -= before - bucket.len();
                if bucket.is_empty() {
                    self.seconds[a] &= !(1u64 << b);
                }
            }
        }
        if self.len >= self.max_len {
            return;
        }
        match Self::key(set) {
            None => self.empty = Some(self.empty.map_or(strength, |s| s.max(strength))),
            Some(k) => {
                self.buckets[k].push((set, strength));
                self.seconds[k / 64] |= 1u64 << (k % 64);
                self.len += 1;
            }
        }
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
