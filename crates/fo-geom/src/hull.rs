//! Convex hull of an outline: the one place where parry2d is called.
//!
//! parry's 2-D hull panics on fewer than three distinct points and misbehaves on NaN, so the
//! caller ([`crate::Part`]) validates the outline before it gets here.

use nalgebra::Point2;
use parry2d_f64::math::Vector2 as ParryVector;

/// Convex hull of `points` (metres) in counter-clockwise order with collinear vertices removed.
///
/// `points` must hold at least three finite, non-collinear points.
pub(crate) fn convex_hull(points: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let parry_points: Vec<ParryVector> =
        points.iter().map(|p| ParryVector::new(p.x, p.y)).collect();
    let ids = parry2d_f64::transformation::convex_hull_idx(&parry_points);
    let hull: Vec<Point2<f64>> = ids.into_iter().map(|i| points[i]).collect();
    remove_collinear(hull)
}

/// Drops hull vertices where the outline turns by less than [`MIN_TURN_RAD`], so that every
/// hull edge is a maximal flat side of the part (a stable state needs the whole side) and a
/// sub-micrometre bump does not split a side into two states a fraction of a millidegree apart.
/// The test is an angle, so it does not depend on where the part sits.
fn remove_collinear(mut hull: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    let mut changed = true;
    while changed && hull.len() > 3 {
        changed = false;
        let n = hull.len();
        for i in 0..n {
            let a = hull[(i + n - 1) % n];
            let b = hull[i];
            let c = hull[(i + 1) % n];
            let (u, v) = (b - a, c - b);
            let turn = u.perp(&v).atan2(u.dot(&v));
            if turn.abs() < MIN_TURN_RAD {
                hull.remove(i);
                changed = true;
                break;
            }
        }
    }
    hull
}

/// Hull vertices turning less than this are dropped (rad): the symmetry tolerance, below which
/// two side normals count as one direction.
const MIN_TURN_RAD: f64 = crate::symmetry::SYMMETRY_TOLERANCE_RAD;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_interior_and_edge_points() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(0.5, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.3, 0.4),
            Point2::new(0.0, 1.0),
        ];
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4);
        let area: f64 = (0..4)
            .map(|i| hull[i].coords.perp(&hull[(i + 1) % 4].coords))
            .sum::<f64>()
            / 2.0;
        assert!((area - 1.0).abs() < 1e-12, "CCW with area 1, got {area}");
    }
}
