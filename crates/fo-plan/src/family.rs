//! A family of state sets, each with a strength, that answers "is some member of at least this
//! strength inside this set?" quickly: the monotonicity tables of the optimal search.
//!
//! Members are kept by their lowest state, so a query only looks at the members whose lowest
//! state it holds, 64 at a time: per block of 64 and per state, the members holding that state
//! form one bit mask, and a member lies inside the set when it holds none of the states outside
//! it (a word operation per such state, which most members hold one of).

/// Members of a family of `u64` state sets with strengths.
#[derive(Debug, Clone)]
pub(crate) struct SetFamily {
    /// `parts[a]`: the members whose lowest state is a.
    parts: Vec<Part>,
    /// The states `a` with members in `parts[a]`.
    nonempty: u64,
    /// The strongest empty member, if any (the empty set lies inside every set).
    empty: Option<u16>,
    len: usize,
    max_len: usize,
}

/// The members of a family with one lowest state, in blocks of 64.
#[derive(Debug, Clone, Default)]
struct Part {
    /// `holds[64·b + s]`: bit j set when member 64·b + j holds state s.
    holds: Vec<u64>,
    /// Per block, the states some member holds, and the largest strength of a member.
    held: Vec<u64>,
    strongest: Vec<u16>,
    /// Per member, its strength.
    strength: Vec<u16>,
}

impl Part {
    /// Whether some member of at least `strength` lies inside `set`.
    fn any_inside(&self, set: u64, strength: u16) -> bool {
        for (b, (&held, &strongest)) in self.held.iter().zip(&self.strongest).enumerate() {
            if strongest < strength {
                continue;
            }
            let holds = &self.holds[64 * b..64 * b + 64];
            let members = (self.strength.len() - 64 * b).min(64);
            let mut inside = u64::MAX >> (64 - members);
            let mut outside = held & !set;
            while outside != 0 && inside != 0 {
                inside &= !holds[outside.trailing_zeros() as usize];
                outside &= outside - 1;
            }
            while inside != 0 {
                let j = inside.trailing_zeros() as usize;
                inside &= inside - 1;
                if self.strength[64 * b + j] >= strength {
                    return true;
                }
            }
        }
        false
    }

    /// Adds `set` with `strength`.
    fn push(&mut self, set: u64, strength: u16) {
        let j = self.strength.len() % 64;
        if j == 0 {
            self.holds.extend_from_slice(&[0; 64]);
            self.held.push(0);
            self.strongest.push(0);
        }
        let b = self.held.len() - 1;
        let mut states = set;
        while states != 0 {
            self.holds[64 * b + states.trailing_zeros() as usize] |= 1u64 << j;
            states &= states - 1;
        }
        self.held[b] |= set;
        self.strongest[b] = self.strongest[b].max(strength);
        self.strength.push(strength);
    }
}

impl SetFamily {
    /// An empty family that stops taking members beyond `max_len` (a cap only loses pruning).
    pub fn new(max_len: usize) -> Self {
        Self {
            parts: vec![Part::default(); 64],
            nonempty: 0,
            empty: None,
            len: 0,
            max_len,
        }
    }

    /// Whether some member of strength at least `strength` lies inside `set`.
    pub fn any_inside(&self, set: u64, strength: u16) -> bool {
        if self.empty.is_some_and(|s| s >= strength) {
            return true;
        }
        let mut firsts = set & self.nonempty;
        while firsts != 0 {
            let a = firsts.trailing_zeros() as usize;
            firsts &= firsts - 1;
            if self.parts[a].any_inside(set, strength) {
                return true;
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
        if set == 0 {
            self.empty = Some(self.empty.map_or(strength, |s| s.max(strength)));
            return;
        }
        if self.len >= self.max_len {
            return;
        }
        let a = set.trailing_zeros() as usize;
        self.parts[a].push(set, strength);
        self.nonempty |= 1u64 << a;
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
