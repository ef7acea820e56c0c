//! Figures of **fo** as SVG: the paper's pictures ("Flexible Part Orienting Using Rotation
//! Direction and Force Measurements", figures of §4–§8) drawn from the libraries' own values.
//!
//! - [`part`]: the outline, its convex hull, the centre of mass, the stable edges numbered
//!   with their ψ, the unstable edges, the fence, a scale bar; drawn through a known
//!   [`PartLayout`] (millimetres to pixels), written on the figure as data attributes.
//! - [`radius`]: the radius function r(φ) (Def. 4.1) with the stable angles, the basins and
//!   the maxima, and the width function w(φ) = r(φ) + r(φ + π) under it.
//! - [`push`]: the push function φ → ψ (Def. 4.2–4.3) as a step plot, CW and CCW arrivals.
//! - [`ranges`]: per state, the sensor action ranges over θ (§4.4, eq. 3) with the states and
//!   directions they lead to, and the representative actions (§4.5).
//! - [`forces`]: the ideal fence forces (§7.2) per state and direction with their
//!   f·(1 ± tolerance) intervals.
//! - [`tree`]: a plan tree (§5), laid out without crossing edges.
//! - [`trace`]: one push's contact location (eq. 5–6) and force over time, from wrench samples
//!   of any source, with the steps, the window the force before the final step was read on,
//!   and the anomalies the [`PushObserver`](fo_sense::PushObserver) reported.
//! - [`report`]: a `fo sim --json` report (§8 trials): outcomes by cause, pushes per trial
//!   against the plan length, readings per branch against the plan's intervals.
//!
//! Every figure is a standalone SVG document (a `String`) with a title, axis labels with
//! units and a legend where colours mean something; text is SVG `<text>` (no font files are
//! read). Charts are drawn with `plotters`' SVG backend, the part drawing and the tree
//! directly.
//!
//! ```
//! use fo_geom::{Mechanics, Part};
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
//! let mechanics = Mechanics::new(&part);
//! let svg = fo_show::part::part_svg(&mechanics)?;
//! assert!(svg.starts_with("<svg") && svg.contains("center-of-mass"));
//! // The figure's millimetre-to-pixel mapping: the centre of mass (20, 10) mm is drawn here.
//! let layout = fo_show::PartLayout::new(&part);
//! let (x_px, y_px) = layout.to_px_mm(20.0, 10.0);
//! assert!(svg.contains(&format!("cx=\"{x_px:.2}\" cy=\"{y_px:.2}\"")));
//! let radius = fo_show::radius::radius_svg(mechanics.push_model(), part.name())?;
//! assert!(radius.contains("r(φ)"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod chart;
pub mod error;
pub mod forces;
pub mod part;
pub mod push;
pub mod radius;
pub mod ranges;
pub mod report;
mod svg;
pub mod trace;
pub mod tree;

pub use error::{Figure, ShowError};
pub use part::PartLayout;
pub use report::SimReport;
