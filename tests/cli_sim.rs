//! `fo push`, `fo check` and `fo sim` run as processes: JSON fields, the trace file, the trial
//! report and its reproducibility, a saved plan, exit codes and one-line errors for bad input
//! (bad flags, an unknown cell, a bad cell file, no trials, a plan for another part), plans
//! with a minimum margin, and trials carried on after failed pushes.

use std::path::PathBuf;

mod common;

use common::{fo, stderr};

fn part(name: &str) -> String {
    format!("{}/parts/{name}", env!("CARGO_MANIFEST_DIR"))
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
    // A flag out of its range is a usage error (status 2), a missing file a failure (1).
    for (args, needle, code) in [
        (
            vec!["push", "BLOCK", "--facing-deg", "nan"],
            "invalid value 'nan' for '--facing-deg <PHI>': must be a finite number",
            2,
        ),
        (
            vec!["push", "BLOCK", "--facing-deg", "inf"],
            "invalid value 'inf' for '--facing-deg <PHI>'",
            2,
        ),
        (
            vec!["check", "BLOCK", "--angles", "0"],
            "invalid value '0' for '--angles <N>'",
            2,
        ),
        (
            vec!["check", "BLOCK", "--require", "1.5"],
            "invalid value '1.5' for '--require <R>'",
            2,
        ),
        (
            vec!["push", "no/such/part.toml", "--facing-deg", "10"],
            "no/such/part.toml",
            1,
        ),
    ] {
        let block = part("block-40x20.toml");
        let args: Vec<&str> = args
            .iter()
            .map(|a| if *a == "BLOCK" { block.as_str() } else { a })
            .collect();
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("fo: error: ") && err.contains(needle),
            "{args:?}: {err}"
        );
    }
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
fn retries_carry_trials_on_after_failed_picks_and_untrusted_readings() {
    let trapezoid = part("trapezoid.toml");
    let trials = |retries| {
        report(&[
            "sim",
            &trapezoid,
            "--sensor",
            "force",
            "--trials",
            "60",
            "--seed",
            "1",
            "--cell",
            "paper",
            "--json",
            "--retries",
            retries,
        ])
    };
    let without = trials("0");
    let with = trials("3");
    let ended_on_a_fault = |r: &serde_json::Value| {
        ["pick_failed", "sensing_anomaly"]
            .iter()
            .map(|k| r["failures"][k].as_u64().unwrap_or(0))
            .sum::<u64>()
    };
    assert!(
        ended_on_a_fault(&without) > 0,
        "seed 1 meets no fault: {without}"
    );
    assert_eq!(ended_on_a_fault(&with), 0, "{with}");
    let (mut carried, mut in_goal) = (0, 0);
    for r in with["runs"].as_array().expect("runs") {
        let pushes = r["pushes"].as_array().expect("pushes");
        let ended_well = r["outcome"] == "success" || r["outcome"] == "recovered";
        for (k, p) in pushes.iter().enumerate() {
            if !ended_well && k + 1 == pushes.len() {
                continue; // the failure that ended the trial
            }
            match p["failure"].as_str() {
                None => {}
                Some("pick_failed") => {
                    assert_eq!(pushes[k + 1]["rotate_ccw_deg"], p["rotate_ccw_deg"], "{r}");
                    carried += 1;
                }
                Some("sensing_anomaly") => carried += 1,
                Some(other) => panic!("carried on after {other}: {r}"),
            }
        }
        if ended_well && pushes.iter().any(|p| p.get("failure").is_some()) {
            assert_eq!(r["outcome"], "recovered", "{r}");
            let goal = r["plan_final_states"].as_array().expect("goal");
            in_goal += usize::from(goal.contains(&r["true_final_state"]));
        }
    }
    assert!(carried > 0 && in_goal > 0, "{with}");
    // A negative count is a usage error.
    let out = fo(&["sim", &trapezoid, "--sensor", "force", "--retries", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--retries"), "{}", stderr(&out));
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
        (
            vec!["--trials", "0"],
            "invalid value '0' for '--trials <N>'",
        ),
        (
            vec!["--tolerance", "0.3"],
            "--tolerance applies only to --sensor force",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["sim", &l, "--sensor", "direction"];
        args.extend(extra);
        let out = fo(&args);
        // A flag out of its range, or one that does not apply, is a usage error.
        let code = if want.starts_with("invalid value") || want.contains("applies only") {
            2
        } else {
            1
        };
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        let err = stderr(&out);
        assert!(
            err.starts_with("fo: error: ") && err.contains(want),
            "{args:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn plans_with_a_minimum_margin_and_saved_plans_keep_theirs() {
    let rect = part("block-40x20.toml");
    let r = report(&[
        "sim",
        &rect,
        "--sensor",
        "direction",
        "--min-margin-deg",
        "10",
        "--trials",
        "2",
        "--json",
    ]);
    assert_eq!(r["min_margin_deg"], 10.0);
    // 45° − atan(20/40): the half-width of the block's only useful overlap range.
    let smallest = r["smallest_margin_deg"].as_f64().expect("smallest margin");
    assert!((smallest - 18.434_948_822_922).abs() < 1e-6, "{smallest}");
    let out = fo(&[
        "sim",
        &rect,
        "--sensor",
        "direction",
        "--min-margin-deg",
        "10",
        "--trials",
        "1",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("smallest margin ±18.43°"), "{text}");
    // A saved plan keeps the margin it was made with; the flag cannot change it.
    let plan = tmp("block-margin.json");
    let plan_arg = plan.to_str().expect("utf-8");
    let out = fo(&[
        "plan",
        &rect,
        "--sensor",
        "direction",
        "--min-margin-deg",
        "12",
        "-o",
        plan_arg,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let r = report(&["sim", &rect, "--plan", plan_arg, "--trials", "1", "--json"]);
    assert_eq!(r["min_margin_deg"], 12.0);
    let out = fo(&["sim", &rect, "--plan", plan_arg, "--min-margin-deg", "1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("--min-margin-deg") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn several_parts_are_told_apart_in_the_ideal_cell() {
    let (h, l, t) = (
        part("hammer.toml"),
        part("l-bracket.toml"),
        part("t-bar.toml"),
    );
    let args = [
        "sim", &h, &l, &t, "--sensor", "diameter", "--cell", "ideal", "--trials", "100", "--seed",
        "5", "--json",
    ];
    let r = report(&args);
    assert_eq!(r["part"], "hammer + l-bracket + t-bar");
    let ok = r["successes"].as_u64().expect("n") + r["recovered"].as_u64().expect("n");
    assert!(ok >= 99, "{ok} of 100");
    // Every part arrives; per-part counts add up; a success ends in the part's own states.
    let parts = r["parts"].as_array().expect("parts");
    let names: Vec<&str> = parts.iter().filter_map(|p| p["name"].as_str()).collect();
    assert_eq!(names, ["hammer", "l-bracket", "t-bar"]);
    let trials: u64 = parts.iter().map(|p| p["trials"].as_u64().expect("n")).sum();
    assert_eq!(trials, 100);
    assert!(parts.iter().all(|p| p["trials"].as_u64() > Some(10)));
    let ranges = [0..4, 4..7, 7..11];
    for run in r["runs"].as_array().expect("runs") {
        let k = run["part"].as_u64().expect("part") as usize;
        if run["outcome"] == "success" {
            let s = run["true_final_state"].as_u64().expect("state") as usize;
            assert!(ranges[k].contains(&s), "{run}");
            let plan: Vec<u64> = run["plan_final_states"]
                .as_array()
                .expect("states")
                .iter()
                .filter_map(serde_json::Value::as_u64)
                .collect();
            assert!(plan.contains(&(s as u64)), "{run}");
        }
    }
    // Reproducible with the seed (a few trials: the part drawn and the orientation).
    let mut few = args.to_vec();
    few[9] = "8";
    let once = report(&few);
    assert_eq!(report(&few)["runs"], once["runs"]);
    assert_eq!(once["runs"].as_array().map(Vec::len), Some(8));
}

#[test]
fn a_saved_several_part_plan_runs_with_its_parts_only() {
    let dir = common::TempDir::new("several-plan");
    let plan = dir.path("plan.json");
    let (h, l, t) = (
        part("hammer.toml"),
        part("l-bracket.toml"),
        part("t-bar.toml"),
    );
    let out = fo(&["plan", &h, &l, "--sensor", "direction", "-o", &plan]);
    assert!(out.status.success(), "{}", stderr(&out));
    let r = report(&["sim", &h, &l, "--plan", &plan, "--trials", "4", "--json"]);
    assert_eq!(r["successes"], 4);
    for others in [vec![&l, &h], vec![&h, &t], vec![&h]] {
        let mut args = vec!["sim"];
        args.extend(others.iter().map(|s| s.as_str()));
        args.extend(["--plan", &plan, "--trials", "2"]);
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("hammer + l-bracket"), "{err}");
    }
    for (extra, needle) in [
        (vec!["--sensor", "none"], "--sensor none"),
        (
            vec!["--sensor", "force", "--mcap", "x.mcap"],
            "--mcap applies to one part",
        ),
    ] {
        let mut args = vec!["sim", &h, &l];
        args.extend(extra);
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = stderr(&out);
        assert!(err.lines().count() == 1 && err.contains(needle), "{err}");
    }
}

/// A cell whose part has its centre of mass off the file's: the plan for a centre-of-mass
/// range orients it, a saved plan of centres of mass runs and re-plans, and an offset that
/// leaves the hull is refused naming the cell.
#[test]
fn a_part_whose_centre_of_mass_is_off_is_oriented_by_a_plan_for_the_range() {
    let dir = common::TempDir::new("com-off");
    let u = dir.path("u.toml");
    std::fs::write(&u, "friction = [0.30, 0.44]\ncenter_of_mass_mm = 2\n").expect("write");
    let cell = dir.path("cell.toml");
    std::fs::write(
        &cell,
        "preset = \"ideal\"\ncenter_of_mass_offset_mm = [0.0, -2.0]\n",
    )
    .expect("write");
    let lb = part("l-bracket.toml");
    let r = report(&[
        "sim",
        &lb,
        "--sensor",
        "force",
        "--uncertainty",
        &u,
        "--cell",
        &cell,
        "--trials",
        "40",
        "--json",
    ]);
    assert_eq!(r["successes"], 40, "{r}");
    assert_eq!(
        r["cell"]["center_of_mass_offset_mm"],
        serde_json::json!([0.0, -2.0])
    );
    // The same plan saved, then run: it keeps its centres of mass.
    let saved = dir.path("plan.json");
    let out = fo(&[
        "plan",
        &lb,
        "--sensor",
        "force",
        "--uncertainty",
        &u,
        "-o",
        &saved,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let r = report(&[
        "sim", &lb, "--plan", &saved, "--cell", &cell, "--trials", "20", "--json",
    ]);
    assert_eq!(r["successes"], 20, "{r}");
    assert_eq!(
        r["plan"]["centres_of_mass"].as_array().map(Vec::len),
        Some(9)
    );
    // A saved plan whose centre of mass is not what its hash says is refused.
    let text = std::fs::read_to_string(&saved).expect("plan");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["centres_of_mass"][1]["hash"] = "0000000000000000".into();
    let tampered = dir.path("tampered.json");
    std::fs::write(&tampered, v.to_string()).expect("write");
    let out = fo(&["sim", &lb, "--plan", &tampered, "--trials", "2"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("centres_of_mass[1]"),
        "{}",
        stderr(&out)
    );
    // Its log names the plan's states, so the log calibrates the states the part lay on.
    let log = dir.path("off.mcap");
    let out = fo(&[
        "sim", &lb, "--sensor", "force", "--cell", &cell, "--trials", "20", "--mcap", &log,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let readings = dir.path("r.toml");
    let out = fo(&["calibrate", &lb, &log, "-o", &readings]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains(", 0 fitting no state"), "{text}");
    let far = dir.path("far.toml");
    std::fs::write(&far, "center_of_mass_offset_mm = [50.0, 0.0]\n").expect("write");
    let out = fo(&[
        "sim", &lb, "--sensor", "force", "--cell", &far, "--trials", "2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("--cell") && err.contains("out of the part"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}
