//! Invariants of the push model and ideal forces over random convex and non-convex parts.

mod strategies;

use std::f64::consts::TAU;

use fo_geom::angle::{circular_distance, wrap_2pi};
use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PartSpec, PushModel, Rotation};
use nalgebra::{Isometry2, Point2, Vector2};
use proptest::prelude::*;

fn forces(part: &Part, model: &PushModel) -> Vec<(f64, f64)> {
    let config = LimitSurfaceConfig::default();
    LimitSurface::new(part, &config)
        .and_then(|s| s.ideal_forces(model))
        .expect("ideal forces")
        .iter()
        .map(|f| (f.cw_n, f.ccw_n))
        .collect()
}

fn transformed(part: &Part, iso: &Isometry2<f64>, scale: f64, mass_factor: f64) -> Part {
    let spec = part.to_spec();
    Part::new(PartSpec {
        outline_m: spec
            .outline_m
            .iter()
            .map(|p| iso * Point2::from(p.coords * scale))
            .collect(),
        center_of_mass_m: spec
            .center_of_mass_m
            .map(|c| iso * Point2::from(c.coords * scale)),
        mass_kg: spec.mass_kg * mass_factor,
        ..spec
    })
    .expect("a rigid motion of a valid part is valid")
}

/// Follows the radius function downhill from φ in small steps, independently of the push
/// function: the facing angle where r stops decreasing (rad, unwrapped from φ).
fn descend(model: &PushModel, phi: f64) -> f64 {
    let step = 2e-5;
    let dir = -model.radius_derivative(phi).signum();
    let mut a = phi;
    for _ in 0..(TAU / step) as usize {
        let next = a + dir * step;
        if model.radius(next) >= model.radius(a) {
            break;
        }
        a = next;
    }
    a
}

proptest! {
    #![proptest_config(strategies::config(48))]

    #[test]
    fn rotating_shifts_every_psi_and_keeps_n_p_and_forces(
        outline in strategies::outline(),
        beta in 0.0f64..TAU,
    ) {
        let Some(part) = strategies::part(outline) else { return Ok(()) };
        let model = PushModel::new(&part);
        let rotated_part = transformed(&part, &Isometry2::new(Vector2::zeros(), beta), 1.0, 1.0);
        let rotated = PushModel::new(&rotated_part);
        prop_assert_eq!(rotated.n(), model.n());
        prop_assert_eq!(rotated.period_count(), model.period_count());
        let (f0, f1) = (forces(&part, &model), forces(&rotated_part, &rotated));
        for s in model.states() {
            let target = wrap_2pi(s.psi_rad + beta);
            let twin = rotated
                .states()
                .iter()
                .find(|t| circular_distance(t.psi_rad, target) < 1e-9)
                .expect("every state moves by β");
            let width = s.basin.hi_rad - s.basin.lo_rad;
            prop_assert!((twin.basin.hi_rad - twin.basin.lo_rad - width).abs() < 1e-9);
            let (a, b) = (f0[s.id], f1[twin.id]);
            prop_assert!((a.0 - b.0).abs() < 1e-6 * a.0 && (a.1 - b.1).abs() < 1e-6 * a.1, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn translating_and_scaling_keep_angles_and_forces_scale_with_weight(
        outline in strategies::outline(),
        dx in -0.5f64..0.5,
        dy in -0.5f64..0.5,
        scale in 0.2f64..8.0,
        mass_factor in 0.1f64..10.0,
    ) {
        let Some(part) = strategies::part(outline) else { return Ok(()) };
        let model = PushModel::new(&part);
        let moved_part = transformed(&part, &Isometry2::new(Vector2::new(dx, dy), 0.0), scale, mass_factor);
        let moved = PushModel::new(&moved_part);
        prop_assert_eq!(moved.n(), model.n());
        prop_assert_eq!(moved.period_count(), model.period_count());
        for (a, b) in model.states().iter().zip(moved.states()) {
            prop_assert!(circular_distance(a.psi_rad, b.psi_rad) < 1e-9);
            prop_assert!((a.basin.lo_rad - b.basin.lo_rad).abs() < 1e-9);
            prop_assert!((a.basin.hi_rad - b.basin.hi_rad).abs() < 1e-9);
            let width = model.state_width(a.id).unwrap() * scale;
            prop_assert!((moved.state_width(b.id).unwrap() - width).abs() < 1e-9 * width);
        }
        // Ideal forces are a fraction of μmg that depends on shape only: geometry scale leaves
        // them, mass scales them.
        for (a, b) in forces(&part, &model).iter().zip(forces(&moved_part, &moved)) {
            prop_assert!((b.0 / (a.0 * mass_factor) - 1.0).abs() < 1e-6);
            prop_assert!((b.1 / (a.1 * mass_factor) - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn a_push_lands_where_the_radius_function_leads_and_in_its_basin(
        outline in strategies::outline(),
        phi in 0.0f64..TAU,
    ) {
        let Some(part) = strategies::part(outline) else { return Ok(()) };
        let model = PushModel::new(&part);
        let Ok(out) = model.push(phi) else { return Ok(()) }; // on a boundary: measure zero
        let state = &model.states()[out.state];
        let offset = wrap_2pi(phi - state.basin.lo_rad);
        prop_assert!(offset > 0.0 && offset < state.basin.hi_rad - state.basin.lo_rad);
        // Independent check: walk r downhill.
        if out.direction.is_some() {
            let end = descend(&model, phi);
            prop_assert!(circular_distance(end, state.psi_rad) < 1e-4, "descended to {end}, ψ {}", state.psi_rad);
        }
    }

    #[test]
    fn the_push_function_is_idempotent(outline in strategies::outline(), phi in 0.0f64..TAU) {
        let Some(part) = strategies::part(outline) else { return Ok(()) };
        let model = PushModel::new(&part);
        let Ok(first) = model.push(phi) else { return Ok(()) };
        let again = model.push(model.states()[first.state].psi_rad).expect("a stable angle is inside its basin");
        prop_assert_eq!(again.state, first.state);
        prop_assert_eq!(again.direction, None);
    }

    #[test]
    fn direction_agrees_with_the_sign_of_dr_dphi(outline in strategies::outline(), phi in 0.0f64..TAU) {
        let Some(part) = strategies::part(outline) else { return Ok(()) };
        let model = PushModel::new(&part);
        let Ok(out) = model.push(phi) else { return Ok(()) };
        let slope = model.radius_derivative(phi);
        match out.direction {
            Some(Rotation::Cw) => prop_assert!(slope < 0.0, "CW means φ increases, so r must fall as φ grows"),
            Some(Rotation::Ccw) => prop_assert!(slope > 0.0),
            None => {}
        }
    }

    #[test]
    fn action_ranges_tile_the_circle_and_match_the_push_function(
        outline in strategies::outline(),
        theta in 0.0f64..TAU,
    ) {
        let Some(part) = strategies::part(outline) else { return Ok(()) };
        let model = PushModel::new(&part);
        for from in 0..model.n() {
            let ranges = model.action_ranges(from).unwrap();
            let total: f64 = ranges.iter().map(|r| r.width_rad).sum();
            prop_assert!((total - TAU).abs() < 1e-9);
            let Ok(out) = model.push(model.facing_after_action(from, theta).unwrap()) else { continue };
            let Some(direction) = out.direction else { continue };
            let hit: Vec<_> = ranges.iter().filter(|r| r.contains(theta)).collect();
            prop_assert_eq!(hit.len(), 1);
            prop_assert_eq!((hit[0].to_state, hit[0].direction), (out.state, direction));
        }
    }
}

proptest! {
    #![proptest_config(strategies::config(32))]

    #[test]
    fn offset_centres_of_mass_balance_and_push_below_mu_m_g(
        outline in strategies::outline(),
        vertex in 0usize..16,
        fraction in 0.0f64..0.97,
    ) {
        let Some(part) = strategies::part_with_offset_com(outline, vertex, fraction) else { return Ok(()) };
        let patches = fo_geom::pressure::support_patches(&part, 1500).expect("pressure");
        let weight = part.mass_kg() * fo_geom::GRAVITY_M_S2;
        let total: f64 = patches.iter().map(|p| p.normal_force_n).sum();
        let moment = patches.iter().fold(Vector2::zeros(), |m, p| m + p.center_m.coords * p.normal_force_n);
        prop_assert!((total / weight - 1.0).abs() < 1e-9);
        prop_assert!((moment / total - part.center_of_mass().coords).norm() < 1e-9 * part.extent_m());
        prop_assert!(patches.iter().all(|p| p.normal_force_n >= 0.0));
        let model = PushModel::new(&part);
        for (a, b) in forces(&part, &model) {
            prop_assert!(a > 0.0 && a < part.sliding_friction_n() && b > 0.0 && b < part.sliding_friction_n());
        }
    }
}
