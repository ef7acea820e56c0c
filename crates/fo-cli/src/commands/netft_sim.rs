//! `fo netft-sim TRACE.csv`: a stand-in ATI Net F/T on loopback that answers the RDT protocol
//! by replaying a trace, so that `fo sense --netft` can be tried without hardware.

use std::net::{Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use fo_netft::{Calibration, DeviceStats, Faults, StandIn, StandInConfig};
use fo_sense::trace;

use super::sense::{non_negative, positive};
use crate::{args, interrupt};
use fo_geom::number::short;

/// Flags of `fo netft-sim`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Trace file to replay (CSV, as `fo sense` reads; `fo push --trace` writes one). One
    /// record per sample, in order, at the trace's rate; the unloaded sensor after it.
    pub trace: PathBuf,
    /// UDP port to listen on, on 127.0.0.1 (0: any free port; the line printed names it).
    #[arg(long, value_name = "P", default_value_t = fo_netft::rdt::DEFAULT_PORT, allow_negative_numbers = true, value_parser = args::port)]
    pub port: u16,
    /// Records per second of trace time (Hz); default: the trace's sensor, else its median
    /// time step.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true, value_parser = args::rate_hz)]
    pub rate_hz: Option<f64>,
    /// Replay this many times faster than real time (for tests); ft_sequence still counts
    /// trace samples.
    #[arg(long, value_name = "X", default_value_t = 1.0, allow_negative_numbers = true, value_parser = args::positive)]
    pub speed: f64,
    /// Replay the trace again after this many seconds of unloaded sensor, over and over
    /// (default: once per start, then the unloaded sensor).
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = args::non_negative)]
    pub repeat_gap_s: Option<f64>,
    /// Stop after this many seconds (default: at Ctrl-C).
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = args::positive)]
    pub duration: Option<f64>,
    /// Counts per newton of the records (default 1000000, as the Net F/T ships).
    #[arg(long, value_name = "COUNTS", allow_negative_numbers = true, value_parser = args::counts_per_unit)]
    pub counts_per_force: Option<f64>,
    /// Counts per newton-metre of the records (default 1000000).
    #[arg(long, value_name = "COUNTS", allow_negative_numbers = true, value_parser = args::counts_per_unit)]
    pub counts_per_torque: Option<f64>,
    /// Fault: fraction of records not sent (lost), in [0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.0, allow_negative_numbers = true, value_parser = args::fraction)]
    pub drop: f64,
    /// Fault: fraction of records sent twice, in [0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.0, allow_negative_numbers = true, value_parser = args::fraction)]
    pub duplicate: f64,
    /// Fault: fraction of records sent after the next one, in [0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.0, allow_negative_numbers = true, value_parser = args::fraction)]
    pub reorder: f64,
    /// Fault: fraction of records sent truncated (20 bytes), in [0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.0, allow_negative_numbers = true, value_parser = args::fraction)]
    pub short: f64,
    /// Fault: fraction of records with a non-zero status word (0x80000000), in [0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.0, allow_negative_numbers = true, value_parser = args::fraction)]
    pub bad_status: f64,
    /// Seed of the faults.
    #[arg(long, value_name = "S", default_value_t = 1, allow_negative_numbers = true, value_parser = args::seed)]
    pub seed: u64,
}

fn fraction(name: &str, v: f64) -> Result<()> {
    if !(0.0..=1.0).contains(&v) {
        bail!("--{name} {v}: must be a fraction in [0, 1]");
    }
    Ok(())
}

fn print_stats(s: &DeviceStats) {
    crate::outln!(
        "served {} request(s) ({} malformed{}): {} start, {} stop, {} bias; {} records made: dropped {}, duplicated {}, reordered {}, short {}, bad status {}{}",
        s.requests,
        s.malformed_requests,
        s.first_malformed
            .as_ref()
            .map_or_else(String::new, |e| format!(", the first: {e}")),
        s.starts,
        s.stops,
        s.biases,
        s.records,
        s.dropped,
        s.duplicated,
        s.reordered,
        s.short,
        s.bad_status,
        if s.send_errors > 0 {
            format!(", {} send errors", s.send_errors)
        } else {
            String::new()
        }
    );
}

/// Runs `fo netft-sim`.
pub fn run(args: &Args) -> Result<ExitCode> {
    use fo_sense::sensor::{MAX_RATE_HZ, MIN_RATE_HZ};
    if let Some(rate) = args.rate_hz {
        positive("rate-hz", rate)?;
        if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate) {
            bail!("--rate-hz {rate}: must be between {MIN_RATE_HZ} and {MAX_RATE_HZ} Hz");
        }
    }
    positive("speed", args.speed)?;
    if let Some(d) = args.duration {
        positive("duration", d)?;
    }
    if let Some(g) = args.repeat_gap_s {
        non_negative("repeat-gap-s", g)?;
    }
    for (name, v) in [
        ("drop", args.drop),
        ("duplicate", args.duplicate),
        ("reorder", args.reorder),
        ("short", args.short),
        ("bad-status", args.bad_status),
    ] {
        fraction(name, v)?;
    }
    let name = args.trace.display().to_string();
    let recorded = trace::read_trace_path(&args.trace).with_context(|| name.clone())?;
    let rate_hz = match (args.rate_hz, &recorded.sensor) {
        (Some(r), _) => r,
        (None, Some(sensor)) => sensor.sample_rate_hz,
        (None, None) => trace::estimate_rate_hz(&recorded.samples).with_context(|| {
            format!("{name}: no two samples with increasing time: give --rate-hz")
        })?,
    };
    if rate_hz * args.speed > fo_netft::device::MAX_SEND_RATE_HZ {
        bail!(
            "--speed {}: {} Hz × {} is more than {} records per second",
            short(args.speed),
            short(rate_hz),
            short(args.speed),
            fo_netft::device::MAX_SEND_RATE_HZ
        );
    }
    let defaults = Calibration::default();
    let config = StandInConfig {
        rate_hz,
        speed: args.speed,
        calibration: Calibration {
            counts_per_force: args.counts_per_force.unwrap_or(defaults.counts_per_force),
            counts_per_torque: args.counts_per_torque.unwrap_or(defaults.counts_per_torque),
        },
        faults: Faults {
            drop: args.drop,
            duplicate: args.duplicate,
            reorder: args.reorder,
            short: args.short,
            bad_status: args.bad_status,
            seed: args.seed,
        },
        repeat_gap_s: args.repeat_gap_s,
        ..StandInConfig::default()
    };
    let addr = SocketAddr::from((Ipv4Addr::LOCALHOST, args.port));
    let device = StandIn::bind(addr, &recorded.samples, config).map_err(|e| match e {
        fo_netft::NetFtError::Socket { source, .. } => anyhow!("--port {}: {source}", args.port),
        e => anyhow!("{name}: {e}"),
    })?;
    interrupt::install()?;
    crate::outln!(
        "listening on {}: {name}, {} samples at {} Hz{}{}",
        device.local_addr(),
        recorded.samples.len(),
        short(rate_hz),
        if args.speed == 1.0 {
            String::new()
        } else {
            format!(", sent {}× as fast", short(args.speed))
        },
        if args.duration.is_some() {
            ""
        } else {
            " (Ctrl-C stops)"
        }
    );
    // (Standard output is line-buffered: a reader waiting for this line has it now.)
    let started = Instant::now();
    let running = device.spawn();
    while !interrupt::requested()
        && !args
            .duration
            .is_some_and(|d| started.elapsed().as_secs_f64() >= d)
    {
        std::thread::sleep(Duration::from_millis(10));
    }
    let stats = running.stop()?;
    print_stats(&stats);
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    #[test]
    fn parses_netft_sim_flags() {
        let cli = Cli::try_parse_from([
            "fo",
            "netft-sim",
            "t.csv",
            "--port",
            "0",
            "--drop",
            "0.05",
            "--speed",
            "10",
        ])
        .expect("parses");
        let Command::NetftSim(args) = cli.command else {
            panic!("expected the netft-sim subcommand")
        };
        assert_eq!(args.port, 0);
        assert_eq!(args.drop, 0.05);
        assert_eq!(args.speed, 10.0);
        assert_eq!(args.reorder, 0.0);
        assert_eq!(args.rate_hz, None);
    }
}
