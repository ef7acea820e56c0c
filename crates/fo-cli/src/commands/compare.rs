//! `fo compare`: a Markdown table of plan lengths per sensor model for several parts, as the
//! paper's comparison table (§6.6), with greedy lengths and planning times; with a minimum
//! margin, the length each plan costs at it beside its length without.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use fo_geom::Mechanics;
use fo_plan::{Algorithm, Plan, Planner, SensorKind};

use crate::commands::plan::{min_margin_deg, planner, sensor_params};
use crate::load;

/// Flags of `fo compare`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part files (.toml, or .json).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Relative force tolerance, in (0, 1) (default 0.4).
    #[arg(long, allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Diameter sensor width uncertainty (mm, ≥ 0; default 0.5).
    #[arg(long, allow_hyphen_values = true)]
    pub delta_mm: Option<f64>,
    /// Each optimal search gives up after expanding this many state sets (the cell says
    /// `limit`).
    #[arg(long, value_name = "N", allow_hyphen_values = true, default_value_t = fo_plan::SEARCH_LIMIT_EXPANSIONS)]
    pub max_expansions: u64,
    /// Also plan with only actions of at least this margin (degrees, in [0, 90)), and show each
    /// length as "length at 0 → length at this margin" where they differ (the times are those
    /// of the plans at this margin).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = min_margin_deg)]
    pub min_margin_deg: Option<f64>,
}

/// The plan length, and the length when the first push rotates if that differs.
fn lengths(plan: &Plan) -> String {
    if plan.length == plan.length_if_first_push_rotates {
        plan.length.to_string()
    } else {
        format!("{} ({})", plan.length, plan.length_if_first_push_rotates)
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

/// Runs `fo compare`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let models = SensorKind::ALL
        .iter()
        .map(|&k| sensor_params(k, args.tolerance, args.delta_mm))
        .collect::<Result<Vec<_>>>()?;
    crate::outln!(
        "| part | n | p | m | none | direction | force | diameter | greedy none | greedy direction | greedy force | greedy diameter | optimal ms | greedy ms |"
    );
    crate::outln!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for path in &args.parts {
        let part = load::part(path)?;
        let where_ = || path.display().to_string();
        let mechanics = Mechanics::new(&part);
        // Without ideal forces the force column says why instead of failing the whole table.
        let forces_ok = match mechanics.ideal_forces() {
            Ok(_) => true,
            Err(e) => {
                eprintln!(
                    "fo: warning: {}: no ideal forces ({e}); force column left empty",
                    where_()
                );
                false
            }
        };
        let mut optimal = Vec::new();
        let mut greedy = Vec::new();
        let (mut optimal_ms, mut greedy_ms) = (0.0, 0.0);
        let mut m = String::from("—");
        for &sensor in &models {
            if sensor.kind() == SensorKind::Force && !forces_ok {
                optimal.push("—".to_owned());
                greedy.push("—".to_owned());
                continue;
            }
            let zero = Planner::new(&mechanics, sensor)
                .with_context(where_)?
                .with_search_limit(args.max_expansions);
            if sensor.kind() == SensorKind::Force {
                m = zero.largest_indistinguishable_set().to_string();
            }
            let margin = match args.min_margin_deg {
                Some(deg) => Some(
                    planner(&mechanics, sensor, deg)
                        .with_context(where_)?
                        .with_search_limit(args.max_expansions),
                ),
                None => None,
            };
            for (algorithm, cells, ms) in [
                (Algorithm::Optimal, &mut optimal, &mut optimal_ms),
                (Algorithm::Greedy, &mut greedy, &mut greedy_ms),
            ] {
                // The lengths of a plan, or what the cell says instead.
                let mut run = |planner: &Planner, timed: bool| -> Result<String> {
                    let t = Instant::now();
                    let plan = planner.plan(algorithm);
                    if timed {
                        *ms += t.elapsed().as_secs_f64() * 1e3;
                    }
                    match plan {
                        Ok(plan) => Ok(lengths(&plan)),
                        // The optimal search gave up, or the margin leaves no plan: say so in
                        // the cell, keep the table going.
                        Err(e @ fo_plan::PlanError::SearchLimit { .. }) => {
                            eprintln!(
                                "fo: warning: {}: {} {}: {e}",
                                where_(),
                                sensor.kind(),
                                algorithm
                            );
                            Ok("limit".to_owned())
                        }
                        Err(fo_plan::PlanError::NoPlanWithinMargin { .. }) => {
                            Ok("no plan".to_owned())
                        }
                        Err(e) => Err(e).with_context(where_),
                    }
                };
                let at_zero = run(&zero, margin.is_none())?;
                let at_margin = match &margin {
                    Some(planner) => Some(run(planner, true)?),
                    None => None,
                };
                cells.push(cell(&at_zero, at_margin.as_deref()));
            }
        }
        crate::outln!(
            "| {} | {} | {} | {m} | {} | {} | {optimal_ms:.1} | {greedy_ms:.1} |",
            part.name(),
            mechanics.push_model().n(),
            mechanics.push_model().period_count(),
            optimal.join(" | "),
            greedy.join(" | "),
        );
    }
    Ok(ExitCode::SUCCESS)
}
