//! `fo sim`: run whole plans in the simulated cell (paper §8 trials): plan (or load a plan),
//! run N trials from random orientations, report successes, recoveries and failures by cause.
//! With several parts, one plan for all of them, the part drawn at random per trial, and the
//! successes (right part and state) per part.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use fo_geom::{Mechanics, Rotation};
use fo_plan::{Algorithm, Plan, Planner, Reading};
use fo_sim::{
    CellConfig, CellLog, CellPreset, FailureCause, TrialConfig, TrialHooks, TrialOutcome,
    TrialsReport, run_multi_trials_with, run_trials_with,
};
use serde::Serialize;

use crate::cli::SensorArg;
use crate::commands::plan::{
    BudgetFlags, SensorFlags, degrees, files, min_margin_deg, multi_planner, plan_with, planner,
    refuse_for_several_parts, sensor_model, with_readings, with_uncertainty,
};
use crate::{args, interrupt, load};

/// Most failed pushes `--retries` carries a trial on after: a quarter of the 256 pushes a trial
/// may make ([`fo_plan::DEFAULT_MAX_PUSHES`]), so that the retries are spent first.
const MAX_RETRIES: u64 = 64;

/// Flags of `fo sim`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json). Several: one plan for all of them (as `fo plan A B …`),
    /// each trial's part drawn at random; not with --readings, --uncertainty or --mcap.
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
    /// Sensor model to plan for (not with --plan).
    #[arg(long, value_enum, required_unless_present = "plan")]
    pub sensor: Option<SensorArg>,
    /// The sensor model's parameters (not with --plan).
    #[command(flatten)]
    pub sensor_flags: SensorFlags,
    /// Plan with only actions whose margin is at least this (degrees, in [0, 90)): the cell's
    /// rotation error. Not with --plan: a plan file keeps the margin it was made with, and
    /// re-plans use it.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, default_value_t = 0.0, value_parser = min_margin_deg)]
    pub min_margin_deg: f64,
    /// The search budget of the optimal plan and of each re-plan.
    #[command(flatten)]
    pub budget: BudgetFlags,
    /// With `--sensor force`: plan with the force intervals of this readings file
    /// (`fo calibrate -o`) where it has them (not with --plan: a plan keeps its intervals).
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["plan", "uncertainty"])]
    pub readings: Option<PathBuf>,
    /// With `--sensor force`: plan with force intervals from this uncertainty model (as
    /// `fo plan --uncertainty`; not with --plan).
    #[arg(long, value_name = "FILE.toml", conflicts_with = "plan")]
    pub uncertainty: Option<PathBuf>,
    /// Run this plan (a `fo plan -o` file) instead of planning.
    #[arg(long, value_name = "PLAN.json", conflicts_with_all = ["sensor", "tolerance", "delta_mm", "min_margin_deg"])]
    pub plan: Option<PathBuf>,
    /// Number of trials.
    #[arg(long, value_name = "N", default_value_t = 20, allow_negative_numbers = true,
          value_parser = args::count_usize::<1, { fo_sim::trials::MAX_TRIALS as u64 }>)]
    pub trials: usize,
    /// Seed of all the randomness.
    #[arg(long, value_name = "S", default_value_t = 1, allow_negative_numbers = true, value_parser = args::seed)]
    pub seed: u64,
    /// The cell: a preset (ideal, paper) or a cell file (TOML).
    #[arg(long, value_name = "ideal|paper|FILE", default_value = "ideal")]
    pub cell: String,
    /// Do not re-plan when a reading fits no branch: such a trial fails.
    #[arg(long)]
    pub no_replan: bool,
    /// Carry a trial on after up to N failed pushes: a failed pick is made again, and after a
    /// push whose reading cannot be trusted (a sensing anomaly) the trial re-plans from every
    /// state the push can have led to (not with --no-replan). Default 0: such a push ends the
    /// trial, as in the paper's cell. At most 64 (a trial stops at 256 pushes).
    #[arg(long, value_name = "N", default_value_t = 0, allow_negative_numbers = true,
          value_parser = args::count_usize::<0, MAX_RETRIES>)]
    pub retries: usize,
    /// Print the JSON report (`fo-sim-report/1`) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write a ROS 2 MCAP log of the trials (every sensor sample, the part's pose, frames,
    /// the scene, one event per push) to this file; open it in Foxglove, read it with
    /// `fo sense`.
    #[arg(long, value_name = "FILE.mcap")]
    pub mcap: Option<PathBuf>,
    /// Log only the first K trials (default: all).
    #[arg(long, value_name = "K", requires = "mcap", value_parser = args::count_usize::<1, { usize::MAX as u64 }>)]
    pub mcap_trials: Option<usize>,
}

/// The cell named by `--cell`: a preset, or a file.
fn cell_of(value: &str) -> Result<(String, CellConfig)> {
    for preset in [CellPreset::Ideal, CellPreset::Paper] {
        if value == preset.as_str() {
            return Ok((value.to_owned(), CellConfig::preset(preset)));
        }
    }
    let path = Path::new(value);
    if !path.exists() {
        bail!("--cell {value}: not a preset (ideal, paper) nor an existing cell file");
    }
    Ok((value.to_owned(), CellConfig::from_path(path)?))
}

#[derive(Serialize)]
struct Report<'a> {
    format: &'static str,
    part: &'a str,
    /// For a plan of several parts: per part, its trials and successes.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    parts: Vec<PartJson<'a>>,
    sensor: fo_plan::SensorKind,
    plan_length: usize,
    /// The plan's minimum margin (degrees) and its smallest one.
    min_margin_deg: f64,
    smallest_margin_deg: f64,
    trials: usize,
    /// Whether Ctrl-C stopped the run early (`trials` then counts those that finished).
    stopped: bool,
    seed: u64,
    cell: CellJson<'a>,
    successes: usize,
    recovered: usize,
    failures: BTreeMap<&'static str, usize>,
    pushes: PushStats,
    wall_time_s: f64,
    sim_time_s: f64,
    runs: Vec<RunJson>,
    /// The plan the trials ran (`fo-plan/1`), so that a reader (`fo show`) can put the
    /// readings against its branches.
    plan: &'a Plan,
}

#[derive(Serialize)]
struct PartJson<'a> {
    name: &'a str,
    trials: usize,
    successes: usize,
    recovered: usize,
}

#[derive(Serialize)]
struct CellJson<'a> {
    name: &'a str,
    #[serde(flatten)]
    config: &'a CellConfig,
}

#[derive(Serialize)]
struct PushStats {
    mean: f64,
    max: usize,
}

#[derive(Serialize)]
struct RunJson {
    trial: usize,
    /// For a plan of several parts, the index of the part that arrived.
    #[serde(skip_serializing_if = "Option::is_none")]
    part: Option<usize>,
    initial_facing_deg: f64,
    outcome: &'static str,
    /// For `sensing_anomaly`: what fo-sense reported.
    #[serde(skip_serializing_if = "Option::is_none")]
    anomalies: Option<Vec<fo_sim::fo_sense::Anomaly>>,
    /// For `reading_fits_no_branch`: the branch conditions the reading missed.
    #[serde(skip_serializing_if = "Option::is_none")]
    expected: Option<Vec<ConditionJson>>,
    true_final_state: Option<usize>,
    plan_final_states: Option<Vec<usize>>,
    pushes: Vec<PushJson>,
}

#[derive(Serialize)]
struct PushJson {
    rotate_ccw_deg: f64,
    applied_ccw_deg: f64,
    true_state: Option<usize>,
    direction_true: Option<Rotation>,
    reading: Option<ReadingJson>,
    branch: Option<usize>,
    /// For a failed push (one the trial carried on after with `--retries`, or the one that
    /// ended it): why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<&'static str>,
    /// Whether a conveyor jerk happened in this push.
    jerked: bool,
}

#[derive(Serialize)]
struct ConditionJson {
    direction: Option<Rotation>,
    force_n: Option<[f64; 2]>,
    width_mm: Option<[f64; 2]>,
}

#[derive(Serialize)]
struct ReadingJson {
    direction: Option<Rotation>,
    force_n: Option<f64>,
    width_mm: Option<f64>,
}

impl From<&Reading> for ReadingJson {
    fn from(r: &Reading) -> Self {
        Self {
            direction: r.direction,
            force_n: r.force_n,
            width_mm: r.width_mm,
        }
    }
}

fn failures(report: &TrialsReport) -> BTreeMap<&'static str, usize> {
    report
        .failures()
        .into_iter()
        .map(|(c, n)| (c.as_str(), n))
        .collect()
}

/// Runs `fo sim`.
pub fn run(args: &Args) -> Result<ExitCode> {
    if args.trials == 0 || args.trials > fo_sim::trials::MAX_TRIALS {
        bail!(
            "--trials {}: must be between 1 and {}",
            args.trials,
            fo_sim::trials::MAX_TRIALS
        );
    }
    let (cell_name, cell) = cell_of(&args.cell)?;
    let several = args.parts.len() > 1;
    if several && args.plan.is_none() {
        let sensor = sensor_model(
            args.sensor.unwrap_or(SensorArg::Direction),
            args.sensor_flags,
        )?;
        refuse_for_several_parts(&args.parts, sensor, &[])?;
    }
    refuse_for_several_parts(
        &args.parts,
        fo_plan::SensorModel::Direction,
        &[
            ("--readings", args.readings.is_some()),
            ("--uncertainty", args.uncertainty.is_some()),
            ("--mcap", args.mcap.is_some()),
        ],
    )?;
    let parts = load::parts(&args.parts)?;
    let label = files(&args.parts);
    // Plans are made for the parts as the cell carries them (with its added mass).
    let loaded = parts
        .iter()
        .zip(&args.parts)
        .map(|(part, path)| {
            let loaded = cell
                .loaded_part(part)
                .with_context(|| path.display().to_string())?;
            // The cell's centre-of-mass offset must leave the part a part.
            cell.true_part(&loaded)
                .with_context(|| format!("--cell {} with {}", args.cell, path.display()))?;
            Ok(loaded)
        })
        .collect::<Result<Vec<_>>>()?;
    let all_mechanics: Vec<Mechanics> = loaded.iter().map(Mechanics::new).collect();
    let counts: Vec<usize> = all_mechanics.iter().map(|m| m.push_model().n()).collect();
    load::at_most_64_states(&args.parts, &counts)?;
    let part = &parts[0];
    let mechanics = &all_mechanics[0];
    let (plan, planner) = match &args.plan {
        Some(path) if several => {
            let (plan, planner) = load_multi_plan(path, &parts, &all_mechanics)?;
            let planner = planner
                .with_budget(args.budget.budget())
                .with_context(|| format!("--plan {}", path.display()))?;
            (plan, planner)
        }
        Some(path) => {
            let (plan, planner) = load_plan(path, part, mechanics, &cell)?;
            let planner = planner
                .with_budget(args.budget.budget())
                .with_context(|| format!("--plan {}", path.display()))?;
            (plan, planner)
        }
        None => {
            let sensor = sensor_model(
                args.sensor.unwrap_or(SensorArg::Direction),
                args.sensor_flags,
            )?;
            let planned = if several {
                multi_planner(&all_mechanics, sensor, args.min_margin_deg)
            } else {
                planner(mechanics, sensor, args.min_margin_deg)
            };
            let mut planner = planned
                .and_then(|p| p.with_budget(args.budget.budget()))
                .with_context(|| label.clone())?;
            if let Some(path) = &args.readings {
                planner = with_readings(planner, path, part)?;
            }
            if let Some(path) = &args.uncertainty {
                // The forces of the part as the cell carries it.
                planner = with_uncertainty(planner, path, mechanics)?;
            }
            let plan = plan_with(&planner, Algorithm::Optimal, &label)?;
            (plan, planner)
        }
    };
    let config = TrialConfig {
        trials: args.trials,
        seed: args.seed,
        replan: !args.no_replan,
        retries: args.retries,
        ..TrialConfig::default()
    };
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(args.trials as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} trials {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    if let Some(path) = &args.mcap {
        let mut inputs = vec![("part", part_path(args))];
        inputs.extend(args.plan.as_deref().map(|p| ("--plan", p)));
        inputs.extend(args.readings.as_deref().map(|p| ("--readings", p)));
        inputs.extend(args.uncertainty.as_deref().map(|p| ("--uncertainty", p)));
        let cell = Path::new(&args.cell);
        if cell.exists() {
            inputs.push(("--cell", cell));
        }
        load::distinct_outputs(&inputs, &[("--mcap", path)])?;
    }
    let mut log = match &args.mcap {
        Some(path) => Some(
            CellLog::for_cell(path, mechanics, &cell)
                .with_context(|| format!("--mcap {}", path.display()))?,
        ),
        None => None,
    };
    // Ctrl-C stops after the trials running: the log and the report still come out whole.
    interrupt::install()?;
    let hooks = TrialHooks {
        progress: &tick,
        stop: Some(&interrupt::REQUESTED),
        log: log.as_mut(),
        log_trials: args.mcap_trials.unwrap_or(usize::MAX),
    };
    let trials = if several {
        let refs: Vec<&Mechanics> = all_mechanics.iter().collect();
        run_multi_trials_with(&refs, &plan, &planner, &cell, &config, hooks)
    } else {
        run_trials_with(mechanics, &plan, &planner, &cell, &config, hooks)
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let logged = match (log, &args.mcap) {
        (Some(log), Some(_)) => log.finish().map(drop),
        _ => Ok(()),
    };
    let report = match (trials, logged) {
        (Ok(report), Ok(())) => report,
        (Err(e), _) | (Ok(_), Err(e)) => {
            let Some(path) = &args.mcap else {
                return Err(e).with_context(|| format!("trials of {}", plan.part.name));
            };
            load::discard_partial(path);
            return Err(match e {
                fo_sim::SimError::Log(_) => anyhow::Error::new(e)
                    .context(format!("--mcap {}: nothing kept", path.display())),
                e => anyhow::Error::new(e).context(format!("trials of {}", part.name())),
            });
        }
    };
    let status = if report.stopped {
        crate::errln!(
            "fo: interrupted after {} of {} trials",
            report.runs.len(),
            args.trials
        );
        ExitCode::from(interrupt::EXIT_INTERRUPTED)
    } else {
        ExitCode::SUCCESS
    };
    let (mean, max) = report.pushes();
    let tallies = if several {
        report.per_part(plan.parts.len())
    } else {
        Vec::new()
    };
    if args.json {
        let json = Report {
            format: "fo-sim-report/1",
            part: if several {
                plan.part.name.as_str()
            } else {
                part.name()
            },
            parts: plan
                .parts
                .iter()
                .zip(&tallies)
                .map(|(p, t)| PartJson {
                    name: &p.name,
                    trials: t.trials,
                    successes: t.successes,
                    recovered: t.recovered,
                })
                .collect(),
            sensor: plan.sensor.kind,
            plan_length: plan.length,
            min_margin_deg: plan.min_margin_deg,
            smallest_margin_deg: plan.smallest_margin_deg,
            trials: report.runs.len(),
            stopped: report.stopped,
            seed: args.seed,
            cell: CellJson {
                name: &cell_name,
                config: &cell,
            },
            successes: report.successes(),
            recovered: report.recovered(),
            failures: failures(&report),
            pushes: PushStats { mean, max },
            wall_time_s: report.wall_time_s,
            sim_time_s: report.sim_time_s(),
            plan: &plan,
            runs: report
                .runs
                .iter()
                .map(|r| RunJson {
                    trial: r.trial,
                    part: several.then_some(r.part),
                    initial_facing_deg: r.initial_facing_deg,
                    outcome: r.outcome.as_str(),
                    anomalies: match &r.outcome {
                        TrialOutcome::SensingAnomaly { anomalies } => Some(anomalies.clone()),
                        _ => None,
                    },
                    expected: match &r.outcome {
                        TrialOutcome::ReadingFitsNoBranch { expected, .. } => Some(
                            expected
                                .iter()
                                .map(|c| ConditionJson {
                                    direction: c.direction,
                                    force_n: c.force_n,
                                    width_mm: c.width_mm,
                                })
                                .collect(),
                        ),
                        _ => None,
                    },
                    true_final_state: r.true_final_state,
                    plan_final_states: r.plan_final_states.clone(),
                    pushes: r
                        .pushes
                        .iter()
                        .map(|p| PushJson {
                            rotate_ccw_deg: p.rotate_ccw_deg,
                            applied_ccw_deg: p.applied_ccw_deg,
                            true_state: p.true_state,
                            direction_true: p.direction_true,
                            reading: p.reading.as_ref().map(ReadingJson::from),
                            branch: p.branch,
                            failure: p.failure.map(FailureCause::as_str),
                            jerked: p.jerked,
                        })
                        .collect(),
                })
                .collect(),
        };
        crate::outln!("{}", serde_json::to_string_pretty(&json)?);
        return Ok(status);
    }
    crate::outln!(
        "{}: {} trials of the {} plan ({} pushes worst case, smallest margin ±{}) in the {} cell, seed {}",
        if several {
            plan.part.name.as_str()
        } else {
            part.name()
        },
        report.runs.len(),
        plan.sensor.kind,
        plan.length,
        degrees(plan.smallest_margin_deg),
        cell_name,
        args.seed
    );
    crate::outln!("  successes   {}", report.successes());
    if args.retries > 0 {
        let retried = report
            .runs
            .iter()
            .filter(|r| r.outcome == TrialOutcome::Recovered)
            .filter(|r| r.pushes.iter().any(|p| p.failure.is_some()))
            .count();
        crate::outln!(
            "  recovered   {} ({retried} after a failed push)",
            report.recovered()
        );
    } else {
        crate::outln!("  recovered   {}", report.recovered());
    }
    // Several parts: success is the right part and its state (or symmetry class).
    for (p, t) in plan.parts.iter().zip(&tallies) {
        crate::outln!(
            "    {}: {} of {} trials oriented ({} right away, {} after a re-plan or a retry)",
            p.name,
            t.successes + t.recovered,
            t.trials,
            t.successes,
            t.recovered
        );
    }
    let fails = failures(&report);
    if fails.is_empty() {
        crate::outln!("  failures    none");
    } else {
        let total: usize = fails.values().sum();
        let list: Vec<String> = fails.iter().map(|(c, n)| format!("{c} {n}")).collect();
        crate::outln!("  failures    {total}: {}", list.join(", "));
    }
    for r in report.runs.iter().filter(|r| r.outcome.cause().is_some()) {
        let detail = match &r.outcome {
            TrialOutcome::SensingAnomaly { anomalies } => {
                let list: Vec<String> = anomalies.iter().map(ToString::to_string).collect();
                format!(": {}", list.join("; "))
            }
            TrialOutcome::ReadingFitsNoBranch { reading, expected } => {
                let list: Vec<String> = expected.iter().map(ToString::to_string).collect();
                format!(": read {reading}, expected {}", list.join(" or "))
            }
            TrialOutcome::WrongFinalState if several => format!(
                ": {} ended on state {}, the plan says {:?}",
                plan.parts.get(r.part).map_or("?", |p| p.name.as_str()),
                r.true_final_state.map_or_else(
                    || "a state the plan does not know".to_owned(),
                    |s| s.to_string()
                ),
                r.plan_final_states.clone().unwrap_or_default()
            ),
            TrialOutcome::WrongFinalState => format!(
                ": ended on state {}, the plan says {:?}",
                r.true_final_state.map_or_else(
                    || "a state the plan does not know".to_owned(),
                    |s| s.to_string()
                ),
                r.plan_final_states.clone().unwrap_or_default()
            ),
            _ => String::new(),
        };
        let jerk = if r.pushes.iter().any(|p| p.jerked) {
            " (conveyor jerk)"
        } else {
            ""
        };
        crate::outln!(
            "    trial {:3}: {}{detail}{jerk}",
            r.trial,
            r.outcome.as_str()
        );
    }
    crate::outln!(
        "  pushes      mean {mean:.2}, max {max} (plan length {})",
        plan.length
    );
    crate::outln!(
        "  time        {:.1} s simulated, {:.2} s wall",
        report.sim_time_s(),
        report.wall_time_s
    );
    Ok(status)
}

/// The part file of a single part's trials.
fn part_path(args: &Args) -> &Path {
    args.parts.first().map_or(Path::new(""), PathBuf::as_path)
}

/// Loads `--plan` for several parts and checks it was made for them, in this order: as the
/// cell carries them (`mechanics`), or, for a plan that reads no force, the bare parts. Returns
/// the plan with the loaded parts' planner for its sensor (to re-plan).
fn load_multi_plan(
    path: &Path,
    parts: &[fo_geom::Part],
    mechanics: &[Mechanics],
) -> Result<(Plan, Planner)> {
    let name = || format!("--plan {}", path.display());
    let text = load::text(path, &name())?;
    let plan = Plan::from_json(&text).with_context(name)?;
    let sensor = plan.sensor.model().with_context(name)?;
    let planner = multi_planner(mechanics, sensor, plan.min_margin_deg).with_context(name)?;
    let bare;
    let replayed_by = if plan.part.hash == planner.part_hash() {
        &planner
    } else {
        let bare_mechanics: Vec<Mechanics> = parts.iter().map(Mechanics::new).collect();
        bare = multi_planner(&bare_mechanics, sensor, plan.min_margin_deg).with_context(name)?;
        if sensor.kind() == fo_plan::SensorKind::Force || plan.part.hash != bare.part_hash() {
            bail!(
                "{}: the plan was made for \"{}\" ({}), not for \"{}\" ({}){}",
                name(),
                plan.part.name,
                plan.part.hash,
                planner.part_name(),
                planner.part_hash(),
                if sensor.kind() == fo_plan::SensorKind::Force {
                    " (a force plan is made for the parts as the cell carries them, in the order given)"
                } else {
                    " (parts in the order given)"
                }
            );
        }
        &bare
    };
    replays_right(&plan, replayed_by, &plan.part.name, &name())?;
    Ok((plan, planner))
}

/// Refuses a plan (`--plan FILE`, named `flag`) that does not orient `what` when replayed in
/// the push model by `planner`, as fo plan made it: an edited file (a branch dropped, an
/// interval turned round, a wrong child) is refused here.
fn replays_right(plan: &Plan, planner: &Planner, what: &str, flag: &str) -> Result<()> {
    let report = fo_plan::verify(plan, planner, &fo_plan::VerifyConfig::default())
        .with_context(|| flag.to_owned())?;
    if let Some(first) = report.failures.first() {
        bail!(
            "{flag}: the plan does not orient {what} in the push model ({} of {} replays fail; first: {first})",
            report.failures.len(),
            report.runs
        );
    }
    Ok(())
}

/// Loads `--plan` and checks it was made for this part: the part as the cell carries it
/// (`mechanics`), or, for a plan that reads no force, the bare part (only force readings depend
/// on the mass). Returns the plan with the loaded part's planner for its sensor (to re-plan).
fn load_plan(
    path: &Path,
    part: &fo_geom::Part,
    mechanics: &Mechanics,
    cell: &CellConfig,
) -> Result<(Plan, Planner)> {
    let name = || format!("--plan {}", path.display());
    let text = load::text(path, &name())?;
    let plan = Plan::from_json(&text).with_context(name)?;
    let loaded = mechanics.part();
    let reads_force = plan.sensor.kind == fo_plan::SensorKind::Force;
    let for_loaded = plan.part.hash == loaded.content_hash();
    if for_loaded || (!reads_force && plan.part.hash == part.content_hash()) {
        // Re-plans keep the margin the plan was made with, and the centres of mass.
        let mut planner = if plan.centres_of_mass.is_empty() {
            planner(mechanics, plan.sensor.model()?, plan.min_margin_deg).with_context(name)?
        } else {
            let offsets: Vec<[f64; 2]> = plan.centres_of_mass.iter().map(|v| v.offset_mm).collect();
            let planner = Planner::for_offsets(mechanics, &offsets, plan.sensor.model()?)
                .and_then(|p| p.with_min_margin_rad(plan.min_margin_deg.to_radians()))
                .with_context(name)?;
            // Each centre of mass is the part with its centre of mass at that offset.
            if let Some((k, (v, p))) = plan
                .centres_of_mass
                .iter()
                .zip(planner.parts())
                .enumerate()
                .find(|(_, (v, p))| v.hash != p.hash || v.n != p.states.n)
            {
                bail!(
                    "{}: centres_of_mass[{k}] (offset {:?} mm) has hash {} and {} states, but the part with its centre of mass there has hash {} and {} states",
                    name(),
                    v.offset_mm,
                    v.hash,
                    v.n,
                    p.hash,
                    p.states.n
                );
            }
            planner
        };
        if let Some(intervals) = &plan.sensor.force_intervals {
            planner = planner
                .with_force_intervals(intervals.clone())
                .with_context(name)?;
        }
        let bare;
        let replayed_by = if for_loaded || planner.is_variants() {
            &planner
        } else {
            bare = Planner::new(&Mechanics::new(part), plan.sensor.model()?).with_context(name)?;
            &bare
        };
        replays_right(&plan, replayed_by, part.name(), &name())?;
        Ok((plan, planner))
    } else {
        let mass = if cell.added_mass_kg > 0.0 && plan.part.name == part.name() {
            format!(
                " (a force plan must be made for the part with the cell's {} kg added)",
                cell.added_mass_kg
            )
        } else {
            String::new()
        };
        bail!(
            "{}: the plan was made for part \"{}\" ({}), not for \"{}\" ({}){mass}",
            name(),
            plan.part.name,
            plan.part.hash,
            part.name(),
            loaded.content_hash()
        );
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command, SensorArg};

    #[test]
    fn parses_sim_flags() {
        let cli = Cli::try_parse_from([
            "fo",
            "sim",
            "p.toml",
            "--sensor",
            "force",
            "--tolerance",
            "0.3",
            "--trials",
            "5",
            "--cell",
            "paper",
            "--no-replan",
            "--json",
        ])
        .expect("parses");
        let Command::Sim(args) = cli.command else {
            panic!("expected sim")
        };
        assert_eq!(args.sensor, Some(SensorArg::Force));
        assert_eq!((args.trials, args.seed), (5, 1));
        assert_eq!(args.cell, "paper");
        assert!(args.no_replan && args.json);
    }

    #[test]
    fn a_plan_replaces_the_sensor_flags() {
        assert!(Cli::try_parse_from(["fo", "sim", "p.toml"]).is_err());
        assert!(Cli::try_parse_from(["fo", "sim", "p.toml", "--plan", "x.json"]).is_ok());
        assert!(
            Cli::try_parse_from([
                "fo", "sim", "p.toml", "--plan", "x.json", "--sensor", "force"
            ])
            .is_err()
        );
    }
}
