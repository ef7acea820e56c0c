//! `fo sense`: the observation of one push from a force/torque trace (CSV), as text or JSON.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use fo_sense::{Observation, SenseConfig, observe, trace};
use serde::Serialize;

/// Flags of `fo sense`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Trace file: CSV with header t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm (sensor frame, one push).
    pub trace: PathBuf,
    /// Fence face x = X in the sensor frame (mm, signed).
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub fence_x_mm: f64,
    /// Sample rate (Hz); default: from the trace's median time step.
    #[arg(long, value_name = "HZ")]
    pub rate_hz: Option<f64>,
    /// Noise (standard deviation) of each force channel (N), for the jump threshold.
    #[arg(long, value_name = "N", default_value_t = SenseConfig::default().force_noise_n)]
    pub force_noise_n: f64,
    /// Noise (standard deviation) of the torque about z (N·m), for the jump threshold.
    #[arg(long, value_name = "NM", default_value_t = SenseConfig::default().torque_noise_nm)]
    pub torque_noise_nm: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The JSON observation (field names are a stable interface).
#[derive(Debug, Serialize)]
struct ObservationJson<'a> {
    direction: Option<&'static str>,
    force_before_step_n: Option<f64>,
    force_after_n: Option<f64>,
    steps: Vec<StepJson>,
    anomalies: &'a [fo_sense::Anomaly],
}

#[derive(Debug, Serialize)]
struct StepJson {
    t_s: f64,
    jump_mm: f64,
    direction: &'static str,
}

fn to_json(obs: &Observation) -> ObservationJson<'_> {
    ObservationJson {
        direction: obs.direction.map(|d| d.as_str()),
        force_before_step_n: obs.force_before_step_n,
        force_after_n: obs.force_after_n,
        steps: obs
            .steps
            .iter()
            .map(|s| StepJson {
                t_s: s.t_s,
                jump_mm: s.jump_m * 1e3,
                direction: s.direction.as_str(),
            })
            .collect(),
        anomalies: &obs.anomalies,
    }
}

fn finite(name: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        bail!("--{name}: {value} is not a finite number");
    }
    Ok(())
}

fn non_negative(name: &str, value: f64) -> Result<()> {
    finite(name, value)?;
    if value < 0.0 {
        bail!("--{name}: {value} is negative");
    }
    Ok(())
}

fn positive(name: &str, value: f64) -> Result<()> {
    finite(name, value)?;
    if value <= 0.0 {
        bail!("--{name}: {value} must be > 0");
    }
    Ok(())
}

fn newtons(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_owned(), |f| format!("{f:.4} N"))
}

fn print_text(args: &Args, count: usize, rate_hz: f64, obs: &Observation) {
    println!(
        "push {}: {count} samples at {rate_hz:.0} Hz, fence at x = {} mm",
        args.trace.display(),
        args.fence_x_mm
    );
    let direction = match obs.direction {
        Some(d) => d.as_str().to_owned(),
        None if obs.steps.is_empty() => "none (no step: the part met the fence flat)".to_owned(),
        None => "none (inconsistent steps)".to_owned(),
    };
    println!("  direction                    {direction}");
    println!(
        "  force before the final step  {}",
        newtons(obs.force_before_step_n)
    );
    println!(
        "  steady force after           {}",
        newtons(obs.force_after_n)
    );
    println!("  steps                        {}", obs.steps.len());
    for s in &obs.steps {
        println!(
            "    t = {:8.4} s  jump {:+8.2} mm  {}",
            s.t_s,
            s.jump_m * 1e3,
            s.direction
        );
    }
    if obs.anomalies.is_empty() {
        println!("  anomalies                    none");
    } else {
        println!("  anomalies                    {}", obs.anomalies.len());
        for a in &obs.anomalies {
            println!("    {a}");
        }
    }
}

/// Runs `fo sense`.
pub fn run(args: &Args) -> Result<ExitCode> {
    finite("fence-x-mm", args.fence_x_mm)?;
    if let Some(rate) = args.rate_hz {
        positive("rate-hz", rate)?;
    }
    non_negative("force-noise-n", args.force_noise_n)?;
    non_negative("torque-noise-nm", args.torque_noise_nm)?;
    let samples =
        trace::read_csv_path(&args.trace).with_context(|| args.trace.display().to_string())?;
    let rate_hz = match args.rate_hz {
        Some(r) => r,
        None => trace::estimate_rate_hz(&samples).with_context(|| {
            format!(
                "{}: no two samples with increasing time: give --rate-hz",
                args.trace.display()
            )
        })?,
    };
    let config = SenseConfig {
        fence_x_m: args.fence_x_mm * 1e-3,
        sample_rate_hz: rate_hz,
        force_noise_n: args.force_noise_n,
        torque_noise_nm: args.torque_noise_nm,
        ..SenseConfig::default()
    };
    let obs = observe(&samples, &config)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&obs))?);
    } else {
        print_text(args, samples.len(), rate_hz, &obs);
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    #[test]
    fn parses_sense_flags() {
        let cli = Cli::try_parse_from([
            "fo",
            "sense",
            "t.csv",
            "--fence-x-mm",
            "-50",
            "--json",
            "--rate-hz",
            "7000",
        ])
        .expect("parses");
        let Command::Sense(args) = cli.command else {
            panic!("expected the sense subcommand")
        };
        assert_eq!(args.fence_x_mm, -50.0);
        assert_eq!(args.rate_hz, Some(7000.0));
        assert!(args.json);
        assert!(
            Cli::try_parse_from(["fo", "sense", "t.csv"]).is_err(),
            "--fence-x-mm is required"
        );
    }
}
