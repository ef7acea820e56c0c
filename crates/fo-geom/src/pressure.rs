//! Support pressure between part and belt (DESIGN.md "Ideal forces"): the linear, no-tension
//! distribution whose resultant passes through the centre of mass, uniform when that is the
//! area centroid. It generalises the paper's uniform assumption 9 to an offset centre of mass.

use nalgebra::{Matrix3, Point2, Vector2, Vector3};

use crate::Part;
use crate::error::GeomError;
use crate::polygon;
use crate::quadrature;

/// One support patch of the part: where it is and how hard it presses on the belt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportPatch {
    /// Where the patch's normal force acts (m, part frame): its pressure-weighted centroid.
    pub center_m: Point2<f64>,
    /// Patch area (m²).
    pub area_m2: f64,
    /// Normal force the patch carries (N); the patches sum to m·g.
    pub normal_force_n: f64,
}

/// The support pressure of a part, p(r) = max(0, a + b·(r − c)/L)·m·g/A (c the centre of mass,
/// L the part's extent, A its area), with ∫p dA = m·g and ∫p·(r − c) dA = 0 (resultant through
/// c), and the region where it is positive.
///
/// (a, b) are found by Newton's method on the exact integrals over the outline clipped to p > 0
/// (the Jacobian is the moment matrix of the loaded region), so the loaded region is exact
/// however small it is and however many vertices the outline has.
#[derive(Debug, Clone, PartialEq)]
pub struct Pressure {
    center_of_mass_m: Point2<f64>,
    scale_m: f64,
    mean_pa: f64,
    a: f64,
    b: Vector2<f64>,
    /// The loaded region's boundary, in q = (r − c)/L, counter-clockwise.
    loaded_q: Vec<Vector2<f64>>,
    /// Its area in q-units.
    area_q: f64,
}

impl Pressure {
    /// The pressure under `part`.
    pub fn new(part: &Part) -> Result<Self, GeomError> {
        let c = part.center_of_mass();
        let scale_m = part.extent_m();
        let outline_q: Vec<Vector2<f64>> =
            part.outline().iter().map(|p| (p - c) / scale_m).collect();
        let area_q = part.area_m2() / (scale_m * scale_m);
        // R = ∫ p [1; q] dA / A − [1; 0; 0]; J = ∫_{p>0} [1; q][1, qᵀ] dA / A.
        let balance = |a: f64, b: &Vector2<f64>| {
            let m = moments_q(&clip_positive(&outline_q, a, b));
            let jac = Matrix3::new(
                m.area,
                m.first.x,
                m.first.y, //
                m.first.x,
                m.second[(0, 0)],
                m.second[(0, 1)], //
                m.first.y,
                m.second[(1, 0)],
                m.second[(1, 1)],
            ) / area_q;
            let residual = jac * Vector3::new(a, b.x, b.y) - Vector3::new(1.0, 0.0, 0.0);
            (residual, jac)
        };
        let (a, b) = newton(balance)?;
        let loaded_q = clip_positive(&outline_q, a, &b);
        let area_q = moments_q(&loaded_q).area;
        Ok(Self {
            center_of_mass_m: c,
            scale_m,
            mean_pa: part.mass_kg() * crate::GRAVITY_M_S2 / part.area_m2(),
            a,
            b,
            loaded_q,
            area_q,
        })
    }

    /// The pressure at `point_m` (part frame, m), in Pa (N/m²); zero off the loaded region's
    /// half-plane. (It does not test whether the point is on the part.)
    #[must_use]
    pub fn at_pa(&self, point_m: Point2<f64>) -> f64 {
        let q = (point_m - self.center_of_mass_m) / self.scale_m;
        self.mean_pa * (self.a + self.b.dot(&q)).max(0.0)
    }

    /// The gradient of the pressure over the loaded region (Pa/m): there
    /// p(r) = p(c) + ∇p·(r − c), c the centre of mass.
    #[must_use]
    pub fn gradient_pa_m(&self) -> Vector2<f64> {
        self.b * (self.mean_pa / self.scale_m)
    }

    /// The loaded region (p > 0) as the outline clipped by the pressure's half-plane (m, part
    /// frame, counter-clockwise). For a non-convex outline cut in several pieces the boundary
    /// runs back and forth along the cut between them: area integrals over it are those of the
    /// region.
    #[must_use]
    pub fn loaded_region_m(&self) -> Vec<Point2<f64>> {
        self.loaded_q
            .iter()
            .map(|q| self.center_of_mass_m + q * self.scale_m)
            .collect()
    }

    /// Area of the loaded region (m²).
    #[must_use]
    pub fn loaded_area_m2(&self) -> f64 {
        self.area_q * self.scale_m * self.scale_m
    }

    /// The loaded region in q = (r − c)/L (crate use: the limit surface integrates there).
    pub(crate) fn loaded_q(&self) -> &[Vector2<f64>] {
        &self.loaded_q
    }

    /// (a, b) of p = (a + b·q)·m·g/A in q = (r − c)/L.
    pub(crate) fn linear_q(&self) -> (f64, Vector2<f64>) {
        (self.a, self.b)
    }
}

/// Splits the part's loaded region into about `cells` patches ([`quadrature::cells`]: squares
/// of one size clipped to the region, so no patch is larger than the grid's square however the
/// outline is drawn) and gives each the normal force N = ∫p dA over it, at the point where
/// that force acts, ∫p·r dA / N. p is linear on every patch, so N = p(g)·area (g the centroid)
/// and ∫p·r dA = N·g + S·∇p (S the second moment about g): the patches carry m·g with their
/// resultant through the centre of mass exactly, up to round-off.
pub fn support_patches(part: &Part, cells: usize) -> Result<Vec<SupportPatch>, GeomError> {
    let pressure = Pressure::new(part)?;
    let gradient_pa_m = pressure.gradient_pa_m();
    Ok(quadrature::cells(&pressure.loaded_region_m(), cells)
        .iter()
        .filter_map(|k| {
            let normal_force_n = pressure.at_pa(k.center_m) * k.area_m2;
            (normal_force_n > 0.0).then(|| SupportPatch {
                center_m: k.center_m + k.second_moment_m4 * gradient_pa_m / normal_force_n,
                area_m2: k.area_m2,
                normal_force_n,
            })
        })
        .collect())
}

/// The part of `poly` where `a + b·q` is positive (Sutherland–Hodgman against one half-plane);
/// counter-clockwise in, counter-clockwise out. For a non-convex polygon cut in several pieces
/// the output joins them along the cut line, back and forth: a boundary whose line integrals,
/// and so area integrals by Green's theorem, are those of the clipped region.
pub(crate) fn clip_positive(poly: &[Vector2<f64>], a: f64, b: &Vector2<f64>) -> Vec<Vector2<f64>> {
    let n = poly.len();
    let value = |p: &Vector2<f64>| a + b.dot(p);
    let mut out = Vec::with_capacity(n + 2);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (vp, vq) = (value(&p), value(&q));
        if vp > 0.0 {
            out.push(p);
        }
        if (vp > 0.0) != (vq > 0.0) {
            let t = vp / (vp - vq);
            out.push(p + (q - p) * t);
        }
    }
    out
}

/// [`polygon::moments`] of a polygon given as offsets.
fn moments_q(poly: &[Vector2<f64>]) -> polygon::Moments {
    let points: Vec<Point2<f64>> = poly.iter().map(|v| Point2::from(*v)).collect();
    polygon::moments(&points)
}

/// Damped Newton on the 3×3 balance equations, from the uniform pressure (a, b) = (1, 0).
fn newton(
    eval: impl Fn(f64, &Vector2<f64>) -> (Vector3<f64>, Matrix3<f64>),
) -> Result<(f64, Vector2<f64>), GeomError> {
    let (mut a, mut b) = (1.0, Vector2::zeros());
    let (mut r, mut jac) = eval(a, &b);
    for _ in 0..100 {
        if r.norm() < 1e-13 {
            break;
        }
        let Some(step) = jac.lu().solve(&(-r)) else {
            break;
        };
        let mut t = 1.0;
        loop {
            let (ca, cb) = (a + step.x * t, b + Vector2::new(step.y, step.z) * t);
            let (rc, jc) = eval(ca, &cb);
            if rc.norm() < r.norm() || t < 1e-6 {
                (a, b, r, jac) = (ca, cb, rc, jc);
                break;
            }
            t /= 2.0;
        }
    }
    if r.norm().is_nan() || r.norm() >= 1e-9 {
        return Err(GeomError::PressureDidNotConverge { residual: r.norm() });
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PartSpec;

    fn block(com: Option<Point2<f64>>) -> Part {
        Part::new(PartSpec {
            name: "block".into(),
            outline_m: vec![
                Point2::new(0.0, 0.0),
                Point2::new(0.04, 0.0),
                Point2::new(0.04, 0.02),
                Point2::new(0.0, 0.02),
            ],
            center_of_mass_m: com,
            mass_kg: 0.2,
            friction: 0.37,
        })
        .expect("valid")
    }

    #[test]
    fn uniform_under_the_centroid() {
        let p = Pressure::new(&block(None)).expect("pressure");
        let mean = 0.2 * crate::GRAVITY_M_S2 / 0.0008;
        for point in [Point2::new(0.001, 0.001), Point2::new(0.039, 0.019)] {
            assert!((p.at_pa(point) / mean - 1.0).abs() < 1e-12);
        }
        assert!((p.loaded_area_m2() - 0.0008).abs() < 1e-15);
    }

    #[test]
    fn a_centre_of_mass_near_a_corner_loads_a_triangle_with_the_rigid_bed_law() {
        // A linear pressure vanishing on a line that cuts a right-angle corner off: the loaded
        // region is a right triangle, and the resultant of a linear pressure falling from the
        // corner to zero at the hypotenuse lies at a quarter of the legs from the corner (its
        // pressure-weighted centroid, ∫x(1 − x/X − y/Y) over the triangle ÷ its load = X/4).
        let p = Pressure::new(&block(Some(Point2::new(0.002, 0.003)))).expect("pressure");
        let region = p.loaded_region_m();
        let m = polygon::moments(&region);
        assert!(m.area < 0.0008, "clipped: {}", m.area);
        // Legs X, Y of the triangle from its vertices on the axes.
        let x = region.iter().map(|v| v.x).fold(0.0, f64::max);
        let y = region.iter().map(|v| v.y).fold(0.0, f64::max);
        assert!(
            (x / 4.0 - 0.002).abs() < 1e-12 && (y / 4.0 - 0.003).abs() < 1e-12,
            "{x} {y}"
        );
    }

    #[test]
    fn patches_carry_the_weight_through_the_centre_of_mass() {
        let part = block(Some(Point2::new(0.03, 0.006)));
        let patches = support_patches(&part, 300).expect("patches");
        let weight = 0.2 * crate::GRAVITY_M_S2;
        let total: f64 = patches.iter().map(|p| p.normal_force_n).sum();
        assert!((total / weight - 1.0).abs() < 1e-12);
        let c = part.center_of_mass();
        let moment: Vector2<f64> = patches
            .iter()
            .map(|p| (p.center_m - c) * p.normal_force_n)
            .sum();
        assert!(moment.norm() < 1e-12 * weight * 0.04, "{moment}");
        assert!(patches.iter().all(|p| p.normal_force_n >= 0.0));
    }
}
