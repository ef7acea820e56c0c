//! Closed-loop trials (DESIGN.md "Closed-loop trials"): in the ideal cell every plan of every
//! shipped part, made with the margin the cell needs, orients every trial cleanly within the
//! plan's length (a failure or a recovery is a bug in the model, the sensing or the loop, not
//! noise); in the paper's cell direction plans fail only on the faults it injects; results do
//! not depend on the number of threads.

mod common;

use common::library;
use fo_geom::{Mechanics, Part};
use fo_plan::{Algorithm, Planner, SensorKind, SensorModel};
use fo_sim::{CellConfig, CellPreset, TrialConfig, TrialOutcome, TrialsReport, run_trials};

fn trials(
    part: &Part,
    kind: SensorKind,
    preset: CellPreset,
    n: usize,
    seed: u64,
    min_margin_rad: f64,
) -> (TrialsReport, usize) {
    let cell = CellConfig::preset(preset);
    let loaded = cell.loaded_part(part).expect("loaded part");
    let mechanics = Mechanics::new(&loaded);
    let planner = Planner::new(&mechanics, SensorModel::with_defaults(kind))
        .and_then(|p| p.with_min_margin_rad(min_margin_rad))
        .expect("planner");
    let plan = planner.plan(Algorithm::Optimal).expect("plan");
    let config = TrialConfig {
        trials: n,
        seed,
        ..TrialConfig::default()
    };
    let report = run_trials(&mechanics, &plan, &planner, &cell, &config, &|| {}).expect("trials");
    (report, plan.length)
}

/// The margin the ideal cell's plans are made with: the smallest net rotation the simulated
/// cell counts as a turn ([`fo_sim::push::NO_ROTATION_RAD`], 0.2°; below it the part "met the
/// fence flat" and no direction is read). The ideal cell turns the part exactly, so an action
/// of at least this margin starts every push after the first at least this far from every
/// endpoint of the sensor action ranges (paper §4.4), among them the actions ψ_i − ψ_j that
/// would start the push from state i flat on state j: the part always turns visibly. With no
/// margin the 32-state rough disc takes an action of ±0.01°, after which the part barely
/// turns, no step is read and the trial ends only after a re-plan.
const IDEAL_CELL_MARGIN_RAD: f64 = fo_sim::push::NO_ROTATION_RAD;

#[test]
fn ideal_cell_orients_every_part_with_every_sensor() {
    for part in library() {
        for kind in SensorKind::ALL {
            let (report, length) =
                trials(&part, kind, CellPreset::Ideal, 50, 7, IDEAL_CELL_MARGIN_RAD);
            for run in &report.runs {
                assert!(
                    run.outcome == TrialOutcome::Success && run.pushes.len() <= length,
                    "{} {kind} trial {} from {:.2}°: {:?}",
                    part.name(),
                    run.trial,
                    run.initial_facing_deg,
                    run
                );
            }
        }
    }
}

/// The paper's cell injects faults on purpose: one pick in a hundred fails and one push in a
/// hundred has a conveyor jerk, so with about 2.6 pushes per trial some 3 % of trials fail
/// whatever the plan (σ ≈ 1.2 % over 200 trials). What must hold: every trial that met no
/// injected fault orients the part, and at least 90 % of all trials do.
#[test]
fn paper_cell_direction_plans_fail_only_on_injected_faults() {
    let parts = library();
    let mut ok = 0;
    let mut total = 0;
    for name in ["l-bracket", "t-bar", "triangle-right-30x40", "trapezoid"] {
        let part = parts.iter().find(|p| p.name() == name).expect("part");
        let (report, _) = trials(part, SensorKind::Direction, CellPreset::Paper, 50, 11, 0.0);
        for run in &report.runs {
            let oriented = matches!(run.outcome, TrialOutcome::Success | TrialOutcome::Recovered);
            let fault =
                run.outcome == TrialOutcome::PickFailed || run.pushes.iter().any(|p| p.jerked);
            assert!(oriented || fault, "{name} trial {}: {run:?}", run.trial);
            ok += usize::from(oriented);
        }
        total += report.runs.len();
    }
    assert_eq!(total, 200);
    assert!(ok * 100 >= 90 * total, "{ok} of {total}");
}

/// With retries, a failed pick is made again (the part still lies where it was) and a push
/// whose reading the cell cannot trust is followed by a re-plan from every state it can have
/// led to: no trial ends on an injected fault, and those that met one still end in the state
/// the plan says. Force plans of the four parts whose forces shorten a plan.
#[test]
fn paper_cell_trials_carry_on_after_failed_picks_and_untrusted_readings() {
    use fo_sim::FailureCause;
    let parts = library();
    let (mut picks, mut unread, mut oriented, mut total) = (0, 0, 0, 0);
    for name in ["hammer", "bracket-offset", "wedge-chamfered", "trapezoid"] {
        let part = parts.iter().find(|p| p.name() == name).expect("part");
        let cell = CellConfig::preset(CellPreset::Paper);
        let loaded = cell.loaded_part(part).expect("loaded part");
        let mechanics = Mechanics::new(&loaded);
        let planner = Planner::new(&mechanics, SensorModel::with_defaults(SensorKind::Force))
            .expect("planner");
        let plan = planner.plan(Algorithm::Optimal).expect("plan");
        let config = TrialConfig {
            trials: 150,
            seed: 1,
            retries: 3,
            ..TrialConfig::default()
        };
        let report =
            run_trials(&mechanics, &plan, &planner, &cell, &config, &|| {}).expect("trials");
        for run in &report.runs {
            let what = format!("{name} trial {}: {run:?}", run.trial);
            assert!(
                !matches!(
                    run.outcome,
                    TrialOutcome::PickFailed | TrialOutcome::SensingAnomaly { .. }
                ),
                "{what}"
            );
            for (k, push) in run.pushes.iter().enumerate() {
                match push.failure {
                    Some(FailureCause::PickFailed) => {
                        picks += 1;
                        assert!(
                            push.reading.is_none() && push.true_state.is_none(),
                            "{what}"
                        );
                        let again = run.pushes.get(k + 1).expect(&what);
                        assert_eq!(again.rotate_ccw_deg, push.rotate_ccw_deg, "{what}");
                    }
                    Some(FailureCause::SensingAnomaly) => {
                        unread += 1;
                        assert!(
                            push.reading.is_none() && push.true_state.is_some(),
                            "{what}"
                        );
                        assert!(push.replanned, "{what}");
                    }
                    // The failure that ended a trial (a part that did not settle).
                    Some(_) if k + 1 == run.pushes.len() && run.outcome.cause().is_some() => {}
                    Some(other) => panic!("{what}: carried on after {other:?}"),
                    None => {}
                }
            }
            let carried_on =
                run.pushes.iter().any(|p| p.failure.is_some()) && run.outcome.cause().is_none();
            if carried_on && run.outcome.cause().is_none() {
                assert_eq!(run.outcome, TrialOutcome::Recovered, "{what}");
            }
            oriented += usize::from(run.outcome.cause().is_none());
            total += 1;
        }
    }
    assert!(
        picks > 0 && unread > 0,
        "{picks} picks, {unread} unread pushes"
    );
    assert!(oriented * 100 >= 99 * total, "{oriented} of {total}");
}

/// The cell pushes the L-bracket with its centre of mass 2 mm off the file's, where a short
/// edge becomes stable: the plan made for the file's centre of mass ends some trials on a
/// state it does not know, the plan made for the ±2 mm square orients every trial (failed
/// picks and untrusted readings carried on after).
#[test]
fn a_plan_for_a_centre_of_mass_range_orients_a_part_whose_centre_of_mass_is_off() {
    use fo_plan::Uncertainty;
    let parts = library();
    let part = parts
        .iter()
        .find(|p| p.name() == "l-bracket")
        .expect("part");
    let cell = CellConfig {
        center_of_mass_offset_mm: [0.0, -2.0],
        ..CellConfig::preset(CellPreset::Paper)
    };
    let loaded = cell.loaded_part(part).expect("loaded part");
    let mechanics = Mechanics::new(&loaded);
    let config = TrialConfig {
        trials: 200,
        seed: 1,
        retries: 3,
        ..TrialConfig::default()
    };
    let run = |planner: &Planner| {
        let plan = planner.plan(Algorithm::Optimal).expect("plan");
        run_trials(&mechanics, &plan, planner, &cell, &config, &|| {}).expect("trials")
    };
    let nominal = Planner::new(&mechanics, SensorModel::Force { tolerance: 0.2 }).expect("planner");
    let wrong = |r: &TrialsReport| {
        r.runs
            .iter()
            .filter(|t| t.outcome == TrialOutcome::WrongFinalState)
            .count()
    };
    assert!(wrong(&run(&nominal)) > 0);
    let uncertainty = Uncertainty {
        friction: Some([0.30, 0.44]),
        center_of_mass_mm: 2.0,
        force_noise_n: 0.02,
        ..Uncertainty::default()
    };
    let (robust, _) = uncertainty
        .planner(&mechanics, SensorModel::Force { tolerance: 0.2 }, "u")
        .expect("planner");
    let report = run(&robust);
    for r in &report.runs {
        // The plan's states are the edges the moved part lies on.
        assert!(r.outcome.cause().is_none(), "trial {}: {r:?}", r.trial);
    }
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let parts = library();
    let part = parts.iter().find(|p| p.name() == "hammer").expect("hammer");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let mut report =
            pool.install(|| trials(part, SensorKind::Force, CellPreset::Paper, 8, 3, 0.0).0);
        report.wall_time_s = 0.0;
        report
    };
    assert_eq!(run(1), run(2));
}
