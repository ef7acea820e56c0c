//! Parts and proptest strategies shared by the integration tests and benchmarks.
#![allow(dead_code)]

use std::f64::consts::TAU;

use fo_geom::{Part, PartError, PartSpec};
use nalgebra::Point2;
use proptest::prelude::*;

/// Every part file in `parts/` (TOML and JSON), in name order.
pub fn library() -> Vec<Part> {
    fo_testkit::part_files()
        .iter()
        .map(|p| Part::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect()
}

/// The L-shaped bracket of `parts/l-bracket.toml` (60 × 40 mm, 10 mm legs): three states.
pub fn l_bracket() -> Part {
    part_mm(
        "l",
        &[
            [0.0, 0.0],
            [60.0, 0.0],
            [60.0, 10.0],
            [10.0, 10.0],
            [10.0, 40.0],
            [0.0, 40.0],
        ],
        None,
    )
    .expect("a valid L")
}

/// A part from an outline in millimetres (centroid as centre of mass unless given).
pub fn part_mm(
    name: &str,
    outline_mm: &[[f64; 2]],
    com_mm: Option<[f64; 2]>,
) -> Result<Part, PartError> {
    Part::new(PartSpec {
        name: name.to_owned(),
        outline_m: outline_mm
            .iter()
            .map(|p| Point2::new(p[0] * 1e-3, p[1] * 1e-3))
            .collect(),
        center_of_mass_m: com_mm.map(|c| Point2::new(c[0] * 1e-3, c[1] * 1e-3)),
        mass_kg: 0.2,
        friction: 0.4,
    })
}

/// A k-gon with vertices at angles 2πj/k (plus `jitter(j)` rad) and radius `radius(j)` mm.
pub fn polygon(
    name: &str,
    k: usize,
    angle_jitter: impl Fn(usize) -> f64,
    radius: impl Fn(usize) -> f64,
    com_mm: Option<[f64; 2]>,
) -> Result<Part, PartError> {
    let pts: Vec<[f64; 2]> = (0..k)
        .map(|j| {
            let a = TAU * j as f64 / k as f64 + angle_jitter(j);
            let r = radius(j);
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    part_mm(name, &pts, com_mm)
}

/// A deterministic pseudo-random number in [0, 1) for index `j` and seed `s` (no RNG state).
pub fn hash01(j: usize, s: u64) -> f64 {
    let mut x =
        (j as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ s.wrapping_mul(0xD1B5_4A32_D192_ED03);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// A 40-sided irregular part: radii 50 mm ± 0.1 %, vertex angles jittered by ±0.2 of the
/// vertex spacing (all 40 vertices stay on the hull).
pub fn irregular_40() -> Part {
    polygon(
        "irregular-40",
        40,
        |j| (hash01(j, 7) - 0.5) * 0.4 * TAU / 40.0,
        |j| 50.0 * (1.0 + 0.002 * (hash01(j, 11) - 0.5)),
        None,
    )
    .expect("valid 40-gon")
}

/// A regular-ish 64-gon (radius 60 mm ± 0.2 %) with its centre of mass 0.8 mm off centre: 64
/// stable states and no symmetry.
pub fn sixty_four() -> Part {
    polygon(
        "sixty-four",
        64,
        |_| 0.0,
        |j| 60.0 * (1.0 + 0.004 * (hash01(j, 3) - 0.5)),
        Some([0.8, 0.3]),
    )
    .expect("valid 64-gon")
}

/// Random outlines: `k` vertices at sorted random angles with random radii (10–100 mm). With
/// `star` the radii vary freely (star-shaped, usually non-convex); otherwise the part is the
/// convex hull of the points in effect (contact uses the hull).
pub fn outline(star: bool) -> impl Strategy<Value = Vec<[f64; 2]>> {
    (3usize..=9).prop_flat_map(move |k| {
        (
            proptest::collection::vec(0.0f64..1.0, k),
            proptest::collection::vec(if star { 10.0f64..100.0 } else { 40.0f64..100.0 }, k),
        )
            .prop_map(|(mut angles, radii)| {
                angles.sort_by(f64::total_cmp);
                angles
                    .iter()
                    .zip(&radii)
                    .map(|(a, r)| [r * (a * TAU).cos(), r * (a * TAU).sin()])
                    .collect()
            })
    })
}

/// A fixed-seed proptest configuration (`fo_testkit::proptest_config`).
pub fn config(cases: u32, seed: u64) -> ProptestConfig {
    fo_testkit::proptest_config(cases, seed)
}

/// The irregular convex many-state polygons beside this file (written by `generate.py`): two
/// 24-gons and two 40-gons, every edge stable, widths within 0.75–3 mm of each other.
pub const IRREGULAR: [&str; 4] = [
    "irregular-24a",
    "irregular-24b",
    "irregular-40a",
    "irregular-40b",
];

/// One of the [`IRREGULAR`] polygons by name.
pub fn irregular(name: &str) -> Part {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/common")
        .join(format!("{name}.toml"));
    Part::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
