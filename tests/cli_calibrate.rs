//! `fo calibrate` run as a process: pushes logged by `fo sim --mcap` in a cell with belt
//! friction varying ±20 % calibrate force intervals that `fo plan --readings` and
//! `fo sim --readings` plan with; bad readings files get one line.

use serde_json::Value;

mod common;

use common::{TempDir, fo, part, stderr};

#[test]
fn logged_pushes_calibrate_intervals_that_plans_use() {
    let dir = TempDir::new("flow");
    // The paper cell without its injected jerks and failed picks.
    let cell = dir.path("cell.toml");
    std::fs::write(
        &cell,
        "preset = \"paper\"\njerk_probability = 0.0\npick_failure_probability = 0.0\n",
    )
    .unwrap();
    let log = dir.path("cal.mcap");
    let o = fo(&[
        "sim",
        &part("hammer"),
        "--sensor",
        "force",
        "--cell",
        &cell,
        "--trials",
        "80",
        "--seed",
        "2",
        "--mcap",
        &log,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let readings = dir.path("readings.toml");
    let o = fo(&["calibrate", &part("hammer"), &log, "-o", &readings]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("0 fitting no state"), "{text}");
    let file: toml::Value = toml::from_str(&std::fs::read_to_string(&readings).unwrap()).unwrap();
    assert_eq!(file["format"].as_str(), Some("fo-readings/1"));
    let observed = file["observed"].as_array().unwrap();
    assert!(observed.len() >= 4, "{file}");
    // The plan reads with exactly the file's intervals.
    let o = fo(&[
        "plan",
        &part("hammer"),
        "--sensor",
        "force",
        "--readings",
        &readings,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: Value = serde_json::from_slice(&o.stdout).unwrap();
    let intervals = plan["sensor"]["force_intervals"]["intervals"]
        .as_array()
        .unwrap();
    assert_eq!(intervals.len(), observed.len());
    for (iv, ob) in intervals.iter().zip(observed) {
        assert_eq!(iv["state"].as_i64(), ob["state"].as_integer());
        assert_eq!(iv["lo_n"].as_f64(), ob["lo_n"].as_float());
        assert_eq!(iv["hi_n"].as_f64(), ob["hi_n"].as_float());
    }
    // Trials planned with them, on other seeds: at least 99 %.
    let o = fo(&[
        "sim",
        &part("hammer"),
        "--sensor",
        "force",
        "--cell",
        &cell,
        "--readings",
        &readings,
        "--trials",
        "100",
        "--seed",
        "9",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: Value = serde_json::from_slice(&o.stdout).unwrap();
    let ok = report["successes"].as_u64().unwrap() + report["recovered"].as_u64().unwrap();
    assert!(ok >= 99, "{ok} of 100: {}", report["failures"]);
}

#[test]
fn readings_that_do_not_fit_get_one_line() {
    let dir = TempDir::new("bad");
    let one_line = |args: &[&str], want: &str| {
        let o = fo(args);
        let err = stderr(&o);
        assert_ne!(o.status.code(), Some(0), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err} lacks {want}");
    };
    let readings = dir.path("r.toml");
    std::fs::write(
        &readings,
        "format = \"fo-readings/1\"\ncoverage = 0.99\nconfidence = 0.95\npushes = 5\nunfit = 0\n\
         [part]\nname = \"hammer\"\nhash = \"0000000000000000\"\n\
         [[observed]]\nstate = 0\ndirection = \"cw\"\npushes = 5\nmean_n = 1.0\nstd_n = 0.1\n\
         min_n = 0.9\nmax_n = 1.1\nlo_n = 0.5\nhi_n = 1.5\n",
    )
    .unwrap();
    let plan = |r: &str| {
        vec![
            "plan".to_owned(),
            part("hammer"),
            "--sensor".into(),
            "force".into(),
            "--readings".into(),
            r.to_owned(),
        ]
    };
    let args = plan(&readings);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    one_line(
        &args,
        "calibrated for part \"hammer\" (hash 0000000000000000)",
    );
    let garbled = dir.path("g.toml");
    std::fs::write(&garbled, "format = 3\n").unwrap();
    let args = plan(&garbled);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    one_line(&args, &format!("--readings {garbled}"));
    one_line(
        &[
            "plan",
            &part("hammer"),
            "--sensor",
            "direction",
            "--readings",
            &readings,
        ],
        "applies only to --sensor force",
    );
    one_line(
        &[
            "calibrate",
            &part("hammer"),
            &dir.path("none.mcap"),
            "-o",
            &dir.path("o.toml"),
        ],
        "none.mcap",
    );
    one_line(
        &[
            "calibrate",
            &part("hammer"),
            &readings,
            "-o",
            &part("hammer"),
        ],
        "refusing to overwrite",
    );
}

#[test]
fn logs_of_another_part_repeated_inputs_and_traces_without_states() {
    let dir = TempDir::new("inputs");
    let log = dir.path("h.mcap");
    let o = fo(&[
        "sim",
        &part("hammer"),
        "--sensor",
        "direction",
        "--trials",
        "2",
        "--mcap",
        &log,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path("o.toml");
    let o = fo(&["calibrate", &part("square-25"), &log, "-o", &out]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("a log of part \"hammer\", not \"square-25\""),
        "{}",
        stderr(&o)
    );
    let o = fo(&["calibrate", &part("hammer"), &log, &log, "-o", &out]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("given twice"), "{}", stderr(&o));
    let o = fo(&[
        "calibrate",
        &part("hammer"),
        &log,
        "-o",
        &out,
        "--coverage",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A trace has no push event to say its state: left out, unless asked to take it from
    // the landing jump.
    let trace = dir.path("t.csv");
    let o = fo(&[
        "push",
        &part("hammer"),
        "--facing-deg",
        "60",
        "--trace",
        &trace,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fo(&["calibrate", &part("hammer"), &trace, "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no final state of the part in their push event"),
        "{}",
        stderr(&o)
    );
}
