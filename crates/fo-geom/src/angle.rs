//! Angle arithmetic on the circle (all angles in radians).

use std::f64::consts::{PI, TAU};

/// Wraps an angle into `[0, 2π)` (radians).
#[must_use]
pub fn wrap_2pi(angle_rad: f64) -> f64 {
    // `+ 0.0` turns −0.0 into 0.0.
    let a = angle_rad.rem_euclid(TAU) + 0.0;
    // `rem_euclid` can return exactly TAU for tiny negative inputs.
    if a >= TAU { 0.0 } else { a }
}

/// Wraps an angle into `(-π, π]` (radians).
#[must_use]
pub fn wrap_pi(angle_rad: f64) -> f64 {
    let a = wrap_2pi(angle_rad);
    if a > PI { a - TAU } else { a }
}

/// Smallest absolute difference between two angles on the circle, in `[0, π]` (radians).
#[must_use]
pub fn circular_distance(a_rad: f64, b_rad: f64) -> f64 {
    wrap_pi(a_rad - b_rad).abs()
}

/// The unit vector `(cos φ, sin φ)` of a facing angle φ (radians).
#[must_use]
pub fn unit(angle_rad: f64) -> nalgebra::Vector2<f64> {
    nalgebra::Vector2::new(angle_rad.cos(), angle_rad.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_range() {
        assert_eq!(wrap_2pi(-1e-18), 0.0);
        assert!((wrap_2pi(-PI / 2.0) - 1.5 * PI).abs() < 1e-15);
        assert!((wrap_pi(1.5 * PI) + 0.5 * PI).abs() < 1e-15);
        assert_eq!(wrap_pi(PI), PI);
        assert!((circular_distance(0.1, TAU - 0.1) - 0.2).abs() < 1e-12);
    }
}
