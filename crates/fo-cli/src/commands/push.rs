//! `fo push`: one simulated push of a part from a facing angle, compared with the push model.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use fo_geom::{Mechanics, Rotation};
use fo_sim::{CellLog, PushReport, Pusher, SimConfig};
use serde::Serialize;

use crate::{args, load};

/// Flags of `fo push`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json).
    pub part: PathBuf,
    /// Facing angle to push from (degrees): world +x in the part frame.
    #[arg(long, value_name = "PHI", allow_hyphen_values = true, value_parser = args::facing_deg)]
    pub facing_deg: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the simulated wrench samples to this CSV file (the format `fo sense` reads).
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// Write a ROS 2 MCAP log of the push (sensor samples, the part's pose, frames, the
    /// scene, the push event) to this file.
    #[arg(long, value_name = "FILE.mcap")]
    pub mcap: Option<PathBuf>,
    /// Seed of the simulated sensor's noise.
    #[arg(long, value_name = "S", default_value_t = 1, allow_negative_numbers = true, value_parser = args::seed)]
    pub seed: u64,
}

/// The JSON result of one push (field names are a stable interface).
#[derive(Debug, Serialize)]
struct PushJson {
    part: String,
    facing_deg: f64,
    final_state: usize,
    psi_deg: f64,
    direction_true: Option<Rotation>,
    direction_sensed: Option<Rotation>,
    force_before_step_n: Option<f64>,
    ideal_force_n: Option<f64>,
    sim_time_s: f64,
    wall_time_s: f64,
    model_state: usize,
    model_direction: Option<Rotation>,
    agrees: bool,
    sensed_force_before_step_n: Option<f64>,
    force_after_n: f64,
    sliding_friction_n: f64,
    landing_time_s: Option<f64>,
    steps: u64,
    patches: usize,
    samples: usize,
    anomalies: Vec<String>,
}

fn json_of(name: &str, r: &PushReport) -> PushJson {
    PushJson {
        part: name.to_owned(),
        facing_deg: r.facing_rad.to_degrees(),
        final_state: r.final_state,
        psi_deg: r.psi_rad.to_degrees(),
        direction_true: r.direction_true,
        direction_sensed: r.direction_sensed,
        force_before_step_n: r.force_before_step_n,
        ideal_force_n: r.ideal_force_n,
        sim_time_s: r.sim_time_s,
        wall_time_s: r.wall_time_s,
        model_state: r.expected.state,
        model_direction: r.expected.direction,
        agrees: r.state_agrees() && r.direction_agrees() && r.sensed_agrees(),
        sensed_force_before_step_n: r.observation.force_before_step_n,
        force_after_n: r.force_after_n,
        sliding_friction_n: r.sliding_friction_n,
        landing_time_s: r.landing_time_s,
        steps: r.steps,
        patches: r.patch_count,
        samples: r.samples.len(),
        anomalies: r
            .observation
            .anomalies
            .iter()
            .map(ToString::to_string)
            .collect(),
    }
}

/// `"cw"`, `"ccw"` or `"none"`.
pub fn direction_str(d: Option<Rotation>) -> &'static str {
    d.map_or("none", Rotation::as_str)
}

fn opt_n(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.4} N"))
}

/// Runs `fo push`.
pub fn run(args: &Args) -> Result<ExitCode> {
    if let Some(path) = &args.trace
        && path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
    {
        bail!(
            "--trace {}: a trace is CSV; write an MCAP log with --mcap",
            path.display()
        );
    }
    if !args.facing_deg.is_finite() {
        bail!(
            "--facing-deg {}: must be a finite number of degrees",
            args.facing_deg
        );
    }
    let outputs: Vec<(&str, &std::path::Path)> = [("--trace", &args.trace), ("--mcap", &args.mcap)]
        .into_iter()
        .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
        .collect();
    load::distinct_outputs(&[("part", &args.part)], &outputs)?;
    let part = load::part(&args.part)?;
    let config = SimConfig::default();
    let pusher = Pusher::with_matched_sensor(&Mechanics::new(&part), &config)?;
    let report = pusher
        .push_seeded(args.facing_deg.to_radians(), args.seed)
        .with_context(|| format!("push of {} from {}°", part.name(), args.facing_deg))?;
    if let Some(path) = &args.trace {
        let sensor = &pusher.config().sensor;
        fo_sim::fo_sense::trace::write_trace_path(path, &report.samples, Some(sensor))
            .with_context(|| format!("--trace {}", path.display()))?;
    }
    if let Some(path) = &args.mcap {
        let written = CellLog::for_pusher(path, &pusher).and_then(|mut log| {
            log.write_report(&report)?;
            log.finish().map(drop)
        });
        if let Err(e) = written {
            load::discard_partial(path);
            return Err(e).with_context(|| format!("--mcap {}: nothing kept", path.display()));
        }
    }
    if args.json {
        crate::outln!(
            "{}",
            serde_json::to_string_pretty(&json_of(part.name(), &report))?
        );
        return Ok(ExitCode::SUCCESS);
    }
    let r = &report;
    let mark = |ok: bool| if ok { "agrees" } else { "DISAGREES" };
    crate::outln!("{}: push from facing {:.2}°", part.name(), args.facing_deg);
    crate::outln!(
        "  final state     {} (ψ = {:.2}°); model {}: {}",
        r.final_state,
        r.psi_rad.to_degrees(),
        r.expected.state,
        mark(r.state_agrees())
    );
    crate::outln!(
        "  direction       true {}, sensed {}; model {}: {}",
        direction_str(r.direction_true),
        direction_str(r.direction_sensed),
        direction_str(r.expected.direction),
        mark(r.direction_agrees() && r.sensed_agrees())
    );
    let ratio = r
        .force_ratio()
        .map_or_else(|| "-".to_owned(), |q| format!("{q:.4}"));
    crate::outln!(
        "  before landing  {} (sensed {}), ideal {}: ratio {ratio}",
        opt_n(r.force_before_step_n),
        opt_n(r.observation.force_before_step_n),
        opt_n(r.ideal_force_n)
    );
    crate::outln!(
        "  after landing   {:.4} N (μ·m·g = {:.4} N)",
        r.force_after_n,
        r.sliding_friction_n
    );
    crate::outln!(
        "  time            {:.3} s simulated ({} steps, {} patches), {:.3} s wall",
        r.sim_time_s,
        r.steps,
        r.patch_count,
        r.wall_time_s
    );
    for a in &r.observation.anomalies {
        crate::outln!("  sensing anomaly: {a}");
    }
    if let Some(path) = &args.trace {
        crate::outln!("  wrote {} samples to {}", r.samples.len(), path.display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    #[test]
    fn parses_push_flags() {
        let cli = Cli::try_parse_from([
            "fo",
            "push",
            "p.toml",
            "--facing-deg",
            "-12.5",
            "--json",
            "--seed",
            "9",
        ])
        .expect("parses");
        let Command::Push(args) = cli.command else {
            panic!("expected push")
        };
        assert_eq!(
            (args.facing_deg, args.json, args.seed, args.trace),
            (-12.5, true, 9, None)
        );
    }

    #[test]
    fn facing_angle_is_required() {
        assert!(Cli::try_parse_from(["fo", "push", "p.toml"]).is_err());
    }
}
