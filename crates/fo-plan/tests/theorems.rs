//! The paper's plan-length theorems (§6) as properties over random polygons, with every plan
//! replayed in the push model.
//!
//! Counting: `length` counts every push, the very first one (from unknown orientation)
//! included, worst case over all branches including the no-step branch of the first push.
//! Theorem 6.1 counts the same way: after the first push n/p classes of states remain possible
//! and each further push removes at least one (Lemma 6.3), so n/p − 1 more pushes reach one
//! class: we assert `length ≤ n/p` exactly. Theorem 6.2: after the first push that rotates at
//! most m states remain and each push removes one, m pushes in all; the no-step branch adds
//! the one extra push of §5.2: we assert `length ≤ m + 1`. Sensorless (DESIGN.md):
//! `length ≤ 2n − 1`.

mod common;

use common::{config, outline, part_mm};
use fo_plan::{Algorithm, Planner, SensorModel, VerifyConfig, verify};
use proptest::prelude::*;

fn check_model(
    part: &fo_geom::Part,
    sensor: SensorModel,
) -> Result<(usize, usize, Planner), TestCaseError> {
    let planner = Planner::new(&fo_geom::Mechanics::new(part), sensor)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let optimal = planner
        .plan(Algorithm::Optimal)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let greedy = planner
        .plan(Algorithm::Greedy)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert!(
        optimal.length <= greedy.length,
        "optimal {} > greedy {}",
        optimal.length,
        greedy.length
    );
    prop_assert!(optimal.length_if_first_push_rotates <= optimal.length);
    for plan in [&optimal, &greedy] {
        let report = verify(plan, &planner, &VerifyConfig { samples: 180 })
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(
            report.ok(),
            "{} plan fails replay: {:?}",
            plan.planner,
            &report.failures[..report.failures.len().min(3)]
        );
        prop_assert!(report.max_pushes <= plan.length);
    }
    Ok((optimal.length, greedy.length, planner))
}

fn run(points: &[[f64; 2]]) -> Result<(), TestCaseError> {
    let Ok(part) = part_mm("random", points, None) else {
        return Ok(()); // an invalid random outline (PartError) is skipped
    };
    let model = fo_geom::PushModel::new(&part);
    let (n, p) = (model.n(), model.period_count());
    let (direction, _, _) = check_model(&part, SensorModel::Direction)?;
    prop_assert!(
        direction <= n / p,
        "direction length {direction} > n/p = {n}/{p}"
    );
    let (none, _, _) = check_model(&part, SensorModel::None)?;
    prop_assert!(none < 2 * n, "sensorless length {none} > 2n − 1 (n = {n})");
    prop_assert!(direction <= none);
    check_model(
        &part,
        SensorModel::with_defaults(fo_plan::SensorKind::Diameter),
    )?;
    if let Ok(force) = SensorModel::force(0.1)
        && fo_geom::LimitSurface::new(&part, &fo_geom::LimitSurfaceConfig::default()).is_ok()
    {
        {
            let (length, _, planner) = check_model(&part, force)?;
            let m = planner.largest_indistinguishable_set();
            prop_assert!(length <= m + 1, "force length {length} > m + 1 = {}", m + 1);
            prop_assert!(length <= direction + 1);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(24, 0x5eed_0001))]
    #[test]
    fn theorems_hold_for_convex_polygons(points in outline(false)) {
        run(&points)?;
    }
}

proptest! {
    #![proptest_config(config(24, 0x5eed_0002))]
    #[test]
    fn theorems_hold_for_star_shaped_polygons(points in outline(true)) {
        run(&points)?;
    }
}
