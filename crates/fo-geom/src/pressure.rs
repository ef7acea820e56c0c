//! Support pressure between part and belt (DESIGN.md "Ideal forces"): the linear, no-tension
//! distribution whose resultant passes through the centre of mass, uniform when that is the
//! area centroid. It generalises the paper's uniform assumption 9 to an offset centre of mass.

use nalgebra::{Matrix3, Point2, Vector2, Vector3};

use crate::Part;
use crate::error::GeomError;
use crate::polygon::{self, Moments};
use crate::quadrature;

/// One support patch of the part: where it is and how hard it presses on the belt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportPatch {
    /// Patch centre (m, part frame).
    pub center_m: Point2<f64>,
    /// Patch area (m²).
    pub area_m2: f64,
    /// Normal force the patch carries (N); the patches sum to m·g.
    pub normal_force_n: f64,
}

/// The pressure p(q) = max(0, a + b·q), q = (r − c)/L (c the centre of mass, L the part's
/// extent), in units of the mean pressure m·g/A.
#[derive(Debug, Clone, Copy)]
struct Linear {
    a: f64,
    b: Vector2<f64>,
}

impl Linear {
    fn at(&self, q: &Vector2<f64>) -> f64 {
        (self.a + self.b.dot(q)).max(0.0)
    }
}

/// Splits the outline's loaded region into about `cells` patches ([`quadrature::cells`]) and
/// spreads the weight m·g over them as p(r) = max(0, a + b·(r − c)) with ∫p dA = m·g and
/// ∫p·(r − c) dA = 0 (resultant through the centre of mass c).
///
/// (a, b) are found by Newton's method on the exact integrals over the triangulated outline
/// clipped to p > 0 (the Jacobian is the moment matrix of the loaded region), so the loaded
/// region is exact however small it is; the patches then cover only that region, and a last
/// Newton step on the patches themselves makes their resultant pass through c exactly. An
/// outline of more than [`quadrature::GRID_QUADRATURE_VERTICES`] vertices is clipped whole
/// (exact as an area integral) and its patches are [`quadrature::grid_cells`].
pub fn support_patches(part: &Part, cells: usize) -> Result<Vec<SupportPatch>, GeomError> {
    let c = part.center_of_mass();
    let scale = part.extent_m();
    let area = part.area_m2();
    let to_q = |p: &Point2<f64>| Point2::from((p - c) / scale);
    let outline_q: Vec<Point2<f64>> = part.outline().iter().map(to_q).collect();
    // A fine outline is one piece (its clips are exact as area integrals, see
    // [`quadrature::grid_cells`]); a coarse one, its triangles.
    let grid = outline_q.len() > quadrature::GRID_QUADRATURE_VERTICES;
    let triangles: Vec<[Point2<f64>; 3]> = if grid {
        Vec::new()
    } else {
        polygon::triangulate(part.outline())
            .iter()
            .map(|t| [to_q(&t[0]), to_q(&t[1]), to_q(&t[2])])
            .collect()
    };
    let pieces: Vec<&[Point2<f64>]> = if grid {
        vec![&outline_q]
    } else {
        triangles.iter().map(|t| &t[..]).collect()
    };
    let area_q = area / (scale * scale);

    // Exact solve over the clipped triangles.
    let exact = |p: &Linear| {
        let mut m = Moments {
            area: 0.0,
            first: Vector2::zeros(),
            second: nalgebra::Matrix2::zeros(),
        };
        for t in &pieces {
            let clipped = polygon::clip_positive(t, p.a, &p.b);
            let k = polygon::moments(&clipped);
            m.area += k.area;
            m.first += k.first;
            m.second += k.second;
        }
        // R = ∫ p [1; q] dA / A − [1; 0; 0]; J = ∫_{p>0} [1; q][1, qᵀ] dA / A.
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
        let residual = jac * Vector3::new(p.a, p.b.x, p.b.y) - Vector3::new(1.0, 0.0, 0.0);
        (residual, jac)
    };
    let linear = newton(
        Linear {
            a: 1.0,
            b: Vector2::zeros(),
        },
        exact,
    )?;

    // Patches over the loaded region only.
    let cells = if grid {
        quadrature::grid_cells(
            &polygon::clip_positive(&outline_q, linear.a, &linear.b),
            cells,
        )
    } else {
        loaded_cells(&triangles, &linear, cells)
    };
    let cell_area_q: Vec<f64> = cells.iter().map(|k| k.area_m2).collect();
    let discrete = |p: &Linear| {
        let mut residual = Vector3::new(-1.0, 0.0, 0.0);
        let mut jac = Matrix3::zeros();
        for (k, w) in cells.iter().zip(&cell_area_q) {
            let q = k.center_m.coords;
            let x = Vector3::new(1.0, q.x, q.y);
            residual += x * (p.at(&q) * w / area_q);
            if p.a + p.b.dot(&q) > 0.0 {
                jac += x * x.transpose() * (w / area_q);
            }
        }
        (residual, jac)
    };
    let linear = newton(linear, discrete)?;

    let weight = part.mass_kg() * crate::GRAVITY_M_S2;
    Ok(cells
        .iter()
        .map(|k| SupportPatch {
            center_m: c + k.center_m.coords * scale,
            area_m2: k.area_m2 * scale * scale,
            normal_force_n: weight * linear.at(&k.center_m.coords) * k.area_m2 / area_q,
        })
        .collect())
}

/// About `target` cells over the part of `triangles` where `linear` is positive.
fn loaded_cells(
    triangles: &[[Point2<f64>; 3]],
    linear: &Linear,
    target: usize,
) -> Vec<quadrature::Cell> {
    let loaded: Vec<[Point2<f64>; 3]> = triangles
        .iter()
        .flat_map(|t| {
            let poly = polygon::clip_positive(t, linear.a, &linear.b);
            (1..poly.len().saturating_sub(1))
                .map(move |k| [poly[0], poly[k], poly[k + 1]])
                .collect::<Vec<_>>()
        })
        .filter(|t| polygon::signed_area(t) > 0.0)
        .collect();
    quadrature::cells_of_triangles(&loaded, target)
}

/// Damped Newton on the 3×3 balance equations, from `start`.
fn newton(
    start: Linear,
    eval: impl Fn(&Linear) -> (Vector3<f64>, Matrix3<f64>),
) -> Result<Linear, GeomError> {
    let mut p = start;
    let (mut r, mut jac) = eval(&p);
    for _ in 0..100 {
        if r.norm() < 1e-13 {
            break;
        }
        let Some(step) = jac.lu().solve(&(-r)) else {
            break;
        };
        let mut t = 1.0;
        loop {
            let candidate = Linear {
                a: p.a + step.x * t,
                b: p.b + Vector2::new(step.y, step.z) * t,
            };
            let (rc, jc) = eval(&candidate);
            if rc.norm() < r.norm() || t < 1e-6 {
                (p, r, jac) = (candidate, rc, jc);
                break;
            }
            t /= 2.0;
        }
    }
    if r.norm().is_nan() || r.norm() >= 1e-9 {
        return Err(GeomError::PressureDidNotConverge { residual: r.norm() });
    }
    Ok(p)
}
