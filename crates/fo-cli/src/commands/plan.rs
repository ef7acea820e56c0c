//! `fo plan`: compute an orienting plan for a part and a sensor model; print its tree (or the
//! JSON plan), its length and the planning time; optionally write the plan and a DOT graph.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use fo_geom::Mechanics;
use fo_plan::{Algorithm, Planner, SensorKind, SensorModel};

use crate::cli::{PlannerArg, SensorArg};
use crate::load;

/// Flags of `fo plan`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json).
    pub part: PathBuf,
    /// Sensor model.
    #[arg(long, value_enum)]
    pub sensor: SensorArg,
    /// Relative force tolerance for `--sensor force`, in (0, 1) (default 0.4).
    #[arg(long, allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Width uncertainty for `--sensor diameter` (mm, ≥ 0; default 0.5).
    #[arg(long, allow_hyphen_values = true)]
    pub delta_mm: Option<f64>,
    /// Planner.
    #[arg(long, value_enum, default_value_t = PlannerArg::Optimal)]
    pub planner: PlannerArg,
    /// The optimal search gives up after expanding this many state sets.
    #[arg(long, value_name = "N", allow_hyphen_values = true, default_value_t = fo_plan::SEARCH_LIMIT_EXPANSIONS)]
    pub max_expansions: u64,
    /// Print the plan as JSON (timing goes to stderr).
    #[arg(long)]
    pub json: bool,
    /// Write the JSON plan to this file.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write the plan as a Graphviz DOT graph to this file.
    #[arg(long, value_name = "FILE")]
    pub dot: Option<PathBuf>,
}

/// The sensor model named by `--sensor` with `--tolerance` / `--delta-mm`, validated.
pub fn sensor_model(
    sensor: SensorArg,
    tolerance: Option<f64>,
    delta_mm: Option<f64>,
) -> Result<SensorModel> {
    let kind = SensorKind::from(sensor);
    if tolerance.is_some() && kind != SensorKind::Force {
        bail!("--tolerance applies only to --sensor force");
    }
    if delta_mm.is_some() && kind != SensorKind::Diameter {
        bail!("--delta-mm applies only to --sensor diameter");
    }
    sensor_params(kind, tolerance, delta_mm)
}

/// The model of `kind` with the given parameters, or the defaults.
pub fn sensor_params(
    kind: SensorKind,
    tolerance: Option<f64>,
    delta_mm: Option<f64>,
) -> Result<SensorModel> {
    Ok(match kind {
        SensorKind::Force => match tolerance {
            Some(t) => SensorModel::force(t).context("--tolerance")?,
            None => SensorModel::with_defaults(kind),
        },
        SensorKind::Diameter => match delta_mm {
            Some(d) => SensorModel::diameter(d * 1e-3)
                .map_err(|_| anyhow::anyhow!("--delta-mm: {d} must be finite and ≥ 0"))?,
            None => SensorModel::with_defaults(kind),
        },
        other => SensorModel::with_defaults(other),
    })
}

/// Runs `fo plan`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let sensor = sensor_model(args.sensor, args.tolerance, args.delta_mm)?;
    let algorithm = Algorithm::from(args.planner);
    let part = load::part(&args.part)?;
    let built = Instant::now();
    let planner = Planner::new(&Mechanics::new(&part), sensor)
        .with_context(|| format!("{}", args.part.display()))?
        .with_search_limit(args.max_expansions);
    let model_ms = built.elapsed().as_secs_f64() * 1e3;
    let started = Instant::now();
    let plan = planner
        .plan(algorithm)
        .with_context(|| format!("{}", args.part.display()))?;
    let plan_ms = started.elapsed().as_secs_f64() * 1e3;
    let json = plan.to_json()?;
    if let Some(path) = &args.output {
        std::fs::write(path, format!("{json}\n"))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.dot {
        std::fs::write(path, fo_plan::render::dot(&plan))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let summary = format!(
        "length {} pushes ({} if the first push rotates); model built in {model_ms:.1} ms, planned in {plan_ms:.1} ms",
        plan.length, plan.length_if_first_push_rotates
    );
    if args.json {
        crate::outln!("{json}");
        eprintln!("{summary}");
    } else {
        crate::out!("{}", fo_plan::render::tree_text(&plan));
        crate::outln!("{summary}");
    }
    Ok(ExitCode::SUCCESS)
}
