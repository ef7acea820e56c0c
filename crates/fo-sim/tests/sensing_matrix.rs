//! The step detector against simulated pushes at every sensor rate and belt speed it must
//! handle (100 Hz – 7 kHz, 2 – 50 mm/s), noiseless and with the matched sensor's noise: the
//! shipped parts and random convex parts with up to 12 stable states. One physics run per push
//! and belt speed; each sensor's stream is taken from its noise-free wrench record
//! ([`fo_sim::sensor::resample`]).
//!
//! Where the paper's rule 1 holds (§7.1.4: the landing edge is at least ten times the contact
//! uncertainty), the sensed direction must be the true one and the force before the step within
//! 2 % (plus the noise of its window) of the true force just before landing, or the observation
//! must say it cannot tell (an anomaly a cell rejects the reading for); elsewhere it is
//! measured and listed.

mod common;

use std::f64::consts::TAU;

use common::library;
use fo_geom::{Mechanics, Part, PartSpec};
use fo_sense::sensitivity::{EdgeLoad, SensorCheck};
use fo_sense::{Anomaly, FtSensor, Observation, SenseConfig, observe};
use fo_sim::check::DEFAULT_MARGIN_RAD;
use fo_sim::push::matched_sensor;
use fo_sim::sensor::resample;
use fo_sim::{PushReport, Pusher, SimConfig, check_angles};
use nalgebra::Point2;
use rayon::prelude::*;

const RATES_HZ: [f64; 5] = [100.0, 200.0, 500.0, 1000.0, 7000.0];
const SPEEDS_M_S: [f64; 3] = [0.002, 0.015, 0.05];

/// One simulated push: its report and the sensors it is read with.
struct Generated {
    part: String,
    speed_m_s: f64,
    report: PushReport,
    mechanics: Mechanics,
}

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A random convex part: 5–12 vertices on a jittered circle of radius 15–35 mm (radii ±35 %),
/// its centre of mass moved off the centroid by up to 15 % of the radius; kept when it has at
/// most 12 stable states and every stable edge is at least 4 mm long.
fn random_part(seed: u64) -> Option<Part> {
    let mut rng = Rng(seed);
    let n = 5 + (rng.next() * 8.0) as usize;
    let r0 = rng.range(0.015, 0.035);
    let outline: Vec<Point2<f64>> = (0..n)
        .map(|i| {
            let a = (i as f64 + rng.range(-0.3, 0.3)) * TAU / n as f64;
            let r = r0 * rng.range(0.65, 1.35);
            Point2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    let base = Part::new(PartSpec {
        name: format!("random-{seed}"),
        outline_m: outline.clone(),
        center_of_mass_m: None,
        mass_kg: rng.range(0.05, 0.4),
        friction: rng.range(0.25, 0.5),
    })
    .ok()?;
    let c = base.centroid();
    let com = Point2::new(
        c.x + rng.range(-0.15, 0.15) * r0,
        c.y + rng.range(-0.15, 0.15) * r0,
    );
    let mut spec = base.to_spec();
    spec.outline_m = base.hull().to_vec();
    spec.center_of_mass_m = Some(com);
    let part = Part::new(spec).ok()?;
    let m = Mechanics::new(&part);
    let states = m.push_model().states();
    (states.len() >= 2 && states.len() <= 12 && states.iter().all(|s| s.edge_length_m() >= 0.004))
        .then_some(part)
}

fn random_parts(count: usize) -> Vec<Part> {
    (1..)
        .filter_map(random_part)
        .take(count)
        .collect::<Vec<_>>()
}

/// Pushes of `part` from `angles` facing angles at each belt speed.
fn generate(part: &Part, angles: usize, speeds: &[f64]) -> Vec<Generated> {
    let mechanics = Mechanics::new(part);
    let phis = check_angles(mechanics.push_model(), angles, DEFAULT_MARGIN_RAD);
    let jobs: Vec<(f64, f64)> = speeds
        .iter()
        .flat_map(|&v| phis.iter().map(move |&p| (v, p)))
        .collect();
    jobs.par_iter()
        .filter_map(|&(speed, phi)| {
            // A slow belt needs the time: the part rides up to its extent at that speed.
            let config = SimConfig {
                max_time_s: 120.0,
                ..SimConfig::default()
            }
            .belt_speed_m_s(speed);
            let pusher = Pusher::new(&mechanics, &config).ok()?;
            let report = pusher.push(phi).ok()?;
            Some(Generated {
                part: part.name().to_owned(),
                speed_m_s: speed,
                report,
                mechanics: mechanics.clone(),
            })
        })
        .collect()
}

/// The sensor a case is read with: ideal (noiseless, unquantised) or the part's matched sensor.
fn sensor(g: &Generated, rate_hz: f64, noisy: bool) -> FtSensor {
    let placement = fo_sim::fine_sensor();
    let s = if noisy {
        matched_sensor(&g.mechanics, &placement).expect("matched sensor")
    } else {
        FtSensor::ideal().with_fence_sensor_x_m(placement.fence_sensor_x_m)
    };
    s.with_sample_rate_hz(rate_hz)
}

/// Whether rule 1 holds for the landing of this push (§7.1.4): the edge at least ten times the
/// contact uncertainty δy (eq. 6 at the ideal force), and so the landing's own jump (from the
/// contact vertex to the centre of mass's foot, about half the edge) at least five times δy.
fn rule_one_holds(g: &Generated, sensor: &FtSensor) -> bool {
    let r = &g.report;
    let Some(d) = r.direction_true else {
        return true;
    };
    let model = g.mechanics.push_model();
    let state = &model.states()[r.final_state];
    let force = g
        .mechanics
        .ideal_forces()
        .ok()
        .and_then(|f| f.get(r.final_state).map(|x| x.for_direction(d)))
        .unwrap_or(0.0);
    let jump = state.landing_jump_m(d, model.center_of_mass());
    let check = SensorCheck {
        sensor: sensor.clone(),
        rules: Default::default(),
    };
    check
        .edge(&EdgeLoad {
            edge_length_m: state.edge_length_m().min(2.0 * jump),
            force_n: force,
            contact_y_m: 0.5 * state.edge_length_m() + 0.01,
        })
        .map(|c| c.edge_ok)
        .unwrap_or(false)
}

/// How one reading came out.
#[derive(Debug, Clone, PartialEq)]
enum Verdict {
    /// Direction right, force before within tolerance (or none to read).
    Right,
    /// Not right, but the observation says so: no direction with an anomaly that makes a cell
    /// reject the reading, or no force before with `NoForceBeforeStep`, `MergedSteps`,
    /// `UnsteadyForce` or `LowConfidence`, or a force out of tolerance with `LowConfidence`.
    Declared(String),
    /// Silently wrong: a wrong direction, a missed step without an anomaly, or a force out of
    /// tolerance.
    Wrong(String),
}

fn verdict(g: &Generated, rate_hz: f64, noisy: bool) -> Verdict {
    let sensor = sensor(g, rate_hz, noisy);
    let origin = Point2::new(-sensor.fence_sensor_x_m, 0.0);
    let samples = resample(&g.report.true_wrench, 0.001, &sensor, origin, 17);
    let config = SenseConfig::for_part(sensor.clone(), g.mechanics.push_model());
    let obs: Observation = observe(&samples, &config).expect("observe");
    let r = &g.report;
    let want = r.direction_true;
    let label = format!(
        "{} {:.1}° {:.0} mm/s {} Hz {}: true {:?} → state {} (edge {:.1} mm, rule 1 {})",
        g.part,
        r.facing_rad.to_degrees(),
        g.speed_m_s * 1e3,
        rate_hz,
        if noisy { "noisy" } else { "clean" },
        want,
        r.final_state,
        g.mechanics.push_model().states()[r.final_state].edge_length_m() * 1e3,
        rule_one_holds(g, &sensor),
    );
    let untrusted = obs.anomalies.iter().any(|a| {
        matches!(
            a,
            Anomaly::StepsInBothDirections { .. }
                | Anomaly::LowConfidence { .. }
                | Anomaly::JumpAtContactStart { .. }
                | Anomaly::EndedDuringStep { .. }
                | Anomaly::ContactLost { .. }
                | Anomaly::NoContact
        )
    });
    if obs.direction != want {
        let what = format!(
            "{label}: sensed {:?}, steps {:?}, anomalies {:?}",
            obs.direction,
            obs.steps
                .iter()
                .map(|s| (s.t_s, s.jump_m * 1e3))
                .collect::<Vec<_>>(),
            obs.anomalies
        );
        return if obs.direction.is_none() && untrusted {
            Verdict::Declared(what)
        } else {
            Verdict::Wrong(what)
        };
    }
    if let (Some(_), Some(truth)) = (want, r.force_before_step_n) {
        let Some(got) = obs.force_before_step_n else {
            let said = obs.anomalies.iter().any(|a| {
                matches!(
                    a,
                    Anomaly::NoForceBeforeStep { .. }
                        | Anomaly::MergedSteps { .. }
                        | Anomaly::UnsteadyForce { .. }
                        | Anomaly::LowConfidence { .. }
                )
            });
            let what = format!("{label}: no force before the step");
            return if said {
                Verdict::Declared(what)
            } else {
                Verdict::Wrong(what)
            };
        };
        let sigma = sensor.force_sigma_n();
        let tol = 0.02 * truth + 4.0 * sigma;
        if (got - truth).abs() > tol {
            let what = format!(
                "{label}: force before {got:.4} N vs true {truth:.4} N (tolerance {tol:.4})"
            );
            let doubted = obs
                .anomalies
                .iter()
                .any(|a| matches!(a, Anomaly::LowConfidence { .. }));
            return if doubted {
                Verdict::Declared(what)
            } else {
                Verdict::Wrong(what)
            };
        }
    }
    Verdict::Right
}

/// Every reading of every push at every rate, clean and noisy: (readings, declared, wrong).
fn run_matrix(gens: &[Generated], rates: &[f64]) -> (usize, Vec<String>, Vec<String>) {
    let jobs: Vec<(usize, f64, bool)> = (0..gens.len())
        .flat_map(|i| {
            rates
                .iter()
                .flat_map(move |&r| [false, true].map(move |n| (i, r, n)))
        })
        .collect();
    let verdicts: Vec<Verdict> = jobs
        .par_iter()
        .map(|&(i, r, n)| verdict(&gens[i], r, n))
        .collect();
    let mut declared = Vec::new();
    let mut wrong = Vec::new();
    for v in verdicts {
        match v {
            Verdict::Right => {}
            Verdict::Declared(s) => declared.push(s),
            Verdict::Wrong(s) => wrong.push(s),
        }
    }
    (jobs.len(), declared, wrong)
}

/// The belt speed (mm/s) and sensor rate (Hz) of a reading's label.
fn speed_rate(what: &str) -> Option<(u32, u32)> {
    let (_, rest) = what.split_once("° ")?;
    let mut it = rest.split_whitespace();
    let speed = it.next()?.parse().ok()?;
    it.next()?;
    let rate = it.next()?.parse().ok()?;
    Some((speed, rate))
}

/// Prints declared / wrong direction / wrong force per belt speed and rate, as the README's
/// table.
fn print_table(declared: &[String], wrong: &[String], speeds_mm_s: &[u32], rates_hz: &[u32]) {
    let count = |list: &[String], speed: u32, rate: u32, force: Option<bool>| {
        list.iter()
            .filter(|w| speed_rate(w) == Some((speed, rate)))
            .filter(|w| force.is_none_or(|f| w.contains("force before") == f))
            .count()
    };
    eprintln!(
        "| belt | {} |",
        rates_hz
            .iter()
            .map(|r| format!("{r} Hz"))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    for &v in speeds_mm_s {
        let cells: Vec<String> = rates_hz
            .iter()
            .map(|&r| {
                format!(
                    "{} / {} / {}",
                    count(declared, v, r, None),
                    count(wrong, v, r, Some(false)),
                    count(wrong, v, r, Some(true))
                )
            })
            .collect();
        eprintln!("| {v} mm/s | {} |", cells.join(" | "));
    }
}

/// Where the detector must be right (or say it cannot tell): wherever rule 1 holds, every
/// direction and every force, at every rate and belt speed.
fn must_be_right(what: &str) -> bool {
    !what.contains("rule 1 false")
}

/// The whole matrix: every shipped part and 12 random parts (5–12 vertices, radii ±35 %, centre
/// of mass off the centroid), 16 facing angles each, belts at 2, 15 and 50 mm/s, sensors at
/// 100, 200, 500, 1000 and 7000 Hz, noiseless and with the part's matched sensor noise.
#[test]
fn every_rate_and_belt_speed() {
    let mut parts = library();
    parts.extend(random_parts(12));
    let gens: Vec<Generated> = parts
        .iter()
        .flat_map(|p| generate(p, 16, &SPEEDS_M_S))
        .collect();
    // Pushes that did not settle in the time limit are left out; there must be few.
    let expected = parts.len() * 16 * SPEEDS_M_S.len();
    assert!(
        gens.len() * 100 >= expected * 95,
        "only {} of {expected} pushes simulated",
        gens.len()
    );
    let (total, declared, wrong) = run_matrix(&gens, &RATES_HZ);
    for f in &declared {
        eprintln!("declared: {f}");
    }
    print_table(
        &declared,
        &wrong,
        &[2, 15, 50],
        &[100, 200, 500, 1000, 7000],
    );
    let (required, measured): (Vec<&String>, Vec<&String>) =
        wrong.iter().partition(|w| must_be_right(w));
    for f in &measured {
        eprintln!("wrong where rule 1 fails: {f}");
    }
    eprintln!(
        "{} pushes, {total} readings: {} declared, {} wrong where rule 1 fails, {} wrong where it holds",
        gens.len(),
        declared.len(),
        measured.len(),
        required.len()
    );
    assert_none(&required);
}

/// Belt speeds and sensor rates the matrix does not hold (1 and 30 mm/s, 150 Hz and 3 kHz), on
/// shipped parts the detector was not tuned on, 8 facing angles each: right or declared
/// wherever rule 1 holds, forces included. (At 1 mm/s the simulated contact chatters between
/// two configurations every physics step; at 150 Hz, whose period is no whole number of
/// steps, the samples show it as a three-sample pattern.)
#[test]
fn other_belt_speeds_and_rates() {
    let parts: Vec<Part> = library()
        .into_iter()
        .filter(|p| ["l-bracket", "hammer", "t-bar"].contains(&p.name()))
        .collect();
    assert_eq!(parts.len(), 3, "the parts are shipped");
    let gens: Vec<Generated> = parts
        .iter()
        .flat_map(|p| generate(p, 8, &[0.001, 0.03]))
        .collect();
    assert!(gens.len() * 100 >= parts.len() * 8 * 2 * 95);
    read_all_right(&gens, &[150.0, 3000.0], &[1, 30]);
}

/// Parts, belt speeds and rates none of the detector's constants were set on: random parts
/// 13–20 of the generator, belts at 5 and 25 mm/s, sensors at 120 Hz, 250 Hz and 2 kHz, 8
/// facing angles each: right or declared wherever rule 1 holds.
#[test]
fn parts_speeds_and_rates_never_tuned_on() {
    let parts: Vec<Part> = random_parts(20).into_iter().skip(12).collect();
    let gens: Vec<Generated> = parts
        .iter()
        .flat_map(|p| generate(p, 8, &[0.005, 0.025]))
        .collect();
    assert!(gens.len() * 100 >= parts.len() * 8 * 2 * 95);
    read_all_right(&gens, &[120.0, 250.0, 2000.0], &[5, 25]);
}

/// Reads `gens` at `rates_hz`, prints every declared and wrong reading and the table (belts
/// `speeds_mm_s`), and requires every reading right or declared where rule 1 holds.
fn read_all_right(gens: &[Generated], rates_hz: &[f64], speeds_mm_s: &[u32]) {
    let (total, declared, wrong) = run_matrix(gens, rates_hz);
    for f in declared.iter().chain(&wrong) {
        eprintln!("{f}");
    }
    let rates: Vec<u32> = rates_hz.iter().map(|&r| r as u32).collect();
    print_table(&declared, &wrong, speeds_mm_s, &rates);
    eprintln!(
        "{} pushes, {total} readings: {} declared, {} wrong",
        gens.len(),
        declared.len(),
        wrong.len()
    );
    let required: Vec<&String> = wrong.iter().filter(|w| must_be_right(w)).collect();
    assert_none(&required);
}

/// Fails listing `wrong`, unless it is empty.
fn assert_none(wrong: &[&String]) {
    assert!(
        wrong.is_empty(),
        "{}",
        wrong
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}
