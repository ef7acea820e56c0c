//! Typed errors of fo-geom: a refused part file or spec, and a push-model query it cannot answer.

use std::fmt;

/// A part that was refused: where it came from, which field is wrong, and why.
///
/// Displays as one line, e.g. `parts/x.toml: field "friction": 2.5 is outside [0.01, 2], …`.
#[derive(Debug, Clone, PartialEq)]
pub struct PartError {
    origin: String,
    field: Option<String>,
    kind: PartErrorKind,
}

/// What is wrong with a part.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PartErrorKind {
    /// The file could not be read.
    Unreadable(String),
    /// The file is not valid TOML/JSON, or a field is missing, unknown or of the wrong type.
    Parse {
        /// 1-based line of the problem, when the parser knows it.
        line: Option<usize>,
        /// The parser's message.
        message: String,
    },
    /// The file extension is neither `.toml` nor `.json`.
    UnknownFormat(String),
    /// `units` is neither `"mm"` nor `"m"`.
    UnknownUnits(String),
    /// The name is empty.
    EmptyName,
    /// The name is longer than [`crate::part::MAX_NAME_CHARS`].
    NameTooLong {
        /// Its length (characters).
        chars: usize,
        /// The most accepted.
        max: usize,
    },
    /// The name holds a control character (a newline, a tab, …) or a bidirectional-text
    /// control (a right-to-left override, …).
    ControlCharacterInName {
        /// Its 0-based index among the name's characters.
        index: usize,
        /// The character.
        c: char,
    },
    /// The file is larger than fo reads.
    TooLarge {
        /// The most read (bytes).
        limit_bytes: u64,
    },
    /// Fewer than three outline vertices.
    TooFewVertices(usize),
    /// A point is not a pair `[x, y]`; holds how many numbers it had.
    NotAPoint(usize),
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// A coordinate or the part's size is outside what fo can mean (0.1 mm to 10 m).
    Absurd(String),
    /// Two consecutive vertices coincide.
    RepeatedVertex {
        /// Index of the first of the two vertices.
        index: usize,
        /// Index of the vertex it repeats.
        next: usize,
    },
    /// The outline encloses no area.
    ZeroArea,
    /// Two edges of the outline cross or touch.
    SelfIntersecting {
        /// Index of the first edge (from vertex `a` to `a + 1`).
        a: usize,
        /// Index of the second edge.
        b: usize,
    },
    /// The centre of mass is not strictly inside the convex hull.
    CenterOfMassOutsideHull,
    /// The mass is zero, negative or not finite.
    NonPositiveMass(f64),
    /// The friction coefficient is outside [[`crate::part::MIN_FRICTION`],
    /// [`crate::part::MAX_FRICTION`]].
    FrictionOutOfRange(f64),
    /// More stable states than a `u64` state set can hold.
    TooManyStableStates(usize),
    /// No stable state was found (a degenerate centre of mass).
    NoStableState,
}

impl PartError {
    /// A new error for the part from `origin` (a file path or a part name).
    #[must_use]
    pub fn new(origin: impl Into<String>, field: Option<&str>, kind: PartErrorKind) -> Self {
        Self {
            origin: origin.into(),
            field: field.map(str::to_owned),
            kind,
        }
    }

    /// The same error attributed to another origin (used by file loaders).
    #[must_use]
    pub fn with_origin(mut self, origin: impl Into<String>) -> Self {
        self.origin = origin.into();
        self
    }

    /// Where the part came from.
    #[must_use]
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The offending field, e.g. `outline[3]`, if the error concerns one.
    #[must_use]
    pub fn field(&self) -> Option<&str> {
        self.field.as_deref()
    }

    /// What is wrong.
    #[must_use]
    pub fn kind(&self) -> &PartErrorKind {
        &self.kind
    }
}

impl fmt::Display for PartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let PartErrorKind::Parse {
            line: Some(line), ..
        } = self.kind
        {
            write!(f, ":{line}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field \"{field}\"")?;
        }
        write!(f, ": {}", self.kind)
    }
}

impl fmt::Display for PartErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unreadable(why) => write!(f, "cannot read file: {why}"),
            Self::Parse { message, .. } => write!(f, "{message}"),
            Self::UnknownFormat(ext) => {
                write!(f, "unknown file type \"{ext}\" (expected .toml or .json)")
            }
            Self::UnknownUnits(u) => write!(f, "unknown units \"{u}\" (expected \"mm\" or \"m\")"),
            Self::EmptyName => write!(f, "must not be empty"),
            Self::NameTooLong { chars, max } => {
                write!(f, "is {chars} characters long; at most {max} are accepted")
            }
            Self::ControlCharacterInName { index, c } => write!(
                f,
                "character {index} is the control character {c:?}: names are one line of text"
            ),
            Self::TooLarge { limit_bytes } => write!(
                f,
                "the file is larger than {} MiB: not a part file",
                limit_bytes >> 20
            ),
            Self::TooFewVertices(n) => write!(f, "needs at least 3 vertices, got {n}"),
            Self::NotAPoint(k) => write!(f, "expected a point [x, y], got {k} numbers"),
            Self::NonFinite => write!(f, "coordinate is not a finite number"),
            Self::Absurd(why) => write!(f, "{why}"),
            Self::RepeatedVertex { index, next } => write!(
                f,
                "vertex {index} repeats vertex {next} (consecutive vertices must differ; do not \
                 close the outline by repeating the first vertex)"
            ),
            Self::ZeroArea => write!(f, "the outline encloses zero area"),
            Self::SelfIntersecting { a, b } => write!(
                f,
                "edges {a} and {b} intersect: the outline must be a simple polygon"
            ),
            Self::CenterOfMassOutsideHull => write!(
                f,
                "lies outside the convex hull of the outline, or within 0.1% of the part's size of its boundary"
            ),
            Self::NonPositiveMass(m) => {
                write!(
                    f,
                    "must be a positive number of kilograms, got {}",
                    crate::number::short(*m)
                )
            }
            Self::FrictionOutOfRange(mu) => write!(
                f,
                "{} is outside [{}, {}], the part–belt friction coefficients fo models",
                crate::number::short(*mu),
                crate::part::MIN_FRICTION,
                crate::part::MAX_FRICTION
            ),
            Self::TooManyStableStates(n) => {
                write!(
                    f,
                    "the part has {n} stable states; at most 64 are supported"
                )
            }
            Self::NoStableState => write!(f, "the part has no stable state"),
        }
    }
}

impl std::error::Error for PartError {}

/// A push-model or limit-surface query that has no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeomError {
    /// The facing angle is NaN or infinite.
    #[error("facing angle {0} is not finite")]
    NonFiniteAngle(f64),
    /// The facing angle is on a maximum of the radius function: the part balances on a vertex
    /// and the push model cannot say which way it falls.
    #[error(
        "facing angle {facing_deg:.6}° is on the basin boundary between states {below} and {above}: the outcome is undefined"
    )]
    OnBasinBoundary {
        /// Facing angle (degrees).
        facing_deg: f64,
        /// State whose basin ends at this angle.
        below: usize,
        /// State whose basin starts at this angle.
        above: usize,
    },
    /// A state index out of range.
    #[error("no stable state {index} (the part has {n})")]
    NoSuchState {
        /// Requested index.
        index: usize,
        /// Number of states.
        n: usize,
    },
    /// A limit surface's uniform pressure share outside [0, 1].
    #[error("uniform pressure share {share} is not within [0, 1]")]
    BadUniformShare {
        /// The share asked for.
        share: f64,
    },
    /// The limit-surface inverse problem did not converge.
    #[error("limit-surface solve did not converge (residual angle {residual_rad:e} rad)")]
    LimitSurfaceDidNotConverge {
        /// Angle between the wrench found and the one asked for (radians).
        residual_rad: f64,
    },
    /// The support pressure could not be made to pass through the centre of mass.
    #[error("support pressure solve did not converge (residual {residual:e})")]
    PressureDidNotConverge {
        /// Remaining relative force/moment imbalance.
        residual: f64,
    },
    /// A wrench with no direction was given.
    #[error("the applied wrench is zero or not finite")]
    DegenerateWrench,
}
