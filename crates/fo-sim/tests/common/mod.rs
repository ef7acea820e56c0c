//! Support shared by the fo-sim integration tests.
#![allow(dead_code)]

use fo_geom::Part;

/// Every part file in `parts/` (TOML and JSON), in name order.
pub fn library() -> Vec<Part> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../parts");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("parts/")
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
        .iter()
        .map(|p| Part::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect()
}
