//! One simulated push (paper §4.1 push function, §7.1 sensing, §7.2 ideal forces): the part
//! rides the belt into the fence from a facing angle and turns until it lies flat and steady;
//! the report compares the outcome, the true and sensed rotation direction and the force just
//! before landing with the push model and the limit surface.

use std::time::Instant;

use fo_geom::angle::circular_distance;
use fo_geom::{
    IdealForces, LimitSurface, LimitSurfaceConfig, Part, PushModel, PushOutcome, Rotation,
};
use nalgebra::Point2;

use fo_sense::{Direction, Observation, SenseConfig, WrenchSample, observe};

use crate::config::{SensorConfig, SimConfig};
use crate::conveyor::ConveyorSim;
use crate::error::SimError;

/// The part lies flat when its facing angle is this close to a stable angle ψ (rad): 0.5°.
pub const FLAT_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// … and steady when it turns slower than this (rad/s).
pub const STEADY_ANGULAR_RAD_S: f64 = 0.01;
/// A net rotation smaller than this (rad, 0.2°) is "met the fence flat": no direction.
pub const NO_ROTATION_RAD: f64 = 0.2 * std::f64::consts::PI / 180.0;
/// The true force before landing is averaged over this long (s) …
const BEFORE_WINDOW_S: f64 = 0.003;
/// … ending this long before the landing step (s), clear of the impact.
const BEFORE_GUARD_S: f64 = 0.001;

/// The outcome of one simulated push and how it compares with the model.
#[derive(Debug, Clone, PartialEq)]
pub struct PushReport {
    /// Facing angle the push started from (rad).
    pub facing_rad: f64,
    /// What the push model predicts from that angle.
    pub expected: PushOutcome,
    /// The stable state the part came to rest on: the state whose ψ is nearest its final
    /// facing angle.
    pub final_state: usize,
    /// That state's stable facing angle ψ (rad).
    pub psi_rad: f64,
    /// The part's final facing angle (rad, [0, 2π)).
    pub final_facing_rad: f64,
    /// Net rotation of the body in the world (rad, CCW positive), from its integrated motion.
    pub rotation_rad: f64,
    /// True rotation direction from the body's motion (CW = world angle decreasing); `None`
    /// when it turned less than [`NO_ROTATION_RAD`].
    pub direction_true: Option<Rotation>,
    /// Direction fo-sense read from the simulated wrench stream.
    pub direction_sensed: Option<Rotation>,
    /// The whole fo-sense observation of the stream.
    pub observation: Observation,
    /// When the final edge landed (s): the end of the first step in which the far end of the
    /// final edge touched the fence.
    pub landing_time_s: Option<f64>,
    /// True fence force just before landing (N): mean over 3 ms ending 1 ms before it.
    pub force_before_step_n: Option<f64>,
    /// The model's ideal force for landing on `final_state` in `direction_true` (N).
    pub ideal_force_n: Option<f64>,
    /// Mean true fence force over the second half of the final steady stretch (N); μ·m·g for a
    /// translating part.
    pub force_after_n: f64,
    /// μ·m·g of the part (N).
    pub sliding_friction_n: f64,
    /// The sensor samples (sensor frame).
    pub samples: Vec<WrenchSample>,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall-clock time of the simulation and the observation (s).
    pub wall_time_s: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Belt-friction support patches.
    pub patch_count: usize,
}

impl PushReport {
    /// Whether the final state is the one the model predicts.
    #[must_use]
    pub fn state_agrees(&self) -> bool {
        self.final_state == self.expected.state
    }

    /// Whether the true direction is the one the model predicts.
    #[must_use]
    pub fn direction_agrees(&self) -> bool {
        self.direction_true == self.expected.direction
    }

    /// Whether the sensed direction equals the true direction.
    #[must_use]
    pub fn sensed_agrees(&self) -> bool {
        self.direction_sensed == self.direction_true
    }

    /// Force before the step ÷ ideal force.
    #[must_use]
    pub fn force_ratio(&self) -> Option<f64> {
        Some(self.force_before_step_n? / self.ideal_force_n?)
    }
}

/// Converts fo-sense's direction to fo-geom's (same meaning: CW = contact jumps towards +y).
#[must_use]
pub fn rotation_of(direction: Direction) -> Rotation {
    match direction {
        Direction::Cw => Rotation::Cw,
        Direction::Ccw => Rotation::Ccw,
    }
}

/// Runs pushes of one part: the push model and ideal forces are built once.
#[derive(Debug, Clone)]
pub struct Pusher {
    part: Part,
    model: PushModel,
    ideal: Vec<IdealForces>,
    config: SimConfig,
    sense: SenseConfig,
}

impl Pusher {
    /// Validates `config` and builds the push model and the limit-surface ideal forces of `part`.
    pub fn new(part: &Part, config: &SimConfig) -> Result<Self, SimError> {
        config.validate()?;
        let model = PushModel::new(part);
        let surface = LimitSurface::new(part, &LimitSurfaceConfig::default())?;
        let ideal = surface.ideal_forces(&model)?;
        let min_force = ideal
            .iter()
            .map(|f| f.cw_n.min(f.ccw_n))
            .fold(part.sliding_friction_n(), f64::min);
        let sense = sense_config(config, min_force);
        Ok(Self {
            part: part.clone(),
            model,
            ideal,
            config: config.clone(),
            sense,
        })
    }

    /// Like [`Pusher::new`] with the sensor replaced by [`SensorConfig::for_forces`] of the
    /// part's smallest ideal force (keeping the configured placement, rate, filter and seed): a sensor
    /// that can read this part.
    pub fn with_matched_sensor(part: &Part, config: &SimConfig) -> Result<Self, SimError> {
        let mut pusher = Self::new(part, config)?;
        let min_force = pusher
            .ideal
            .iter()
            .map(|f| f.cw_n.min(f.ccw_n))
            .fold(part.sliding_friction_n(), f64::min);
        let mut sensor = SensorConfig::for_forces(min_force);
        sensor.fence_x_m = config.sensor.fence_x_m;
        sensor.sample_rate_hz = config.sensor.sample_rate_hz;
        sensor.filter_s = config.sensor.filter_s;
        sensor.seed = config.sensor.seed;
        pusher.config.sensor = sensor;
        pusher.config.validate()?;
        pusher.sense = sense_config(&pusher.config, min_force);
        Ok(pusher)
    }

    /// The part.
    #[must_use]
    pub fn part(&self) -> &Part {
        &self.part
    }

    /// The push model the simulation is compared with.
    #[must_use]
    pub fn model(&self) -> &PushModel {
        &self.model
    }

    /// Ideal forces per state (N).
    #[must_use]
    pub fn ideal_forces(&self) -> &[IdealForces] {
        &self.ideal
    }

    /// The simulation settings.
    #[must_use]
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The fo-sense settings matching the simulated sensor (placement, rate, noise).
    #[must_use]
    pub fn sense_config(&self) -> &SenseConfig {
        &self.sense
    }

    /// One push from facing angle `facing_rad` (rad) with the configured sensor seed.
    pub fn push(&self, facing_rad: f64) -> Result<PushReport, SimError> {
        self.push_seeded(facing_rad, self.config.sensor.seed)
    }

    /// One push from facing angle `facing_rad` (rad) with sensor noise seed `seed`.
    pub fn push_seeded(&self, facing_rad: f64, seed: u64) -> Result<PushReport, SimError> {
        if !facing_rad.is_finite() {
            return Err(SimError::NonFiniteFacing(facing_rad));
        }
        let expected = self.model.push(facing_rad)?;
        let started = Instant::now();
        let mut config = self.config.clone();
        config.sensor.seed = seed;
        let mut sim = ConveyorSim::new(&self.part, &config, facing_rad)?;
        let dt = config.time_step_s;
        let settle_steps = (config.settle_time_s / dt).ceil().max(1.0) as usize;
        let max_steps = (config.max_time_s / dt).ceil() as u64;
        let weight = self.part.sliding_friction_n();
        let start_angle = sim.pose().angle_rad;

        let mut samples = Vec::with_capacity(
            (config.max_time_s.min(10.0) * config.sensor.sample_rate_hz) as usize,
        );
        // Per step: true fence force (x) and the contact points (part frame, at most two kept:
        // a convex pair has one manifold of at most two points in 2-D).
        let mut force_x = Vec::new();
        let mut contact: Vec<[Option<Point2<f64>>; 2]> = Vec::new();
        let mut steady = 0usize;
        let mut settled_on = None;
        while sim.steps() < max_steps {
            if let Some(s) = sim.step()? {
                samples.push(s);
            }
            let f = sim.fence_force_n().x;
            force_x.push(f);
            let mut points = [None; 2];
            for (slot, c) in points.iter_mut().zip(sim.fence_contacts()) {
                *slot = Some(sim.to_part(c.point_m));
            }
            contact.push(points);
            let pose = sim.pose();
            let (nearest, distance) = self.nearest_state(pose.facing_rad);
            let flat = distance < FLAT_TOLERANCE_RAD
                && pose.angular_rad_s.abs() < STEADY_ANGULAR_RAD_S
                && f > 0.5 * weight;
            steady = if flat { steady + 1 } else { 0 };
            if steady >= settle_steps {
                settled_on = Some(nearest);
                break;
            }
        }
        let Some(final_state) = settled_on else {
            return Err(SimError::DidNotSettle {
                limit_s: config.max_time_s,
            });
        };
        let pose = sim.pose();
        let rotation = pose.angle_rad - start_angle;
        let direction_true = if rotation.abs() < NO_ROTATION_RAD {
            None
        } else if rotation < 0.0 {
            Some(Rotation::Cw)
        } else {
            Some(Rotation::Ccw)
        };
        let state = &self.model.states()[final_state];
        let n = force_x.len();
        // Landing: the first step in which the far end of the final edge touches the fence (the
        // end opposite the vertex that touches just before landing, DESIGN.md "Contact before
        // landing"); before that it cannot touch.
        let landing = direction_true.and_then(|d| {
            let far_end = state.contact_vertex(match d {
                Rotation::Cw => Rotation::Ccw,
                Rotation::Ccw => Rotation::Cw,
            });
            let near = 0.25 * state.edge_length_m();
            (0..n).find(|&k| {
                contact[k]
                    .iter()
                    .flatten()
                    .any(|p| (p - far_end).norm() < near)
            })
        });
        let landing_time_s = landing.map(|k| (k + 1) as f64 * dt);
        let guard = (BEFORE_GUARD_S / dt).round().max(1.0) as usize;
        let window = (BEFORE_WINDOW_S / dt).round().max(1.0) as usize;
        let force_before_step_n = landing.filter(|&k| k >= guard + window).and_then(|k| {
            let w: Vec<f64> = force_x[k - guard - window..k - guard]
                .iter()
                .copied()
                .filter(|f| *f > 0.0)
                .collect();
            (!w.is_empty()).then(|| w.iter().sum::<f64>() / w.len() as f64)
        });
        let ideal_force_n = direction_true.map(|d| self.ideal[final_state].for_direction(d));
        // The second half of the steady stretch, clear of the landing transient.
        let tail = &force_x[n.saturating_sub(settle_steps / 2)..];
        let force_after_n = tail.iter().sum::<f64>() / tail.len().max(1) as f64;

        let observation =
            observe(&samples, &self.sense).map_err(|e| SimError::Sense(e.to_string()))?;
        let direction_sensed = observation.direction.map(rotation_of);
        let wall_time_s = started.elapsed().as_secs_f64();
        Ok(PushReport {
            facing_rad,
            expected,
            final_state,
            psi_rad: state.psi_rad,
            final_facing_rad: pose.facing_rad,
            rotation_rad: rotation,
            direction_true,
            direction_sensed,
            observation,
            landing_time_s,
            force_before_step_n,
            ideal_force_n,
            force_after_n,
            sliding_friction_n: weight,
            samples,
            sim_time_s: sim.time_s(),
            wall_time_s,
            steps: sim.steps(),
            patch_count: sim.patch_count(),
        })
    }

    /// The stable state whose ψ is nearest `facing_rad`, and the distance (rad).
    fn nearest_state(&self, facing_rad: f64) -> (usize, f64) {
        self.model
            .states()
            .iter()
            .map(|s| (s.id, circular_distance(s.psi_rad, facing_rad)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY)) // ok: a validated part has at least one state
    }
}

/// fo-sense settings for the simulated sensor: its placement and rate, its noise with the
/// quantisation step q added as q/√12, and a contact threshold of a quarter of `min_force_n`
/// (the smallest force the part presses with) where that is below fo-sense's default.
#[must_use]
pub fn sense_config(config: &SimConfig, min_force_n: f64) -> SenseConfig {
    let s = &config.sensor;
    let with_step = |sigma: f64, counts: Option<f64>| {
        let q = counts.map_or(0.0, |k| 1.0 / k);
        (sigma * sigma + q * q / 12.0).sqrt()
    };
    SenseConfig {
        fence_x_m: s.fence_x_m,
        sample_rate_hz: s.sample_rate_hz,
        force_noise_n: with_step(s.force_noise_n, s.counts_per_n),
        torque_noise_nm: with_step(s.torque_noise_nm, s.counts_per_nm),
        contact_force_n: SenseConfig::default()
            .contact_force_n
            .min(0.25 * min_force_n),
        ..SenseConfig::default()
    }
}
