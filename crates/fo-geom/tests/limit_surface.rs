//! The limit surface against closed forms (paper §7.2.1, DESIGN.md "Ideal forces"), the
//! convergence of its quadrature, and the inverse solve as a round trip.

use std::f64::consts::{PI, TAU};

use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PartSpec, PushModel, Twist, Wrench};
use nalgebra::{Point2, Vector2};

const MASS_KG: f64 = 0.5;
const MU: f64 = 0.4;

fn part(outline: Vec<Point2<f64>>, com: Option<Point2<f64>>) -> Part {
    Part::new(PartSpec {
        name: "test".into(),
        outline_m: outline,
        center_of_mass_m: com,
        mass_kg: MASS_KG,
        friction: MU,
    })
    .expect("valid test part")
}

fn rectangle(w: f64, h: f64) -> Vec<Point2<f64>> {
    vec![
        Point2::new(-w / 2.0, -h / 2.0),
        Point2::new(w / 2.0, -h / 2.0),
        Point2::new(w / 2.0, h / 2.0),
        Point2::new(-w / 2.0, h / 2.0),
    ]
}

fn regular(n: usize, radius: f64) -> Vec<Point2<f64>> {
    (0..n)
        .map(|k| {
            let a = TAU * k as f64 / n as f64;
            Point2::new(radius * a.cos(), radius * a.sin())
        })
        .collect()
}

fn surface(p: &Part) -> LimitSurface {
    LimitSurface::new(p, &LimitSurfaceConfig::default()).expect("limit surface")
}

fn mu_m_g() -> f64 {
    MU * MASS_KG * fo_geom::GRAVITY_M_S2
}

/// ∫∫ over [0,a]×[0,b] of √(x²+y²) dx dy = (2ab·d + a³ ln((b+d)/a) + b³ ln((a+d)/b)) / 6.
fn quarter_rectangle_polar_integral(a: f64, b: f64) -> f64 {
    let d = (a * a + b * b).sqrt();
    (2.0 * a * b * d + a.powi(3) * ((b + d) / a).ln() + b.powi(3) * ((a + d) / b).ln()) / 6.0
}

/// Friction moment of a uniform rectangle w × h spinning about its centre: μmg·⟨|r|⟩.
fn rectangle_moment(w: f64, h: f64) -> f64 {
    let (a, b) = (w / 2.0, h / 2.0);
    mu_m_g() * quarter_rectangle_polar_integral(a, b) / (a * b)
}

/// Friction moment of a uniform regular n-gon of circumradius R spinning about its centre: 2n
/// right triangles of apothem h = R cos α, α = π/n, each giving ∫|r| dA =
/// (h³/6)(sec α tan α + ln(sec α + tan α)); divide by the area n h² tan α.
fn regular_polygon_moment(n: usize, r: f64) -> f64 {
    let alpha = PI / n as f64;
    let h = r * alpha.cos();
    let (sec, tan) = (1.0 / alpha.cos(), alpha.tan());
    let integral = 2.0 * n as f64 * h.powi(3) / 6.0 * (sec * tan + (sec + tan).ln());
    mu_m_g() * integral / (n as f64 * h * h * tan)
}

#[test]
fn disk_spinning_about_its_centre_resists_with_two_thirds_mu_m_g_r() {
    // A disk is the limit of regular n-gons; 64 sides is the most a part may have (64 stable
    // states), close to the disk within (π/64)²/6 relative.
    let r = 0.03;
    let disk_moment = 2.0 / 3.0 * mu_m_g() * r;
    assert!((regular_polygon_moment(4096, r) / disk_moment - 1.0).abs() < 1e-6);
    let n = 64;
    assert!((regular_polygon_moment(n, r) / disk_moment - 1.0).abs() < 1e-3);
    let disk = part(regular(n, r), None);
    let w = surface(&disk).wrench_for_rotation_center(Point2::origin(), true);
    let polygon = regular_polygon_moment(n, r);
    assert!(
        (w.moment_nm / polygon - 1.0).abs() < 1e-12,
        "{} vs {polygon}",
        w.moment_nm
    );
    assert!(
        (w.moment_nm / disk_moment - 1.0).abs() < 1.5e-3,
        "{} vs {disk_moment}",
        w.moment_nm
    );
    // No net force.
    assert!(w.force_n.norm() < 1e-12 * mu_m_g(), "{}", w.force_n.norm());
}

#[test]
fn square_spinning_matches_closed_form() {
    let a = 0.025;
    let square = part(rectangle(a, a), None);
    let expected = mu_m_g() * a * (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 6.0;
    let w = surface(&square).wrench_for_rotation_center(Point2::origin(), false);
    // Clockwise rotation: the friction moment is negative.
    assert!(
        (-w.moment_nm / expected - 1.0).abs() < 1e-12,
        "{} vs {expected}",
        w.moment_nm
    );
    assert!(
        (rectangle_moment(a, a) / expected - 1.0).abs() < 1e-12,
        "closed forms agree"
    );
}

#[test]
fn rectangle_spinning_matches_closed_form() {
    for (w, h) in [(0.04, 0.02), (0.06, 0.015), (0.01, 0.05)] {
        let rect = part(rectangle(w, h), None);
        let m = surface(&rect)
            .wrench_for_rotation_center(Point2::origin(), true)
            .moment_nm;
        let expected = rectangle_moment(w, h);
        assert!(
            (m / expected - 1.0).abs() < 1e-12,
            "{w}×{h}: {m} vs {expected}"
        );
    }
}

#[test]
fn the_wrench_does_not_depend_on_how_the_outline_is_drawn() {
    // The square with every side split into 1, 7 and 250 collinear pieces (the hull and the
    // area are the same): the friction integrals are exact, so the wrench about an off-centre
    // point agrees to round-off.
    let a = 0.025;
    let split = |k: usize| -> Vec<Point2<f64>> {
        let corners = rectangle(a, a);
        (0..4)
            .flat_map(|i| {
                let (p, q) = (corners[i], corners[(i + 1) % 4]);
                (0..k).map(move |j| p + (q - p) * (j as f64 / k as f64))
            })
            .collect()
    };
    let center = Point2::new(0.0031, -0.0017);
    let reference = surface(&part(split(1), None)).wrench_for_rotation_center(center, true);
    for k in [7, 250] {
        let w = surface(&part(split(k), None)).wrench_for_rotation_center(center, true);
        assert!(
            (w.force_n - reference.force_n).norm() < 1e-12 * mu_m_g(),
            "{k}: {w:?} vs {reference:?}"
        );
        assert!((w.moment_nm - reference.moment_nm).abs() < 1e-12 * mu_m_g() * a);
    }
}

#[test]
fn pure_translation_gives_mu_m_g_in_the_direction_of_motion() {
    let l = part(
        [
            [0.0, 0.0],
            [0.06, 0.0],
            [0.06, 0.01],
            [0.01, 0.01],
            [0.01, 0.04],
            [0.0, 0.04],
        ]
        .iter()
        .map(|p| Point2::new(p[0], p[1]))
        .collect(),
        None,
    );
    let s = surface(&l);
    for angle in [0.0, 1.0, 2.5, 4.0] {
        let v = Vector2::new(f64::cos(angle), f64::sin(angle));
        let w = s.wrench_for_twist(&Twist {
            velocity_m_s: v * 0.01,
            angular_rad_s: 0.0,
        });
        assert!((w.force_n - v * mu_m_g()).norm() < 1e-9 * mu_m_g());
        assert!(
            w.moment_nm.abs() < 1e-9 * mu_m_g() * 0.06,
            "resultant through the centre of mass"
        );
    }
}

#[test]
fn inverse_solve_recovers_the_centre_of_rotation() {
    let p = part(rectangle(0.04, 0.02), Some(Point2::new(0.004, -0.002)));
    let s = surface(&p);
    for (cx, cy, ccw) in [
        (0.05, 0.01, true),
        (-0.003, 0.004, false),
        (0.0, -0.2, true),
        (0.012, 0.0, false),
    ] {
        let cor = Point2::new(cx, cy);
        let wrench = s.wrench_for_rotation_center(cor, ccw);
        let motion = s.motion_for_wrench(&wrench).expect("solves");
        let found = motion
            .twist
            .center_of_rotation(p.center_of_mass())
            .expect("rotation");
        assert!((found - cor).norm() < 1e-6, "{found} vs {cor}");
        assert_eq!(motion.twist.angular_rad_s > 0.0, ccw);
        assert!((motion.wrench.force_n - wrench.force_n).norm() < 1e-6 * mu_m_g());
    }
}

#[test]
fn force_through_the_centre_of_mass_translates() {
    let p = part(regular(7, 0.02), None);
    let s = surface(&p);
    let motion = s
        .motion_for_wrench(&Wrench {
            force_n: Vector2::new(-1.0, 0.3),
            moment_nm: 0.0,
        })
        .expect("solves");
    assert!(motion.twist.angular_rad_s.abs() * 0.02 < 1e-6 * motion.twist.velocity_m_s.norm());
    assert!((motion.wrench.force_n.norm() / mu_m_g() - 1.0).abs() < 1e-6);
}

#[test]
fn every_off_centre_vertex_contact_pushes_below_mu_m_g() {
    let parts = [
        part(rectangle(0.04, 0.02), None),
        part(regular(6, 0.01), None),
        part(
            [[0.0, 0.0], [0.08, 0.0], [0.01, 0.012]]
                .iter()
                .map(|p| Point2::new(p[0], p[1]))
                .collect(),
            None,
        ),
        part(rectangle(0.15, 0.012), Some(Point2::new(0.06, 0.0))),
    ];
    for p in &parts {
        let model = PushModel::new(p);
        let s = surface(p);
        for (state, f) in model
            .states()
            .iter()
            .zip(s.ideal_forces(&model).expect("forces"))
        {
            for force in [f.cw_n, f.ccw_n] {
                assert!(
                    force > 0.0 && force < mu_m_g(),
                    "state {}: {force} vs μmg {}",
                    state.id,
                    mu_m_g()
                );
            }
        }
    }
}

#[test]
fn rectangle_ideal_forces_are_mirror_symmetric() {
    // A centred rectangle's CW and CCW landings are mirror images; opposite sides are equal.
    let p = part(rectangle(0.04, 0.02), None);
    let model = PushModel::new(&p);
    let f = surface(&p).ideal_forces(&model).expect("forces");
    for j in 0..4 {
        assert!((f[j].cw_n - f[j].ccw_n).abs() < 1e-6 * mu_m_g());
        assert!((f[j].cw_n - f[(j + 2) % 4].cw_n).abs() < 1e-6 * mu_m_g());
    }
    // Landing on a long side pivots about a far corner: less force than landing on a short side.
    assert!(f[1].cw_n < f[0].cw_n, "{f:?}");
}

/// A thin rod of length `l` with linear pressure p(x) ∝ 1 + k·x (k = 12e/l², resultant at the
/// centre-of-mass offset e), pushed perpendicularly at `x_c`: solve the 1-D limit surface by
/// bisection on the centre of rotation x0 along the rod. Friction per length is
/// μmg·p(x)/l·sign(x − x0); the moment about the centre of mass must equal (x_c − e)·F.
/// Returns |F| / μmg. Independent of fo-geom: closed-form antiderivatives, no quadrature.
fn thin_rod_force(l: f64, e: f64, x_c: f64) -> f64 {
    let k = 12.0 * e / (l * l);
    let p_int = |x: f64| x + k * x * x / 2.0; // ∫ p dx
    let xp_int = |x: f64| x * x / 2.0 + k * x.powi(3) / 3.0; // ∫ x p dx
    let (lo, hi) = (-l / 2.0, l / 2.0);
    let force = |x0: f64| ((p_int(hi) - p_int(x0)) - (p_int(x0) - p_int(lo))) / l;
    let moment = |x0: f64| {
        let m = |a: f64, b: f64| (xp_int(b) - xp_int(a)) - e * (p_int(b) - p_int(a));
        (m(x0, hi) - m(lo, x0)) / l
    };
    let balance = |x0: f64| moment(x0) - (x_c - e) * force(x0);
    // The centre of rotation lies on the far side of the centre of mass from the contact.
    let (mut a, mut b) = if x_c > e { (lo, e) } else { (e, hi) };
    for _ in 0..200 {
        let m = (a + b) / 2.0;
        if balance(a).signum() == balance(m).signum() {
            a = m;
        } else {
            b = m;
        }
    }
    force((a + b) / 2.0).abs()
}

#[test]
fn thin_rod_pushed_at_its_end_gives_sqrt2_minus_one_mu_m_g() {
    // Closed form for a uniform rod: the centre of rotation sits at (√2 − 1)·l/2 from the centre
    // and the end force is (√2 − 1)·μmg.
    let l = 0.1;
    assert!((thin_rod_force(l, 0.0, l / 2.0) - (2f64.sqrt() - 1.0)).abs() < 1e-12);
    let rod = part(rectangle(l, 0.0005), None);
    let model = PushModel::new(&rod);
    let forces = surface(&rod).ideal_forces(&model).expect("forces");
    // States 1 and 3 lie on the long sides; the contact before landing is a rod end.
    for j in [1, 3] {
        for f in [forces[j].cw_n, forces[j].ccw_n] {
            assert!((f / mu_m_g() - (2f64.sqrt() - 1.0)).abs() < 1e-3, "{f}");
        }
    }
}

#[test]
fn offset_rod_tells_cw_from_ccw() {
    // Centre of mass 8 mm towards +x on a 100 mm rod. Lying on its top side (ψ = 90°, edge
    // from (+l/2, t/2) to (−l/2, t/2) in CCW order) the part arriving CW touches last at +l/2,
    // close to the centre of mass (short arm, large force); arriving CCW at −l/2 (long arm).
    let (l, e) = (0.1, 0.008);
    let rod = part(rectangle(l, 0.0005), Some(Point2::new(e, 0.0)));
    let model = PushModel::new(&rod);
    let top = model
        .states()
        .iter()
        .find(|s| (s.psi_rad.to_degrees() - 90.0).abs() < 1e-6)
        .unwrap();
    let f = surface(&rod).ideal_forces(&model).expect("forces")[top.id];
    let (cw, ccw) = (
        thin_rod_force(l, e, l / 2.0),
        thin_rod_force(l, e, -l / 2.0),
    );
    assert!(
        cw > ccw + 0.05,
        "the 1-D model separates them: {cw} vs {ccw}"
    );
    assert!(
        (f.cw_n / mu_m_g() - cw).abs() < 2e-3,
        "{} vs {cw}",
        f.cw_n / mu_m_g()
    );
    assert!(
        (f.ccw_n / mu_m_g() - ccw).abs() < 2e-3,
        "{} vs {ccw}",
        f.ccw_n / mu_m_g()
    );
}

#[test]
fn clipped_pressure_loads_only_the_corner_triangle() {
    // Centre of mass 2 × 3 mm from a corner of a 40 × 20 mm block: the rigid-bed pressure is
    // clipped to the right triangle with legs 8 and 12 mm at that corner (its linear pressure,
    // zero on the hypotenuse, has its resultant at a quarter of the legs). The triangle on its
    // own with the same centre of mass carries the same pressure, so every motion meets the
    // same friction.
    let corner = Point2::new(-0.02, -0.01);
    let com = corner + Vector2::new(0.002, 0.003);
    let block = surface(&part(rectangle(0.04, 0.02), Some(com)));
    let triangle = surface(&part(
        vec![
            corner,
            corner + Vector2::new(0.008, 0.0),
            corner + Vector2::new(0.0, 0.012),
        ],
        Some(com),
    ));
    for (center, ccw) in [
        (Point2::new(0.0, 0.0), true),
        (com + Vector2::new(0.001, 0.0005), false),
        (Point2::new(-0.05, 0.2), true),
    ] {
        let (a, b) = (
            block.wrench_for_rotation_center(center, ccw),
            triangle.wrench_for_rotation_center(center, ccw),
        );
        // The moment about a far centre of rotation is a difference of two large terms: equal
        // to 1e-10 of μmg times the part's size.
        assert!(
            (a.force_n - b.force_n).norm() < 1e-10 * mu_m_g(),
            "{a:?} vs {b:?}"
        );
        assert!(
            (a.moment_nm - b.moment_nm).abs() < 1e-10 * mu_m_g() * 0.04,
            "{a:?} vs {b:?}"
        );
    }
}

fn with_share(p: &Part, uniform_share: f64) -> LimitSurface {
    let config = LimitSurfaceConfig {
        uniform_share,
        ..LimitSurfaceConfig::default()
    };
    LimitSurface::new(p, &config).expect("limit surface")
}

/// A 40 × 20 mm rectangle whose centre of mass is 6 mm right of its centroid: under uniform
/// pressure (share 1) it spins about its centroid with no force and the moment of a uniform
/// rectangle, μmg·⟨|r|⟩, and translates with the moment μmg·(centroid − c) × v̂ about the
/// centre of mass; under the linear pressure (share 0) the translation has no moment.
#[test]
fn uniform_pressure_share_against_closed_forms() {
    let dx = 0.006;
    let p = part(rectangle(0.04, 0.02), Some(Point2::new(dx, 0.0)));
    let uniform = with_share(&p, 1.0);
    let spin = uniform.wrench_for_rotation_center(Point2::origin(), true);
    let moment = rectangle_moment(0.04, 0.02);
    assert!(spin.force_n.norm() < 1e-9 * mu_m_g(), "{spin:?}");
    assert!(
        (spin.moment_nm - moment).abs() < 1e-9 * moment,
        "{} vs {moment}",
        spin.moment_nm
    );
    let slide = Twist {
        velocity_m_s: Vector2::new(0.0, 1.0),
        angular_rad_s: 0.0,
    };
    let w = uniform.wrench_for_twist(&slide);
    assert!((w.force_n - Vector2::new(0.0, mu_m_g())).norm() < 1e-9 * mu_m_g());
    assert!(
        (w.moment_nm + mu_m_g() * dx).abs() < 1e-9 * mu_m_g() * dx,
        "{}",
        w.moment_nm
    );
    let linear = with_share(&p, 0.0).wrench_for_twist(&slide);
    assert!(linear.moment_nm.abs() < 1e-9 * mu_m_g() * dx, "{linear:?}");
}

/// Friction is linear in the pressure: the wrench of any twist under a share s is
/// (1 − s)·linear + s·uniform, near the part and with the centre of rotation far away.
#[test]
fn a_pressure_share_mixes_the_two_wrenches() {
    let p = part(regular(7, 0.02), Some(Point2::new(0.004, -0.003)));
    let (lin, uni, mix) = (
        with_share(&p, 0.0),
        with_share(&p, 1.0),
        with_share(&p, 0.3),
    );
    for (vx, vy, w) in [(0.3, -0.2, 40.0), (1.0, 0.5, 0.01), (0.0, 0.0, -3.0)] {
        let t = Twist {
            velocity_m_s: Vector2::new(vx, vy),
            angular_rad_s: w,
        };
        let (a, b, m) = (
            lin.wrench_for_twist(&t),
            uni.wrench_for_twist(&t),
            mix.wrench_for_twist(&t),
        );
        let want_f = a.force_n * 0.7 + b.force_n * 0.3;
        let want_m = a.moment_nm * 0.7 + b.moment_nm * 0.3;
        assert!(
            (m.force_n - want_f).norm() < 1e-9 * mu_m_g(),
            "{m:?} {want_f}"
        );
        assert!((m.moment_nm - want_m).abs() < 1e-9 * mu_m_g() * 0.02);
    }
}

#[test]
fn a_pressure_share_outside_zero_to_one_is_refused() {
    let p = part(rectangle(0.04, 0.02), None);
    for share in [-0.1, 1.5, f64::NAN] {
        let config = LimitSurfaceConfig {
            uniform_share: share,
            ..LimitSurfaceConfig::default()
        };
        assert!(matches!(
            LimitSurface::new(&p, &config),
            Err(fo_geom::GeomError::BadUniformShare { .. })
        ));
    }
}
