//! Test support shared by the fo crates (a dev-dependency only): the configuration every
//! property test runs with, the shipped part files, and outlines drawn the hard ways real ones
//! are (filleted corners of many vertices, teeth across the whole part).
//!
//! By default a property test is replayable: a fixed seed and the few cases it asks for (24 to
//! 256), so that CI sees the same inputs on every run. A developer who wants new inputs sets
//! `FO_PROPTEST_FRESH=1`: the seed is then drawn at random and the cases multiplied by 16
//! (or set by proptest's own `PROPTEST_CASES`). Either way a failing case is kept in a
//! `*.proptest-regressions` file beside the test's source, which proptest replays first on
//! every later run: commit it with the fix.

#![deny(missing_docs)]

use std::f64::consts::FRAC_PI_2;

use nalgebra::Point2;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};

/// The environment variable that asks for a fresh seed and more cases.
pub const FRESH_VAR: &str = "FO_PROPTEST_FRESH";

/// How many more cases a fresh run tries.
pub const FRESH_FACTOR: u32 = 16;

/// The configuration of a property test of `cases` cases from `seed` (see the crate docs).
#[must_use]
pub fn proptest_config(cases: u32, seed: u64) -> Config {
    let fresh = std::env::var_os(FRESH_VAR).is_some_and(|v| !v.is_empty() && v != "0");
    let asked = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok());
    Config {
        cases: match (fresh, asked) {
            (_, Some(n)) => n,
            (true, None) => cases.saturating_mul(FRESH_FACTOR),
            (false, None) => cases,
        },
        rng_seed: if fresh {
            RngSeed::Random
        } else {
            RngSeed::Fixed(seed)
        },
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..Config::default()
    }
}

/// The part files the workspace ships (`parts/*.toml` and `parts/*.json`), in name order.
///
/// # Panics
/// When `parts/` cannot be read: a test run outside the workspace has nothing to test.
#[must_use]
pub fn part_files() -> Vec<std::path::PathBuf> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../parts");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        // ok: test support only (tests and benches), documented under Panics above.
        .expect("the workspace's parts/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "json")
            )
        })
        .collect();
    paths.sort();
    paths
}

/// The outline of a 40 × 20 mm rectangle with 5 mm fillets, counter-clockwise from the upper
/// right arc (m): `vertices` vertices on the four arcs (a multiple of 4, at least 8), both
/// tangent points of every fillet included. As a CAD export draws a rounded part.
#[must_use]
pub fn filleted_rectangle_outline(vertices: usize) -> Vec<Point2<f64>> {
    let (w, h, r) = (0.04, 0.02, 0.005);
    let per = (vertices / 4).max(2);
    let centres = [(w - r, h - r), (r, h - r), (r, r), (w - r, r)];
    centres
        .iter()
        .enumerate()
        .flat_map(|(k, &(cx, cy))| {
            (0..per).map(move |j| {
                let a = FRAC_PI_2 * (k as f64 + j as f64 / (per - 1) as f64);
                Point2::new(cx + r * a.cos(), cy + r * a.sin())
            })
        })
        .collect()
}

/// A comb of `teeth` long slanted teeth, each across the whole part (60 mm long, rising 30 mm;
/// 40 mm of pitch in all), closed by one vertex 5 mm left of it (m): every edge crosses the
/// middle of a sweep, and every column of a grid.
#[must_use]
pub fn slanted_comb(teeth: usize) -> Vec<Point2<f64>> {
    let d = 0.04 / teeth as f64;
    let mut comb = Vec::with_capacity(2 * teeth + 1);
    for k in 0..teeth {
        let y = k as f64 * d;
        let (a, b) = (Point2::new(0.0, y), Point2::new(0.06, 0.03 + y));
        if k % 2 == 0 {
            comb.extend([a, b]);
        } else {
            comb.extend([b, a]);
        }
    }
    comb.push(Point2::new(-0.005, 0.5 * teeth as f64 * d));
    comb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_default_run_is_replayable() {
        // (The test process does not set the variables.)
        if std::env::var_os(FRESH_VAR).is_none() && std::env::var_os("PROPTEST_CASES").is_none() {
            let c = proptest_config(48, 7);
            assert_eq!(c.cases, 48);
            assert_eq!(c.rng_seed, RngSeed::Fixed(7));
            assert!(c.failure_persistence.is_some());
        }
    }
}
