//! Regression: the fence force had a tangential part and dipped every degree of rotation.
//!
//! parry keeps a contact manifold's normal and points until the pair has turned by 1° or a
//! point has drifted by 1e-3 length units, and keeps the normal in the first collider's frame.
//! With the part as the first collider and rapier in metres, the normal turned with the part:
//! on a frictionless fence the force had a tangential part of up to 1.7 % of f_x, and each
//! refresh made the contact force dip by about 8 % for one step. The fence is now the first
//! collider (its normal never turns) and rapier works in millimetres (points refreshed every
//! step).

use fo_geom::Part;
use fo_sim::fo_sense::FtSensor;
use fo_sim::{ConveyorSim, SimConfig};

#[test]
fn fence_force_is_normal_and_smooth_while_the_part_turns() {
    let part = Part::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../parts/block-40x20.toml"
    ))
    .expect("part");
    let config = SimConfig::default().sensor(FtSensor::ideal());
    let mut sim = ConveyorSim::new(&fo_geom::Mechanics::new(&part), &config, 20f64.to_radians())
        .expect("sim");
    let mut single = Vec::new();
    for _ in 0..3000 {
        sim.step().expect("step");
        let f = sim.fence_force_n();
        if f.x > 0.0 {
            assert!(
                f.y.abs() <= 1e-9 * f.x,
                "tangential force {} at t = {}",
                f.y,
                sim.time_s()
            );
        }
        if sim.fence_contacts().len() == 1 {
            single.push(f.x);
        }
    }
    // Vertex contact while turning (the first 20 steps after touching are the impact): the
    // force changes smoothly from step to step.
    assert!(single.len() > 200, "{}", single.len());
    let turning = &single[20..single.len() - 20];
    for w in turning.windows(2) {
        assert!(
            (w[1] - w[0]).abs() < 0.02 * w[0],
            "force jumped {} → {}",
            w[0],
            w[1]
        );
    }
}
