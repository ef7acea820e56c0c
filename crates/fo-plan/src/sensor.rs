//! Sensor models (DESIGN.md "Sensor models and readings"; paper §4.2, §4.6, §6.6): what a push
//! tells the planner.

use std::str::FromStr;

use crate::error::PlanError;
pub use crate::sensor_kind::SensorKind;

/// Default relative force tolerance: readings are f_ideal·(1 ± 0.4) (paper §8.2).
pub const DEFAULT_FORCE_TOLERANCE: f64 = 0.4;
/// Default diameter sensor uncertainty: width ± 0.5 mm (m).
pub const DEFAULT_DIAMETER_DELTA_M: f64 = 0.5e-3;

impl FromStr for SensorKind {
    type Err = PlanError;
    fn from_str(s: &str) -> Result<Self, PlanError> {
        match s {
            "none" => Ok(Self::None),
            "direction" => Ok(Self::Direction),
            "force" => Ok(Self::Force),
            "diameter" => Ok(Self::Diameter),
            other => Err(PlanError::UnknownSensor(other.to_owned())),
        }
    }
}

/// A sensor model with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorModel {
    /// Nothing is read: one outcome per action.
    None,
    /// The rotation direction: up to two outcomes per action.
    Direction,
    /// Direction and force: a state reached via direction d reads f_ideal(d)·(1 ± tolerance).
    Force {
        /// Relative tolerance, in (0, 1). Default [`DEFAULT_FORCE_TOLERANCE`].
        tolerance: f64,
    },
    /// Width across the fence w(ψ) = r(ψ) + r(ψ + π), read as w ± delta; no direction.
    Diameter {
        /// Half-width of the reading interval (m), ≥ 0. Default [`DEFAULT_DIAMETER_DELTA_M`].
        delta_m: f64,
    },
}

impl SensorModel {
    /// A force model with a validated tolerance in (0, 1).
    pub fn force(tolerance: f64) -> Result<Self, PlanError> {
        if tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0 {
            Ok(Self::Force { tolerance })
        } else {
            Err(PlanError::BadTolerance(tolerance))
        }
    }

    /// A diameter model with a validated delta (m), finite and ≥ 0.
    pub fn diameter(delta_m: f64) -> Result<Self, PlanError> {
        if delta_m.is_finite() && delta_m >= 0.0 {
            Ok(Self::Diameter { delta_m })
        } else {
            Err(PlanError::BadDelta(delta_m * 1e3))
        }
    }

    /// The model of `kind` with default parameters.
    #[must_use]
    pub fn with_defaults(kind: SensorKind) -> Self {
        match kind {
            SensorKind::None => Self::None,
            SensorKind::Direction => Self::Direction,
            SensorKind::Force => Self::Force {
                tolerance: DEFAULT_FORCE_TOLERANCE,
            },
            SensorKind::Diameter => Self::Diameter {
                delta_m: DEFAULT_DIAMETER_DELTA_M,
            },
        }
    }

    /// Validates the parameters (as the constructors do).
    pub fn validate(self) -> Result<Self, PlanError> {
        match self {
            Self::Force { tolerance } => Self::force(tolerance),
            Self::Diameter { delta_m } => Self::diameter(delta_m),
            other => Ok(other),
        }
    }

    /// The model's kind.
    #[must_use]
    pub fn kind(self) -> SensorKind {
        match self {
            Self::None => SensorKind::None,
            Self::Direction => SensorKind::Direction,
            Self::Force { .. } => SensorKind::Force,
            Self::Diameter { .. } => SensorKind::Diameter,
        }
    }

    /// Whether the model reads the rotation direction.
    #[must_use]
    pub fn senses_direction(self) -> bool {
        matches!(self, Self::Direction | Self::Force { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_parameters() {
        assert!(SensorModel::force(0.4).is_ok());
        for bad in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
            assert!(
                matches!(SensorModel::force(bad), Err(PlanError::BadTolerance(_))),
                "{bad}"
            );
        }
        assert!(SensorModel::diameter(0.0).is_ok());
        assert!(matches!(
            SensorModel::diameter(-1e-3),
            Err(PlanError::BadDelta(_))
        ));
        assert!(matches!(
            "sonar".parse::<SensorKind>(),
            Err(PlanError::UnknownSensor(_))
        ));
        assert_eq!("force".parse::<SensorKind>().ok(), Some(SensorKind::Force));
    }
}
