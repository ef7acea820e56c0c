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

/// Distributed Coulomb friction between the part and the belt.
#[derive(Debug, Clone, PartialEq)]
pub struct BeltFriction {
    patches: Vec<Patch>,
    /// Slip speed below which the force is linear in slip (m/s).
    regularization_m_s: f64,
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
        }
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
        let rot = Rotation2::new(angle_rad);
        let (c, s) = (rot.matrix()[(0, 0)], rot.matrix()[(1, 0)]);
        let rel = velocity_m_s - belt_m_s;
        let eps = self.regularization_m_s;
        let mut force = Vector2::zeros();
        let mut moment = 0.0;
        for p in &self.patches {
            let r = Vector2::new(
                c * p.offset_m.x - s * p.offset_m.y,
                s * p.offset_m.x + c * p.offset_m.y,
            );
            let slip = Vector2::new(rel.x - angular_rad_s * r.y, rel.y + angular_rad_s * r.x);
            let speed = slip.norm();
            let f = slip * (-p.capacity_n / speed.max(eps));
            force += f;
            moment += r.perp(&f);
        }
        BeltWrench {
            force_n: force,
            moment_nm: moment,
        }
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
