//! Property tests: arbitrary sample sequences, NaNs and infinities included, never panic and
//! always give a well-formed observation that reads back from its JSON; skipped samples
//! change nothing else; the observation so far is that of the samples so far.

mod support;

use fo_sense::{
    Anomaly, Observation, PushObserver, Rotation, SenseConfig, WrenchAxis, contact_location_m,
    observe,
};
use proptest::prelude::*;
use support::strategies;

fn well_formed(obs: &Observation, config: &SenseConfig) -> Result<(), TestCaseError> {
    prop_assert!(obs.steps.len() <= config.max_steps);
    // Events bounded, plus at most one of each summary kind.
    prop_assert!(obs.anomalies.len() <= config.max_anomalies + 8);
    for s in &obs.steps {
        prop_assert!(s.t_s.is_finite() && s.jump_m.is_finite());
        prop_assert_eq!(Rotation::from_jump(s.jump_m), Some(s.direction));
    }
    for w in obs.steps.windows(2) {
        prop_assert!(w[0].t_s <= w[1].t_s);
    }
    let cw = obs
        .steps
        .iter()
        .filter(|s| s.direction == Rotation::Cw)
        .count();
    let ccw = obs.steps.len() - cw;
    let both = obs
        .anomalies
        .iter()
        .any(|a| matches!(a, Anomaly::StepsInBothDirections { .. }));
    let rebound_at = |t: f64| {
        obs.anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::Rebound { t_s, .. } if *t_s == t))
    };
    let listed = !obs.anomalies.iter().any(|a| {
        matches!(
            a,
            Anomaly::TooManyAnomalies { .. } | Anomaly::TooManySteps { .. }
        )
    });
    match obs.direction {
        // No direction: no step, steps both ways, or only rebounds of a landing at contact
        // start (some may have been dropped from the lists).
        None => prop_assert!(
            obs.steps.is_empty() || both || obs.steps.iter().all(|s| rebound_at(s.t_s)) || !listed,
            "{:?}",
            obs
        ),
        // A step against the direction is a rebound after a landing, and says so.
        Some(d) => {
            prop_assert!(!both);
            for s in &obs.steps {
                prop_assert!(
                    s.direction == d || rebound_at(s.t_s) || !listed,
                    "{:?}",
                    obs
                );
            }
        }
    }
    if cw > 0 && ccw > 0 {
        // With a direction the steps against it are its rebounds; without one, every step
        // may be of a landing at contact start, each said as a rebound.
        let all_rebounds =
            obs.direction.is_some() || obs.steps.iter().all(|s| rebound_at(s.t_s)) || !listed;
        prop_assert!(both || all_rebounds, "steps both ways without the anomaly");
    }
    for f in [obs.force_before_step_n, obs.force_after_n]
        .into_iter()
        .flatten()
    {
        prop_assert!(f.is_finite() && f > 0.0, "force {}", f);
    }
    if obs.steps.is_empty() {
        prop_assert!(obs.force_before_step_n.is_none());
    }
    // The JSON form reads back as the same observation: no NaN or infinity sneaks into a
    // number (serde_json would write it as `null`, which does not read back as a number).
    let json = serde_json::to_string(obs).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let back: Observation =
        serde_json::from_str(&json).map_err(|e| TestCaseError::fail(format!("{e}: {json}")))?;
    prop_assert_eq!(&back, obs);
    Ok(())
}

/// The samples the observer must skip, taken out beforehand by rules written here again: not
/// finite, beyond the wrench limit, or earlier than the last sample kept.
fn without_skipped(samples: &[fo_sense::WrenchSample]) -> Vec<fo_sense::WrenchSample> {
    let mut kept: Vec<fo_sense::WrenchSample> = Vec::new();
    for s in samples {
        let values = [
            s.t_s,
            s.force_n.x,
            s.force_n.y,
            s.force_n.z,
            s.torque_nm.x,
            s.torque_nm.y,
            s.torque_nm.z,
        ];
        if values.iter().any(|v| !v.is_finite()) {
            continue;
        }
        if values[1..]
            .iter()
            .any(|v| v.abs() > fo_sense::observer::WRENCH_LIMIT)
        {
            continue;
        }
        if kept.last().is_some_and(|k| s.t_s < k.t_s) {
            continue;
        }
        kept.push(*s);
    }
    kept
}

/// The observation less the anomalies that report skipped samples.
fn less_skips(mut obs: Observation) -> Observation {
    obs.anomalies.retain(|a| {
        !matches!(
            a,
            Anomaly::NonFiniteSamples { .. }
                | Anomaly::OutOfRangeSamples { .. }
                | Anomaly::TimeWentBackwards { .. }
        )
    });
    obs
}

/// Fed one sample at a time, asking for the observation every 37 samples: the observation
/// so far is always that of the samples so far observed at once.
fn streamed_with_peeks(
    samples: &[fo_sense::WrenchSample],
    config: &SenseConfig,
) -> Result<Observation, TestCaseError> {
    let mut o = PushObserver::new(config).unwrap();
    for (i, s) in samples.iter().enumerate() {
        o.push(s);
        if i % 37 == 0 {
            prop_assert_eq!(o.observation(), observe(&samples[..=i], config).unwrap());
        }
    }
    Ok(o.observation())
}

proptest! {
    #![proptest_config(fo_testkit::proptest_config(256, 0x0f05_e45e))]

    #[test]
    fn arbitrary_samples_give_a_well_formed_observation(samples in strategies::samples(400)) {
        let config = SenseConfig::default();
        let obs = observe(&samples, &config).unwrap();
        well_formed(&obs, &config)?;
        // Skipped samples change nothing but the anomalies that count them.
        let clean = observe(&without_skipped(&samples), &config).unwrap();
        prop_assert_eq!(less_skips(obs), less_skips(clean));
    }

    #[test]
    fn plausible_pushes_give_a_well_formed_observation(samples in strategies::plausible_push()) {
        let config = SenseConfig::for_sensor(fo_sense::FtSensor::ideal());
        let obs = observe(&samples, &config).unwrap();
        well_formed(&obs, &config)?;
        prop_assert_eq!(streamed_with_peeks(&samples, &config)?, obs);
    }

    #[test]
    fn equation_5_and_equation_6_forms_agree((sample, xf) in strategies::planar_wrench_and_fence()) {
        // The wrench axis l0 + λ·f of eq. 5 meets the fence x = x_f at y = (x_f·f_y − m_z)/f_x.
        let y = contact_location_m(&sample, xf, 0.05).unwrap();
        let p = WrenchAxis::of(&sample, 0.05).unwrap().fence_point_m(xf).unwrap();
        let scale = 1.0 + y.abs() + xf.abs();
        prop_assert!((p.x - xf).abs() < 1e-9 * scale);
        prop_assert!((p.y - y).abs() < 1e-9 * scale, "{} vs {}", p.y, y);
    }

    #[test]
    fn small_buffers_stay_bounded(samples in strategies::plausible_push()) {
        let config = SenseConfig { max_steps: 1, max_anomalies: 1, ..SenseConfig::for_sensor(fo_sense::FtSensor::ideal()) };
        let obs = observe(&samples, &config).unwrap();
        well_formed(&obs, &config)?;
    }
}
