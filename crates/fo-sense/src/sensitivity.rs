//! Sensitivity of the contact location to sensor resolution (paper §7.1.4, eq. 6) and the
//! paper's two rules of thumb for choosing a force/torque sensor, on plain numbers.

use serde::{Deserialize, Serialize};

use crate::{FtSensor, SenseError};

/// Resolution (or noise level) of the sensor channels used for the contact location.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorResolution {
    /// δf on f_x and f_y (N); the paper's sensor: 0.04 N per count.
    pub force_n: f64,
    /// δm on m_z (N·m).
    pub torque_nm: f64,
}

/// Where and how hard the part presses, for eq. 6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLoad {
    /// Fence face x = x_f in the sensor frame (m).
    pub fence_x_m: f64,
    /// Contact location y along the fence in the sensor frame (m).
    pub contact_y_m: f64,
    /// Force perpendicular to the fence f_x (N, > 0).
    pub force_x_n: f64,
    /// Force along the fence f_y (N); 0 on a frictionless fence.
    pub force_y_n: f64,
}

/// Contact-location uncertainty δy (m), paper eq. 6:
/// δy = δf_x·|x_f·f_y − m_z|/f_x² + δf_y·|x_f/f_x| + δm_z/|f_x|, with m_z = x_f·f_y − y·f_x the
/// moment of the contact force about the sensor origin (so the first term is δf_x·|y|/|f_x|).
///
/// ```
/// use fo_sense::sensitivity::{contact_uncertainty_m, ContactLoad, SensorResolution};
/// // 0.04 N and 0.004 N·m per count, fence 100 mm from the sensor, 20 mm off-axis, 5 N.
/// let r = SensorResolution { force_n: 0.04, torque_nm: 0.004 };
/// let load = ContactLoad { fence_x_m: 0.1, contact_y_m: 0.02, force_x_n: 5.0, force_y_n: 0.0 };
/// let dy = contact_uncertainty_m(&load, &r)?;
/// assert!((dy - (0.04 * 0.02 / 5.0 + 0.04 * 0.1 / 5.0 + 0.004 / 5.0)).abs() < 1e-15);
/// # Ok::<(), fo_sense::SenseError>(())
/// ```
pub fn contact_uncertainty_m(
    load: &ContactLoad,
    resolution: &SensorResolution,
) -> Result<f64, SenseError> {
    check(load, resolution)?;
    let (x, fx, fy) = (load.fence_x_m, load.force_x_n, load.force_y_n);
    let mz = x * fy - load.contact_y_m * fx;
    Ok(resolution.force_n * ((x * fy - mz) / (fx * fx)).abs()
        + resolution.force_n * (x / fx).abs()
        + resolution.torque_nm / fx.abs())
}

/// Standard deviation of the contact location (m) for independent noise of these standard
/// deviations on f_x, f_y and m_z: eq. 6's partial derivatives combined in quadrature.
pub fn contact_noise_std_m(
    load: &ContactLoad,
    noise: &SensorResolution,
) -> Result<f64, SenseError> {
    check(load, noise)?;
    let (x, fx) = (load.fence_x_m, load.force_x_n);
    let a = noise.force_n * load.contact_y_m / fx;
    let b = noise.force_n * x / fx;
    let c = noise.torque_nm / fx;
    Ok((a * a + b * b + c * c).sqrt())
}

fn check(load: &ContactLoad, r: &SensorResolution) -> Result<(), SenseError> {
    for (field, v) in [
        ("fence_x_m", load.fence_x_m),
        ("contact_y_m", load.contact_y_m),
        ("force_y_n", load.force_y_n),
    ] {
        if !v.is_finite() {
            return Err(SenseError::config(
                field,
                format!("{v} is not a finite number"),
            ));
        }
    }
    if !(load.force_x_n > 0.0 && load.force_x_n.is_finite()) {
        return Err(SenseError::config(
            "force_x_n",
            format!("{} must be a finite force > 0", load.force_x_n),
        ));
    }
    for (field, v) in [("force_n", r.force_n), ("torque_nm", r.torque_nm)] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(SenseError::config(
                field,
                format!("{v} must be a finite resolution ≥ 0"),
            ));
        }
    }
    Ok(())
}

/// The factors of the two rules of thumb of §7.1.4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RulesOfThumb {
    /// Rule 1: an edge must be at least this many times the contact uncertainty. Default 10.
    pub edge_factor: f64,
    /// Rule 2: the force must be at least this many times the sensor's force resolution.
    /// Default 100.
    pub force_factor: f64,
}

impl Default for RulesOfThumb {
    fn default() -> Self {
        Self {
            edge_factor: 10.0,
            force_factor: 100.0,
        }
    }
}

/// One stable edge of a part, in plain numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeLoad {
    /// Length of the stable edge (m).
    pub edge_length_m: f64,
    /// Force the part presses with while landing on it (N), e.g. the smaller ideal force.
    pub force_n: f64,
    /// Largest |y| of the contact in the sensor frame while landing on it (m).
    pub contact_y_m: f64,
}

/// The rules of thumb evaluated for one edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeCheck {
    /// Contact-location uncertainty at that force (m, eq. 6).
    pub contact_uncertainty_m: f64,
    /// Edge length over contact uncertainty.
    pub edge_ratio: f64,
    /// Force over force resolution.
    pub force_ratio: f64,
    /// Rule 1 holds: `edge_ratio ≥ edge_factor`.
    pub edge_ok: bool,
    /// Rule 2 holds: `force_ratio ≥ force_factor`.
    pub force_ok: bool,
}

/// A sensor on a fence, to be checked against parts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorCheck {
    /// The sensor: its resolution ([`FtSensor::resolution`]) and the fence face x = x_f in
    /// its frame.
    pub sensor: FtSensor,
    /// The rule factors.
    pub rules: RulesOfThumb,
}

impl SensorCheck {
    /// The two rules of thumb of §7.1.4 for one stable edge: (1) the edge is at least ten
    /// times the contact uncertainty (eq. 6 at the edge's force, frictionless fence); (2) the
    /// force is at least a hundred times the sensor resolution.
    pub fn edge(&self, edge: &EdgeLoad) -> Result<EdgeCheck, SenseError> {
        if !(edge.edge_length_m >= 0.0 && edge.edge_length_m.is_finite()) {
            return Err(SenseError::config(
                "edge_length_m",
                format!("{} must be a finite length ≥ 0", edge.edge_length_m),
            ));
        }
        let resolution = self.sensor.resolution();
        let load = ContactLoad {
            fence_x_m: self.sensor.fence_sensor_x_m,
            contact_y_m: edge.contact_y_m,
            force_x_n: edge.force_n,
            force_y_n: 0.0,
        };
        let dy = contact_uncertainty_m(&load, &resolution)?;
        let edge_ratio = edge.edge_length_m / dy;
        let force_ratio = edge.force_n / resolution.force_n;
        Ok(EdgeCheck {
            contact_uncertainty_m: dy,
            edge_ratio,
            force_ratio,
            edge_ok: edge_ratio >= self.rules.edge_factor,
            force_ok: force_ratio >= self.rules.force_factor,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_apparatus_is_about_two_millimetres() {
        // §7.1.4: forces of 5–10 N with a 0.04 N-per-count sensor give about ±2 mm. With a
        // 0.1 m fence offset, a contact 20 mm off-axis and 0.004 N·m torque resolution, 5 N
        // gives 1.76 mm and 10 N half of it.
        let r = SensorResolution {
            force_n: 0.04,
            torque_nm: 0.004,
        };
        let at = |f| {
            contact_uncertainty_m(
                &ContactLoad {
                    fence_x_m: 0.1,
                    contact_y_m: 0.02,
                    force_x_n: f,
                    force_y_n: 0.0,
                },
                &r,
            )
            .unwrap()
        };
        assert!((at(5.0) - 1.76e-3).abs() < 1e-12);
        assert!((at(10.0) - 0.88e-3).abs() < 1e-12);
    }

    #[test]
    fn uncertainty_falls_with_force_and_fence_offset() {
        // §7.1.4: δy is less with a larger force and with the fence closer to the sensor.
        let r = SensorResolution {
            force_n: 0.04,
            torque_nm: 0.002,
        };
        let dy = |x, f| {
            contact_uncertainty_m(
                &ContactLoad {
                    fence_x_m: x,
                    contact_y_m: 0.01,
                    force_x_n: f,
                    force_y_n: 0.3,
                },
                &r,
            )
            .unwrap()
        };
        assert!(dy(0.1, 10.0) < dy(0.1, 5.0));
        assert!(dy(0.05, 5.0) < dy(0.1, 5.0));
        // Only |x_f| matters: the first term is δf·|y|/f_x whatever the side of the sensor.
        assert!((dy(-0.05, 5.0) - dy(0.05, 5.0)).abs() < 1e-15);
    }

    #[test]
    fn quadrature_is_below_the_linear_bound() {
        let r = SensorResolution {
            force_n: 0.03,
            torque_nm: 0.003,
        };
        let load = ContactLoad {
            fence_x_m: -0.05,
            contact_y_m: 0.03,
            force_x_n: 2.0,
            force_y_n: 0.0,
        };
        let lin = contact_uncertainty_m(&load, &r).unwrap();
        let quad = contact_noise_std_m(&load, &r).unwrap();
        assert!(quad <= lin && quad >= lin / 3f64.sqrt());
    }

    #[test]
    fn rules_of_thumb_pass_and_fail() {
        let check = SensorCheck {
            sensor: FtSensor::ideal()
                .with_resolution(Some(0.04), Some(0.004))
                .with_fence_sensor_x_m(0.1),
            rules: RulesOfThumb::default(),
        };
        // 5 N, δy = 1.76 mm: a 20 mm edge passes rule 1 (11.4×), 5 N is 125× the resolution.
        let ok = check
            .edge(&EdgeLoad {
                edge_length_m: 0.02,
                force_n: 5.0,
                contact_y_m: 0.02,
            })
            .unwrap();
        assert!(ok.edge_ok && ok.force_ok);
        // 15 mm fails rule 1; 3 N (75×) fails rule 2.
        let short = check
            .edge(&EdgeLoad {
                edge_length_m: 0.015,
                force_n: 5.0,
                contact_y_m: 0.02,
            })
            .unwrap();
        assert!(!short.edge_ok && short.force_ok);
        let weak = check
            .edge(&EdgeLoad {
                edge_length_m: 0.1,
                force_n: 3.0,
                contact_y_m: 0.02,
            })
            .unwrap();
        assert!(!weak.force_ok);
    }

    #[test]
    fn refuses_bad_numbers() {
        let r = SensorResolution {
            force_n: 0.04,
            torque_nm: 0.004,
        };
        let bad = ContactLoad {
            fence_x_m: 0.1,
            contact_y_m: 0.0,
            force_x_n: 0.0,
            force_y_n: 0.0,
        };
        assert!(
            contact_uncertainty_m(&bad, &r)
                .unwrap_err()
                .to_string()
                .contains("force_x_n")
        );
        let nan = ContactLoad {
            fence_x_m: f64::NAN,
            ..bad
        };
        assert!(contact_uncertainty_m(&nan, &r).is_err());
    }
}
