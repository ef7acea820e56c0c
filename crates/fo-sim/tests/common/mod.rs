//! Support shared by the fo-sim integration tests.
#![allow(dead_code)]

use fo_geom::Part;

/// Every part file in `parts/` (TOML and JSON), in name order.
pub fn library() -> Vec<Part> {
    fo_testkit::part_files()
        .iter()
        .map(|p| Part::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect()
}
