//! The limit surface of quasi-static sliding (paper §7.2.1, eq. 7–8): the friction wrench of a
//! planar motion, the motion whose wrench is parallel to a given applied wrench, and the ideal
//! fence force just before each stable edge lands.

use nalgebra::{Matrix2, Matrix3, Point2, Vector2, Vector3};

use std::sync::OnceLock;

use crate::Part;
use crate::angle::unit;
use crate::error::GeomError;
use crate::pressure::Pressure;
use crate::push::{PushModel, Rotation};
use crate::sliding;

/// Settings of the limit-surface inverse solve. The friction integrals themselves are exact
/// (closed forms over the loaded region's edges) and take no setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitSurfaceConfig {
    /// The inverse solve stops when the wrench found is within this angle of the one asked for
    /// (rad). Default 1e-9.
    pub tolerance_rad: f64,
    /// Newton iterations allowed for the inverse solve. Default 200.
    pub max_iterations: usize,
    /// The share of the support pressure that is uniform over the outline (the paper's
    /// assumption 9), the rest being the linear no-tension pressure of [`crate::pressure`]
    /// (in [0, 1]; default 0). A real part's pressure lies somewhere between: a flat part on a
    /// flat belt spreads its weight evenly, a warped one does not.
    pub uniform_share: f64,
}

impl Default for LimitSurfaceConfig {
    fn default() -> Self {
        Self {
            tolerance_rad: 1e-9,
            max_iterations: 200,
            uniform_share: 0.0,
        }
    }
}

/// A planar wrench in the part frame: force (N) and moment about the centre of mass (N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force (N).
    pub force_n: Vector2<f64>,
    /// Moment about the centre of mass, CCW positive (N·m).
    pub moment_nm: f64,
}

/// A planar rigid motion in the part frame: velocity of the centre of mass and angular velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist {
    /// Velocity of the centre of mass (m/s).
    pub velocity_m_s: Vector2<f64>,
    /// Angular velocity, CCW positive (rad/s).
    pub angular_rad_s: f64,
}

impl Twist {
    /// The centre of rotation (m, part frame), paper §7.2.1: r_c = c + (−v_y/ω, v_x/ω); `None`
    /// for a pure translation.
    #[must_use]
    pub fn center_of_rotation(&self, center_of_mass: Point2<f64>) -> Option<Point2<f64>> {
        (self.angular_rad_s != 0.0).then(|| {
            let v = self.velocity_m_s;
            center_of_mass + Vector2::new(-v.y, v.x) / self.angular_rad_s
        })
    }
}

/// The quasi-static motion that an applied wrench produces, with the friction wrench that
/// balances it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Direction of the motion (scale arbitrary).
    pub twist: Twist,
    /// Friction wrench of that motion (the applied wrench on the limit surface), a positive
    /// multiple of the applied wrench.
    pub wrench: Wrench,
}

/// Ideal fence forces for landing on one stable state (paper §7.2, Figure 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealForces {
    /// Force (N) just before landing when arriving clockwise.
    pub cw_n: f64,
    /// Force (N) just before landing when arriving counter-clockwise.
    pub ccw_n: f64,
}

impl IdealForces {
    /// The force for one arrival direction (N).
    #[must_use]
    pub fn for_direction(&self, direction: Rotation) -> f64 {
        match direction {
            Rotation::Cw => self.cw_n,
            Rotation::Ccw => self.ccw_n,
        }
    }
}

/// A quadrature point of the far-field rule: offset from the centre of mass in units of
/// `scale` and its friction weight μ·N (N), signed (the fan triangles of a non-convex region
/// overlap with both signs).
#[derive(Debug, Clone, Copy)]
struct Sample {
    q: Vector2<f64>,
    weight_n: f64,
}

/// One layer of the support pressure: a region and a friction weight linear over it.
#[derive(Debug, Clone)]
struct Layer {
    /// The region in q = (r − c)/scale, counter-clockwise.
    region_q: Vec<Vector2<f64>>,
    /// Friction weight per q-area: μ·w(q) = density·(a + b·q) (N per unit q-area).
    a: f64,
    b: Vector2<f64>,
}

/// The limit surface of one part: its loaded region and the friction it carries.
#[derive(Debug, Clone)]
pub struct LimitSurface {
    /// The pressure's layers: the linear pressure over its loaded region, and a uniform one
    /// over the whole outline where [`LimitSurfaceConfig::uniform_share`] asks for it. The
    /// friction integrals are linear in the pressure, so they are the layers' sums.
    layers: Vec<Layer>,
    /// Friction weight per q-area of a weight of 1 (N per unit q-area).
    density_n: f64,
    /// The far-field rule, built on first use.
    far: OnceLock<Vec<Sample>>,
    center_of_mass: Point2<f64>,
    scale_m: f64,
    sliding_friction_n: f64,
    config: LimitSurfaceConfig,
}

impl LimitSurface {
    /// Builds the limit surface of `part` with the pressure of [`crate::pressure`], a
    /// [`LimitSurfaceConfig::uniform_share`] of it uniform. Fails on a share outside [0, 1].
    pub fn new(part: &Part, config: &LimitSurfaceConfig) -> Result<Self, GeomError> {
        let share = config.uniform_share;
        if !(0.0..=1.0).contains(&share) {
            return Err(GeomError::BadUniformShare { share });
        }
        let pressure = Pressure::new(part)?;
        let scale_m = part.extent_m();
        let (a, b) = pressure.linear_q();
        // ∫ (a + b·q) dq = A/L² over the loaded region (the pressure's mean over the outline
        // is m·g/A), and ∫ 1 dq = A/L² over the outline: each layer carries its share of m·g.
        let area_q = part.area_m2() / (scale_m * scale_m);
        let mut layers = Vec::with_capacity(2);
        if share < 1.0 {
            layers.push(Layer {
                region_q: pressure.loaded_q().to_vec(),
                a: a * (1.0 - share),
                b: b * (1.0 - share),
            });
        }
        if share > 0.0 {
            let c = part.center_of_mass();
            layers.push(Layer {
                region_q: part.outline().iter().map(|p| (p - c) / scale_m).collect(),
                a: share,
                b: Vector2::zeros(),
            });
        }
        Ok(Self {
            layers,
            density_n: part.sliding_friction_n() / area_q,
            far: OnceLock::new(),
            center_of_mass: part.center_of_mass(),
            scale_m,
            sliding_friction_n: part.sliding_friction_n(),
            config: *config,
        })
    }

    /// μ·m·g (N): the friction of a pure translation, the largest force on the limit surface.
    #[must_use]
    pub fn sliding_friction_n(&self) -> f64 {
        self.sliding_friction_n
    }

    /// Nondimensional twist (v_x, v_y, ω·scale).
    fn to_nd(&self, t: &Twist) -> Vector3<f64> {
        Vector3::new(
            t.velocity_m_s.x,
            t.velocity_m_s.y,
            t.angular_rad_s * self.scale_m,
        )
    }

    /// Friction wrench F(V) = ∫ μw·Jᵀ·v̂ dq (J(q)ᵀ = [1 0; 0 1; −q_y q_x], v = J·V), the
    /// dissipated power P(V) = ∫ μw·|v| dq (F = ∇P) and, optionally, its Hessian, for a
    /// nondimensional twist V. Exact ([`Self::evaluate_rotation`]) unless the centre of rotation
    /// is far outside the part ([`Self::evaluate_far`]).
    fn evaluate(&self, v: &Vector3<f64>, with_hessian: bool) -> (Vector3<f64>, f64, Matrix3<f64>) {
        if v.z == 0.0 || v.xy().norm() > FAR_ROTATION_CENTER * v.z.abs() {
            self.evaluate_far(v, with_hessian)
        } else {
            self.evaluate_rotation(v, with_hessian)
        }
    }

    /// [`Self::evaluate`] through the closed forms of [`crate::sliding`]. With ω = V_z ≠ 0 the
    /// centre of rotation is q_c = (−V_y, V_x)/ω (paper §7.2.1) and, with d = q − q_c,
    /// v = ω·k̂×d, so v̂ = sgn(ω)·k̂×d/|d| and q × v̂ = sgn(ω)·(|d| + q_c·d/|d|):
    ///
    /// - F = sgn(ω)·(k̂ × ∫μw·d/|d|, ∫μw·|d| + q_c·∫μw·d/|d|),
    /// - P = |ω|·∫μw·|d|,
    /// - ∇²P = A·(∫μw·d dᵀ/|d|³)·Aᵀ/|ω| with Jᵀd = A·d, A = [1 0; 0 1; −q_cy q_cx]
    ///   (I − v̂v̂ᵀ = d̂d̂ᵀ in the plane).
    fn evaluate_rotation(
        &self,
        v: &Vector3<f64>,
        with_hessian: bool,
    ) -> (Vector3<f64>, f64, Matrix3<f64>) {
        let qc = Vector2::new(-v.y / v.z, v.x / v.z);
        let mut layers = self.layers.iter().map(|l| {
            // μw = density·(a + b·q) = α + β·d.
            let alpha = self.density_n * (l.a + l.b.dot(&qc));
            let beta = l.b * self.density_n;
            sliding::rotation_integrals(&l.region_q, &qc, alpha, &beta, with_hessian)
        });
        let Some(mut i) = layers.next() else {
            return (Vector3::zeros(), 0.0, Matrix3::zeros());
        };
        for more in layers {
            i.direction += more.direction;
            i.distance += more.distance;
            i.curvature += more.curvature;
        }
        let sign = v.z.signum();
        let m = i.direction;
        let wrench = Vector3::new(-m.y, m.x, i.distance + qc.dot(&m)) * sign;
        let power = v.z.abs() * i.distance;
        let hessian = if with_hessian {
            let a = nalgebra::Matrix3x2::new(1.0, 0.0, 0.0, 1.0, -qc.y, qc.x);
            a * i.curvature * a.transpose() / v.z.abs()
        } else {
            Matrix3::zeros()
        };
        (wrench, power, hessian)
    }

    /// [`Self::evaluate`] by a product Gauss rule on the fan of triangles from the centre of
    /// mass to the loaded region's edges, for a centre of rotation more than
    /// [`FAR_ROTATION_CENTER`] extents away (or a translation). There the integrand is analytic
    /// over the part, and the 5 × 5 collapsed Gauss–Legendre rule (exact to degree 8) is accurate
    /// to about (1/[`FAR_ROTATION_CENTER`])⁹ relative, where the closed forms would lose digits
    /// to cancellation between edges that are all about equally far.
    fn evaluate_far(
        &self,
        v: &Vector3<f64>,
        with_hessian: bool,
    ) -> (Vector3<f64>, f64, Matrix3<f64>) {
        evaluate_samples(self.far_samples(), v, with_hessian)
    }

    /// The far-field rule's points: per edge (p, q) of the loaded region, the triangle
    /// (0, p, q) mapped from the unit square by (u, v) ↦ u·((1 − v)·p + v·q), area element
    /// (p × q)·u du dv, 5-point Gauss–Legendre in u and v.
    fn far_samples(&self) -> &[Sample] {
        self.far.get_or_init(|| {
            let n: usize = self.layers.iter().map(|l| l.region_q.len()).sum();
            let mut samples = Vec::with_capacity(25 * n);
            for l in &self.layers {
                let r = &l.region_q;
                for i in 0..r.len() {
                    let (p, q) = (r[i], r[(i + 1) % r.len()]);
                    let jacobian = p.perp(&q);
                    for (xu, wu) in GAUSS_5 {
                        for (xv, wv) in GAUSS_5 {
                            let point = (p * (1.0 - xv) + q * xv) * xu;
                            let w = self.density_n * (l.a + l.b.dot(&point));
                            samples.push(Sample {
                                q: point,
                                weight_n: w * jacobian * xu * wu * wv,
                            });
                        }
                    }
                }
            }
            samples
        })
    }

    fn wrench_from_nd(&self, w: &Vector3<f64>) -> Wrench {
        Wrench {
            force_n: Vector2::new(w.x, w.y),
            moment_nm: w.z * self.scale_m,
        }
    }

    /// Friction wrench of a motion (paper eq. 7): ∫ μ·p·unit(v) dA, with moment about the
    /// centre of mass. The wrench the pusher must apply to keep the part moving quasi-statically.
    #[must_use]
    pub fn wrench_for_twist(&self, twist: &Twist) -> Wrench {
        self.wrench_from_nd(&self.evaluate(&self.to_nd(twist), false).0)
    }

    /// Friction wrench of a rotation about `center_m` (part frame), CCW when `ccw`.
    #[must_use]
    pub fn wrench_for_rotation_center(&self, center_m: Point2<f64>, ccw: bool) -> Wrench {
        let omega = if ccw { 1.0 } else { -1.0 };
        let r = center_m - self.center_of_mass;
        // v_c = −ω k̂ × (r_c − c) so that the centre of rotation is at rest.
        let twist = Twist {
            velocity_m_s: Vector2::new(r.y, -r.x) * omega,
            angular_rad_s: omega,
        };
        self.wrench_for_twist(&twist)
    }

    /// The inverse problem (paper eq. 8): the motion whose friction wrench is a positive multiple
    /// of `applied`. Solved as the convex problem "minimise the frictional power P(V) subject to
    /// W·V = 1": at its minimum ∇P = F(V) = P·W (maximum dissipation), so F ∥ W with a positive
    /// factor. Newton's method with backtracking on the 2-D affine plane.
    pub fn motion_for_wrench(&self, applied: &Wrench) -> Result<Motion, GeomError> {
        let w = Vector3::new(
            applied.force_n.x,
            applied.force_n.y,
            applied.moment_nm / self.scale_m,
        );
        let norm = w.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(GeomError::DegenerateWrench);
        }
        let w_hat = w / norm;
        // Orthonormal basis (e1, e2) of the plane W·V = 0.
        let seed = if w_hat.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = (seed - w_hat * w_hat.dot(&seed)).normalize();
        let plane = Plane {
            w_hat,
            e1,
            e2: w_hat.cross(&e1),
        };
        let eval = |v: &Vector3<f64>, hessian: bool| self.evaluate(v, hessian);
        let Solved { v, f, residual } = newton(
            &plane,
            w_hat,
            eval,
            self.config.tolerance_rad,
            self.config.max_iterations,
        );
        if residual > ACCEPT_RESIDUAL_RAD.max(self.config.tolerance_rad) {
            return Err(GeomError::LimitSurfaceDidNotConverge {
                residual_rad: residual,
            });
        }
        let twist = Twist {
            velocity_m_s: Vector2::new(v.x, v.y),
            angular_rad_s: v.z / self.scale_m,
        };
        Ok(Motion {
            twist,
            wrench: self.wrench_from_nd(&f),
        })
    }

    /// Magnitude (N) of the fence force at the end of a rotation (paper §7.2.1, Figure 19c): the
    /// fence pushes at `contact_m` (part frame) along −(cos φ, sin φ), φ the facing angle (rad);
    /// the part's friction wrench is parallel to it; the ideal force is its force part.
    pub fn ideal_force(&self, contact_m: Point2<f64>, facing_rad: f64) -> Result<f64, GeomError> {
        let force = -unit(facing_rad);
        let applied = Wrench {
            force_n: force,
            moment_nm: (contact_m - self.center_of_mass).perp(&force),
        };
        Ok(self.motion_for_wrench(&applied)?.wrench.force_n.norm())
    }

    /// Ideal forces of every stable state, CW and CCW (DESIGN.md "Ideal forces"). The 2n solves
    /// are independent; for outlines of thousands of loaded edges, where each takes
    /// milliseconds, they are shared among the available cores.
    pub fn ideal_forces(&self, model: &PushModel) -> Result<Vec<IdealForces>, GeomError> {
        let jobs: Vec<(Point2<f64>, f64)> = model
            .states()
            .iter()
            .flat_map(|s| [Rotation::Cw, Rotation::Ccw].map(|r| (s.contact_vertex(r), s.psi_rad)))
            .collect();
        let solve = |jobs: &[(Point2<f64>, f64)]| -> Result<Vec<f64>, GeomError> {
            jobs.iter()
                .map(|&(contact, psi)| self.ideal_force(contact, psi))
                .collect()
        };
        let edges: usize = self.layers.iter().map(|l| l.region_q.len()).sum();
        let threads = if edges > PARALLEL_EDGES {
            std::thread::available_parallelism()
                .map_or(1, std::num::NonZero::get)
                .min(jobs.len())
        } else {
            1
        };
        let forces = if threads <= 1 {
            solve(&jobs)?
        } else {
            let chunk = jobs.len().div_ceil(threads);
            std::thread::scope(|scope| {
                let handles: Vec<_> = jobs
                    .chunks(chunk)
                    .map(|part| scope.spawn(move || solve(part)))
                    .collect();
                let mut forces = Vec::with_capacity(jobs.len());
                for handle in handles {
                    match handle.join() {
                        Ok(part) => forces.extend(part?),
                        Err(panic) => std::panic::resume_unwind(panic),
                    }
                }
                Ok::<_, GeomError>(forces)
            })?
        };
        Ok(forces
            .chunks_exact(2)
            .map(|pair| IdealForces {
                cw_n: pair[0],
                ccw_n: pair[1],
            })
            .collect())
    }
}

/// Loaded edges above which [`LimitSurface::ideal_forces`] runs its solves on several threads:
/// an integral then costs more than a thread's start.
const PARALLEL_EDGES: usize = 4096;

/// A solve that stalls above its tolerance is still accepted below this residual (rad): the force
/// is then exact to about this relative error.
const ACCEPT_RESIDUAL_RAD: f64 = 1e-5;

/// Steps in a row that do not halve the residual after which [`newton`] stops, once close.
const SLOW_STEPS: usize = 8;

/// Centres of rotation farther than this from the centre of mass (in part extents) are
/// integrated by the far-field rule ([`LimitSurface::evaluate_far`]). The closed forms lose
/// about this factor squared of relative precision to cancellation (1e-13 at 30), the far-field
/// rule is accurate to about its ninth power's inverse (5e-14).
const FAR_ROTATION_CENTER: f64 = 30.0;

/// 5-point Gauss–Legendre rule on [0, 1]: (node, weight).
const GAUSS_5: [(f64, f64); 5] = [
    (0.04691007703066802, 0.11846344252809454),
    (0.23076534494715845, 0.23931433524968324),
    (0.5, 0.28444444444444444),
    (0.7692346550528415, 0.23931433524968324),
    (0.9530899229693319, 0.11846344252809454),
];

/// The plane W·V = 0 of the inverse solve: the unit applied wrench ŵ and an orthonormal basis
/// (e1, e2) of its orthogonal complement (nondimensional).
struct Plane {
    w_hat: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
}

/// Where [`newton`] stopped: the twist, its friction wrench and the angle between that wrench and
/// the applied one (rad).
struct Solved {
    v: Vector3<f64>,
    f: Vector3<f64>,
    residual: f64,
}

/// Newton's method with backtracking for "minimise the power P(V) on the affine plane through
/// `start` parallel to W·V = 0" ([`LimitSurface::motion_for_wrench`]), with `evaluate` giving
/// F = ∇P, P and ∇²P, until F is within `tolerance_rad` of ŵ.
fn newton(
    plane: &Plane,
    start: Vector3<f64>,
    evaluate: impl Fn(&Vector3<f64>, bool) -> (Vector3<f64>, f64, Matrix3<f64>),
    tolerance_rad: f64,
    max_iterations: usize,
) -> Solved {
    let (w_hat, e1, e2) = (plane.w_hat, plane.e1, plane.e2);
    let mut v = start;
    let (mut f, mut p, mut h) = evaluate(&v, true);
    let mut residual = angle_between(&f, &w_hat);
    let mut slow = 0;
    for _ in 0..max_iterations {
        if residual <= tolerance_rad {
            break;
        }
        let g = Vector2::new(e1.dot(&f), e2.dot(&f));
        let he1 = h * e1;
        let he2 = h * e2;
        let hz = Matrix2::new(e1.dot(&he1), e1.dot(&he2), e2.dot(&he1), e2.dot(&he2));
        let mut dz = hz.lu().solve(&(-g)).unwrap_or(-g);
        if dz.dot(&g).is_nan() || dz.dot(&g) >= 0.0 {
            dz = -g; // not a descent direction (round-off): fall back to the gradient
        }
        // Backtracking: accept sufficient decrease of the power (Armijo) or, once
        // the power is flat to round-off, a decrease of the residual angle itself.
        let mut t = 1.0;
        let mut next = None;
        while t > 1e-9 {
            let candidate = v + (e1 * dz.x + e2 * dz.y) * t;
            // The full step is nearly always taken: evaluate it with its Hessian at once.
            let (fc, pc, hc) = evaluate(&candidate, t == 1.0);
            let rc = angle_between(&fc, &w_hat);
            let armijo = pc <= p + 1e-4 * t * dz.dot(&g);
            if armijo || (pc <= p * (1.0 + 1e-14) && rc < residual) {
                next = Some((candidate, fc, pc, hc, rc, armijo));
                break;
            }
            t /= 2.0;
        }
        let Some((candidate, fc, pc, hc, rc, armijo)) = next else {
            break;
        };
        // A step taken only because the power is flat to round-off, that does not even
        // halve an already acceptable residual, has reached the round-off floor of the
        // integrals (outlines of many long edges that cancel in pairs): more steps stall.
        // Near the solution Newton halves the residual at every step; many steps in a row
        // that do not are round-off at work too, only above the accepted residual: stop
        // rather than backtrack for hundreds of evaluations.
        slow = if rc > 0.5 * residual { slow + 1 } else { 0 };
        let stalled = (!armijo && rc > 0.5 * residual && rc <= ACCEPT_RESIDUAL_RAD)
            || (slow >= SLOW_STEPS && rc < 1e-3);
        (v, f, p, residual) = (candidate, fc, pc, rc);
        if stalled {
            break;
        }
        h = if t == 1.0 { hc } else { evaluate(&v, true).2 };
    }
    Solved { v, f, residual }
}

/// Friction wrench, power and Hessian (as [`LimitSurface::evaluate`]) of point samples: each
/// sample's weight times its unit velocity, ∂²|v|/∂v² = (I − v̂ v̂ᵀ)/|v| pulled back through
/// v = J·V.
fn evaluate_samples(
    samples: &[Sample],
    v: &Vector3<f64>,
    with_hessian: bool,
) -> (Vector3<f64>, f64, Matrix3<f64>) {
    let mut wrench = Vector3::zeros();
    let mut power = 0.0;
    let mut hessian = Matrix3::zeros();
    for s in samples {
        let vel = Vector2::new(v.x - v.z * s.q.y, v.y + v.z * s.q.x);
        let speed = vel.norm();
        if speed.is_nan() || speed == 0.0 {
            continue;
        }
        power += s.weight_n * speed;
        let dir = vel / speed;
        wrench += Vector3::new(dir.x, dir.y, s.q.perp(&dir)) * s.weight_n;
        if with_hessian {
            // ∂²s/∂v² = (I − v̂ v̂ᵀ)/s, pulled back through v = J·V.
            let jx = Vector3::new(1.0, 0.0, -s.q.y);
            let jy = Vector3::new(0.0, 1.0, s.q.x);
            let (a, b, c) = (1.0 - dir.x * dir.x, -dir.x * dir.y, 1.0 - dir.y * dir.y);
            let k = s.weight_n / speed;
            hessian += (jx * jx.transpose() * a
                + (jx * jy.transpose() + jy * jx.transpose()) * b
                + jy * jy.transpose() * c)
                * k;
        }
    }
    (wrench, power, hessian)
}

/// Angle between two 3-vectors (rad), robust near zero.
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}
