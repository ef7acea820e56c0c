//! Shared test support: synthetic pushes and the proptest strategies.
#![allow(dead_code)]

pub mod strategies;
pub mod synth;

use fo_sense::{FtSensor, SenseConfig};

/// The observer configuration matched to a synthetic sensor.
pub fn config_for(sensor: &synth::SensorModel, scenario: &synth::Scenario) -> SenseConfig {
    let count = |c: f64| (c > 0.0).then_some(c);
    SenseConfig::for_sensor(FtSensor {
        fence_sensor_x_m: scenario.fence_x_m,
        sample_rate_hz: scenario.rate_hz,
        force_noise_n: sensor.force_noise_n,
        torque_noise_nm: sensor.torque_noise_nm,
        force_resolution_n: count(sensor.force_count_n),
        torque_resolution_nm: count(sensor.torque_count_nm),
        ..FtSensor::default()
    })
}
