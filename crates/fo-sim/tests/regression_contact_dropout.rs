//! Regression: fo-sense reported lost contacts in simulated pushes.
//!
//! Now and then rapier's solver leaves a resting contact without impulse for one step and makes
//! it up in the next (zero force, then twice the force). With the sensor sampling once per
//! physics step that read as a contact lost for 2 ms. The simulated sensor now low-pass filters
//! (a 2 ms moving average, as a real sensor's filter does), which keeps the mean force and hides
//! the single-step dropout.

use fo_geom::Part;
use fo_sim::{Pusher, SimConfig};

#[test]
fn pushes_show_no_sensing_anomalies() {
    for (name, facing_deg) in [
        ("block-40x20", 20.0),
        ("block-40x20", 300.0),
        ("square-25", 33.0),
        ("hammer", 100.0),
    ] {
        let path = format!("{}/../../parts/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let part = Part::from_path(&path).expect("part");
        let pusher =
            Pusher::with_matched_sensor(&fo_geom::Mechanics::new(&part), &SimConfig::default())
                .expect("pusher");
        let report = pusher.push(f64::to_radians(facing_deg)).expect("push");
        // A rebound after the landing (the part rocking back a little onto its last vertex)
        // is physics, not a sensing fault: it is reported, and is not a second landing.
        let rebounds = report
            .observation
            .anomalies
            .iter()
            .filter(|a| matches!(a, fo_sense::Anomaly::Rebound { .. }))
            .count();
        assert_eq!(
            rebounds,
            report.observation.anomalies.len(),
            "{name} from {facing_deg}°: {:?}",
            report.observation.anomalies
        );
        assert_eq!(
            report.observation.steps.len() - rebounds,
            1,
            "{name} from {facing_deg}°: {:?}",
            report.observation.steps
        );
        assert_eq!(report.observation.direction, report.direction_true);
    }
}
