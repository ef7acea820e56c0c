//! Orienting planners of **fo** (paper §4.4–6; DESIGN.md "Sensor models and readings", "What a
//! plan means"): state sets as `u64` bitsets, sensor models, representative actions, the
//! optimal AND/OR planner and the greedy polynomial planner, the `fo-plan/1` plan format with a
//! tree printer and Graphviz export, an [`Executor`] for a cell controller, the [`Cell`] trait
//! a controller implements with the plan runner [`run_plan`], and plan verification by replay
//! in the push model. A planner can be held to actions with a minimum margin against the
//! manipulator's rotation error ([`Planner::with_min_margin_rad`]). The optimal planner searches
//! within a [`Budget`] (default 10 s, [`Planner::with_budget`]): past it the plan is the best
//! found, never longer than the greedy plan, with `optimal: false` and its proven lower bound.
//! A planner of several parts ([`Planner::for_parts`], at most 64 states in all) makes one plan
//! whose every leaf knows which part arrived and its state (or symmetry class), for a feeder
//! carrying a mix of parts; [`Planner::identification`] prices telling them apart alone. What
//! the cell does not know ([`Uncertainty`]: the friction range, the centre of mass within a
//! square, the support pressure, the sensor's noise) gives force intervals and, with a
//! centre-of-mass range, the planner of the square's centres of mass
//! ([`Uncertainty::planner`], [`Planner::for_variants`]), whose plans hold for each of them
//! and plan for states stable for some of them only.
//!
//! ```
//! use fo_geom::Part;
//! use fo_plan::{Algorithm, Executor, GoalKind, Planner, Reading, SensorModel, Step};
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
//! // A rectangle's push function has two periods: direction readings orient it to symmetry.
//! let planner = Planner::new(&fo_geom::Mechanics::new(&part), SensorModel::Direction)?;
//! let plan = planner.plan(Algorithm::Optimal)?;
//! assert_eq!(plan.goal, GoalKind::SymmetryClass);
//! assert!(plan.length <= planner.n() / planner.push_model().period_count());
//!
//! // A manipulator that may err by 5°: every action keeps at least that margin.
//! let careful = planner.clone().with_min_margin_rad(5f64.to_radians())?;
//! let robust = careful.plan(Algorithm::Optimal)?;
//! assert!(robust.smallest_margin_deg >= 5.0 && robust.length >= plan.length);
//!
//! // A controller follows it with the readings of each push.
//! let mut exec = Executor::new(plan)?;
//! let Step::Push(first) = exec.next_step() else {
//!     return Err("a plan starts with a push".into());
//! };
//! assert_eq!(first.rotate_ccw_deg, 0.0);
//! let mut step = exec.observe(&Reading::direction(fo_geom::Rotation::Cw))?;
//! while let Step::Push(_) = step {
//!     step = exec.observe(&Reading::direction(fo_geom::Rotation::Ccw))?;
//! }
//! assert!(matches!(step, Step::Done { .. }));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod algorithm;
mod arcs;
pub mod budget;
pub mod calibration;
pub mod cell;
mod cover;
#[cfg(test)]
mod cross_check;
mod decisions;
pub mod error;
pub mod executor;
mod family;
mod greedy;
pub mod intervals;
mod leaves;
mod levels;
pub mod model;
mod optimal;
pub mod plan;
pub mod planner;
mod readings;
pub mod render;
pub mod robust;
mod search;
pub mod sensor;
mod sensor_kind;
mod sensorless;
pub mod set;
pub mod uncertainty;
pub mod verify;

pub use algorithm::Algorithm;
pub use budget::{Budget, DEFAULT_TIME_LIMIT_S};
pub use calibration::{
    Calibration, CalibrationConfig, ObservedForces, READINGS_FORMAT, ReadingsFile, RecordedPush,
    Unfit, Unobserved, calibrate,
};
pub use cell::{
    Cell, DEFAULT_MAX_PUSHES, FailedPush, ModelCell, PushRecord, Run, RunConfig, RunOutcome,
    run_plan,
};
pub use error::PlanError;
pub use executor::{BranchCondition, ExecError, Executor, PushCommand, Reading, Step};
pub use intervals::{ForceInterval, ForceIntervals};
pub use model::{
    GoalKind, MIN_OVERLAP_WIDTH_RAD, Model, Outcome, PartStates, RepresentativeAction,
};
pub use plan::{
    Action, Branch, DoneNode, FIRST_PUSH_MARGIN_DEG, Node, PLAN_FORMAT, PartRef, Plan, PlanPart,
    PlanVariant, PushNode, SensorSpec, StateEntry,
};
pub use planner::{IdentificationLength, PlannedPart, Planner, parts_hash};
pub use robust::UncertaintyReport;
pub use sensor::{DEFAULT_DIAMETER_DELTA_M, DEFAULT_FORCE_TOLERANCE, SensorKind, SensorModel};
pub use set::StateSet;
pub use uncertainty::{PressureRange, Uncertainty};
pub use verify::{VerifyConfig, VerifyReport, verify};
