//! Ideal-force speed (issue target: ≤ 0.5 ms per part with ≤ 12 hull edges): the limit surface
//! built and inverted 2n times for every part in `parts/`, and for the filleted rectangle drawn
//! with 64 and 4096 vertices.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PartSpec, PushModel};

fn library_parts() -> Vec<Part> {
    fo_testkit::part_files()
        .iter()
        .filter_map(|p| Part::from_path(p).ok())
        .collect()
}

/// A 40 × 20 mm rectangle with 5 mm fillets drawn with `vertices` vertices (a multiple of 4).
fn filleted(vertices: usize) -> Part {
    Part::new(PartSpec {
        name: format!("filleted-{vertices}"),
        outline_m: fo_testkit::filleted_rectangle_outline(vertices),
        center_of_mass_m: None,
        mass_kg: 0.2,
        friction: 0.37,
    })
    .expect("a valid filleted rectangle")
}

fn ideal_forces(part: &Part, model: &PushModel) -> usize {
    LimitSurface::new(part, &LimitSurfaceConfig::default())
        .and_then(|s| s.ideal_forces(model))
        .map_or(0, |f| f.len())
}

fn bench_ideal_forces(c: &mut Criterion) {
    let mut group = c.benchmark_group("ideal-forces");
    group
        .sample_size(50)
        .measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(200));
    let mut parts = library_parts();
    parts.extend([filleted(64), filleted(4096)]);
    for part in parts {
        let model = PushModel::new(&part);
        let name = format!("{}/hull{}/n{}", part.name(), part.hull().len(), model.n());
        group.bench_function(name, |b| b.iter(|| ideal_forces(&part, &model)));
    }
    group.finish();
}

criterion_group!(benches, bench_ideal_forces);
criterion_main!(benches);
