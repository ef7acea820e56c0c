//! Every command against careless and hostile input, run as a process: a closed or full
//! standard output, negative and huge numbers, outputs onto inputs, files that never end,
//! names that would break a table or a graph, traces with odd line ends and lying rates. Each
//! gets one clear line and a non-zero exit (2 for a usage error), or a quiet end; never a
//! panic.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{TempDir, fo, stderr, stdout, workspace};

/// A scratch directory for this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fo-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// Runs `fo` and checks it was refused with exit status `code` and one `fo: error:` line
/// holding every one of `wants`.
fn refused(args: &[&str], code: i32, wants: &[&str]) -> String {
    let out = fo(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line: {err}");
    assert!(lines[0].starts_with("fo: error: "), "{args:?}: {err}");
    for want in wants {
        assert!(err.contains(want), "{args:?}: {err:?} lacks {want:?}");
    }
    err
}

/// The subcommands `fo --help` lists.
fn subcommands() -> Vec<String> {
    let help = stdout(&fo(&["--help"]));
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_owned)
        .collect()
}

#[test]
fn every_subcommand_has_help_that_exits_0() {
    let commands = subcommands();
    for c in [
        "part",
        "plan",
        "compare",
        "sense",
        "netft-sim",
        "sensor-check",
        "push",
        "check",
        "sim",
    ] {
        assert!(commands.iter().any(|k| k == c), "{c} in {commands:?}");
    }
    for c in &commands {
        let out = fo(&[c, "--help"]);
        assert!(out.status.success(), "{c} --help: {}", stderr(&out));
        assert!(stdout(&out).contains("Usage: fo"), "{c}");
    }
    // Closed choices are listed.
    let plan = stdout(&fo(&["plan", "--help"]));
    for choice in [
        "none",
        "direction",
        "force",
        "diameter",
        "optimal",
        "greedy",
    ] {
        assert!(plan.contains(choice), "{choice}");
    }
}

/// Runs `fo` with its standard output a pipe whose reading end is already closed.
fn with_closed_stdout(args: &[&str]) -> (Option<i32>, String) {
    let mut child = common::fo_command(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fo runs");
    drop(child.stdout.take());
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    let status = child.wait().expect("fo ends");
    (status.code(), err)
}

#[test]
fn a_closed_output_ends_every_command_quietly() {
    let mut runs: Vec<Vec<String>> = subcommands()
        .into_iter()
        .map(|c| vec![c, "--help".to_owned()])
        .collect();
    for args in [
        &["part", "parts/hammer.toml"][..],
        &["plan", "parts/hammer.toml", "--sensor", "force"],
        &["compare", "parts/square-25.toml", "parts/l-bracket.toml"],
        &["check", "parts/square-25.toml", "--angles", "3"],
        // A file output that is the closed pipe.
        &[
            "push",
            "parts/hammer.toml",
            "--facing-deg",
            "10",
            "--trace",
            "/dev/stdout",
        ],
        &[
            "sensor-check",
            "parts/hammer.toml",
            "--resolution-n",
            "0.04",
            "--fence-x-mm",
            "-50",
        ],
    ] {
        runs.push(args.iter().map(|s| (*s).to_owned()).collect());
    }
    for args in &runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, err) = with_closed_stdout(&args);
        // A closed pipe is no error: status 0 (as ripgrep), nothing on stderr.
        assert_eq!(code, Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

/// Sensor figures beyond any sensor are refused naming the flag: a resolution of 1e308 N
/// (δy printed as inf), a calibration of 1e-300 counts per newton-metre.
#[test]
fn sensor_figures_beyond_any_sensor_are_refused() {
    let hammer = common::part("hammer");
    let out = fo(&[
        "sensor-check",
        &hammer,
        "--resolution-n",
        "1e308",
        "--fence-x-mm",
        "-50",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("--resolution-n 1e308: at most"),
        "{}",
        stderr(&out)
    );
    for args in [
        vec!["netft-sim", "no-such.csv", "--counts-per-torque", "1e-300"],
        vec![
            "sense",
            "--netft",
            "127.0.0.1",
            "--fence-x-mm",
            "-50",
            "--counts-per-force",
            "0.5",
        ],
    ] {
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&out).contains("from 1 to 1e9 counts"),
            "{}",
            stderr(&out)
        );
    }
}

/// An output named `-` (standard output in many tools) is refused in one line naming the
/// flag, not written as a file named `-`.
#[test]
fn an_output_named_dash_is_refused() {
    let dir = TempDir::new("dash-output");
    let hammer = common::part("hammer");
    for args in [
        vec!["plan", &hammer, "--sensor", "force", "-o", "-"],
        vec!["plan", &hammer, "--sensor", "force", "--dot", "-"],
        vec!["push", &hammer, "--facing-deg", "10", "--trace", "-"],
        vec!["push", &hammer, "--facing-deg", "10", "--mcap", "-"],
        vec![
            "sim", &hammer, "--sensor", "force", "--trials", "1", "--mcap", "-",
        ],
        vec!["show", &hammer, "-o", "-"],
    ] {
        let out = common::fo_in(&dir.join(""), &args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(" -: this names a file"), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(!dir.join("-").exists(), "{args:?} wrote a file named -");
    }
}

/// A closed standard error (`fo … 2>&1 | head -1`) loses the warnings and the error line, not
/// the exit status: an error is still status 1, a run with warnings still 0 (a panic on the
/// failed write gave 101).
#[test]
fn a_closed_standard_error_keeps_the_exit_status() {
    let dir = TempDir::new("closed-stderr");
    let uncertainty = dir.path("u.toml");
    std::fs::write(&uncertainty, "center_of_mass_mm = 2.5\n").expect("write");
    for (args, want) in [
        (vec!["plan", "no-such-part.toml", "--sensor", "force"], 1),
        (
            vec![
                "plan",
                "parts/l-bracket.toml",
                "--sensor",
                "force",
                "--uncertainty",
                &uncertainty,
            ],
            0,
        ),
    ] {
        let mut child = common::fo_command(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("fo runs");
        drop(child.stderr.take());
        let status = child.wait().expect("fo ends");
        assert_eq!(status.code(), Some(want), "{args:?}");
    }
}

#[test]
fn a_full_disk_is_one_error_line_and_status_1() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    for args in [
        &["part", "parts/hammer.toml"][..],
        &["compare", "parts/square-25.toml"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full");
        let out = common::fo_command(args)
            .stdout(full)
            .output()
            .expect("fo runs");
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("fo: error: writing to standard output: "),
            "{err}"
        );
    }
}

#[test]
fn negative_numbers_reach_the_range_check_of_their_flag() {
    let part = "parts/hammer.toml";
    for (args, want) in [
        (
            &["check", part, "--angles", "-1"][..],
            "'--angles <N>': must be a whole number from 1 to 3600",
        ),
        (&["check", part, "--require", "-1"], "'--require <R>'"),
        (
            &["sim", part, "--sensor", "none", "--seed", "-1"],
            "'--seed <S>'",
        ),
        (
            &["sim", part, "--sensor", "none", "--trials", "-3"],
            "'--trials <N>'",
        ),
        (
            &["push", part, "--facing-deg", "0", "--seed", "-1"],
            "'--seed <S>'",
        ),
        (
            &[
                "sensor-check",
                part,
                "--resolution-n",
                "-1",
                "--fence-x-mm",
                "-50",
            ],
            "'--resolution-n <R>': must be more than 0",
        ),
        (&["sense", "t.csv", "--rate-hz", "-1"], "'--rate-hz <HZ>'"),
        (
            &["sense", "t.csv", "--force-noise-n", "-1"],
            "must be at least 0",
        ),
        (&["netft-sim", "t.csv", "--port", "-1"], "'--port <P>'"),
        (
            &["netft-sim", "t.csv", "--drop", "-0.5"],
            "must be a fraction",
        ),
        (
            &["plan", part, "--sensor", "none", "--max-expansions", "-1"],
            "'--max-expansions <N>'",
        ),
        (
            &[
                "calibrate",
                part,
                "t.csv",
                "-o",
                "r.toml",
                "--coverage",
                "-1",
            ],
            "'--coverage <P>'",
        ),
        (
            &[
                "calibrate",
                part,
                "t.csv",
                "-o",
                "r.toml",
                "--min-pushes",
                "-1",
            ],
            "'--min-pushes <N>'",
        ),
        (
            &["plan", part, "--sensor", "force", "--tolerance", "1"],
            "'--tolerance <TOL>'",
        ),
        (
            &["plan", part, "--sensor", "diameter", "--delta-mm", "-1"],
            "'--delta-mm <MM>'",
        ),
        (
            &["push", part, "--facing-deg", "1e308"],
            "'--facing-deg <PHI>': must be an angle within ±3600°",
        ),
    ] {
        let err = refused(args, 2, &[want]);
        assert!(!err.contains("tip:") && !err.contains("'-- "), "{err}");
    }
}

#[test]
fn huge_counts_are_refused_before_any_work() {
    for angles in ["4294967296", "9223372036854775807", "100000000000000000000"] {
        let started = Instant::now();
        refused(
            &["check", "parts/hammer.toml", "--angles", angles],
            2,
            &["--angles", "from 1 to 3600"],
        );
        assert!(started.elapsed() < Duration::from_secs(5));
    }
    // A huge float is named as written, not as 300 digits.
    let err = refused(
        &["sense", "t.csv", "--rate-hz", "1e300"],
        2,
        &["'1e300'", "from 1 to 100000 Hz"],
    );
    assert!(err.len() < 200, "{err}");
}

#[test]
fn outputs_never_overwrite_the_part_or_each_other() {
    let part = scratch("plate.toml");
    std::fs::copy(workspace().join("parts/hammer.toml"), &part).expect("copy");
    let before = std::fs::read(&part).expect("read");
    let p = part.to_str().expect("utf-8 path");
    refused(
        &["plan", p, "--sensor", "direction", "-o", p],
        1,
        &["-o", "part file", "refusing"],
    );
    refused(
        &["push", p, "--facing-deg", "10", "--trace", p],
        1,
        &["--trace", "part file"],
    );
    // A hard link is the same file under another name.
    let link = scratch("plate-link.toml");
    let _ = std::fs::remove_file(&link);
    std::fs::hard_link(&part, &link).expect("hard link");
    refused(
        &[
            "plan",
            p,
            "--sensor",
            "direction",
            "-o",
            link.to_str().expect("utf-8"),
        ],
        1,
        &["-o", "part file"],
    );
    let t = scratch("t.mcap");
    refused(
        &[
            "push",
            p,
            "--facing-deg",
            "10",
            "--trace",
            t.to_str().expect("utf-8"),
        ],
        1,
        &["--trace", "--mcap"],
    );
    assert_eq!(std::fs::read(&part).expect("read"), before, "untouched");
    let out = scratch("plan.json");
    let dotted = format!("{}/./plan.json", out.parent().expect("dir").display());
    let o = out.to_str().expect("utf-8");
    refused(
        &[
            "plan",
            p,
            "--sensor",
            "direction",
            "-o",
            o,
            "--dot",
            &dotted,
        ],
        1,
        &["--dot", "-o writes that file too"],
    );
    assert!(!out.exists());
    // Nor the uncertainty model or readings the plan is made with.
    let model = scratch("model.toml");
    std::fs::write(&model, "friction = [0.3, 0.44]\n").expect("write");
    let m = model.to_str().expect("utf-8");
    for (flag, output) in [("--uncertainty", "-o"), ("--uncertainty", "--dot")] {
        refused(
            &[
                "plan",
                "parts/hammer.toml",
                "--sensor",
                "force",
                flag,
                m,
                output,
                m,
            ],
            1,
            &[output, flag],
        );
    }
    assert_eq!(
        std::fs::read_to_string(&model).expect("read"),
        "friction = [0.3, 0.44]\n"
    );
}

fn write_part(name: &str, text: &str) -> String {
    let path = scratch(name);
    std::fs::write(&path, text).expect("write");
    path.to_str().expect("utf-8").to_owned()
}

const SQUARE: &str = "outline = [[0, 0], [20, 0], [20, 10], [0, 10]]\n";

#[test]
fn compare_refuses_a_bad_file_before_printing_and_reads_as_json() {
    let bad = write_part("bad.toml", "name = \"bad\"\nmass_kg = 0.2\n");
    let out = fo(&["compare", "parts/square-25.toml", &bad]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "{}", stdout(&out));
    assert!(stderr(&out).contains("bad.toml"), "{}", stderr(&out));

    let out = fo(&[
        "compare",
        "--json",
        "parts/square-25.toml",
        "parts/l-bracket.toml",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["format"], "fo-compare/1");
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1]["part"], "l-bracket");
    assert_eq!(rows[0]["optimal"].as_array().map(Vec::len), Some(4));
}

#[test]
fn names_cannot_break_a_table_or_a_graph() {
    let head = "mass_kg = 0.2\nfriction = 0.4\n";
    let piped = write_part(
        "piped.toml",
        &format!("name = \"a|b \\\"c\\\"\"\n{head}{SQUARE}"),
    );
    let out = fo(&["compare", &piped]);
    assert!(out.status.success(), "{}", stderr(&out));
    let table = stdout(&out);
    let row = table.lines().nth(2).expect("a row");
    assert!(row.starts_with("| a\\|b \"c\" | "), "{row}");
    // 14 columns, 15 unescaped bars.
    assert_eq!(row.replace("\\|", "").matches('|').count(), 15, "{row}");
    let dot = scratch("piped.dot");
    let out = fo(&[
        "plan",
        &piped,
        "--sensor",
        "direction",
        "--dot",
        dot.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let graph = std::fs::read_to_string(&dot).expect("dot");
    assert!(graph.contains("label=\"a|b \\\"c\\\" — "), "{graph}");
    // A line end in a name is refused where the file is read.
    let broken = write_part("broken.toml", &format!("name = \"a\\nb\"\n{head}{SQUARE}"));
    refused(
        &["part", &broken],
        1,
        &["broken.toml", "field \"name\"", "control character"],
    );
}

#[test]
fn physical_parameters_are_checked_at_load_naming_file_and_field() {
    let slippery = write_part(
        "slippery.toml",
        &format!("name = \"p\"\nmass_kg = 0.2\nfriction = 1e-300\n{SQUARE}"),
    );
    for cmd in [
        &["part", slippery.as_str()][..],
        &["plan", slippery.as_str(), "--sensor", "force"],
        &["push", slippery.as_str(), "--facing-deg", "10"],
    ] {
        refused(
            cmd,
            1,
            &["slippery.toml", "field \"friction\"", "1e-300", "[0.01, 2]"],
        );
    }
    let sliver = write_part(
        "sliver.toml",
        "name = \"p\"\nmass_kg = 0.2\nfriction = 0.4\noutline = [[0, 0], [100, 0], [100, 0.000001], [0, 0.000001]]\n",
    );
    let err = refused(&["part", &sliver], 1, &["field \"outline\"", "thin"]);
    assert!(!err.contains("center_of_mass"), "{err}");
}

#[test]
fn endless_files_are_refused_in_bounded_time() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    for (name, args) in [
        ("zero.toml", vec!["part"]),
        ("zero.csv", vec!["sense", "--fence-x-mm", "-50"]),
        (
            "zero2.csv",
            vec!["netft-sim", "--port", "0", "--duration", "0.1"],
        ),
    ] {
        let link = scratch(name);
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/zero", &link).expect("symlink");
        let started = Instant::now();
        let mut args = args.clone();
        let l = link.to_str().expect("utf-8").to_owned();
        args.insert(1, &l);
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.contains("larger than 8 MiB") || err.contains("longer than 4096 bytes"),
            "{err}"
        );
        assert!(started.elapsed() < Duration::from_secs(10));
    }
}

#[test]
fn a_part_of_twenty_thousand_vertices_loads_in_seconds_not_minutes() {
    // A 60 × 20 mm plate with a zigzag top: the quadratic validation took 10 s for this.
    let k = 20_000;
    let tops: Vec<String> = (0..k)
        .map(|i| {
            let x = 60.0 - 60.0 * f64::from(i) / f64::from(k - 1);
            format!("[{x}, {}]", if i % 2 == 0 { 20 } else { 19 })
        })
        .collect();
    let zigzag = write_part(
        "zigzag.toml",
        &format!(
            "name = \"zigzag\"\nmass_kg = 0.2\nfriction = 0.4\noutline = [[0, 0], [60, 0], {}]\n",
            tops.join(", ")
        ),
    );
    for args in [
        &["part", zigzag.as_str()][..],
        &["push", zigzag.as_str(), "--facing-deg", "10"],
    ] {
        let started = Instant::now();
        let out = fo(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        assert!(started.elapsed() < Duration::from_secs(5), "{args:?}");
    }
}

/// A 1 kHz trace of `fo push` (with its sensor line), as text.
fn pushed_trace() -> String {
    // One file per call: tests run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let path = scratch(&format!("pushed-{k}.csv"));
    let p = path.to_str().expect("utf-8");
    let out = fo(&[
        "push",
        "parts/block-40x20.toml",
        "--facing-deg",
        "30",
        "--trace",
        p,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::read_to_string(&path).expect("trace")
}

/// The trace without its sensor line.
fn bare(trace: &str) -> String {
    trace
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn sense_text(trace: &str, name: &str, flags: &[&str]) -> (Output, String) {
    let path = scratch(name);
    std::fs::write(&path, trace).expect("write");
    let mut args = vec!["sense", path.to_str().expect("utf-8")];
    args.extend_from_slice(flags);
    let out = fo(&args);
    let text = stdout(&out);
    (out, text)
}

#[test]
fn traces_with_any_line_ends_read_the_same() {
    let trace = pushed_trace();
    let (lf, want) = sense_text(&trace, "lf.csv", &["--json"]);
    assert!(lf.status.success(), "{}", stderr(&lf));
    for (name, end) in [("crlf.csv", "\r\n"), ("cr.csv", "\r")] {
        let text = trace.lines().collect::<Vec<_>>().join(end) + end;
        let (out, got) = sense_text(&text, name, &["--json"]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        assert_eq!(got, want, "{name}");
    }
}

#[test]
fn a_rate_the_time_stamps_deny_is_an_anomaly() {
    let trace = bare(&pushed_trace());
    let rate = |flags: &[&str]| {
        let (out, text) = sense_text(&trace, "rate.csv", flags);
        assert!(out.status.success(), "{}", stderr(&out));
        text
    };
    let stamps = "time stamps advance at";
    for wrong in ["50000", "100000", "20"] {
        let text = rate(&["--fence-x-mm", "-50", "--rate-hz", wrong]);
        assert!(
            text.contains(stamps) && text.contains(&format!("not the {wrong} Hz")),
            "{text}"
        );
    }
    // Its own rate, given or estimated: nothing said.
    for flags in [
        &["--fence-x-mm", "-50", "--rate-hz", "1000"][..],
        &["--fence-x-mm", "-50"],
    ] {
        let text = rate(flags);
        assert!(!text.contains(stamps), "{flags:?}: {text}");
    }
    // Slow rates are printed as they are, not rounded to whole hertz.
    let header: String = trace.lines().take(1).map(|l| format!("{l}\n")).collect();
    let slow: String = (0..50)
        .map(|i| format!("{},0,0,0,0,0,0\n", f64::from(i) * 0.4))
        .collect();
    let (out, text) = sense_text(
        &format!("{header}{slow}"),
        "slow.csv",
        &["--fence-x-mm", "-50"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("at 2.5 Hz"), "{text}");
    refused(
        &["sense", "slow.csv", "--rate-hz", "0.5"],
        2,
        &["'0.5'", "from 1 to 100000 Hz"],
    );
}

#[test]
fn short_traces_and_repeated_times_are_anomalies() {
    let header = "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n";
    let three: String = (0..3)
        .map(|i| format!("{},8,0,0,0,0,0\n", f64::from(i) * 1e-3))
        .collect();
    let (out, text) = sense_text(
        &format!("{header}{three}"),
        "three.csv",
        &["--fence-x-mm", "-50", "--rate-hz", "1000"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("too short to judge"), "{text}");
    assert!(!text.contains("no contact"), "{text}");

    let trace = bare(&pushed_trace());
    let mut lines: Vec<&str> = trace.lines().collect();
    lines.insert(100, lines[100]);
    let doubled = lines.join("\n") + "\n";
    let (out, text) = sense_text(&doubled, "doubled.csv", &["--fence-x-mm", "-50"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("repeat the time stamp before them"), "{text}");
}

#[cfg(unix)]
#[test]
fn inputs_read_whole_are_capped() {
    // Plans, readings, uncertainty models, reports and cell files that never end.
    let zero = scratch("zero.json");
    let _ = std::fs::remove_file(&zero);
    std::os::unix::fs::symlink("/dev/zero", &zero).expect("symlink");
    let z = zero.to_str().expect("utf-8");
    for args in [
        vec!["sim", "parts/hammer.toml", "--plan", z],
        vec![
            "sim",
            "parts/hammer.toml",
            "--sensor",
            "direction",
            "--cell",
            z,
        ],
        vec!["show", z],
        vec![
            "plan",
            "parts/hammer.toml",
            "--sensor",
            "force",
            "--readings",
            z,
        ],
        vec![
            "plan",
            "parts/hammer.toml",
            "--sensor",
            "force",
            "--uncertainty",
            z,
        ],
    ] {
        let started = std::time::Instant::now();
        let out = fo(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(
            stderr(&out).contains("zero.json"),
            "{args:?}: {}",
            stderr(&out)
        );
        assert!(started.elapsed().as_secs() < 10, "{args:?}");
    }
}

/// A trace piped in (`/dev/stdin`) reads as the same trace in a file: the check for an MCAP
/// magic does not eat its first bytes.
#[test]
fn a_piped_trace_reads_from_its_first_byte() {
    let trace = pushed_trace();
    let (file, want) = sense_text(&trace, "piped.csv", &["--json"]);
    assert!(file.status.success(), "{}", stderr(&file));
    let mut child = Command::new(env!("CARGO_BIN_EXE_fo"))
        .args(["sense", "/dev/stdin", "--json"])
        .current_dir(workspace())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fo runs");
    let mut stdin = child.stdin.take().expect("stdin");
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        // ok: fo may stop reading early; the comparison below is what counts.
        let _ = stdin.write_all(trace.as_bytes());
    });
    let out = child.wait_with_output().expect("fo ends");
    writer.join().expect("writer");
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stdout(&out), want);
}

/// A log that cannot be written to the end (here: a file-size limit hit mid-run) is one error
/// line naming `--mcap`, and no half-written log is left to be mistaken for a whole one.
#[cfg(target_os = "linux")]
#[test]
fn a_log_cut_by_a_write_error_names_mcap_and_is_removed() {
    let log = scratch("cut.mcap");
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec '{}' sim parts/hammer.toml --sensor direction \
         --trials 40 --mcap '{}'",
        env!("CARGO_BIN_EXE_fo"),
        log.display()
    );
    let out = Command::new("sh")
        .args(["-c", &script])
        .current_dir(workspace())
        .output()
        .expect("sh runs");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!(
            "fo: error: --mcap {}: nothing kept",
            log.display()
        )),
        "{err}"
    );
    assert!(!log.exists(), "a partial log was left behind");
}

/// Uncertainty and readings files: a wrong type names the file and its line, a friction range
/// of three numbers is refused, and so is a readings entry whose mean lies outside its interval.
#[test]
fn uncertainty_and_readings_files_are_checked_to_the_line() {
    let plan = |flag: &str, path: &Path| {
        vec![
            "plan".to_owned(),
            "parts/hammer.toml".into(),
            "--sensor".into(),
            "force".into(),
            flag.into(),
            path.display().to_string(),
        ]
    };
    let run = |args: Vec<String>, wants: &[&str]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, 1, wants);
    };
    let u = scratch("u.toml");
    std::fs::write(&u, "margin = 0.1\n\ncenter_of_mass_mm = \"one\"\n").expect("write");
    run(plan("--uncertainty", &u), &["--uncertainty", "line 3"]);
    std::fs::write(&u, "friction = [0.3, 0.44, 0.5]\n").expect("write");
    run(plan("--uncertainty", &u), &["line 1", "[lo, hi]"]);
    // The hammer's own hash, from a readings file fo writes, with its first mean moved out.
    let log = scratch("r.mcap");
    let readings = scratch("r.toml");
    let (l, r) = (log.display().to_string(), readings.display().to_string());
    let sim = fo(&[
        "sim",
        "parts/hammer.toml",
        "--sensor",
        "force",
        "--trials",
        "20",
        "--mcap",
        &l,
    ]);
    assert!(sim.status.success(), "{}", stderr(&sim));
    let cal = fo(&["calibrate", "parts/hammer.toml", &l, "-o", &r]);
    assert!(cal.status.success(), "{}", stderr(&cal));
    let text = std::fs::read_to_string(&readings).expect("readings");
    let mut value: toml::Value = toml::from_str(&text).expect("toml");
    let first = &mut value["observed"][0];
    let hi = first["hi_n"].as_float().expect("hi_n");
    first["mean_n"] = toml::Value::Float(hi + 1.0);
    std::fs::write(&readings, toml::to_string(&value).expect("toml")).expect("write");
    run(plan("--readings", &readings), &["--readings", "mean_n"]);
}

/// A trace in a named pipe is read once, from its first byte, and `fo sense` ends: looking for
/// an MCAP magic must not open the pipe (a second open would wait for a second writer).
#[cfg(unix)]
#[test]
fn a_trace_in_a_named_pipe_is_read_and_ends() {
    let trace = pushed_trace();
    let (file, want) = sense_text(&trace, "fifo-file.csv", &["--json"]);
    assert!(file.status.success(), "{}", stderr(&file));
    let fifo = scratch("trace.fifo");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let path = fifo.clone();
    let writer = std::thread::spawn(move || {
        // ok: opening blocks until fo opens the pipe to read.
        let _ = std::fs::write(&path, trace);
    });
    let mut child = common::fo_command(&["sense", fifo.to_str().expect("utf-8"), "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fo runs");
    let started = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if started.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("fo sense waits on the pipe");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("output");
    writer.join().expect("writer");
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stdout(&out), want);
}
