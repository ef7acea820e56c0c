//! Support pressure between part and belt (DESIGN.md "Ideal forces"): the linear, no-tension
//! distribution whose resultant passes through the centre of mass, uniform when that is the
//! area centroid. It generalises the paper's uniform assumption 9 to an offset centre of mass.

use nalgebra::{Matrix3, Point2, Vector3};

use crate::Part;
use crate::error::GeomError;
use crate::quadrature::{self, Cell};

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

/// Splits the outline into about `cells` patches ([`quadrature::cells`]) and spreads the weight m·g over
/// them as p(r) = max(0, α + β·(r − g)) with Σ p·A = m·g and Σ p·A·(r − c) = 0 (resultant
/// through the centre of mass c; g is the centroid). Newton on (α, β); one step when no patch
/// clips (c inside the kern of the outline), a few more otherwise.
pub fn support_patches(part: &Part, cells: usize) -> Result<Vec<SupportPatch>, GeomError> {
    let cells = quadrature::cells(part.outline(), cells);
    let c = part.center_of_mass();
    let g = part.centroid();
    let scale = part.extent_m();
    // Nondimensional offsets keep the 3×3 system well conditioned.
    let from_g: Vec<Vector3<f64>> = cells
        .iter()
        .map(|k| {
            let d = (k.center_m - g) / scale;
            Vector3::new(1.0, d.x, d.y)
        })
        .collect();
    let from_c: Vec<Vector3<f64>> = cells
        .iter()
        .map(|k| {
            let d = (k.center_m - c) / scale;
            Vector3::new(1.0, d.x, d.y)
        })
        .collect();
    let area = part.area_m2();
    let pressure = |theta: &Vector3<f64>, i: usize| theta.dot(&from_g[i]).max(0.0);
    let residual = |theta: &Vector3<f64>| {
        let mut r = Vector3::new(-1.0, 0.0, 0.0);
        for (i, k) in cells.iter().enumerate() {
            r += from_c[i] * (pressure(theta, i) * k.area_m2 / area);
        }
        r
    };
    let mut theta = Vector3::new(1.0, 0.0, 0.0);
    let mut r = residual(&theta);
    for _ in 0..100 {
        if r.norm() < 1e-13 {
            break;
        }
        let mut jac = Matrix3::zeros();
        for (i, k) in cells.iter().enumerate() {
            if theta.dot(&from_g[i]) > 0.0 {
                jac += from_c[i] * from_g[i].transpose() * (k.area_m2 / area);
            }
        }
        let Some(step) = jac.lu().solve(&(-r)) else {
            break;
        };
        let mut t = 1.0;
        loop {
            let candidate = theta + step * t;
            let rc = residual(&candidate);
            if rc.norm() < r.norm() || t < 1e-6 {
                theta = candidate;
                r = rc;
                break;
            }
            t /= 2.0;
        }
    }
    if r.norm().is_nan() || r.norm() >= 1e-9 {
        return Err(GeomError::PressureDidNotConverge { residual: r.norm() });
    }
    let weight = part.mass_kg() * crate::GRAVITY_M_S2;
    Ok(cells
        .iter()
        .enumerate()
        .map(|(i, k): (usize, &Cell)| SupportPatch {
            center_m: k.center_m,
            area_m2: k.area_m2,
            normal_force_n: weight * pressure(&theta, i) * k.area_m2 / area,
        })
        .collect())
}
