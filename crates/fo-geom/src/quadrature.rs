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
/// (Sutherland–Hodgman). A square that the outline crosses more than once gives one cell for all
/// its pieces (their joint centroid and area), which is still exact for linear integrands. The
/// outline may run back and forth along a line, as
/// [`crate::pressure::Pressure::loaded_region_m`] does.
///
/// The grid is cut by bisection, first into column strips, then each strip into rows: each
/// clip pass handles only the piece between two cuts, so an outline of n vertices costs
/// O(n·log(cells)) passes' worth of vertices, not O(n·√cells) — an outline whose every edge
/// crosses the whole part (a comb) puts all n vertices into every strip.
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
    let grid = Grid {
        x_start: (lo.x + hi.x - side_m * columns as f64) / 2.0,
        y_start: (lo.y + hi.y - side_m * rows as f64) / 2.0,
        side_m,
        tiny_m2: 1e-12 * side_m * side_m,
    };
    let mut out = Vec::with_capacity(target + 2 * (columns + rows));
    grid.columns(outline, 0, columns, rows, &mut out);
    out
}

/// The grid of [`cells`]: its origin and square side (m), and the smallest cell kept (m²).
struct Grid {
    x_start: f64,
    y_start: f64,
    side_m: f64,
    tiny_m2: f64,
}

impl Grid {
    /// The cells of `piece`, the outline between grid columns `first` and `last` (exclusive),
    /// in column order.
    fn columns(
        &self,
        piece: &[Point2<f64>],
        first: usize,
        last: usize,
        rows: usize,
        out: &mut Vec<Cell>,
    ) {
        if piece.len() < 3 {
            return;
        }
        if last - first == 1 {
            self.rows(piece, 0, rows, out);
            return;
        }
        let mid = first + (last - first) / 2;
        let (left, right) = split(piece, Vector2::x(), self.x_start + self.side_m * mid as f64);
        self.columns(&left, first, mid, rows, out);
        self.columns(&right, mid, last, rows, out);
    }

    /// The cells of `piece`, one column strip between grid rows `first` and `last`
    /// (exclusive), in row order.
    fn rows(&self, piece: &[Point2<f64>], first: usize, last: usize, out: &mut Vec<Cell>) {
        if piece.len() < 3 {
            return;
        }
        if last - first > 1 {
            let mid = first + (last - first) / 2;
            let (below, above) =
                split(piece, Vector2::y(), self.y_start + self.side_m * mid as f64);
            self.rows(&below, first, mid, out);
            self.rows(&above, mid, last, out);
            return;
        }
        let m = polygon::moments(piece);
        if m.area > self.tiny_m2 {
            let g = m.first / m.area;
            out.push(Cell {
                center_m: Point2::from(g),
                area_m2: m.area,
                second_moment_m4: m.second - g * g.transpose() * m.area,
            });
        }
    }
}

/// The parts of `poly` where n·p ≤ `offset` and where n·p ≥ `offset`, in one pass
/// (Sutherland–Hodgman against both half-planes of one line; a crossing point goes to both).
fn split(
    poly: &[Point2<f64>],
    normal: Vector2<f64>,
    offset: f64,
) -> (Vec<Point2<f64>>, Vec<Point2<f64>>) {
    let n = poly.len();
    let value = |p: &Point2<f64>| normal.dot(&p.coords) - offset;
    let (mut below, mut above) = (Vec::with_capacity(n / 2 + 2), Vec::with_capacity(n / 2 + 2));
    let Some(last) = poly.last() else {
        return (below, above);
    };
    let (mut p, mut vp) = (*last, value(last));
    for &q in poly {
        let vq = value(&q);
        if vp <= 0.0 {
            below.push(p);
        }
        if vp >= 0.0 {
            above.push(p);
        }
        if (vp < 0.0 && vq > 0.0) || (vp > 0.0 && vq < 0.0) {
            let crossing = p + (q - p) * (vp / (vp - vq));
            below.push(crossing);
            above.push(crossing);
        }
        (p, vp) = (q, vq);
    }
    (below, above)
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

    #[test]
    fn split_halves_add_up_to_the_polygon_and_keep_their_side() {
        let l = l_shape();
        for (normal, offset) in [
            (Vector2::x(), 0.5),
            (Vector2::x(), 1.0),
            (Vector2::y(), 2.5),
            (Vector2::new(0.6, 0.8), 2.0),
        ] {
            let (below, above) = split(&l, normal, offset);
            let (a, b) = (polygon::signed_area(&below), polygon::signed_area(&above));
            assert!((a + b - 9.0).abs() < 1e-12, "{a} + {b}");
            assert!(a > 0.0 && b > 0.0);
            assert!(
                below
                    .iter()
                    .all(|p| normal.dot(&p.coords) <= offset + 1e-12)
            );
            assert!(
                above
                    .iter()
                    .all(|p| normal.dot(&p.coords) >= offset - 1e-12)
            );
        }
    }

    /// A comb of long teeth that all cross every column: the cells still hold the area and
    /// the first moment exactly (the bisection keeps every piece).
    #[test]
    fn a_comb_whose_teeth_cross_every_column_keeps_area_and_moment() {
        let comb = fo_testkit::slanted_comb(200);
        let area = polygon::signed_area(&comb);
        let cells = cells(&comb, 300);
        let sum: f64 = cells.iter().map(|c| c.area_m2).sum();
        let moment = cells
            .iter()
            .fold(Vector2::zeros(), |m, c| m + c.center_m.coords * c.area_m2);
        assert!(((sum - area) / area).abs() < 1e-9, "{sum} vs {area}");
        let g = polygon::centroid(&comb);
        assert!((moment / sum - g.coords).norm() < 1e-9);
    }
}
