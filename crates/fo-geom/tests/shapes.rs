//! Known shapes whose stable states, basins and symmetry follow from geometry by hand.

use std::f64::consts::TAU;

use fo_geom::pressure::support_patches;
use fo_geom::{Part, PartSpec, PushModel, Rotation};
use nalgebra::{Point2, Vector2};

fn part_with(points: &[[f64; 2]], com: Option<[f64; 2]>) -> Part {
    Part::new(PartSpec {
        name: "shape".into(),
        outline_m: points.iter().map(|p| Point2::new(p[0], p[1])).collect(),
        center_of_mass_m: com.map(|c| Point2::new(c[0], c[1])),
        mass_kg: 0.3,
        friction: 0.35,
    })
    .expect("valid shape")
}

fn regular(n: usize, radius: f64, phase: f64) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let a = phase + TAU * k as f64 / n as f64;
            [radius * a.cos(), radius * a.sin()]
        })
        .collect()
}

fn psi_deg(m: &PushModel) -> Vec<f64> {
    m.states().iter().map(|s| s.psi_rad.to_degrees()).collect()
}

#[test]
fn rectangle_has_four_states_and_two_periods() {
    let m = PushModel::new(&part_with(
        &[[0.0, 0.0], [0.05, 0.0], [0.05, 0.02], [0.0, 0.02]],
        None,
    ));
    assert_eq!((m.n(), m.period_count()), (4, 2));
    assert!(m.unstable_edges().is_empty());
    // Width r(ψ) + r(ψ + π) is the extent along the facing direction: 0.05 m lying on a short
    // side (ψ = 0°), 0.02 m lying on a long side (ψ = 90°).
    assert!((m.state_width(0).unwrap() - 0.05).abs() < 1e-12);
    assert!((m.state_width(1).unwrap() - 0.02).abs() < 1e-12);
}

#[test]
fn square_has_four_periods() {
    let m = PushModel::new(&part_with(
        &[[0.0, 0.0], [0.02, 0.0], [0.02, 0.02], [0.0, 0.02]],
        None,
    ));
    assert_eq!((m.n(), m.period_count()), (4, 4));
    for s in m.states() {
        assert!((s.basin.hi_rad - s.basin.lo_rad - TAU / 4.0).abs() < 1e-12);
        assert!(
            (s.psi_rad - s.basin.lo_rad - TAU / 8.0).abs() < 1e-12,
            "corners at ±45°"
        );
    }
}

#[test]
fn equilateral_triangle_has_three_periods() {
    let m = PushModel::new(&part_with(&regular(3, 0.02, 0.3), None));
    assert_eq!((m.n(), m.period_count()), (3, 3));
    // Basin limits are the vertex directions, 60° either side of each edge normal.
    for s in m.states() {
        assert!((s.psi_rad - s.basin.lo_rad - TAU / 6.0).abs() < 1e-9);
    }
}

#[test]
fn regular_hexagon_from_cos_sin_has_six_periods() {
    for phase in [0.0, 0.1, 1.234] {
        let m = PushModel::new(&part_with(&regular(6, 0.01, phase), None));
        assert_eq!((m.n(), m.period_count()), (6, 6), "phase {phase}");
    }
}

#[test]
fn obtuse_triangle_has_an_unstable_edge() {
    // Vertices A(0,0), B(80,0), C(10,12) mm; centroid G = (30, 4). Foot of G on AC (direction
    // (10,12)): parameter (G·AC)/|AC|² = (300+48)/244 > 1, outside the edge, so AC is unstable;
    // on BC and AB the foot is inside.
    let m = PushModel::new(&part_with(&[[0.0, 0.0], [0.08, 0.0], [0.01, 0.012]], None));
    assert_eq!(m.n(), 2);
    assert_eq!(m.unstable_edges().len(), 1);
    let u = &m.unstable_edges()[0];
    let ends: Vec<[f64; 2]> = u.edge_m.iter().map(|p| [p.x, p.y]).collect();
    assert!(
        ends.contains(&[0.01, 0.012]) && ends.contains(&[0.0, 0.0]),
        "{ends:?}"
    );
    // A push facing the unstable edge's normal rolls over it onto a neighbour.
    let out = m.push(u.normal_rad).expect("defined");
    assert!(out.direction.is_some());
}

#[test]
fn offset_centre_of_mass_breaks_the_symmetry() {
    let square = [[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]];
    let centred = PushModel::new(&part_with(&square, None));
    let offset = PushModel::new(&part_with(&square, Some([0.003, 0.001])));
    assert_eq!(centred.period_count(), 4);
    assert_eq!(offset.n(), 4, "feet still inside every side");
    assert_eq!(offset.period_count(), 1);
    // The stable angles are still the side normals; only the basins moved.
    for (a, b) in psi_deg(&centred).iter().zip(psi_deg(&offset)) {
        assert!((a - b).abs() < 1e-9);
    }
    // A COM offset along one axis keeps a mirror image but not a rotation: p = 1 still.
    let along = PushModel::new(&part_with(&square, Some([0.004, 0.0])));
    assert_eq!(along.period_count(), 1);
    // The same offset on a 2:1 rectangle centred keeps p = 2, broken to 1 when offset.
    let rect = [[-0.02, -0.01], [0.02, -0.01], [0.02, 0.01], [-0.02, 0.01]];
    assert_eq!(PushModel::new(&part_with(&rect, None)).period_count(), 2);
    assert_eq!(
        PushModel::new(&part_with(&rect, Some([0.0, 0.002]))).period_count(),
        1
    );
}

#[test]
fn contact_vertices_before_landing_follow_design_convention() {
    // Rectangle lying on its bottom side (ψ = 270°): arriving CW the first endpoint in CCW hull
    // order touches last; that is the lower-left corner (0, 0), with the edge running to (w, 0).
    let m = PushModel::new(&part_with(
        &[[0.0, 0.0], [0.04, 0.0], [0.04, 0.02], [0.0, 0.02]],
        None,
    ));
    let bottom = m
        .states()
        .iter()
        .find(|s| (s.psi_rad.to_degrees() - 270.0).abs() < 1e-9)
        .unwrap();
    assert_eq!(bottom.contact_vertex(Rotation::Cw), Point2::new(0.0, 0.0));
    assert_eq!(bottom.contact_vertex(Rotation::Ccw), Point2::new(0.04, 0.0));
    // Just below ψ the supporting vertex is that CW contact vertex.
    let phi = bottom.psi_rad - 0.1;
    let support = m.radius(phi);
    let expected =
        (Point2::new(0.0, 0.0) - Point2::new(0.02, 0.01)).dot(&Vector2::new(phi.cos(), phi.sin()));
    assert!((support - expected).abs() < 1e-15);
}

#[test]
fn pressure_is_uniform_at_the_centroid_and_balanced_when_offset() {
    let l = [
        [0.0, 0.0],
        [0.06, 0.0],
        [0.06, 0.01],
        [0.01, 0.01],
        [0.01, 0.04],
        [0.0, 0.04],
    ];
    let uniform = support_patches(&part_with(&l, None), 2000).expect("pressure");
    let p0 = uniform[0].normal_force_n / uniform[0].area_m2;
    assert!(
        uniform
            .iter()
            .all(|p| (p.normal_force_n / p.area_m2 / p0 - 1.0).abs() < 1e-9)
    );
    for com in [[0.02, 0.01], [0.005, 0.03], [0.045, 0.004]] {
        let part = part_with(&l, Some(com));
        let patches = support_patches(&part, 2000).expect("pressure");
        let weight = part.mass_kg() * fo_geom::GRAVITY_M_S2;
        let total: f64 = patches.iter().map(|p| p.normal_force_n).sum();
        let moment = patches.iter().fold(Vector2::zeros(), |m, p| {
            m + p.center_m.coords * p.normal_force_n
        });
        assert!((total / weight - 1.0).abs() < 1e-9);
        assert!(
            (moment / total - Vector2::new(com[0], com[1])).norm() < 1e-9,
            "resultant through COM"
        );
        assert!(
            patches.iter().all(|p| p.normal_force_n >= 0.0),
            "no tension"
        );
    }
}

#[test]
fn a_sub_micrometre_bump_does_not_split_a_side_wherever_the_part_is() {
    // A 0.5 µm bump in the middle of a 40 mm side turns the hull by 2·0.5e-6/0.02 = 5e-5 rad at
    // the bump: still one side, whether the part sits at the origin or 9 m away.
    for shift in [0.0, 9.0] {
        let pts = [
            [0.0, 0.0],
            [0.04, 0.0],
            [0.04, 0.02],
            [0.02, 0.020_000_5],
            [0.0, 0.02],
        ]
        .map(|p| [p[0] + shift, p[1] + shift]);
        let m = PushModel::new(&part_with(&pts, None));
        assert_eq!(m.n(), 4, "shift {shift}");
    }
}

#[test]
fn huge_facing_angles_wrap() {
    let m = PushModel::new(&part_with(
        &[[0.0, 0.0], [0.04, 0.0], [0.04, 0.02], [0.0, 0.02]],
        None,
    ));
    let a = m.push(1e6 + 0.3).expect("defined");
    let b = m
        .push(fo_geom::angle::wrap_2pi(1e6 + 0.3))
        .expect("defined");
    assert_eq!(a, b);
}
