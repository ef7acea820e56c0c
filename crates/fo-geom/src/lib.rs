//! Part model and push mechanics of **fo**: force-sensing part orienting after
//! "Flexible Part Orienting Using Rotation Direction and Force Measurements" (§3, §4.1–4.4, §7.2).
//!
//! A [`Part`] is a validated planar outline with mass, friction and centre of mass. Its
//! [`PushModel`] gives the radius function, the stable states (numbered by increasing stable
//! facing angle ψ) with their basins, the push function and rotation direction, the width
//! function, the symmetry period count and the sensor action ranges. The [`LimitSurface`] gives
//! the friction wrench of a motion, the motion produced by an applied wrench, and the ideal
//! fence force for landing on each state.
//!
//! Units are SI inside (metres, kilograms, newtons, radians); part files are in millimetres by
//! default. Frames and signs follow DESIGN.md: the facing angle φ is world +x in the part frame,
//! a push decreasing r turns the part CW when φ increases and CCW when φ decreases.
//!
//! ```
//! use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PushModel, Rotation};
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
//! let model = PushModel::new(&part);
//! assert_eq!((model.n(), model.period_count()), (4, 2));
//!
//! // Facing 20° from the long side's normal: the part turns CCW back onto state 0 (ψ = 0°).
//! let out = model.push(20f64.to_radians())?;
//! assert_eq!((out.state, out.direction), (0, Some(Rotation::Ccw)));
//!
//! // The fence force just before that edge lands is below μ·m·g.
//! let surface = LimitSurface::new(&part, &LimitSurfaceConfig::default())?;
//! let forces = surface.ideal_forces(&model)?;
//! assert!(forces[0].ccw_n < part.sliding_friction_n());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod angle;
pub mod error;
mod hull;
pub mod limit_surface;
pub mod mechanics;
pub mod number;
pub mod part;
pub mod polygon;
pub mod pressure;
pub mod push;
pub mod quadrature;
pub mod ranges;
mod sliding;
pub mod sweep;
pub mod symmetry;

pub use error::{GeomError, PartError, PartErrorKind};
pub use limit_surface::{IdealForces, LimitSurface, LimitSurfaceConfig, Motion, Twist, Wrench};
pub use mechanics::Mechanics;
pub use part::{MAX_STABLE_STATES, Part, PartSpec};
pub use pressure::SupportPatch;
pub use push::{Basin, PushModel, PushOutcome, Rotation, StableState, UnstableEdge};
pub use ranges::ActionRange;

/// Standard gravity (m/s²) used for the weight m·g.
pub const GRAVITY_M_S2: f64 = 9.81;
