//! Whether an outline is a simple polygon, in O(n log n): the Shamos–Hoey sweep line (Shamos
//! and Hoey, "Geometric intersection problems", FOCS 1976), which finds whether any two edges
//! meet by testing only edges that are neighbours along the sweep line.
//!
//! The sweep runs in lexicographic (x, then y) order, so vertical edges need no special case.
//! The line's edges are kept bottom to top in blocks of about √n, so that an insertion or a
//! removal costs O(√n) moves however many edges the line crosses (a comb with thousands of
//! teeth), and a round-off that makes two comparisons disagree can only misplace an edge,
//! never loop or panic.

use std::cmp::Ordering;

use nalgebra::Point2;

/// A pair of edges `(i, j)`, `i < j` (edge `i` runs from vertex `i` to `i + 1`), that touch or
/// cross although they are not neighbours, or neighbours that fold back onto each other; `None`
/// for a simple polygon. Two edges meeting within a relative 1e-12 of their lengths count as
/// touching. Which pair is reported when several meet is the sweep's first find.
#[must_use]
pub fn self_intersection(outline: &[Point2<f64>]) -> Option<(usize, usize)> {
    let n = outline.len();
    if n < 3 {
        return None;
    }
    if let Some(pair) = repeated_vertex(outline) {
        return Some(pair);
    }
    let edges: Vec<Edge> = (0..n)
        .map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            if before(a, b) {
                Edge { left: a, right: b }
            } else {
                Edge { left: b, right: a }
            }
        })
        .collect();
    // Insertions before removals at one point, so that edges meeting there are compared.
    let mut events: Vec<(Point2<f64>, bool, usize)> = Vec::with_capacity(2 * n);
    for (i, e) in edges.iter().enumerate() {
        events.push((e.left, false, i));
        events.push((e.right, true, i));
    }
    events.sort_by(|a, b| {
        a.0.x
            .total_cmp(&b.0.x)
            .then(a.0.y.total_cmp(&b.0.y))
            .then(a.1.cmp(&b.1))
            .then(a.2.cmp(&b.2))
    });
    let conflict = |i: usize, j: usize| -> Option<(usize, usize)> {
        let (i, j) = (i.min(j), i.max(j));
        (i != j && edges_meet(outline, i, j)).then_some((i, j))
    };
    let mut line = Line::new(n);
    for &(_, removal, e) in &events {
        if removal {
            let (below, above) = line.remove(e);
            if let (Some(b), Some(a)) = (below, above)
                && let Some(pair) = conflict(b, a)
            {
                return Some(pair);
            }
        } else {
            let (below, above) = line.insert(e, |s| above_edge(&edges[s], &edges[e]));
            for other in [below, above].into_iter().flatten() {
                if let Some(pair) = conflict(other, e) {
                    return Some(pair);
                }
            }
        }
    }
    None
}

/// The quadratic test that [`self_intersection`] replaces, every pair of edges: kept to check
/// the sweep against.
#[cfg(test)]
fn self_intersection_by_pairs(outline: &[Point2<f64>]) -> Option<(usize, usize)> {
    let n = outline.len();
    (0..n).find_map(|i| ((i + 1)..n).find_map(|j| edges_meet(outline, i, j).then_some((i, j))))
}

/// An edge with its endpoints in sweep order.
#[derive(Debug, Clone, Copy)]
struct Edge {
    left: Point2<f64>,
    right: Point2<f64>,
}

/// Whether `a` comes before `b` in the sweep (x, then y).
fn before(a: Point2<f64>, b: Point2<f64>) -> bool {
    a.x < b.x || (a.x == b.x && a.y < b.y)
}

/// Whether edge `e`, entering the line at its left end, lies above edge `s` on it (left of
/// `s` directed from its left end to its right end); where its left end is on `s`, by where it
/// goes.
fn above_edge(s: &Edge, e: &Edge) -> bool {
    match orientation(s.left, s.right, e.left) {
        Ordering::Greater => true,
        Ordering::Less => false,
        Ordering::Equal => orientation(s.left, s.right, e.right) != Ordering::Less,
    }
}

/// The turn p → q → r: counter-clockwise (`Greater`), clockwise, or straight within a
/// relative 1e-12.
fn orientation(p: Point2<f64>, q: Point2<f64>, r: Point2<f64>) -> Ordering {
    let v = (q - p).perp(&(r - p));
    if v.abs() <= 1e-12 * (q - p).norm() * (r - p).norm() {
        Ordering::Equal
    } else if v > 0.0 {
        Ordering::Greater
    } else {
        Ordering::Less
    }
}

/// Two vertices at the same place that are not neighbours (neighbours are checked by the part
/// loader): the edges leaving them touch there.
fn repeated_vertex(outline: &[Point2<f64>]) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = (0..outline.len()).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (outline[a], outline[b]);
        p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y))
    });
    let n = outline.len();
    order.windows(2).find_map(|w| {
        let (i, j) = (w[0].min(w[1]), w[0].max(w[1]));
        let neighbours = j == i + 1 || (i == 0 && j == n - 1);
        (outline[i] == outline[j] && !neighbours).then_some((i, j))
    })
}

/// Whether edges `i < j` of the outline meet where they should not: non-neighbours that share
/// a point, neighbours that overlap beyond their shared vertex.
fn edges_meet(outline: &[Point2<f64>], i: usize, j: usize) -> bool {
    let n = outline.len();
    let edge = |k: usize| (outline[k], outline[(k + 1) % n]);
    let (a0, a1) = edge(i);
    let (b0, b1) = edge(j);
    if j == i + 1 || (i == 0 && j == n - 1) {
        // Neighbours share one vertex; they meet further only if they overlap.
        let (shared, p, q) = if j == i + 1 {
            (a1, a0, b1)
        } else {
            (a0, a1, b0)
        };
        let u = p - shared;
        let v = q - shared;
        let collinear = u.perp(&v).abs() <= 1e-12 * u.norm() * v.norm();
        collinear && u.dot(&v) > 0.0
    } else {
        segments_touch(a0, a1, b0, b1)
    }
}

/// Whether the closed segments `a0a1` and `b0b1` share a point.
fn segments_touch(a0: Point2<f64>, a1: Point2<f64>, b0: Point2<f64>, b1: Point2<f64>) -> bool {
    let orient = |p, q, r| match orientation(p, q, r) {
        Ordering::Greater => 1.0,
        Ordering::Less => -1.0,
        Ordering::Equal => 0.0,
    };
    let on_segment = |p: Point2<f64>, q: Point2<f64>, r: Point2<f64>| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    let d1 = orient(b0, b1, a0);
    let d2 = orient(b0, b1, a1);
    let d3 = orient(a0, a1, b0);
    let d4 = orient(a0, a1, b1);
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && on_segment(b0, b1, a0))
        || (d2 == 0.0 && on_segment(b0, b1, a1))
        || (d3 == 0.0 && on_segment(a0, a1, b0))
        || (d4 == 0.0 && on_segment(a0, a1, b1))
}

/// The edges on the sweep line, bottom to top, in non-empty blocks; `block_of[e]` is the block
/// holding edge `e`.
struct Line {
    blocks: Vec<Vec<usize>>,
    block_of: Vec<usize>,
    /// A block is split when it grows past twice this.
    block_len: usize,
}

impl Line {
    fn new(edges: usize) -> Self {
        Self {
            blocks: Vec::new(),
            block_of: vec![usize::MAX; edges],
            block_len: (edges as f64).sqrt().ceil().max(32.0) as usize,
        }
    }

    /// Inserts `e` above every edge `s` of a bottom run with `is_below(s)`; returns its new
    /// neighbours (below, above).
    fn insert(
        &mut self,
        e: usize,
        is_below: impl Fn(usize) -> bool,
    ) -> (Option<usize>, Option<usize>) {
        if self.blocks.is_empty() {
            self.blocks.push(vec![e]);
            self.block_of[e] = 0;
            return (None, None);
        }
        let b = self
            .blocks
            .partition_point(|block| is_below(block[0]))
            .saturating_sub(1);
        let at = self.blocks[b].partition_point(|&s| is_below(s));
        self.blocks[b].insert(at, e);
        self.block_of[e] = b;
        let neighbours = (self.before(b, at), self.after(b, at));
        if self.blocks[b].len() > 2 * self.block_len {
            let upper = self.blocks[b].split_off(self.block_len);
            self.blocks.insert(b + 1, upper);
            self.renumber(b + 1);
        }
        neighbours
    }

    /// Removes `e`; returns the neighbours it leaves (below, above).
    fn remove(&mut self, e: usize) -> (Option<usize>, Option<usize>) {
        let b = self.block_of[e];
        let Some(at) = self
            .blocks
            .get(b)
            .and_then(|block| block.iter().position(|&s| s == e))
        else {
            return (None, None);
        };
        self.blocks[b].remove(at);
        self.block_of[e] = usize::MAX;
        if self.blocks[b].is_empty() {
            self.blocks.remove(b);
            self.renumber(b);
            let below = b
                .checked_sub(1)
                .and_then(|p| self.blocks[p].last().copied());
            let above = self.blocks.get(b).map(|block| block[0]);
            return (below, above);
        }
        let below = self.before(b, at);
        let above = self.blocks[b]
            .get(at)
            .copied()
            .or_else(|| self.blocks.get(b + 1).map(|block| block[0]));
        (below, above)
    }

    /// The edge below position `at` of block `b`.
    fn before(&self, b: usize, at: usize) -> Option<usize> {
        if at > 0 {
            Some(self.blocks[b][at - 1])
        } else {
            b.checked_sub(1)
                .and_then(|p| self.blocks[p].last().copied())
        }
    }

    /// The edge above position `at` of block `b`.
    fn after(&self, b: usize, at: usize) -> Option<usize> {
        self.blocks[b]
            .get(at + 1)
            .copied()
            .or_else(|| self.blocks.get(b + 1).map(|block| block[0]))
    }

    /// Records the block of every edge from block `from` on.
    fn renumber(&mut self, from: usize) {
        for (b, block) in self.blocks.iter().enumerate().skip(from) {
            for &e in block {
                self.block_of[e] = b;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn points(coords: &[(f64, f64)]) -> Vec<Point2<f64>> {
        coords.iter().map(|&(x, y)| Point2::new(x, y)).collect()
    }

    #[test]
    fn bow_tie_and_touching_vertex_are_found_l_shape_is_simple() {
        let bow = points(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        assert_eq!(self_intersection(&bow), Some((0, 2)));
        let l = points(&[
            (0.0, 0.0),
            (6.0, 0.0),
            (6.0, 1.0),
            (1.0, 1.0),
            (1.0, 4.0),
            (0.0, 4.0),
        ]);
        assert_eq!(self_intersection(&l), None);
        // Vertex 4 lies on edge 0 (a T-touch from inside): edges 3 and 4 touch edge 0.
        let t = points(&[
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 3.0),
            (3.0, 3.0),
            (2.0, 0.0),
            (0.0, 3.0),
        ]);
        let found = self_intersection(&t);
        assert!(matches!(found, Some((0, 3) | (0, 4))), "{found:?}");
        // Vertices 1 and 4 coincide.
        let eight = points(&[
            (0.0, 0.0),
            (2.0, 1.0),
            (4.0, 0.0),
            (4.0, 2.0),
            (2.0, 1.0),
            (0.0, 2.0),
        ]);
        assert_eq!(self_intersection(&eight), Some((1, 4)));
        // Edge 2 folds back onto edge 1 (and edge 3 starts on edge 1).
        let fold = points(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (4.0, 2.0), (0.0, 4.0)]);
        let found = self_intersection(&fold);
        assert!(matches!(found, Some((1, 2) | (1, 3))), "{found:?}");
    }

    #[test]
    fn a_comb_of_many_teeth_is_simple_and_its_crossed_copy_is_not() {
        // Long slanted teeth: every edge crosses the middle of the sweep.
        let teeth = 2000;
        let mut comb = Vec::new();
        for k in 0..teeth {
            let y = k as f64 * 0.01;
            if k % 2 == 0 {
                comb.extend([(0.0, y), (60.0, 30.0 + y)]);
            } else {
                comb.extend([(60.0, 30.0 + y), (0.0, y)]);
            }
        }
        comb.push((-5.0, 0.5 * teeth as f64 * 0.01));
        let mut comb = points(&comb);
        assert_eq!(self_intersection(&comb), None);
        // Move one far tooth tip past its neighbour's edge.
        comb[1001].y += 0.015;
        let (i, j) = self_intersection(&comb).expect("the moved tip crosses a tooth");
        assert!(edges_meet(&comb, i, j), "{i} {j}");
        assert!(self_intersection_by_pairs(&comb).is_some());
    }

    proptest! {
        #![proptest_config(fo_testkit::proptest_config(256, 0x5eed_5ee9))]

        /// On small outlines with coordinates on a 5 × 5 grid (collinear edges, vertices on
        /// edges, shared vertices: every degenerate case), the sweep finds a meeting pair
        /// exactly when some pair of edges meets, and the pair it finds does meet.
        #[test]
        fn sweep_agrees_with_every_pair(coords in prop::collection::vec((0i32..5, 0i32..5), 3..9)) {
            let mut outline: Vec<Point2<f64>> =
                coords.iter().map(|&(x, y)| Point2::new(f64::from(x), f64::from(y))).collect();
            // Consecutive vertices differ (the part loader refuses repeats before the sweep).
            outline.dedup();
            while outline.len() > 1 && outline.first() == outline.last() {
                outline.pop();
            }
            if outline.len() < 3 {
                return Ok(());
            }
            let sweep = self_intersection(&outline);
            let pairs = self_intersection_by_pairs(&outline);
            prop_assert_eq!(sweep.is_some(), pairs.is_some(), "sweep {:?}, pairs {:?}", sweep, pairs);
            if let Some((i, j)) = sweep {
                prop_assert!(edges_meet(&outline, i, j));
            }
        }
    }
}
