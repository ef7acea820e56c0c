//! Bad data gives an explicit anomaly, not a guess (issue: steps in both directions, contact
//! lost mid-push, NaN samples, time going backwards, gaps, no contact, a push cut short).

mod support;

use fo_sense::{Anomaly, FtSensor, Rotation, SenseConfig, WrenchSample, observe};
use support::synth::{Bench, Rng, Scenario, SensorModel, facing_clear_of_events, shipped_parts};

const XF: f64 = -0.05;

/// A frictionless-fence sample with the contact at `y_m` and force `fx_n`.
fn at(t: f64, y_m: f64, fx_n: f64) -> WrenchSample {
    WrenchSample::planar(t, fx_n, 0.0, -y_m * fx_n)
}

/// A clean CW push: contact at −10 mm for 200 ms, the jump to +5 mm, 200 ms more.
fn clean_push() -> Vec<WrenchSample> {
    (0..400)
        .map(|i| {
            let t = i as f64 * 1e-3;
            if i < 200 {
                at(t, -0.010, 2.0)
            } else {
                at(t, 0.005, 3.0)
            }
        })
        .collect()
}

fn config() -> SenseConfig {
    SenseConfig::for_sensor(FtSensor::default().with_fence_sensor_x_m(XF))
}

#[test]
fn clean_push_has_no_anomaly() {
    let obs = observe(&clean_push(), &config()).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Cw));
    assert!(obs.anomalies.is_empty(), "{:?}", obs.anomalies);
}

#[test]
fn a_rebound_after_landing_keeps_the_landing_direction() {
    // The part rocks back onto its last vertex 60 ms after the +15 mm landing (−12 mm), then
    // falls flat again (+12 mm): one landing, CW, the force before it, and the rebound said.
    let mut s = clean_push();
    for x in s.iter_mut().skip(260).take(40) {
        *x = at(x.t_s, -0.007, 3.0);
    }
    let obs = observe(&s, &config()).unwrap();
    assert_eq!(obs.steps.len(), 3, "{obs:?}");
    assert_eq!(obs.direction, Some(Rotation::Cw), "{obs:?}");
    assert!(
        (obs.force_before_step_n.unwrap() - 2.0).abs() < 1e-9,
        "{obs:?}"
    );
    let rebounds: Vec<_> = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::Rebound { .. }))
        .collect();
    assert_eq!(rebounds.len(), 1, "{obs:?}");
    assert_eq!(obs.anomalies.len(), 1, "{obs:?}");
}

#[test]
fn a_part_that_falls_back_in_steps_after_rebounds_keeps_its_landing_force() {
    // As a heavy part at a fast belt does: after the +15 mm landing it rocks back twice
    // (−2 mm, −3 mm) and falls flat in two steps (+3 mm, +2 mm), each within 30 ms. The force
    // read is the one before the landing (2 N), not before the last fall (3 N).
    let mut s = clean_push();
    for (from, y) in [(240, 0.003), (270, 0.0), (300, 0.003), (330, 0.005)] {
        for x in s.iter_mut().skip(from) {
            *x = at(x.t_s, y, 3.0);
        }
    }
    let obs = observe(&s, &config()).unwrap();
    assert_eq!(obs.steps.len(), 5, "{obs:?}");
    assert_eq!(obs.direction, Some(Rotation::Cw), "{obs:?}");
    assert!(
        (obs.force_before_step_n.unwrap() - 2.0).abs() < 1e-9,
        "{obs:?}"
    );
    let rebounds = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::Rebound { .. }))
        .count();
    assert_eq!((rebounds, obs.anomalies.len()), (2, 2), "{obs:?}");
}

#[test]
fn steps_in_both_directions_give_no_direction() {
    let mut s = clean_push();
    // 150 ms after the +15 mm landing the contact jumps back 25 mm, to −20 mm: more than a
    // rebound onto the last vertex can step back.
    for x in s.iter_mut().skip(350) {
        *x = at(x.t_s, -0.020, 3.0);
    }
    let obs = observe(&s, &config()).unwrap();
    assert_eq!(obs.steps.len(), 2, "{obs:?}");
    assert_eq!(obs.direction, None);
    assert!(
        obs.anomalies
            .contains(&Anomaly::StepsInBothDirections { cw: 1, ccw: 1 }),
        "{obs:?}"
    );
}

#[test]
fn contact_lost_mid_push_is_reported_with_its_time_and_length() {
    let mut s = clean_push();
    for x in s.iter_mut().skip(100).take(15) {
        *x = at(x.t_s, 0.0, 0.0);
    }
    let obs = observe(&s, &config()).unwrap();
    let lost: Vec<_> = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::ContactLost { .. }))
        .collect();
    assert_eq!(lost.len(), 1, "{obs:?}");
    let Anomaly::ContactLost { t_s, duration_s } = lost[0] else {
        unreachable!()
    };
    assert!((t_s - 0.099).abs() < 1e-9);
    assert!((duration_s - 0.016).abs() < 1e-9);
    // The landing is still seen.
    assert_eq!(obs.direction, Some(Rotation::Cw));
}

#[test]
fn lifting_the_part_at_the_end_is_not_a_loss() {
    let mut s = clean_push();
    s.extend((400..450).map(|i| at(i as f64 * 1e-3, 0.0, 0.0)));
    let obs = observe(&s, &config()).unwrap();
    assert!(obs.anomalies.is_empty(), "{obs:?}");
}

#[test]
fn nan_samples_are_counted_and_skipped() {
    let mut s = clean_push();
    s[50].force_n.x = f64::NAN;
    s[51].torque_nm.z = f64::INFINITY;
    s[300].t_s = f64::NAN;
    let obs = observe(&s, &config()).unwrap();
    assert!(
        obs.anomalies.contains(&Anomaly::NonFiniteSamples {
            count: 3,
            first_index: 50
        }),
        "{obs:?}"
    );
    assert_eq!(obs.direction, Some(Rotation::Cw));
    assert!((obs.force_before_step_n.unwrap() - 2.0).abs() < 1e-9);
}

#[test]
fn time_going_backwards_is_reported() {
    let mut s = clean_push();
    s[120].t_s = 0.05;
    s[121].t_s = 0.06;
    let obs = observe(&s, &config()).unwrap();
    assert!(
        obs.anomalies.contains(&Anomaly::TimeWentBackwards {
            count: 2,
            first_index: 120,
            t_s: 0.05
        }),
        "{obs:?}"
    );
}

#[test]
fn a_gap_in_time_is_reported() {
    let mut s = clean_push();
    for x in s.iter_mut().skip(250) {
        x.t_s += 0.05;
    }
    let obs = observe(&s, &config()).unwrap();
    let gaps: Vec<_> = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::TimeGap { .. }))
        .collect();
    assert_eq!(gaps.len(), 1, "{obs:?}");
    let Anomaly::TimeGap { t_s, gap_s } = gaps[0] else {
        unreachable!()
    };
    assert!((t_s - 0.3).abs() < 1e-9 && (gap_s - 0.051).abs() < 1e-9);
}

#[test]
fn no_contact_at_all() {
    let s: Vec<_> = (0..100).map(|i| at(i as f64 * 1e-3, 0.0, 0.02)).collect();
    let obs = observe(&s, &config()).unwrap();
    assert_eq!(obs.anomalies, vec![Anomaly::NoContact]);
    assert_eq!(
        (obs.direction, obs.force_before_step_n, obs.force_after_n),
        (None, None, None)
    );
    assert!(!obs.is_flat());
    // No sample at all: too short to say.
    let obs = observe(&[], &config()).unwrap();
    assert!(
        matches!(obs.anomalies[..], [Anomaly::TooShort { samples: 0, .. }]),
        "{:?}",
        obs.anomalies
    );
}

#[test]
fn a_trace_too_short_to_confirm_a_contact_says_so_and_not_no_contact() {
    // Three samples at 8 N (the 1 kHz sensor's contact needs its smoothing window in a row).
    let s: Vec<_> = (0..3).map(|i| at(i as f64 * 1e-3, 0.0, 8.0)).collect();
    let obs = observe(&s, &config()).unwrap();
    let [Anomaly::TooShort { samples, needed }] = obs.anomalies[..] else {
        panic!("{:?}", obs.anomalies)
    };
    assert_eq!(samples, 3);
    assert!(needed > 3, "{needed}");
    // A long trace that ends as the part starts pressing: too short as well.
    let mut s: Vec<_> = (0..200).map(|i| at(i as f64 * 1e-3, 0.0, 0.0)).collect();
    s.extend((200..202).map(|i| at(i as f64 * 1e-3, 0.0, 8.0)));
    let obs = observe(&s, &config()).unwrap();
    assert!(
        matches!(obs.anomalies[..], [Anomaly::TooShort { samples: 202, .. }]),
        "{:?}",
        obs.anomalies
    );
}

#[test]
fn repeated_time_stamps_are_reported_and_kept() {
    let mut s = clean_push();
    s[100].t_s = s[99].t_s;
    s[101].t_s = s[99].t_s;
    s[300].t_s = s[299].t_s;
    let obs = observe(&s, &config()).unwrap();
    let repeated: Vec<_> = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::RepeatedTimes { .. }))
        .collect();
    assert_eq!(
        repeated,
        [&Anomaly::RepeatedTimes {
            count: 3,
            t_s: s[99].t_s
        }]
    );
    // Kept: the reading is the clean one.
    let clean = observe(&clean_push(), &config()).unwrap();
    assert_eq!(obs.direction, clean.direction);
}

#[test]
fn a_sample_rate_that_disagrees_with_the_time_stamps_is_reported() {
    // The 1 kHz push read as 50 kHz, 100 kHz and 500 Hz: the windows are off by that
    // factor; the time stamps say 1 kHz.
    for rate in [50e3, 1e5, 500.0] {
        let config = SenseConfig::for_sensor(
            FtSensor::default()
                .with_fence_sensor_x_m(XF)
                .with_sample_rate_hz(rate),
        );
        let obs = observe(&clean_push(), &config).unwrap();
        let found = obs.anomalies.iter().find_map(|a| match a {
            Anomaly::RateMismatch {
                configured_hz,
                timestamps_hz,
            } => Some((*configured_hz, *timestamps_hz)),
            _ => None,
        });
        let (configured, stamps) = found.unwrap_or_else(|| panic!("{rate}: {:?}", obs.anomalies));
        assert_eq!(configured, rate);
        assert!((stamps - 1000.0).abs() < 1e-6, "{stamps}");
    }
    // Within the tolerance, nothing is said: 1 kHz stamps read at 1.04 kHz.
    let config = SenseConfig::for_sensor(
        FtSensor::default()
            .with_fence_sensor_x_m(XF)
            .with_sample_rate_hz(1040.0),
    );
    let obs = observe(&clean_push(), &config).unwrap();
    assert!(
        !obs.anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::RateMismatch { .. })),
        "{:?}",
        obs.anomalies
    );
}

#[test]
fn a_push_cut_off_during_the_step() {
    // 10 ms after the jump: the gradient is up, the step not over.
    let s = &clean_push()[..210];
    let obs = observe(s, &config()).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Cw));
    assert_eq!(obs.force_after_n, None);
    assert!(
        obs.anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::EndedDuringStep { .. })),
        "{obs:?}"
    );
}

#[test]
fn a_step_right_after_contact_has_no_force_before_it() {
    // Contact begins with no pre-step history long enough for the force window: with a
    // force guard of 60 ms, a step 50 ms after contact has no window at all.
    let config = SenseConfig {
        force_guard_s: 0.06,
        ..config()
    };
    let s: Vec<_> = (0..200)
        .map(|i| at(i as f64 * 1e-3, if i < 50 { -0.01 } else { 0.005 }, 2.0))
        .collect();
    let obs = observe(&s, &config).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Cw), "{obs:?}");
    assert_eq!(obs.force_before_step_n, None);
    assert!(
        obs.anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::NoForceBeforeStep { .. })),
        "{obs:?}"
    );
}

#[test]
fn too_many_steps_keep_the_latest() {
    let config = SenseConfig {
        max_steps: 3,
        ..config()
    };
    // Six CW steps of 5 mm, 100 ms apart.
    let s: Vec<_> = (0..700)
        .map(|i| at(i as f64 * 1e-3, -0.02 + 0.005 * (i / 100) as f64, 2.0))
        .collect();
    let obs = observe(&s, &config).unwrap();
    assert_eq!(obs.steps.len(), 3);
    assert!(
        obs.anomalies
            .contains(&Anomaly::TooManySteps { dropped: 3 }),
        "{obs:?}"
    );
    assert!((obs.steps[2].t_s - 0.6).abs() < 0.002, "{:?}", obs.steps);
    assert_eq!(obs.direction, Some(Rotation::Cw));
}

#[test]
fn too_many_events_are_counted() {
    let config = SenseConfig {
        max_anomalies: 2,
        ..config()
    };
    // Five contact losses.
    let s: Vec<_> = (0..600)
        .map(|i| at(i as f64 * 1e-3, 0.0, if i % 100 < 95 { 2.0 } else { 0.0 }))
        .collect();
    let obs = observe(&s, &config).unwrap();
    let lost = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::ContactLost { .. }))
        .count();
    assert_eq!(lost, 2);
    assert!(
        obs.anomalies
            .contains(&Anomaly::TooManyAnomalies { dropped: 3 }),
        "{obs:?}"
    );
}

#[test]
fn a_jittery_conveyor_on_a_shipped_part_is_flagged() {
    // Paper §8.3: a jerking conveyor made the sensor vibrate and lose contact. A synthetic
    // push of a shipped part with the contact broken twice must say so.
    let part = shipped_parts()
        .into_iter()
        .find(|p| p.name() == "block-40x20")
        .expect("shipped part");
    let bench = Bench::new(&part, 2.2);
    let mut rng = Rng::new(5);
    let phi0 = facing_clear_of_events(&bench.model, 10f64.to_radians(), &mut rng);
    let sc = Scenario::new(phi0);
    let (mut samples, _) = bench.push(&sc, &SensorModel::ideal(), &mut rng);
    let contact: Vec<usize> = (0..samples.len())
        .filter(|&i| samples[i].force_n.x > 0.5)
        .collect();
    for &k in &[contact[contact.len() / 3], contact[2 * contact.len() / 3]] {
        for s in samples.iter_mut().skip(k).take(5) {
            s.force_n.x = 0.0;
            s.torque_nm.z = 0.0;
        }
    }
    let obs = observe(&samples, &support::config_for(&SensorModel::ideal(), &sc)).unwrap();
    let lost = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::ContactLost { .. }))
        .count();
    assert_eq!(lost, 2, "{obs:?}");
}

#[test]
fn anomalies_read_as_one_line() {
    let all = [
        Anomaly::StepsInBothDirections { cw: 1, ccw: 2 },
        Anomaly::ContactLost {
            t_s: 0.1,
            duration_s: 0.02,
        },
        Anomaly::NonFiniteSamples {
            count: 3,
            first_index: 7,
        },
        Anomaly::OutOfRangeSamples {
            count: 1,
            first_index: 8,
        },
        Anomaly::TimeWentBackwards {
            count: 1,
            first_index: 9,
            t_s: 0.004,
        },
        Anomaly::TimeGap {
            t_s: 0.3,
            gap_s: 0.05,
        },
        Anomaly::NoContact,
        Anomaly::EndedDuringStep { t_s: 0.2 },
        Anomaly::NoForceBeforeStep { t_s: 0.2 },
        Anomaly::TooManySteps { dropped: 2 },
        Anomaly::TooManyAnomalies { dropped: 4 },
    ];
    for a in all {
        let text = a.to_string();
        assert!(!text.is_empty() && !text.contains('\n'), "{text}");
        // The JSON form names its kind.
        let json = serde_json::to_value(&a).unwrap();
        assert!(json["kind"].is_string(), "{json}");
    }
}

#[test]
fn absurd_magnitudes_are_skipped() {
    let mut s = clean_push();
    s[10].force_n.x = 1e300;
    s[11].torque_nm.z = -1e300;
    let obs = observe(&s, &config()).unwrap();
    assert!(
        obs.anomalies.contains(&Anomaly::OutOfRangeSamples {
            count: 2,
            first_index: 10
        }),
        "{obs:?}"
    );
    assert!((obs.force_before_step_n.unwrap() - 2.0).abs() < 1e-9);
}

#[test]
fn a_landing_right_at_contact_is_not_called_flat() {
    // The contact jumps 6 samples after it began: too early to measure as a step (the slip
    // windows are not filled), and not a flat push.
    let s: Vec<_> = (0..300)
        .map(|i| at(i as f64 * 1e-3, if i < 6 { -0.008 } else { 0.002 }, 2.0))
        .collect();
    let obs = observe(&s, &config()).unwrap();
    assert!(obs.steps.is_empty(), "{obs:?}");
    assert!(!obs.is_flat());
    let early: Vec<_> = obs
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::JumpAtContactStart { .. }))
        .collect();
    assert_eq!(early.len(), 1, "{obs:?}");
    let Anomaly::JumpAtContactStart { jump_m, .. } = early[0] else {
        unreachable!()
    };
    assert!((jump_m - 0.010).abs() < 1e-9);
}

#[test]
fn fast_slip_at_contact_is_not_an_early_jump() {
    // 0.3 mm per sample of slip from the first sample on: no jump, no step.
    let s: Vec<_> = (0..300)
        .map(|i| at(i as f64 * 1e-3, -0.02 + 3e-4 * i as f64, 2.0))
        .collect();
    let obs = observe(&s, &config()).unwrap();
    assert!(obs.steps.is_empty(), "{obs:?}");
    // 0.3 s is too short for the stream's own noise estimate; the default sensor's noise at
    // 2 N hides jumps under about 4 mm, which is said, and nothing else is.
    assert!(
        obs.anomalies
            .iter()
            .all(|a| matches!(a, Anomaly::LowConfidence { jump_m: None, .. })),
        "{obs:?}"
    );
}

#[test]
fn a_bounce_at_the_first_impact_is_not_a_loss() {
    // 8 ms of contact, 3 ms off the fence, then the push.
    let mut s = vec![];
    for i in 0..11 {
        s.push(at(i as f64 * 1e-3, -0.01, if i < 8 { 2.0 } else { 0.0 }));
    }
    s.extend(clean_push().into_iter().map(|x| WrenchSample {
        t_s: x.t_s + 0.011,
        ..x
    }));
    let obs = observe(&s, &config()).unwrap();
    assert!(obs.anomalies.is_empty(), "{obs:?}");
    assert_eq!(obs.direction, Some(Rotation::Cw));
}

#[test]
fn a_slow_sensor_is_not_a_gap() {
    // 100 Hz with jitter: steps of about 10 ms are the sensor's period, not gaps.
    let mut config = config();
    config.sensor.sample_rate_hz = 100.0;
    let s: Vec<_> = (0..100)
        .map(|i| {
            at(
                i as f64 * 0.01 + if i % 2 == 0 { 0.0005 } else { 0.0 },
                -0.01,
                2.0,
            )
        })
        .collect();
    let obs = observe(&s, &config).unwrap();
    assert!(
        !obs.anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::TimeGap { .. })),
        "{obs:?}"
    );
}

#[test]
fn a_landing_and_rebound_at_contact_start_read_as_a_landing_there() {
    // Within the first 11 samples the contact goes from +6 mm to −6 mm and back to +1 mm (a
    // fast belt: the part lands as it meets the fence and rocks back): the jump from where it
    // arrived to where it settled is said, and the step back is no landing.
    let s: Vec<_> = (0..300)
        .map(|i| {
            let y = match i {
                0..6 => 0.006,
                6..11 => -0.006,
                _ => 0.001,
            };
            at(i as f64 * 1e-3, y, 2.0)
        })
        .collect();
    let obs = observe(&s, &config()).unwrap();
    assert_eq!(obs.direction, None, "{obs:?}");
    assert!(!obs.is_flat());
    assert!(
        obs.anomalies.iter().any(
            |a| matches!(a, Anomaly::JumpAtContactStart { jump_m, .. } if (jump_m + 0.005).abs() < 1e-3)
        ),
        "{obs:?}"
    );
}

#[test]
fn an_unstable_edge_just_before_the_landing_merges_at_100_hz() {
    // At 100 Hz the contact moves +19.6 mm (onto the next vertex), holds there for two
    // samples, then lands +6.2 mm: one step at this rate, CW. The force before the landing
    // (0.23 N, not the 0.14 N before the first move) is read on the first of them (the
    // second is the guard); with a guard of two samples it cannot be read, which is said.
    let mut config = SenseConfig::for_sensor(
        FtSensor::ideal()
            .with_fence_sensor_x_m(XF)
            .with_sample_rate_hz(100.0),
    );
    config.contact_force_n = 0.05;
    let push = |hold: usize| -> Vec<WrenchSample> {
        (0..300)
            .map(|i| {
                let (y, f) = match i {
                    i if i < 200 => (-0.0259, 0.14),
                    i if i < 200 + hold => (-0.0063, 0.23),
                    _ => (-0.0002, 0.25),
                };
                at(i as f64 * 0.01, y, f)
            })
            .collect()
    };
    let obs = observe(&push(2), &config).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Cw), "{obs:?}");
    assert!(
        (obs.force_before_step_n.unwrap() - 0.23).abs() < 1e-9,
        "{obs:?}"
    );
    assert!(obs.anomalies.is_empty(), "{obs:?}");
    config.force_guard_s = 0.02;
    let obs = observe(&push(2), &config).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Cw), "{obs:?}");
    assert_eq!(obs.force_before_step_n, None, "{obs:?}");
    assert!(
        obs.anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::MergedSteps { parts: 2, .. })),
        "{obs:?}"
    );
    // At 1 kHz the 20 ms between them are enough to read the force before the landing.
    config.sensor.sample_rate_hz = 1000.0;
    config.force_guard_s = 0.002;
    let s: Vec<_> = (0..3000)
        .map(|i| {
            let (y, f) = match i {
                0..2000 => (-0.0259, 0.14),
                2000..2020 => (-0.0063, 0.23),
                _ => (-0.0002, 0.25),
            };
            at(i as f64 * 0.001, y, f)
        })
        .collect();
    let obs = observe(&s, &config).unwrap();
    assert_eq!(obs.direction, Some(Rotation::Cw), "{obs:?}");
    assert!(
        (obs.force_before_step_n.unwrap() - 0.23).abs() < 1e-9,
        "{obs:?}"
    );
    assert!(obs.anomalies.is_empty(), "{obs:?}");
}
