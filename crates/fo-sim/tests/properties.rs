//! Property tests (fixed seed, so they replay): belt friction against the limit surface for any
//! motion, and the simulated sensor's wrench giving back the contact location of paper §7.1.4.

use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PartSpec, Twist};
use fo_sim::fo_sense::FtSensor;
use fo_sim::friction::BeltFriction;
use fo_sim::sensor::{ContactForce, SimulatedSensor};
use nalgebra::{Point2, Rotation2, Vector2};
use proptest::prelude::*;
use proptest::test_runner::Config as ProptestConfig;

/// All strategies of this file.
mod strategies {
    use super::*;

    /// A planar motion: velocity (m/s) and angular velocity (rad/s), not both tiny.
    pub fn twist() -> impl Strategy<Value = (Vector2<f64>, f64)> {
        (-0.05..0.05f64, -0.05..0.05f64, -3.0..3.0f64)
            .prop_filter("moving", |(x, y, w)| {
                x.abs() + y.abs() + 0.02 * w.abs() > 1e-3
            })
            .prop_map(|(x, y, w)| (Vector2::new(x, y), w))
    }

    /// A contact on the fence face x = 0: (y in m, push force in N, a small tangential force
    /// in N).
    pub fn contact() -> impl Strategy<Value = (f64, f64, f64)> {
        (-0.05..0.05f64, 0.05..5.0f64, -0.01..0.01f64)
    }
}

fn config(cases: u32) -> ProptestConfig {
    fo_testkit::proptest_config(cases, 20_261_213)
}

fn l_bracket() -> Part {
    let outline = [
        [0.0, 0.0],
        [0.06, 0.0],
        [0.06, 0.01],
        [0.01, 0.01],
        [0.01, 0.04],
        [0.0, 0.04],
    ];
    Part::new(PartSpec {
        name: "l".into(),
        outline_m: outline.iter().map(|p| Point2::new(p[0], p[1])).collect(),
        center_of_mass_m: Some(Point2::new(0.02, 0.01)),
        mass_kg: 0.2,
        friction: 0.37,
    })
    .expect("valid part")
}

proptest! {
    #![proptest_config(config(48))]

    /// For any belt-relative motion and orientation, the belt's friction on the part is minus
    /// the limit surface's friction wrench of that motion (DESIGN.md: same pressure), rotated
    /// into the world, up to the quadrature error of 4000 patches (the limit surface's
    /// integrals are exact).
    #[test]
    fn belt_friction_is_the_limit_surface_wrench((v, w) in strategies::twist(), alpha in -3.2..3.2f64) {
        let part = l_bracket();
        let patches = fo_geom::pressure::support_patches(&part, 4000).expect("patches");
        let friction = BeltFriction::new(&patches, part.center_of_mass(), part.friction(), 1e-9);
        let surface = LimitSurface::new(&part, &LimitSurfaceConfig::default())
            .expect("surface");
        let belt = Vector2::new(0.015, 0.0);
        let got = friction.wrench(alpha, v + belt, w, belt);
        let rot = Rotation2::new(alpha);
        let want = surface.wrench_for_twist(&Twist { velocity_m_s: rot.inverse() * v, angular_rad_s: w });
        let scale = part.sliding_friction_n();
        prop_assert!((got.force_n + rot * want.force_n).norm() < 1e-3 * scale, "{got:?} {want:?}");
        prop_assert!((got.moment_nm + want.moment_nm).abs() < 1e-3 * scale * 0.06);
    }

    /// An ideal sensor's wrench gives back the contact location by y = (x_f·f_y − m_z)/f_x
    /// (paper §7.1.4), for any fence offset, contact and (small) tangential force.
    #[test]
    fn sensor_wrench_locates_the_contact((y, fx, fy) in strategies::contact(), x_f in -0.2..-0.01f64) {
        let cfg = FtSensor::ideal().with_fence_sensor_x_m(x_f);
        let mut sensor = SimulatedSensor::new(&cfg, Point2::new(-x_f, 0.0), 1);
        let contact = [ContactForce { point_m: Point2::new(0.0, y), force_n: Vector2::new(fx, fy) }];
        sensor.feed(0.001, 0.001, &contact);
        let s = sensor.feed(0.002, 0.001, &contact).expect("sample at 1 kHz");
        let located = (x_f * s.force_n.y - s.torque_nm.z) / s.force_n.x;
        prop_assert!((located - y).abs() < 1e-12, "{located} vs {y}");
    }
}
