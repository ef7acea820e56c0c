//! `fo sim` run as a process: the JSON report, reproducibility, a loaded plan, and one-line
//! errors for bad input (unknown cell, bad cell file, no trials, a plan for another part).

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

fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

fn report(args: &[&str]) -> serde_json::Value {
    let out = fo(args);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn json_report_accounts_for_every_trial_and_replays() {
    let hammer = part("hammer.toml");
    let args = [
        "sim", &hammer, "--sensor", "force", "--trials", "6", "--seed", "5", "--cell", "paper",
        "--json",
    ];
    let mut a = report(&args);
    assert_eq!(a["format"], "fo-sim-report/1");
    assert_eq!(a["part"], "hammer");
    assert_eq!(a["sensor"], "force");
    assert_eq!(a["cell"]["name"], "paper");
    assert_eq!(a["cell"]["added_mass_kg"], 2.0);
    let runs = a["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 6);
    let failures: u64 = a["failures"]
        .as_object()
        .expect("failures")
        .values()
        .map(|v| v.as_u64().expect("count"))
        .sum();
    let ok = a["successes"].as_u64().expect("successes") + a["recovered"].as_u64().expect("n");
    assert_eq!(ok + failures, 6);
    for r in runs {
        let pushes = r["pushes"].as_array().expect("pushes");
        assert!(!pushes.is_empty());
        // The first push is the plan's root: no rotation asked.
        assert_eq!(pushes[0]["rotate_ccw_deg"], 0.0);
        if r["outcome"] == "success" {
            let goal = r["plan_final_states"].as_array().expect("goal");
            assert!(goal.contains(&r["true_final_state"]), "{r}");
        }
    }
    // The same seed gives the same report, wall time aside.
    let mut b = report(&args);
    a["wall_time_s"] = 0.0.into();
    b["wall_time_s"] = 0.0.into();
    assert_eq!(a, b);
}

#[test]
fn a_saved_plan_runs_and_one_for_another_part_is_refused() {
    let plan = tmp("l-bracket-direction.json");
    let plan_arg = plan.to_str().expect("utf-8");
    let l = part("l-bracket.toml");
    let out = fo(&["plan", &l, "--sensor", "direction", "-o", plan_arg]);
    assert!(out.status.success(), "{}", stderr(&out));
    let r = report(&["sim", &l, "--plan", plan_arg, "--trials", "3", "--json"]);
    assert_eq!(r["successes"], 3);
    let out = fo(&["sim", &part("hammer.toml"), "--plan", plan_arg]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("l-bracket") && err.contains("hammer"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn bad_input_gets_one_line_naming_what_is_wrong() {
    let l = part("l-bracket.toml");
    let bad_cell = tmp("bad-cell.toml");
    std::fs::write(&bad_cell, "preset = \"paper\"\nrotation_sigma_deg = -2.0\n").expect("write");
    let unknown_field = tmp("typo-cell.toml");
    std::fs::write(&unknown_field, "rotaton_sigma_deg = 1.0\n").expect("write");
    let cases: [(Vec<&str>, &str); 5] = [
        (vec!["--cell", "lab"], "--cell lab"),
        (
            vec!["--cell", bad_cell.to_str().expect("utf-8")],
            "rotation_sigma_deg",
        ),
        (
            vec!["--cell", unknown_field.to_str().expect("utf-8")],
            "rotaton_sigma_deg",
        ),
        (vec!["--trials", "0"], "--trials 0"),
        (vec!["--tolerance", "0.3"], "--tolerance"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["sim", &l, "--sensor", "direction"];
        args.extend(extra);
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = stderr(&out);
        assert!(
            err.starts_with("fo: error: ") && err.contains(want),
            "{args:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
