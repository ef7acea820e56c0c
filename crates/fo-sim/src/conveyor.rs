//! The conveyor world facade: a part riding a belt into a frictionless fence on a force/torque
//! sensor, stepped one physics step at a time (rapier stays inside the private `backend` module).

use nalgebra::{Point2, Rotation2, Vector2};

use crate::WrenchSample;
use fo_geom::angle::{wrap_2pi, wrap_pi};
use fo_geom::{Mechanics, Part};

use crate::backend::{Backend, BackendSetup, FenceContact};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::friction::{BeltFriction, FrictionField, deviate_pressure};
use crate::mass::polar_inertia_kg_m2;
use crate::rng::Rng;
use crate::sensor::{ContactForce, SimulatedSensor};

/// The number of support patches asked of fo-geom for patches about `patch_size_m` across: the
/// outline's area over that of a right triangle with legs `patch_size_m`, between 16 and 20 000.
#[must_use]
pub fn patch_count(part: &Part, patch_size_m: f64) -> usize {
    let n = (part.area_m2() / (0.5 * patch_size_m * patch_size_m)).ceil();
    // ok: clamped to a small positive range before the conversion.
    n.clamp(16.0, 20_000.0) as usize
}

/// Where the part is and how it moves (world frame, DESIGN.md "Frames").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartPose {
    /// Centre-of-mass position (m).
    pub position_m: Point2<f64>,
    /// World orientation α of the part frame (rad), unwrapped: it has turned by
    /// `angle_rad − start angle` since the start (CCW positive).
    pub angle_rad: f64,
    /// Facing angle φ = −α wrapped into [0, 2π) (rad): world +x in the part frame.
    pub facing_rad: f64,
    /// Centre-of-mass velocity (m/s).
    pub velocity_m_s: Vector2<f64>,
    /// Angular velocity, CCW positive (rad/s).
    pub angular_rad_s: f64,
}

/// A part on the belt upstream of the fence, stepped by [`ConveyorSim::step`].
pub struct ConveyorSim {
    backend: Backend,
    friction: BeltFriction,
    sensor: SimulatedSensor,
    belt_m_s: Vector2<f64>,
    dt_s: f64,
    time_s: f64,
    steps: u64,
    angle_rad: f64,
    last_backend_angle_rad: f64,
    raw_contacts: Vec<FenceContact>,
    contacts: Vec<ContactForce>,
    center_of_mass_m: Point2<f64>,
    /// Belt coordinate under world x = 0 at the start (m).
    belt_start_m: f64,
}

impl std::fmt::Debug for ConveyorSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConveyorSim")
            .field("time_s", &self.time_s)
            .field("steps", &self.steps)
            .field("angle_rad", &self.angle_rad)
            .finish_non_exhaustive()
    }
}

impl ConveyorSim {
    /// Places the part of `mechanics` at facing angle `facing_rad` (rad) upstream of the
    /// fence, its leading point `start_gap_m` from the fence face, its centre of mass at world
    /// y = `start_y_m`, moving with the belt.
    pub fn new(
        mechanics: &Mechanics,
        config: &SimConfig,
        facing_rad: f64,
    ) -> Result<Self, SimError> {
        let part = mechanics.part();
        config.validate()?;
        if !facing_rad.is_finite() {
            return Err(SimError::NonFiniteFacing(facing_rad));
        }
        let mut patches = mechanics.support_patches(patch_count(part, config.patch_size_m))?;
        let belt_cfg = &config.belt;
        // The belt's imperfections draw from their own stream of the push's seed.
        let mut rng = Rng::new(config.noise_seed ^ 0xBE17_5EED_0000_0001);
        deviate_pressure(
            &mut patches,
            part.center_of_mass(),
            part.extent_m(),
            belt_cfg.pressure_deviation,
            || rng.symmetric(),
        );
        // Friction is linear in slip only below ε. An explicit force with ε < μ·g·dt could
        // overshoot if the whole part were near zero slip at once, but in a push that never
        // happens: the part rides at exactly the belt's speed (zero slip, zero force) until it
        // touches, and from then on only the patches near the centre of rotation slip slowly.
        let eps = config.slip_regularization_m_s;
        let mut friction = BeltFriction::new(
            &patches,
            part.center_of_mass(),
            part.friction() * belt_cfg.friction_scale,
            eps,
        );
        // Belt coordinate s = x − travel + s0, s0 drawn over 10 m of belt; the part spans at
        // most its extent upstream of the fence while the belt travels speed × time limit.
        let belt_start_m = 10.0 * rng.uniform();
        if belt_cfg.friction_spread > 0.0 {
            let span = part.extent_m() + config.start_gap_m;
            let travel = config.belt_speed_m_s * config.max_time_s;
            let lo = config.fence_world_x_m - 2.0 * span - travel + belt_start_m;
            friction = friction.with_field(FrictionField::new(
                lo,
                3.0 * span + travel,
                belt_cfg.friction_wavelength_m,
                belt_cfg.friction_spread,
                || rng.symmetric(),
            ));
        }
        let c = part.center_of_mass();
        let hull_about_com: Vec<Point2<f64>> =
            part.hull().iter().map(|v| Point2::from(v - c)).collect();
        let radius = mechanics.push_model().radius(facing_rad);
        let angle = wrap_pi(-facing_rad);
        let position = Point2::new(
            config.fence_world_x_m - radius - config.start_gap_m,
            config.start_y_m,
        );
        let belt = Vector2::new(config.belt_speed_m_s, 0.0);
        let backend = Backend::new(&BackendSetup {
            hull_about_com_m: &hull_about_com,
            mass_kg: part.mass_kg(),
            inertia_kg_m2: polar_inertia_kg_m2(part),
            fence_x_m: config.fence_world_x_m,
            length_unit_m: part.extent_m(),
            dt_s: config.time_step_s,
            solver_iterations: config.solver_iterations,
            position_m: position,
            angle_rad: angle,
            velocity_m_s: belt,
        })?;
        let origin = Point2::new(config.fence_world_x_m - config.sensor.fence_sensor_x_m, 0.0);
        Ok(Self {
            backend,
            friction,
            sensor: SimulatedSensor::new(&config.sensor, origin, config.noise_seed),
            belt_m_s: belt,
            dt_s: config.time_step_s,
            time_s: 0.0,
            steps: 0,
            angle_rad: angle,
            last_backend_angle_rad: angle,
            raw_contacts: Vec::new(),
            contacts: Vec::new(),
            center_of_mass_m: c,
            belt_start_m,
        })
    }

    /// Advances one physics step: belt friction from the current motion, the rapier step, the
    /// fence contacts, and a sensor sample when one is due.
    pub fn step(&mut self) -> Result<Option<WrenchSample>, SimError> {
        let s = self.backend.state();
        let travel = self.belt_m_s.x * self.time_s;
        let w = self.friction.wrench_on_belt(
            s.angle_rad,
            s.velocity_m_s,
            s.angular_rad_s,
            self.belt_m_s,
            s.position_m.x - travel + self.belt_start_m,
        );
        self.backend.step(w.force_n, w.moment_nm);
        self.steps += 1;
        self.time_s = self.steps as f64 * self.dt_s;
        let s = self.backend.state();
        let finite = s
            .position_m
            .iter()
            .chain(s.velocity_m_s.iter())
            .all(|x| x.is_finite())
            && s.angle_rad.is_finite()
            && s.angular_rad_s.is_finite();
        if !finite {
            return Err(SimError::Diverged { t_s: self.time_s });
        }
        self.angle_rad += wrap_pi(s.angle_rad - self.last_backend_angle_rad);
        self.last_backend_angle_rad = s.angle_rad;
        self.backend.fence_contacts(&mut self.raw_contacts);
        self.contacts.clear();
        self.contacts
            .extend(self.raw_contacts.iter().map(|c| ContactForce {
                point_m: c.point_m,
                force_n: c.force_n,
            }));
        Ok(self.sensor.feed(self.time_s, self.dt_s, &self.contacts))
    }

    /// Simulated time (s).
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time step (s).
    #[must_use]
    pub fn time_step_s(&self) -> f64 {
        self.dt_s
    }

    /// Number of belt-friction support patches.
    #[must_use]
    pub fn patch_count(&self) -> usize {
        self.friction.patch_count()
    }

    /// The slip speed below which belt friction is linear (m/s).
    #[must_use]
    pub fn slip_regularization_m_s(&self) -> f64 {
        self.friction.regularization_m_s()
    }

    /// The part's pose and velocity now.
    #[must_use]
    pub fn pose(&self) -> PartPose {
        let s = self.backend.state();
        PartPose {
            position_m: s.position_m,
            angle_rad: self.angle_rad,
            facing_rad: wrap_2pi(-self.angle_rad),
            velocity_m_s: s.velocity_m_s,
            angular_rad_s: s.angular_rad_s,
        }
    }

    /// The active part–fence contacts of the last step, with the mean force each applied to
    /// the fence over it (true values, no sensor effects).
    #[must_use]
    pub fn fence_contacts(&self) -> &[ContactForce] {
        &self.contacts
    }

    /// Total force the part applied to the fence over the last step (N, world; true value).
    #[must_use]
    pub fn fence_force_n(&self) -> Vector2<f64> {
        self.contacts.iter().map(|c| c.force_n).sum()
    }

    /// The noise-free sensor-frame wrench of the last step's contacts.
    #[must_use]
    pub fn true_wrench(&self) -> WrenchSample {
        self.sensor.true_wrench(self.time_s, &self.contacts)
    }

    /// Sensor origin (m, world).
    #[must_use]
    pub fn sensor_origin_m(&self) -> Point2<f64> {
        self.sensor.origin_m()
    }

    /// A point of the part frame (m) in the world now.
    #[must_use]
    pub fn to_world(&self, point_m: Point2<f64>) -> Point2<f64> {
        let s = self.backend.state();
        s.position_m + Rotation2::new(s.angle_rad) * (point_m - self.center_of_mass_m)
    }

    /// A world point (m) in the part frame now.
    #[must_use]
    pub fn to_part(&self, point_m: Point2<f64>) -> Point2<f64> {
        let s = self.backend.state();
        self.center_of_mass_m + Rotation2::new(-s.angle_rad) * (point_m - s.position_m)
    }
}
