//! The one error type of fo-show: what could not be computed or drawn, and for which figure.

use std::fmt;

/// A figure fo-show draws (names the figure in errors; [`Figure::file_name`] is the name
/// `fo show` writes it under).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Figure {
    /// The part's outline, hull, centre of mass and stable edges.
    Part,
    /// The radius function r(φ) and the width function.
    Radius,
    /// The push function φ → ψ.
    Push,
    /// The sensor action ranges of every state.
    Ranges,
    /// The ideal forces with their tolerance intervals.
    Forces,
    /// A plan tree.
    Plan,
    /// A push trace: contact location and force over time.
    Trace,
    /// A `fo sim --json` report.
    Report,
}

impl Figure {
    /// The five figures of a part, in the order `fo show PART` writes them.
    pub const OF_PART: [Figure; 5] = [
        Figure::Part,
        Figure::Radius,
        Figure::Push,
        Figure::Ranges,
        Figure::Forces,
    ];

    /// `part.svg`, `radius.svg`, …: the file name of the figure.
    #[must_use]
    pub fn file_name(self) -> &'static str {
        match self {
            Self::Part => "part.svg",
            Self::Radius => "radius.svg",
            Self::Push => "push.svg",
            Self::Ranges => "ranges.svg",
            Self::Forces => "forces.svg",
            Self::Plan => "plan.svg",
            Self::Trace => "trace.svg",
            Self::Report => "report.svg",
        }
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.file_name())
    }
}

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ShowError {
    /// The part's mechanics (ideal forces, action ranges) could not be computed.
    #[error("{figure}: {source}")]
    Geom {
        /// The figure.
        figure: Figure,
        /// What fo-geom said.
        #[source]
        source: fo_geom::GeomError,
    },
    /// The planner's model of the part could not be built (representative actions).
    #[error("{figure}: {source}")]
    Plan {
        /// The figure.
        figure: Figure,
        /// What fo-plan said.
        #[source]
        source: fo_plan::PlanError,
    },
    /// The push observer could not be configured for the trace.
    #[error("{figure}: {source}")]
    Sense {
        /// The figure.
        figure: Figure,
        /// What fo-sense said.
        #[source]
        source: fo_sense::SenseError,
    },
    /// A trace with no sample in it.
    #[error("{figure}: the trace has no samples")]
    EmptyTrace {
        /// The figure.
        figure: Figure,
    },
    /// A tolerance outside (0, 1) for the force intervals.
    #[error("{figure}: tolerance {tolerance} must be in (0, 1)")]
    BadTolerance {
        /// The figure.
        figure: Figure,
        /// The tolerance given.
        tolerance: f64,
    },
    /// A plan that is not the one the report's trials ran.
    #[error(
        "{figure}: the plan is for part \"{plan_part}\" with sensor {plan_sensor}, the report for \"{report_part}\" with sensor {report_sensor}"
    )]
    PlanNotOfReport {
        /// The figure.
        figure: Figure,
        /// The plan's part name.
        plan_part: String,
        /// The plan's sensor model.
        plan_sensor: fo_plan::SensorKind,
        /// The report's part name.
        report_part: String,
        /// The report's sensor model.
        report_sensor: fo_plan::SensorKind,
    },
    /// A file that is not a `fo sim --json` report.
    #[error("{figure}: not a fo sim report: {source}")]
    BadReport {
        /// The figure.
        figure: Figure,
        /// What the JSON reader said.
        #[source]
        source: serde_json::Error,
    },
    /// A report in a format this version does not read.
    #[error("{figure}: report format \"{format}\", expected \"{expected}\"", expected = crate::report::REPORT_FORMAT)]
    UnsupportedReportFormat {
        /// The figure.
        figure: Figure,
        /// The report's `format`.
        format: String,
    },
    /// The drawing backend failed.
    #[error("{figure}: drawing failed: {source}")]
    Draw {
        /// The figure.
        figure: Figure,
        /// The backend's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}
