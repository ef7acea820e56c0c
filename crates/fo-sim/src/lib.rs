//! The simulated cell of **fo**: an independent rigid-body simulation of the push-align cell of
//! "Flexible Part Orienting Using Rotation Direction and Force Measurements" (§3 assumptions,
//! §4.1 push function, §7 sensing and ideal forces, §8 trials), to tell whether the push model
//! that the planner trusts holds for a part, and how often a plan orients it in an imperfect
//! cell.
//!
//! - [`ConveyorSim`]: the conveyor world seen from above — the part (its convex hull as the
//!   collider, the outline's mass and polar inertia about its centre of mass) rides a belt into
//!   a fixed, frictionless fence. Belt friction is applied by hand every step as the sum over
//!   support patches of Coulomb friction μ·N_k against each patch's slip ([`friction`]), with
//!   the pressure distribution of fo-geom's limit surface. rapier2d stays inside one private
//!   module; the API is nalgebra and `f64` in SI units.
//! - [`sensor::SimulatedSensor`]: the 6-axis force/torque sensor under the fence, sampling the
//!   wrench the part applies to the fence in the sensor frame of DESIGN.md, with seeded
//!   Gaussian noise, bias and quantisation.
//! - [`Pusher`]: one push from a facing angle until the part lies flat and steady, reported
//!   against the push model — final state, true and sensed (fo-sense) rotation direction, and
//!   the force just before landing against the ideal force.
//! - [`check`]: the same over many facing angles, with agreement rates and force-ratio
//!   statistics.
//! - [`cell`]: the cell's imperfections ([`CellConfig`], presets `ideal` and `paper`, TOML
//!   cell files) and [`SimulatedCell`], the rapier cell behind [`fo_plan::Cell`].
//! - [`trials`]: closed-loop trials of a plan from random orientations through
//!   [`fo_plan::run_plan`], in parallel and seeded, every failure classified.
//!
//! ```
//! use fo_geom::{Part, Rotation};
//! use fo_sim::{Pusher, SimConfig};
//!
//! let part = Part::from_toml_str(
//!     r#"
//!     name = "block"
//!     mass_kg = 0.2
//!     friction = 0.37
//!     outline = [[0, 0], [40, 0], [40, 20], [0, 20]]
//!     "#,
//!     "block.toml",
//! )?;
//! let pusher = Pusher::new(&fo_geom::Mechanics::new(&part), &SimConfig::default())?;
//! // From 30° the part turns CW onto its long side (state 1, ψ = 90°), as the model says.
//! let report = pusher.push(30f64.to_radians())?;
//! assert_eq!((report.final_state, report.direction_true), (1, Some(Rotation::Cw)));
//! assert_eq!(report.direction_sensed, report.direction_true);
//! // Quasi-static: the force just before landing is the limit surface's ideal force, and the
//! // part then slides flat against the fence with μ·m·g.
//! assert!(report.force_ratio().is_some_and(|r| (r - 1.0).abs() < 0.05));
//! assert!((report.force_after_n / part.sliding_friction_n() - 1.0).abs() < 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod backend;
pub mod cell;
pub mod check;
pub mod config;
pub mod conveyor;
pub mod error;
pub mod friction;
pub mod log;
pub mod mass;
pub mod push;
mod rng;
pub mod sensor;
pub mod trials;

pub use cell::{CellConfig, CellFailure, CellPreset, PushRecording, PushTruth, SimulatedCell};
pub use check::{CheckReport, CheckRow, ForceRatioStats, check_angles, run_check};
pub use config::{BeltSurface, SimConfig, fine_sensor};
pub use conveyor::{ConveyorSim, PartPose};
pub use error::SimError;
pub use fo_sense::{self, WrenchSample};
pub use log::{CellLog, LoggedPush};
pub use push::{PushReport, Pusher, TimedPose};
pub use trials::{
    FailureCause, PartTally, TrialConfig, TrialHooks, TrialOutcome, TrialPush, TrialRun,
    TrialsReport, run_multi_trials_with, run_trials, run_trials_with,
};
