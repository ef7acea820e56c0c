//! Settings of the conveyor world and the sensor it carries, in SI units with
//! documented defaults, `#[must_use]` builder methods and one validation pass.

use fo_sense::FtSensor;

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
    /// World x of the fence's upstream face (m). Default 0. (The sensor's own frame has its
    /// fence x in [`FtSensor::fence_sensor_x_m`].)
    pub fence_world_x_m: f64,
    /// Gap between the part's leading point and the fence at the start (m), positive.
    /// Default 0.003.
    pub start_gap_m: f64,
    /// World y of the part's centre of mass at the start (m): where across the fence, from the
    /// sensor axis, it arrives. Default 0.
    pub start_y_m: f64,
    /// How the belt departs from the model: μ scale and variation, pressure deviation.
    /// Default [`BeltSurface::default`] (none).
    pub belt: BeltSurface,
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
    /// The force/torque sensor under the fence. Default [`fine_sensor`].
    pub sensor: FtSensor,
    /// Seed of the push's randomness: the sensor's noise and, where they are on, the belt's
    /// friction field and pressure deviation. Default 1.
    pub noise_seed: u64,
}

/// How the belt's friction departs from the part's nominal μ and from the model's support
/// pressure (paper §8.2: μ measured 0.30–0.44 around 0.37, and another ±20 % for deviations
/// from the limit-surface model). Default: none of it.
#[derive(Debug, Clone, PartialEq)]
pub struct BeltSurface {
    /// This push's μ over the part's μ, positive. Default 1.
    pub friction_scale: f64,
    /// Relative amplitude of μ's variation along the belt, in [0, 1): μ·(1 ± this) between
    /// knots [`friction_wavelength_m`](Self::friction_wavelength_m) apart, the belt section
    /// under the part drawn from the seed. Default 0.
    pub friction_spread: f64,
    /// Knot spacing of that variation (m), positive. Default 0.03.
    pub friction_wavelength_m: f64,
    /// Relative deviation of the support pressure from the model's distribution, in [0, 1)
    /// (see [`crate::friction::deviate_pressure`]). Default 0.
    pub pressure_deviation: f64,
}

impl Default for BeltSurface {
    fn default() -> Self {
        Self {
            friction_scale: 1.0,
            friction_spread: 0.0,
            friction_wavelength_m: 0.03,
            pressure_deviation: 0.0,
        }
    }
}

impl BeltSurface {
    fn validate(&self) -> Result<(), SimError> {
        positive("belt.friction_scale", self.friction_scale)?;
        fraction("belt.friction_spread", self.friction_spread)?;
        positive("belt.friction_wavelength_m", self.friction_wavelength_m)?;
        fraction("belt.pressure_deviation", self.pressure_deviation)
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            belt_speed_m_s: 0.015,
            time_step_s: 0.001,
            patch_size_m: 0.004,
            fence_world_x_m: 0.0,
            start_gap_m: 0.003,
            start_y_m: 0.0,
            belt: BeltSurface::default(),
            slip_regularization_m_s: 0.001,
            settle_time_s: 0.25,
            max_time_s: 30.0,
            solver_iterations: 4,
            sensor: fine_sensor(),
            noise_seed: 1,
        }
    }
}

/// The simulated sensor's default: a fine sensor for the 200 g parts of `parts/` (0.002 N and
/// 2e-5 N·m of noise, 1/320 N and 1/64000 N·m counts), placed and sampled as
/// [`FtSensor::default`].
#[must_use]
pub fn fine_sensor() -> FtSensor {
    FtSensor::default()
        .with_noise(0.002, 2e-5)
        .with_resolution(Some(1.0 / 320.0), Some(1.0 / 64000.0))
}

fn validate_sensor(sensor: &FtSensor, time_step_s: f64) -> Result<(), SimError> {
    sensor.validate().map_err(|e| SimError::Sensor(e.into()))?;
    if sensor.sample_rate_hz * time_step_s > 1.0 + 1e-9 {
        return Err(SimError::InvalidConfig {
            field: "sensor.sample_rate_hz",
            value: sensor.sample_rate_hz,
            why: "must not exceed the physics rate 1 / time_step_s",
        });
    }
    Ok(())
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
    pub fn fence_world_x_m(mut self, x_m: f64) -> Self {
        self.fence_world_x_m = x_m;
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
    pub fn sensor(mut self, sensor: FtSensor) -> Self {
        self.sensor = sensor;
        self
    }

    /// Sets the sensor noise seed.
    #[must_use]
    pub fn noise_seed(mut self, seed: u64) -> Self {
        self.noise_seed = seed;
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
        finite("fence_world_x_m", self.fence_world_x_m)?;
        positive("start_gap_m", self.start_gap_m)?;
        finite("start_y_m", self.start_y_m)?;
        self.belt.validate()?;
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
        validate_sensor(&self.sensor, dt)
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

fn fraction(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && (0.0..1.0).contains(&value) {
        Ok(())
    } else {
        Err(SimError::InvalidConfig {
            field,
            value,
            why: "must be in [0, 1)",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert!(SimConfig::default().validate().is_ok());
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
        let cfg = SimConfig::default().sensor(fine_sensor().with_sample_rate_hz(2000.0));
        assert!(
            cfg.validate()
                .unwrap_err()
                .to_string()
                .contains("sensor.sample_rate_hz")
        );
    }
}
