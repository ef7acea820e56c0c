//! The committed sample traces (`tests/data/`, written by `examples/synthetic_trace.rs`) read
//! back and observed as the push model of their parts says they must be.

use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PushModel, Rotation};
use fo_sense::{FtSensor, SenseConfig, observe, trace};

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn part(name: &str) -> Part {
    let part = Part::from_path(format!(
        "{}/../../parts/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // The traces were made with 2 kg added (paper §8.1).
    let mut spec = part.to_spec();
    spec.mass_kg += 2.0;
    Part::new(spec).unwrap()
}

/// Checks one fixture: facing at first contact (deg) as in the example's command line.
fn check(file: &str, part_name: &str, facing_deg: f64, steps: usize) {
    let samples = trace::read_csv_path(data(file)).unwrap();
    let rate = trace::estimate_rate_hz(&samples).unwrap();
    assert!((rate - 1000.0).abs() < 10.0, "{rate}");
    let config = SenseConfig::for_sensor(
        FtSensor::default()
            .with_fence_sensor_x_m(-0.05)
            .with_sample_rate_hz(rate),
    );
    let obs = observe(&samples, &config).unwrap();

    let part = part(part_name);
    let model = PushModel::new(&part);
    let out = model.push(facing_deg.to_radians()).unwrap();
    let want: Rotation = out.direction.unwrap();
    assert_eq!(obs.direction, Some(want), "{obs:?}");
    assert_eq!(obs.steps.len(), steps, "{obs:?}");
    assert!(obs.anomalies.is_empty(), "{obs:?}");
    let surface = LimitSurface::new(&part, &LimitSurfaceConfig::default()).unwrap();
    let ideal =
        surface.ideal_forces(&model).unwrap()[out.state].for_direction(out.direction.unwrap());
    let before = obs.force_before_step_n.unwrap();
    // 2 % plus the noise level (0.02 N noise, 0.04 N counts, 0.01 N bias on f_x) and 1 % for
    // the coarser limit surface the trace was made with.
    assert!(
        (before - ideal).abs() < 0.03 * ideal + 0.05,
        "{before} vs {ideal}"
    );
    let after = obs.force_after_n.unwrap();
    let mu_mg = part.sliding_friction_n();
    assert!(
        (after - mu_mg).abs() < 0.02 * mu_mg + 0.05,
        "{after} vs {mu_mg}"
    );
}

#[test]
fn block_trace_lands_ccw_on_its_long_side() {
    check("block-40x20-ccw.csv", "block-40x20", 20.0, 1);
}

#[test]
fn obtuse_triangle_trace_rolls_over_its_unstable_edge_first() {
    check("triangle-obtuse-ccw.csv", "triangle-obtuse", 170.0, 2);
}
