//! Loading parts of many vertices: validation (the sweep line, the hull) and the ideal forces
//! (the limit surface's closed forms, summed over every loaded edge), for outlines of 100 000
//! vertices that the former quadratic checks took minutes over.
#![allow(missing_docs)] // criterion's macros generate undocumented items

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use fo_geom::{Mechanics, Part, PartSpec};
use nalgebra::Point2;

const N: usize = 100_000;

fn spec(name: &str, outline_m: Vec<Point2<f64>>) -> PartSpec {
    PartSpec {
        name: name.into(),
        outline_m,
        center_of_mass_m: None,
        mass_kg: 0.2,
        friction: 0.4,
    }
}

/// A 60 mm plate under a zigzag top between 19 and 20 mm.
fn zigzag() -> Vec<Point2<f64>> {
    let k = N - 2;
    let mut p = vec![Point2::new(0.0, 0.0), Point2::new(0.06, 0.0)];
    p.extend((0..k).map(|i| {
        let x = 0.06 - 0.06 * i as f64 / (k - 1) as f64;
        Point2::new(x, if i % 2 == 0 { 0.02 } else { 0.019 })
    }));
    p
}

/// A circle of 20 mm radius: refused for its stable states.
fn circle() -> Vec<Point2<f64>> {
    (0..N)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / N as f64;
            Point2::new(0.02 * t.cos(), 0.02 * t.sin())
        })
        .collect()
}

fn outlines(c: &mut Criterion) {
    let mut group = c.benchmark_group("outline of 100 000 vertices");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for (name, outline) in [
        ("zigzag", zigzag()),
        ("slanted comb", fo_testkit::slanted_comb(N / 2)),
    ] {
        group.bench_function(format!("{name}: validate"), |b| {
            b.iter(|| Part::new(spec(name, black_box(outline.clone()))).expect("valid"));
        });
        let part = Part::new(spec(name, outline.clone())).expect("valid");
        group.bench_function(format!("{name}: ideal forces"), |b| {
            b.iter(|| {
                let m = Mechanics::new(black_box(&part));
                m.ideal_forces().map(<[_]>::len).expect("forces")
            });
        });
    }
    let disc = circle();
    group.bench_function("circle: refused", |b| {
        b.iter(|| Part::new(spec("disc", black_box(disc.clone()))).is_err());
    });
    group.finish();
}

criterion_group!(benches, outlines);
criterion_main!(benches);
