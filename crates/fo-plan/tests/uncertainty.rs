//! Force intervals from an uncertainty model: exact for the friction range (the ideal force is
//! linear in μ), holding the forces of centres of mass inside the set, and saying what the
//! set does to the states.

mod common;

use fo_geom::{Mechanics, Part};
use fo_plan::{Algorithm, Planner, SensorModel, Uncertainty, VerifyConfig, verify};
use nalgebra::Vector2;

fn by_name(name: &str) -> Part {
    common::library()
        .into_iter()
        .find(|p| p.name() == name)
        .unwrap()
}

#[test]
fn a_friction_range_scales_the_ideal_forces() {
    for part in common::library() {
        let mechanics = Mechanics::new(&part);
        let mu = part.friction();
        let forces = mechanics.ideal_forces().unwrap();
        let u = Uncertainty {
            friction: Some([0.5 * mu, 2.0 * mu]),
            margin: 0.0,
            ..Uncertainty::default()
        };
        let (iv, report) = u.intervals(&mechanics, "t").unwrap();
        assert!(report.unstable_somewhere.is_empty() && report.new_states_at_mm.is_empty());
        assert_eq!(iv.intervals.len(), 2 * forces.len());
        for i in &iv.intervals {
            let f = forces[i.state].for_direction(i.direction);
            assert!(
                (i.lo_n - 0.5 * f).abs() <= 1e-12 * f,
                "{}: {i:?}",
                part.name()
            );
            assert!(
                (i.hi_n - 2.0 * f).abs() <= 1e-12 * f,
                "{}: {i:?}",
                part.name()
            );
        }
        assert_eq!(iv.uncertainty, Some(u));
    }
}

#[test]
fn a_centre_of_mass_set_holds_the_forces_of_its_inner_points() {
    for name in ["hammer", "l-bracket", "triangle-right-30x40", "t-bar"] {
        let part = by_name(name);
        let mechanics = Mechanics::new(&part);
        let u = Uncertainty {
            center_of_mass_mm: 1.0,
            margin: 0.05,
            force_noise_n: 0.01,
            ..Uncertainty::default()
        };
        let (iv, _) = u.intervals(&mechanics, "t").unwrap();
        let nominal = mechanics.ideal_forces().unwrap();
        // An inner point of the square (not one of the samples).
        let mut spec = part.to_spec();
        spec.center_of_mass_m = Some(part.center_of_mass() + Vector2::new(0.0004, -0.0007));
        let inner = Mechanics::new(&Part::new(spec).unwrap());
        let inner_forces = inner.ideal_forces().unwrap();
        for i in &iv.intervals {
            let f = nominal[i.state].for_direction(i.direction);
            assert!(i.lo_n <= f && f <= i.hi_n, "{name}: {i:?} vs {f}");
            let st = &mechanics.push_model().states()[i.state];
            if let Some(k) = inner
                .push_model()
                .states()
                .iter()
                .position(|s| s.hull_edge == st.hull_edge)
            {
                let g = inner_forces[k].for_direction(i.direction);
                assert!(i.lo_n <= g && g <= i.hi_n, "{name}: {i:?} vs inner {g}");
            }
        }
    }
}

#[test]
fn what_the_set_does_to_the_states_is_said_and_bad_sets_refused() {
    // Many short facets: a few millimetres of centre of mass change which are stable.
    let disc = Mechanics::new(&by_name("rough-disc-40"));
    let u = Uncertainty {
        center_of_mass_mm: 3.0,
        ..Uncertainty::default()
    };
    let (_, report) = u.intervals(&disc, "t").unwrap();
    assert!(!report.unstable_somewhere.is_empty() || !report.new_states_at_mm.is_empty());
    // A centre of mass a metre off leaves the part.
    let far = Uncertainty {
        center_of_mass_mm: 1000.0,
        ..Uncertainty::default()
    };
    let err = far
        .intervals(&Mechanics::new(&by_name("hammer")), "t")
        .unwrap_err();
    assert!(err.to_string().contains("center_of_mass_mm"), "{err}");
    let empty = Uncertainty {
        friction: Some([0.44, 0.30]),
        ..Uncertainty::default()
    };
    assert!(
        empty
            .validate()
            .unwrap_err()
            .to_string()
            .contains("friction")
    );
}

#[test]
fn plans_from_the_model_replay_right() {
    let u = Uncertainty {
        friction: Some([0.30, 0.44]),
        force_noise_n: 0.02,
        ..Uncertainty::default()
    };
    for part in common::library().into_iter().take(10) {
        let mechanics = Mechanics::new(&part);
        let (iv, _) = u.intervals(&mechanics, "t").unwrap();
        let planner = Planner::new(&mechanics, SensorModel::force(0.4).unwrap())
            .unwrap()
            .with_force_intervals(iv)
            .unwrap();
        let plan = planner.plan(Algorithm::Optimal).unwrap();
        let report = verify(&plan, &planner, &VerifyConfig::default()).unwrap();
        assert!(report.failures.is_empty(), "{}", part.name());
        assert!(
            plan.sensor
                .force_intervals
                .as_ref()
                .is_some_and(|f| f.uncertainty == Some(u))
        );
    }
}

/// With the pressure anywhere between uniform and linear, each interval holds the forces of
/// the linear model, of uniform pressure and of every share between (here ¼ and ¾, not among
/// the samples); on a part whose centre of mass is its centroid the two pressures are one and
/// the intervals do not change; the hammer's off-centre mass widens some.
#[test]
fn a_pressure_range_holds_the_forces_of_every_share() {
    use fo_geom::LimitSurfaceConfig;
    use fo_plan::PressureRange;
    let linear = Uncertainty {
        margin: 0.0,
        ..Uncertainty::default()
    };
    let between = Uncertainty {
        pressure: PressureRange::UniformToLinear,
        ..linear
    };
    for name in ["hammer", "l-bracket", "block-40x20"] {
        let part = by_name(name);
        let mechanics = Mechanics::new(&part);
        let (narrow, _) = linear.intervals(&mechanics, "t").unwrap();
        let (wide, _) = between.intervals(&mechanics, "t").unwrap();
        assert_eq!(wide.uncertainty.map(|u| u.pressure), Some(between.pressure));
        let mut widened = false;
        for (a, b) in narrow.intervals.iter().zip(&wide.intervals) {
            assert_eq!((a.state, a.direction), (b.state, b.direction));
            assert!(b.lo_n <= a.lo_n && a.hi_n <= b.hi_n, "{name}: {a:?} {b:?}");
            widened |= b.hi_n - b.lo_n > (a.hi_n - a.lo_n) + 1e-6 * a.hi_n;
        }
        for share in [0.25, 0.75, 1.0] {
            let config = LimitSurfaceConfig {
                uniform_share: share,
                ..LimitSurfaceConfig::default()
            };
            let forces = Mechanics::with_limit_surface(&part, &config);
            let forces = forces.ideal_forces().unwrap();
            for b in &wide.intervals {
                let f = forces[b.state].for_direction(b.direction);
                // The force is not linear in the share: allow 1 % beyond the sampled range.
                assert!(
                    b.lo_n <= f * 1.01 && f <= b.hi_n * 1.01,
                    "{name} share {share}: {f} outside {b:?}"
                );
            }
        }
        let centred = part.center_of_mass() == part.centroid();
        assert_eq!(widened, !centred, "{name}");
    }
}
