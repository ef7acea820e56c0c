//! Belt friction on the part (DESIGN.md "Ideal forces", paper §7.2.1 eq. 7): the sum over support
//! patches of Coulomb friction μ·N_k against each patch's velocity relative to the belt,
//! regularised (linear in slip) only below a small slip speed.

use nalgebra::{Rotation2, Vector2};

use fo_geom::SupportPatch;

/// One patch as the friction sum uses it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Patch {
    /// Offset of the patch centre from the centre of mass (m, part frame).
    offset_m: Vector2<f64>,
    /// Friction capacity μ·N_k (N).
    capacity_n: f64,
}

/// The friction force and moment the belt applies to the part (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeltWrench {
    /// Force on the part (N, world).
    pub force_n: Vector2<f64>,
    /// Moment about the centre of mass, CCW positive (N·m).
    pub moment_nm: f64,
}

/// Friction that varies along the belt (dust and dirt, paper §8.2): μ at belt coordinate s is
/// μ·(1 + spread·u(s)), u piecewise linear between knots `spacing_m` apart with values drawn
/// uniformly in [−1, 1]. The belt coordinate of a world point x at belt travel d is x − d.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionField {
    /// Belt coordinate of the first knot (m).
    start_m: f64,
    /// Knot spacing (m), positive.
    spacing_m: f64,
    /// 1 + spread·u at each knot.
    factors: Vec<f64>,
}

impl FrictionField {
    /// A field over belt coordinates [`start_m`, `start_m` + `length_m`] with knots
    /// `spacing_m` apart and relative amplitude `spread` (in [0, 1)), drawn from `draw`
    /// (uniform in [−1, 1] per knot). Outside the range the end knots hold.
    pub(crate) fn new(
        start_m: f64,
        length_m: f64,
        spacing_m: f64,
        spread: f64,
        mut draw: impl FnMut() -> f64,
    ) -> Self {
        let knots = ((length_m / spacing_m).ceil().clamp(1.0, 100_000.0) as usize) + 1;
        Self {
            start_m,
            spacing_m,
            factors: (0..knots).map(|_| 1.0 + spread * draw()).collect(),
        }
    }

    /// The friction factor 1 + spread·u(s) at belt coordinate `s_m` (m).
    #[must_use]
    pub fn factor(&self, s_m: f64) -> f64 {
        let last = self.factors.len() - 1;
        let x = ((s_m - self.start_m) / self.spacing_m).clamp(0.0, last as f64);
        // ok: x is finite and in [0, last].
        let k = (x.floor() as usize).min(last.saturating_sub(1));
        let t = x - k as f64;
        match (self.factors.get(k), self.factors.get(k + 1)) {
            (Some(a), Some(b)) => a + (b - a) * t,
            (Some(a), None) => *a,
            _ => 1.0,
        }
    }
}

/// Distributed Coulomb friction between the part and the belt.
#[derive(Debug, Clone, PartialEq)]
pub struct BeltFriction {
    patches: Vec<Patch>,
    /// Slip speed below which the force is linear in slip (m/s).
    regularization_m_s: f64,
    /// Friction varying along the belt, if any.
    field: Option<FrictionField>,
}

impl BeltFriction {
    /// Friction of the support `patches` (part frame, from [`fo_geom::pressure::support_patches`])
    /// of a part with centre of mass `center_of_mass_m` and friction coefficient `friction`.
    /// Below `regularization_m_s` of slip a patch's force is μ·N_k·s/ε instead of μ·N_k·ŝ.
    #[must_use]
    pub fn new(
        patches: &[SupportPatch],
        center_of_mass_m: nalgebra::Point2<f64>,
        friction: f64,
        regularization_m_s: f64,
    ) -> Self {
        let patches = patches
            .iter()
            .map(|p| Patch {
                offset_m: p.center_m - center_of_mass_m,
                capacity_n: friction * p.normal_force_n,
            })
            .collect();
        Self {
            patches,
            regularization_m_s,
            field: None,
        }
    }

    /// This friction with μ varying along the belt as `field`.
    #[must_use]
    pub fn with_field(mut self, field: FrictionField) -> Self {
        self.field = Some(field);
        self
    }

    /// Number of patches.
    #[must_use]
    pub fn patch_count(&self) -> usize {
        self.patches.len()
    }

    /// The slip speed below which friction is regularised (m/s).
    #[must_use]
    pub fn regularization_m_s(&self) -> f64 {
        self.regularization_m_s
    }

    /// Friction on a part at world orientation `angle_rad` moving with centre-of-mass velocity
    /// `velocity_m_s` and angular velocity `angular_rad_s` over a belt moving at `belt_m_s`
    /// (all world frame). Per patch at world offset r: slip s = v + ω k̂×r − v_belt, force
    /// −μN·s/max(|s|, ε); the moment is Σ r × f about the centre of mass.
    #[must_use]
    pub fn wrench(
        &self,
        angle_rad: f64,
        velocity_m_s: Vector2<f64>,
        angular_rad_s: f64,
        belt_m_s: Vector2<f64>,
    ) -> BeltWrench {
        self.wrench_on_belt(angle_rad, velocity_m_s, angular_rad_s, belt_m_s, 0.0)
    }

    /// [`BeltFriction::wrench`] where each patch's μ is scaled by the friction field (if any)
    /// at its belt coordinate: world x of the patch minus `belt_offset_m`, which is the
    /// centre of mass's world x minus the belt's travel so far (m).
    #[must_use]
    pub fn wrench_on_belt(
        &self,
        angle_rad: f64,
        velocity_m_s: Vector2<f64>,
        angular_rad_s: f64,
        belt_m_s: Vector2<f64>,
        belt_offset_m: f64,
    ) -> BeltWrench {
        let motion = (angle_rad, velocity_m_s - belt_m_s, angular_rad_s);
        // Two monomorphic loops, so that the common case without a field stays branch-free.
        match &self.field {
            None => self.sum(motion, |_| 1.0),
            Some(field) => self.sum(motion, |x| field.factor(belt_offset_m + x)),
        }
    }

    /// Σ over patches at world offset r of f = −μN·scale(r_x)·s/max(|s|, ε), s = v_rel + ω k̂×r,
    /// and of r × f.
    fn sum(
        &self,
        (angle_rad, rel, angular_rad_s): (f64, Vector2<f64>, f64),
        scale: impl Fn(f64) -> f64,
    ) -> BeltWrench {
        let rot = Rotation2::new(angle_rad);
        let (c, s) = (rot.matrix()[(0, 0)], rot.matrix()[(1, 0)]);
        let eps = self.regularization_m_s;
        let mut force = Vector2::zeros();
        let mut moment = 0.0;
        for p in &self.patches {
            let r = Vector2::new(
                c * p.offset_m.x - s * p.offset_m.y,
                s * p.offset_m.x + c * p.offset_m.y,
            );
            let slip = Vector2::new(rel.x - angular_rad_s * r.y, rel.y + angular_rad_s * r.x);
            let f = slip * (-p.capacity_n * scale(r.x) / slip.norm().max(eps));
            force += f;
            moment += r.perp(&f);
        }
        BeltWrench {
            force_n: force,
            moment_nm: moment,
        }
    }
}

/// Deviates the support pressure from the model's distribution (paper §8.2: "deviations from
/// the limit surface model", ±20 %): each patch's load N_k becomes N_k·(1 + deviation·ξ(q_k))
/// with ξ a random quadratic field over q = (r − c)/`extent_m` scaled to a largest |ξ| of 1,
/// then corrected by N_k·(α + β·q_k) so that the loads still sum to m·g and their resultant
/// still passes through the centre of mass c (a rigid part in equilibrium), and clipped at 0.
/// `draw` gives values uniform in [−1, 1].
pub fn deviate_pressure(
    patches: &mut [SupportPatch],
    center_of_mass_m: nalgebra::Point2<f64>,
    extent_m: f64,
    deviation: f64,
    mut draw: impl FnMut() -> f64,
) {
    if deviation <= 0.0 || patches.is_empty() || extent_m <= 0.0 {
        return;
    }
    let (a, b, c) = (draw(), draw(), draw());
    let q = |p: &SupportPatch| (p.center_m - center_of_mass_m) / extent_m;
    let xi = |v: Vector2<f64>| a * v.x * v.x + b * v.y * v.y + c * v.x * v.y;
    let peak = patches.iter().map(|p| xi(q(p)).abs()).fold(0.0, f64::max);
    if peak <= 0.0 {
        return;
    }
    let mut moments = nalgebra::Matrix3::zeros();
    let mut excess = nalgebra::Vector3::zeros();
    for p in patches.iter() {
        let v = q(p);
        let basis = nalgebra::Vector3::new(1.0, v.x, v.y);
        moments += p.normal_force_n * basis * basis.transpose();
        excess += p.normal_force_n * deviation * xi(v) / peak * basis;
    }
    let Some(coef) = moments.lu().solve(&(-excess)) else {
        return;
    };
    for p in patches.iter_mut() {
        let v = q(p);
        let factor = 1.0 + deviation * xi(v) / peak + coef.x + coef.y * v.x + coef.z * v.y;
        p.normal_force_n = (p.normal_force_n * factor).max(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PartSpec, Twist};
    use nalgebra::Point2;

    fn block() -> Part {
        Part::new(PartSpec {
            name: "block".into(),
            outline_m: vec![
                Point2::new(0.0, 0.0),
                Point2::new(0.04, 0.0),
                Point2::new(0.04, 0.02),
                Point2::new(0.0, 0.02),
            ],
            center_of_mass_m: None,
            mass_kg: 0.2,
            friction: 0.37,
        })
        .expect("valid")
    }

    fn friction_of(part: &Part, cells: usize) -> BeltFriction {
        let patches = fo_geom::pressure::support_patches(part, cells).expect("patches");
        BeltFriction::new(&patches, part.center_of_mass(), part.friction(), 1e-6)
    }

    #[test]
    fn deviated_pressure_keeps_the_weight_and_the_centre_of_mass() {
        let part = block();
        let mut patches = fo_geom::pressure::support_patches(&part, 400).expect("patches");
        let before: Vec<f64> = patches.iter().map(|p| p.normal_force_n).collect();
        let mut values = [0.9, -0.7, 0.4].into_iter();
        let c = part.center_of_mass();
        deviate_pressure(&mut patches, c, 0.04, 0.2, || values.next().unwrap_or(0.0));
        let total: f64 = patches.iter().map(|p| p.normal_force_n).sum();
        let weight = part.mass_kg() * fo_geom::GRAVITY_M_S2;
        assert!(
            (total - weight).abs() < 1e-9 * weight,
            "{total} vs {weight}"
        );
        let moment: Vector2<f64> = patches
            .iter()
            .map(|p| (p.center_m - c) * p.normal_force_n)
            .sum();
        assert!(moment.norm() < 1e-9 * weight * 0.04, "{moment}");
        let changed = patches
            .iter()
            .zip(&before)
            .map(|(p, b)| (p.normal_force_n / b - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(changed > 0.05 && changed < 0.45, "{changed}");
    }

    #[test]
    fn friction_field_interpolates_between_its_knots() {
        let mut values = [1.0, -1.0, 0.5].into_iter();
        let field = FrictionField::new(0.0, 0.02, 0.01, 0.2, || values.next().unwrap_or(0.0));
        assert!((field.factor(0.0) - 1.2).abs() < 1e-12);
        assert!((field.factor(0.005) - 1.0).abs() < 1e-12);
        assert!((field.factor(0.01) - 0.8).abs() < 1e-12);
        assert!((field.factor(0.02) - 1.1).abs() < 1e-12);
        // Beyond the ends the end knots hold.
        assert!((field.factor(-1.0) - 1.2).abs() < 1e-12);
        assert!((field.factor(1.0) - 1.1).abs() < 1e-12);
    }

    #[test]
    fn sliding_part_feels_mu_m_g_against_its_slip() {
        let part = block();
        let f = friction_of(&part, 100);
        let w = f.wrench(0.7, Vector2::new(0.0, 0.0), 0.0, Vector2::new(0.05, 0.0));
        // At rest on a belt moving +x the belt drags the part along +x with μmg, no moment.
        assert!((w.force_n.x - part.sliding_friction_n()).abs() < 1e-12);
        assert!(w.force_n.y.abs() < 1e-12);
        assert!(w.moment_nm.abs() < 1e-12);
    }

    #[test]
    fn spinning_square_resists_with_the_closed_form_moment() {
        // DESIGN.md: a square of side a turning about its centre resists with
        // μmg·a(√2 + ln(1+√2))/6.
        let a = 0.025;
        let part = Part::new(PartSpec {
            name: "square".into(),
            outline_m: vec![
                Point2::new(0.0, 0.0),
                Point2::new(a, 0.0),
                Point2::new(a, a),
                Point2::new(0.0, a),
            ],
            center_of_mass_m: None,
            mass_kg: 0.1,
            friction: 0.5,
        })
        .expect("valid");
        let f = friction_of(&part, 40_000);
        let w = f.wrench(0.3, Vector2::zeros(), 2.0, Vector2::zeros());
        let want = part.sliding_friction_n() * a * (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 6.0;
        assert!(
            (w.moment_nm + want).abs() < 2e-3 * want,
            "{} vs {}",
            w.moment_nm,
            -want
        );
        assert!(w.force_n.norm() < 1e-9);
    }

    /// A 40 × 20 mm rectangle with 5 mm fillets drawn with `vertices` vertices on the arcs.
    fn filleted(vertices: usize) -> Part {
        Part::new(PartSpec {
            name: "filleted".into(),
            outline_m: fo_testkit::filleted_rectangle_outline(vertices),
            center_of_mass_m: None,
            mass_kg: 0.2,
            friction: 0.3,
        })
        .expect("valid")
    }

    #[test]
    fn patches_do_not_depend_on_how_finely_the_outline_is_drawn() {
        // The simulator's default 4 mm patches on a filleted rectangle drawn with 64 and with
        // 4096 vertices: the same friction for a turn about a point near a corner (within the
        // patches' quadrature error of the exact limit surface), and, the rectangle being
        // mirror symmetric, no sideways force or moment for a spin about its centre.
        let mut spun = Vec::new();
        for vertices in [64, 4096] {
            let part = filleted(vertices);
            let f = friction_of(&part, crate::conveyor::patch_count(&part, 0.004));
            let surface =
                LimitSurface::new(&part, &LimitSurfaceConfig::default()).expect("surface");
            let c = part.center_of_mass();
            let pivot = Point2::new(0.034, 0.016);
            let omega = 1.5;
            // Part frame = world frame (angle 0); the pivot is at rest.
            let v = -Vector2::new(-(pivot - c).y, (pivot - c).x) * omega;
            let w = f.wrench(0.0, v, omega, Vector2::zeros());
            let exact = surface.wrench_for_twist(&Twist {
                velocity_m_s: v,
                angular_rad_s: omega,
            });
            let mu_m_g = part.sliding_friction_n();
            assert!(
                (w.force_n + exact.force_n).norm() < 1e-2 * mu_m_g,
                "{vertices}: {w:?} vs {exact:?}"
            );
            assert!((w.moment_nm + exact.moment_nm).abs() < 1e-2 * mu_m_g * 0.02);
            spun.push(w);
            let spin = f.wrench(0.0, Vector2::zeros(), omega, Vector2::zeros());
            assert!(spin.force_n.norm() < 1e-12 * mu_m_g, "{vertices}: {spin:?}");
        }
        let mu_m_g = filleted(64).sliding_friction_n();
        assert!(
            (spun[0].force_n - spun[1].force_n).norm() < 1e-2 * mu_m_g,
            "{spun:?}"
        );
    }

    #[test]
    fn matches_the_limit_surface_for_a_general_motion() {
        // The belt-relative twist expressed in the part frame must give (minus) the limit
        // surface's friction wrench of the same twist, rotated to the world.
        let part = block();
        let patches = fo_geom::pressure::support_patches(&part, 20_000).expect("patches");
        let f = BeltFriction::new(&patches, part.center_of_mass(), part.friction(), 1e-9);
        let surface = LimitSurface::new(&part, &LimitSurfaceConfig::default()).expect("surface");
        let alpha = -0.4;
        let (v, omega, belt) = (Vector2::new(0.01, -0.02), 1.3, Vector2::new(0.05, 0.0));
        let w = f.wrench(alpha, v, omega, belt);
        let rot = Rotation2::new(alpha);
        let rel_part = rot.inverse() * (v - belt);
        let ls = surface.wrench_for_twist(&Twist {
            velocity_m_s: rel_part,
            angular_rad_s: omega,
        });
        let ls_world = rot * ls.force_n;
        assert!(
            (w.force_n + ls_world).norm() < 5e-3 * part.sliding_friction_n(),
            "{w:?} {ls_world:?}"
        );
        assert!((w.moment_nm + ls.moment_nm).abs() < 5e-3 * part.sliding_friction_n() * 0.02);
    }
}
