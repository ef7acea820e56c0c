//! Speed of closed-loop trials: 20 trials of the l-bracket's 3-push direction plan in the ideal
//! and the paper cell, run in parallel as `fo sim` runs them. The target is 1000 trials of a
//! 3-push plan in under 60 s on 2 cores (BENCHMARKS.md gives the time per trial and per push).
#![allow(missing_docs)] // criterion's macros generate undocumented items

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use fo_geom::{Mechanics, Part};
use fo_plan::{Algorithm, Planner, SensorModel};
use fo_sim::{CellConfig, CellPreset, TrialConfig, run_trials};

fn trials(c: &mut Criterion) {
    let part = Part::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../parts/l-bracket.toml"
    ))
    .expect("part");
    let mut group = c.benchmark_group("trials");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for preset in [CellPreset::Ideal, CellPreset::Paper] {
        let cell = CellConfig::preset(preset);
        let loaded = cell.loaded_part(&part).expect("loaded part");
        let mechanics = Mechanics::new(&loaded);
        let planner = Planner::new(&mechanics, SensorModel::Direction).expect("planner");
        let plan = planner.plan(Algorithm::Optimal).expect("plan");
        assert_eq!(plan.length, 3);
        let config = TrialConfig {
            trials: 20,
            ..TrialConfig::default()
        };
        let report =
            run_trials(&mechanics, &plan, &planner, &cell, &config, &|| {}).expect("trials");
        let pushes: usize = report.runs.iter().map(|r| r.pushes.len()).sum();
        eprintln!("l-bracket direction, {preset} cell: 20 trials, {pushes} pushes");
        group.bench_function(format!("l-bracket-direction-{preset}-20"), |b| {
            b.iter(|| run_trials(&mechanics, &plan, &planner, &cell, &config, &|| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, trials);
criterion_main!(benches);
