//! Symmetry of the push function (paper §4.1): the number p of periods T = 2π/p with
//! f_p(φ + T) = f_p(φ) + T.

use std::f64::consts::TAU;

use crate::angle::circular_distance;
use crate::push::StableState;

/// Angles that agree this closely are equal for symmetry (rad, about 0.006°): far above the
/// floating-point noise of outlines built from cos/sin and the rounding of coordinates written
/// to 0.001 mm on a 10 mm part (coarser rounding is an asymmetry of that size), far below any
/// deliberate asymmetry or a measurable rotation.
pub const SYMMETRY_TOLERANCE_RAD: f64 = 1e-4;

/// Number p of periods of the push function. The push function is fixed by the stable angles ψ_j
/// and the basin limits, so a period T = 2π/p shifts state j onto state j + n/p: it holds when
/// ψ_{j+n/p} − ψ_j ≡ T and hi_{j+n/p} − hi_j ≡ T for every j. p divides n; the largest p that
/// holds is returned (1 for an asymmetric push function).
#[must_use]
pub(crate) fn period_count(states: &[StableState]) -> usize {
    let n = states.len();
    (1..=n)
        .rev()
        .filter(|p| n.is_multiple_of(*p))
        .find(|&p| {
            let shift = n / p;
            let period = TAU / p as f64;
            (0..n).all(|j| {
                let a = &states[j];
                let b = &states[(j + shift) % n];
                circular_distance(b.psi_rad - a.psi_rad, period) < SYMMETRY_TOLERANCE_RAD
                    && circular_distance(b.basin.hi_rad - a.basin.hi_rad, period)
                        < SYMMETRY_TOLERANCE_RAD
            })
        })
        .unwrap_or(1)
}

/// Whether states `i` and `j` are equivalent under the push function's symmetry (paper §4.1:
/// |ψ_i − ψ_j| mod T = 0 with T = 2π/p).
#[must_use]
pub fn equivalent(states: &[StableState], period_count: usize, i: usize, j: usize) -> bool {
    let n = states.len();
    if period_count <= 1 || n == 0 {
        return i == j;
    }
    let shift = n / period_count;
    i % shift == j % shift
}
