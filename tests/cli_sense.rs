//! `fo sense` and `fo sensor-check` run as processes on traces written to a temporary
//! directory, on the committed sample trace, and on malformed input.

use std::path::Path;
use std::process::Output;

mod common;

use common::{TempDir, fo, stderr, stdout};

/// Writes a trace: a frictionless fence at x_f = −50 mm, the contact at `y(i)` (m) with force
/// `f(i)` (N), one sample per millisecond. m_z = x_f·f_y − y·f_x with f_y = 0.
fn write_trace(path: &Path, n: usize, y: impl Fn(usize) -> f64, f: impl Fn(usize) -> f64) {
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n");
    for i in 0..n {
        let (yi, fi) = (y(i), f(i));
        text.push_str(&format!(
            "{},{},0,0,0,{},{}\n",
            i as f64 * 1e-3,
            fi,
            0.01 * fi,
            -yi * fi
        ));
    }
    std::fs::write(path, text).expect("write trace");
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("JSON output")
}

/// `fo sense TRACE --fence-x-mm -50 --json`, which must succeed.
fn sense_json(path: &Path) -> serde_json::Value {
    json(&fo(&[
        "sense",
        path.to_str().unwrap(),
        "--fence-x-mm",
        "-50",
        "--json",
    ]))
}

#[test]
fn sense_reports_a_cw_landing_in_json() {
    let dir = TempDir::new("cw");
    let path = dir.join("cw.csv");
    // Vertex contact at −10 mm pressing 2 N, the edge lands: +5 mm at 3 N (a jump of +15 mm).
    write_trace(
        &path,
        400,
        |i| if i < 200 { -0.010 } else { 0.005 },
        |i| if i < 200 { 2.0 } else { 3.0 },
    );
    let v = sense_json(&path);
    assert_eq!(v["direction"], "cw");
    assert!(
        (v["force_before_step_n"].as_f64().unwrap() - 2.0).abs() < 1e-9,
        "{v}"
    );
    assert!(
        (v["force_after_n"].as_f64().unwrap() - 3.0).abs() < 1e-9,
        "{v}"
    );
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 1);
    assert!(
        (steps[0]["jump_mm"].as_f64().unwrap() - 15.0).abs() < 1e-6,
        "{v}"
    );
    assert_eq!(steps[0]["direction"], "cw");
    assert!((steps[0]["t_s"].as_f64().unwrap() - 0.1995).abs() < 0.001);
    assert_eq!(v["anomalies"], serde_json::json!([]));
}

#[test]
fn sense_text_names_direction_and_forces() {
    let dir = TempDir::new("text");
    let path = dir.join("ccw.csv");
    write_trace(&path, 300, |i| if i < 150 { 0.02 } else { 0.0 }, |_| 1.5);
    let o = fo(&["sense", path.to_str().unwrap(), "--fence-x-mm", "-50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("direction                    ccw"), "{out}");
    assert!(
        out.contains("force before the final step  1.5000 N"),
        "{out}"
    );
    assert!(out.contains("jump   -20.00 mm  ccw"), "{out}");
}

#[test]
fn flat_push_has_no_direction() {
    let dir = TempDir::new("flat");
    let path = dir.join("flat.csv");
    write_trace(&path, 300, |_| 0.003, |i| if i < 10 { 0.0 } else { 2.5 });
    let v = sense_json(&path);
    assert_eq!(v["direction"], serde_json::Value::Null);
    assert_eq!(v["force_before_step_n"], serde_json::Value::Null);
    assert_eq!(v["steps"], serde_json::json!([]));
    assert!((v["force_after_n"].as_f64().unwrap() - 2.5).abs() < 1e-9);
}

#[test]
fn nan_rows_become_an_anomaly() {
    let dir = TempDir::new("nan");
    let path = dir.join("nan.csv");
    write_trace(&path, 300, |i| if i < 150 { -0.01 } else { 0.01 }, |_| 2.0);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("0.05,2,0,0,0,0.02,0.02", "0.05,NaN,0,0,0,0.02,0.02");
    std::fs::write(&path, text).unwrap();
    let v = sense_json(&path);
    assert_eq!(v["direction"], "cw");
    let anomalies = v["anomalies"].as_array().unwrap();
    assert_eq!(anomalies.len(), 1, "{v}");
    assert_eq!(anomalies[0]["kind"], "non_finite_samples");
    assert_eq!(anomalies[0]["first_index"], 50);
}

#[test]
fn committed_sample_trace() {
    let v = json(&fo(&[
        "sense",
        "crates/fo-sense/tests/data/block-40x20-ccw.csv",
        "--fence-x-mm",
        "-50",
        "--json",
    ]));
    assert_eq!(v["direction"], "ccw");
    assert_eq!(v["steps"].as_array().unwrap().len(), 1);
}

#[test]
fn malformed_csv_gives_one_line_with_the_row() {
    let dir = TempDir::new("bad");
    let header = "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n";
    let cases = [
        ("empty.csv", String::new(), "line 1: empty file"),
        (
            "short-header.csv",
            "t_s,fx_n,fy_n,fz_n\n0,1,0,0\n".to_owned(),
            "line 1: header lacks column `tx_nm`",
        ),
        (
            "columns.csv",
            format!("{header}0,1,0,0,0,0,0\n0.001,1,0\n"),
            "line 3: expected 7 fields",
        ),
        (
            "number.csv",
            format!("{header}0,1,0,0,0,0,0\n0.001,1,0,0,0,0,0\n0.002,one,0,0,0,0,0\n"),
            "line 4: field `fx_n`: `one` is not a number",
        ),
        (
            "header-only.csv",
            header.to_owned(),
            "line 1: no samples after the header",
        ),
    ];
    for (name, text, want) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let o = fo(&["sense", path.to_str().unwrap(), "--fence-x-mm", "-50"]);
        assert!(!o.status.success(), "{name}");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("fo: error: ") && err.contains(name) && err.contains(want),
            "{name}: {err}"
        );
    }
    let o = fo(&[
        "sense",
        dir.join("missing.csv").to_str().unwrap(),
        "--fence-x-mm",
        "-50",
    ]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("missing.csv"), "{err}");
    // The operating system's reason, once.
    assert_eq!(err.matches("os error").count(), 1, "{err}");
}

#[test]
fn bad_flags_are_refused() {
    let dir = TempDir::new("flags");
    let path = dir.join("ok.csv");
    write_trace(&path, 100, |_| 0.0, |_| 1.0);
    let o = fo(&["sense", path.to_str().unwrap(), "--fence-x-mm", "NaN"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--fence-x-mm"), "{}", stderr(&o));
    let o = fo(&[
        "sense",
        path.to_str().unwrap(),
        "--fence-x-mm",
        "-50",
        "--rate-hz",
        "0",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--rate-hz"), "{}", stderr(&o));
    let o = fo(&["sense", path.to_str().unwrap()]);
    assert!(!o.status.success(), "--fence-x-mm is required");
}

#[test]
fn sensor_check_follows_the_paper() {
    // §8.1: 200 g parts on a 0.04 N-per-count sensor are unusable: both rules fail.
    let o = fo(&[
        "sensor-check",
        "parts/block-40x20.toml",
        "--resolution-n",
        "0.04",
        "--fence-x-mm",
        "-50",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("rule 1 holds for 0 of 4 stable edges, rule 2 for 0 of 4"),
        "{}",
        stdout(&o)
    );
    // A sensor a hundred times finer passes both.
    let o = fo(&[
        "sensor-check",
        "parts/block-40x20.toml",
        "--resolution-n",
        "0.0004",
        "--fence-x-mm",
        "-50",
    ]);
    assert!(
        stdout(&o).contains("rule 1 holds for 4 of 4 stable edges, rule 2 for 4 of 4"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn sensor_check_json_agrees_with_equation_6() {
    let (r, xf, tr) = (0.01, -80.0, 0.0007);
    let v = json(&fo(&[
        "sensor-check",
        "parts/block-40x20.toml",
        "--resolution-n",
        &r.to_string(),
        "--fence-x-mm",
        &xf.to_string(),
        "--torque-resolution-nm",
        &tr.to_string(),
        "--offset-y-mm",
        "5",
        "--json",
    ]));
    let edges = v["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 4);
    for e in edges {
        // Eq. 6 on a frictionless fence: δy = R·|y|/f + R·|x_f|/f + R_m/f, with |y| the offset
        // plus the vertex's distance to the centre-of-mass foot (half the edge, a rectangle),
        // at the smaller ideal force.
        let len = e["edge_length_mm"].as_f64().unwrap() * 1e-3;
        assert!((e["jump_mm"][0].as_f64().unwrap() - len * 500.0).abs() < 1e-9);
        let f = e["ideal_force_n"][0]
            .as_f64()
            .unwrap()
            .min(e["ideal_force_n"][1].as_f64().unwrap());
        let y = 0.005 + len / 2.0;
        let want = (r * y / f + r * 0.08 / f + tr / f) * 1e3;
        let got = e["contact_uncertainty_mm"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        assert!((e["edge_ratio"].as_f64().unwrap() - len * 1e3 / want).abs() < 1e-6);
        assert!((e["force_ratio"].as_f64().unwrap() - f / r).abs() < 1e-6);
        assert_eq!(e["edge_ok"].as_bool().unwrap(), len * 1e3 / want >= 10.0);
        assert_eq!(e["force_ok"].as_bool().unwrap(), f / r >= 100.0);
    }
}

#[test]
fn sensor_check_refuses_bad_input() {
    let o = fo(&[
        "sensor-check",
        "parts/block-40x20.toml",
        "--resolution-n",
        "0",
        "--fence-x-mm",
        "-50",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--resolution-n"), "{}", stderr(&o));
    let o = fo(&[
        "sensor-check",
        "parts/no-such-part.toml",
        "--resolution-n",
        "0.04",
        "--fence-x-mm",
        "-50",
    ]);
    assert!(!o.status.success());
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

#[test]
fn an_undescribed_200_hz_trace_with_a_late_landing() {
    // The outside simulator's trace: 30 s at 200 Hz, noiseless, no sensor line. The contact
    // sits at +80.5 mm with 0.187 N and jumps to +1 mm with 1.09 N in one sample at 28.8 s,
    // 1.7 s before the end (once missed: at 200 Hz the windows were one and two samples).
    let dir = TempDir::new("undescribed-200hz");
    let path = dir.join("t.csv");
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n");
    for i in 0..6100 {
        let t = i as f64 / 200.0;
        let (y, f) = match t {
            t if t < 1.0 => (0.0, 0.0),
            t if t < 28.8 => (0.0805, 0.187),
            _ => (0.001, 1.09),
        };
        text.push_str(&format!("{t},{f},0,0,0,0,{}\n", -y * f));
    }
    std::fs::write(&path, text).expect("write trace");
    let out = fo(&[
        "sense",
        path.to_str().unwrap(),
        "--fence-x-mm",
        "0",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).expect("json");
    assert_eq!(json["direction"], "ccw", "{json}");
    assert_eq!(json["steps"].as_array().map(Vec::len), Some(1), "{json}");
    let before = json["force_before_step_n"].as_f64().unwrap();
    assert!((before - 0.187).abs() < 0.004, "{json}");
    assert_eq!(
        json["anomalies"].as_array().map(Vec::len),
        Some(0),
        "{json}"
    );
}
