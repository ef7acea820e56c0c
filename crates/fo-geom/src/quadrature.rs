//! Area quadrature over an outline: a grid of equal squares clipped to the outline, one point per
//! piece at its centroid (exact for linear integrands). Every piece lies in one grid square, so
//! the rule's resolution is the grid's however many vertices the outline has and however thin
//! its triangles would be.

use nalgebra::{Matrix2, Point2, Vector2};

use crate::polygon;

/// One quadrature cell: the centroid and area of an outline's piece in one grid square.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Centroid of the cell (m, part frame).
    pub center_m: Point2<f64>,
    /// Area of the cell (m²).
    pub area_m2: f64,
    /// Second moment of the cell about its centroid, ∫(r − center)(r − center)ᵀ dA (m⁴): with
    /// it a linear weight's first moment over the cell is exact too.
    pub second_moment_m4: Matrix2<f64>,
}

/// About `target` cells covering a counter-clockwise `outline` (m): squares of side
/// h = √(area / `target`) in a grid centred on the outline's bounding box, each clipped to the outline
/// (Sutherland–Hodgman, first into columns, then each column into rows). A square that the
/// outline crosses more than once gives one cell for all its pieces (their joint centroid and
/// area), which is still exact for linear integrands. The outline may run back and forth along
/// a line, as [`crate::pressure::Pressure::loaded_region_m`] does.
#[must_use]
pub fn cells(outline: &[Point2<f64>], target: usize) -> Vec<Cell> {
    let area = polygon::signed_area(outline);
    if outline.len() < 3 || area.is_nan() || area <= 0.0 {
        return Vec::new();
    }
    let (mut lo, mut hi) = (outline[0], outline[0]);
    for p in outline {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let side_m = (area / target.max(1) as f64).sqrt();
    // ok: both are finite and positive, and the count is at most the box over one square.
    let columns = (((hi.x - lo.x) / side_m).ceil() as usize).max(1);
    let rows = (((hi.y - lo.y) / side_m).ceil() as usize).max(1);
    // The grid centred on the box, so that an outline symmetric about the box's axes gets
    // symmetric cells.
    let x_start = (lo.x + hi.x - side_m * columns as f64) / 2.0;
    let y_start = (lo.y + hi.y - side_m * rows as f64) / 2.0;
    let mut out = Vec::with_capacity(target + 2 * (columns + rows));
    let tiny = 1e-12 * side_m * side_m;
    for i in 0..columns {
        let x0 = x_start + side_m * i as f64;
        let strip = clip(
            &clip(outline, Vector2::x(), x0),
            -Vector2::x(),
            -(x0 + side_m),
        );
        if strip.len() < 3 {
            continue;
        }
        for j in 0..rows {
            let y0 = y_start + side_m * j as f64;
            let y1 = y0 + side_m;
            let piece = clip(&clip(&strip, Vector2::y(), y0), -Vector2::y(), -y1);
            if piece.len() < 3 {
                continue;
            }
            let m = polygon::moments(&piece);
            if m.area > tiny {
                let g = m.first / m.area;
                out.push(Cell {
                    center_m: Point2::from(g),
                    area_m2: m.area,
                    second_moment_m4: m.second - g * g.transpose() * m.area,
                });
            }
        }
    }
    out
}

/// The part of `poly` where n·p ≥ `offset` (Sutherland–Hodgman against one half-plane).
fn clip(poly: &[Point2<f64>], normal: Vector2<f64>, offset: f64) -> Vec<Point2<f64>> {
    let n = poly.len();
    let value = |p: &Point2<f64>| normal.dot(&p.coords) - offset;
    let mut out = Vec::with_capacity(n + 2);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (vp, vq) = (value(&p), value(&q));
        if vp >= 0.0 {
            out.push(p);
        }
        if (vp >= 0.0) != (vq >= 0.0) {
            let t = vp / (vp - vq);
            out.push(p + (q - p) * t);
        }
    }
    out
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
    fn cells_preserve_area_and_first_moment() {
        let l = l_shape();
        let cells = cells(&l, 500);
        let area: f64 = cells.iter().map(|c| c.area_m2).sum();
        let moment = cells.iter().fold(nalgebra::Vector2::zeros(), |m, c| {
            m + c.center_m.coords * c.area_m2
        });
        assert!((area - 9.0).abs() < 1e-12);
        let g = polygon::centroid(&l);
        assert!((moment / area - g.coords).norm() < 1e-12);
        assert!(cells.len() > 400 && cells.len() < 600, "{}", cells.len());
    }

    #[test]
    fn cells_stay_inside_one_square_of_a_many_vertex_outline() {
        // A disc drawn with 5000 vertices: its ear-clipping triangles are slivers, the grid's
        // cells are not: no cell is larger than one square, and the cell count does not grow
        // with the vertex count.
        let disc = |n: usize| -> Vec<Point2<f64>> {
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    Point2::new(a.cos(), a.sin())
                })
                .collect()
        };
        let coarse = cells(&disc(16), 400);
        let fine = cells(&disc(5000), 400);
        let area: f64 = fine.iter().map(|c| c.area_m2).sum();
        assert!((area - polygon::signed_area(&disc(5000))).abs() < 1e-12);
        let side = (area / 400.0).sqrt();
        assert!(fine.iter().all(|c| c.area_m2 <= side * side * (1.0 + 1e-9)));
        assert!(
            coarse.len().abs_diff(fine.len()) < 40,
            "{} vs {}",
            coarse.len(),
            fine.len()
        );
    }
}
