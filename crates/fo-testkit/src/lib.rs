//! Test support shared by the fo crates (a dev-dependency only): the configuration every
//! property test runs with, and the shipped part files.
//!
//! By default a property test is replayable: a fixed seed and the few cases it asks for (24 to
//! 256), so that CI sees the same inputs on every run. A developer who wants new inputs sets
//! `FO_PROPTEST_FRESH=1`: the seed is then drawn at random and the cases multiplied by 16
//! (or set by proptest's own `PROPTEST_CASES`). Either way a failing case is kept in a
//! `*.proptest-regressions` file beside the test's source, which proptest replays first on
//! every later run: commit it with the fix.

#![deny(missing_docs)]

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
