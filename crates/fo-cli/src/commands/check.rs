//! `fo check`: the physics check — simulated pushes from facing angles over the circle,
//! compared with the push model, with agreement and force-ratio statistics.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use fo_geom::{Mechanics, Rotation};
use fo_sim::check::DEFAULT_MARGIN_RAD;
use fo_sim::{CheckReport, Pusher, SimConfig, check_angles, run_check};
use serde::Serialize;

use crate::args;
use crate::commands::push::direction_str;
use crate::load;

/// Flags of `fo check`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json).
    pub part: PathBuf,
    /// Number of facing angles, spread over the circle and kept 3° from basin boundaries and
    /// stable angles.
    #[arg(long, value_name = "N", default_value_t = 24, allow_negative_numbers = true,
          value_parser = args::count_usize::<1, { args::MAX_CHECK_ANGLES }>)]
    pub angles: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Least agreement (fraction of pushes, for final states, true and sensed directions)
    /// below which the command exits with status 2.
    #[arg(long, value_name = "R", default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = args::fraction)]
    pub require: f64,
}

#[derive(Debug, Serialize)]
struct RowJson {
    facing_deg: f64,
    model_state: usize,
    model_direction: Option<Rotation>,
    final_state: Option<usize>,
    direction_true: Option<Rotation>,
    direction_sensed: Option<Rotation>,
    force_ratio: Option<f64>,
    agrees: bool,
    error: Option<String>,
}

#[derive(Debug, Serialize)]
struct StatsJson {
    state: usize,
    direction: Rotation,
    count: usize,
    mean: f64,
    min: f64,
    max: f64,
}

#[derive(Debug, Serialize)]
struct CheckJson {
    part: String,
    angles: usize,
    state_agreement: f64,
    direction_agreement: f64,
    sensed_agreement: f64,
    agreement: f64,
    require: f64,
    passed: bool,
    force_ratio: Vec<StatsJson>,
    rows: Vec<RowJson>,
}

fn rows_json(pusher: &Pusher, report: &CheckReport) -> Vec<RowJson> {
    report
        .rows
        .iter()
        .map(|row| {
            let expected = pusher.model().push(row.facing_rad).ok();
            let r = row.result.as_ref().ok();
            RowJson {
                facing_deg: row.facing_rad.to_degrees(),
                model_state: expected.map_or(0, |e| e.state),
                model_direction: expected.and_then(|e| e.direction),
                final_state: r.map(|r| r.final_state),
                direction_true: r.and_then(|r| r.direction_true),
                direction_sensed: r.and_then(|r| r.direction_sensed),
                force_ratio: r.and_then(fo_sim::PushReport::force_ratio),
                agrees: r
                    .is_some_and(|r| r.state_agrees() && r.direction_agrees() && r.sensed_agrees()),
                error: row.result.as_ref().err().map(ToString::to_string),
            }
        })
        .collect()
}

/// Runs `fo check`.
pub fn run(args: &Args) -> Result<ExitCode> {
    if args.angles == 0 {
        bail!("--angles 0: must be at least 1");
    }
    if !(0.0..=1.0).contains(&args.require) {
        bail!(
            "--require {}: must be a fraction between 0 and 1",
            args.require
        );
    }
    let part = load::part(&args.part)?;
    let pusher = Pusher::with_matched_sensor(&Mechanics::new(&part), &SimConfig::default())?;
    let angles = check_angles(pusher.model(), args.angles, DEFAULT_MARGIN_RAD);
    let report = run_check(&pusher, &angles);
    let rows = rows_json(&pusher, &report);
    let agreement = report.agreement();
    let passed = agreement >= args.require;
    let stats: Vec<StatsJson> = report
        .force_ratio_stats()
        .iter()
        .map(|s| StatsJson {
            state: s.state,
            direction: s.direction,
            count: s.count,
            mean: s.mean,
            min: s.min,
            max: s.max,
        })
        .collect();
    if args.json {
        let out = CheckJson {
            part: part.name().to_owned(),
            angles: angles.len(),
            state_agreement: report.state_agreement(),
            direction_agreement: report.direction_agreement(),
            sensed_agreement: report.sensed_agreement(),
            agreement,
            require: args.require,
            passed,
            force_ratio: stats,
            rows,
        };
        crate::outln!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        crate::outln!(
            "{}: physics check, {} facing angles",
            part.name(),
            angles.len()
        );
        crate::outln!("  facing°   model       simulated   sensed  force/ideal");
        for r in &rows {
            let model = format!("{} {}", r.model_state, direction_str(r.model_direction));
            let sim = match (&r.error, r.final_state) {
                (Some(e), _) => format!("error: {e}"),
                (None, Some(s)) => format!("{s} {}", direction_str(r.direction_true)),
                (None, None) => "-".to_owned(),
            };
            let ratio = r
                .force_ratio
                .map_or_else(|| "-".to_owned(), |q| format!("{q:.4}"));
            let mark = if r.agrees { "" } else { "  DISAGREES" };
            crate::outln!(
                "  {:>7.2}   {model:<10}  {sim:<10}  {:<6}  {ratio}{mark}",
                r.facing_deg,
                direction_str(r.direction_sensed)
            );
        }
        crate::outln!(
            "  agreement: states {:.3}, directions {:.3}, sensed directions {:.3}",
            report.state_agreement(),
            report.direction_agreement(),
            report.sensed_agreement()
        );
        crate::outln!("  force before step ÷ ideal, per state and direction:");
        for s in &stats {
            crate::outln!(
                "    state {:>2} {:<3}  n = {:>2}  mean {:.4}  min {:.4}  max {:.4}",
                s.state,
                s.direction.as_str(),
                s.count,
                s.mean,
                s.min,
                s.max
            );
        }
    }
    if passed {
        Ok(ExitCode::SUCCESS)
    } else {
        crate::errln!(
            "fo: check failed: agreement {agreement:.3} is below the required {:.3}",
            args.require
        );
        Ok(ExitCode::from(2))
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    #[test]
    fn parses_check_flags_with_defaults() {
        let cli = Cli::try_parse_from(["fo", "check", "p.toml"]).expect("parses");
        let Command::Check(args) = cli.command else {
            panic!("expected check")
        };
        assert_eq!((args.angles, args.require, args.json), (24, 1.0, false));
        let cli = Cli::try_parse_from([
            "fo",
            "check",
            "p.toml",
            "--angles",
            "7",
            "--require",
            "0.9",
            "--json",
        ])
        .expect("parses");
        let Command::Check(args) = cli.command else {
            panic!("expected check")
        };
        assert_eq!((args.angles, args.require, args.json), (7, 0.9, true));
    }
}
