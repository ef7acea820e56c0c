//! The 40 × 20 mm block of `parts/block-40x20.toml` pushed from 30° and from 20° turns onto the
//! edges the push model predicts, in opposite directions.

use fo_geom::{Part, PushModel, Rotation};
use fo_sim::{Pusher, SimConfig};

fn block() -> Part {
    Part::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../parts/block-40x20.toml"
    ))
    .expect("block part")
}

#[test]
fn thirty_and_twenty_degrees_turn_opposite_ways_onto_the_predicted_edges() {
    let part = block();
    let pusher =
        Pusher::new(&fo_geom::Mechanics::new(&part), &SimConfig::default()).expect("pusher");
    let model = PushModel::new(&part);
    // Closed form: the corner directions of a 40 × 20 rectangle are at ±atan(10/20) = ±26.57°
    // from the long-side normal ψ = 0; 20° lies inside state 0's basin (CCW back to 0°), 30° in
    // the basin of the short side's normal ψ = 90° (CW on to 90°).
    let from_30 = pusher.push(30f64.to_radians()).expect("push from 30°");
    let from_20 = pusher.push(20f64.to_radians()).expect("push from 20°");
    assert!((model.states()[from_30.final_state].psi_rad.to_degrees() - 90.0).abs() < 1e-9);
    assert!(
        model.states()[from_20.final_state]
            .psi_rad
            .to_degrees()
            .abs()
            < 1e-9
    );
    assert_eq!(from_30.direction_true, Some(Rotation::Cw));
    assert_eq!(from_20.direction_true, Some(Rotation::Ccw));
    assert_eq!(from_30.direction_sensed, Some(Rotation::Cw));
    assert_eq!(from_20.direction_sensed, Some(Rotation::Ccw));
    // The body really turned by the angle to the edge: 60° CW and 20° CCW (within the flat
    // tolerance).
    assert!(
        (from_30.rotation_rad.to_degrees() + 60.0).abs() < 0.5,
        "{}",
        from_30.rotation_rad.to_degrees()
    );
    assert!(
        (from_20.rotation_rad.to_degrees() - 20.0).abs() < 0.5,
        "{}",
        from_20.rotation_rad.to_degrees()
    );
}
