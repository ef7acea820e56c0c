//! **fo**, force-sensing part orienting: the one dependency of a cell controller. A part on a
//! conveyor is pushed into a fence on a force/torque sensor, turned by a manipulator and pushed
//! again, following a conditional plan that branches on what the sensor read, until its
//! orientation is known. This crate re-exports the crates that do it:
//!
//! - [`geom`] (`fo-geom`): the part, its outline and convex hull, and its push mechanics, built
//!   once in a [`Mechanics`](geom::Mechanics): stable states, the push function with rotation
//!   direction, widths, symmetry, and the limit surface with the ideal fence forces.
//! - [`plan`] (`fo-plan`): sensor models, the optimal and greedy planners, the `fo-plan/1`
//!   plan format, the [`Executor`](plan::Executor) that walks a plan, and the
//!   [`Cell`](plan::Cell) trait with [`run_plan`](plan::run_plan) that drive a cell with it.
//! - [`sense`] (`fo-sense`): wrench samples from the F/T sensor to the observation of one push
//!   (rotation direction, force just before the step), streaming with a
//!   [`PushObserver`](sense::PushObserver); sensor selection.
//! - [`netft`] (`fo-netft`): live input from an ATI Net F/T over its RDT protocol, split into
//!   pushes as they happen; a stand-in device that replays a trace.
//! - [`sim`] (`fo-sim`): the same cell simulated in rapier2d, with a simulated F/T sensor, for
//!   checking the push model and rehearsing plans; MCAP logs of its runs.
//! - [`mcap`] (`fo-mcap`): ROS 2 MCAP logs: writing the messages fo logs, reading the
//!   WrenchStamped stream of any recording (fo's, or a real cell's rosbag2).
//!
//! The `fo` command is built from this package too, behind the default feature `cli`; a
//! controller that needs only the library turns it off (`default-features = false`) and does
//! not compile the command's dependencies.
//!
//! # A controller loop
//!
//! Plan once for the part and sensor, then let [`run_plan`](plan::run_plan) ask the cell for
//! one push after another. Here the cell is a stand-in that knows the part's true orientation
//! and answers with what the push model predicts; the comments say where a real controller
//! talks to its robot and its F/T sensor.
//!
//! ```
//! use fo::geom::{GeomError, Mechanics, Part, PushModel};
//! use fo::plan::{
//!     Algorithm, Cell, Executor, Planner, PushCommand, Reading, RunConfig, RunOutcome,
//!     SensorModel, run_plan,
//! };
//!
//! /// A cell that holds the part's true facing angle (rad, part frame) and pushes it by the
//! /// push model.
//! struct ModelCell<'a> {
//!     model: &'a PushModel,
//!     facing_rad: f64,
//!     state: Option<usize>,
//! }
//!
//! impl Cell for ModelCell<'_> {
//!     // A real cell's failures: a missed pick, an F/T driver error, a sensing anomaly.
//!     type Failure = GeomError;
//!
//!     fn push(&mut self, command: &PushCommand) -> Result<Reading, GeomError> {
//!         // A real controller commands its robot here: pick the part, turn it CCW by
//!         // `command.rotate_ccw_deg`, put it back upstream, and let the belt carry it into
//!         // the fence. While it does, it feeds every sample of its F/T driver to a
//!         // `fo::sense::PushObserver` (`observer.push(&sample)`) and, once the part lies
//!         // still, returns `Reading::from(&observer.observation())` (or a failure when the
//!         // observation has anomalies).
//!         let phi = self.facing_rad - command.rotate_ccw_deg.to_radians();
//!         let outcome = self.model.push(phi)?;
//!         self.facing_rad = self.model.states()[outcome.state].psi_rad;
//!         self.state = Some(outcome.state);
//!         Ok(Reading { direction: outcome.direction, ..Reading::default() })
//!     }
//! }
//!
//! let part = Part::from_toml_str(
//!     r#"
//!     name = "l-bracket"
//!     mass_kg = 0.2
//!     friction = 0.37
//!     outline = [[0, 0], [60, 0], [60, 10], [10, 10], [10, 40], [0, 40]]
//!     "#,
//!     "l-bracket.toml",
//! )?;
//! let mechanics = Mechanics::new(&part);
//! let planner = Planner::new(&mechanics, SensorModel::Direction)?;
//! let mut executor = Executor::new(planner.plan(Algorithm::Optimal)?)?;
//!
//! // The part arrives in an orientation the controller does not know.
//! let mut cell = ModelCell { model: mechanics.push_model(), facing_rad: 2.0, state: None };
//! // With the planner, a reading that fits no branch makes the runner re-plan.
//! let run = run_plan(&mut executor, &mut cell, Some(&planner), &RunConfig::default());
//! let RunOutcome::Done { states, .. } = &run.outcome else {
//!     panic!("not oriented: {:?}", run.outcome);
//! };
//! assert!(states.contains(&cell.state.unwrap()));
//! println!("oriented in {} pushes: state {states:?}", run.pushes.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

#[doc(inline)]
pub use fo_geom as geom;
#[doc(inline)]
pub use fo_mcap as mcap;
#[doc(inline)]
pub use fo_netft as netft;
#[doc(inline)]
pub use fo_plan as plan;
#[doc(inline)]
pub use fo_sense as sense;
#[doc(inline)]
pub use fo_sim as sim;
