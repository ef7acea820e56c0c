//! The physical force/torque sensor under the fence (DESIGN.md "Sensor frame"): where the fence
//! face lies in its frame, how fast it samples, its resolution, noise, bias and filter. One
//! description, used by the observer (fo-sense), the simulated sensor (fo-sim) and trace files.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::SenseError;
use crate::config::{finite, non_negative, positive};
use crate::sensitivity::SensorResolution;

/// A 6-axis force/torque sensor carrying the fence. Every field has its unit in its name and a
/// default ([`FtSensor::default`]: a general-purpose sensor with 0.02 N of noise).
///
/// The fence face is the line x = [`fence_sensor_x_m`](Self::fence_sensor_x_m) in the sensor
/// frame (axes parallel to the world, origin at the sensor); where the fence is in the world is
/// the cell's business, not the sensor's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FtSensor {
    /// x_f: the fence face x in the sensor frame (m, signed), as in y = (x_f·f_y − m_z)/f_x.
    /// Default −0.05 (the face 50 mm upstream of the sensor origin).
    pub fence_sensor_x_m: f64,
    /// Sample rate (Hz), positive. Default 1000.
    pub sample_rate_hz: f64,
    /// One count of the force channels (N); readings are whole counts. `None`: not quantised.
    /// Default `None`. The paper's ATI 15/50: 0.04 N.
    pub force_resolution_n: Option<f64>,
    /// One count of the torque channels (N·m). `None`: not quantised. Default `None`.
    pub torque_resolution_nm: Option<f64>,
    /// Standard deviation of the Gaussian noise on each force channel (N), quantisation not
    /// included, ≥ 0. Default 0.02.
    pub force_noise_n: f64,
    /// Standard deviation of the Gaussian noise on each torque channel (N·m), ≥ 0.
    /// Default 0.001.
    pub torque_noise_nm: f64,
    /// Constant offset on the force channels (N). Default zero.
    pub force_bias_n: Vector3<f64>,
    /// Constant offset on the torque channels (N·m). Default zero.
    pub torque_bias_nm: Vector3<f64>,
    /// Length of the sensor's own low-pass (moving-average) filter (s), positive: each sample
    /// is the mean wrench over this long before it (at least one sample period). Default 0.002.
    pub filter_s: f64,
}

impl Default for FtSensor {
    fn default() -> Self {
        Self {
            fence_sensor_x_m: -0.05,
            sample_rate_hz: 1000.0,
            force_resolution_n: None,
            torque_resolution_nm: None,
            force_noise_n: 0.02,
            torque_noise_nm: 0.001,
            force_bias_n: Vector3::zeros(),
            torque_bias_nm: Vector3::zeros(),
            filter_s: 0.002,
        }
    }
}

impl FtSensor {
    /// An ideal sensor: no noise, bias or quantisation (default placement, rate and filter).
    #[must_use]
    pub fn ideal() -> Self {
        Self {
            force_noise_n: 0.0,
            torque_noise_nm: 0.0,
            ..Self::default()
        }
    }

    /// The paper's ATI 15/50 (§8.1): 0.04 N per count; the torque count taken as that force
    /// count at 50 mm (0.002 N·m); noise of one count (the paper's "0.1 N over 5 N" is about
    /// two to three counts peak to peak).
    #[must_use]
    pub fn ati_15_50() -> Self {
        Self {
            force_resolution_n: Some(0.04),
            torque_resolution_nm: Some(0.002),
            force_noise_n: 0.04,
            torque_noise_nm: 0.002,
            ..Self::default()
        }
    }

    /// A sensor chosen for a part by the rules of thumb of paper §7.1.4: its force count and
    /// noise σ are 1/200 of `min_force_n` (the smallest force it must read, N), its torque
    /// count and noise that count times 5 mm, so the contact location is resolved to about a
    /// millimetre at a 50 mm fence offset. Placement, rate and filter are the default's.
    #[must_use]
    pub fn for_forces(min_force_n: f64) -> Self {
        let force_step = min_force_n / 200.0;
        let torque_step = force_step * 0.005;
        Self {
            force_resolution_n: Some(force_step),
            torque_resolution_nm: Some(torque_step),
            force_noise_n: force_step,
            torque_noise_nm: torque_step,
            ..Self::default()
        }
    }

    /// Sets the sample rate (Hz).
    #[must_use]
    pub fn with_sample_rate_hz(mut self, rate_hz: f64) -> Self {
        self.sample_rate_hz = rate_hz;
        self
    }

    /// Sets the force and torque noise standard deviations (N, N·m).
    #[must_use]
    pub fn with_noise(mut self, force_n: f64, torque_nm: f64) -> Self {
        self.force_noise_n = force_n;
        self.torque_noise_nm = torque_nm;
        self
    }

    /// Sets the force and torque bias (N, N·m).
    #[must_use]
    pub fn with_bias(mut self, force_n: Vector3<f64>, torque_nm: Vector3<f64>) -> Self {
        self.force_bias_n = force_n;
        self.torque_bias_nm = torque_nm;
        self
    }

    /// Sets the force and torque counts (N, N·m; `None` for no quantisation).
    #[must_use]
    pub fn with_resolution(mut self, force_n: Option<f64>, torque_nm: Option<f64>) -> Self {
        self.force_resolution_n = force_n;
        self.torque_resolution_nm = torque_nm;
        self
    }

    /// Sets the fence face's x in the sensor frame (m).
    #[must_use]
    pub fn with_fence_sensor_x_m(mut self, x_m: f64) -> Self {
        self.fence_sensor_x_m = x_m;
        self
    }

    /// Sets the low-pass filter length (s).
    #[must_use]
    pub fn with_filter_s(mut self, filter_s: f64) -> Self {
        self.filter_s = filter_s;
        self
    }

    /// The standard deviation of a force channel's error (N): the Gaussian noise and the
    /// quantisation step q (uniform rounding error, q/√12) in quadrature.
    #[must_use]
    pub fn force_sigma_n(&self) -> f64 {
        with_step(self.force_noise_n, self.force_resolution_n)
    }

    /// The standard deviation of a torque channel's error (N·m), as
    /// [`force_sigma_n`](Self::force_sigma_n).
    #[must_use]
    pub fn torque_sigma_nm(&self) -> f64 {
        with_step(self.torque_noise_nm, self.torque_resolution_nm)
    }

    /// The resolution of eq. 6 (paper §7.1.4): one count per channel, or the channel's error
    /// σ where it is not quantised.
    #[must_use]
    pub fn resolution(&self) -> SensorResolution {
        SensorResolution {
            force_n: self
                .force_resolution_n
                .unwrap_or_else(|| self.force_sigma_n()),
            torque_nm: self
                .torque_resolution_nm
                .unwrap_or_else(|| self.torque_sigma_nm()),
        }
    }

    /// The error σ per channel as eq. 6 inputs.
    #[must_use]
    pub fn noise(&self) -> SensorResolution {
        SensorResolution {
            force_n: self.force_sigma_n(),
            torque_nm: self.torque_sigma_nm(),
        }
    }

    /// Checks every field; the error names the first bad one (`sensor.<field>`).
    pub fn validate(&self) -> Result<(), SenseError> {
        finite("sensor.fence_sensor_x_m", self.fence_sensor_x_m)?;
        if self.fence_sensor_x_m.abs() > MAX_FENCE_OFFSET_M {
            return Err(SenseError::config(
                "sensor.fence_sensor_x_m",
                format!(
                    "{} m is more than {MAX_FENCE_OFFSET_M} m from the sensor",
                    self.fence_sensor_x_m
                ),
            ));
        }
        positive("sensor.sample_rate_hz", self.sample_rate_hz)?;
        if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&self.sample_rate_hz) {
            return Err(SenseError::config(
                "sensor.sample_rate_hz",
                format!(
                    "{} Hz is outside [{MIN_RATE_HZ}, {MAX_RATE_HZ}] Hz",
                    self.sample_rate_hz
                ),
            ));
        }
        if let Some(q) = self.force_resolution_n {
            positive("sensor.force_resolution_n", q)?;
            at_most("sensor.force_resolution_n", q, MAX_FORCE_N, "N")?;
        }
        if let Some(q) = self.torque_resolution_nm {
            positive("sensor.torque_resolution_nm", q)?;
            at_most("sensor.torque_resolution_nm", q, MAX_TORQUE_NM, "N·m")?;
        }
        non_negative("sensor.force_noise_n", self.force_noise_n)?;
        at_most("sensor.force_noise_n", self.force_noise_n, MAX_FORCE_N, "N")?;
        non_negative("sensor.torque_noise_nm", self.torque_noise_nm)?;
        at_most(
            "sensor.torque_noise_nm",
            self.torque_noise_nm,
            MAX_TORQUE_NM,
            "N·m",
        )?;
        for v in self.force_bias_n.iter() {
            finite("sensor.force_bias_n", *v)?;
            at_most("sensor.force_bias_n", v.abs(), MAX_FORCE_N, "N")?;
        }
        for v in self.torque_bias_nm.iter() {
            finite("sensor.torque_bias_nm", *v)?;
            at_most("sensor.torque_bias_nm", v.abs(), MAX_TORQUE_NM, "N·m")?;
        }
        positive("sensor.filter_s", self.filter_s)?;
        if self.filter_s > 1.0 {
            return Err(SenseError::config(
                "sensor.filter_s",
                format!("{} s is longer than 1 s", self.filter_s),
            ));
        }
        Ok(())
    }
}

/// Largest force a sensor's resolution, noise or bias may be (N): ten times the range of the
/// largest six-axis F/T sensors; beyond it a value is a typing error, not a sensor.
pub const MAX_FORCE_N: f64 = 1e5;
/// Largest torque a sensor's resolution, noise or bias may be (N·m); see [`MAX_FORCE_N`].
pub const MAX_TORQUE_NM: f64 = 1e4;

/// `field`'s `value` (in `unit`) at most `max`.
fn at_most(field: &'static str, value: f64, max: f64, unit: &str) -> Result<(), SenseError> {
    if value > max {
        return Err(SenseError::config(
            field,
            format!(
                "{} {unit} is more than {max} {unit}",
                fo_geom::number::short(value)
            ),
        ));
    }
    Ok(())
}

/// Farthest fence face from the sensor origin accepted (m), as part coordinates are.
pub const MAX_FENCE_OFFSET_M: f64 = 10.0;
/// Sample rates accepted (Hz): wrist sensors run at 100 Hz, the Net F/T at 7 kHz.
pub const MIN_RATE_HZ: f64 = 1.0;
/// See [`MIN_RATE_HZ`].
pub const MAX_RATE_HZ: f64 = 100_000.0;

fn with_step(sigma: f64, step: Option<f64>) -> f64 {
    let q = step.unwrap_or(0.0);
    (sigma * sigma + q * q / 12.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_adds_a_twelfth_of_the_step_squared() {
        let s = FtSensor::ideal().with_resolution(Some(0.04), None);
        assert!((s.force_sigma_n() - 0.04 / 12f64.sqrt()).abs() < 1e-15);
        assert_eq!(s.torque_sigma_nm(), 0.0);
        let s = s.with_noise(0.03, 0.0);
        assert!(
            (s.force_sigma_n() - (0.03f64.powi(2) + 0.04f64.powi(2) / 12.0).sqrt()).abs() < 1e-15
        );
    }

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        assert!(FtSensor::default().validate().is_ok());
        assert!(FtSensor::ati_15_50().validate().is_ok());
        let err = FtSensor::default()
            .with_sample_rate_hz(0.0)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(err.contains("sensor.sample_rate_hz"), "{err}");
        let err = FtSensor::default()
            .with_resolution(Some(-1.0), None)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(err.contains("sensor.force_resolution_n"), "{err}");
        // Finite but beyond any sensor: a typing error, named, and printed short.
        for (sensor, field) in [
            (
                FtSensor::default().with_resolution(Some(1e308), None),
                "sensor.force_resolution_n",
            ),
            (
                FtSensor::default().with_noise(0.0, 1e300),
                "sensor.torque_noise_nm",
            ),
            (
                FtSensor {
                    force_bias_n: Vector3::new(-1e300, 0.0, 0.0),
                    ..FtSensor::default()
                },
                "sensor.force_bias_n",
            ),
        ] {
            let err = sensor.validate().unwrap_err().to_string();
            assert!(err.contains(field) && err.len() < 200, "{err}");
        }
    }

    #[test]
    fn reads_from_toml_with_defaults_and_refuses_unknown_fields() {
        let s: FtSensor = toml_like(r#"{"sample_rate_hz": 200.0, "force_resolution_n": 0.04}"#);
        assert_eq!(s.sample_rate_hz, 200.0);
        assert_eq!(s.force_resolution_n, Some(0.04));
        assert_eq!(s.fence_sensor_x_m, FtSensor::default().fence_sensor_x_m);
        assert!(serde_json::from_str::<FtSensor>(r#"{"rate": 1}"#).is_err());
    }

    fn toml_like(json: &str) -> FtSensor {
        serde_json::from_str(json).unwrap()
    }
}
