//! Speed of one simulated push (rapier step, belt friction over the support patches, sensor,
//! fo-sense observation), for parts of up to 12 vertices; the target is under 50 ms for about
//! 5 s simulated (at least 100 times faster than real time). Also the belt-friction sum alone.
#![allow(missing_docs)] // criterion's macros generate undocumented items

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use fo_geom::Part;
use fo_sim::{ConveyorSim, Pusher, SimConfig};
use nalgebra::Vector2;

fn part(name: &str) -> Part {
    Part::from_path(format!(
        "{}/../../parts/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("part")
}

/// (part, facing angle in degrees): a short push, and pushes of about 4 and 7.5 s simulated.
const CASES: [(&str, f64); 3] = [
    ("block-40x20", 30.0),
    ("wedge-chamfered", 170.0),
    ("hammer", 40.0),
];

fn pushes(c: &mut Criterion) {
    let mut group = c.benchmark_group("push");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    for (name, facing_deg) in CASES {
        let part = part(name);
        let pusher =
            Pusher::with_matched_sensor(&fo_geom::Mechanics::new(&part), &SimConfig::default())
                .expect("pusher");
        let report = pusher.push(facing_deg.to_radians()).expect("push");
        eprintln!(
            "{name} from {facing_deg}°: {} vertices, {:.3} s simulated, {} steps, {} patches",
            part.outline().len(),
            report.sim_time_s,
            report.steps,
            report.patch_count
        );
        group.bench_function(format!("{name}@{facing_deg}deg"), |b| {
            b.iter(|| {
                pusher
                    .push(black_box(facing_deg.to_radians()))
                    .expect("push")
            });
        });
    }
    group.finish();
}

fn steps(c: &mut Criterion) {
    // One physics step of a part lying against the fence (contact active every step).
    let part = part("block-40x20");
    let mut sim =
        ConveyorSim::new(&fo_geom::Mechanics::new(&part), &SimConfig::default(), 0.0).expect("sim");
    for _ in 0..2000 {
        sim.step().expect("step");
    }
    c.bench_function("step/block-40x20-resting", |b| {
        b.iter(|| sim.step().expect("step"))
    });
    let patches =
        fo_geom::pressure::support_patches(&part, fo_sim::conveyor::patch_count(&part, 0.004))
            .expect("patches");
    let friction =
        fo_sim::friction::BeltFriction::new(&patches, part.center_of_mass(), part.friction(), 1e-3);
    eprintln!("belt friction: {} patches", friction.patch_count());
    c.bench_function("friction/block-40x20", |b| {
        b.iter(|| {
            friction.wrench(
                black_box(0.3),
                Vector2::new(0.001, 0.002),
                0.5,
                Vector2::new(0.015, 0.0),
            )
        });
    });
}

criterion_group!(benches, pushes, steps);
criterion_main!(benches);
