//! `fo plan`: compute an orienting plan for a part (or one plan for several parts, which tells
//! them apart as it orients them) and a sensor model; print its tree (or the JSON plan), its
//! length and the planning time; optionally write the plan and a DOT graph.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use fo_geom::Mechanics;
use fo_plan::{Algorithm, Plan, Planner, SensorKind, SensorModel};

use crate::cli::{PlannerArg, SensorArg};
use crate::usage::Usage;
use crate::{args, load};
use fo_geom::number::short;

/// Flags of `fo plan`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json). Several: one plan that tells which of them arrived and
    /// orients it (at most 64 stable states in all; not with --sensor none, --readings or
    /// --uncertainty).
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
    /// Sensor model.
    #[arg(long, value_enum)]
    pub sensor: SensorArg,
    /// The sensor model's parameters.
    #[command(flatten)]
    pub sensor_flags: SensorFlags,
    /// Planner.
    #[arg(long, value_enum, default_value_t = PlannerArg::Optimal)]
    pub planner: PlannerArg,
    /// The search budget of the optimal planner.
    #[command(flatten)]
    pub budget: BudgetFlags,
    /// Only actions whose margin is at least this (degrees, in [0, 90)): the manipulator's
    /// rotation error. 0 (the default) takes every overlap range, as the paper's planner.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, default_value_t = 0.0, value_parser = min_margin_deg)]
    pub min_margin_deg: f64,
    /// With `--sensor force`: plan with the force intervals of this readings file
    /// (`fo calibrate -o`) where it has them, the tolerance's elsewhere.
    #[arg(long, value_name = "FILE.toml", conflicts_with = "uncertainty")]
    pub readings: Option<PathBuf>,
    /// With `--sensor force`: plan with force intervals from this model of what the cell does
    /// not know (TOML: `friction = [lo, hi]`, `center_of_mass_mm`,
    /// `pressure = "linear" | "uniform-to-linear"`, `force_noise_n`, `margin`); with a
    /// centre-of-mass range, for the range's corners, edge midpoints and centre.
    #[arg(long, value_name = "FILE.toml")]
    pub uncertainty: Option<PathBuf>,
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

/// The flags of the optimal planner's search budget, shared by `fo plan`, `fo compare` and
/// `fo sim`: past it the plan is the best found (never longer than the greedy plan) with the
/// lower bound the search proved.
#[derive(Debug, Clone, Copy, clap::Args, PartialEq)]
pub struct BudgetFlags {
    /// Seconds the optimal planner may search for one plan (≥ 0). When the optimum is not
    /// proven by then, the best plan found is given with its proven lower bound.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true,
          default_value_t = fo_plan::DEFAULT_TIME_LIMIT_S, value_parser = args::non_negative)]
    pub time_limit: f64,
    /// Also stop the optimal search after expanding this many state sets (the same plan on
    /// every machine; no limit by default).
    #[arg(long, value_name = "N", allow_hyphen_values = true,
          value_parser = args::count::<0, { u64::MAX }>)]
    pub max_expansions: Option<u64>,
}

impl BudgetFlags {
    /// The planner budget these flags ask for.
    pub fn budget(self) -> fo_plan::Budget {
        fo_plan::Budget {
            time_limit_s: Some(self.time_limit),
            max_expansions: self.max_expansions,
        }
    }

    /// What the plan's length is known to be: "optimal", or the lower bound and what stopped
    /// the search (`searched_s`: how long it ran) — "optimum ≥ 12, not proven in 10 s".
    pub fn proof(self, plan: &Plan, searched_s: f64) -> String {
        if plan.optimal {
            return "optimal".to_owned();
        }
        if plan.planner == Algorithm::Greedy {
            return format!("greedy; optimum ≥ {}", plan.lower_bound);
        }
        let within = match self.max_expansions {
            Some(n) if searched_s < self.time_limit => format!("{n} expansions"),
            _ => format!("{} s", short(self.time_limit)),
        };
        format!("optimum ≥ {}, not proven in {within}", plan.lower_bound)
    }
}

/// The flags of a sensor model's parameters, shared by `fo plan`, `fo compare` and `fo sim`.
#[derive(Debug, Clone, Copy, Default, clap::Args, PartialEq)]
pub struct SensorFlags {
    /// Relative force tolerance for `--sensor force`, in (0, 1) (default 0.4).
    #[arg(long, value_name = "TOL", allow_hyphen_values = true, value_parser = args::open_fraction)]
    pub tolerance: Option<f64>,
    /// Width uncertainty for `--sensor diameter` (mm, ≥ 0; default 0.5).
    #[arg(long, value_name = "MM", allow_hyphen_values = true, value_parser = args::non_negative)]
    pub delta_mm: Option<f64>,
}

/// Parses `--min-margin-deg`: a number of degrees, at least 0 and below 90 (a rotation error
/// of a quarter turn is no manipulator's, and no overlap range of two states is that wide on
/// most parts).
pub fn min_margin_deg(value: &str) -> std::result::Result<f64, String> {
    let deg: f64 = value
        .trim()
        .parse()
        .map_err(|_| "not a number of degrees".to_owned())?;
    if deg.is_finite() && (0.0..90.0).contains(&deg) {
        Ok(deg)
    } else {
        Err("must be at least 0 and below 90 (degrees)".to_owned())
    }
}

/// The planner of `mechanics` for `sensor` taking only actions of margin at least
/// `min_margin_deg` (as [`min_margin_deg`] parsed it).
pub fn planner(
    mechanics: &Mechanics,
    sensor: SensorModel,
    min_margin_deg: f64,
) -> std::result::Result<Planner, fo_plan::PlanError> {
    Planner::new(mechanics, sensor)?.with_min_margin_rad(min_margin_deg.to_radians())
}

/// The planner of several parts for `sensor` (see [`fo_plan::Planner::for_parts`]) taking only
/// actions of margin at least `min_margin_deg`.
pub fn multi_planner(
    mechanics: &[Mechanics],
    sensor: SensorModel,
    min_margin_deg: f64,
) -> std::result::Result<Planner, fo_plan::PlanError> {
    let refs: Vec<&Mechanics> = mechanics.iter().collect();
    Planner::for_parts(&refs, sensor)?.with_min_margin_rad(min_margin_deg.to_radians())
}

/// The files of several parts as the user gave them, for an error's context: `a.toml, b.toml`.
pub fn files(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Refuses, for several parts, a sensor model that reads nothing and the single-part options
/// given (`(flag, given)`): one line naming the flag.
pub fn refuse_for_several_parts(
    paths: &[PathBuf],
    sensor: SensorModel,
    single_part_options: &[(&str, bool)],
) -> Result<()> {
    if paths.len() < 2 {
        return Ok(());
    }
    if sensor == SensorModel::None {
        bail!(
            "--sensor none reads nothing, so it cannot tell several parts apart ({}); use direction, force or diameter",
            files(paths)
        );
    }
    if let Some((flag, _)) = single_part_options.iter().find(|(_, given)| *given) {
        bail!(
            "{flag} applies to one part, not to a plan for several parts ({})",
            files(paths)
        );
    }
    Ok(())
}

/// Loads the parts of `paths` (see [`load::parts`]) and their mechanics, refusing more than
/// 64 stable states over several parts.
pub fn load_parts(paths: &[PathBuf]) -> Result<(Vec<fo_geom::Part>, Vec<Mechanics>)> {
    let parts = load::parts(paths)?;
    let mechanics: Vec<Mechanics> = parts.iter().map(Mechanics::new).collect();
    let counts: Vec<usize> = mechanics.iter().map(|m| m.push_model().n()).collect();
    load::at_most_64_states(paths, &counts)?;
    Ok((parts, mechanics))
}

/// `planner` reading forces within the intervals of the readings file at `path` (made for
/// `part`).
pub fn with_readings(
    planner: Planner,
    path: &std::path::Path,
    part: &fo_geom::Part,
) -> Result<Planner> {
    if planner.sensor().kind() != SensorKind::Force {
        bail!(Usage(format!(
            "--readings {}: applies only to --sensor force",
            path.display()
        )));
    }
    let intervals = crate::commands::calibrate::readings_intervals(path, part)?;
    planner
        .with_force_intervals(intervals)
        .with_context(|| format!("--readings {}", path.display()))
}

/// The planner of `planner`'s sensor, minimum margin and budget under the uncertainty model
/// in the file at `path`, for the part of `mechanics`: force intervals from the model and,
/// with a centre-of-mass range, the planner of its centres of mass
/// ([`fo_plan::Uncertainty::planner`]), whose actions hold for each of them and which plans
/// for states stable for some of them only. What the model does goes to stderr.
pub fn with_uncertainty(
    planner: Planner,
    path: &std::path::Path,
    mechanics: &Mechanics,
) -> Result<Planner> {
    let name = || format!("--uncertainty {}", path.display());
    if planner.sensor().kind() != SensorKind::Force {
        bail!(Usage(format!("{}: applies only to --sensor force", name())));
    }
    let text = crate::load::text(path, &name())?;
    let model: fo_plan::Uncertainty = crate::load::toml(&text, &name())?;
    let (robust, report) = model
        .planner(mechanics, planner.sensor(), &path.display().to_string())
        .with_context(name)?;
    if robust.is_variants() {
        let mut said = Vec::new();
        if !report.unstable_somewhere.is_empty() {
            said.push(format!(
                "states {:?} are not stable for all of them",
                report.unstable_somewhere
            ));
        }
        if !report.new_states_at_mm.is_empty() {
            said.push("some make a state stable that the nominal part lacks".to_owned());
        }
        let changes: String = said.iter().map(|s| format!("; {s}")).collect();
        crate::errln!(
            "fo: {}: planning for {} centres of mass within ±{} mm ({} states in all{changes}): every action must hold for each",
            name(),
            robust.parts().len(),
            fo_geom::number::short(model.center_of_mass_mm),
            robust.n()
        );
    }
    robust
        .with_min_margin_rad(planner.min_margin_rad())
        .and_then(|p| p.with_budget(planner.budget()))
        .with_context(name)
}

/// `planner`'s plan by `algorithm`; for a planner of centres of mass, a failure says so.
pub fn plan_with(planner: &Planner, algorithm: Algorithm, label: &str) -> Result<fo_plan::Plan> {
    planner.plan(algorithm).map_err(|e| {
        let context = match e {
            fo_plan::PlanError::NoPlan { .. } if planner.is_variants() => format!(
                "{label}: no plan holds for every centre of mass of the --uncertainty range (a smaller center_of_mass_mm may have one)"
            ),
            fo_plan::PlanError::NoPlanWithinMargin { .. } if planner.is_variants() => format!(
                "{label}: no plan of that margin holds for every centre of mass of the --uncertainty range"
            ),
            _ => label.to_owned(),
        };
        anyhow::Error::new(e).context(context)
    })
}

/// The sensor model named by `--sensor` with `--tolerance` / `--delta-mm`, validated.
pub fn sensor_model(sensor: SensorArg, flags: SensorFlags) -> Result<SensorModel> {
    let SensorFlags {
        tolerance,
        delta_mm,
    } = flags;
    let kind = SensorKind::from(sensor);
    if tolerance.is_some() && kind != SensorKind::Force {
        bail!(Usage(
            "--tolerance applies only to --sensor force".to_owned()
        ));
    }
    if delta_mm.is_some() && kind != SensorKind::Diameter {
        bail!(Usage(
            "--delta-mm applies only to --sensor diameter".to_owned()
        ));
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
            Some(t) => SensorModel::force(t).map_err(|_| {
                anyhow::anyhow!(
                    "--tolerance {}: must be more than 0 and less than 1",
                    short(t)
                )
            })?,
            None => SensorModel::with_defaults(kind),
        },
        SensorKind::Diameter => match delta_mm {
            Some(d) => SensorModel::diameter(d * 1e-3)
                .map_err(|_| anyhow::anyhow!("--delta-mm {}: must be at least 0 (mm)", short(d)))?,
            None => SensorModel::with_defaults(kind),
        },
        other => SensorModel::with_defaults(other),
    })
}

/// An angle in degrees with enough digits for the small margins of many-sided parts: two
/// decimals, or three significant digits below 1°.
pub fn degrees(deg: f64) -> String {
    if deg.abs() >= 1.0 || deg == 0.0 {
        format!("{deg:.2}°")
    } else {
        let decimals = (2.0 - deg.abs().log10().floor()).clamp(2.0, 12.0) as usize;
        format!("{deg:.decimals$}°")
    }
}

/// Runs `fo plan`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let sensor = sensor_model(args.sensor, args.sensor_flags)?;
    let outputs: Vec<(&str, &std::path::Path)> = [("-o", &args.output), ("--dot", &args.dot)]
        .into_iter()
        .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
        .collect();
    let mut inputs: Vec<(&str, &std::path::Path)> =
        args.parts.iter().map(|p| ("part", p.as_path())).collect();
    inputs.extend(args.readings.as_deref().map(|p| ("--readings", p)));
    inputs.extend(args.uncertainty.as_deref().map(|p| ("--uncertainty", p)));
    load::distinct_outputs(&inputs, &outputs)?;
    refuse_for_several_parts(
        &args.parts,
        sensor,
        &[
            ("--readings", args.readings.is_some()),
            ("--uncertainty", args.uncertainty.is_some()),
        ],
    )?;
    let algorithm = Algorithm::from(args.planner);
    let label = files(&args.parts);
    let built = Instant::now();
    let (parts, mechanics) = load_parts(&args.parts)?;
    let planned = match mechanics.as_slice() {
        [one] => planner(one, sensor, args.min_margin_deg),
        several => multi_planner(several, sensor, args.min_margin_deg),
    };
    let mut planner = planned
        .and_then(|p| p.with_budget(args.budget.budget()))
        .with_context(|| label.clone())?;
    let part = &parts[0];
    if let Some(path) = &args.readings {
        planner = with_readings(planner, path, part)?;
    }
    if let Some(path) = &args.uncertainty {
        planner = with_uncertainty(planner, path, &Mechanics::new(part))?;
    }
    let model_ms = built.elapsed().as_secs_f64() * 1e3;
    let started = Instant::now();
    let plan = plan_with(&planner, algorithm, &label)?;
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
        "length {} pushes ({}), {} if the first push rotates, smallest margin ±{} ({}); model built in {model_ms:.1} ms, planned in {plan_ms:.1} ms",
        plan.length,
        args.budget.proof(&plan, plan_ms * 1e-3),
        plan.length_if_first_push_rotates,
        degrees(plan.smallest_margin_deg),
        if plan.min_margin_deg > 0.0 {
            format!("at least ±{} asked", degrees(plan.min_margin_deg))
        } else {
            "no minimum asked".to_owned()
        }
    );
    if args.json {
        crate::outln!("{json}");
        crate::errln!("{summary}");
    } else {
        crate::out!("{}", fo_plan::render::tree_text(&plan));
        crate::outln!("{summary}");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::{degrees, min_margin_deg};
    use crate::cli::{Cli, Command};

    #[test]
    fn min_margin_is_an_angle_in_zero_to_ninety_degrees() {
        assert_eq!(min_margin_deg("0"), Ok(0.0));
        assert_eq!(min_margin_deg("0.05"), Ok(0.05));
        assert_eq!(min_margin_deg("89.9"), Ok(89.9));
        for bad in ["-0.1", "90", "1e3", "nan", "inf", "-inf", "", "five"] {
            assert!(min_margin_deg(bad).is_err(), "{bad}");
        }
        let cli = Cli::try_parse_from([
            "fo",
            "plan",
            "p.toml",
            "--sensor",
            "direction",
            "--min-margin-deg",
            "0.2",
        ])
        .expect("parses");
        let Command::Plan(args) = cli.command else {
            panic!("expected plan")
        };
        assert_eq!(args.min_margin_deg, 0.2);
        let cli = Cli::try_parse_from(["fo", "plan", "p.toml", "--sensor", "none"]).expect("ok");
        let Command::Plan(args) = cli.command else {
            panic!("expected plan")
        };
        assert_eq!(args.min_margin_deg, 0.0);
    }

    #[test]
    fn small_margins_keep_three_digits() {
        assert_eq!(degrees(180.0), "180.00°");
        assert_eq!(degrees(18.434_948), "18.43°");
        assert_eq!(degrees(0.5), "0.500°");
        assert_eq!(degrees(0.010_1), "0.0101°");
        assert_eq!(degrees(0.0), "0.00°");
    }
}
