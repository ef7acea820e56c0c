//! Area quadrature over an outline: ear-clipping triangulation, each triangle split into N²
//! congruent sub-triangles, one centroid point per sub-triangle (exact for linear integrands).

use nalgebra::Point2;

use crate::polygon;

/// One quadrature cell: a sub-triangle's centroid and area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Centroid of the cell (m, part frame).
    pub center_m: Point2<f64>,
    /// Area of the cell (m²).
    pub area_m2: f64,
}

/// About `target` cells covering a simple counter-clockwise `outline` (m); see
/// [`cells_of_triangles`].
#[must_use]
pub fn cells(outline: &[Point2<f64>], target: usize) -> Vec<Cell> {
    cells_of_triangles(&polygon::triangulate(outline), target)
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
    }
}
