//! Every figure of every shipped part, a plan of each sensor model, the sample traces and a
//! small report: each parses as XML and renders (resvg) to a picture that is not blank; the
//! part drawing puts its outline's vertices and its centre-of-mass marker where the figure's
//! own millimetre-to-pixel mapping (its data attributes) says; plan trees have no crossing
//! edges and one box per node.

use std::path::{Path, PathBuf};

use fo_geom::{Mechanics, Part};
use fo_plan::{Algorithm, Planner, SensorKind, SensorModel};
use fo_sense::{FtSensor, NoiseModel, SenseConfig};
use resvg::{tiny_skia, usvg};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped_parts() -> Vec<Part> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(repo().join("parts"))
        .expect("parts/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml" || e == "json"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 19, "{paths:?}");
    paths
        .iter()
        .map(|p| Part::from_path(p).expect("a shipped part loads"))
        .collect()
}

/// The document's root element, after checking the text is well-formed XML.
fn parse(svg: &str) -> roxmltree::Document<'_> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc
}

/// The picture, scaled down to at most 1600 px on its longer side.
fn render(svg: &str) -> (tiny_skia::Pixmap, f32) {
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default(), &usvg::Resolvers::default())
        .expect("usvg reads it");
    let size = tree.size();
    let scale = (1600.0 / size.width().max(size.height())).min(1.0);
    let (w, h) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(w, h).expect("a pixmap");
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    (pixmap, scale)
}

/// Luma of the pixel at (x, y) (0–255; transparent counts as white).
fn luma(p: &tiny_skia::Pixmap, x: i64, y: i64) -> f64 {
    if x < 0 || y < 0 || x >= i64::from(p.width()) || y >= i64::from(p.height()) {
        return 255.0;
    }
    let c = p.pixel(x as u32, y as u32).expect("inside").demultiply();
    if c.alpha() == 0 {
        return 255.0;
    }
    0.299 * f64::from(c.red()) + 0.587 * f64::from(c.green()) + 0.114 * f64::from(c.blue())
}

/// Whether any pixel within one of (x, y) is ink: darker than the part's fill colours.
fn inked(p: &tiny_skia::Pixmap, x: f64, y: f64) -> bool {
    let (cx, cy) = (x.round() as i64, y.round() as i64);
    (-1..=1).any(|dx| (-1..=1).any(|dy| luma(p, cx + dx, cy + dy) < 200.0))
}

/// Checks the picture is not blank: a real share of its pixels is ink.
fn assert_not_blank(svg: &str, what: &str) {
    parse(svg);
    let (p, _) = render(svg);
    let total = f64::from(p.width()) * f64::from(p.height());
    let ink = p
        .pixels()
        .iter()
        .filter(|c| {
            let c = c.demultiply();
            c.alpha() > 0 && (c.red() < 230 || c.green() < 230 || c.blue() < 230)
        })
        .count() as f64;
    assert!(
        ink > 0.002 * total,
        "{what}: only {ink} of {total} pixels inked"
    );
}

fn attr_f64(node: roxmltree::Node<'_, '_>, name: &str) -> f64 {
    node.attribute(name)
        .unwrap_or_else(|| panic!("attribute {name}"))
        .parse()
        .expect("a number")
}

#[test]
fn every_figure_of_every_shipped_part_draws() {
    for part in shipped_parts() {
        let m = Mechanics::new(&part);
        let model = m.push_model();
        let figures = [
            ("part", fo_show::part::part_svg(&m)),
            ("radius", fo_show::radius::radius_svg(model, part.name())),
            ("push", fo_show::push::push_svg(model, part.name())),
            ("ranges", fo_show::ranges::ranges_svg(&m)),
            ("forces", fo_show::forces::forces_svg(&m, 0.4)),
        ];
        for (name, svg) in figures {
            let svg = svg.unwrap_or_else(|e| panic!("{}: {name}: {e}", part.name()));
            assert!(
                svg.contains(part.name()),
                "{}: {name} has no title",
                part.name()
            );
            assert_not_blank(&svg, &format!("{} {name}", part.name()));
        }
    }
}

#[test]
fn the_part_drawing_puts_vertices_and_centre_of_mass_where_its_mapping_says() {
    for part in shipped_parts() {
        let svg = fo_show::part::part_svg(&Mechanics::new(&part)).expect("part.svg");
        let doc = parse(&svg);
        let root = doc.root_element();
        // The figure's own statement of its mapping: x = ox + s·x_mm, y = oy − s·y_mm.
        let s = attr_f64(root, "data-px-per-mm");
        let origin: Vec<f64> = root
            .attribute("data-origin-px")
            .expect("data-origin-px")
            .split_whitespace()
            .map(|v| v.parse().expect("a number"))
            .collect();
        let to_px =
            |p: nalgebra::Point2<f64>| (origin[0] + s * p.x * 1e3, origin[1] - s * p.y * 1e3);
        let (pixmap, scale) = render(&svg);
        assert_eq!(scale, 1.0);
        for v in part.outline() {
            let (x, y) = to_px(*v);
            assert!(
                inked(&pixmap, x, y),
                "{}: vertex {v} at ({x:.1}, {y:.1}) px is not inked",
                part.name()
            );
        }
        let com = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("center-of-mass"))
            .expect("a centre-of-mass marker");
        let (x, y) = to_px(part.center_of_mass());
        assert!((attr_f64(com, "cx") - x).abs() < 0.01 && (attr_f64(com, "cy") - y).abs() < 0.01);
        // The marker's cross is black at its centre.
        assert!(
            luma(&pixmap, x.round() as i64, y.round() as i64) < 100.0,
            "{}",
            part.name()
        );
        // The mapping is no catch-all: the picture's corners are background.
        assert!(!inked(&pixmap, 2.0, 2.0) && !inked(&pixmap, f64::from(pixmap.width()) - 3.0, 2.0));
    }
}

/// Whether segments ab and cd cross at a point inside both (touching ends do not count).
fn cross(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let orient = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
        (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    let eps = 1e-6;
    ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps))
        && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))
}

#[test]
fn plan_trees_of_every_sensor_model_have_one_box_per_node_and_no_crossing_edges() {
    let parts = shipped_parts();
    for name in [
        "hammer",
        "l-bracket",
        "t-bar",
        "trapezoid",
        "wedge-chamfered",
    ] {
        let part = parts.iter().find(|p| p.name() == name).expect(name);
        let m = Mechanics::new(part);
        for kind in SensorKind::ALL {
            let planner = Planner::new(&m, SensorModel::with_defaults(kind)).expect("planner");
            let plan = planner.plan(Algorithm::Optimal).expect("a plan");
            let svg = fo_show::tree::plan_svg(&plan).expect("plan.svg");
            assert_not_blank(&svg, &format!("{name} {kind} plan"));
            let doc = parse(&svg);
            let boxes = doc
                .descendants()
                .filter(|n| matches!(n.attribute("class"), Some("push" | "done")))
                .count();
            assert_eq!(boxes, plan.root.size(), "{name} {kind}");
            let edges: Vec<((f64, f64), (f64, f64))> = doc
                .descendants()
                .filter(|n| n.attribute("class") == Some("edge"))
                .map(|n| {
                    (
                        (attr_f64(n, "x1"), attr_f64(n, "y1")),
                        (attr_f64(n, "x2"), attr_f64(n, "y2")),
                    )
                })
                .collect();
            assert_eq!(edges.len(), plan.root.size() - 1, "{name} {kind}");
            for (i, e) in edges.iter().enumerate() {
                for f in &edges[i + 1..] {
                    assert!(
                        !cross(e.0, e.1, f.0, f.1),
                        "{name} {kind}: edges {e:?} and {f:?} cross"
                    );
                }
            }
        }
    }
}

#[test]
fn the_sample_traces_draw_with_their_steps_and_force_window() {
    for file in ["block-40x20-ccw.csv", "triangle-obtuse-ccw.csv"] {
        let path = repo().join("crates/fo-sense/tests/data").join(file);
        let trace = fo_sense::trace::read_trace_path(&path).expect("a trace");
        let sensor = FtSensor::default()
            .with_fence_sensor_x_m(-0.05)
            .with_sample_rate_hz(
                fo_sense::trace::estimate_rate_hz(&trace.samples).expect("a rate"),
            );
        let config = SenseConfig {
            noise_model: NoiseModel::Stream,
            ..SenseConfig::for_sensor(sensor)
        };
        let svg = fo_show::trace::trace_svg(&trace.samples, &config, file).expect("trace.svg");
        assert_not_blank(&svg, file);
        assert!(
            svg.contains("window of the force before the step"),
            "{file}"
        );
        assert!(svg.contains("force before the final step"), "{file}");
    }
    let config = SenseConfig::default();
    assert!(matches!(
        fo_show::trace::trace_svg(&[], &config, "empty"),
        Err(fo_show::ShowError::EmptyTrace { .. })
    ));
}

/// A two-trial report of the block's direction plan, as `fo sim --json` writes it (fields the
/// figure does not read left out).
const REPORT: &str = r#"{
  "format": "fo-sim-report/1", "part": "block-40x20", "sensor": "direction", "plan_length": 2,
  "trials": 2, "seed": 1, "cell": {"name": "ideal"}, "successes": 1, "recovered": 0,
  "failures": {"wrong_final_state": 1},
  "runs": [
    {"trial": 0, "outcome": "success", "pushes": [
      {"reading": {"direction": "cw", "force_n": null, "width_mm": null}, "branch": 0},
      {"reading": {"direction": "ccw", "force_n": null, "width_mm": null}, "branch": 1}]},
    {"trial": 1, "outcome": "wrong_final_state", "pushes": [
      {"reading": {"direction": "ccw", "force_n": null, "width_mm": null}, "branch": 1}]}
  ]
}"#;

#[test]
fn a_report_draws_and_a_wrong_format_or_plan_is_refused() {
    let report = fo_show::SimReport::from_json(REPORT).expect("a report");
    assert_eq!(report.runs.len(), 2);
    let svg = fo_show::report::report_svg(&report, None).expect("report.svg");
    assert_not_blank(&svg, "report");
    assert!(svg.contains("wrong_final_state"));
    let other = REPORT.replace("fo-sim-report/1", "fo-sim-report/9");
    assert!(matches!(
        fo_show::SimReport::from_json(&other),
        Err(fo_show::ShowError::UnsupportedReportFormat { .. })
    ));
    assert!(matches!(
        fo_show::SimReport::from_json("[1, 2]"),
        Err(fo_show::ShowError::BadReport { .. })
    ));
    // The hammer's plan is not the block's.
    let parts = shipped_parts();
    let hammer = parts.iter().find(|p| p.name() == "hammer").expect("hammer");
    let plan = Planner::new(&Mechanics::new(hammer), SensorModel::Direction)
        .expect("planner")
        .plan(Algorithm::Optimal)
        .expect("plan");
    assert!(matches!(
        fo_show::report::report_svg(&report, Some(&plan)),
        Err(fo_show::ShowError::PlanNotOfReport { .. })
    ));
}

#[test]
fn a_tolerance_outside_zero_to_one_is_refused() {
    let part = &shipped_parts()[0];
    for t in [0.0, 1.0, -0.1, f64::NAN] {
        assert!(matches!(
            fo_show::forces::forces_svg(&Mechanics::new(part), t),
            Err(fo_show::ShowError::BadTolerance { .. })
        ));
    }
}
