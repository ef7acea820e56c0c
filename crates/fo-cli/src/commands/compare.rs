//! `fo compare`: a Markdown table of plan lengths per sensor model for several parts, as the
//! paper's comparison table (§6.6), with greedy lengths and planning times; with a minimum
//! margin, the length each plan costs at it beside its length without. With `--together`, the
//! parts also planned as one mixed feed: the length of one plan that tells them apart and
//! orients each, against the sum of their own plans plus identification (the shortest plan
//! that only tells the parts apart).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use fo_geom::Mechanics;
use fo_plan::{Algorithm, Plan, Planner, SensorKind};
use serde::Serialize;

use crate::commands::plan::{BudgetFlags, SensorFlags, min_margin_deg, planner, sensor_params};
use crate::load;

/// Flags of `fo compare`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part files (.toml, or .json).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The sensor models' parameters.
    #[command(flatten)]
    pub sensor_flags: SensorFlags,
    /// The search budget of each optimal plan (a cell whose optimum is not proven within it
    /// shows the best length found and its lower bound, `15 (≥12)`).
    #[command(flatten)]
    pub budget: BudgetFlags,
    /// Also plan with only actions of at least this margin (degrees, in [0, 90)), and show each
    /// length as "length at 0 → length at this margin" where they differ (the times are those
    /// of the plans at this margin).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = min_margin_deg)]
    pub min_margin_deg: Option<f64>,
    /// Print JSON (`fo-compare/1`: one row per part with the table's cells) instead of
    /// Markdown.
    #[arg(long)]
    pub json: bool,
    /// Also plan the parts together (at most 64 stable states in all): per sensor model that
    /// can tell parts apart, the optimal length of one plan for all of them, the length of
    /// identification alone (the shortest plan that only tells which part arrived), the sum
    /// of the parts' own optimal plans, and that sum plus identification.
    #[arg(long)]
    pub together: bool,
}

/// One sensor model's line of the parts planned together.
#[derive(Debug, Serialize)]
struct TogetherRow {
    sensor: SensorKind,
    /// The optimal length of one plan for all the parts (`null`: no plan tells them apart).
    together: Option<usize>,
    /// Whether `together` is proven optimal.
    together_optimal: Option<bool>,
    /// The length of the shortest plan that only tells which part arrived (`null`: none).
    identification: Option<usize>,
    /// Each part's own optimal length, in the order given.
    single: Vec<usize>,
    /// Their sum.
    single_sum: usize,
    /// `single_sum + identification`.
    single_sum_plus_identification: Option<usize>,
}

/// The parts planned together.
#[derive(Debug, Serialize)]
struct Together {
    parts: Vec<String>,
    /// Stable states over all parts.
    states: usize,
    rows: Vec<TogetherRow>,
}

/// The plan length, and the length when the first push rotates if that differs; for an
/// optimal-planner plan whose optimum was not proven, its lower bound after it: `15 (≥12)`.
fn lengths(plan: &Plan) -> String {
    let mut text = plan.length.to_string();
    if plan.length != plan.length_if_first_push_rotates {
        text += &format!(" ({})", plan.length_if_first_push_rotates);
    }
    if plan.planner == Algorithm::Optimal && !plan.optimal {
        text += &format!(" (≥{})", plan.lower_bound);
    }
    text
}

/// What is proven about an optimal cell's plan (`null` in JSON where the cell has no plan).
#[derive(Debug, Clone, Copy, Serialize)]
struct Proof {
    /// Whether its length is proven optimal.
    optimal: bool,
    /// The proven lower bound on the length (pushes).
    lower_bound: usize,
}

impl Proof {
    fn of(plan: &Plan) -> Self {
        Self {
            optimal: plan.optimal,
            lower_bound: plan.lower_bound,
        }
    }
}

/// One cell: the lengths at margin 0, and where a margin was asked and they differ, "→" the
/// lengths at it.
fn cell(at_zero: &str, at_margin: Option<&str>) -> String {
    match at_margin {
        Some(m) if m != at_zero => format!("{at_zero} → {m}"),
        _ => at_zero.to_owned(),
    }
}

/// One part's row of the table.
#[derive(Debug, Serialize)]
struct Row {
    part: String,
    file: String,
    n: usize,
    period_count: usize,
    /// The largest set of states the force sensor cannot tell apart (`None`: no ideal forces).
    largest_indistinguishable: Option<usize>,
    /// Per sensor model, in the order of `sensors`: the optimal and greedy cells.
    optimal: Vec<String>,
    greedy: Vec<String>,
    /// Per sensor model: whether the optimal cell's plan is proven optimal, and its lower
    /// bound (of the plan at the minimum margin where one was asked).
    optimal_proof: Vec<Option<Proof>>,
    optimal_ms: f64,
    greedy_ms: f64,
}

/// The JSON report (`fo-compare/1`; field names are a stable interface).
#[derive(Debug, Serialize)]
struct Report<'a> {
    format: &'static str,
    sensors: Vec<SensorKind>,
    min_margin_deg: Option<f64>,
    rows: &'a [Row],
    /// With `--together`: the parts planned as one mixed feed.
    #[serde(skip_serializing_if = "Option::is_none")]
    together: Option<&'a Together>,
}

/// A cell of a Markdown table: `|` escaped (names may hold one), line ends as spaces.
fn markdown(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// Runs `fo compare`: every part is loaded and planned before anything is printed, so that a
/// bad file is one error line, not a table cut short.
pub fn run(args: &Args) -> Result<ExitCode> {
    let models = SensorKind::ALL
        .iter()
        .map(|&k| sensor_params(k, args.sensor_flags.tolerance, args.sensor_flags.delta_mm))
        .collect::<Result<Vec<_>>>()?;
    let parts = args
        .parts
        .iter()
        .map(|path| load::part(path).map(|part| (path, part)))
        .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::with_capacity(parts.len());
    for (path, part) in &parts {
        rows.push(row(args, &models, path, part)?);
    }
    let together = if args.together {
        Some(together(args, &models)?)
    } else {
        None
    };
    if args.json {
        let report = Report {
            format: "fo-compare/1",
            sensors: models.iter().map(|m| m.kind()).collect(),
            min_margin_deg: args.min_margin_deg,
            rows: &rows,
            together: together.as_ref(),
        };
        crate::outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    crate::outln!(
        "| part | n | p | m | none | direction | force | diameter | greedy none | greedy direction | greedy force | greedy diameter | optimal ms | greedy ms |"
    );
    crate::outln!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        crate::outln!(
            "| {} | {} | {} | {} | {} | {} | {:.1} | {:.1} |",
            markdown(&r.part),
            r.n,
            r.period_count,
            r.largest_indistinguishable
                .map_or_else(|| "—".to_owned(), |m| m.to_string()),
            r.optimal.join(" | "),
            r.greedy.join(" | "),
            r.optimal_ms,
            r.greedy_ms,
        );
    }
    if let Some(t) = &together {
        let opt = |v: Option<usize>| v.map_or_else(|| "no plan".to_owned(), |v| v.to_string());
        crate::outln!();
        crate::outln!(
            "Together: {} ({} states), one plan that tells the parts apart and orients each; identify = the shortest plan that only tells which part arrived",
            markdown(&t.parts.join(" + ")),
            t.states
        );
        crate::outln!();
        crate::outln!(
            "| sensor | together | identify | single (each) | single sum | single sum + identify |"
        );
        crate::outln!("|---|---:|---:|---:|---:|---:|");
        for r in &t.rows {
            let single: Vec<String> = r.single.iter().map(ToString::to_string).collect();
            crate::outln!(
                "| {} | {}{} | {} | {} | {} | {} |",
                r.sensor,
                opt(r.together),
                if r.together_optimal == Some(false) {
                    " (not proven)"
                } else {
                    ""
                },
                opt(r.identification),
                single.join(" + "),
                r.single_sum,
                opt(r.single_sum_plus_identification)
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The parts planned together, per sensor model that can tell parts apart (all but `none`):
/// the optimal plan for all of them, identification alone, and each part's own optimal plan
/// (at the minimum margin where one is asked).
fn together(args: &Args, models: &[fo_plan::SensorModel]) -> Result<Together> {
    use crate::commands::plan::{files, load_parts, multi_planner};
    let label = files(&args.parts);
    if args.parts.len() < 2 {
        anyhow::bail!("--together needs at least two parts ({label})");
    }
    let (parts, mechanics) = load_parts(&args.parts)?;
    let margin = args.min_margin_deg.unwrap_or(0.0);
    let mut rows = Vec::new();
    for &sensor in models.iter().filter(|m| m.kind() != SensorKind::None) {
        let single = mechanics
            .iter()
            .zip(&args.parts)
            .map(|(m, path)| {
                planner(m, sensor, margin)
                    .and_then(|p| p.with_budget(args.budget.budget()))
                    .and_then(|p| p.plan(Algorithm::Optimal))
                    .map(|plan| plan.length)
                    .with_context(|| path.display().to_string())
            })
            .collect::<Result<Vec<_>>>()?;
        let planner = multi_planner(&mechanics, sensor, margin)
            .and_then(|p| p.with_budget(args.budget.budget()))
            .with_context(|| label.clone())?;
        // Parts the sensor cannot tell apart (or a margin that leaves no plan) make a "no plan"
        // cell, not a failed table.
        let no_plan = |e: &fo_plan::PlanError| {
            matches!(
                e,
                fo_plan::PlanError::PartsInseparable { .. }
                    | fo_plan::PlanError::NoPlanWithinMargin { .. }
            )
        };
        let (together, together_optimal) = match planner.plan(Algorithm::Optimal) {
            Ok(plan) => (Some(plan.length), Some(plan.optimal)),
            Err(e) if no_plan(&e) => (None, None),
            Err(e) => return Err(e).with_context(|| label.clone()),
        };
        let identification = match planner.identification(Algorithm::Optimal) {
            Ok(id) => Some(id.length),
            Err(e) if no_plan(&e) => None,
            Err(e) => return Err(e).with_context(|| label.clone()),
        };
        let single_sum = single.iter().sum();
        rows.push(TogetherRow {
            sensor: sensor.kind(),
            together,
            together_optimal,
            identification,
            single_sum_plus_identification: identification.map(|i| i + single_sum),
            single,
            single_sum,
        });
    }
    Ok(Together {
        parts: parts.iter().map(|p| p.name().to_owned()).collect(),
        states: mechanics.iter().map(|m| m.push_model().n()).sum(),
        rows,
    })
}

/// The row of one part: every sensor model, both planners.
fn row(
    args: &Args,
    models: &[fo_plan::SensorModel],
    path: &std::path::Path,
    part: &fo_geom::Part,
) -> Result<Row> {
    let where_ = || path.display().to_string();
    let mechanics = Mechanics::new(part);
    // Without ideal forces the force column says why instead of failing the whole table.
    let forces_ok = match mechanics.ideal_forces() {
        Ok(_) => true,
        Err(e) => {
            crate::errln!(
                "fo: warning: {}: no ideal forces ({e}); force column left empty",
                where_()
            );
            false
        }
    };
    let mut optimal = Vec::new();
    let mut greedy = Vec::new();
    let mut optimal_proof = Vec::new();
    let (mut optimal_ms, mut greedy_ms) = (0.0, 0.0);
    let mut m = None;
    for &sensor in models {
        if sensor.kind() == SensorKind::Force && !forces_ok {
            optimal.push("—".to_owned());
            greedy.push("—".to_owned());
            optimal_proof.push(None);
            continue;
        }
        let zero = Planner::new(&mechanics, sensor)
            .and_then(|p| p.with_budget(args.budget.budget()))
            .with_context(where_)?;
        if sensor.kind() == SensorKind::Force {
            m = Some(zero.largest_indistinguishable_set());
        }
        let margin = match args.min_margin_deg {
            Some(deg) => Some(
                planner(&mechanics, sensor, deg)
                    .and_then(|p| p.with_budget(args.budget.budget()))
                    .with_context(where_)?,
            ),
            None => None,
        };
        for (algorithm, cells, ms) in [
            (Algorithm::Optimal, &mut optimal, &mut optimal_ms),
            (Algorithm::Greedy, &mut greedy, &mut greedy_ms),
        ] {
            // The lengths of a plan, or what the cell says instead.
            let mut run = |planner: &Planner, timed: bool| -> Result<(String, Option<Proof>)> {
                let t = Instant::now();
                let plan = planner.plan(algorithm);
                if timed {
                    *ms += t.elapsed().as_secs_f64() * 1e3;
                }
                match plan {
                    Ok(plan) => Ok((lengths(&plan), Some(Proof::of(&plan)))),
                    // The margin leaves no plan: say so in the cell, keep the table going.
                    Err(fo_plan::PlanError::NoPlanWithinMargin { .. }) => {
                        Ok(("no plan".to_owned(), None))
                    }
                    Err(e) => Err(e).with_context(where_),
                }
            };
            let (at_zero, zero_proof) = run(&zero, margin.is_none())?;
            let at_margin = match &margin {
                Some(planner) => Some(run(planner, true)?),
                None => None,
            };
            if algorithm == Algorithm::Optimal {
                optimal_proof.push(match &at_margin {
                    Some((_, proof)) => *proof,
                    None => zero_proof,
                });
            }
            cells.push(cell(&at_zero, at_margin.as_ref().map(|(c, _)| c.as_str())));
        }
    }
    Ok(Row {
        part: part.name().to_owned(),
        file: where_(),
        n: mechanics.push_model().n(),
        period_count: mechanics.push_model().period_count(),
        largest_indistinguishable: m,
        optimal,
        greedy,
        optimal_proof,
        optimal_ms,
        greedy_ms,
    })
}
