//! Outlines of many vertices (a finely sampled CAD export, a zigzag edge): validated in
//! O(n log n), with the forces and support of the same shape drawn with few vertices.

use fo_geom::pressure::support_patches;
use fo_geom::{Mechanics, Part, PartErrorKind, PartSpec};
use nalgebra::Point2;

fn part(name: &str, outline_m: Vec<Point2<f64>>) -> Result<Part, fo_geom::PartError> {
    Part::new(PartSpec {
        name: name.into(),
        outline_m,
        center_of_mass_m: None,
        mass_kg: 0.2,
        friction: 0.4,
    })
}

/// A 40 × 20 mm rectangle with `per_side` vertices along each side (collinear ones).
fn fine_rectangle(per_side: usize) -> Vec<Point2<f64>> {
    let corners = [[0.0, 0.0], [0.04, 0.0], [0.04, 0.02], [0.0, 0.02]];
    (0..4)
        .flat_map(|k| {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            (0..per_side).map(move |i| {
                let t = i as f64 / per_side as f64;
                Point2::new(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
            })
        })
        .collect()
}

#[test]
fn a_rectangle_drawn_with_many_vertices_has_the_forces_of_four() {
    let coarse = part("coarse", fine_rectangle(1)).expect("valid");
    let fine = part("fine", fine_rectangle(100)).expect("valid");
    assert_eq!(fine.outline().len(), 400);
    assert_eq!(fine.hull().len(), 4);
    assert!((fine.area_m2() - 8e-4).abs() < 1e-15);
    let (a, b) = (Mechanics::new(&coarse), Mechanics::new(&fine));
    let (fa, fb) = (
        a.ideal_forces().expect("forces"),
        b.ideal_forces().expect("forces"),
    );
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(fb) {
        for (p, q) in [(x.cw_n, y.cw_n), (x.ccw_n, y.ccw_n)] {
            assert!((p - q).abs() < 2e-3 * p.abs(), "{p} vs {q}");
        }
    }
    // The patches carry the weight through the centre of mass, over the whole area.
    let patches = support_patches(&fine, 2000).expect("patches");
    let weight: f64 = patches.iter().map(|p| p.normal_force_n).sum();
    assert!((weight - 0.2 * fo_geom::GRAVITY_M_S2).abs() < 1e-9);
    let area: f64 = patches.iter().map(|p| p.area_m2).sum();
    assert!((area - 8e-4).abs() < 1e-12, "{area}");
    let moment = patches.iter().fold(nalgebra::Vector2::zeros(), |m, p| {
        m + (p.center_m - fine.center_of_mass()) * p.normal_force_n
    });
    assert!(moment.norm() < 1e-12, "{moment}");
    assert!(patches.len() < 4000, "{}", patches.len());
}

#[test]
fn a_zigzag_of_twenty_thousand_vertices_loads_with_its_closed_form_area() {
    // A 60 mm plate 19 mm high under a zigzag top between 19 and 20 mm: 19.5 mm on average.
    let k = 20_000;
    let mut outline = vec![Point2::new(0.0, 0.0), Point2::new(0.06, 0.0)];
    outline.extend((0..k).map(|i| {
        let x = 0.06 - 0.06 * i as f64 / (k - 1) as f64;
        Point2::new(x, if i % 2 == 0 { 0.02 } else { 0.019 })
    }));
    let zigzag = part("zigzag", outline.clone()).expect("valid");
    let area = 0.06 * 0.0195;
    assert!(
        (zigzag.area_m2() - area).abs() < 1e-12,
        "{}",
        zigzag.area_m2()
    );
    assert!(Mechanics::new(&zigzag).ideal_forces().is_ok());
    // One tip pulled down through the bottom edge is found among them all.
    outline[5001].y = -0.001;
    let Err(err) = part("crossed", outline) else {
        panic!("a tip through the bottom edge must be refused");
    };
    assert!(
        matches!(err.kind(), PartErrorKind::SelfIntersecting { .. }),
        "{err}"
    );
}

#[test]
fn a_circle_of_a_hundred_thousand_vertices_is_refused_for_its_stable_states() {
    let n = 100_000;
    let circle: Vec<Point2<f64>> = (0..n)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            Point2::new(0.02 * t.cos(), 0.02 * t.sin())
        })
        .collect();
    let Err(err) = part("disc", circle) else {
        panic!("a fine circle must be refused");
    };
    assert!(
        matches!(err.kind(), PartErrorKind::TooManyStableStates(m) if *m > 64),
        "{err}"
    );
}
