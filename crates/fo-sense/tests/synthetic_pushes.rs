//! Synthetic pushes of the shipped parts through a noisy sensor (paper §7.1, §8.4): direction
//! right in at least 99 % of seeded cases when the jump is at least ten times the
//! contact-location noise, the force before the step within 2 % plus the noise level, no step
//! on a flat push, and one direction for all the steps of a part with unstable edges.

mod support;

use fo_sense::{Anomaly, Observation, Rotation, observe};
use nalgebra::Vector3;
use support::config_for;
use support::synth::{
    Bench, Rng, Scenario, SensorModel, Spike, Truth, facing_clear_of_events, shipped_parts,
};

/// Parts carry 2 kg extra as in the paper's trials (§8.1), so that a 0.04 N-per-count sensor
/// sees tens of counts.
const MASS_KG: f64 = 2.2;
/// Torque noise and counts scale with force noise through this lever (m).
const TORQUE_ARM_M: f64 = 0.025;
const FORCE_COUNT_N: f64 = 0.04;

struct Case {
    truth: Truth,
    obs: Observation,
    sensor: SensorModel,
    ratio: f64,
    part: String,
}

/// The Gaussian noise that makes the smallest jump `ratio` times the contact-location noise at
/// the force before landing (quantisation is there anyway); `None` when quantisation alone
/// is already noisier than that.
fn sensor_for_ratio(
    bench: &Bench,
    sc: &Scenario,
    ratio: f64,
    rng: &mut Rng,
) -> Option<(SensorModel, f64)> {
    let mut sensor = SensorModel {
        force_count_n: FORCE_COUNT_N,
        torque_count_nm: FORCE_COUNT_N * TORQUE_ARM_M,
        force_bias_n: Vector3::new(
            rng.range(-0.03, 0.03),
            rng.range(-0.03, 0.03),
            rng.range(-0.03, 0.03),
        ),
        torque_bias_nm: Vector3::new(
            rng.range(-1e-3, 1e-3),
            rng.range(-1e-3, 1e-3),
            rng.range(-1e-3, 1e-3),
        ),
        time_jitter_s: 0.3 / sc.rate_hz,
        ..SensorModel::ideal()
    };
    // A noise-free run gives the geometry (jumps, contact location, force before landing).
    let (_, quiet) = bench.push(sc, &SensorModel::ideal(), &mut Rng::new(0));
    let min_jump = quiet
        .jumps_m
        .iter()
        .map(|j| j.abs())
        .fold(f64::INFINITY, f64::min);
    // Noise of the quantisation alone, then the Gaussian part needed on top (σ_y is linear
    // in a common noise scale s: force s, torque s·TORQUE_ARM_M).
    let q = quiet.location_noise_for(&sensor);
    let target = min_jump / ratio;
    if q > target {
        return None;
    }
    let unit = SensorModel {
        force_noise_n: 1.0,
        torque_noise_nm: TORQUE_ARM_M,
        ..SensorModel::ideal()
    };
    let per_unit = quiet.location_noise_for(&unit);
    let s = ((target * target - q * q) / (per_unit * per_unit)).sqrt();
    sensor.force_noise_n = s;
    sensor.torque_noise_nm = s * TORQUE_ARM_M;
    let achieved = min_jump / quiet.location_noise_for(&sensor);
    Some((sensor, achieved))
}

fn run_cases(rate_hz: f64, per_part: usize, ratios: (f64, f64), seed: u64) -> (Vec<Case>, usize) {
    let mut rng = Rng::new(seed);
    let mut cases = Vec::new();
    let mut skipped = 0;
    for part in shipped_parts() {
        let bench = Bench::new(&part, MASS_KG);
        for _ in 0..per_part {
            let phi0 = facing_clear_of_events(&bench.model, 5f64.to_radians(), &mut rng);
            // The part turns with its farthest vertex at 2–15 cm/s (a belt's speed), at most
            // 3 rad/s.
            let omega = (rng.range(0.02, 0.15) / bench.max_radius_m()).min(3.0);
            let sc = Scenario {
                rate_hz,
                omega_rad_s: omega,
                com_y_m: rng.range(-0.03, 0.03),
                spike: Some(Spike {
                    factor: rng.range(1.2, 2.5),
                    tau_s: rng.range(0.0015, 0.004),
                    overshoot: rng.range(0.0, 0.3),
                }),
                ..Scenario::new(phi0)
            };
            let Some((sensor, ratio)) =
                sensor_for_ratio(&bench, &sc, rng.range(ratios.0, ratios.1), &mut rng)
            else {
                skipped += 1;
                continue;
            };
            let (samples, truth) = bench.push(&sc, &sensor, &mut rng);
            let obs = observe(&samples, &config_for(&sensor, &sc)).expect("valid config");
            cases.push(Case {
                truth,
                obs,
                sensor,
                ratio,
                part: part.name().to_owned(),
            });
        }
    }
    (cases, skipped)
}

/// Jumps closer than this are one landing for the detector (its windows and settle time);
/// jumps farther apart than [`MAX_GAP_S`] are two steps; in between, either.
const MIN_GAP_S: f64 = 0.005;
const MAX_GAP_S: f64 = 0.04;

/// The truth's jumps grouped the way the observation has them: jumps closer than some gap
/// between [`MIN_GAP_S`] and [`MAX_GAP_S`] merged, as many groups as steps.
fn matching_groups(truth: &Truth, steps: usize) -> Option<Vec<support::synth::JumpGroup>> {
    (0..=35)
        .map(|k| MIN_GAP_S + (MAX_GAP_S - MIN_GAP_S) * k as f64 / 35.0)
        .map(|gap| truth.jump_groups(gap))
        .find(|g| g.len() == steps)
}

fn check_cases(cases: &[Case], skipped: usize, min_cases: usize) {
    assert!(
        cases.len() >= min_cases,
        "only {} cases ({} skipped)",
        cases.len(),
        skipped
    );
    assert!(
        skipped * 10 < cases.len(),
        "{skipped} cases too noisy from quantisation alone"
    );
    let mut wrong = Vec::new();
    for c in cases {
        assert!(c.ratio >= 10.0 - 1e-9);
        if c.obs.direction != c.truth.direction {
            wrong.push(format!("{}: truth {:?}, got {:?}", c.part, c.truth, c.obs));
        }
    }
    let right = cases.len() - wrong.len();
    eprintln!(
        "direction right in {right} of {} cases ({skipped} skipped: quantisation alone too noisy)",
        cases.len()
    );
    assert!(
        right * 100 >= cases.len() * 99,
        "direction right in {right} of {}:\n{}",
        cases.len(),
        wrong.join("\n")
    );

    // Force before the step: the ideal force at landing, within 2 % plus the noise level (three
    // standard deviations of the window mean, and the sensor's bias on f_x).
    let window = 10.0;
    let mut bad_force = Vec::new();
    let mut merged_landings = 0;
    for c in cases
        .iter()
        .filter(|c| c.obs.direction == c.truth.direction)
    {
        let want = c.truth.force_before_n.expect("a rotating push");
        // Every step in the truth direction, one per separable jump, the last the landing.
        let Some(groups) = matching_groups(&c.truth, c.obs.steps.len()) else {
            panic!(
                "{}: steps {:?} for jumps {:?} at {:?}",
                c.part, c.obs.steps, c.truth.jumps_m, c.truth.jump_times_s
            )
        };
        // An unstable facet crossed too shortly before the landing to be told apart is one
        // step for the detector, and the landing vertex was not in contact long enough to
        // measure its force (§7.1.3 asks for detectable edges): the force is then the one
        // before the crossing, or none where the detector saw the two (MergedSteps).
        let merged_last = groups.last().is_some_and(|g| g.count > 1);
        if merged_last {
            merged_landings += 1;
        }
        let said_merged = c
            .obs
            .anomalies
            .iter()
            .any(|a| matches!(a, Anomaly::MergedSteps { .. }));
        let Some(got) = c.obs.force_before_step_n else {
            if !(merged_last && said_merged) {
                bad_force.push(format!("{}: no force before the step: {:?}", c.part, c.obs));
            }
            continue;
        };
        let noise = 3.0 * c.sensor.effective_force_noise_n() / f64::sqrt(window)
            + c.sensor.force_bias_n.x.abs();
        if !merged_last && (got - want).abs() > 0.02 * want + noise {
            bad_force.push(format!(
                "{}: force before {got:.4} N, ideal {want:.4} N (noise {noise:.4}); steps {:?}, jumps {:?} at {:?}",
                c.part, c.obs.steps, c.truth.jumps_m, c.truth.jump_times_s
            ));
        }
        let after = c.obs.force_after_n.expect("steady force after the landing");
        let noise_after =
            3.0 * c.sensor.effective_force_noise_n() / 10.0 + c.sensor.force_bias_n.x.abs();
        assert!(
            (after - c.truth.force_after_n).abs() <= 0.02 * c.truth.force_after_n + noise_after,
            "{}: force after {after} vs μmg {}",
            c.part,
            c.truth.force_after_n
        );
        // No anomaly, but a jump right at contact (before the detector can measure a step).
        let early = c
            .truth
            .jump_times_s
            .first()
            .is_some_and(|&t| t < Scenario::new(0.0).approach_s + 0.02);
        for a in &c.obs.anomalies {
            assert!(
                early && matches!(a, Anomaly::JumpAtContactStart { .. }),
                "{}: {:?}",
                c.part,
                c.obs
            );
        }
        for (s, g) in c.obs.steps.iter().zip(&groups) {
            assert_eq!(Some(s.direction), c.truth.direction);
            assert!(
                s.t_s > g.first_t_s - 0.01 && s.t_s < g.last_t_s + 0.01,
                "{}: step {s:?}, jumps {g:?}",
                c.part
            );
            if g.count == 1 {
                assert!(
                    s.jump_m.signum() == g.jump_m.signum() && s.jump_m.abs() > 0.5 * g.jump_m.abs(),
                    "{}: {s:?} vs {g:?}",
                    c.part
                );
            }
        }
    }
    assert!(
        bad_force.is_empty(),
        "{} of {}:\n{}",
        bad_force.len(),
        cases.len(),
        bad_force.join("\n")
    );
    assert!(
        merged_landings * 20 < cases.len(),
        "{merged_landings} landings merged with an unstable facet"
    );
}

#[test]
fn direction_and_force_at_ten_times_the_noise_1khz() {
    let (cases, skipped) = run_cases(1000.0, 24, (10.0, 20.0), 0x5eed_0001);
    check_cases(&cases, skipped, 300);
}

#[test]
fn direction_and_force_at_ten_times_the_noise_7khz() {
    // A Net F/T sensor streams at about 7 kHz: the smoothing follows the rate.
    let (cases, skipped) = run_cases(7000.0, 4, (10.0, 20.0), 0x5eed_0007);
    check_cases(&cases, skipped, 50);
}

#[test]
fn direction_and_force_at_exactly_ten_times_the_noise() {
    // The hardest case the issue names: every smallest jump just ten times the noise.
    let (cases, skipped) = run_cases(1000.0, 16, (10.0, 10.0 + 1e-9), 0x5eed_0010);
    check_cases(&cases, skipped, 200);
}

#[test]
fn flat_push_gives_no_step() {
    let mut rng = Rng::new(11);
    let mut count = 0;
    for part in shipped_parts() {
        let bench = Bench::new(&part, MASS_KG);
        for st in bench.model.states() {
            let sc = Scenario {
                com_y_m: rng.range(-0.03, 0.03),
                ..Scenario::new(st.psi_rad)
            };
            let sensor = SensorModel {
                force_noise_n: 0.03,
                torque_noise_nm: 0.03 * TORQUE_ARM_M,
                force_count_n: FORCE_COUNT_N,
                torque_count_nm: FORCE_COUNT_N * TORQUE_ARM_M,
                time_jitter_s: 3e-4,
                ..SensorModel::ideal()
            };
            let (samples, truth) = bench.push(&sc, &sensor, &mut rng);
            assert_eq!(truth.direction, None);
            let obs = observe(&samples, &config_for(&sensor, &sc)).unwrap();
            assert!(obs.is_flat(), "{} state {}: {obs:?}", part.name(), st.id);
            assert_eq!(obs.direction, None);
            assert_eq!(obs.force_before_step_n, None);
            let after = obs.force_after_n.unwrap();
            assert!(
                (after - truth.force_after_n).abs() < 0.02 * truth.force_after_n + 0.01,
                "{after}"
            );
            count += 1;
        }
    }
    assert!(count >= 10);
}

#[test]
fn unstable_edges_give_several_steps_in_one_direction() {
    let mut rng = Rng::new(23);
    let parts: Vec<_> = shipped_parts()
        .into_iter()
        .filter(|p| !fo_geom::PushModel::new(p).unstable_edges().is_empty())
        .collect();
    assert!(
        !parts.is_empty(),
        "the parts library has a part with unstable edges"
    );
    let mut multi = 0;
    for part in parts {
        let bench = Bench::new(&part, MASS_KG);
        for _ in 0..30 {
            let phi0 = facing_clear_of_events(&bench.model, 5f64.to_radians(), &mut rng);
            let omega = (rng.range(0.02, 0.15) / bench.max_radius_m()).min(3.0);
            let sc = Scenario {
                omega_rad_s: omega,
                ..Scenario::new(phi0)
            };
            let sensor = SensorModel {
                force_noise_n: 0.02,
                torque_noise_nm: 0.02 * TORQUE_ARM_M,
                force_count_n: FORCE_COUNT_N,
                ..SensorModel::ideal()
            };
            let (samples, truth) = bench.push(&sc, &sensor, &mut rng);
            let obs = observe(&samples, &config_for(&sensor, &sc)).unwrap();
            let Some(groups) = matching_groups(&truth, obs.steps.len()) else {
                panic!("{}: {obs:?} vs {truth:?}", part.name())
            };
            assert!(
                obs.steps
                    .iter()
                    .all(|s| Some(s.direction) == truth.direction),
                "{obs:?}"
            );
            assert_eq!(obs.direction, truth.direction);
            assert!(obs.anomalies.is_empty(), "{obs:?}");
            if obs.steps.len() > 1 {
                multi += 1;
                // The last step is the stable edge: its jump lands on the centre of mass foot.
                let last = obs.final_step().unwrap();
                let want = groups.last().unwrap().jump_m;
                // Within 10 % and three standard deviations of a difference of two 5-sample
                // means of the contact location.
                let noise = 3.0 * truth.location_noise_for(&sensor) * (2.0f64 / 5.0).sqrt();
                assert!(
                    (last.jump_m - want).abs() < 0.1 * want.abs() + noise,
                    "{last:?} vs {want}"
                );
            }
        }
    }
    assert!(multi > 0, "some push crossed an unstable edge");
}

#[test]
fn jump_direction_follows_design_sign_convention() {
    // DESIGN.md: a CW landing jumps towards +y. Noise-free pushes of every shipped part from
    // just below and just above each stable angle.
    for part in shipped_parts() {
        let bench = Bench::new(&part, MASS_KG);
        for st in bench.model.states() {
            for (offset, want) in [(-3f64, Rotation::Cw), (3f64, Rotation::Ccw)] {
                let phi0 = st.psi_rad + offset.to_radians();
                if bench.model.push(phi0).map(|o| o.state) != Ok(st.id) {
                    continue; // a basin narrower than 3°
                }
                let sc = Scenario::new(phi0);
                let (samples, truth) = bench.push(&sc, &SensorModel::ideal(), &mut Rng::new(1));
                assert_eq!(truth.direction, Some(want));
                let obs = observe(&samples, &config_for(&SensorModel::ideal(), &sc)).unwrap();
                assert_eq!(
                    obs.direction,
                    Some(want),
                    "{} state {}: {obs:?}",
                    part.name(),
                    st.id
                );
                let jump = obs.final_step().unwrap().jump_m;
                assert_eq!(jump > 0.0, want == Rotation::Cw);
            }
        }
    }
}
