//! Calibration of force intervals from recorded pushes: the intervals hold fresh readings
//! drawn as the recorded ones were, the final state is identified from the landing jump (or
//! said unfit), an outlier is left out, and plans with the intervals replay right and record
//! them.

mod common;

use fo_geom::{Mechanics, Rotation};
use fo_plan::{
    Algorithm, CalibrationConfig, Planner, RecordedPush, SensorModel, Unfit, VerifyConfig,
    calibrate, verify,
};

/// A small linear congruential generator: uniform numbers in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Readings of `per` pushes for each state and direction a push can reach: the ideal force
/// scaled by a friction drawn uniformly in ±`spread` (the paper cell's belt), the landing jump
/// of the model ±10 %, with or without the state said.
fn readings(
    mechanics: &Mechanics,
    per: usize,
    spread: f64,
    rng: &mut Lcg,
    say_state: bool,
) -> Vec<(usize, RecordedPush)> {
    let model = mechanics.push_model();
    let forces = mechanics.ideal_forces().unwrap();
    let c = model.center_of_mass();
    let mut out = Vec::new();
    for (s, st) in model.states().iter().enumerate() {
        for d in Rotation::BOTH {
            let (lo, hi) = st.resting_range(d);
            if hi - lo <= 1e-9 {
                continue;
            }
            let sign = if d == Rotation::Cw { 1.0 } else { -1.0 };
            for _ in 0..per {
                let f = forces[s].for_direction(d) * (1.0 + spread * (2.0 * rng.next() - 1.0));
                let jump = sign * st.landing_jump_m(d, c) * (0.9 + 0.2 * rng.next());
                out.push((
                    s,
                    RecordedPush {
                        direction: d,
                        force_n: f,
                        jump_m: jump,
                        state: say_state.then_some(s),
                    },
                ));
            }
        }
    }
    out
}

#[test]
fn calibrated_intervals_hold_fresh_readings() {
    let mut rng = Lcg(7);
    for part in common::library() {
        let mechanics = Mechanics::new(&part);
        let recorded: Vec<RecordedPush> = readings(&mechanics, 200, 0.2, &mut rng, true)
            .into_iter()
            .map(|(_, p)| p)
            .collect();
        let cal = calibrate(
            mechanics.push_model(),
            &recorded,
            &CalibrationConfig::default(),
        )
        .unwrap();
        assert!(cal.unfit.is_empty(), "{}: {:?}", part.name(), cal.unfit);
        assert!(cal.unobserved.is_empty(), "{}", part.name());
        let fresh = readings(&mechanics, 200, 0.2, &mut rng, true);
        let held = fresh
            .iter()
            .filter(|(s, p)| {
                let o = cal
                    .observed
                    .iter()
                    .find(|o| o.state == *s && o.direction == p.direction)
                    .unwrap();
                (o.lo_n..=o.hi_n).contains(&p.force_n)
            })
            .count();
        let share = held as f64 / fresh.len() as f64;
        assert!(share >= 0.99, "{}: {share}", part.name());
        for o in &cal.observed {
            assert_eq!(o.pushes, 200);
            assert!(o.lo_n <= o.min_n && o.max_n <= o.hi_n, "{o:?}");
        }
    }
}

#[test]
fn states_come_from_the_landing_jump_or_the_push_is_unfit() {
    let mut rng = Lcg(11);
    let mut alone_total = 0;
    for part in common::library() {
        let mechanics = Mechanics::new(&part);
        let model = mechanics.push_model();
        let c = model.center_of_mass();
        let given = readings(&mechanics, 20, 0.1, &mut rng, false);
        let pushes: Vec<RecordedPush> = given.iter().map(|(_, p)| *p).collect();
        let config = CalibrationConfig::default();
        let cal = calibrate(model, &pushes, &config).unwrap();
        let mut alone_seen = 0;
        // A state whose jump no other state reached the same way comes close to is always
        // identified: all its pushes count for it.
        for (s, st) in model.states().iter().enumerate() {
            for d in Rotation::BOTH {
                let (lo, hi) = st.resting_range(d);
                if hi - lo <= 1e-9 {
                    continue;
                }
                let j = st.landing_jump_m(d, c);
                let alone = model.states().iter().enumerate().all(|(t, other)| {
                    let (lo, hi) = other.resting_range(d);
                    t == s || hi - lo <= 1e-9 || {
                        let k = other.landing_jump_m(d, c);
                        // The jumps drawn lie within ±10 % of j: none is within t's tolerance.
                        let tol = (config.jump_tolerance * k).max(config.jump_floor_m);
                        (j - k).abs() > 0.1 * j + tol
                    }
                });
                if alone {
                    alone_seen += 1;
                    let o = cal
                        .observed
                        .iter()
                        .find(|o| o.state == s && o.direction == d);
                    assert_eq!(
                        o.map(|o| o.pushes),
                        Some(20),
                        "{} state {s} {d}",
                        part.name()
                    );
                }
            }
        }
        alone_total += alone_seen;
        // No push is counted for a state it did not reach: the counts never exceed the
        // pushes given, and those not counted are unfit.
        let counted: usize = cal.observed.iter().map(|o| o.pushes).sum();
        let uncounted: usize = cal.unobserved.iter().map(|u| u.2).sum();
        assert_eq!(
            counted + uncounted + cal.unfit.len(),
            pushes.len(),
            "{}",
            part.name()
        );
        for o in &cal.observed {
            assert!(o.pushes <= 20, "{} {o:?}", part.name());
        }
    }
    // The check above must have had states to check.
    assert!(alone_total >= 20, "{alone_total}");
}

#[test]
fn an_outlier_is_left_out_and_too_few_pushes_are_said() {
    let part = common::library()
        .into_iter()
        .find(|p| p.name() == "hammer")
        .unwrap();
    let mechanics = Mechanics::new(&part);
    let mut rng = Lcg(3);
    let mut pushes: Vec<RecordedPush> = readings(&mechanics, 50, 0.1, &mut rng, true)
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    let first = pushes[0];
    pushes.push(RecordedPush {
        force_n: 5.0 * first.force_n,
        ..first
    });
    // One state and direction seen only three times.
    pushes.retain(|p| !(p.state == Some(2) && p.direction == Rotation::Ccw));
    pushes.extend((0..3).map(|_| RecordedPush {
        direction: Rotation::Ccw,
        force_n: 1.0,
        jump_m: 0.0,
        state: Some(2),
    }));
    let cal = calibrate(
        mechanics.push_model(),
        &pushes,
        &CalibrationConfig::default(),
    )
    .unwrap();
    assert!(
        cal.unfit.iter().any(
            |u| matches!(u, Unfit::Outlier { force_n, .. } if *force_n == 5.0 * first.force_n)
        ),
        "{:?}",
        cal.unfit
    );
    let o = cal
        .observed
        .iter()
        .find(|o| Some(o.state) == first.state && o.direction == first.direction)
        .unwrap();
    assert_eq!(o.pushes, 50);
    assert!(o.hi_n < 2.0 * first.force_n);
    assert!(cal.unobserved.contains(&(2, Rotation::Ccw, 3)));
    for bad in [
        CalibrationConfig {
            coverage: 1.0,
            ..CalibrationConfig::default()
        },
        CalibrationConfig {
            min_pushes: 1,
            ..CalibrationConfig::default()
        },
    ] {
        assert!(calibrate(mechanics.push_model(), &pushes, &bad).is_err());
    }
}

#[test]
fn plans_with_calibrated_intervals_replay_right_and_keep_them() {
    let mut rng = Lcg(5);
    for part in common::library().into_iter().take(8) {
        let mechanics = Mechanics::new(&part);
        let pushes: Vec<RecordedPush> = readings(&mechanics, 40, 0.1, &mut rng, true)
            .into_iter()
            .map(|(_, p)| p)
            .collect();
        let cal = calibrate(
            mechanics.push_model(),
            &pushes,
            &CalibrationConfig::default(),
        )
        .unwrap();
        let intervals = cal.intervals("test readings");
        let planner = Planner::new(&mechanics, SensorModel::force(0.4).unwrap())
            .unwrap()
            .with_force_intervals(intervals.clone())
            .unwrap();
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let report = verify(&plan, &planner, &VerifyConfig::default()).unwrap();
        assert!(
            report.failures.is_empty(),
            "{}: {:?}",
            part.name(),
            report.failures
        );
        let back = fo_plan::Plan::from_json(&plan.to_json().unwrap()).unwrap();
        assert_eq!(back.sensor.force_intervals.as_ref(), Some(&intervals));
        // Tighter than ±40 %: never a longer plan than the tolerance's.
        let flat = Planner::new(&mechanics, SensorModel::force(0.4).unwrap())
            .unwrap()
            .plan(Algorithm::Optimal)
            .unwrap();
        assert!(plan.length <= flat.length, "{}", part.name());
    }
    // Only the force model takes intervals.
    let part = &common::library()[0];
    let direction = Planner::new(&Mechanics::new(part), SensorModel::Direction).unwrap();
    assert!(direction.with_force_intervals(Default::default()).is_err());
}
