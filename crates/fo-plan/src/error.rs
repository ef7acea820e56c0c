//! Typed errors of fo-plan: bad sensor parameters, planning failures, plan files and execution.

use fo_geom::GeomError;

use crate::sensor_kind::SensorKind;
use crate::set::StateSet;

/// Why a planner, a plan file or a plan check was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The sensor name is not one of `none`, `direction`, `force`, `diameter`.
    #[error("unknown sensor \"{0}\": expected none, direction, force or diameter")]
    UnknownSensor(String),
    /// The planner name is not `optimal` or `greedy`.
    #[error("unknown planner \"{0}\": expected optimal or greedy")]
    UnknownPlanner(String),
    /// The force tolerance is outside (0, 1).
    #[error("force tolerance {0} is outside (0, 1)")]
    BadTolerance(f64),
    /// The diameter sensor's delta is negative or not finite.
    #[error("diameter delta {0} mm must be finite and ≥ 0")]
    BadDelta(f64),
    /// The minimum margin asked of a planner is negative or not finite.
    #[error("minimum margin {margin_rad} rad must be finite and ≥ 0")]
    BadMinMargin {
        /// The margin asked for (rad).
        margin_rad: f64,
    },
    /// A force interval given to the planner is not one.
    #[error("force interval of state {state} reached {direction}: [{lo_n}, {hi_n}] N: {why}")]
    BadForceInterval {
        /// The state.
        state: usize,
        /// The direction.
        direction: fo_geom::Rotation,
        /// Lower bound (N).
        lo_n: f64,
        /// Upper bound (N).
        hi_n: f64,
        /// What is wrong.
        why: &'static str,
    },
    /// A calibration setting is out of range.
    #[error("calibration: {why}")]
    BadCalibration {
        /// What is wrong.
        why: &'static str,
    },
    /// An uncertainty model is out of range.
    #[error("uncertainty field `{field}`: {why}")]
    BadUncertainty {
        /// The field, as in the uncertainty file.
        field: &'static str,
        /// What is wrong.
        why: &'static str,
    },
    /// A readings file cannot be planned with.
    #[error("readings: {why}")]
    BadReadings {
        /// What is wrong.
        why: String,
    },
    /// A readings file's entry whose numbers are out of order (or not finite): the interval
    /// must hold every force seen, and the mean lie among them.
    #[error(
        "readings: state {state} {direction}: needs 0 ≤ lo_n ≤ min_n ≤ mean_n ≤ max_n ≤ hi_n, hi_n > 0, \
         has lo_n {lo_n}, min_n {min_n}, mean_n {mean_n}, max_n {max_n}, hi_n {hi_n}"
    )]
    ReadingsOutOfOrder {
        /// The state of the entry.
        state: usize,
        /// Its direction.
        direction: fo_geom::Rotation,
        /// Its interval's lower end (N).
        lo_n: f64,
        /// Smallest force seen (N).
        min_n: f64,
        /// Mean force (N).
        mean_n: f64,
        /// Largest force seen (N).
        max_n: f64,
        /// Its interval's upper end (N).
        hi_n: f64,
    },
    /// Force intervals were given to a planner that reads no force.
    #[error("force intervals need the force sensor model, not {0}")]
    IntervalsWithoutForce(SensorKind),
    /// The push model could not answer a query.
    #[error(transparent)]
    Geom(#[from] GeomError),
    /// No plan reaches the goal from these states within the depth searched.
    #[error("no plan orients states {states} within {max_pushes} pushes")]
    NoPlan {
        /// The states that cannot be oriented.
        states: StateSet,
        /// The largest plan length searched.
        max_pushes: usize,
    },
    /// No plan reaches the goal from these states when every action must have at least the
    /// planner's minimum margin ([`crate::Planner::with_min_margin_rad`]): the overlap ranges
    /// at least twice that wide do not bring them down to a goal within the depth searched.
    #[error(
        "no plan orients states {states} within {max_pushes} pushes with every action's margin at least {min_margin_deg}° (overlap ranges at least {range_deg}° wide)",
        min_margin_deg = degrees(*min_margin_rad),
        range_deg = degrees(2.0 * min_margin_rad)
    )]
    NoPlanWithinMargin {
        /// The states that cannot be oriented with such actions.
        states: StateSet,
        /// The minimum margin (rad).
        min_margin_rad: f64,
        /// The largest plan length searched (2n + 2, past the 2n − 1 pushes that orient any
        /// part blind when every overlap range is an action).
        max_pushes: usize,
    },
    /// Several parts have more than 64 stable states in all (a plan's state sets are 64-bit
    /// sets).
    #[error(
        "{total} stable states over all parts ({list}), more than 64",
        total = states.iter().sum::<usize>(),
        list = states.iter().map(ToString::to_string).collect::<Vec<_>>().join(" + ")
    )]
    TooManyStates {
        /// Each part's number of stable states, in the order given.
        states: Vec<usize>,
    },
    /// A plan for several parts must tell them apart, and this sensor model reads nothing.
    #[error("sensor {0} reads nothing, so it cannot tell several parts apart")]
    PartsNeedReadings(SensorKind),
    /// Two parts no plan tells apart with the sensor model (and minimum margin): whatever the
    /// pushes, some state of one and some state of the other always read alike.
    #[error("parts \"{first}\" and \"{second}\" cannot be told apart with the {sensor} sensor")]
    PartsInseparable {
        /// One part's name.
        first: String,
        /// The other's.
        second: String,
        /// The sensor model.
        sensor: SensorKind,
    },
    /// Two parts given to one planner have the same name (plans name the part that arrived).
    #[error("parts {first} and {second} (counting from 1) are both named \"{name}\"")]
    DuplicatePartName {
        /// The name.
        name: String,
        /// The first part with it (index from 1).
        first: usize,
        /// The second (index from 1).
        second: usize,
    },
    /// Something planned for one part alone was asked of a planner of several parts.
    #[error("{what} apply to one part, not to a plan for several parts")]
    NotForSeveralParts {
        /// What was asked (`"force intervals"`).
        what: &'static str,
    },
    /// The time limit of a planner's budget is negative or not finite.
    #[error("time limit {time_limit_s} s must be finite and ≥ 0")]
    BadTimeLimit {
        /// The time limit asked for (s).
        time_limit_s: f64,
    },
    /// The centres of mass a plan for a centre-of-mass range is made with have more than 64
    /// stable states in all, even with the square's corners and centre alone.
    #[error(
        "the centre-of-mass range's {} samples have {} stable states in all ({}), more than 64: give a smaller center_of_mass_mm",
        states.len(),
        states.iter().sum::<usize>(),
        states.iter().map(ToString::to_string).collect::<Vec<_>>().join(" + ")
    )]
    TooManyVariantStates {
        /// Each sample's number of stable states, the part's own first.
        states: Vec<usize>,
    },
    /// The centre-of-mass variants of a part cannot be planned for: fewer than two, a first
    /// one that is not the part itself, or one that is not the part with only its centre of
    /// mass moved.
    #[error("centre-of-mass variant {variant}: {why}")]
    BadVariants {
        /// Index of the variant (0 is the part itself).
        variant: usize,
        /// What is wrong.
        why: &'static str,
    },
    /// A state set named a state the part does not have, or was empty.
    #[error("state set {states} is not a non-empty set of the part's {n} states")]
    BadStates {
        /// The states asked for (empty when the part has no usable states at all).
        states: StateSet,
        /// The part's number of stable states.
        n: usize,
    },
    /// The ideal forces given do not match the part's states.
    #[error("{got} ideal forces given for {n} stable states")]
    ForceCount {
        /// Forces given.
        got: usize,
        /// States of the part.
        n: usize,
    },
    /// A plan file could not be parsed (the JSON parser's message, which names unknown
    /// planners, goals and sensors and what was expected) or its tree is inconsistent.
    #[error("plan: {0}")]
    BadPlan(String),
    /// The plan's format tag is not [`crate::PLAN_FORMAT`].
    #[error("plan: format \"{0}\" is not \"{expected}\"", expected = crate::PLAN_FORMAT)]
    UnsupportedFormat(String),
    /// The plan's sensor lacks a parameter its kind needs.
    #[error("plan: sensor {kind} needs sensor.{field}")]
    MissingSensorParameter {
        /// The sensor kind.
        kind: SensorKind,
        /// The missing field: `tolerance` or `delta_mm`.
        field: &'static str,
    },
    /// The plan's `length` is not the depth of its tree.
    #[error("plan: length {length} but the tree is {depth} pushes deep")]
    LengthMismatch {
        /// The length the plan states (pushes).
        length: usize,
        /// The depth of its tree (pushes).
        depth: usize,
    },
    /// The plan was made for another part (content hash differs).
    #[error("plan was made for part \"{plan_part}\" ({plan_hash}), not for \"{part}\" ({hash})")]
    WrongPart {
        /// Part name in the plan.
        plan_part: String,
        /// Part hash in the plan.
        plan_hash: String,
        /// This part's name.
        part: String,
        /// This part's hash.
        hash: String,
    },
}

/// An angle given in radians as degrees with at most six decimals, trailing zeros left out
/// (so that a margin asked in degrees reads as it was asked).
fn degrees(rad: f64) -> String {
    let text = format!("{:.6}", rad.to_degrees());
    let text = text.trim_end_matches('0').trim_end_matches('.');
    text.to_owned()
}
