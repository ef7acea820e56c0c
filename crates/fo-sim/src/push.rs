//! One simulated push (paper §4.1 push function, §7.1 sensing, §7.2 ideal forces): the part
//! rides the belt into the fence from a facing angle and turns until it lies flat and steady;
//! the report compares the outcome, the true and sensed rotation direction and the force just
//! before landing with the push model and the limit surface.

use std::time::Instant;

use fo_geom::angle::circular_distance;
use fo_geom::{IdealForces, Mechanics, Part, PushModel, PushOutcome, Rotation};
use nalgebra::Point2;

use fo_sense::{FtSensor, Observation, SenseConfig, WrenchSample, observe};

use crate::config::SimConfig;
use crate::conveyor::{ConveyorSim, PartPose};
use crate::error::SimError;

/// The part lies flat when its facing angle is this close to a stable angle ψ (rad): 0.5°.
pub const FLAT_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// … and steady when it turns slower than this (rad/s).
pub const STEADY_ANGULAR_RAD_S: f64 = 0.01;
/// A net rotation smaller than this (rad, 0.2°) is "met the fence flat": no direction.
pub const NO_ROTATION_RAD: f64 = 0.2 * std::f64::consts::PI / 180.0;
/// The true force before landing is averaged over this long (s; an even number of steps, as
/// the solver can alternate between two contact forces from one step to the next) …
const BEFORE_WINDOW_S: f64 = 0.01;
/// … ending this long before the landing step (s), clear of the impact.
const BEFORE_GUARD_S: f64 = 0.001;
/// The part's pose is kept this often (s): 100 Hz, for logs and figures.
pub const POSE_PERIOD_S: f64 = 0.01;

/// The part's true pose at one time of a push.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedPose {
    /// Time since the push began (s).
    pub t_s: f64,
    /// The pose then (world frame).
    pub pose: PartPose,
}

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
    /// True fence force just before landing (N): median over 10 ms ending 1 ms before it.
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
    /// The noise-free fence wrench of every physics step (sensor frame, time = the step's
    /// end): what [`crate::sensor::resample`] turns into the stream of any other sensor.
    pub true_wrench: Vec<WrenchSample>,
    /// The part's true pose every [`POSE_PERIOD_S`] from the start, and at the end.
    pub poses: Vec<TimedPose>,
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

/// Runs pushes of one part, with its mechanics built once.
#[derive(Debug, Clone)]
pub struct Pusher {
    mechanics: Mechanics,
    config: SimConfig,
    sense: SenseConfig,
}

impl Pusher {
    /// Validates `config` and makes sure the part's ideal forces can be computed.
    pub fn new(mechanics: &Mechanics, config: &SimConfig) -> Result<Self, SimError> {
        config.validate()?;
        mechanics.ideal_forces()?;
        Ok(Self {
            mechanics: mechanics.clone(),
            config: config.clone(),
            sense: SenseConfig::for_part(config.sensor.clone(), mechanics.push_model()),
        })
    }

    /// Like [`Pusher::new`] with the sensor replaced by [`FtSensor::for_forces`] of the part's
    /// smallest force (keeping the configured placement, rate and filter): a sensor that can
    /// read this part by the rules of thumb of §7.1.4.
    pub fn with_matched_sensor(
        mechanics: &Mechanics,
        config: &SimConfig,
    ) -> Result<Self, SimError> {
        let mut config = config.clone();
        config.sensor = matched_sensor(mechanics, &config.sensor)?;
        Self::new(mechanics, &config)
    }

    /// The part's mechanics.
    #[must_use]
    pub fn mechanics(&self) -> &Mechanics {
        &self.mechanics
    }

    /// The part.
    #[must_use]
    pub fn part(&self) -> &Part {
        self.mechanics.part()
    }

    /// The push model the simulation is compared with.
    #[must_use]
    pub fn model(&self) -> &PushModel {
        self.mechanics.push_model()
    }

    /// Ideal forces per state (N).
    #[must_use]
    pub fn ideal_forces(&self) -> &[IdealForces] {
        // ok: `Pusher::new` computed them, so they are there.
        self.mechanics.ideal_forces().unwrap_or(&[])
    }

    /// The simulation settings.
    #[must_use]
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The fo-sense settings of the simulated sensor: its description and default detector
    /// settings, what `fo sense` uses on a trace that carries that description.
    #[must_use]
    pub fn sense_config(&self) -> &SenseConfig {
        &self.sense
    }

    /// One push from facing angle `facing_rad` (rad) with the configured sensor seed.
    pub fn push(&self, facing_rad: f64) -> Result<PushReport, SimError> {
        self.push_seeded(facing_rad, self.config.noise_seed)
    }

    /// One push from facing angle `facing_rad` (rad) with sensor noise seed `seed`.
    pub fn push_seeded(&self, facing_rad: f64, seed: u64) -> Result<PushReport, SimError> {
        let mut config = self.config.clone();
        config.noise_seed = seed;
        self.run(facing_rad, &config, &self.sense)
    }

    /// One push from facing angle `facing_rad` (rad) in the world `config` instead of the
    /// pusher's own (another seed, belt surface, start or sensor: a cell varies them from push
    /// to push); the conveyor world checks `config`.
    pub fn push_with(&self, facing_rad: f64, config: &SimConfig) -> Result<PushReport, SimError> {
        let sense = if config.sensor == self.config.sensor {
            &self.sense
        } else {
            &SenseConfig::for_part(config.sensor.clone(), self.model())
        };
        self.run(facing_rad, config, sense)
    }

    fn run(
        &self,
        facing_rad: f64,
        config: &SimConfig,
        sense: &SenseConfig,
    ) -> Result<PushReport, SimError> {
        if !facing_rad.is_finite() {
            return Err(SimError::NonFiniteFacing(facing_rad));
        }
        let expected = self.model().push(facing_rad)?;
        let started = Instant::now();
        let mut sim = ConveyorSim::new(&self.mechanics, config, facing_rad)?;
        let dt = config.time_step_s;
        let settle_steps = (config.settle_time_s / dt).ceil().max(1.0) as usize;
        let max_steps = (config.max_time_s / dt).ceil() as u64;
        let weight = self.part().sliding_friction_n();
        let start_angle = sim.pose().angle_rad;

        let mut samples = Vec::with_capacity(
            (config.max_time_s.min(10.0) * config.sensor.sample_rate_hz) as usize,
        );
        // Per step: true fence force (x) and the contact points (part frame, at most two kept:
        // a convex pair has one manifold of at most two points in 2-D).
        let mut force_x = Vec::new();
        let mut true_wrench = Vec::new();
        let mut contact: Vec<[Option<Point2<f64>>; 2]> = Vec::new();
        let mut steady = 0usize;
        let mut settled_on = None;
        let pose_every = (POSE_PERIOD_S / dt).round().max(1.0) as u64;
        let mut poses = vec![TimedPose {
            t_s: 0.0,
            pose: sim.pose(),
        }];
        while sim.steps() < max_steps {
            if let Some(s) = sim.step()? {
                samples.push(s);
            }
            if sim.steps() % pose_every == 0 {
                poses.push(TimedPose {
                    t_s: sim.time_s(),
                    pose: sim.pose(),
                });
            }
            true_wrench.push(sim.true_wrench());
            let f = sim.fence_force_n().x;
            force_x.push(f);
            let mut points = [None; 2];
            for (slot, c) in points.iter_mut().zip(sim.fence_contacts()) {
                *slot = Some(sim.to_part(c.point_m));
            }
            contact.push(points);
            let pose = sim.pose();
            let (nearest, distance) = self.nearest_state(pose.facing_rad);
            // Flat: near ψ, turning slowly, pressing, and the edge flush on the fence (a
            // contact at each end). Near ψ alone is not enough: a part can start a push on
            // the vertex next to a short edge, within a fraction of a degree of its ψ, and
            // turn slowly away at first.
            let flat = distance < FLAT_TOLERANCE_RAD
                && pose.angular_rad_s.abs() < STEADY_ANGULAR_RAD_S
                && f > 0.5 * weight
                && self.edge_flush(nearest, &points);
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
        if poses.last().is_some_and(|p| p.t_s < sim.time_s()) {
            poses.push(TimedPose {
                t_s: sim.time_s(),
                pose,
            });
        }
        let rotation = pose.angle_rad - start_angle;
        let direction_true = if rotation.abs() < NO_ROTATION_RAD {
            None
        } else if rotation < 0.0 {
            Some(Rotation::Cw)
        } else {
            Some(Rotation::Ccw)
        };
        let state = &self.model().states()[final_state];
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
        // The median over the window: one-step impulses of the contact solver (a part's far
        // vertex grazing the fence) are no force the part pressed with; for forces alternating
        // step by step it is their mean.
        let force_before_step_n = landing.filter(|&k| k >= guard + window).and_then(|k| {
            let mut w: Vec<f64> = force_x[k - guard - window..k - guard]
                .iter()
                .copied()
                .filter(|f| *f > 0.0)
                .collect();
            w.sort_by(f64::total_cmp);
            let m = w.len() / 2;
            match w.len() {
                0 => None,
                n if n % 2 == 1 => Some(w[m]),
                _ => Some(0.5 * (w[m - 1] + w[m])),
            }
        });
        let ideal_force_n = direction_true
            .and_then(|d| Some(self.ideal_forces().get(final_state)?.for_direction(d)));
        // The second half of the steady stretch, clear of the landing transient.
        let tail = &force_x[n.saturating_sub(settle_steps / 2)..];
        let force_after_n = tail.iter().sum::<f64>() / tail.len().max(1) as f64;

        let observation = observe(&samples, sense).map_err(|e| SimError::Sense(e.into()))?;
        let direction_sensed = observation.direction;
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
            true_wrench,
            poses,
            sim_time_s: sim.time_s(),
            wall_time_s,
            steps: sim.steps(),
            patch_count: sim.patch_count(),
        })
    }

    /// Whether both ends of `state`'s edge touch the fence: one of the contact points (part
    /// frame) within a quarter of the edge's length of each end.
    fn edge_flush(&self, state: usize, points: &[Option<Point2<f64>>; 2]) -> bool {
        let Some(st) = self.model().states().get(state) else {
            return false;
        };
        let near = 0.25 * st.edge_length_m();
        st.edge_m
            .iter()
            .all(|end| points.iter().flatten().any(|p| (p - end).norm() < near))
    }

    /// The stable state whose ψ is nearest `facing_rad`, and the distance (rad).
    fn nearest_state(&self, facing_rad: f64) -> (usize, f64) {
        self.model()
            .states()
            .iter()
            .map(|s| (s.id, circular_distance(s.psi_rad, facing_rad)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY)) // ok: a validated part has at least one state
    }
}

/// [`FtSensor::for_forces`] of the part's smallest force, placed, sampled and filtered as
/// `placement`.
pub fn matched_sensor(mechanics: &Mechanics, placement: &FtSensor) -> Result<FtSensor, SimError> {
    let mut sensor = FtSensor::for_forces(mechanics.min_force_n()?);
    sensor.fence_sensor_x_m = placement.fence_sensor_x_m;
    sensor.sample_rate_hz = placement.sample_rate_hz;
    sensor.filter_s = placement.filter_s;
    Ok(sensor)
}
