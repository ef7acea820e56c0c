//! Planner speed (issue targets): optimal plans for every part in `parts/` and sensor model
//! (push model and ideal forces prebuilt, < 50 ms each), the optimal direction-only plan of a
//! 40-sided irregular part (< 1 s), the greedy plan of a 64-state part (< 10 ms); and the
//! optimal plans of the many-state parts with minimum margins; the diameter plans of many-state
//! parts (< 1 s).
#![allow(missing_docs)] // criterion_group! generates an undocumented function

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::{Duration, Instant};

use criterion::{BatchSize, Bencher, Criterion, criterion_group, criterion_main};
use fo_geom::{Mechanics, Part};
use fo_plan::{Algorithm, Budget, Planner, SensorKind, SensorModel};

fn planner(part: &Part, sensor: SensorModel) -> Option<Planner> {
    Planner::new(&Mechanics::new(part), sensor).ok()
}

fn library_parts() -> Vec<Part> {
    fo_testkit::part_files()
        .iter()
        .filter_map(|p| Part::from_path(p).ok())
        .collect()
}

fn bench_library(c: &mut Criterion) {
    let mut group = c.benchmark_group("optimal-library");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(200));
    for part in library_parts() {
        for kind in SensorKind::ALL {
            let Some(p) = planner(&part, SensorModel::with_defaults(kind)) else {
                continue;
            };
            // One trial run first (on a copy, see `cold`): searches that take seconds are
            // reported, not sampled.
            let t = Instant::now();
            let ok = p
                .clone()
                .plan(Algorithm::Optimal)
                .is_ok_and(|plan| plan.optimal);
            let once = t.elapsed();
            if !ok || once > Duration::from_millis(500) {
                eprintln!(
                    "optimal-library/{}/{kind}: single run {:.1} ms{}",
                    part.name(),
                    once.as_secs_f64() * 1e3,
                    if ok {
                        ""
                    } else {
                        " (optimum not proven within the budget)"
                    }
                );
                continue;
            }
            group.bench_function(format!("{}/{kind}", part.name()), |b| {
                cold(b, &p, Algorithm::Optimal)
            });
        }
    }
    group.finish();
}

/// Times `planner.plan(algorithm)` on a fresh copy of `planner` each iteration (the copy is
/// not timed), so that tables a planner builds on first use and keeps (the blind collapse
/// distances of its arcs) are paid for in every sample, as in one `fo plan` run.
fn cold(b: &mut Bencher<'_>, planner: &Planner, algorithm: Algorithm) {
    b.iter_batched(
        || planner.clone(),
        |p| p.plan(algorithm),
        BatchSize::SmallInput,
    );
}

fn bench_large(c: &mut Criterion) {
    let mut group = c.benchmark_group("large");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(200));
    let forty = common::irregular_40();
    if let Some(p) = planner(&forty, SensorModel::Direction) {
        group.bench_function(
            format!("irregular-40 (n = {})/optimal direction", p.n()),
            |b| cold(b, &p, Algorithm::Optimal),
        );
    }
    let sixty_four = common::sixty_four();
    for kind in [SensorKind::Direction, SensorKind::Force] {
        if let Some(p) = planner(&sixty_four, SensorModel::with_defaults(kind)) {
            group.bench_function(format!("sixty-four (n = {})/greedy {kind}", p.n()), |b| {
                cold(b, &p, Algorithm::Greedy)
            });
        }
    }
    group.finish();
}

/// The parts whose plans a minimum margin changes (rough discs: stable angles a few degrees
/// apart), at the ideal cell's margin (0.2°) and at 0.5°, every model.
fn bench_margins(c: &mut Criterion) {
    let mut group = c.benchmark_group("optimal-margin");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(200));
    for part in library_parts()
        .into_iter()
        .filter(|p| p.name().starts_with("rough-disc"))
    {
        for margin_deg in [0.2f64, 0.5] {
            for kind in SensorKind::ALL {
                let Some(p) = planner(&part, SensorModel::with_defaults(kind))
                    .and_then(|p| p.with_min_margin_rad(margin_deg.to_radians()).ok())
                else {
                    continue;
                };
                group.bench_function(format!("{}/{kind} ±{margin_deg}°", part.name()), |b| {
                    cold(b, &p, Algorithm::Optimal)
                });
            }
        }
    }
    group.finish();
}

/// Diameter plans of many states (issue target: exact and under 1 s): the irregular polygons
/// of `tests/common` and the rough discs at ±0.2, 0.3 and 0.5 mm, with their direction and
/// force plans (which must stay near 0.1 s). The planners may search for 120 s, so that a
/// plan slower to prove than the default 10 s is still measured to its proof; one not proven
/// even then is reported from one run, not sampled.
fn bench_diameter(c: &mut Criterion) {
    let mut group = c.benchmark_group("diameter-many-states");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(200));
    let discs = library_parts()
        .into_iter()
        .filter(|p| p.name().starts_with("rough-disc"));
    let parts: Vec<Part> = common::IRREGULAR
        .iter()
        .map(|name| common::irregular(name))
        .chain(discs)
        .collect();
    for part in &parts {
        let mut sensors = vec![
            ("direction".to_owned(), SensorModel::Direction),
            (
                "force".to_owned(),
                SensorModel::with_defaults(SensorKind::Force),
            ),
        ];
        for delta_mm in [0.2, 0.3, 0.5] {
            if let Ok(s) = SensorModel::diameter(delta_mm * 1e-3) {
                sensors.push((format!("diameter ±{delta_mm} mm"), s));
            }
        }
        for (label, sensor) in sensors {
            let Some(p) =
                planner(part, sensor).and_then(|p| p.with_budget(Budget::seconds(120.0)).ok())
            else {
                continue;
            };
            let t = Instant::now();
            let plan = p.clone().plan(Algorithm::Optimal);
            let once = t.elapsed();
            let name = format!("{} (n = {})/{label}", part.name(), p.n());
            match plan {
                Ok(plan) if plan.optimal => {
                    group.bench_function(name, |b| cold(b, &p, Algorithm::Optimal));
                }
                Ok(plan) => eprintln!(
                    "diameter-many-states/{name}: {} pushes, optimum ≥ {} not proven in {:.1} s",
                    plan.length,
                    plan.lower_bound,
                    once.as_secs_f64()
                ),
                Err(e) => eprintln!("diameter-many-states/{name}: {e}"),
            }
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    bench_large,
    bench_library,
    bench_margins,
    bench_diameter
);
criterion_main!(benches);
