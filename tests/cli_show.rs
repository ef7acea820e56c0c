//! `fo show` run as a process: the five figures of every shipped part, a plan of each sensor
//! model, the sample traces and a trace `fo push` wrote, a `fo sim --json` report with and
//! without its plan; every SVG parses as XML and renders to a picture that is not blank. Bad
//! input (a file of none of the kinds, an MCAP log, a flag for another kind, a trace without
//! its fence) gets one line naming the file or flag and exit status 1.

use std::path::{Path, PathBuf};
use std::process::Output;

use resvg::{tiny_skia, usvg};

mod common;

use common::{fo, fo_in, stderr};

/// A fresh directory for one test under the target's temp dir.
fn tmp(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-show-{test}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn ok(out: &Output) {
    assert!(out.status.success(), "{}", stderr(out));
}

/// One line on stderr, exit status 1.
fn one_line_error(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(1), "{}", stderr(out));
    let err = stderr(out);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    err
}

/// Parses the file as XML and renders it: a real share of its pixels is ink.
fn assert_svg(path: &Path) {
    let text = std::fs::read_to_string(path).expect("an SVG file");
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let tree = usvg::Tree::from_str(
        &text,
        &usvg::Options::default(),
        &usvg::Resolvers::default(),
    )
    .expect("usvg reads it");
    let size = tree.size();
    let scale = (1200.0 / size.width().max(size.height())).min(1.0);
    let mut pixmap = tiny_skia::Pixmap::new(
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    )
    .expect("a pixmap");
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    let ink = pixmap
        .pixels()
        .iter()
        .filter(|c| {
            let c = c.demultiply();
            c.alpha() > 0 && (c.red() < 230 || c.green() < 230 || c.blue() < 230)
        })
        .count();
    assert!(
        ink as f64 > 0.002 * f64::from(pixmap.width() * pixmap.height()),
        "{}: blank",
        path.display()
    );
}

#[test]
fn a_part_gives_its_five_figures() {
    let dir = tmp("parts");
    let mut parts: Vec<PathBuf> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("parts"))
            .expect("parts/")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml" || e == "json"))
            .collect();
    parts.sort();
    assert!(parts.len() >= 19);
    for part in &parts {
        let out_dir = dir.join(part.file_stem().expect("a name"));
        let out = fo(&["show", s(part), "-o", s(&out_dir)]);
        ok(&out);
        for name in [
            "part.svg",
            "radius.svg",
            "push.svg",
            "ranges.svg",
            "forces.svg",
        ] {
            let file = out_dir.join(name);
            assert!(
                String::from_utf8_lossy(&out.stdout).contains(&format!("wrote {}", file.display())),
                "{}",
                String::from_utf8_lossy(&out.stdout)
            );
            assert_svg(&file);
        }
    }
    // Without -o, into the current directory; --tolerance sets the intervals.
    let here = tmp("parts-here");
    let hammer = Path::new(env!("CARGO_MANIFEST_DIR")).join("parts/hammer.toml");
    ok(&fo_in(&here, &["show", s(&hammer), "--tolerance", "0.2"]));
    assert!(
        std::fs::read_to_string(here.join("forces.svg"))
            .expect("forces.svg")
            .contains("±20 %")
    );
    let out = fo(&[
        "show",
        "parts/hammer.toml",
        "--tolerance",
        "1.5",
        "-o",
        s(&here),
    ]);
    // Five figures go in a directory, not in one file.
    let svg = here.join("one.svg");
    let to_file = fo(&["show", "parts/hammer.toml", "-o", s(&svg)]);
    assert!(one_line_error(&to_file).contains("-o takes the directory"));
    assert!(!svg.exists());
    // Out of its range: a usage error, exit 2.
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.lines().count() == 1 && err.contains("'1.5' for '--tolerance <TOL>'"),
        "{err}"
    );
}

#[test]
fn a_plan_of_each_sensor_model_draws_as_a_tree() {
    let dir = tmp("plans");
    for sensor in ["none", "direction", "force", "diameter"] {
        let plan = dir.join(format!("hammer-{sensor}.json"));
        ok(&fo(&[
            "plan",
            "parts/hammer.toml",
            "--sensor",
            sensor,
            "-o",
            s(&plan),
        ]));
        let svg = dir.join(format!("hammer-{sensor}.svg"));
        ok(&fo(&["show", s(&plan), "-o", s(&svg)]));
        assert_svg(&svg);
    }
    // Without -o: the plan's name with .svg, in the current directory.
    ok(&fo_in(&dir, &["show", "hammer-force.json"]));
    assert_svg(&dir.join("hammer-force.svg"));
}

#[test]
fn traces_draw_with_their_fence() {
    let dir = tmp("traces");
    for file in ["block-40x20-ccw.csv", "triangle-obtuse-ccw.csv"] {
        let trace = format!("crates/fo-sense/tests/data/{file}");
        let svg = dir.join(file.replace(".csv", ".svg"));
        ok(&fo(&["show", &trace, "--fence-x-mm", "-50", "-o", s(&svg)]));
        assert_svg(&svg);
        // A trace with no sensor line needs the fence.
        let out = fo(&["show", &trace, "-o", s(&svg)]);
        assert!(one_line_error(&out).contains("give --fence-x-mm"));
    }
    // A trace that describes its sensor (fo push --trace) needs no flags.
    let trace = dir.join("push.csv");
    ok(&fo(&[
        "push",
        "parts/block-40x20.toml",
        "--facing-deg",
        "20",
        "--trace",
        s(&trace),
    ]));
    let svg = dir.join("push.svg");
    ok(&fo(&["show", s(&trace), "-o", s(&svg)]));
    assert_svg(&svg);
}

#[test]
fn a_sim_report_draws_with_and_without_its_plan() {
    let dir = tmp("report");
    let plan = dir.join("plan.json");
    ok(&fo(&[
        "plan",
        "parts/hammer.toml",
        "--sensor",
        "force",
        "-o",
        s(&plan),
    ]));
    let out = fo(&[
        "sim",
        "parts/hammer.toml",
        "--plan",
        s(&plan),
        "--trials",
        "4",
        "--json",
    ]);
    ok(&out);
    let report = dir.join("report.json");
    std::fs::write(&report, &out.stdout).expect("write the report");
    let with = dir.join("with.svg");
    ok(&fo(&[
        "show",
        s(&report),
        "--plan",
        s(&plan),
        "-o",
        s(&with),
    ]));
    assert_svg(&with);
    assert!(
        std::fs::read_to_string(&with)
            .expect("svg")
            .contains("Readings per branch against the plan")
    );
    // The report carries its plan: without --plan, the same panel.
    let own = dir.join("own.svg");
    ok(&fo(&["show", s(&report), "-o", s(&own)]));
    assert_svg(&own);
    assert!(
        std::fs::read_to_string(&own)
            .expect("svg")
            .contains("Readings per branch against the plan")
    );
    // A report without its plan draws the readings by push.
    let mut bare: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    bare.as_object_mut().expect("an object").remove("plan");
    let bare_report = dir.join("bare.json");
    std::fs::write(&bare_report, bare.to_string()).expect("write");
    let without = dir.join("without.svg");
    ok(&fo(&["show", s(&bare_report), "-o", s(&without)]));
    assert_svg(&without);
    assert!(
        !std::fs::read_to_string(&without)
            .expect("svg")
            .contains("Readings per branch against the plan")
    );
    // The plan of another part is refused.
    let other = dir.join("other.json");
    ok(&fo(&[
        "plan",
        "parts/l-bracket.toml",
        "--sensor",
        "force",
        "-o",
        s(&other),
    ]));
    let out = fo(&["show", s(&report), "--plan", s(&other), "-o", s(&with)]);
    assert!(one_line_error(&out).contains("the plan is for part \"l-bracket\""));
}

#[test]
fn bad_input_gets_one_line() {
    let dir = tmp("bad");
    let text = dir.join("notes.txt");
    std::fs::write(&text, "just some notes\n").expect("write");
    let err = one_line_error(&fo(&["show", s(&text)]));
    assert!(
        err.contains(s(&text)) && err.contains("none of the files fo show draws"),
        "{err}"
    );
    let json = dir.join("other.json");
    std::fs::write(&json, "{\"format\": \"something-else/1\"}").expect("write");
    assert!(one_line_error(&fo(&["show", s(&json)])).contains("none of the files fo show draws"));
    let mcap = dir.join("log.mcap");
    std::fs::write(&mcap, b"\x89MCAP0\r\n\x01").expect("write");
    let err = one_line_error(&fo(&["show", s(&mcap)]));
    assert!(
        err.contains("cut short before its first complete chunk"),
        "{err}"
    );
    let err = one_line_error(&fo(&["show", "parts/hammer.toml", "--plan", "p.json"]));
    assert!(err.contains("--plan applies to a report"), "{err}");
    let err = one_line_error(&fo(&["show", s(&dir.join("missing.toml"))]));
    assert!(err.contains("missing.toml"), "{err}");
    // A broken part file is reported as a part's error.
    let part = dir.join("broken.toml");
    std::fs::write(&part, "name = \"x\"\nmass_kg = 1\n").expect("write");
    let err = one_line_error(&fo(&["show", s(&part)]));
    assert!(err.contains("broken.toml"), "{err}");
}
