//! `fo plan` and `fo compare` as processes: output, files written, one-line errors, and plans
//! with a minimum margin (`--min-margin-deg`) and their length cost.

use std::path::PathBuf;
use std::process::{Command, Output};

mod common;

use common::fo;

fn parts() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("parts")
}

fn write_part(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fo-plan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path
}

const RECT: &str = "name = \"rect\"\nmass_kg = 0.2\nfriction = 0.4\noutline = [[0, 0], [40, 0], [40, 20], [0, 20]]\n";
const L: &str = "name = \"l\"\nmass_kg = 0.2\nfriction = 0.4\noutline = [[0, 0], [60, 0], [60, 10], [10, 10], [10, 40], [0, 40]]\n";

fn stderr_line(out: &Output) -> String {
    let text = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(text.lines().count(), 1, "one line: {text}");
    text
}

#[test]
fn plan_prints_tree_length_and_time() {
    let part = write_part("rect.toml", RECT);
    let out = fo(&["plan", part.to_str().unwrap(), "--sensor", "none"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("plan for rect"));
    assert!(text.contains("rotate 45.00° CCW"), "{text}");
    assert!(text.contains("length 2 pushes"), "{text}");
    assert!(text.contains("planned in"));
}

#[test]
fn plan_json_output_and_files() {
    let part = write_part("l.toml", L);
    let dir = part.parent().unwrap().to_path_buf();
    let json_path = dir.join("l-plan.json");
    let dot_path = dir.join("l-plan.dot");
    let out = fo(&[
        "plan",
        part.to_str().unwrap(),
        "--sensor",
        "force",
        "--tolerance",
        "0.3",
        "--planner",
        "greedy",
        "--json",
        "-o",
        json_path.to_str().unwrap(),
        "--dot",
        dot_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["format"], "fo-plan/1");
    assert_eq!(v["planner"], "greedy");
    assert_eq!(v["sensor"]["tolerance"], 0.3);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(file, v);
    assert!(
        std::fs::read_to_string(&dot_path)
            .unwrap()
            .starts_with("digraph plan")
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("planned in"));
}

#[test]
fn plan_diameter_with_delta() {
    let part = write_part("rect2.toml", RECT);
    let out = fo(&[
        "plan",
        part.to_str().unwrap(),
        "--sensor",
        "diameter",
        "--delta-mm",
        "0.2",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("width 39.800–40.200 mm"), "{text}");
}

#[test]
fn bad_flags_give_one_line_errors() {
    let part = write_part("rect3.toml", RECT);
    let p = part.to_str().unwrap();
    // Usage errors (clap's, and flags that do not apply to the sensor) exit with 2, refused
    // values with 1; both in one line.
    for (args, code, needle) in [
        (
            vec!["plan", p, "--sensor", "sonar"],
            2,
            "invalid value 'sonar' for '--sensor",
        ),
        (
            vec!["plan", p, "--sensor", "force", "--tolerance", "0"],
            2,
            "tolerance",
        ),
        (
            vec!["plan", p, "--sensor", "force", "--tolerance", "1.5"],
            2,
            "tolerance",
        ),
        (
            vec!["plan", p, "--sensor", "diameter", "--delta-mm", "-1"],
            2,
            "--delta-mm",
        ),
        (
            vec!["plan", p, "--sensor", "direction", "--tolerance", "0.2"],
            2,
            "--tolerance applies only to --sensor force",
        ),
        (
            vec!["plan", p, "--sensor", "force", "--delta-mm", "0.3"],
            2,
            "--delta-mm applies only to --sensor diameter",
        ),
        (
            vec![
                "plan",
                p,
                "--sensor",
                "direction",
                "--uncertainty",
                "u.toml",
            ],
            2,
            "--uncertainty u.toml: applies only to --sensor force",
        ),
        (
            vec!["plan", p, "--sensor", "direction", "--planner", "best"],
            2,
            "invalid value 'best' for '--planner",
        ),
        (vec!["plan", p], 2, "--sensor"),
        (
            vec!["plan", "/nonexistent/part.toml", "--sensor", "direction"],
            1,
            "part.toml",
        ),
    ] {
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        let line = stderr_line(&out);
        assert!(
            line.starts_with("fo: error: ") && line.contains(needle),
            "{args:?}: {line}"
        );
    }
}

/// `fo plan --json` on `path` with `flags`: the plan file it prints, parsed.
fn plan_json(path: &str, flags: &[&str]) -> fo_plan::Plan {
    let mut args = vec!["plan", path, "--json"];
    args.extend_from_slice(flags);
    let out = fo(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let value: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert!(
        value["optimal"].is_boolean() && value["lower_bound"].is_u64(),
        "{value}"
    );
    fo_plan::Plan::from_json(&text).expect("a plan file")
}

/// A tiny budget still gives a plan: valid (replayed in the push model), not proven optimal,
/// its lower bound at most its length and said so; a large budget proves the optimum.
#[test]
fn a_tiny_budget_still_plans_and_says_what_is_proven() {
    let disc = parts().join("rough-disc-40.toml");
    let d = disc.to_str().unwrap();
    let part = fo_geom::Part::from_path(&disc).unwrap();
    let mechanics = fo_geom::Mechanics::new(&part);
    for (sensor, model) in [
        ("direction", fo_plan::SensorModel::Direction),
        ("none", fo_plan::SensorModel::None),
    ] {
        let planner = fo_plan::Planner::new(&mechanics, model).unwrap();
        let best = plan_json(d, &["--sensor", sensor, "--time-limit", "1000"]);
        assert!(best.optimal && best.lower_bound == best.length, "{sensor}");
        for budget in [&["--max-expansions", "3"][..], &["--time-limit", "0"][..]] {
            let mut flags = vec!["--sensor", sensor];
            flags.extend_from_slice(budget);
            let plan = plan_json(d, &flags);
            assert!(!plan.optimal, "{flags:?}");
            assert!(plan.lower_bound <= best.length && best.length <= plan.length);
            let report =
                fo_plan::verify(&plan, &planner, &fo_plan::VerifyConfig { samples: 180 }).unwrap();
            assert!(report.ok() && report.max_pushes <= plan.length, "{flags:?}");
            // The text says what is proven.
            let mut args = vec!["plan", d];
            args.extend_from_slice(&flags);
            let out = fo(&args);
            let text = String::from_utf8_lossy(&out.stdout);
            let last = text.lines().last().unwrap_or_default();
            let within = if budget[0] == "--max-expansions" {
                "3 expansions"
            } else {
                "0 s"
            };
            assert!(
                last.contains(&format!(
                    "length {} pushes (optimum ≥ {}, not proven in {within})",
                    plan.length, plan.lower_bound
                )),
                "{last}"
            );
        }
        let out = fo(&["plan", d, "--sensor", sensor]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains(&format!("length {} pushes (optimal)", best.length)),
            "{text}"
        );
    }
    // Out of range: a usage error naming the flag.
    for bad in ["-1", "nan", "inf", "soon"] {
        let out = fo(&["plan", d, "--sensor", "direction", "--time-limit", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let line = stderr_line(&out);
        assert!(line.contains("--time-limit"), "{line}");
    }
}

/// `fo compare` marks unproven cells with their lower bound and carries both in JSON.
#[test]
fn compare_marks_unproven_lengths() {
    let disc = parts().join("rough-disc-40.toml");
    let d = disc.to_str().unwrap();
    let out = fo(&["compare", d, "--max-expansions", "3", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = &v["rows"][0];
    let sensors = v["sensors"].as_array().unwrap();
    let direction = sensors.iter().position(|s| s == "direction").unwrap();
    let proof = &row["optimal_proof"][direction];
    assert_eq!(proof["optimal"], false, "{row}");
    let lb = proof["lower_bound"].as_u64().unwrap();
    let cell = row["optimal"][direction].as_str().unwrap();
    assert!(cell.ends_with(&format!(" (≥{lb})")), "{cell}");
    let out = fo(&["compare", d, "--max-expansions", "3"]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains(&format!(" (≥{lb}) |")), "{table}");
    let out = fo(&["compare", d, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["rows"][0]["optimal_proof"][direction]["optimal"], true);
}

#[test]
fn too_many_states_is_refused() {
    let pts: Vec<String> = (0..70)
        .map(|j| {
            let a = std::f64::consts::TAU * f64::from(j) / 70.0;
            let r = 50.0;
            format!("[{:.6}, {:.6}]", r * a.cos(), r * a.sin())
        })
        .collect();
    let body = format!(
        "name = \"many\"\nmass_kg = 0.2\nfriction = 0.4\noutline = [{}]\n",
        pts.join(", ")
    );
    let part = write_part("many.toml", &body);
    let out = fo(&["plan", part.to_str().unwrap(), "--sensor", "direction"]);
    assert_eq!(out.status.code(), Some(1));
    let line = stderr_line(&out);
    assert!(line.contains("many.toml") && line.contains("70"), "{line}");
}

#[test]
fn compare_prints_a_markdown_table() {
    let rect = write_part("rect4.toml", RECT);
    let l = write_part("l4.toml", L);
    let out = fo(&["compare", rect.to_str().unwrap(), l.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    assert!(lines[0].starts_with("| part | n | p | m | none | direction | force | diameter |"));
    assert!(lines[2].starts_with("| rect | 4 | 2 |"), "{}", lines[2]);
    assert!(lines[3].starts_with("| l | 3 | 1 |"), "{}", lines[3]);
}

#[test]
fn plans_every_library_part_with_direction() {
    for entry in std::fs::read_dir(parts()).unwrap() {
        let path = entry.unwrap().path();
        let ext = path.extension().and_then(|e| e.to_str());
        if !matches!(ext, Some("toml" | "json")) {
            continue;
        }
        let out = fo(&[
            "plan",
            path.to_str().unwrap(),
            "--sensor",
            "direction",
            "--planner",
            "greedy",
        ]);
        assert!(
            out.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    // The reader goes away before fo has planned: its writes meet a closed pipe.
    let disc = parts().join("rough-disc-30.toml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_fo"))
        .args(["plan", disc.to_str().unwrap(), "--sensor", "none"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("fo starts");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("fo ends");
    assert!(out.status.success(), "{out:?}");
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The 40 × 20 mm rectangle's second push is taken across an overlap range of half-width
/// 45° − atan(20/40) = 18.43° (its other ranges orient nothing; paper §4.4–4.5): a minimum
/// margin below that keeps the two-push plan, one above it leaves none.
const RECT_USEFUL_MARGIN_DEG: f64 = 18.434_948_822_922_01;

#[test]
fn plan_with_a_minimum_margin() {
    let part = write_part("rect-margin.toml", RECT);
    let p = part.to_str().unwrap();
    let out = fo(&["plan", p, "--sensor", "direction", "--min-margin-deg", "18"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("length 2 pushes"), "{text}");
    assert!(
        text.contains("smallest margin ±18.43° (at least ±18.00° asked)"),
        "{text}"
    );
    let out = fo(&[
        "plan",
        p,
        "--sensor",
        "force",
        "--min-margin-deg",
        "18",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["min_margin_deg"], 18.0);
    let smallest = v["smallest_margin_deg"].as_f64().unwrap();
    assert!(
        (smallest - RECT_USEFUL_MARGIN_DEG).abs() < 1e-6,
        "{smallest}"
    );
    for branch in v["root"]["branches"].as_array().unwrap() {
        let margin = branch["node"]["action"]["margin_deg"].as_f64().unwrap();
        assert!(margin >= 18.0, "{margin}");
    }
    // Without the flag the plan says it was made with no minimum.
    let out = fo(&["plan", p, "--sensor", "direction", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["min_margin_deg"], 0.0);
    // Just above the useful half-width: no plan, one line naming the file and the margin.
    let out = fo(&[
        "plan",
        p,
        "--sensor",
        "direction",
        "--min-margin-deg",
        "18.44",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let line = stderr_line(&out);
    assert!(
        line.contains("rect-margin.toml") && line.contains("no plan") && line.contains("18.44°"),
        "{line}"
    );
}

#[test]
fn bad_minimum_margins_are_usage_errors() {
    let part = write_part("rect-bad-margin.toml", RECT);
    let p = part.to_str().unwrap();
    for value in ["-1", "-0.001", "nan", "inf", "90", "120", "ten", ""] {
        for command in [
            vec!["plan", p, "--sensor", "direction"],
            vec!["compare", p],
            vec!["sim", p, "--sensor", "direction", "--trials", "1"],
        ] {
            let mut args = command.clone();
            args.extend(["--min-margin-deg", value]);
            let out = fo(&args);
            assert_eq!(out.status.code(), Some(2), "{args:?}");
            let line = stderr_line(&out);
            assert!(
                line.starts_with("fo: error: ") && line.contains("--min-margin-deg"),
                "{args:?}: {line}"
            );
        }
    }
}

#[test]
fn compare_shows_the_length_cost_of_a_margin() {
    let rect = write_part("rect-compare.toml", RECT);
    let r = rect.to_str().unwrap();
    let row = |margin: &str| {
        let out = fo(&["compare", r, "--min-margin-deg", margin]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        assert_eq!(text.lines().count(), 3, "{text}");
        text.lines().nth(2).unwrap().to_owned()
    };
    // Below the useful half-width nothing changes; above it only the diameter sensor, which
    // tells the two widths apart in the first push (no margin needed), still plans.
    assert!(
        row("10").starts_with("| rect | 4 | 2 | 4 | 2 | 2 | 2 | 1 | 2 | 2 | 2 | 1 |"),
        "{}",
        row("10")
    );
    let above = row("19");
    assert!(
        above.starts_with(
            "| rect | 4 | 2 | 4 | 2 → no plan | 2 → no plan | 2 → no plan | 1 | 2 → no plan | 2 → no plan | 2 → no plan | 1 |"
        ),
        "{above}"
    );
}

/// Runs `fo args…`, which must succeed (its stderr shown where it does not).
fn fo_ok(args: &[&str]) -> Output {
    let out = fo(args);
    assert!(out.status.success(), "{args:?}: {}", common::stderr(&out));
    out
}

#[test]
fn one_plan_for_several_parts() {
    let names = ["hammer", "l-bracket", "t-bar"];
    let files: Vec<String> = names.iter().map(|n| common::part(n)).collect();
    let mut args: Vec<&str> = vec!["plan"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--sensor", "force"]);
    let out = fo_ok(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.starts_with("plan for hammer + l-bracket + t-bar (optimal planner, sensor force"),
        "{text}"
    );
    // Every leaf names its part: each part's states (hammer 0–3, l-bracket 4–6, t-bar 7–10).
    let leaves: Vec<&str> = text.lines().filter(|l| l.contains(" done: ")).collect();
    assert!(!leaves.is_empty());
    for leaf in &leaves {
        let state: usize = leaf
            .split("state ")
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("{leaf}"));
        let part = match state {
            0..=3 => "hammer",
            4..=6 => "l-bracket",
            7..=10 => "t-bar",
            _ => panic!("{leaf}"),
        };
        assert!(
            leaf.contains(&format!("done: {part}, state {state} ")),
            "{leaf}"
        );
    }
    // The JSON plan lists the parts and loads back.
    let dir = common::TempDir::new("several-parts");
    let out_file = dir.path("plan.json");
    args.extend(["-o", &out_file]);
    let out = fo(&args);
    assert!(out.status.success());
    let plan = fo_plan::Plan::from_json(&std::fs::read_to_string(&out_file).expect("written"))
        .expect("a plan file");
    let listed: Vec<&str> = plan.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(listed, names);
    assert_eq!(
        plan.parts
            .iter()
            .map(|p| (p.first_state, p.n))
            .collect::<Vec<_>>(),
        vec![(0, 4), (4, 3), (7, 4)]
    );
    // One part alone: no part fields in the file.
    let single = plan_json(&common::part("hammer"), &["--sensor", "force"]);
    assert!(single.parts.is_empty());
}

#[test]
fn bad_several_part_inputs_get_one_line() {
    let dir = common::TempDir::new("bad-several");
    let copy = dir.join("hammer-copy.toml");
    std::fs::copy(common::part("hammer"), &copy).expect("copy");
    let copy = copy.display().to_string();
    let renamed = dir.join("hammer-b.toml");
    let text = std::fs::read_to_string(common::part("hammer")).expect("part");
    std::fs::write(
        &renamed,
        text.replace("name = \"hammer\"", "name = \"hammer-b\""),
    )
    .expect("write");
    let renamed = renamed.display().to_string();
    let (h, t) = (common::part("hammer"), common::part("t-bar"));
    let many = [
        "rough-disc-40",
        "rough-disc-30",
        "hex-nut-m10",
        "octagon-spacer",
    ]
    .map(common::part);
    let readings = dir.path("readings.toml");
    let cases: Vec<(Vec<&str>, i32, Vec<&str>)> = vec![
        (
            vec![&many[0], &many[1], &many[2], &many[3], "--sensor", "force"],
            1,
            vec![
                "69 stable states",
                "more than 64",
                "rough-disc-40.toml 32",
                "rough-disc-30.toml 23",
                "hex-nut-m10.toml 6",
                "octagon-spacer.toml 8",
            ],
        ),
        (
            vec![&h, &copy, "--sensor", "force"],
            1,
            vec![
                "hammer.toml and",
                "hammer-copy.toml",
                "both parts are named \"hammer\"",
            ],
        ),
        (
            vec![&h, &t, &h, "--sensor", "force"],
            1,
            vec!["hammer.toml: given twice"],
        ),
        (
            vec![&h, &t, "--sensor", "none"],
            1,
            vec!["--sensor none", "cannot tell several parts apart"],
        ),
        (
            vec![&h, &renamed, "--sensor", "force"],
            1,
            vec!["\"hammer\" and \"hammer-b\" cannot be told apart"],
        ),
        (
            vec![&h, &t, "--sensor", "force", "--readings", &readings],
            1,
            vec!["--readings applies to one part"],
        ),
        (
            vec![&h, &t, "--sensor", "force", "--uncertainty", &readings],
            1,
            vec!["--uncertainty applies to one part"],
        ),
    ];
    for (rest, code, needles) in cases {
        let mut args = vec!["plan"];
        args.extend(rest);
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        let line = stderr_line(&out);
        for needle in needles {
            assert!(
                line.starts_with("fo: error: ") && line.contains(needle),
                "{args:?}: {line}"
            );
        }
    }
}

#[test]
fn compare_together_prices_identification() {
    let files: Vec<String> = ["hammer", "l-bracket", "t-bar"]
        .iter()
        .map(|n| common::part(n))
        .collect();
    let mut args: Vec<&str> = vec!["compare"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--together", "--json"]);
    let out = fo_ok(&args);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let t = &v["together"];
    assert_eq!(t["states"], 11);
    let rows = t["rows"].as_array().expect("rows");
    let sensors: Vec<&str> = rows.iter().filter_map(|r| r["sensor"].as_str()).collect();
    assert_eq!(sensors, ["direction", "force", "diameter"]);
    for (r, sensor) in rows.iter().zip(["direction", "force", "diameter"]) {
        let together = r["together"].as_u64().expect("a plan");
        let id = r["identification"].as_u64().expect("identification");
        let single: Vec<u64> = r["single"]
            .as_array()
            .expect("single")
            .iter()
            .filter_map(serde_json::Value::as_u64)
            .collect();
        // The single lengths are the per-part rows' optimal cells.
        let column = v["sensors"]
            .as_array()
            .expect("sensors")
            .iter()
            .position(|s| s == sensor)
            .expect("sensor");
        for (row, &l) in v["rows"].as_array().expect("rows").iter().zip(&single) {
            assert_eq!(
                row["optimal"][column].as_str(),
                Some(l.to_string().as_str()),
                "{sensor}"
            );
        }
        // A plan for all tells the parts apart, and orients each one: at least identification
        // and at least every part's own plan.
        assert!(together >= id, "{sensor}");
        assert!(single.iter().all(|&l| together >= l), "{sensor}");
        assert_eq!(r["single_sum"].as_u64(), Some(single.iter().sum()));
        assert_eq!(
            r["single_sum_plus_identification"].as_u64(),
            Some(single.iter().sum::<u64>() + id)
        );
        // The plan for all is the one `fo plan` makes.
        let mut plan_args: Vec<&str> = files.iter().map(String::as_str).collect();
        plan_args.extend(["--sensor", sensor]);
        assert_eq!(
            plan_json(plan_args[0], &plan_args[1..]).length as u64,
            together
        );
    }
    // The Markdown output has the table too, and --together wants two parts.
    args.pop();
    let out = fo(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("| sensor | together | identify |"), "{text}");
    let out = fo(&["compare", &files[0], "--together"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr_line(&out).contains("--together needs at least two parts"));
}

/// `--uncertainty` with a centre-of-mass range plans for the range's centres of mass: the plan
/// lists them, each done node is one edge whichever the centre of mass, and a range no plan
/// holds for, or one with too many states, gets one line.
#[test]
fn a_centre_of_mass_range_is_planned_for_each_of_its_centres_of_mass() {
    let dir = common::TempDir::new("com-range");
    let u = dir.path("u.toml");
    std::fs::write(
        &u,
        "friction = [0.30, 0.44]\nforce_noise_n = 0.02\ncenter_of_mass_mm = 2\n",
    )
    .unwrap();
    let lb = parts().join("l-bracket.toml").display().to_string();
    let out = fo(&[
        "plan",
        &lb,
        "--sensor",
        "force",
        "--uncertainty",
        &u,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("planning for 9 centres of mass within ±2 mm")
            && err.contains("a state stable that the nominal part lacks"),
        "{err}"
    );
    let plan: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let centres = plan["centres_of_mass"].as_array().unwrap();
    assert_eq!(centres.len(), 9);
    assert_eq!(centres[0]["offset_mm"], serde_json::json!([0.0, 0.0]));
    let states = plan["states"].as_array().unwrap();
    let psi = |id: &serde_json::Value| {
        states[id.as_u64().unwrap() as usize]["psi_deg"]
            .as_f64()
            .unwrap()
    };
    fn done_nodes<'a>(node: &'a serde_json::Value, out: &mut Vec<&'a serde_json::Value>) {
        match node["branches"].as_array() {
            Some(bs) => bs.iter().for_each(|b| done_nodes(&b["node"], out)),
            None => out.push(node),
        }
    }
    let mut done = Vec::new();
    done_nodes(&plan["root"], &mut done);
    for d in done {
        let ids = d["states"].as_array().unwrap();
        assert!(
            ids.iter().all(|s| (psi(s) - psi(&ids[0])).abs() < 1e-9),
            "{d}"
        );
    }
    let text = fo(&["plan", &lb, "--sensor", "force", "--uncertainty", &u]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("whichever the centre of mass"));
    // The near-square block has no plan for every centre of mass 2 mm about; the rough disc's
    // samples have more than 64 states.
    let block = parts().join("block-30x24.toml").display().to_string();
    let out = fo(&["plan", &block, "--sensor", "force", "--uncertainty", &u]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no plan holds for every centre of mass"),
        "{err}"
    );
    assert_eq!(
        err.lines().filter(|l| l.starts_with("fo: error")).count(),
        1,
        "{err}"
    );
    let disc = parts().join("rough-disc-30.toml").display().to_string();
    let out = fo(&["plan", &disc, "--sensor", "force", "--uncertainty", &u]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr_line(&out).contains("more than 64: give a smaller center_of_mass_mm"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
