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
///
/// One pass in order, each vertex judged between the last one kept and the next (the first
/// such vertex dropped first, as when dropping one at a time), then the two ends again, where
/// the pass judged them against neighbours it dropped later: O(n).
fn remove_collinear(hull: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    let n = hull.len();
    if n <= 3 {
        return hull;
    }
    let small_turn = |a: Point2<f64>, b: Point2<f64>, c: Point2<f64>| {
        let (u, v) = (b - a, c - b);
        u.perp(&v).atan2(u.dot(&v)).abs() < MIN_TURN_RAD
    };
    let mut kept: Vec<Point2<f64>> = Vec::with_capacity(n);
    for i in 0..n {
        let a = kept.last().copied().unwrap_or(hull[n - 1]);
        if kept.len() + (n - i) > 3 && small_turn(a, hull[i], hull[(i + 1) % n]) {
            continue;
        }
        kept.push(hull[i]);
    }
    let mut changed = true;
    while changed && kept.len() > 3 {
        changed = false;
        let m = kept.len();
        if small_turn(kept[m - 1], kept[0], kept[1]) {
            kept.remove(0);
            changed = true;
        } else if small_turn(kept[m - 2], kept[m - 1], kept[0]) {
            kept.pop();
            changed = true;
        }
    }
    kept
}

/// Convex hull of any finite `points` (m) by Andrew's monotone chain, O(n log n):
/// counter-clockwise, no repeated or collinear vertices; fewer than three vertices when the
/// points are all on one line (one vertex when they all coincide).
#[must_use]
pub(crate) fn monotone_hull(points: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut p: Vec<Point2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Point2<f64>, a: Point2<f64>, b: Point2<f64>| (a - o).perp(&(b - o));
    let chain = |points: &mut dyn Iterator<Item = &Point2<f64>>| {
        let mut chain: Vec<Point2<f64>> = Vec::new();
        for &q in points {
            while chain.len() >= 2
                && cross(chain[chain.len() - 2], chain[chain.len() - 1], q) <= 0.0
            {
                chain.pop();
            }
            chain.push(q);
        }
        chain.pop();
        chain
    };
    let mut hull = chain(&mut p.iter());
    hull.extend(chain(&mut p.iter().rev()));
    hull
}

/// The largest distance between two vertices of a counter-clockwise convex polygon, and its
/// smallest width (the least distance between two parallel lines holding it), by rotating
/// calipers (Shamos 1978), O(n). Both 0 for fewer than three vertices but the first is then
/// the distance of the two.
#[must_use]
pub(crate) fn diameter_and_width(hull: &[Point2<f64>]) -> (f64, f64) {
    let m = hull.len();
    match m {
        0 | 1 => return (0.0, 0.0),
        2 => return ((hull[1] - hull[0]).norm(), 0.0),
        _ => {}
    }
    let area2 = |a: Point2<f64>, b: Point2<f64>, c: Point2<f64>| (b - a).perp(&(c - a)).abs();
    let (mut diameter, mut width) = (0.0_f64, f64::INFINITY);
    let mut j = 1;
    for i in 0..m {
        let (a, b) = (hull[i], hull[(i + 1) % m]);
        // The vertex farthest from edge ab (the area of abj grows until it): at most m steps.
        for _ in 0..m {
            let next = (j + 1) % m;
            if area2(a, b, hull[next]) > area2(a, b, hull[j]) {
                j = next;
            } else {
                break;
            }
        }
        diameter = diameter.max((hull[j] - a).norm()).max((hull[j] - b).norm());
        let len = (b - a).norm();
        if len > 0.0 {
            width = width.min(area2(a, b, hull[j]) / len);
        }
    }
    (diameter, width)
}

/// Hull vertices turning less than this are dropped (rad): the symmetry tolerance, below which
/// two side normals count as one direction.
const MIN_TURN_RAD: f64 = crate::symmetry::SYMMETRY_TOLERANCE_RAD;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calipers_match_every_pair_and_the_closed_form_width() {
        // A regular 12-gon of circumradius 1: diameter 2, width 2·cos(15°).
        let gon: Vec<Point2<f64>> = (0..12)
            .map(|k| {
                let t = f64::from(k) * std::f64::consts::TAU / 12.0;
                Point2::new(t.cos(), t.sin())
            })
            .collect();
        let (d, w) = diameter_and_width(&monotone_hull(&gon));
        assert!((d - 2.0).abs() < 1e-12, "{d}");
        assert!((w - 2.0 * 15f64.to_radians().cos()).abs() < 1e-12, "{w}");
        // A thin 10 × 0.01 rectangle with points inside and on its sides.
        let mut pts = vec![
            Point2::new(0.0, 0.0),
            Point2::new(10.0, 0.0),
            Point2::new(10.0, 0.01),
            Point2::new(0.0, 0.01),
        ];
        pts.extend((1..50).map(|k| Point2::new(f64::from(k) * 0.2, 0.005)));
        pts.extend((1..50).map(|k| Point2::new(f64::from(k) * 0.2, 0.0)));
        let hull = monotone_hull(&pts);
        assert_eq!(hull.len(), 4);
        let (d, w) = diameter_and_width(&hull);
        let brute = pts
            .iter()
            .flat_map(|a| pts.iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
        assert!(
            (d - brute).abs() < 1e-12 && (w - 0.01).abs() < 1e-12,
            "{d} {w}"
        );
        // Collinear points: a segment.
        let line = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(3.0, 3.0),
        ];
        assert_eq!(monotone_hull(&line).len(), 2);
        assert_eq!(diameter_and_width(&monotone_hull(&line)).1, 0.0);
    }

    #[test]
    fn a_fine_circle_keeps_sides_turning_at_least_the_tolerance() {
        let n = 100_000;
        let circle: Vec<Point2<f64>> = (0..n)
            .map(|k| {
                let t = f64::from(k) * std::f64::consts::TAU / f64::from(n);
                Point2::new(t.cos(), t.sin())
            })
            .collect();
        let hull = convex_hull(&circle);
        let m = hull.len();
        assert!(m > 3 && m < n as usize, "{m}");
        for i in 0..m {
            let (a, b, c) = (hull[(i + m - 1) % m], hull[i], hull[(i + 1) % m]);
            let (u, v) = (b - a, c - b);
            assert!(u.perp(&v).atan2(u.dot(&v)) >= MIN_TURN_RAD, "vertex {i}");
        }
    }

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
