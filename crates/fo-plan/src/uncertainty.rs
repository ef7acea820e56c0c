//! What a cell does not know about a push (paper §7.2.3: the flat f_ideal·(1 ± tol) of
//! §7.2.2 failed in §8.4 for a force just above every interval): the belt's friction
//! coefficient within a range, the centre of mass within a square around its nominal place,
//! the support pressure between uniform and linear, the sensor's noise and a safety margin.
//! [`crate::robust`] turns it into force intervals.

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// The largest sensor noise accepted (N): far above any F/T sensor's, and small enough that the
/// widened intervals stay finite.
const MAX_FORCE_NOISE_N: f64 = 1000.0;

/// What the cell does not know about a push. Every field has a default
/// ([`Uncertainty::default`]: nothing unknown but a 5 % margin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Uncertainty {
    /// The belt's friction coefficient lies in `[lo, hi]` (the paper's testbed: 0.30–0.44);
    /// `None`: the part's own μ.
    #[serde(deserialize_with = "lo_hi")]
    pub friction: Option<[f64; 2]>,
    /// The centre of mass lies within ± this of its nominal place along each axis (mm).
    pub center_of_mass_mm: f64,
    /// What the support pressure may be. Default: the linear model only.
    #[serde(skip_serializing_if = "PressureRange::is_linear")]
    pub pressure: PressureRange,
    /// The sensor's force noise (standard deviation, N): intervals are widened by three.
    pub force_noise_n: f64,
    /// Relative safety margin on both ends. Default 0.05.
    pub margin: f64,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Self {
            friction: None,
            center_of_mass_mm: 0.0,
            pressure: PressureRange::Linear,
            force_noise_n: 0.0,
            margin: 0.05,
        }
    }
}

/// What the support pressure between part and belt may be (DESIGN.md "Ideal forces").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PressureRange {
    /// The linear no-tension pressure through the centre of mass (fo-geom's model).
    #[default]
    Linear,
    /// Anywhere between pressure uniform over the outline (the paper's assumption 9) and the
    /// linear model: a share of it uniform, the rest linear, the share unknown in [0, 1].
    UniformToLinear,
}

impl PressureRange {
    /// Whether this is the linear model only (the default, left out of a plan's JSON).
    #[must_use]
    pub fn is_linear(&self) -> bool {
        *self == Self::Linear
    }

    /// The uniform shares the force intervals are sampled at (their ends and the middle).
    #[must_use]
    pub fn uniform_shares(self) -> &'static [f64] {
        match self {
            Self::Linear => &[0.0],
            Self::UniformToLinear => &[0.0, 0.5, 1.0],
        }
    }
}

/// A `[lo, hi]` pair, refusing any other number of elements (serde's fixed arrays would drop
/// the extra ones).
fn lo_hi<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
    let Some(values) = Option::<Vec<f64>>::deserialize(d)? else {
        return Ok(None);
    };
    match values[..] {
        [lo, hi] => Ok(Some([lo, hi])),
        _ => Err(serde::de::Error::invalid_length(
            values.len(),
            &"two numbers, [lo, hi]",
        )),
    }
}

impl Uncertainty {
    /// Checks the ranges: 0 < lo ≤ hi ≤ 2, the rest finite and ≥ 0, the margin below 1.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field: &'static str, why: &'static str| PlanError::BadUncertainty { field, why };
        if let Some([lo, hi]) = self.friction
            && !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi && hi <= 2.0)
        {
            return Err(bad("friction", "must be [lo, hi] with 0 < lo ≤ hi ≤ 2"));
        }
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !ok(self.center_of_mass_mm) {
            return Err(bad("center_of_mass_mm", "must be a finite number ≥ 0"));
        }
        if !(ok(self.force_noise_n) && self.force_noise_n <= MAX_FORCE_NOISE_N) {
            return Err(bad("force_noise_n", "must be a number from 0 to 1000 N"));
        }
        if !(ok(self.margin) && self.margin < 1.0) {
            return Err(bad("margin", "must be at least 0 and less than 1"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_ranges_are_named() {
        for (u, field) in [
            (
                Uncertainty {
                    friction: Some([0.4, 0.3]),
                    ..Uncertainty::default()
                },
                "friction",
            ),
            (
                Uncertainty {
                    friction: Some([0.0, 0.3]),
                    ..Uncertainty::default()
                },
                "friction",
            ),
            (
                Uncertainty {
                    center_of_mass_mm: -1.0,
                    ..Uncertainty::default()
                },
                "center_of_mass_mm",
            ),
            (
                Uncertainty {
                    margin: 1.0,
                    ..Uncertainty::default()
                },
                "margin",
            ),
        ] {
            let err = u.validate().unwrap_err().to_string();
            assert!(err.contains(field), "{err}");
        }
    }

    #[test]
    fn the_pressure_range_is_named_in_kebab_case_and_linear_by_default() {
        let parse = |text: &str| serde_json::from_str::<Uncertainty>(text).map(|u| u.pressure);
        assert_eq!(parse("{}").ok(), Some(PressureRange::Linear));
        assert_eq!(
            parse(r#"{"pressure": "uniform-to-linear"}"#).ok(),
            Some(PressureRange::UniformToLinear)
        );
        assert!(parse(r#"{"pressure": "uniform"}"#).is_err());
        let linear = serde_json::to_string(&Uncertainty::default()).unwrap_or_default();
        assert!(!linear.contains("pressure"), "{linear}");
    }

    #[test]
    fn a_friction_range_is_exactly_two_numbers() {
        let parse = |text: &str| serde_json::from_str::<Uncertainty>(text).map(|u| u.friction);
        assert_eq!(
            parse(r#"{"friction": [0.3, 0.44]}"#).ok(),
            Some(Some([0.3, 0.44]))
        );
        assert_eq!(parse(r#"{"margin": 0.1}"#).ok(), Some(None));
        assert_eq!(parse(r#"{"friction": null}"#).ok(), Some(None));
        for text in [
            r#"{"friction": [0.3, 0.44, 0.5]}"#,
            r#"{"friction": [0.3]}"#,
            r#"{"friction": []}"#,
        ] {
            let err = parse(text).unwrap_err().to_string();
            assert!(err.contains("[lo, hi]"), "{text}: {err}");
        }
    }
}
