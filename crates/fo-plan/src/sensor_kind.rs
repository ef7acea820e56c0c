//! The name of a sensor model, a closed set of four: its own module, so that errors can hold
//! one without depending on the sensor models' parameters.

use std::fmt;

use serde::{Deserialize, Serialize};

/// The name of a sensor model, as on the command line and in plan files (serde: `"none"`,
/// `"direction"`, `"force"`, `"diameter"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorKind {
    /// No sensing: sensorless orienting to symmetry.
    None,
    /// Rotation direction (CW or CCW) of each push.
    Direction,
    /// Rotation direction and the fence force just before the step.
    Force,
    /// The width across the fence after each push (a diameter sensor, after Akella and Mason).
    Diameter,
}

impl SensorKind {
    /// All kinds, in the order of the paper's comparison table.
    pub const ALL: [SensorKind; 4] = [
        SensorKind::None,
        SensorKind::Direction,
        SensorKind::Force,
        SensorKind::Diameter,
    ];

    /// `"none"`, `"direction"`, `"force"` or `"diameter"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Direction => "direction",
            Self::Force => "force",
            Self::Diameter => "diameter",
        }
    }
}

impl fmt::Display for SensorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}
