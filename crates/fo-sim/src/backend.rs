//! The only module that touches rapier2d: one dynamic part body and one fixed fence, stepped with
//! hand-applied belt friction; everything in and out is nalgebra/f64.
//!
//! Settings that matter at part scale (centimetres, newtons below one):
//! - `length_unit` is the part's extent, so rapier's slops and prediction distances are a small
//!   fraction of the part rather than millimetres of a metre-scale world;
//! - contact recycling is off: a recycled pair keeps stale contact points and its impulses can
//!   drop out while the part turns slowly against the fence;
//! - the contact point is rebuilt from the part's side of each contact (the part collider's
//!   local point through the part's current pose), never the fence side;
//! - rapier works in millimetres ([`UNITS_PER_M`]): parry keeps a contact manifold's points
//!   until they drift by 1e-3 length units (hard-coded), a whole millimetre in metres, and the
//!   refresh then jolts the contact force; in millimetres the points are rebuilt every step;
//! - no gravity in the plane (the world is seen from above), no CCD, no sleeping.
//!
//! Units inside rapier: mm, kg, s; so forces in kg·mm/s² (mN), moments in kg·mm²/s² (µN·m),
//! inertia in kg·mm². Everything is converted at this module's boundary.

use nalgebra::{Point2, Vector2};
use rapier2d_f64::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, MassProperties, PhysicsWorld,
    RigidBodyBuilder, RigidBodyHandle, Vector,
};

use crate::error::SimError;

/// Rapier length units per metre (millimetres).
pub(crate) const UNITS_PER_M: f64 = 1000.0;
const S: f64 = UNITS_PER_M;

/// Everything the backend needs to build the world, in SI units and the world frame.
#[derive(Debug, Clone)]
pub(crate) struct BackendSetup<'a> {
    /// Hull vertices relative to the centre of mass (m), counter-clockwise, in the part frame.
    pub hull_about_com_m: &'a [Point2<f64>],
    /// Mass (kg).
    pub mass_kg: f64,
    /// Polar moment of inertia about the centre of mass (kg·m²).
    pub inertia_kg_m2: f64,
    /// World x of the fence's upstream face (m).
    pub fence_x_m: f64,
    /// Length scale handed to rapier's tolerances (m).
    pub length_unit_m: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Initial centre-of-mass position (m, world).
    pub position_m: Point2<f64>,
    /// Initial world orientation α of the part frame (rad).
    pub angle_rad: f64,
    /// Initial centre-of-mass velocity (m/s, world).
    pub velocity_m_s: Vector2<f64>,
}

/// Kinematic state of the part body (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BodyState {
    /// Centre-of-mass position (m).
    pub position_m: Point2<f64>,
    /// World orientation α of the part frame (rad), in (−π, π].
    pub angle_rad: f64,
    /// Centre-of-mass velocity (m/s).
    pub velocity_m_s: Vector2<f64>,
    /// Angular velocity, CCW positive (rad/s).
    pub angular_rad_s: f64,
}

/// One active part–fence contact of the last step (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FenceContact {
    /// Contact point on the part's surface (m).
    pub point_m: Point2<f64>,
    /// Mean force the part applied to the fence over the step (N).
    pub force_n: Vector2<f64>,
}

/// The rapier world of one push.
pub(crate) struct Backend {
    world: PhysicsWorld,
    part: RigidBodyHandle,
    part_collider: ColliderHandle,
    fence_collider: ColliderHandle,
    dt_s: f64,
}

/// A world vector in metres (or m/s, N) to rapier units (×1000).
fn to_units(p: Vector2<f64>) -> Vector {
    Vector::new(p.x * S, p.y * S)
}

impl Backend {
    /// Builds the world: the part (hull collider, frictionless, given mass and inertia) and the
    /// fence (a fixed box whose upstream face is x = `fence_x_m`, frictionless).
    pub(crate) fn new(setup: &BackendSetup<'_>) -> Result<Self, SimError> {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        let params = &mut world.integration_parameters;
        params.dt = setup.dt_s;
        params.length_unit = setup.length_unit_m * S;
        params.contact_recycling = false;
        params.max_ccd_substeps = 0;
        params.num_solver_iterations = setup.solver_iterations.max(1);

        // The fence: a box many part sizes long and one part size thick, its upstream face at
        // x = fence_x_m. Inserted first so that it is the first collider of the contact pair:
        // the manifold's normal is then kept in the fence's frame, where it never turns (parry
        // keeps a manifold's points and normal for up to 1° of relative rotation and 1 mm of
        // point drift before recomputing them).
        let half_thickness = setup.length_unit_m * S;
        let half_length = 50.0 * half_thickness;
        let fence = RigidBodyBuilder::fixed()
            .translation(Vector::new(setup.fence_x_m * S + half_thickness, 0.0));
        let fence_shape = ColliderBuilder::cuboid(half_thickness, half_length)
            .friction(0.0)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .restitution_combine_rule(CoefficientCombineRule::Min);
        let (_, fence_collider) = world.insert(fence, fence_shape);
        let hull: Vec<Vector> = setup
            .hull_about_com_m
            .iter()
            .map(|p| to_units(p.coords))
            .collect();
        let part_shape = ColliderBuilder::convex_polyline(hull).ok_or(SimError::Backend(
            "rapier refused the part's convex hull as a polygon".into(),
        ))?;
        let part_collider = part_shape
            .friction(0.0)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .restitution_combine_rule(CoefficientCombineRule::Min)
            .mass_properties(MassProperties::new(
                Vector::ZERO,
                setup.mass_kg,
                setup.inertia_kg_m2 * S * S,
            ));
        let body = RigidBodyBuilder::dynamic()
            .translation(to_units(setup.position_m.coords))
            .rotation(setup.angle_rad)
            .linvel(to_units(setup.velocity_m_s))
            .can_sleep(false)
            .ccd_enabled(false);
        let (part, part_collider) = world.insert(body, part_collider);
        Ok(Self {
            world,
            part,
            part_collider,
            fence_collider,
            dt_s: setup.dt_s,
        })
    }

    /// The part's current state.
    pub(crate) fn state(&self) -> BodyState {
        let Some(body) = self.world.bodies.get(self.part) else {
            // ok-by-construction: the part body is never removed; report a body at rest.
            return BodyState {
                position_m: Point2::origin(),
                angle_rad: 0.0,
                velocity_m_s: Vector2::zeros(),
                angular_rad_s: 0.0,
            };
        };
        let t = body.translation();
        let lv = body.linvel();
        BodyState {
            position_m: Point2::new(t.x / S, t.y / S),
            angle_rad: body.rotation().angle(),
            velocity_m_s: Vector2::new(lv.x / S, lv.y / S),
            angular_rad_s: body.angvel(),
        }
    }

    /// Advances one time step with `force_n` (N, world) applied at the centre of mass and
    /// `torque_nm` (N·m, CCW) about it, both held constant over the step.
    pub(crate) fn step(&mut self, force_n: Vector2<f64>, torque_nm: f64) {
        if let Some(body) = self.world.bodies.get_mut(self.part) {
            body.reset_forces(true);
            body.reset_torques(true);
            body.add_force(to_units(force_n), true);
            body.add_torque(torque_nm * S * S, true);
        }
        self.world.step();
    }

    /// Appends the active part–fence contacts of the last step to `out` (cleared first): the
    /// point on the part's surface and the mean force on the fence (impulse / dt along the
    /// contact normal).
    pub(crate) fn fence_contacts(&self, out: &mut Vec<FenceContact>) {
        out.clear();
        let Some(pair) = self
            .world
            .contact_pair(self.part_collider, self.fence_collider)
        else {
            return;
        };
        let Some(collider) = self.world.colliders.get(self.part_collider) else {
            return;
        };
        let pose = collider.position();
        let part_is_first = pair.collider1 == self.part_collider;
        for manifold in pair.manifolds() {
            // The normal points from the first collider to the second; the fence receives the
            // impulse along the direction from the part into the fence.
            let n = manifold.data.normal;
            let into_fence = if part_is_first {
                Vector2::new(n.x, n.y)
            } else {
                -Vector2::new(n.x, n.y)
            };
            for point in &manifold.points {
                let impulse = point.data.impulse;
                // Speculative points (and NaN) carry no force.
                if impulse.is_nan() || impulse <= 0.0 {
                    continue;
                }
                let local = if part_is_first {
                    point.local_p1
                } else {
                    point.local_p2
                };
                let world = pose.transform_point(local);
                out.push(FenceContact {
                    point_m: Point2::new(world.x / S, world.y / S),
                    force_n: into_fence * (impulse / (S * self.dt_s)),
                });
            }
        }
    }
}
