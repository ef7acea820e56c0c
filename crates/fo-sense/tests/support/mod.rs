//! Shared test support: synthetic pushes and the proptest strategies.
#![allow(dead_code)]

pub mod strategies;
pub mod synth;

use fo_sense::SenseConfig;

/// The observer configuration matched to a synthetic sensor.
pub fn config_for(sensor: &synth::SensorModel, scenario: &synth::Scenario) -> SenseConfig {
    SenseConfig {
        fence_x_m: scenario.fence_x_m,
        sample_rate_hz: scenario.rate_hz,
        force_noise_n: sensor.effective_force_noise_n(),
        torque_noise_nm: sensor.effective_torque_noise_nm(),
        ..SenseConfig::default()
    }
}
