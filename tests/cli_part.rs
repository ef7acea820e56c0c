//! `fo part` run as a process: every shipped part summarises, bad input gets one line.

use serde_json::Value;

mod common;

use common::{fo, workspace};

fn shipped_parts() -> Vec<String> {
    let mut parts: Vec<String> = std::fs::read_dir(workspace().join("parts"))
        .expect("parts/")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "json")
            )
        })
        .map(|p| format!("parts/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    parts.sort();
    parts
}

fn json(args: &[&str]) -> Value {
    let out = fo(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// Asserts a refusal: non-zero exit, one `fo: error:` line mentioning `needle`, no panic.
fn refused(args: &[&str], needle: &str) {
    let out = fo(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} must fail");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("fo: error: "), "{stderr}");
    assert!(
        stderr.contains(needle),
        "{stderr:?} should mention {needle:?}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn every_shipped_part_summarises_as_json() {
    let parts = shipped_parts();
    assert!(parts.len() >= 15, "{parts:?}");
    for path in &parts {
        let v = json(&["part", "--json", path]);
        let n = v["n"].as_u64().expect("n") as usize;
        let p = v["period_count"].as_u64().expect("p") as usize;
        assert!(
            (1..=64).contains(&n) && n.is_multiple_of(p),
            "{path}: n {n}, p {p}"
        );
        assert!(v["name"].is_string() && v["area_mm2"].as_f64().unwrap() > 0.0);
        assert_eq!(v["center_of_mass_mm"].as_array().unwrap().len(), 2);
        assert!(v["unstable_edges"].is_array());
        let mu_m_g = v["sliding_friction_n"].as_f64().unwrap();
        let states = v["stable_states"].as_array().expect("states");
        assert_eq!(states.len(), n);
        let mut last_psi = -1.0;
        for (i, s) in states.iter().enumerate() {
            assert_eq!(s["id"].as_u64(), Some(i as u64));
            let psi = s["psi_deg"].as_f64().unwrap();
            assert!(
                psi > last_psi && psi < 360.0,
                "{path}: numbered by increasing ψ"
            );
            last_psi = psi;
            let basin = s["basin_deg"].as_array().unwrap();
            let (lo, hi) = (basin[0].as_f64().unwrap(), basin[1].as_f64().unwrap());
            assert!(
                lo < psi && psi < hi,
                "{path}: basin [{lo}, {hi}] around {psi}"
            );
            assert_eq!(s["edge_mm"].as_array().unwrap().len(), 2);
            for dir in ["cw", "ccw"] {
                let f = s["ideal_force_n"][dir].as_f64().unwrap();
                assert!(
                    f > 0.0 && f < mu_m_g,
                    "{path}: state {i} {dir} force {f} vs μmg {mu_m_g}"
                );
            }
        }
        // The basins tile the circle.
        let total: f64 = states
            .iter()
            .map(|s| s["basin_deg"][1].as_f64().unwrap() - s["basin_deg"][0].as_f64().unwrap())
            .sum();
        assert!(
            (total - 360.0).abs() < 1e-6,
            "{path}: basins cover {total}°"
        );
    }
}

#[test]
fn text_summary_lists_states() {
    let out = fo(&["part", "parts/l-bracket.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("stable states n = 3"), "{text}");
    assert!(text.contains("unstable edges: 2"), "{text}");
}

#[test]
fn facing_angle_predicts_one_push() {
    // 40 × 20 mm block: the corner directions from the centre are ±26.565° about the short
    // sides' normals, so 20° lies in state 0's basin (ψ = 0°) above ψ and turns CCW, while 30°
    // lies in state 1's (ψ = 90°) below ψ and turns CW.
    let v = json(&[
        "part",
        "--json",
        "--facing-deg",
        "20",
        "parts/block-40x20.toml",
    ]);
    assert_eq!(v["push"]["final_state"], 0);
    assert_eq!(v["push"]["direction"], "ccw");
    let v = json(&[
        "part",
        "--json",
        "--facing-deg",
        "30",
        "parts/block-40x20.toml",
    ]);
    assert_eq!(v["push"]["final_state"], 1);
    assert_eq!(v["push"]["direction"], "cw");
    let v = json(&[
        "part",
        "--json",
        "--facing-deg",
        "-20",
        "parts/block-40x20.toml",
    ]);
    assert_eq!(
        (
            v["push"]["final_state"].as_u64(),
            v["push"]["direction"].as_str()
        ),
        (Some(0), Some("cw"))
    );
}

#[test]
fn facing_angle_on_a_boundary_or_stable_angle_is_refused() {
    let corner = 0.5f64.atan().to_degrees().to_string();
    refused(
        &[
            "part",
            "--json",
            "--facing-deg",
            &corner,
            "parts/block-40x20.toml",
        ],
        "basin boundary",
    );
    refused(
        &["part", "--facing-deg", "90", "parts/block-40x20.toml"],
        "stable angle",
    );
    refused(
        &["part", "--facing-deg", "NaN", "parts/block-40x20.toml"],
        "'--facing-deg <PHI>': must be a finite number",
    );
}

#[test]
fn bad_part_files_get_one_line() {
    let dir = std::env::temp_dir().join(format!("fo-cli-part-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("syntax.toml", "name = \n", "syntax.toml:1"),
        (
            "units.toml",
            "name = \"p\"\nunits = \"ft\"\nmass_kg = 1\nfriction = 0.3\noutline = [[0,0],[1,0],[0,1]]\n",
            "units",
        ),
        (
            "mass.toml",
            "name = \"p\"\nmass_kg = -1\nfriction = 0.3\noutline = [[0,0],[10,0],[0,10]]\n",
            "mass_kg",
        ),
        (
            "bowtie.toml",
            "name = \"p\"\nmass_kg = 1\nfriction = 0.3\noutline = [[0,0],[10,10],[10,0],[0,10]]\n",
            "intersect",
        ),
        (
            "com.json",
            "{\"name\":\"p\",\"mass_kg\":1,\"friction\":0.3,\"outline\":[[0,0],[10,0],[0,10]],\"center_of_mass\":[9,9]}",
            "center_of_mass",
        ),
    ];
    for (name, text, needle) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        refused(&["part", path.to_str().unwrap()], needle);
    }
    refused(&["part", "parts/does-not-exist.toml"], "cannot read");
}
