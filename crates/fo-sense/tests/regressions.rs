//! Two pushes the detector once missed, from an outside rigid-body simulator of the cell
//! (belt 2 mm/s, fence at x = 0 in the sensor frame): a 200 Hz trace with a late one-sample
//! landing, and a slow rotation whose landing takes 20 ms.

use fo_sense::{FtSensor, NoiseModel, Rotation, SenseConfig, WrenchSample, observe};

/// A frictionless fence at x_f = 0: m_z = −y·f_x.
fn at(t_s: f64, y_m: f64, fx_n: f64, noise_m: f64) -> WrenchSample {
    WrenchSample::planar(t_s, fx_n, 0.0, -(y_m + noise_m) * fx_n)
}

/// A deterministic standard normal stream (Box–Muller on SplitMix64).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (((z ^ (z >> 31)) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// What `fo sense` reads a trace with when the trace does not describe its sensor: the default
/// sensor's noise as a guess that the stream's own noise replaces.
fn undescribed(rate_hz: f64) -> SenseConfig {
    SenseConfig {
        noise_model: NoiseModel::Stream,
        ..SenseConfig::for_sensor(
            FtSensor::default()
                .with_fence_sensor_x_m(0.0)
                .with_sample_rate_hz(rate_hz),
        )
    }
}

#[test]
fn a_late_one_sample_landing_at_200_hz() {
    // 30 s at 200 Hz, noiseless. Contact from 1 s at +80.5 mm (drifting 0.1 mm over the
    // push), the jump to +1 mm in one sample at 28.8 s, 1.7 s before the end; the force steps
    // from 0.187 N to 1.09 N.
    let rate = 200.0;
    let samples: Vec<WrenchSample> = (0..(30.5 * rate) as usize)
        .map(|i| {
            let t = i as f64 / rate;
            if t < 1.0 {
                at(t, 0.0, 0.0, 0.0)
            } else if t < 28.8 {
                at(t, 0.0805 + 0.0001 * (t - 1.0) / 27.8, 0.187, 0.0)
            } else {
                at(t, 0.001, 1.09, 0.0)
            }
        })
        .collect();
    let obs = observe(&samples, &undescribed(rate)).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Ccw), "{obs:?}");
    assert_eq!(obs.steps.len(), 1, "{obs:?}");
    assert!((obs.steps[0].jump_m + 0.0795).abs() < 5e-4, "{obs:?}");
    assert!((obs.steps[0].t_s - 28.8).abs() < 0.02, "{obs:?}");
    let before = obs.force_before_step_n.unwrap();
    assert!((before - 0.187).abs() < 0.02 * 0.187, "{obs:?}");
    let after = obs.force_after_n.unwrap();
    assert!((after - 1.09).abs() < 0.02 * 1.09, "{obs:?}");
    assert!(obs.anomalies.is_empty(), "{obs:?}");
}

#[test]
fn a_slow_rotation_landing_over_20_ms() {
    // The part turns for 8 s, its contact drifting smoothly from −6 mm to −13 mm, then lands
    // on a 15 mm edge: the contact moves +12.5 mm within 20 ms. Noiseless and with noise of
    // 10 % of the jump on the contact location, at 200 Hz, 1 kHz and 7 kHz, read with the
    // sensor described and with its noise only guessed.
    for rate in [200.0, 1000.0, 7000.0] {
        for noise_m in [0.0, 0.00125] {
            let mut normal = Normal(7);
            let (t0, t_land, land_s) = (0.5, 8.5, 0.02);
            let samples: Vec<WrenchSample> = (0..(10.0 * rate) as usize)
                .map(|i| {
                    let t = i as f64 / rate;
                    let e = noise_m * normal.next();
                    if t < t0 {
                        return at(t, 0.0, 0.0, 0.0);
                    }
                    // Smooth drift: y = −6 − 7·s² (s the fraction of the rotation done).
                    let s = ((t - t0) / (t_land - t0)).min(1.0);
                    let drift = -0.006 - 0.007 * s * s;
                    let land = ((t - t_land) / land_s).clamp(0.0, 1.0);
                    let y = drift + 0.0125 * land;
                    let fx = 0.6 + 0.1 * s + 0.3 * land;
                    at(t, y, fx, e)
                })
                .collect();
            // The described sensor: noise in m_z that gives `noise_m` at the force before.
            let described = SenseConfig::for_sensor(
                FtSensor::ideal()
                    .with_fence_sensor_x_m(0.0)
                    .with_sample_rate_hz(rate)
                    .with_noise(1e-6, noise_m * 0.7),
            );
            for config in [described, undescribed(rate)] {
                let obs = observe(&samples, &config).unwrap();
                let label = format!("{rate} Hz, noise {noise_m} m, {:?}", config.noise_model);
                assert_eq!(obs.direction, Some(Rotation::Cw), "{label}: {obs:?}");
                assert_eq!(obs.steps.len(), 1, "{label}: {obs:?}");
                let jump = obs.steps[0].jump_m;
                assert!((jump - 0.0125).abs() < 0.0025, "{label}: {obs:?}");
                assert!(
                    (obs.steps[0].t_s - t_land - 0.5 * land_s).abs() < 0.03,
                    "{label}: {obs:?}"
                );
                let before = obs.force_before_step_n.unwrap();
                assert!((before - 0.7).abs() < 0.02 * 0.7, "{label}: {obs:?}");
            }
        }
    }
}

/// A contact that chatters faster than the sensor samples (a part pressed at 1 mm/s, its
/// force alternating between two contact configurations every millisecond) read at 150 Hz:
/// the samples repeat a three-sample pattern of ±`chatter` around the mean force (the last
/// before the landing high), which rises
/// by 1 % over the last second; the contact then jumps from +26 mm to +1 mm. `fo sense` once
/// read the last sample before the landing, off by the chatter. (The contact moves −y: CCW.)
fn chattering_push(chatter: f64) -> Vec<WrenchSample> {
    let rate = 150.0;
    let mean = |t: f64| 0.5 * (1.0 + 0.01 * (t - 13.0));
    let pattern = [-chatter, 0.0, chatter];
    (0..(16.0 * rate) as usize)
        .map(|i| {
            let t = i as f64 / rate;
            if t < 1.0 {
                at(t, 0.0, 0.0, 0.0)
            } else if t < 14.2 {
                at(t, 0.026, mean(t) * (1.0 + pattern[i % 3]), 0.0)
            } else {
                at(t, 0.001, 1.0, 0.0)
            }
        })
        .collect()
}

#[test]
fn a_force_chattering_between_samples_is_averaged_or_declared() {
    let config = SenseConfig::for_sensor(
        FtSensor::ideal()
            .with_fence_sensor_x_m(0.0)
            .with_sample_rate_hz(150.0),
    );
    let truth = 0.5 * (1.0 + 0.01 * 1.2);
    // ±1.8 %: averaged over the samples before the landing, within 0.5 % of the mean.
    let obs = observe(&chattering_push(0.018), &config).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Ccw), "{obs:?}");
    let force = obs.force_before_step_n.expect("a force before the landing");
    assert!((force - truth).abs() < 0.005 * truth, "{force} vs {truth}");
    // ±6 %: no reading is that good; the observation says so.
    let obs = observe(&chattering_push(0.06), &config).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Ccw), "{obs:?}");
    match obs.force_before_step_n {
        Some(f) => assert!((f - truth).abs() < 0.02 * truth, "{f} vs {truth}"),
        None => assert!(
            obs.anomalies
                .iter()
                .any(|a| matches!(a, fo_sense::Anomaly::UnsteadyForce { .. })),
            "{obs:?}"
        ),
    }
}
