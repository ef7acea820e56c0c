//! `fo sense`: the observation of one push from a force/torque trace (CSV), as text or JSON;
//! of every push in an MCAP recording ([`recording`]); or, with `--netft`, of every push in
//! the live stream of an ATI Net F/T ([`live`]).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use fo_geom::number::short;
use fo_sense::{Anomaly, FtSensor, NoiseModel, Observation, PushObserver, SenseConfig, trace};
use serde::Serialize;

use crate::args;

mod live;
pub(crate) mod recording;

/// Samples whose time steps give the rate of a trace that does not say it.
const RATE_FROM_SAMPLES: usize = 4096;

/// Flags of `fo sense`.
#[derive(Debug, clap::Args, PartialEq)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["trace", "netft"])))]
pub struct Args {
    /// Trace file: CSV with header t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm (sensor frame, one
    /// push), or an MCAP log with a geometry_msgs/msg/WrenchStamped topic (`fo sim --mcap`, a
    /// rosbag2 recording; every push in it is read). Give it or --netft.
    pub trace: Option<PathBuf>,
    /// With an MCAP log: the WrenchStamped topic to read (default: the log's only one).
    #[arg(long, value_name = "TOPIC", conflicts_with = "netft")]
    pub topic: Option<String>,
    /// Read the live stream of an ATI Net F/T (RDT over UDP) at HOST[:PORT] (port 49152 by
    /// default) instead of a trace: every push is printed as it ends. Stops at Ctrl-C (exit
    /// status 130) or after --duration.
    #[arg(long, value_name = "HOST[:PORT]")]
    pub netft: Option<String>,
    /// Fence face x = X in the sensor frame (mm, signed); required unless the trace describes
    /// its sensor (a `# sensor:` line, as `fo push --trace` writes); required with --netft.
    #[arg(long, value_name = "X", allow_hyphen_values = true, value_parser = args::fence_x_mm)]
    pub fence_x_mm: Option<f64>,
    /// Sample rate (Hz); default: the trace's sensor, else the trace's median time step; with
    /// --netft the device's RDT output rate, default 7000 (the Net F/T's top rate).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true, value_parser = args::rate_hz)]
    pub rate_hz: Option<f64>,
    /// Noise (standard deviation) of each force channel (N), for the jump threshold; default:
    /// the trace's sensor, else 0.02 until the stream's own noise is measured.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = args::non_negative)]
    pub force_noise_n: Option<f64>,
    /// Noise (standard deviation) of the torque about z (N·m), for the jump threshold;
    /// default: the trace's sensor, else 0.001 until the stream's own noise is measured.
    #[arg(long, value_name = "NM", allow_negative_numbers = true, value_parser = args::non_negative)]
    pub torque_noise_nm: Option<f64>,
    /// Print JSON instead of text (with --netft: one object per line, per push, then one for
    /// the stream).
    #[arg(long)]
    pub json: bool,
    /// With --netft: the device's counts per newton (its calibration; default 1000000).
    #[arg(long, value_name = "COUNTS", conflicts_with = "trace", allow_negative_numbers = true, value_parser = args::counts_per_unit)]
    pub counts_per_force: Option<f64>,
    /// With --netft: the device's counts per newton-metre (default 1000000).
    #[arg(long, value_name = "COUNTS", conflicts_with = "trace", allow_negative_numbers = true, value_parser = args::counts_per_unit)]
    pub counts_per_torque: Option<f64>,
    /// With --netft: set the device's software bias to its reading before streaming (tare the
    /// fence while nothing touches it).
    #[arg(long, conflicts_with = "trace")]
    pub tare: bool,
    /// With --netft: stop after this many seconds (default: at Ctrl-C).
    #[arg(long, value_name = "S", conflicts_with = "trace", allow_negative_numbers = true, value_parser = args::positive)]
    pub duration: Option<f64>,
    /// With --netft: keep the raw stream in this file: a CSV trace with a `# sensor:` line
    /// (`fo netft-sim` replays it), or, for a name ending in .mcap, a ROS 2 MCAP log
    /// (`/fo/wrench`; `fo sense` reads it back).
    #[arg(long, value_name = "FILE.csv|FILE.mcap", conflicts_with = "trace")]
    pub record: Option<PathBuf>,
    /// With --netft: a device that sends no record for this long is an error (s; default 2).
    #[arg(long, value_name = "S", conflicts_with = "trace", allow_negative_numbers = true, value_parser = args::positive)]
    pub timeout_s: Option<f64>,
    /// With --netft: a push ends when the part has let go of the fence for this long (s;
    /// default 0.2).
    #[arg(long, value_name = "S", conflicts_with = "trace", allow_negative_numbers = true, value_parser = args::positive)]
    pub hold_s: Option<f64>,
    /// With --netft: the rate the device's ft_sequence counts at (Hz; default --rate-hz). A
    /// Net F/T counts its internal samples: give its internal rate when its RDT output rate
    /// is lower.
    #[arg(long, value_name = "HZ", conflicts_with = "trace", allow_negative_numbers = true, value_parser = args::positive)]
    pub ft_sequence_hz: Option<f64>,
}

/// The JSON observation (field names are a stable interface).
#[derive(Debug, Serialize)]
pub(crate) struct ObservationJson<'a> {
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

pub(crate) fn to_json(obs: &Observation) -> ObservationJson<'_> {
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

pub(crate) fn finite(name: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        bail!("--{name}: {value} is not a finite number");
    }
    Ok(())
}

pub(crate) fn non_negative(name: &str, value: f64) -> Result<()> {
    finite(name, value)?;
    if value < 0.0 {
        bail!("--{name}: {value} is negative");
    }
    Ok(())
}

pub(crate) fn positive(name: &str, value: f64) -> Result<()> {
    finite(name, value)?;
    if value <= 0.0 {
        bail!("--{name}: {value} must be > 0");
    }
    Ok(())
}

fn newtons(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_owned(), |f| format!("{f:.4} N"))
}

fn print_text(name: &str, count: usize, sensor: &FtSensor, obs: &Observation) {
    crate::outln!(
        "push {name}: {count} samples at {} Hz, fence at x = {} mm",
        short(fo_geom::number::round_significant(sensor.sample_rate_hz, 6)),
        short(sensor.fence_sensor_x_m * 1e3)
    );
    print_observation(obs, false);
}

/// The observation's lines under a push's header line; `in_progress`: the push had not ended
/// (a live stream stopped during it), so no step yet is no flat push.
pub(crate) fn print_observation(obs: &Observation, in_progress: bool) {
    let direction = match obs.direction {
        Some(d) => d.as_str().to_owned(),
        None if obs.steps.is_empty() && in_progress => "none yet (no step so far)".to_owned(),
        None if obs.anomalies.contains(&Anomaly::NoContact) => "none (no contact)".to_owned(),
        None if obs.steps.is_empty() => "none (no step: the part met the fence flat)".to_owned(),
        None => "none (inconsistent steps)".to_owned(),
    };
    crate::outln!("  direction                    {direction}");
    crate::outln!(
        "  force before the final step  {}",
        newtons(obs.force_before_step_n)
    );
    crate::outln!(
        "  steady force after           {}",
        newtons(obs.force_after_n)
    );
    crate::outln!("  steps                        {}", obs.steps.len());
    for s in &obs.steps {
        crate::outln!(
            "    t = {:8.4} s  jump {:+8.2} mm  {}",
            s.t_s,
            s.jump_m * 1e3,
            s.direction
        );
    }
    if obs.anomalies.is_empty() {
        crate::outln!("  anomalies                    none");
    } else {
        crate::outln!("  anomalies                    {}", obs.anomalies.len());
        for a in &obs.anomalies {
            crate::outln!("    {a}");
        }
    }
}

/// Checks the sensor flags shared by both modes.
fn check_sensor_flags(args: &Args) -> Result<()> {
    use fo_sense::sensor::{MAX_FENCE_OFFSET_M, MAX_RATE_HZ, MIN_RATE_HZ};
    if let Some(x) = args.fence_x_mm {
        finite("fence-x-mm", x)?;
        if x.abs() > MAX_FENCE_OFFSET_M * 1e3 {
            bail!("--fence-x-mm {x}: the fence must be within 10 m of the sensor");
        }
    }
    if let Some(rate) = args.rate_hz {
        positive("rate-hz", rate)?;
        if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate) {
            bail!("--rate-hz {rate}: must be between {MIN_RATE_HZ} and {MAX_RATE_HZ} Hz");
        }
    }
    if let Some(v) = args.force_noise_n {
        non_negative("force-noise-n", v)?;
    }
    if let Some(v) = args.torque_noise_nm {
        non_negative("torque-noise-nm", v)?;
    }
    Ok(())
}

/// The flags describing the sensor of a recording (`fo sense`, `fo show`, `fo calibrate`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct StreamFlags {
    /// `--fence-x-mm`.
    pub fence_x_mm: Option<f64>,
    /// `--rate-hz`.
    pub rate_hz: Option<f64>,
    /// `--force-noise-n`.
    pub force_noise_n: Option<f64>,
    /// `--torque-noise-nm`.
    pub torque_noise_nm: Option<f64>,
}

impl Args {
    fn stream_flags(&self) -> StreamFlags {
        StreamFlags {
            fence_x_mm: self.fence_x_mm,
            rate_hz: self.rate_hz,
            force_noise_n: self.force_noise_n,
            torque_noise_nm: self.torque_noise_nm,
        }
    }
}

/// The detector configuration for a recording: the sensor it describes (`described`, from
/// a trace's `# sensor:` line or a log's metadata), else the flags, with the rate estimated
/// from the time stamps (`estimate`, called only then) if neither gives it. `name` is the
/// file, for errors.
pub(crate) fn configure(
    args: &StreamFlags,
    described: Option<FtSensor>,
    estimate: impl FnOnce() -> Result<Option<f64>>,
    name: &str,
) -> Result<SenseConfig> {
    // The recording's own sensor description, overridden flag by flag.
    let is_described = described.is_some();
    let mut sensor = described.unwrap_or_default();
    match args.fence_x_mm {
        Some(x) => sensor.fence_sensor_x_m = x * 1e-3,
        None if is_described => {}
        None => bail!("{name}: the recording does not say where the fence is: give --fence-x-mm"),
    }
    match args.rate_hz {
        Some(r) => sensor.sample_rate_hz = r,
        None if is_described => {}
        None => {
            sensor.sample_rate_hz = estimate()?.with_context(|| {
                format!("{name}: no two samples with increasing time: give --rate-hz")
            })?;
        }
    }
    if let Some(v) = args.force_noise_n {
        sensor.force_noise_n = v;
    }
    if let Some(v) = args.torque_noise_nm {
        sensor.torque_noise_nm = v;
    }
    // A rate estimated from the timestamps is checked as a flag would be.
    sensor.validate().with_context(|| {
        format!(
            "{name}: the sensor (a rate of {} Hz)",
            short(fo_geom::number::round_significant(sensor.sample_rate_hz, 6))
        )
    })?;
    // Without a description or noise flags the noise is a guess: the stream's own noise,
    // once measured, replaces it.
    let guessed = !is_described && args.force_noise_n.is_none() && args.torque_noise_nm.is_none();
    Ok(SenseConfig {
        noise_model: if guessed {
            NoiseModel::Stream
        } else {
            NoiseModel::Sensor
        },
        ..SenseConfig::for_sensor(sensor)
    })
}

/// Runs `fo sense`.
pub fn run(args: &Args) -> Result<ExitCode> {
    check_sensor_flags(args)?;
    let (Some(path), None) = (&args.trace, &args.netft) else {
        return live::run(args);
    };
    if recording::is_mcap(path)? {
        return recording::run(args, path);
    }
    if args.topic.is_some() {
        bail!(
            "--topic: only for an MCAP log ({} is a CSV trace)",
            path.display()
        );
    }
    let name = path.display().to_string();
    // Streamed: memory stays bounded however long the trace is.
    let mut reader = trace::open_trace_path(path).with_context(|| name.clone())?;
    let described = reader.sensor().cloned();
    // Without a rate, the first samples' time steps give it.
    let mut head = Vec::new();
    let config = configure(
        &args.stream_flags(),
        described,
        || {
            for sample in reader.by_ref().take(RATE_FROM_SAMPLES) {
                head.push(sample.with_context(|| name.clone())?);
            }
            if head.is_empty() {
                bail!(
                    "{name}: line {}: no samples after the header",
                    reader.line()
                );
            }
            Ok(trace::estimate_rate_hz(&head))
        },
        &name,
    )?;
    let mut observer = PushObserver::new(&config)?;
    let mut count = 0usize;
    for sample in &head {
        observer.push(sample);
        count += 1;
    }
    for sample in reader.by_ref() {
        observer.push(&sample.with_context(|| name.clone())?);
        count += 1;
    }
    if count == 0 {
        bail!(
            "{name}: line {}: no samples after the header",
            reader.line()
        );
    }
    let obs = observer.observation();
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&to_json(&obs))?);
    } else {
        print_text(&name, count, &config.sensor, &obs);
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
        assert_eq!(args.fence_x_mm, Some(-50.0));
        assert_eq!(args.rate_hz, Some(7000.0));
        assert_eq!(args.force_noise_n, None);
        assert!(args.json);
    }

    #[test]
    fn parses_live_flags_and_refuses_both_inputs() {
        let cli = Cli::try_parse_from([
            "fo",
            "sense",
            "--netft",
            "localhost:5000",
            "--fence-x-mm",
            "-50",
            "--tare",
            "--duration",
            "2.5",
            "--record",
            "r.csv",
        ])
        .expect("parses");
        let Command::Sense(args) = cli.command else {
            panic!("expected the sense subcommand")
        };
        assert_eq!(args.trace, None);
        assert_eq!(args.netft.as_deref(), Some("localhost:5000"));
        assert!(args.tare);
        assert_eq!(args.duration, Some(2.5));
        assert_eq!(args.record, Some("r.csv".into()));
        assert!(Cli::try_parse_from(["fo", "sense", "t.csv", "--netft", "h"]).is_err());
        assert!(Cli::try_parse_from(["fo", "sense", "t.csv", "--record", "r.csv"]).is_err());
        assert!(Cli::try_parse_from(["fo", "sense", "--json"]).is_err());
    }
}
