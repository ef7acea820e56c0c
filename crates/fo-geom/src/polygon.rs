//! Simple-polygon primitives: area, centroid, second moment and triangulation of an outline
//! (metres); whether an outline is simple is [`crate::sweep`]'s.

use nalgebra::{Matrix2, Point2, Vector2};

/// Signed area (m²) by the shoelace formula: positive for a counter-clockwise outline.
#[must_use]
pub fn signed_area(outline: &[Point2<f64>]) -> f64 {
    let n = outline.len();
    (0..n)
        .map(|i| outline[i].coords.perp(&outline[(i + 1) % n].coords))
        .sum::<f64>()
        / 2.0
}

/// Area centroid (m) of a simple polygon with non-zero area.
#[must_use]
pub fn centroid(outline: &[Point2<f64>]) -> Point2<f64> {
    let n = outline.len();
    let origin = outline[0].coords;
    let mut sum = Vector2::zeros();
    let mut twice_area = 0.0;
    for i in 0..n {
        let a = outline[i].coords - origin;
        let b = outline[(i + 1) % n].coords - origin;
        let cross = a.perp(&b);
        sum += (a + b) * cross;
        twice_area += cross;
    }
    Point2::from(origin + sum / (3.0 * twice_area))
}

/// Second moment of area ∫(r − g)(r − g)ᵀ dA (m⁴) about the centroid g, for a
/// counter-clockwise outline.
#[must_use]
pub fn central_second_moment(outline: &[Point2<f64>]) -> Matrix2<f64> {
    let g = centroid(outline).coords;
    let shifted: Vec<Point2<f64>> = outline.iter().map(|p| Point2::from(p.coords - g)).collect();
    moments(&shifted).second
}

/// Area moments of a counter-clockwise polygon about the origin: ∫1, ∫r and ∫r rᵀ dA
/// (m², m³, m⁴), by Green's theorem over its edges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// ∫ dA (m²).
    pub area: f64,
    /// ∫ r dA (m³).
    pub first: Vector2<f64>,
    /// ∫ r rᵀ dA (m⁴).
    pub second: Matrix2<f64>,
}

/// Exact area moments of a counter-clockwise polygon (any number of vertices, possibly empty).
#[must_use]
pub fn moments(poly: &[Point2<f64>]) -> Moments {
    let n = poly.len();
    let (mut area, mut sx, mut sy, mut ixx, mut iyy, mut ixy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let a = poly[i].coords;
        let b = poly[(i + 1) % n].coords;
        let cross = a.perp(&b);
        area += cross;
        sx += (a.x + b.x) * cross;
        sy += (a.y + b.y) * cross;
        ixx += (a.x * a.x + a.x * b.x + b.x * b.x) * cross;
        iyy += (a.y * a.y + a.y * b.y + b.y * b.y) * cross;
        ixy += (2.0 * a.x * a.y + a.x * b.y + b.x * a.y + 2.0 * b.x * b.y) * cross;
    }
    Moments {
        area: area / 2.0,
        first: Vector2::new(sx, sy) / 6.0,
        second: Matrix2::new(ixx / 12.0, ixy / 24.0, ixy / 24.0, iyy / 12.0),
    }
}

/// The part of a convex polygon where the linear function `a + b·r` is positive
/// (Sutherland–Hodgman against one half-plane); counter-clockwise in, counter-clockwise out.
#[must_use]
pub fn clip_positive(poly: &[Point2<f64>], a: f64, b: &Vector2<f64>) -> Vec<Point2<f64>> {
    let n = poly.len();
    let value = |p: &Point2<f64>| a + b.dot(&p.coords);
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (vp, vq) = (value(&p), value(&q));
        if vp > 0.0 {
            out.push(p);
        }
        if (vp > 0.0) != (vq > 0.0) {
            let t = vp / (vp - vq);
            out.push(p + (q - p) * t);
        }
    }
    out
}

/// Triangulates a simple counter-clockwise polygon by ear clipping: `n − 2` triangles, each
/// counter-clockwise, whose areas sum to the polygon's.
#[must_use]
pub fn triangulate(outline: &[Point2<f64>]) -> Vec<[Point2<f64>; 3]> {
    let mut idx: Vec<usize> = (0..outline.len()).collect();
    let mut triangles = Vec::with_capacity(outline.len().saturating_sub(2));
    let mut guard = 0;
    while idx.len() > 3 && guard < 10 * outline.len() * outline.len() {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (outline[ia], outline[ib], outline[ic]);
            if (b - a).perp(&(c - b)) <= 0.0 {
                continue; // reflex or flat: not an ear
            }
            let blocked = idx
                .iter()
                .any(|&j| j != ia && j != ib && j != ic && point_in_triangle(outline[j], a, b, c));
            if !blocked {
                triangles.push([a, b, c]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            // Only reachable through round-off on nearly degenerate outlines: fall back to a fan
            // so the area is still covered.
            break;
        }
    }
    if idx.len() >= 3 {
        for k in 1..idx.len() - 1 {
            triangles.push([outline[idx[0]], outline[idx[k]], outline[idx[k + 1]]]);
        }
    }
    triangles
}

/// Whether `p` lies in the closed counter-clockwise triangle `abc`.
fn point_in_triangle(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> bool {
    (b - a).perp(&(p - a)) >= 0.0 && (c - b).perp(&(p - b)) >= 0.0 && (a - c).perp(&(p - c)) >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l_shape() -> Vec<Point2<f64>> {
        [
            [0.0, 0.0],
            [6.0, 0.0],
            [6.0, 1.0],
            [1.0, 1.0],
            [1.0, 4.0],
            [0.0, 4.0],
        ]
        .iter()
        .map(|p| Point2::new(p[0], p[1]))
        .collect()
    }

    #[test]
    fn l_shape_area_centroid_and_triangles() {
        let l = l_shape();
        assert!((signed_area(&l) - 9.0).abs() < 1e-12);
        // Two rectangles: 6×1 at (3, 0.5) and 1×3 at (0.5, 2.5).
        let g = centroid(&l);
        assert!((g.x - (6.0 * 3.0 + 3.0 * 0.5) / 9.0).abs() < 1e-12);
        assert!((g.y - (6.0 * 0.5 + 3.0 * 2.5) / 9.0).abs() < 1e-12);
        let tris = triangulate(&l);
        assert_eq!(tris.len(), 4);
        let total: f64 = tris.iter().map(|t| signed_area(t)).sum();
        assert!((total - 9.0).abs() < 1e-12);
        assert!(tris.iter().all(|t| signed_area(t) > 0.0));
    }

    #[test]
    fn rectangle_second_moment_matches_closed_form() {
        let (w, h) = (3.0, 2.0);
        let r: Vec<Point2<f64>> = vec![
            Point2::new(0.0, 0.0),
            Point2::new(w, 0.0),
            Point2::new(w, h),
            Point2::new(0.0, h),
        ];
        let j = central_second_moment(&r);
        assert!((j[(0, 0)] - h * w.powi(3) / 12.0).abs() < 1e-12);
        assert!((j[(1, 1)] - w * h.powi(3) / 12.0).abs() < 1e-12);
        assert!(j[(0, 1)].abs() < 1e-12);
    }
}
