//! `fo push` and `fo check` run as processes: JSON fields, the trace file, exit codes and
//! one-line errors for bad flags.

use std::path::PathBuf;
use std::process::{Command, Output};

fn fo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fo"))
        .args(args)
        .output()
        .expect("fo runs")
}

fn part(name: &str) -> String {
    format!("{}/parts/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn push_json_reports_the_model_outcome_and_writes_a_trace() {
    let trace = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("push-trace.csv");
    let trace_arg = trace.to_str().expect("utf-8 path");
    let out = fo(&[
        "push",
        &part("block-40x20.toml"),
        "--facing-deg",
        "30",
        "--json",
        "--trace",
        trace_arg,
        "--seed",
        "3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    // 30° lies in the basin of ψ = 90° (the corners are at ±26.57°): CW onto state 1.
    assert_eq!(v["final_state"], 1);
    assert!((v["psi_deg"].as_f64().expect("psi") - 90.0).abs() < 1e-9);
    assert_eq!(v["direction_true"], "cw");
    assert_eq!(v["direction_sensed"], "cw");
    let before = v["force_before_step_n"].as_f64().expect("force");
    let ideal = v["ideal_force_n"].as_f64().expect("ideal");
    assert!((before / ideal - 1.0).abs() < 0.05, "{before} vs {ideal}");
    assert!(v["sim_time_s"].as_f64().expect("sim") > 0.0);
    assert!(v["wall_time_s"].as_f64().expect("wall") > 0.0);
    let csv = std::fs::read_to_string(&trace).expect("trace written");
    let mut lines = csv.lines();
    assert!(lines.next().is_some_and(|l| l.starts_with("# sensor: {")));
    assert_eq!(lines.next(), Some("t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm"));
    assert_eq!(
        lines.count() as u64,
        v["samples"].as_u64().expect("samples")
    );
    // The trace carries its sensor: `fo sense` with no flags reads what `fo push` reported.
    let sensed = fo(&["sense", trace_arg, "--json"]);
    assert!(sensed.status.success(), "{}", stderr(&sensed));
    let s: serde_json::Value = serde_json::from_slice(&sensed.stdout).expect("JSON");
    assert_eq!(s["direction"], v["direction_sensed"]);
    assert_eq!(s["force_before_step_n"], v["sensed_force_before_step_n"]);
    assert_eq!(
        s["anomalies"].as_array().map(Vec::len),
        v["anomalies"].as_array().map(Vec::len)
    );
}

#[test]
fn push_text_names_state_and_direction() {
    let out = fo(&["push", &part("block-40x20.toml"), "--facing-deg", "-20"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    // −20° = 340°: back CW onto ψ = 0°.
    assert!(text.contains("final state     0"), "{text}");
    assert!(
        text.contains("true cw, sensed cw; model cw: agrees"),
        "{text}"
    );
}

#[test]
fn check_passes_on_a_block_and_prints_the_table() {
    let out = fo(&["check", &part("block-40x20.toml"), "--angles", "6"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("agreement: states 1.000, directions 1.000, sensed directions 1.000"),
        "{text}"
    );
    assert!(text.contains("force before step ÷ ideal"), "{text}");
}

#[test]
fn check_json_has_agreement_and_statistics() {
    let out = fo(&[
        "check",
        &part("triangle-equilateral.toml"),
        "--angles",
        "6",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["angles"], 6);
    assert_eq!(v["agreement"], 1.0);
    assert_eq!(v["passed"], true);
    assert!(!v["force_ratio"].as_array().expect("stats").is_empty());
}

#[test]
fn bad_flags_give_one_line_errors() {
    for (args, needle) in [
        (
            vec!["push", "BLOCK", "--facing-deg", "nan"],
            "--facing-deg NaN",
        ),
        (
            vec!["push", "BLOCK", "--facing-deg", "inf"],
            "--facing-deg inf",
        ),
        (vec!["check", "BLOCK", "--angles", "0"], "--angles 0"),
        (vec!["check", "BLOCK", "--require", "1.5"], "--require 1.5"),
        (
            vec!["push", "no/such/part.toml", "--facing-deg", "10"],
            "no/such/part.toml",
        ),
    ] {
        let block = part("block-40x20.toml");
        let args: Vec<&str> = args
            .iter()
            .map(|a| if *a == "BLOCK" { block.as_str() } else { a })
            .collect();
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("fo: error: ") && err.contains(needle),
            "{args:?}: {err}"
        );
    }
}
