//! Settings of the conveyor world and of the simulated force/torque sensor, in SI units with
//! documented defaults, `#[must_use]` builder methods and one validation pass.

use nalgebra::Vector3;

use crate::error::SimError;

/// Largest time step accepted (s): rapier's contact forces are wrong at the default 1/60 s; a
/// few milliseconds is the most that keeps the part-scale pushes quasi-static.
pub const MAX_TIME_STEP_S: f64 = 0.005;
/// Smallest time step accepted (s).
pub const MIN_TIME_STEP_S: f64 = 1e-5;

/// The conveyor world of one push.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Belt speed along world +x (m/s), positive. Default 0.015: slow enough for quasi-static
    /// motion. At 0.05 m/s a part whose centre of mass is far from the middle of its landing
    /// edge rocks back onto its last vertex after the edge lands (rigid impact), and the
    /// contact location steps back; at 0.015 m/s every part in `parts/` lands cleanly.
    pub belt_speed_m_s: f64,
    /// Physics time step (s), in [`MIN_TIME_STEP_S`, `MAX_TIME_STEP_S`]. Default 0.001.
    pub time_step_s: f64,
    /// Support patch size for the belt friction sum (m), positive: the outline is split into
    /// about area / (size²/2) patches. Default 0.004 (128 patches for the 40 × 20 mm block;
    /// there the mean force before landing ÷ ideal force is 1.000 at 2 mm, 0.998 at 4 mm and
    /// 0.993 at 6 mm).
    pub patch_size_m: f64,
    /// World x of the fence's upstream face (m). Default 0.
    pub fence_x_m: f64,
    /// Gap between the part's leading point and the fence at the start (m), positive.
    /// Default 0.003.
    pub start_gap_m: f64,
    /// Slip speed below which belt friction is linear in slip (m/s), positive. Default 0.001:
    /// the force before landing is within 1.5 % of the ideal force at 1 mm/s, while a floor
    /// of μ·g·dt (≈ 4 mm/s) costs up to 10 % at this belt speed.
    pub slip_regularization_m_s: f64,
    /// The push ends once the part has lain flat and steady this long (s), positive.
    /// Default 0.25.
    pub settle_time_s: f64,
    /// Simulated-time limit of one push (s), positive. Default 30.
    pub max_time_s: f64,
    /// Solver iterations per step, at least 1. Default 4.
    pub solver_iterations: usize,
    /// The force/torque sensor under the fence.
    pub sensor: SensorConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            belt_speed_m_s: 0.015,
            time_step_s: 0.001,
            patch_size_m: 0.004,
            fence_x_m: 0.0,
            start_gap_m: 0.003,
            slip_regularization_m_s: 0.001,
            settle_time_s: 0.25,
            max_time_s: 30.0,
            solver_iterations: 4,
            sensor: SensorConfig::default(),
        }
    }
}

/// The simulated 6-axis force/torque sensor that carries the fence (DESIGN.md "Sensor frame").
#[derive(Debug, Clone, PartialEq)]
pub struct SensorConfig {
    /// x of the fence face in the sensor frame (m), x_f of y = (x_f·f_y − m_z)/f_x. The sensor
    /// origin sits at world (fence x − x_f, 0). Default −0.05 (the face 50 mm upstream of the
    /// sensor origin).
    pub fence_x_m: f64,
    /// Sample rate (Hz), positive and at most 1 / time step. Default 1000.
    pub sample_rate_hz: f64,
    /// Length of the sensor's low-pass (moving-average) filter (s): each sample is the mean
    /// wrench over this long before it (at least one sample period). Default 0.002: it also
    /// hides the single steps in which rapier's solver leaves a resting contact without
    /// impulse and makes it up in the next step, which would otherwise read as a lost contact.
    pub filter_s: f64,
    /// Standard deviation of the Gaussian noise on each force axis (N), ≥ 0. Default 0.002.
    pub force_noise_n: f64,
    /// Standard deviation of the Gaussian noise on each torque axis (N·m), ≥ 0. Default 2e-5.
    pub torque_noise_nm: f64,
    /// Constant offset added to the force (N). Default zero.
    pub force_bias_n: Vector3<f64>,
    /// Constant offset added to the torque (N·m). Default zero.
    pub torque_bias_nm: Vector3<f64>,
    /// Force resolution in counts per newton (readings are rounded to 1/counts); `None` for no
    /// quantisation. Default `Some(320.0)`.
    pub counts_per_n: Option<f64>,
    /// Torque resolution in counts per newton-metre; `None` for no quantisation.
    /// Default `Some(64000.0)`.
    pub counts_per_nm: Option<f64>,
    /// Seed of the noise generator. Default 1.
    pub seed: u64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            fence_x_m: -0.05,
            sample_rate_hz: 1000.0,
            filter_s: 0.002,
            force_noise_n: 0.002,
            torque_noise_nm: 2e-5,
            force_bias_n: Vector3::zeros(),
            torque_bias_nm: Vector3::zeros(),
            counts_per_n: Some(320.0),
            counts_per_nm: Some(64000.0),
            seed: 1,
        }
    }
}

impl SensorConfig {
    /// An ideal sensor: no noise, bias or quantisation (same rate and placement as the default).
    #[must_use]
    pub fn ideal() -> Self {
        Self {
            force_noise_n: 0.0,
            torque_noise_nm: 0.0,
            counts_per_n: None,
            counts_per_nm: None,
            ..Self::default()
        }
    }

    /// A sensor chosen for a part by the rules of thumb of paper §7.1.4: its force resolution
    /// (and noise σ) is 1/200 of `min_force_n`, the smallest force it must read (the part's
    /// smallest ideal force), and its torque resolution that force resolution times 5 mm, so
    /// the contact location is resolved to about a millimetre at the fence offset of 50 mm.
    /// Placement, rate and seed are the default's.
    #[must_use]
    pub fn for_forces(min_force_n: f64) -> Self {
        let force_step = min_force_n / 200.0;
        let torque_step = force_step * 0.005;
        Self {
            force_noise_n: force_step,
            torque_noise_nm: torque_step,
            counts_per_n: Some(1.0 / force_step),
            counts_per_nm: Some(1.0 / torque_step),
            ..Self::default()
        }
    }

    /// Sets the sample rate (Hz).
    #[must_use]
    pub fn sample_rate_hz(mut self, rate_hz: f64) -> Self {
        self.sample_rate_hz = rate_hz;
        self
    }

    /// Sets the force and torque noise standard deviations (N, N·m).
    #[must_use]
    pub fn noise(mut self, force_n: f64, torque_nm: f64) -> Self {
        self.force_noise_n = force_n;
        self.torque_noise_nm = torque_nm;
        self
    }

    /// Sets the force and torque bias (N, N·m).
    #[must_use]
    pub fn bias(mut self, force_n: Vector3<f64>, torque_nm: Vector3<f64>) -> Self {
        self.force_bias_n = force_n;
        self.torque_bias_nm = torque_nm;
        self
    }

    /// Sets the quantisation (counts per newton, counts per newton-metre; `None` for none).
    #[must_use]
    pub fn quantisation(mut self, counts_per_n: Option<f64>, counts_per_nm: Option<f64>) -> Self {
        self.counts_per_n = counts_per_n;
        self.counts_per_nm = counts_per_nm;
        self
    }

    /// Sets the fence face's x in the sensor frame (m).
    #[must_use]
    pub fn fence_x_m(mut self, x_m: f64) -> Self {
        self.fence_x_m = x_m;
        self
    }

    /// Sets the low-pass filter length (s).
    #[must_use]
    pub fn filter_s(mut self, filter_s: f64) -> Self {
        self.filter_s = filter_s;
        self
    }

    /// Sets the noise seed.
    #[must_use]
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    fn validate(&self, time_step_s: f64) -> Result<(), SimError> {
        finite("sensor.fence_x_m", self.fence_x_m)?;
        positive("sensor.sample_rate_hz", self.sample_rate_hz)?;
        if self.sample_rate_hz * time_step_s > 1.0 + 1e-9 {
            return Err(SimError::InvalidConfig {
                field: "sensor.sample_rate_hz",
                value: self.sample_rate_hz,
                why: "must not exceed the physics rate 1 / time_step_s",
            });
        }
        positive("sensor.filter_s", self.filter_s)?;
        non_negative("sensor.force_noise_n", self.force_noise_n)?;
        non_negative("sensor.torque_noise_nm", self.torque_noise_nm)?;
        for (field, b) in [
            ("sensor.force_bias_n", self.force_bias_n),
            ("sensor.torque_bias_nm", self.torque_bias_nm),
        ] {
            for x in b.iter() {
                finite(field, *x)?;
            }
        }
        if let Some(c) = self.counts_per_n {
            positive("sensor.counts_per_n", c)?;
        }
        if let Some(c) = self.counts_per_nm {
            positive("sensor.counts_per_nm", c)?;
        }
        Ok(())
    }
}

impl SimConfig {
    /// Sets the belt speed (m/s).
    #[must_use]
    pub fn belt_speed_m_s(mut self, speed_m_s: f64) -> Self {
        self.belt_speed_m_s = speed_m_s;
        self
    }

    /// Sets the physics time step (s).
    #[must_use]
    pub fn time_step_s(mut self, dt_s: f64) -> Self {
        self.time_step_s = dt_s;
        self
    }

    /// Sets the largest support patch size (m).
    #[must_use]
    pub fn patch_size_m(mut self, size_m: f64) -> Self {
        self.patch_size_m = size_m;
        self
    }

    /// Sets the fence face's world x (m).
    #[must_use]
    pub fn fence_x_m(mut self, x_m: f64) -> Self {
        self.fence_x_m = x_m;
        self
    }

    /// Sets the slip regularisation speed (m/s).
    #[must_use]
    pub fn slip_regularization_m_s(mut self, speed_m_s: f64) -> Self {
        self.slip_regularization_m_s = speed_m_s;
        self
    }

    /// Sets how long the part must lie flat and steady before the push ends (s).
    #[must_use]
    pub fn settle_time_s(mut self, t_s: f64) -> Self {
        self.settle_time_s = t_s;
        self
    }

    /// Sets the simulated-time limit of one push (s).
    #[must_use]
    pub fn max_time_s(mut self, t_s: f64) -> Self {
        self.max_time_s = t_s;
        self
    }

    /// Sets the sensor.
    #[must_use]
    pub fn sensor(mut self, sensor: SensorConfig) -> Self {
        self.sensor = sensor;
        self
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("belt_speed_m_s", self.belt_speed_m_s)?;
        let dt = self.time_step_s;
        if !(dt.is_finite() && (MIN_TIME_STEP_S..=MAX_TIME_STEP_S).contains(&dt)) {
            return Err(SimError::InvalidConfig {
                field: "time_step_s",
                value: dt,
                why: "must be between 1e-5 and 0.005 s (rapier's contact forces are wrong at larger steps)",
            });
        }
        positive("patch_size_m", self.patch_size_m)?;
        finite("fence_x_m", self.fence_x_m)?;
        positive("start_gap_m", self.start_gap_m)?;
        positive("slip_regularization_m_s", self.slip_regularization_m_s)?;
        positive("settle_time_s", self.settle_time_s)?;
        positive("max_time_s", self.max_time_s)?;
        if self.solver_iterations == 0 {
            return Err(SimError::InvalidConfig {
                field: "solver_iterations",
                value: 0.0,
                why: "must be at least 1",
            });
        }
        self.sensor.validate(dt)
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidConfig {
            field,
            value,
            why: "must be a finite number",
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidConfig {
            field,
            value,
            why: "must be a positive finite number",
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidConfig {
            field,
            value,
            why: "must be zero or a positive finite number",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(SimConfig::default().validate(), Ok(()));
    }

    #[test]
    fn zero_belt_speed_is_refused_by_name() {
        let err = SimConfig::default()
            .belt_speed_m_s(0.0)
            .validate()
            .unwrap_err();
        assert!(err.to_string().starts_with("belt_speed_m_s = 0"), "{err}");
    }

    #[test]
    fn time_step_out_of_range_is_refused() {
        for dt in [1.0 / 60.0, 0.0, -0.001, f64::NAN, 1e-7] {
            let err = SimConfig::default().time_step_s(dt).validate().unwrap_err();
            assert!(err.to_string().starts_with("time_step_s"), "{err}");
        }
    }

    #[test]
    fn sensor_faster_than_physics_is_refused() {
        let cfg = SimConfig::default().sensor(SensorConfig::default().sample_rate_hz(2000.0));
        assert!(
            cfg.validate()
                .unwrap_err()
                .to_string()
                .contains("sensor.sample_rate_hz")
        );
    }
}
