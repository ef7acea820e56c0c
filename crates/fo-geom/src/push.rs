//! The push model (paper §4.1, §4.3; DESIGN.md "Frames, signs and units"): the radius
//! function, stable states with their basins, the push function and the rotation direction.

use std::f64::consts::TAU;

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::angle::{unit, wrap_2pi};
use crate::error::GeomError;
use crate::{Part, symmetry};

/// Angles closer than this to a basin boundary or a stable angle are treated as on it (rad).
pub const ANGLE_TOLERANCE_RAD: f64 = 1e-9;
/// A stable edge's foot point must lie this far (as a fraction of the edge) inside the edge.
const FOOT_MARGIN: f64 = 1e-9;

/// Rotation direction of the part in the world, viewed from above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// Clockwise: the facing angle φ increases during the push.
    Cw,
    /// Counter-clockwise: the facing angle φ decreases during the push.
    Ccw,
}

impl Rotation {
    /// Both directions, CW first.
    pub const BOTH: [Rotation; 2] = [Rotation::Cw, Rotation::Ccw];

    /// `"cw"` or `"ccw"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Cw => "cw",
            Self::Ccw => "ccw",
        }
    }

    /// The other direction.
    #[must_use]
    pub fn opposite(self) -> Self {
        match self {
            Self::Cw => Self::Ccw,
            Self::Ccw => Self::Cw,
        }
    }

    /// The direction a landing with this contact-location jump along the fence reveals
    /// (DESIGN.md "Contact before landing"): a CW landing jumps towards +y, a CCW landing
    /// towards −y. `None` for a zero or NaN jump (m).
    #[must_use]
    pub fn from_jump(jump_m: f64) -> Option<Self> {
        if jump_m > 0.0 {
            Some(Self::Cw)
        } else if jump_m < 0.0 {
            Some(Self::Ccw)
        } else {
            None
        }
    }
}

impl std::fmt::Display for Rotation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The open interval of facing angles that push onto one stable state (paper §4.3): the part
/// below ψ arrives CW, the part above ψ arrives CCW (its two sensor resting ranges).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basin {
    /// Lower limit (rad): the maximum of r below ψ, unwrapped so that `lo_rad < psi_rad`.
    pub lo_rad: f64,
    /// Upper limit (rad): the maximum of r above ψ, unwrapped so that `psi_rad < hi_rad`.
    pub hi_rad: f64,
}

/// A stable state: a hull edge whose foot point from the centre of mass lies strictly inside it.
#[derive(Debug, Clone, PartialEq)]
pub struct StableState {
    /// Index 0..n−1, in increasing ψ.
    pub id: usize,
    /// Stable facing angle ψ ∈ [0, 2π): the edge's outward normal (rad).
    pub psi_rad: f64,
    /// Edge endpoints (m) in counter-clockwise hull order: `[first, second]`.
    pub edge_m: [Point2<f64>; 2],
    /// Index of the edge in the hull (edge `e` runs from hull vertex `e` to `e + 1`).
    pub hull_edge: usize,
    /// Facing angles that push onto this state.
    pub basin: Basin,
}

impl StableState {
    /// The vertex touching the fence just before the edge lands (DESIGN.md "Contact before
    /// landing"): arriving CW the edge's first endpoint, arriving CCW its second.
    #[must_use]
    pub fn contact_vertex(&self, arrival: Rotation) -> Point2<f64> {
        match arrival {
            Rotation::Cw => self.edge_m[0],
            Rotation::Ccw => self.edge_m[1],
        }
    }

    /// Edge length (m).
    #[must_use]
    pub fn edge_length_m(&self) -> f64 {
        (self.edge_m[1] - self.edge_m[0]).norm()
    }

    /// How far the contact jumps along the fence when the edge lands after arriving in
    /// `arrival` (m, ≥ 0; paper §7.1.2): from the contact vertex to the foot of the centre of
    /// mass `center_of_mass_m` on the edge.
    #[must_use]
    pub fn landing_jump_m(&self, arrival: Rotation, center_of_mass_m: Point2<f64>) -> f64 {
        let [a, b] = self.edge_m;
        let along = b - a;
        let len = along.norm();
        if len == 0.0 {
            return 0.0;
        }
        let u = along / len;
        let foot = a + u * (center_of_mass_m - a).dot(&u);
        (self.contact_vertex(arrival) - foot).norm()
    }

    /// The sensor resting range of this state for an arrival direction (paper Def. 4.7), as an
    /// open interval of facing angles `(lo, hi)` (rad, unwrapped, `lo < hi`).
    #[must_use]
    pub fn resting_range(&self, arrival: Rotation) -> (f64, f64) {
        match arrival {
            Rotation::Cw => (self.basin.lo_rad, self.psi_rad),
            Rotation::Ccw => (self.psi_rad, self.basin.hi_rad),
        }
    }
}

/// A hull edge that is not stable: the part rolls over it.
#[derive(Debug, Clone, PartialEq)]
pub struct UnstableEdge {
    /// Index of the edge in the hull.
    pub hull_edge: usize,
    /// Edge endpoints (m) in counter-clockwise hull order.
    pub edge_m: [Point2<f64>; 2],
    /// The edge's outward normal (rad, in [0, 2π)).
    pub normal_rad: f64,
}

/// Outcome of one push from a facing angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PushOutcome {
    /// The stable state the part lands on.
    pub state: usize,
    /// Rotation direction, or `None` when the part met the fence flat on the stable edge.
    pub direction: Option<Rotation>,
}

/// The push mechanics of a part: everything the planner needs from its geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct PushModel {
    hull: Vec<Point2<f64>>,
    center_of_mass: Point2<f64>,
    states: Vec<StableState>,
    unstable_edges: Vec<UnstableEdge>,
    period_count: usize,
}

/// Outward normal angle (rad, [0, 2π)) of hull edge `e` of a counter-clockwise hull.
fn edge_normal(hull: &[Point2<f64>], e: usize) -> f64 {
    let d = hull[(e + 1) % hull.len()] - hull[e];
    wrap_2pi(f64::atan2(-d.x, d.y))
}

/// Indices of the stable hull edges of a counter-clockwise hull for centre of mass `c`: those
/// whose foot point from `c` lies strictly inside the edge (DESIGN.md "Stable state").
pub(crate) fn stable_edges(hull: &[Point2<f64>], c: Point2<f64>) -> Vec<usize> {
    let k = hull.len();
    (0..k)
        .filter(|&e| {
            let a = hull[e];
            let d = hull[(e + 1) % k] - a;
            let s = (c - a).dot(&d) / d.norm_squared();
            s > FOOT_MARGIN && s < 1.0 - FOOT_MARGIN
        })
        .collect()
}

impl PushModel {
    /// Builds the push model of a validated part.
    #[must_use]
    pub fn new(part: &Part) -> Self {
        Self::from_hull(part.hull().to_vec(), part.center_of_mass())
    }

    /// Builds the push model from a counter-clockwise convex hull (m) with no collinear
    /// vertices and a centre of mass strictly inside it (as [`Part`] guarantees).
    fn from_hull(hull: Vec<Point2<f64>>, c: Point2<f64>) -> Self {
        let k = hull.len();
        let mut edges = stable_edges(&hull, c);
        edges.sort_by(|&a, &b| edge_normal(&hull, a).total_cmp(&edge_normal(&hull, b)));
        let n = edges.len();
        // The maximum of r between consecutive stable edges e and e' is at the direction of the
        // farthest vertex among hull vertices e+1 ..= e' (r is unimodal there, and r ≥ |v − c|
        // at v's own direction for every vertex v of the range).
        let max_after: Vec<f64> = (0..n)
            .map(|j| {
                let e = edges[j];
                let e_next = edges[(j + 1) % n];
                let count = if n == 1 { k } else { (e_next + k - e) % k };
                let far = (1..=count)
                    .map(|s| hull[(e + s) % k])
                    .max_by(|a, b| (a - c).norm_squared().total_cmp(&(b - c).norm_squared()))
                    .unwrap_or(hull[(e + 1) % k]); // ok: count ≥ 1
                let v = far - c;
                f64::atan2(v.y, v.x)
            })
            .collect();
        let states: Vec<StableState> = (0..n)
            .map(|j| {
                let e = edges[j];
                let psi = edge_normal(&hull, e);
                let hi = psi + wrap_2pi(max_after[j] - psi);
                let lo = psi - wrap_2pi(psi - max_after[(j + n - 1) % n]);
                StableState {
                    id: j,
                    psi_rad: psi,
                    edge_m: [hull[e], hull[(e + 1) % k]],
                    hull_edge: e,
                    basin: Basin {
                        lo_rad: lo,
                        hi_rad: hi,
                    },
                }
            })
            .collect();
        let unstable_edges = (0..k)
            .filter(|e| !edges.contains(e))
            .map(|e| UnstableEdge {
                hull_edge: e,
                edge_m: [hull[e], hull[(e + 1) % k]],
                normal_rad: edge_normal(&hull, e),
            })
            .collect();
        let period_count = symmetry::period_count(&states);
        Self {
            hull,
            center_of_mass: c,
            states,
            unstable_edges,
            period_count,
        }
    }

    /// Stable states in increasing ψ.
    #[must_use]
    pub fn states(&self) -> &[StableState] {
        &self.states
    }

    /// Number of stable states n.
    #[must_use]
    pub fn n(&self) -> usize {
        self.states.len()
    }

    /// One stable state.
    pub fn state(&self, id: usize) -> Result<&StableState, GeomError> {
        self.states.get(id).ok_or(GeomError::NoSuchState {
            index: id,
            n: self.n(),
        })
    }

    /// Hull edges that are not stable.
    #[must_use]
    pub fn unstable_edges(&self) -> &[UnstableEdge] {
        &self.unstable_edges
    }

    /// Number p of periods of the push function (1 when it has no symmetry), paper §4.1.
    #[must_use]
    pub fn period_count(&self) -> usize {
        self.period_count
    }

    /// Convex hull (m), counter-clockwise.
    #[must_use]
    pub fn hull(&self) -> &[Point2<f64>] {
        &self.hull
    }

    /// Centre of mass (m).
    #[must_use]
    pub fn center_of_mass(&self) -> Point2<f64> {
        self.center_of_mass
    }

    /// The smallest jump of the contact along the fence at any landing (m): over every state
    /// and arrival direction, [`StableState::landing_jump_m`]. A step detector that cannot see
    /// a jump this small may miss a landing.
    #[must_use]
    pub fn smallest_landing_jump_m(&self) -> f64 {
        self.smallest_landing_jump_above_m(0.0)
    }

    /// The smallest landing jump of at least `floor_m` (m; infinite when there is none): the
    /// smallest a detector whose jump floor is `floor_m` can be asked to see.
    #[must_use]
    pub fn smallest_landing_jump_above_m(&self, floor_m: f64) -> f64 {
        self.states
            .iter()
            .flat_map(|s| {
                [Rotation::Cw, Rotation::Ccw].map(|d| s.landing_jump_m(d, self.center_of_mass))
            })
            .filter(|&j| j >= floor_m)
            .fold(f64::INFINITY, f64::min)
    }

    /// The hull vertex supporting the fence at facing angle φ, as an offset from the centre of
    /// mass (m): the argmax of (v − c)·(cos φ, sin φ).
    fn support(&self, phi_rad: f64) -> Vector2<f64> {
        let u = unit(phi_rad);
        self.hull
            .iter()
            .map(|v| v - self.center_of_mass)
            .max_by(|a, b| a.dot(&u).total_cmp(&b.dot(&u)))
            .unwrap_or_else(Vector2::zeros) // ok: a validated hull has ≥ 3 vertices
    }

    /// Radius function r(φ) = max over hull vertices v of (v − c)·(cos φ, sin φ) (m), paper
    /// Def. 4.1: the distance from the centre of mass to the fence at facing angle φ (rad).
    #[must_use]
    pub fn radius(&self, phi_rad: f64) -> f64 {
        self.support(phi_rad).dot(&unit(phi_rad))
    }

    /// dr/dφ (m/rad) = (v* − c)·(−sin φ, cos φ) for the supporting vertex v*.
    #[must_use]
    pub fn radius_derivative(&self, phi_rad: f64) -> f64 {
        let d = self.support(phi_rad);
        d.dot(&Vector2::new(-phi_rad.sin(), phi_rad.cos()))
    }

    /// Width (diameter) function w(φ) = r(φ) + r(φ + π) (m): the part's extent across the fence.
    #[must_use]
    pub fn width(&self, phi_rad: f64) -> f64 {
        self.radius(phi_rad) + self.radius(phi_rad + std::f64::consts::PI)
    }

    /// Width across the fence when lying on state `id` (m), the diameter sensor's reading.
    pub fn state_width(&self, id: usize) -> Result<f64, GeomError> {
        Ok(self.width(self.state(id)?.psi_rad))
    }

    /// The state whose basin contains φ and where φ sits in it: `(state, φ unwrapped into the
    /// basin)`. Boundary angles are reported as an error.
    fn locate(&self, phi_rad: f64) -> Result<(usize, f64), GeomError> {
        if !phi_rad.is_finite() {
            return Err(GeomError::NonFiniteAngle(phi_rad));
        }
        // Wrap first: subtracting a basin limit from a huge angle would lose the limit.
        let phi_rad = wrap_2pi(phi_rad);
        let n = self.n();
        for (j, s) in self.states.iter().enumerate() {
            let width = s.basin.hi_rad - s.basin.lo_rad;
            let offset = wrap_2pi(phi_rad - s.basin.lo_rad);
            let near_lo = offset < ANGLE_TOLERANCE_RAD || TAU - offset < ANGLE_TOLERANCE_RAD;
            if near_lo {
                return Err(GeomError::OnBasinBoundary {
                    facing_deg: wrap_2pi(phi_rad).to_degrees(),
                    below: (j + n - 1) % n,
                    above: j,
                });
            }
            if offset < width - ANGLE_TOLERANCE_RAD {
                return Ok((j, s.basin.lo_rad + offset));
            }
            if offset <= width + ANGLE_TOLERANCE_RAD {
                return Err(GeomError::OnBasinBoundary {
                    facing_deg: wrap_2pi(phi_rad).to_degrees(),
                    below: j,
                    above: (j + 1) % n,
                });
            }
        }
        // The basins tile the circle; only round-off can get here.
        Err(GeomError::OnBasinBoundary {
            facing_deg: wrap_2pi(phi_rad).to_degrees(),
            below: 0,
            above: 0,
        })
    }

    /// Push function with rotation direction (paper Def. 4.2–4.3): the state a push from facing
    /// angle φ (rad) lands on, and which way the part turns (`None` when it meets the fence
    /// flat on that state's edge, within [`ANGLE_TOLERANCE_RAD`]).
    pub fn push(&self, phi_rad: f64) -> Result<PushOutcome, GeomError> {
        let (state, phi) = self.locate(phi_rad)?;
        let psi = self.states[state].psi_rad;
        let direction = if (phi - psi).abs() <= ANGLE_TOLERANCE_RAD {
            None
        } else if phi < psi {
            Some(Rotation::Cw) // φ increases towards ψ
        } else {
            Some(Rotation::Ccw)
        };
        Ok(PushOutcome { state, direction })
    }

    /// The final facing angle f_p(φ) = ψ of the state a push from φ lands on (rad).
    pub fn push_angle(&self, phi_rad: f64) -> Result<f64, GeomError> {
        Ok(self.states[self.push(phi_rad)?.state].psi_rad)
    }

    /// The facing angle of the next push after rotating state `from` CCW by θ (rad):
    /// φ = ψ_from − θ (DESIGN.md "Action").
    pub fn facing_after_action(&self, from: usize, theta_rad: f64) -> Result<f64, GeomError> {
        Ok(wrap_2pi(self.state(from)?.psi_rad - theta_rad))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(points: &[[f64; 2]], com: Option<[f64; 2]>) -> PushModel {
        let spec = crate::PartSpec {
            name: "t".into(),
            outline_m: points.iter().map(|p| Point2::new(p[0], p[1])).collect(),
            center_of_mass_m: com.map(|c| Point2::new(c[0], c[1])),
            mass_kg: 1.0,
            friction: 0.5,
        };
        PushModel::new(&Part::new(spec).expect("valid part"))
    }

    #[test]
    fn rectangle_states_and_basins() {
        // 0.04 × 0.02 m rectangle, centroid at the origin.
        let m = model(
            &[[-0.02, -0.01], [0.02, -0.01], [0.02, 0.01], [-0.02, 0.01]],
            None,
        );
        assert_eq!(m.n(), 4);
        let psi: Vec<f64> = m.states().iter().map(|s| s.psi_rad.to_degrees()).collect();
        for (got, want) in psi.iter().zip([0.0, 90.0, 180.0, 270.0]) {
            assert!((got - want).abs() < 1e-9, "{psi:?}");
        }
        // Basin of the long side facing +y (ψ = 90°) spans between the corner directions.
        let corner = (0.01_f64).atan2(0.02).to_degrees(); // 26.57°
        let b = m.states()[1].basin;
        assert!((b.lo_rad.to_degrees() - corner).abs() < 1e-9);
        assert!((b.hi_rad.to_degrees() - (180.0 - corner)).abs() < 1e-9);
        assert_eq!(m.period_count(), 2);
        // Radius at a stable angle is the half-width; width is the full side.
        assert!((m.radius(std::f64::consts::FRAC_PI_2) - 0.01).abs() < 1e-15);
        assert!((m.state_width(0).unwrap() - 0.04).abs() < 1e-15);
    }

    #[test]
    fn landing_jumps_are_half_edges_for_a_centred_rectangle() {
        // Centroid at the origin: the jump is half the landing edge, whichever way it lands;
        // with the centre of mass 5 mm off along x, the long edges' jumps are 15 and 25 mm.
        let rect = [[-0.02, -0.01], [0.02, -0.01], [0.02, 0.01], [-0.02, 0.01]];
        let m = model(&rect, None);
        for s in m.states() {
            for d in [Rotation::Cw, Rotation::Ccw] {
                let half = 0.5 * s.edge_length_m();
                assert!((s.landing_jump_m(d, m.center_of_mass()) - half).abs() < 1e-15);
            }
        }
        assert!((m.smallest_landing_jump_m() - 0.01).abs() < 1e-15);
        let m = model(&rect, Some([0.005, 0.0]));
        let long = &m.states()[1];
        let mut jumps =
            [Rotation::Cw, Rotation::Ccw].map(|d| long.landing_jump_m(d, m.center_of_mass()));
        jumps.sort_by(f64::total_cmp);
        assert!(
            (jumps[0] - 0.015).abs() < 1e-12 && (jumps[1] - 0.025).abs() < 1e-12,
            "{jumps:?}"
        );
        assert!((m.smallest_landing_jump_m() - 0.01).abs() < 1e-12);
    }

    #[test]
    fn push_directions_follow_the_sign_convention() {
        let m = model(
            &[[-0.02, -0.01], [0.02, -0.01], [0.02, 0.01], [-0.02, 0.01]],
            None,
        );
        let out = m.push(80f64.to_radians()).unwrap();
        assert_eq!(
            out,
            PushOutcome {
                state: 1,
                direction: Some(Rotation::Cw)
            }
        );
        let out = m.push(100f64.to_radians()).unwrap();
        assert_eq!(
            out,
            PushOutcome {
                state: 1,
                direction: Some(Rotation::Ccw)
            }
        );
        let out = m.push(90f64.to_radians()).unwrap();
        assert_eq!(out.direction, None);
        let corner = (0.01_f64).atan2(0.02);
        assert!(matches!(
            m.push(corner),
            Err(GeomError::OnBasinBoundary { .. })
        ));
    }
}
