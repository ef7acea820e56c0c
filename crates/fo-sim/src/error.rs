//! Typed errors of fo-sim: a configuration or start pose that cannot be simulated, a push that
//! did not settle, and failures of the model or the sensing it compares against.

/// Why a simulation could not be set up or did not finish.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A configuration field is out of range; names the field, its value and the range.
    #[error("{field} = {value}: {why}")]
    InvalidConfig {
        /// The field, e.g. `belt_speed_m_s`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What the field must be.
        why: &'static str,
    },
    /// The facing angle to start from is NaN or infinite.
    #[error("facing angle {0} is not finite")]
    NonFiniteFacing(f64),
    /// The part did not lie flat and steady on the fence within the time allowed.
    #[error("the part did not settle on the fence within {limit_s} s of simulated time")]
    DidNotSettle {
        /// The simulated-time limit (s).
        limit_s: f64,
    },
    /// The physics state became non-finite.
    #[error("the simulation diverged at t = {t_s} s")]
    Diverged {
        /// Simulated time of the failure (s).
        t_s: f64,
    },
    /// The physics backend refused the scene.
    #[error("physics backend: {0}")]
    Backend(String),
    /// The sensor description is invalid (names the field).
    #[error(transparent)]
    Sensor(std::sync::Arc<fo_sense::SenseError>),
    /// fo-sense refused the simulated wrench stream or its settings.
    #[error("sensing")]
    Sense(#[source] std::sync::Arc<fo_sense::SenseError>),
    /// A cell file could not be read or has a bad field (the message names it).
    #[error("{file}: {why}")]
    CellFile {
        /// The file as the user named it.
        file: String,
        /// What is wrong, naming the field.
        why: String,
    },
    /// The part with the cell's added mass is not a valid part.
    #[error("the loaded part")]
    Part(#[source] fo_geom::PartError),
    /// The plan cannot be executed.
    #[error("plan")]
    Plan(#[source] fo_plan::PlanError),
    /// The push model or limit surface could not answer.
    #[error(transparent)]
    Geom(#[from] fo_geom::GeomError),
    /// Writing the MCAP log failed.
    #[error("writing the log")]
    Log(#[source] std::sync::Arc<fo_mcap::LogError>),
}
