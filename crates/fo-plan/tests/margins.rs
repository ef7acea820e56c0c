//! Plans with a minimum margin (`Planner::with_min_margin_rad`): the rectangle, whose overlap
//! ranges are known in closed form (paper §4.4–4.5), where an action appears or vanishes as the
//! margin crosses its range's half-width; every shipped part with every sensor model and
//! several margins, each plan's actions at least the margin, replayed in the push model with
//! and without a rotation error just below it, lengths non-decreasing in the margin; and the
//! typed errors.

mod common;

use std::f64::consts::FRAC_PI_4;

use common::{library, part_mm};
use fo_geom::{GeomError, Mechanics, Part};
use fo_plan::{
    Algorithm, Cell, Executor, ModelCell, Node, Plan, PlanError, Planner, PushCommand, Reading,
    RunConfig, RunOutcome, SensorKind, SensorModel, StateSet, VerifyConfig, run_plan, verify,
};

fn planner(part: &Part, kind: SensorKind, margin_rad: f64) -> Planner {
    Planner::new(&Mechanics::new(part), SensorModel::with_defaults(kind))
        .and_then(|p| p.with_min_margin_rad(margin_rad))
        .unwrap_or_else(|e| panic!("{} {kind}: {e}", part.name()))
}

/// The margins of every push node below and including `node`, the first push from unknown
/// orientation left out when `skip_root`.
fn margins_deg(node: &Node, skip_root: bool, out: &mut Vec<f64>) {
    if let Node::Push(p) = node {
        if !skip_root {
            out.push(p.action.margin_deg);
        }
        for b in &p.branches {
            margins_deg(&b.node, false, out);
        }
    }
}

/// A rectangle a × b (mm) with its centre of mass at its centre: r(φ) = (a/2)|cos φ| +
/// (b/2)|sin φ| has its minima at the edge normals ψ = 0°, 90°, 180°, 270° and its maxima at
/// the diagonals, ±φ* and 180° ± φ* with φ* = atan(b/a). From state i an action θ starts the
/// push at ψ_i − θ, so the endpoints of the sensor action ranges of all states are
/// 90°k − {0, ±φ*} (paper §4.4): the overlap ranges of the four states are (90°k, 90°k + φ*)
/// and (90°k + 90° − φ*, 90°k + 90°), margin φ*/2, and (90°k + φ*, 90°k + 90° − φ*), margin
/// 45° − φ*. Across the first kind every state lands on itself (CW) or on its neighbour (CCW):
/// no progress. Across the second, state i lands on the state of the odd class next to it
/// (i = 0 → 3 CCW, 1 → 1 CW, 2 → 1 CCW, 3 → 3 CW for k = 0): one push orients the
/// rectangle to symmetry, whichever way it turned.
fn rectangle(a_mm: f64, b_mm: f64) -> (Part, f64, f64) {
    let part = part_mm(
        "rectangle",
        &[[0.0, 0.0], [a_mm, 0.0], [a_mm, b_mm], [0.0, b_mm]],
        None,
    )
    .expect("a rectangle");
    let diagonal = (b_mm / a_mm).atan();
    (part, 0.5 * diagonal, FRAC_PI_4 - diagonal)
}

/// The representative actions of all four states: their margins are the two closed-form
/// half-widths, and an action is there exactly while the minimum margin is below its own.
#[test]
fn rectangle_actions_come_and_go_at_their_closed_form_half_widths() {
    for (a, b) in [(40.0, 20.0), (60.0, 15.0), (30.0, 24.0)] {
        let (part, flat, useful) = rectangle(a, b);
        let margins_at = |m: f64| {
            let p = planner(&part, SensorKind::Direction, m);
            let mut actions = Vec::new();
            p.representative_actions(p.all_states(), &mut actions);
            let mut margins: Vec<f64> = actions.iter().map(|x| x.margin_rad).collect();
            margins.sort_by(f64::total_cmp);
            margins.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
            margins
        };
        let both = margins_at(0.0);
        assert_eq!(both.len(), 2, "{a}×{b}: {both:?}");
        let (lo, hi) = (flat.min(useful), flat.max(useful));
        assert!((both[0] - lo).abs() < 1e-9 && (both[1] - hi).abs() < 1e-9);
        let eps = 1e-7;
        assert_eq!(margins_at(lo - eps).len(), 2, "{a}×{b}");
        let above_lo = margins_at(lo + eps);
        assert!(above_lo.len() == 1 && (above_lo[0] - hi).abs() < 1e-9);
        assert_eq!(margins_at(hi - eps).len(), 1, "{a}×{b}");
        assert!(margins_at(hi + eps).is_empty(), "{a}×{b}");
    }
}

/// Plans of the rectangle: two pushes (the second across a range of margin 45° − φ*) for
/// every minimum margin below that, with every planner and every model that needs the
/// second push; just above it no plan, a typed error with the four states and the margin. The
/// diameter sensor tells the rectangle's two widths apart in its first push, which needs no
/// margin, so any margin leaves that plan alone.
#[test]
fn rectangle_plans_hold_up_to_their_useful_half_width() {
    let eps = 1e-7;
    for (a, b) in [(40.0, 20.0), (60.0, 15.0), (30.0, 24.0)] {
        let (part, flat, useful) = rectangle(a, b);
        for kind in [SensorKind::None, SensorKind::Direction, SensorKind::Force] {
            for algorithm in [Algorithm::Optimal, Algorithm::Greedy] {
                // (Past φ*/2 only the useful ranges are left, where φ*/2 is below 45° − φ*.)
                let below = [0.0, 0.5 * useful, flat + eps, useful - eps];
                for m in below.into_iter().filter(|&m| m < useful) {
                    let plan = planner(&part, kind, m)
                        .plan(algorithm)
                        .unwrap_or_else(|e| panic!("{a}×{b} {kind} {algorithm} at {m}: {e}"));
                    assert_eq!(plan.length, 2, "{a}×{b} {kind} {algorithm} at {m}");
                    assert!(
                        (plan.smallest_margin_deg - useful.to_degrees()).abs() < 1e-7,
                        "{a}×{b} {kind} {algorithm} at {m}: {}",
                        plan.smallest_margin_deg
                    );
                    assert!((plan.min_margin_deg - m.to_degrees()).abs() <= 1e-9);
                }
                let m = useful + eps;
                match planner(&part, kind, m).plan(algorithm) {
                    Err(PlanError::NoPlanWithinMargin {
                        states,
                        min_margin_rad,
                        ..
                    }) => {
                        assert_eq!(states, StateSet::all(4), "{a}×{b} {kind} {algorithm}");
                        assert_eq!(min_margin_rad, m);
                    }
                    other => panic!("{a}×{b} {kind} {algorithm} at {m}: {other:?}"),
                }
            }
        }
        let wide = planner(&part, SensorKind::Diameter, 80f64.to_radians())
            .plan(Algorithm::Optimal)
            .expect("a diameter plan");
        assert_eq!(wide.length, 1, "{a}×{b}");
        assert_eq!(wide.smallest_margin_deg, fo_plan::FIRST_PUSH_MARGIN_DEG);
    }
}

/// A cell that follows the push model but turns the part by `error_deg` more than it is told
/// at every push after the first: a manipulator with that rotation error.
struct Erring<'a> {
    model: ModelCell<'a>,
    error_deg: f64,
}

impl Cell for Erring<'_> {
    type Failure = GeomError;

    fn push(&mut self, command: &PushCommand) -> Result<Reading, GeomError> {
        let mut command = command.clone();
        if self.model.state().is_some() {
            command.rotate_ccw_deg += self.error_deg;
        }
        self.model.push(&command)
    }
}

/// Runs `plan` from `starts` facing angles spread over the circle (clear of basin
/// boundaries) with a manipulator erring by `error_deg`, without re-planning; the failures.
fn erring_runs(plan: &Plan, planner: &Planner, error_deg: f64, starts: usize) -> Vec<String> {
    let model = planner.push_model();
    let start = Executor::new(plan.clone()).expect("an executor");
    let mut failures = Vec::new();
    for k in 0..starts {
        let facing = std::f64::consts::TAU * (k as f64 + 0.37) / starts as f64;
        let clear = model.states().iter().all(|s| {
            [s.basin.lo_rad, s.basin.hi_rad]
                .iter()
                .all(|&b| fo_geom::angle::circular_distance(facing, b) > 1e-6)
        });
        if !clear {
            continue;
        }
        let mut cell = Erring {
            model: ModelCell::new(planner, facing),
            error_deg,
        };
        let run = run_plan(&mut start.clone(), &mut cell, None, &RunConfig::default());
        let ok = match &run.outcome {
            RunOutcome::Done { states, recovered } => {
                !recovered
                    && cell.model.state().is_some_and(|s| states.contains(&s))
                    && run.pushes.len() <= plan.length
            }
            _ => false,
        };
        if !ok {
            failures.push(format!(
                "from {:.3}°: {:?} after {} pushes",
                facing.to_degrees(),
                run.outcome,
                run.pushes.len()
            ));
        }
    }
    failures
}

/// Every shipped part, every sensor model, several margins: every action of every plan
/// (optimal and greedy) has at least the margin; the plan states it and its smallest margin;
/// it replays in the push model from every start; it orients the part from every start when
/// the manipulator errs by 98 % of the margin either way; the optimal length never falls as
/// the margin grows, and once no plan holds the margin none holds a larger one.
#[test]
fn every_library_plan_keeps_its_margin() {
    let asked_deg = [0.0, 0.05, 0.2, 0.5, 1.0, 3.0];
    let mut planned = 0;
    let mut refused = 0;
    for part in library() {
        for kind in SensorKind::ALL {
            let mut last: Option<Option<usize>> = None;
            for &m_deg in &asked_deg {
                let p = planner(&part, kind, f64::to_radians(m_deg));
                let name = format!("{} {kind} at {m_deg}°", part.name());
                let mut lengths = Vec::new();
                for algorithm in [Algorithm::Optimal, Algorithm::Greedy] {
                    let plan = match p.plan(algorithm) {
                        Ok(plan) => plan,
                        Err(PlanError::NoPlanWithinMargin {
                            states,
                            min_margin_rad,
                            ..
                        }) => {
                            assert!(m_deg > 0.0, "{name}: the paper's planner always plans");
                            assert_eq!(min_margin_rad, f64::to_radians(m_deg), "{name}");
                            assert!(!states.is_empty() && !p.is_goal(states), "{name}");
                            refused += 1;
                            lengths.push(None);
                            continue;
                        }
                        Err(e) => panic!("{name} {algorithm}: {e}"),
                    };
                    planned += 1;
                    let mut margins = Vec::new();
                    margins_deg(&plan.root, true, &mut margins);
                    // Margins in radians against the radians asked (the plan states its minimum
                    // to nine decimals of a degree).
                    let m_rad = f64::to_radians(m_deg);
                    assert!(
                        margins
                            .iter()
                            .all(|&x| x.to_radians() >= m_rad * (1.0 - 1e-12)),
                        "{name} {algorithm}: {margins:?}"
                    );
                    assert_eq!(plan.min_margin_deg, m_deg, "{name}");
                    let smallest = margins
                        .iter()
                        .copied()
                        .fold(fo_plan::FIRST_PUSH_MARGIN_DEG, f64::min);
                    assert_eq!(plan.smallest_margin_deg, smallest, "{name} {algorithm}");
                    let report = verify(&plan, &p, &VerifyConfig { samples: 180 })
                        .unwrap_or_else(|e| panic!("{name} {algorithm}: {e}"));
                    assert!(
                        report.ok() && report.max_pushes <= plan.length,
                        "{name} {algorithm}: {:?}",
                        &report.failures[..report.failures.len().min(3)]
                    );
                    if m_deg > 0.0 {
                        for error in [0.98 * m_deg, -0.98 * m_deg] {
                            let failures = erring_runs(&plan, &p, error, 60);
                            assert!(
                                failures.is_empty(),
                                "{name} {algorithm}, rotation error {error}°: {:?}",
                                &failures[..failures.len().min(3)]
                            );
                        }
                    }
                    lengths.push(Some(plan.length));
                }
                let optimal = lengths[0];
                // Greedy plans exactly when the optimal planner does (both are complete over
                // the same actions), and is never shorter.
                assert_eq!(optimal.is_some(), lengths[1].is_some(), "{name}");
                assert!(optimal <= lengths[1] || lengths[1].is_none(), "{name}");
                if let Some(before) = last {
                    // None (no plan) stands for an infinite length here.
                    let longer = match (before, optimal) {
                        (Some(b), Some(l)) => l >= b,
                        (_, None) => true,
                        (None, Some(_)) => false,
                    };
                    assert!(longer, "{name}: {before:?} then {optimal:?}");
                }
                last = Some(optimal);
            }
        }
    }
    assert!(
        planned > 500 && refused > 10,
        "{planned} plans, {refused} refused"
    );
}

/// The paper's plan of the 32-state rough disc with direction readings takes an action of
/// margin ±0.01°: a manipulator erring by 0.05° makes some runs fail. The plan with a minimum
/// margin of 0.05° orients every run with an error just below it.
#[test]
fn rough_disc_40_needs_its_margin() {
    let parts = library();
    let disc = parts
        .iter()
        .find(|p| p.name() == "rough-disc-40")
        .expect("rough-disc-40");
    let paper = planner(disc, SensorKind::Direction, 0.0);
    let plan = paper.plan(Algorithm::Optimal).expect("a plan");
    assert!(
        plan.smallest_margin_deg < 0.05,
        "{}",
        plan.smallest_margin_deg
    );
    let errors: usize = [0.05, -0.05]
        .iter()
        .map(|&e| erring_runs(&plan, &paper, e, 720).len())
        .sum();
    assert!(errors > 0, "the paper's plan survives a 0.05° error");
    let careful = planner(disc, SensorKind::Direction, 0.05f64.to_radians());
    let plan = careful.plan(Algorithm::Optimal).expect("a plan");
    assert!(plan.smallest_margin_deg >= 0.05);
    for e in [0.049, -0.049] {
        let failures = erring_runs(&plan, &careful, e, 720);
        assert!(
            failures.is_empty(),
            "{e}°: {:?}",
            &failures[..3.min(failures.len())]
        );
    }
}

/// A minimum margin that is negative or not finite is refused, with the value.
#[test]
fn bad_margins_are_refused() {
    let (part, _, _) = rectangle(40.0, 20.0);
    let p = Planner::new(&Mechanics::new(&part), SensorModel::Direction).expect("a planner");
    for bad in [-1e-9, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match p.clone().with_min_margin_rad(bad) {
            Err(PlanError::BadMinMargin { margin_rad }) => {
                assert!(margin_rad == bad || (margin_rad.is_nan() && bad.is_nan()));
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert_eq!(p.min_margin_rad(), 0.0);
    let p = p.with_min_margin_rad(0.1).expect("a margin");
    assert_eq!(p.min_margin_rad(), 0.1);
}

/// Re-planning keeps the planner's margin: plans from subsets of the states of a shipped
/// part take only actions of at least it.
#[test]
fn plans_from_subsets_keep_the_margin() {
    let parts = library();
    let disc = parts
        .iter()
        .find(|p| p.name() == "rough-disc-30")
        .expect("rough-disc-30");
    for kind in SensorKind::ALL {
        let p = planner(disc, kind, 0.3f64.to_radians());
        for k in 0..6u64 {
            let subset = StateSet(
                (0..p.n())
                    .filter(|&j| common::hash01(j, k + 3) < 0.4)
                    .fold(0u64, |acc, j| acc | 1 << j),
            );
            if subset.len() < 2 {
                continue;
            }
            match p.plan_from(subset, Algorithm::Optimal) {
                Ok(plan) => {
                    let mut margins = Vec::new();
                    margins_deg(&plan.root, false, &mut margins);
                    assert!(
                        margins.iter().all(|&x| x >= 0.3 * (1.0 - 1e-12)),
                        "{kind} from {subset}: {margins:?}"
                    );
                    let report = verify(&plan, &p, &VerifyConfig::default()).expect("verify");
                    assert!(report.ok(), "{kind} from {subset}: {:?}", report.failures);
                }
                Err(PlanError::NoPlanWithinMargin { .. }) => {}
                Err(e) => panic!("{kind} from {subset}: {e}"),
            }
        }
    }
}
