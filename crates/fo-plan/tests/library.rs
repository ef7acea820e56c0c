//! Optimal plans of every part in `parts/` with every sensor model, replayed in the push model,
//! and what the sensor models promise of each other: readings only shorten plans.

mod common;

use common::library;
use fo_plan::{Algorithm, Planner, SensorKind, SensorModel, VerifyConfig, verify};

#[test]
fn every_library_plan_replays_and_readings_only_shorten_it() {
    let parts = library();
    assert!(parts.len() >= 19, "{} parts", parts.len());
    for part in &parts {
        let mut lengths = Vec::new();
        for kind in SensorKind::ALL {
            let planner = Planner::new(
                &fo_geom::Mechanics::new(part),
                SensorModel::with_defaults(kind),
            )
            .unwrap_or_else(|e| panic!("{} {kind}: {e}", part.name()));
            let plan = planner
                .plan(Algorithm::Optimal)
                .unwrap_or_else(|e| panic!("{} {kind}: {e}", part.name()));
            let report = verify(&plan, &planner, &VerifyConfig { samples: 90 })
                .unwrap_or_else(|e| panic!("{} {kind}: {e}", part.name()));
            assert!(
                report.ok() && report.max_pushes <= plan.length,
                "{} {kind}: {:?}",
                part.name(),
                &report.failures[..report.failures.len().min(3)]
            );
            lengths.push((kind, plan.length));
        }
        let length = |k: SensorKind| lengths.iter().find(|(x, _)| *x == k).map(|&(_, l)| l);
        let none = length(SensorKind::None);
        // A blind plan orients the part under any sensor (every branch lies inside the blind
        // image), and force readings include the direction.
        for k in [
            SensorKind::Direction,
            SensorKind::Force,
            SensorKind::Diameter,
        ] {
            assert!(length(k) <= none, "{}: {lengths:?}", part.name());
        }
        assert!(
            length(SensorKind::Force) <= length(SensorKind::Direction),
            "{}: {lengths:?}",
            part.name()
        );
    }
}
