//! The limit surface of quasi-static sliding (paper §7.2.1, eq. 7–8): the friction wrench of a
//! planar motion, the motion whose wrench is parallel to a given applied wrench, and the ideal
//! fence force just before each stable edge lands.

use nalgebra::{Matrix2, Matrix3, Point2, Vector2, Vector3};

use crate::Part;
use crate::angle::unit;
use crate::error::GeomError;
use crate::pressure::{SupportPatch, support_patches};
use crate::push::{PushModel, Rotation};

/// Settings of the limit-surface integration and solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitSurfaceConfig {
    /// Quadrature resolution: about this many area cells over the outline (see
    /// [`crate::quadrature::cells`]). Default 4000: ideal forces converge to about 1e-3 relative.
    pub cells: usize,
    /// The inverse solve stops when the wrench found is within this angle of the one asked for
    /// (rad). Default 1e-9.
    pub tolerance_rad: f64,
    /// Newton iterations allowed for the inverse solve. Default 200.
    pub max_iterations: usize,
}

impl Default for LimitSurfaceConfig {
    fn default() -> Self {
        Self {
            cells: 4000,
            tolerance_rad: 1e-9,
            max_iterations: 200,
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

/// A sample of the support: offset from the centre of mass in units of `scale` and its
/// friction weight μ·N (N).
#[derive(Debug, Clone, Copy)]
struct Sample {
    q: Vector2<f64>,
    weight_n: f64,
}

/// The limit surface of one part: its friction-weighted support samples.
#[derive(Debug, Clone)]
pub struct LimitSurface {
    patches: Vec<SupportPatch>,
    samples: Vec<Sample>,
    center_of_mass: Point2<f64>,
    scale_m: f64,
    sliding_friction_n: f64,
    config: LimitSurfaceConfig,
}

impl LimitSurface {
    /// Builds the limit surface of `part` with the pressure of [`crate::pressure`].
    pub fn new(part: &Part, config: &LimitSurfaceConfig) -> Result<Self, GeomError> {
        let scale_m = part.extent_m();
        let patches = support_patches(part, config.cells)?;
        let c = part.center_of_mass();
        let samples = patches
            .iter()
            .map(|p| Sample {
                q: (p.center_m - c) / scale_m,
                weight_n: part.friction() * p.normal_force_n,
            })
            .collect();
        Ok(Self {
            patches,
            samples,
            center_of_mass: c,
            scale_m,
            sliding_friction_n: part.sliding_friction_n(),
            config: *config,
        })
    }

    /// The support patches and the normal force each carries.
    #[must_use]
    pub fn patches(&self) -> &[SupportPatch] {
        &self.patches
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

    /// Friction wrench, its power and (optionally) its Hessian, for a nondimensional twist.
    /// Per sample the velocity is v = (v_x − ω q_y, v_y + ω q_x) and the friction force μN·v̂.
    /// The speed is smoothed as s = √(|v|² + ε²) with ε = `smoothing` (nondimensional) so that
    /// the power is twice differentiable; ε = 0 gives the exact sum.
    fn evaluate(
        &self,
        v: &Vector3<f64>,
        smoothing: f64,
        with_hessian: bool,
    ) -> (Vector3<f64>, f64, Matrix3<f64>) {
        let eps2 = smoothing * smoothing;
        let mut wrench = Vector3::zeros();
        let mut power = 0.0;
        let mut hessian = Matrix3::zeros();
        for s in &self.samples {
            let vel = Vector2::new(v.x - v.z * s.q.y, v.y + v.z * s.q.x);
            let speed2 = vel.norm_squared() + eps2;
            if speed2 <= 0.0 {
                continue; // the centre of rotation itself: no direction, measure zero
            }
            let speed = speed2.sqrt();
            power += s.weight_n * speed;
            let dir = vel / speed;
            wrench += Vector3::new(dir.x, dir.y, s.q.perp(&dir)) * s.weight_n;
            if with_hessian {
                // ∂²s/∂v² = (I − v vᵀ/s²)/s, pulled back through v = J·V.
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

    fn wrench_from_nd(&self, w: &Vector3<f64>) -> Wrench {
        Wrench {
            force_n: Vector2::new(w.x, w.y),
            moment_nm: w.z * self.scale_m,
        }
    }

    /// Friction wrench of a motion (paper eq. 7): Σ μ·N_k·unit(v_k), with moment about the
    /// centre of mass. The wrench the pusher must apply to keep the part moving quasi-statically.
    #[must_use]
    pub fn wrench_for_twist(&self, twist: &Twist) -> Wrench {
        self.wrench_from_nd(&self.evaluate(&self.to_nd(twist), 0.0, false).0)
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
        let e2 = w_hat.cross(&e1);
        let eps = SMOOTHING;
        let mut v = w_hat;
        let (mut f, mut p, mut h) = self.evaluate(&v, eps, true);
        let mut residual = angle_between(&f, &w_hat);
        for _ in 0..self.config.max_iterations {
            if residual <= self.config.tolerance_rad {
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
            // Backtracking: accept sufficient decrease of the smoothed power (Armijo) or, once
            // the power is flat to round-off, a decrease of the residual angle itself.
            let mut t = 1.0;
            let mut next = None;
            while t > 1e-9 {
                let candidate = v + (e1 * dz.x + e2 * dz.y) * t;
                let (fc, pc, _) = self.evaluate(&candidate, eps, false);
                if pc <= p + 1e-4 * t * dz.dot(&g)
                    || (pc <= p * (1.0 + 1e-14) && angle_between(&fc, &w_hat) < residual)
                {
                    next = Some(candidate);
                    break;
                }
                t /= 2.0;
            }
            let Some(candidate) = next else { break };
            v = candidate;
            (f, p, h) = self.evaluate(&v, eps, true);
            residual = angle_between(&f, &w_hat);
        }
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

    /// Ideal forces of every stable state, CW and CCW (DESIGN.md "Ideal forces").
    pub fn ideal_forces(&self, model: &PushModel) -> Result<Vec<IdealForces>, GeomError> {
        model
            .states()
            .iter()
            .map(|s| {
                Ok(IdealForces {
                    cw_n: self.ideal_force(s.contact_vertex(Rotation::Cw), s.psi_rad)?,
                    ccw_n: self.ideal_force(s.contact_vertex(Rotation::Ccw), s.psi_rad)?,
                })
            })
            .collect()
    }
}

/// Speed smoothing of the inverse solve (nondimensional, relative to the part extent per unit
/// time): far below the quadrature spacing, so its bias is negligible.
const SMOOTHING: f64 = 1e-7;
/// A solve that stalls above its tolerance is still accepted below this residual (rad): the force
/// is then exact to about this relative error, far inside the quadrature error.
const ACCEPT_RESIDUAL_RAD: f64 = 1e-6;

/// Angle between two 3-vectors (rad), robust near zero.
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}
