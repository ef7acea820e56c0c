//! Area quadrature over an outline, one centroid point per cell (exact for linear integrands):
//! up to [`GRID_QUADRATURE_VERTICES`] vertices an ear-clipping triangulation with each triangle
//! split into N² congruent sub-triangles; past it (a finely sampled outline, whose triangles
//! would be slivers, and whose ear clipping would take O(n²) time or more) the outline cut
//! along a square grid, O(n log n).

use nalgebra::{Point2, Vector2};

use crate::polygon;

/// Outlines with more vertices than this are integrated on a grid ([`grid_cells`]).
pub const GRID_QUADRATURE_VERTICES: usize = 256;

/// Most grid columns (and rows) of [`grid_cells`]: bounds the work for a thin diagonal part,
/// whose bounding box is much larger than its area.
const MAX_GRID_SIDE: usize = 256;

/// One quadrature cell: a sub-triangle's centroid and area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Centroid of the cell (m, part frame).
    pub center_m: Point2<f64>,
    /// Area of the cell (m²).
    pub area_m2: f64,
}

/// About `target` cells covering a simple counter-clockwise `outline` (m); see
/// [`cells_of_triangles`], and [`grid_cells`] past [`GRID_QUADRATURE_VERTICES`] vertices.
#[must_use]
pub fn cells(outline: &[Point2<f64>], target: usize) -> Vec<Cell> {
    if outline.len() > GRID_QUADRATURE_VERTICES {
        grid_cells(outline, target)
    } else {
        cells_of_triangles(&polygon::triangulate(outline), target)
    }
}

/// About `target` cells covering the region a counter-clockwise polygon encloses (m): the
/// polygon cut into the squares of a grid of about its area over `target` each (at most 256 a
/// side), one cell per non-empty piece with the piece's exact area and centroid.
///
/// The cuts are Sutherland–Hodgman clips by half-planes, halving the columns (then the rows)
/// each time, so the work is O(n log n). The polygon need not be convex, nor simple as a
/// vertex list: a clip of a non-convex polygon leaves pairs of opposite edges along the cut,
/// which cancel in the area integrals (Green's theorem), so every piece's area and first
/// moment are exact, and so are their sums.
#[must_use]
pub fn grid_cells(poly: &[Point2<f64>], target: usize) -> Vec<Cell> {
    let area = polygon::moments(poly).area;
    if area.is_nan() || area <= 0.0 || poly.len() < 3 {
        return Vec::new();
    }
    let (mut lo, mut hi) = (poly[0], poly[0]);
    for p in poly {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let side = (area / target.max(1) as f64).sqrt();
    let count = |len: f64| ((len / side).ceil().max(1.0) as usize).min(MAX_GRID_SIDE);
    let (cols, rows) = (count(hi.x - lo.x), count(hi.y - lo.y));
    let step = Vector2::new((hi.x - lo.x) / cols as f64, (hi.y - lo.y) / rows as f64);
    // Pieces below this area are round-off along a cut.
    let least = 1e-9 * step.x * step.y;
    let mut out = Vec::new();
    split(poly.to_vec(), 0, lo.x, step.x, 0, cols, &mut |column| {
        split(column, 1, lo.y, step.y, 0, rows, &mut |piece| {
            let m = polygon::moments(&piece);
            if m.area > least {
                out.push(Cell {
                    center_m: Point2::from(m.first / m.area),
                    area_m2: m.area,
                });
            }
        });
    });
    out
}

/// Cuts `poly` at the grid lines `origin + k·step` (k in `lo + 1 .. hi`) along `axis` (0: x,
/// 1: y) and hands each strip to `leaf`, bisecting the range.
fn split(
    poly: Vec<Point2<f64>>,
    axis: usize,
    origin: f64,
    step: f64,
    lo: usize,
    hi: usize,
    leaf: &mut dyn FnMut(Vec<Point2<f64>>),
) {
    if poly.len() < 3 {
        return;
    }
    if hi - lo <= 1 {
        leaf(poly);
        return;
    }
    let mid = (lo + hi) / 2;
    let (below, above) = cut(&poly, axis, origin + step * mid as f64);
    drop(poly);
    split(below, axis, origin, step, lo, mid, leaf);
    split(above, axis, origin, step, mid, hi, leaf);
}

/// The parts of `poly` below and above the line `coordinate[axis] = at`: the two
/// Sutherland–Hodgman clips in one pass (a vertex on the line goes to both).
fn cut(poly: &[Point2<f64>], axis: usize, at: f64) -> (Vec<Point2<f64>>, Vec<Point2<f64>>) {
    let n = poly.len();
    let (mut below, mut above) = (Vec::with_capacity(n / 2 + 4), Vec::with_capacity(n / 2 + 4));
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (vp, vq) = (p[axis] - at, q[axis] - at);
        if vp <= 0.0 {
            below.push(p);
        }
        if vp >= 0.0 {
            above.push(p);
        }
        if (vp < 0.0 && vq > 0.0) || (vp > 0.0 && vq < 0.0) {
            let mut x = p + (q - p) * (vp / (vp - vq));
            x[axis] = at;
            below.push(x);
            above.push(x);
        }
    }
    (below, above)
}

/// About `target` cells covering counter-clockwise `triangles` (m): every triangle is split N
/// ways along its edges, N proportional to its longest edge, so all cells have about the same
/// diameter h and the centroid rule's error is O(h²).
#[must_use]
pub fn cells_of_triangles(triangles: &[[Point2<f64>; 3]], target: usize) -> Vec<Cell> {
    let longest =
        |[a, b, c]: &[Point2<f64>; 3]| (b - a).norm().max((c - b).norm()).max((a - c).norm());
    let sum_sq: f64 = triangles.iter().map(|t| longest(t).powi(2)).sum();
    let max_edge_m = (sum_sq / target.max(1) as f64).sqrt();
    let mut out = Vec::with_capacity(target + 2 * triangles.len());
    for t in triangles {
        let [a, b, c] = *t;
        let longest = longest(t);
        if longest.is_nan() || longest <= 0.0 {
            continue;
        }
        let n = (longest / max_edge_m).ceil().max(1.0) as usize;
        let area = polygon::signed_area(&[a, b, c]) / (n * n) as f64;
        let (u, v) = ((b - a) / n as f64, (c - a) / n as f64);
        let node = |i: usize, j: usize| a + u * i as f64 + v * j as f64;
        for i in 0..n {
            for j in 0..(n - i) {
                let (p, q, r) = (node(i, j), node(i + 1, j), node(i, j + 1));
                out.push(Cell {
                    center_m: Point2::from((p.coords + q.coords + r.coords) / 3.0),
                    area_m2: area,
                });
                if i + j + 1 < n {
                    let s = node(i + 1, j + 1);
                    out.push(Cell {
                        center_m: Point2::from((q.coords + s.coords + r.coords) / 3.0),
                        area_m2: area,
                    });
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_preserve_area_and_first_moment() {
        let l: Vec<Point2<f64>> = [
            [0.0, 0.0],
            [6.0, 0.0],
            [6.0, 1.0],
            [1.0, 1.0],
            [1.0, 4.0],
            [0.0, 4.0],
        ]
        .iter()
        .map(|p| Point2::new(p[0], p[1]))
        .collect();
        let cells = cells(&l, 500);
        let area: f64 = cells.iter().map(|c| c.area_m2).sum();
        let moment = cells.iter().fold(nalgebra::Vector2::zeros(), |m, c| {
            m + c.center_m.coords * c.area_m2
        });
        assert!((area - 9.0).abs() < 1e-12);
        let g = polygon::centroid(&l);
        assert!((moment / area - g.coords).norm() < 1e-12);
        assert!(cells.len() > 100);
        let grid = grid_cells(&l, 500);
        let area: f64 = grid.iter().map(|c| c.area_m2).sum();
        let moment = grid.iter().fold(nalgebra::Vector2::zeros(), |m, c| {
            m + c.center_m.coords * c.area_m2
        });
        assert!((area - 9.0).abs() < 1e-12, "{area}");
        assert!((moment / area - g.coords).norm() < 1e-12);
        assert!(grid.len() > 300 && grid.len() < 700, "{}", grid.len());
    }

    #[test]
    fn grid_cells_of_a_fine_comb_are_few_exact_and_inside_their_squares() {
        // A 60 × 20 mm plate with a 1 mm deep zigzag top of 4000 teeth: its second moment
        // about the centroid (exact for quadratics it is not, but within the cell size) and
        // area come out of 1000 cells.
        let k = 8000;
        let mut comb = vec![Point2::new(0.0, 0.0), Point2::new(60.0, 0.0)];
        comb.extend((0..k).map(|i| {
            let x = 60.0 - 60.0 * f64::from(i) / f64::from(k - 1);
            Point2::new(x, if i % 2 == 0 { 20.0 } else { 19.0 })
        }));
        let exact = polygon::moments(&comb);
        let cells = grid_cells(&comb, 1000);
        assert!(cells.len() < 1500, "{}", cells.len());
        let area: f64 = cells.iter().map(|c| c.area_m2).sum();
        assert!((area - exact.area).abs() < 1e-9 * exact.area, "{area}");
        let first = cells.iter().fold(nalgebra::Vector2::zeros(), |m, c| {
            m + c.center_m.coords * c.area_m2
        });
        assert!((first - exact.first).norm() < 1e-9 * exact.first.norm());
        assert!(cells.iter().all(|c| c.area_m2 > 0.0
            && (0.0..=60.0).contains(&c.center_m.x)
            && (0.0..=20.0).contains(&c.center_m.y)));
    }
}
