//! Closed-form area integrals of the friction of a rotation (paper §7.2.1, eq. 7) over a polygon
//! carrying a linear pressure: exact whatever the polygon's vertex count or shape.
//!
//! With d = q − q_c the offset from the centre of rotation q_c, every integrand of the friction
//! wrench and of its derivative is a polynomial in d times a power of |d|, i.e. a sum of
//! functions f homogeneous of some degree k > −2. For those, div(d·f) = (k + 2)·f, so by the
//! divergence theorem ∫_Q f dA = 1/(k + 2) · Σ_edges h_e ∫_e f ds, h_e = d·n the signed distance
//! from q_c to the edge's line (constant along the edge), and each edge integral is elementary
//! in t, the coordinate along the edge from the foot of the perpendicular: |d|² = t² + h².
//! The singular point d = 0 contributes nothing (the integrands are O(|d|^k) with k > −2).
//!
//! The edge sum is a line integral, so a polygon whose boundary runs back and forth along a line
//! (Sutherland–Hodgman's output for a non-convex outline) integrates exactly as the region it
//! bounds.

use nalgebra::{Matrix2, Vector2};

/// Area integrals over a polygon, in the coordinates d = q − q_c about the centre of rotation,
/// with a linear weight w(d) = α + β·d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RotationIntegrals {
    /// ∫ w·d/|d| dA.
    pub(crate) direction: Vector2<f64>,
    /// ∫ w·|d| dA.
    pub(crate) distance: f64,
    /// ∫ w·d dᵀ/|d|³ dA (the curvature of the dissipated power), when asked for.
    pub(crate) curvature: Matrix2<f64>,
}

/// The integrals of [`RotationIntegrals`] over the counter-clockwise `polygon` about the centre
/// of rotation `center`, weight α + β·d.
///
/// Per edge, with unit direction u, outward normal n, d = h·n + t·u, ρ = |d| = √(t² + h²):
///
/// - ∫ρ⁻¹ dt = asinh(t/|h|), ∫tρ⁻¹ = ρ, ∫t²ρ⁻¹ = (tρ − h²·asinh(t/|h|))/2,
/// - ∫ρ dt = (tρ + h²·asinh(t/|h|))/2, ∫tρ = ρ³/3,
/// - ∫ρ⁻³ dt = t/(h²ρ), ∫tρ⁻³ = −1/ρ, ∫t²ρ⁻³ = asinh(t/|h|) − t/ρ, ∫t³ρ⁻³ = ρ + h²/ρ;
///
/// and the area integrals follow by ∫_Q f = Σ h/(k + 2)·∫_e f ds (module docs), k the degree:
/// 0 for d/|d| and (β·d)·d dᵀ/|d|³, 1 for |d| and d dᵀ/|d|, 2 for d|d|, −1 for d dᵀ/|d|³.
pub(crate) fn rotation_integrals(
    polygon: &[Vector2<f64>],
    center: &Vector2<f64>,
    alpha: f64,
    beta: &Vector2<f64>,
    with_curvature: bool,
) -> RotationIntegrals {
    let mut g1 = Vector2::zeros(); // ∫ d/ρ
    let mut g2 = Matrix2::zeros(); // ∫ d dᵀ/ρ
    let mut s0 = 0.0; // ∫ ρ
    let mut s1 = Vector2::zeros(); // ∫ d ρ
    let mut k = Matrix2::zeros(); // ∫ (α + β·d) d dᵀ/ρ³
    let Some(last) = polygon.last() else {
        return RotationIntegrals {
            direction: Vector2::zeros(),
            distance: 0.0,
            curvature: Matrix2::zeros(),
        };
    };
    let mut p1 = last - center;
    for vertex in polygon {
        let p0 = p1;
        p1 = vertex - center;
        let e = p1 - p0;
        let len = e.dot(&e).sqrt();
        if len.is_nan() || len == 0.0 {
            continue;
        }
        let u = e / len;
        let n = Vector2::new(u.y, -u.x);
        let h = p0.dot(&n);
        let (t0, t1) = (p0.dot(&u), p1.dot(&u));
        // An edge on a line through q_c contributes h·(…) = 0; below this the terms vanish in
        // round-off (they are O(h·ln h)).
        if h.abs() <= 1e-14 * (t0.abs() + t1.abs()) {
            continue;
        }
        let h2 = h * h;
        // ρ from t and h (not |p|), so that ρ² − t² = h² holds to round-off in every term below.
        let (r0, r1) = ((t0 * t0 + h2).sqrt(), (t1 * t1 + h2).sqrt());
        let dr = (t1 - t0) * (t1 + t0) / (r1 + r0); // ρ1 − ρ0 without cancellation
        let asinh = delta_asinh(t0, t1, r0, r1, dr, h2);
        let trho = t1 * r1 - t0 * r0;
        let i_m1 = [asinh, dr, (trho - h2 * asinh) / 2.0];
        let i_1 = [(trho + h2 * asinh) / 2.0, (r1.powi(3) - r0.powi(3)) / 3.0];
        let nn = n * n.transpose();
        let nu = n * u.transpose() + u * n.transpose();
        let uu = u * u.transpose();
        g1 += (n * (h * i_m1[0]) + u * i_m1[1]) * (h / 2.0);
        g2 += (nn * (h2 * i_m1[0]) + nu * (h * i_m1[1]) + uu * i_m1[2]) * (h / 3.0);
        s0 += i_1[0] * h / 3.0;
        s1 += (n * (h * i_1[0]) + u * i_1[1]) * (h / 4.0);
        if with_curvature {
            let tr = t1 / r1 - t0 / r0;
            // h²·∫ρ⁻³ = tr; the others as listed above.
            let i_m3 = [
                tr,
                1.0 / r0 - 1.0 / r1,
                asinh - tr,
                dr + h2 * (1.0 / r1 - 1.0 / r0),
            ];
            // Degree −1: ∫ d dᵀ/ρ³ ds = nnᵀ·h²∫ρ⁻³ + (nuᵀ + unᵀ)·h∫tρ⁻³ + uuᵀ·∫t²ρ⁻³.
            let t2 = nn * i_m3[0] + nu * (h * i_m3[1]) + uu * i_m3[2];
            // Degree 0: β·d = h(β·n) + t(β·u) times the same, one power of t up.
            let (bn, bu) = (beta.dot(&n), beta.dot(&u));
            let t3 = (nn * (h * i_m3[0]) + nu * (h2 * i_m3[1]) + uu * (h * i_m3[2])) * bn
                + (nn * (h * i_m3[1]) * h + nu * (h * i_m3[2]) + uu * i_m3[3]) * bu;
            k += t2 * (alpha * h) + t3 * (h / 2.0);
        }
    }
    RotationIntegrals {
        direction: g1 * alpha + g2 * beta,
        distance: s0 * alpha + beta.dot(&s1),
        curvature: k,
    }
}

/// asinh(t1/|h|) − asinh(t0/|h|) for ρ_i = √(t_i² + h²) and dρ = ρ1 − ρ0, with one logarithm
/// and no cancellation. With asinh(t/|h|) = ln((t + ρ)/|h|):
///
/// - t0, t1 ≥ 0: ln((t1 + ρ1)/(t0 + ρ0)) = ln_1p(((t1 − t0) + dρ)/(t0 + ρ0));
/// - t0, t1 ≤ 0: ln((ρ0 − t0)/(ρ1 − t1)) = −ln_1p((dρ − (t1 − t0))/(ρ0 − t0));
/// - signs apart: ln((t1 + ρ1)(ρ0 − t0)/h²), each factor free of cancellation (negated when
///   t1 < 0 < t0, by the symmetry asinh(−x) = −asinh(x)).
fn delta_asinh(t0: f64, t1: f64, r0: f64, r1: f64, dr: f64, h2: f64) -> f64 {
    if t0 >= 0.0 && t1 >= 0.0 {
        ((t1 - t0 + dr) / (t0 + r0)).ln_1p()
    } else if t0 <= 0.0 && t1 <= 0.0 {
        -((dr - (t1 - t0)) / (r0 - t0)).ln_1p()
    } else if t0 < 0.0 {
        ((t1 + r1) * (r0 - t0) / h2).ln()
    } else {
        -((r1 - t1) * (t0 + r0) / h2).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-logarithm difference equals the plain difference of `f64::asinh` wherever the
    /// latter has no cancellation to lose digits to, in every sign case.
    #[test]
    fn delta_asinh_is_the_difference_of_asinh() {
        let h = 0.3_f64;
        let values: [f64; 7] = [-5.0, -1.0, -0.2, 0.0, 0.2, 1.0, 5.0];
        for t0 in values {
            for t1 in values {
                let (r0, r1) = (t0.hypot(h), t1.hypot(h));
                let dr = (t1 - t0) * (t1 + t0) / (r1 + r0);
                let got = delta_asinh(t0, t1, r0, r1, dr, h * h);
                let want = (t1 / h).asinh() - (t0 / h).asinh();
                assert!((got - want).abs() <= 1e-14, "{t0} → {t1}: {got} vs {want}");
            }
        }
    }

    /// Far along the line (t ≫ h, both of one sign), the difference keeps its relative precision:
    /// asinh(t1/h) − asinh(t0/h) → ln(t1/t0) for a short step t0 → t1 = t0·(1 + ε).
    #[test]
    fn delta_asinh_keeps_precision_far_along_the_line() {
        let (h, t0, eps) = (1e-3_f64, 10.0_f64, 1e-9_f64);
        let t1 = t0 * (1.0 + eps);
        for sign in [1.0, -1.0] {
            let (a, b) = (sign * t0, sign * t1);
            let (r0, r1) = (a.hypot(h), b.hypot(h));
            let dr = (b - a) * (b + a) / (r1 + r0);
            let got = delta_asinh(a, b, r0, r1, dr, h * h);
            // d/dt asinh(t/h) = 1/ρ, so the difference is (t1 − t0)/ρ to first order.
            let want = (b - a) / (0.5 * (r0 + r1));
            assert!(((got - want) / want).abs() < 1e-8, "{got} vs {want}");
        }
    }
}
