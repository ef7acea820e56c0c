//! Every part in `parts/`: simulated pushes from facing angles over the circle agree with the
//! push model (final state, direction), fo-sense reads the true direction from the simulated
//! wrench stream, the force just before landing is the limit surface's ideal force within 5 %
//! and the force after landing is μ·m·g within 1 %.

mod common;

use common::library;
use fo_sim::check::DEFAULT_MARGIN_RAD;
use fo_sim::{Pusher, SimConfig, check_angles, run_check};

/// Facing angles per part: enough to visit both directions of most states, few enough that all
/// parts run in well under a minute in release on two cores.
const ANGLES: usize = 24;

#[test]
fn every_part_agrees_with_the_push_model() {
    let parts = library();
    assert!(
        parts.len() >= 5,
        "expected the parts library, found {} parts",
        parts.len()
    );
    let mut failures = Vec::new();
    for part in &parts {
        let pusher =
            Pusher::with_matched_sensor(&fo_geom::Mechanics::new(part), &SimConfig::default())
                .expect("pusher");
        let angles = check_angles(pusher.model(), ANGLES, DEFAULT_MARGIN_RAD);
        let report = run_check(&pusher, &angles);
        for row in &report.rows {
            let phi = row.facing_rad.to_degrees();
            let r = match &row.result {
                Ok(r) => r,
                Err(e) => {
                    failures.push(format!("{}: {phi:.2}°: {e}", part.name()));
                    continue;
                }
            };
            let mut why = Vec::new();
            if !r.state_agrees() {
                why.push(format!(
                    "state {} (model {})",
                    r.final_state, r.expected.state
                ));
            }
            if !r.direction_agrees() {
                why.push(format!(
                    "direction {:?} (model {:?})",
                    r.direction_true, r.expected.direction
                ));
            }
            if !r.sensed_agrees() {
                why.push(format!(
                    "sensed {:?} vs true {:?}",
                    r.direction_sensed, r.direction_true
                ));
            }
            let after = r.force_after_n / r.sliding_friction_n;
            if (after - 1.0).abs() > 0.01 {
                why.push(format!("force after landing {after:.4} μmg"));
            }
            match r.force_ratio() {
                Some(q) if (q - 1.0).abs() <= 0.05 => {}
                other => why.push(format!("force before step / ideal = {other:?}")),
            }
            if !why.is_empty() {
                failures.push(format!("{}: {phi:.2}°: {}", part.name(), why.join(", ")));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} disagreements:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
