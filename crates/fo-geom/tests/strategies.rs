//! proptest strategies for random parts, shared by the property tests.

use std::f64::consts::TAU;

use fo_geom::{Part, PartSpec};
use nalgebra::Point2;
use proptest::prelude::*;

/// A random star-shaped outline (m): 3–14 vertices at strictly increasing angles with radii
/// between 40% and 100% of `radius_m` — simple, and non-convex in general.
pub fn star_outline(radius_m: f64) -> impl Strategy<Value = Vec<Point2<f64>>> {
    (3usize..=14).prop_flat_map(move |n| {
        (proptest::collection::vec((0.05f64..0.95, 0.4f64..1.0), n)).prop_map(move |v| {
            v.iter()
                .enumerate()
                .map(|(k, (jitter, r))| {
                    let a = TAU * (k as f64 + jitter) / n as f64;
                    Point2::new(radius_m * r * a.cos(), radius_m * r * a.sin())
                })
                .collect()
        })
    })
}

/// A random convex outline (m): 3–14 vertices on a circle of `radius_m` at random angles.
pub fn convex_outline(radius_m: f64) -> impl Strategy<Value = Vec<Point2<f64>>> {
    (3usize..=14).prop_flat_map(move |n| {
        proptest::collection::vec(0.1f64..0.9, n).prop_map(move |v| {
            v.iter()
                .enumerate()
                .map(|(k, jitter)| {
                    let a = TAU * (k as f64 + jitter) / n as f64;
                    Point2::new(radius_m * a.cos(), radius_m * a.sin())
                })
                .collect()
        })
    })
}

/// Convex or non-convex outlines, 30 mm across-ish.
pub fn outline() -> impl Strategy<Value = Vec<Point2<f64>>> {
    prop_oneof![convex_outline(0.015), star_outline(0.02)]
}

/// A part from an outline; `None` when validation refuses it (degenerate random draws).
pub fn part(outline: Vec<Point2<f64>>) -> Option<Part> {
    Part::new(PartSpec {
        name: "random".into(),
        outline_m: outline,
        center_of_mass_m: None,
        mass_kg: 0.25,
        friction: 0.4,
    })
    .ok()
}

/// The replayable configuration every property test uses.
pub fn config(cases: u32) -> ProptestConfig {
    fo_testkit::proptest_config(cases, 0x00f0_9e0e)
}

/// A part from an outline with its centre of mass moved from the centroid towards a hull vertex
/// by `fraction` of the way (0 ≤ fraction < 1); `None` when validation refuses it.
pub fn part_with_offset_com(
    outline: Vec<Point2<f64>>,
    vertex: usize,
    fraction: f64,
) -> Option<Part> {
    let base = part(outline)?;
    let hull = base.hull();
    let target = hull[vertex % hull.len()];
    let g = base.centroid();
    Part::new(PartSpec {
        center_of_mass_m: Some(g + (target - g) * fraction),
        ..base.to_spec()
    })
    .ok()
}
