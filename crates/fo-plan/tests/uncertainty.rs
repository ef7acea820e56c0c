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

/// The part of `part` with its centre of mass moved by `off_mm`.
fn moved(part: &Part, off_mm: [f64; 2]) -> Part {
    let mut spec = part.to_spec();
    spec.center_of_mass_m = Some(part.center_of_mass() + Vector2::new(off_mm[0], off_mm[1]) * 1e-3);
    Part::new(spec).unwrap()
}

/// Where state `from` of `model` goes under action θ: the hull edge it lands on and the
/// direction.
fn outcome(model: &fo_geom::PushModel, from: usize, theta_rad: f64) -> (usize, fo_geom::Rotation) {
    let r = model
        .action_ranges(from)
        .unwrap()
        .into_iter()
        .find(|r| r.contains(theta_rad))
        .unwrap();
    (model.states()[r.to_state].hull_edge, r.direction)
}

/// Planned with the margin the centre-of-mass set asks for (as `fo plan --uncertainty` does),
/// every action of the plan (after the first push, of the part as it arrives) takes every
/// state of its node to the same hull edge and direction for every centre of mass of the set
/// (its corners, edge midpoints, and points inside it).
#[test]
fn actions_hold_for_every_centre_of_mass_of_the_set() {
    let u = Uncertainty {
        center_of_mass_mm: 2.5,
        ..Uncertainty::default()
    };
    let mut planned = 0;
    for name in [
        "hammer",
        "l-bracket",
        "t-bar",
        "trapezoid",
        "u-channel",
        "bracket-offset",
    ] {
        let part = by_name(name);
        let mechanics = Mechanics::new(&part);
        let (iv, report) = u.intervals(&mechanics, "t").unwrap();
        assert!(report.range_shift_rad > 0.0, "{name}");
        let planner = Planner::new(&mechanics, SensorModel::force(0.4).unwrap())
            .unwrap()
            .with_force_intervals(iv)
            .unwrap()
            .with_min_margin_rad(report.range_shift_rad)
            .unwrap();
        // A set that moves range ends far (a state nearly unstable somewhere in it) may leave
        // no plan with that margin.
        let plan = match planner.plan(Algorithm::Optimal) {
            Ok(plan) => plan,
            Err(fo_plan::PlanError::NoPlanWithinMargin { .. }) => continue,
            Err(e) => panic!("{name}: {e}"),
        };
        planned += 1;
        let nominal = mechanics.push_model();
        let mut pushes = Vec::new();
        let mut stack = vec![&plan.root];
        while let Some(node) = stack.pop() {
            if let fo_plan::Node::Push(p) = node {
                pushes.push(p);
                stack.extend(p.branches.iter().map(|b| &b.node));
            }
        }
        for off in [
            [2.5, 2.5],
            [-2.5, 2.5],
            [2.5, 0.0],
            [0.0, -2.5],
            [1.0, -1.7],
            [-2.0, 0.8],
        ] {
            let variant = Mechanics::new(&moved(&part, off));
            let model = variant.push_model();
            // The first push is of the part as it arrives, from any orientation: no action.
            for p in pushes.iter().filter(|p| p.action.margin_deg < 180.0) {
                let theta = p.action.rotate_ccw_deg.to_radians();
                for &s in &p.states {
                    let edge = nominal.states()[s].hull_edge;
                    let Some(k) = model.states().iter().position(|v| v.hull_edge == edge) else {
                        continue;
                    };
                    assert_eq!(
                        outcome(nominal, s, theta),
                        outcome(model, k, theta),
                        "{name}: state {s}, action {:.2}°, centre of mass moved {off:?} mm",
                        theta.to_degrees()
                    );
                }
            }
        }
    }
    assert!(planned >= 3, "{planned} parts planned");
}

/// Each state's sensor action ranges, shrunk at both ends by the set's range shift, lie inside
/// the ranges of the same target and direction for every centre of mass of the set.
#[test]
fn the_range_shift_bounds_how_far_range_ends_move() {
    let u = Uncertainty {
        center_of_mass_mm: 2.0,
        ..Uncertainty::default()
    };
    for name in [
        "hammer",
        "l-bracket",
        "t-bar",
        "triangle-obtuse",
        "pentagon-plate",
    ] {
        let part = by_name(name);
        let mechanics = Mechanics::new(&part);
        let shift = u.intervals(&mechanics, "t").unwrap().1.range_shift_rad;
        let nominal = mechanics.push_model();
        for off in [[2.0, -2.0], [0.0, 2.0], [1.3, 0.6], [-0.5, -1.9]] {
            let variant = Mechanics::new(&moved(&part, off));
            let model = variant.push_model();
            for (i, s) in nominal.states().iter().enumerate() {
                let Some(k) = model
                    .states()
                    .iter()
                    .position(|v| v.hull_edge == s.hull_edge)
                else {
                    continue;
                };
                for r in nominal.action_ranges(i).unwrap() {
                    if r.width_rad <= 2.0 * shift {
                        continue;
                    }
                    // Points across the shrunk range.
                    for f in [0.0, 0.25, 0.5, 0.75, 1.0] {
                        let theta =
                            r.start_rad + shift + 1e-9 + f * (r.width_rad - 2.0 * shift - 2e-9);
                        let want = (nominal.states()[r.to_state].hull_edge, r.direction);
                        assert_eq!(
                            outcome(model, k, theta),
                            want,
                            "{name}: state {i}, θ {:.3}°, shift {:.3}°, moved {off:?} mm",
                            theta.to_degrees(),
                            shift.to_degrees()
                        );
                    }
                }
            }
        }
    }
}
