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
    let count = polygon.len();
    for i in 0..count {
        let p0 = polygon[i] - center;
        let p1 = polygon[(i + 1) % count] - center;
        let e = p1 - p0;
        let len = e.norm();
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
        let (r0, r1) = ((t0 * t0 + h2).sqrt(), (t1 * t1 + h2).sqrt());
        let asinh = delta_asinh(t0, t1, r0, r1, h.abs());
        let dr = (t1 * t1 - t0 * t0) / (r1 + r0); // ρ1 − ρ0 without cancellation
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

/// asinh(t1/h) − asinh(t0/h) for h > 0 and ρ_i = √(t_i² + h²), without the cancellation of the
/// plain difference when t0 and t1 are large and of one sign: then it is
/// asinh((t1 − t0)(t1 + t0)/(t1ρ0 + t0ρ1)) (from asinh x − asinh y = asinh(x√(1+y²) − y√(1+x²))).
fn delta_asinh(t0: f64, t1: f64, r0: f64, r1: f64, h: f64) -> f64 {
    if t0 * t1 > 0.0 {
        ((t1 - t0) * (t1 + t0) / (t1 * r0 + t0 * r1)).asinh()
    } else {
        (t1 / h).asinh() - (t0 / h).asinh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense midpoint rule over the square [x0, x1] × [y0, y1] of a function of d.
    fn midpoint(
        x0: f64,
        x1: f64,
        y0: f64,
        y1: f64,
        n: usize,
        f: impl Fn(Vector2<f64>) -> f64,
    ) -> f64 {
        let (hx, hy) = ((x1 - x0) / n as f64, (y1 - y0) / n as f64);
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                sum += f(Vector2::new(
                    x0 + (i as f64 + 0.5) * hx,
                    y0 + (j as f64 + 0.5) * hy,
                ));
            }
        }
        sum * hx * hy
    }

    fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<Vector2<f64>> {
        vec![
            Vector2::new(x0, y0),
            Vector2::new(x1, y0),
            Vector2::new(x1, y1),
            Vector2::new(x0, y1),
        ]
    }

    #[test]
    fn square_about_its_centre_matches_closed_forms() {
        // ∫∫_[0,1]² √(x² + y²) = (√2 + ln(1 + √2))/3 per quarter of [−1, 1]².
        let i = rotation_integrals(
            &rect(-1.0, 1.0, -1.0, 1.0),
            &Vector2::zeros(),
            1.0,
            &Vector2::zeros(),
            true,
        );
        let quarter = (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 3.0;
        assert!((i.distance - 4.0 * quarter).abs() < 1e-13, "{}", i.distance);
        assert!(i.direction.norm() < 1e-13);
        // trace ∫ d dᵀ/|d|³ = ∫ 1/|d| = 8·∫_0^{π/4} sec θ dθ = 8·asinh(1); off-diagonal 0.
        let trace = i.curvature.trace();
        assert!((trace - 8.0 * 1f64.asinh()).abs() < 1e-12, "{trace}");
        assert!(i.curvature[(0, 1)].abs() < 1e-13);
    }

    #[test]
    fn off_centre_rectangle_matches_a_dense_midpoint_rule() {
        // The centre of rotation outside, on the boundary's line, and inside (its cell is then
        // the midpoint rule's worst; the tolerance allows for it).
        let beta = Vector2::new(0.3, -0.7);
        let alpha = 1.1;
        for (x0, y0) in [(0.4, 0.2), (-0.3, -0.5), (0.0, -0.35), (-1.7, 0.3)] {
            let poly = rect(x0, x0 + 1.2, y0, y0 + 0.7);
            let got = rotation_integrals(&poly, &Vector2::zeros(), alpha, &beta, true);
            let n = 1200;
            let w = |d: Vector2<f64>| alpha + beta.dot(&d);
            let (x1, y1) = (x0 + 1.2, y0 + 0.7);
            let dist = midpoint(x0, x1, y0, y1, n, |d| w(d) * d.norm());
            let dx = midpoint(x0, x1, y0, y1, n, |d| w(d) * d.x / d.norm());
            let dy = midpoint(x0, x1, y0, y1, n, |d| w(d) * d.y / d.norm());
            let kxy = midpoint(x0, x1, y0, y1, n, |d| w(d) * d.x * d.y / d.norm().powi(3));
            let kyy = midpoint(x0, x1, y0, y1, n, |d| w(d) * d.y * d.y / d.norm().powi(3));
            assert!(
                (got.distance - dist).abs() < 1e-6,
                "{} vs {dist}",
                got.distance
            );
            assert!(
                (got.direction - Vector2::new(dx, dy)).norm() < 1e-5,
                "{:?}",
                got.direction
            );
            assert!(
                (got.curvature[(0, 1)] - kxy).abs() < 2e-3,
                "{} vs {kxy}",
                got.curvature
            );
            assert!(
                (got.curvature[(1, 1)] - kyy).abs() < 2e-3,
                "{} vs {kyy}",
                got.curvature
            );
        }
    }

    #[test]
    fn a_back_and_forth_boundary_integrates_as_its_region() {
        // An L cut by a line: the boundary runs along the cut twice; splitting the region into
        // two rectangles must give the same integrals.
        let beta = Vector2::new(0.2, 0.4);
        let center = Vector2::new(0.13, -0.21);
        let folded = vec![
            Vector2::new(-1.0, -1.0),
            Vector2::new(1.0, -1.0),
            Vector2::new(1.0, -0.5),
            Vector2::new(-0.5, -0.5),
            Vector2::new(-0.5, 0.5),
            Vector2::new(0.0, 0.5),
            Vector2::new(-0.5, 0.5),
            Vector2::new(-1.0, 0.5),
        ];
        let a = rotation_integrals(&folded, &center, 0.8, &beta, true);
        let parts = [rect(-1.0, 1.0, -1.0, -0.5), rect(-1.0, -0.5, -0.5, 0.5)];
        let (mut d, mut s, mut k) = (Vector2::zeros(), 0.0, Matrix2::zeros());
        for p in &parts {
            let i = rotation_integrals(p, &center, 0.8, &beta, true);
            d += i.direction;
            s += i.distance;
            k += i.curvature;
        }
        assert!((a.distance - s).abs() < 1e-13);
        assert!((a.direction - d).norm() < 1e-13);
        assert!((a.curvature - k).norm() < 1e-12);
    }
}
