//! Mass properties of a part for the rigid body: its mass and the polar moment of inertia of its
//! outline (uniform density) about the given centre of mass.

use fo_geom::{Part, polygon};

/// Polar moment of inertia (kg·m²) of the part's outline, uniform density m/A, about its centre
/// of mass c: I_c = (m/A)·(tr J_g + A·|c − g|²), J_g the outline's second moment of area about
/// its centroid g (parallel-axis theorem).
#[must_use]
pub fn polar_inertia_kg_m2(part: &Part) -> f64 {
    let j = polygon::central_second_moment(part.outline());
    let area = part.area_m2();
    let offset = part.center_of_mass() - part.centroid();
    part.mass_kg() / area * (j.trace() + area * offset.norm_squared())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fo_geom::PartSpec;
    use nalgebra::Point2;

    fn rect(w: f64, h: f64, com: Option<Point2<f64>>) -> Part {
        Part::new(PartSpec {
            name: "r".into(),
            outline_m: vec![
                Point2::new(0.0, 0.0),
                Point2::new(w, 0.0),
                Point2::new(w, h),
                Point2::new(0.0, h),
            ],
            center_of_mass_m: com,
            mass_kg: 0.3,
            friction: 0.4,
        })
        .expect("valid")
    }

    #[test]
    fn rectangle_about_its_centre() {
        let (w, h) = (0.04, 0.02);
        let i = polar_inertia_kg_m2(&rect(w, h, None));
        assert!((i - 0.3 * (w * w + h * h) / 12.0).abs() < 1e-15);
    }

    #[test]
    fn offset_centre_of_mass_adds_m_d_squared() {
        let (w, h) = (0.04, 0.02);
        let i = polar_inertia_kg_m2(&rect(w, h, Some(Point2::new(0.03, 0.01))));
        assert!((i - 0.3 * ((w * w + h * h) / 12.0 + 0.01 * 0.01)).abs() < 1e-15);
    }
}
