//! `fo sense --netft HOST[:PORT]`: the live stream of an ATI Net F/T split into pushes, each
//! push's observation printed as it ends, the packet counts at the end; `--record` keeps the
//! raw stream as a trace.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Result, anyhow, bail};
use fo_netft::{
    Calibration, ClientConfig, LivePush, LiveSensor, NetFtClient, NetFtError, PacketCounts,
};
use fo_sense::{FtSensor, SegmentConfig, SenseConfig, WrenchSample, trace};
use serde::Serialize;

use super::{Args, ObservationJson, positive, print_observation, to_json};
use crate::interrupt;
use fo_geom::number::short;

/// Why the stream ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
enum Ended {
    /// `--duration` was reached.
    Duration,
    /// Ctrl-C.
    Interrupted,
    /// The device failed (silent, unreachable, a socket error).
    Error,
    /// Standard output was closed.
    OutputClosed,
}

impl Ended {
    fn as_str(self) -> &'static str {
        match self {
            Self::Duration => "by --duration",
            Self::Interrupted => "at Ctrl-C",
            Self::Error => "by an error",
            Self::OutputClosed => "as the output was closed",
        }
    }
}

/// The sensor described by the flags.
fn sensor_of(args: &Args) -> Result<FtSensor> {
    let Some(x_mm) = args.fence_x_mm else {
        bail!("--netft needs --fence-x-mm: where the fence face is in the sensor frame (mm)");
    };
    let mut sensor = FtSensor::default()
        .with_fence_sensor_x_m(x_mm * 1e-3)
        .with_sample_rate_hz(args.rate_hz.unwrap_or(fo_netft::NETFT_RATE_HZ));
    if let Some(v) = args.force_noise_n {
        sensor.force_noise_n = v;
    }
    if let Some(v) = args.torque_noise_nm {
        sensor.torque_noise_nm = v;
    }
    sensor.validate()?;
    Ok(sensor)
}

/// The raw stream kept as it arrives: a CSV trace (one line per sample), or a ROS 2 MCAP log
/// (`/fo/wrench`, stamped from the wall clock at the stream's start, the sensor in its `fo`
/// metadata as fo's own logs have it).
struct Recorder {
    path: PathBuf,
    out: RecorderOut,
}

enum RecorderOut {
    Csv(BufWriter<File>),
    Mcap {
        log: Box<fo_mcap::LogWriter<BufWriter<File>>>,
        wrench: fo_mcap::Channel<fo_mcap::WrenchStamped>,
        start_ns: u64,
    },
}

impl Recorder {
    fn create(path: &Path, sensor: &FtSensor) -> Result<Self> {
        let json = serde_json::to_string(sensor)?;
        let cannot =
            |e: &dyn std::fmt::Display| anyhow!("--record {}: cannot create: {e}", path.display());
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
        {
            let mut log = fo_mcap::LogWriter::create(path).map_err(|e| cannot(&e))?;
            log.metadata(
                "fo",
                std::collections::BTreeMap::from([("sensor".to_owned(), json)]),
            )
            .map_err(|e| cannot(&e))?;
            let wrench = log
                .channel("/fo/wrench", fo_mcap::Durability::Volatile)
                .map_err(|e| cannot(&e))?;
            let start_ns = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
            return Ok(Self {
                path: path.to_owned(),
                out: RecorderOut::Mcap {
                    log: Box::new(log),
                    wrench,
                    start_ns,
                },
            });
        }
        let file = File::create(path).map_err(|e| cannot(&e))?;
        let mut out = BufWriter::new(file);
        let header = trace::COLUMNS.join(",");
        let written = writeln!(out, "{} {json}\n{header}", trace::SENSOR_PREFIX);
        let recorder = Self {
            path: path.to_owned(),
            out: RecorderOut::Csv(out),
        };
        recorder.check(written)?;
        Ok(recorder)
    }

    fn check<E: std::fmt::Display>(&self, result: Result<(), E>) -> Result<()> {
        result.map_err(|e| anyhow!("--record {}: cannot write: {e}", self.path.display()))
    }

    /// One sample: a CSV row in the number format of [`trace::write_trace`] (shortest round
    /// trip), or a WrenchStamped message.
    fn write(&mut self, s: &WrenchSample) -> Result<()> {
        let (f, m) = (s.force_n, s.torque_nm);
        match &mut self.out {
            RecorderOut::Csv(out) => {
                let written = writeln!(
                    out,
                    "{},{},{},{},{},{},{}",
                    s.t_s, f.x, f.y, f.z, m.x, m.y, m.z
                );
                self.check(written)
            }
            RecorderOut::Mcap {
                log,
                wrench,
                start_ns,
            } => {
                let ns = *start_ns + (s.t_s.max(0.0) * 1e9).round() as u64;
                let message = fo_mcap::WrenchStamped {
                    header: fo_mcap::Header::at_ns(ns, "ft_sensor"),
                    force_n: f,
                    torque_nm: m,
                };
                let written = log.write(wrench, ns, &message);
                self.check(written)
            }
        }
    }

    fn finish(self) -> Result<()> {
        let path = self.path.clone();
        let done = match self.out {
            RecorderOut::Csv(mut out) => out.flush().map_err(|e| e.to_string()),
            RecorderOut::Mcap { log, .. } => log.finish().map(|_| ()).map_err(|e| e.to_string()),
        };
        done.map_err(|e| anyhow!("--record {}: cannot write: {e}", path.display()))
    }
}

/// Packet counts in JSON (field names are a stable interface).
#[derive(Debug, Serialize)]
struct PacketsJson {
    received: u64,
    samples: u64,
    lost: u64,
    duplicated: u64,
    reordered: u64,
    stale: u64,
    malformed: u64,
    first_malformed_len: Option<usize>,
    status_errors: u64,
    first_bad_status: Option<u32>,
    last_bad_status: Option<u32>,
}

impl From<&PacketCounts> for PacketsJson {
    fn from(c: &PacketCounts) -> Self {
        Self {
            received: c.received,
            samples: c.samples,
            lost: c.lost,
            duplicated: c.duplicated,
            reordered: c.reordered,
            stale: c.stale,
            malformed: c.malformed,
            first_malformed_len: c.first_malformed_len,
            status_errors: c.status_errors,
            first_bad_status: c.first_bad_status,
            last_bad_status: c.last_bad_status,
        }
    }
}

/// One push in JSON: `fo sense --json`'s fields and the push's place in the stream.
#[derive(Debug, Serialize)]
struct PushJson<'a> {
    kind: &'static str,
    push: usize,
    start_t_s: f64,
    end_t_s: f64,
    samples: usize,
    complete: bool,
    #[serde(flatten)]
    observation: ObservationJson<'a>,
    packets: PacketsJson,
}

/// The stream's summary in JSON, the last line.
#[derive(Debug, Serialize)]
struct StreamJson<'a> {
    kind: &'static str,
    device: &'a str,
    ended: Ended,
    wall_time_s: f64,
    pushes: usize,
    packets: PacketsJson,
    ft_steps_per_record: Option<f64>,
    error: Option<String>,
}

fn print_push(json: bool, p: &LivePush) -> Result<()> {
    let push = &p.push;
    if json {
        let line = PushJson {
            kind: "push",
            push: push.index,
            start_t_s: push.start_t_s,
            end_t_s: push.end_t_s,
            samples: push.samples,
            complete: push.complete,
            observation: to_json(&push.observation),
            packets: PacketsJson::from(&p.packets),
        };
        crate::outln!("{}", serde_json::to_string(&line)?);
        return Ok(());
    }
    let progress = if push.complete {
        ""
    } else {
        " (in progress when the stream ended)"
    };
    crate::outln!(
        "push {}{progress}: t = {:.4}–{:.4} s, {} samples",
        push.index,
        push.start_t_s,
        push.end_t_s,
        push.samples
    );
    print_observation(&push.observation, !push.complete);
    if p.packets.is_clean() {
        crate::outln!("  packets                      all in order");
    } else {
        crate::outln!("  packets                      {}", p.packets);
    }
    Ok(())
}

/// One line naming the flag for a device that failed.
fn device_error(arg: &str, e: &NetFtError, counts: &PacketCounts) -> anyhow::Error {
    match e {
        NetFtError::Silent {
            timeout_s,
            malformed,
            ..
        } if counts.samples == 0 && *malformed > 0 => anyhow!(
            "--netft {arg}: no record within {timeout_s} s, only {malformed} malformed packet(s)"
        ),
        NetFtError::Silent { timeout_s, .. } if counts.samples == 0 => {
            anyhow!("--netft {arg}: no answer within {timeout_s} s")
        }
        NetFtError::Silent { timeout_s, .. } => anyhow!(
            "--netft {arg}: the device stopped sending: no record for {timeout_s} s after {} samples",
            counts.samples
        ),
        NetFtError::Refused { .. } => {
            anyhow!("--netft {arg}: nothing listens there (port unreachable)")
        }
        e => anyhow!("--netft {arg}: {e}"),
    }
}

/// Checks an optional flag: finite and > 0.
fn positive_flag(name: &str, value: Option<f64>) -> Result<()> {
    value.map_or(Ok(()), |v| positive(name, v))
}

/// Runs `fo sense --netft`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let Some(arg) = args.netft.as_deref() else {
        bail!("give a trace file or --netft HOST[:PORT]");
    };
    positive_flag("duration", args.duration)?;
    positive_flag("timeout-s", args.timeout_s)?;
    positive_flag("hold-s", args.hold_s)?;
    positive_flag("ft-sequence-hz", args.ft_sequence_hz)?;
    if let Some(t) = args.timeout_s
        && t > 3600.0
    {
        bail!("--timeout-s {t}: at most 3600 s");
    }
    let sensor = sensor_of(args)?;
    let addr = fo_netft::resolve(arg).map_err(|e| anyhow!("--netft {arg}: {e}"))?;
    let defaults = ClientConfig::default();
    let client_config = ClientConfig {
        timeout_s: args.timeout_s.unwrap_or(defaults.timeout_s),
        calibration: Calibration {
            counts_per_force: args
                .counts_per_force
                .unwrap_or(defaults.calibration.counts_per_force),
            counts_per_torque: args
                .counts_per_torque
                .unwrap_or(defaults.calibration.counts_per_torque),
        },
        ft_sequence_rate_hz: args.ft_sequence_hz.unwrap_or(sensor.sample_rate_hz),
        ..defaults
    };
    let segment = SegmentConfig {
        hold_s: args.hold_s.unwrap_or(SegmentConfig::default().hold_s),
        ..SegmentConfig::for_sense(SenseConfig::for_sensor(sensor.clone()))
    };
    if let Some(path) = args.record.as_deref() {
        crate::load::distinct_outputs(&[], &[("--record", path)])?;
    }
    let mut recorder = args
        .record
        .as_deref()
        .map(|p| Recorder::create(p, &sensor))
        .transpose()?;
    interrupt::install()?;

    let client = NetFtClient::connect(addr, &client_config)
        .map_err(|e| device_error(arg, &e, &PacketCounts::default()))?;
    let mut live = LiveSensor::new(client, &segment)?;
    let started = Instant::now();
    let begun = if args.tare {
        live.client_mut().tare()
    } else {
        Ok(())
    }
    .and_then(|()| live.client_mut().start(0));
    if let Err(e) = begun {
        return Err(device_error(arg, &e, live.client().counts()));
    }
    // Printed once the device answers, so that a device that never does gets one line.
    let mut header = (!args.json).then(|| {
        format!(
            "streaming from {addr} at {} Hz, fence at x = {} mm{}",
            short(sensor.sample_rate_hz),
            short(sensor.fence_sensor_x_m * 1e3),
            if args.duration.is_some() {
                ""
            } else {
                " (Ctrl-C stops)"
            }
        )
    });

    let (ended, failure) = loop {
        if interrupt::requested() {
            break (Ended::Interrupted, None);
        }
        // Nobody reads the output any more (`fo sense --netft … | head`): stop streaming.
        if crate::out::closed() {
            break (Ended::OutputClosed, None);
        }
        if args
            .duration
            .is_some_and(|d| started.elapsed().as_secs_f64() >= d)
        {
            break (Ended::Duration, None);
        }
        match live.poll() {
            Ok(polled) => {
                if polled.sample.is_some()
                    && let Some(line) = header.take()
                {
                    crate::outln!("{line}");
                }
                if let (Some(rec), Some(s)) = (recorder.as_mut(), polled.sample.as_ref()) {
                    rec.write(s)?;
                }
                if let Some(push) = &polled.push {
                    print_push(args.json, push)?;
                }
            }
            Err(e) => break (Ended::Error, Some(e)),
        }
    };
    // Tell the device to stop; a failure matters only when nothing else went wrong.
    let stopped = live.client_mut().stop();
    if let Some(push) = live.finish() {
        print_push(args.json, &push)?;
    }
    let counts = *live.client().counts();
    let failure = failure.map(|e| device_error(arg, &e, &counts));
    let pushes = live.segmenter().pushes();
    let wall_time_s = started.elapsed().as_secs_f64();
    if counts.received == 0 && ended == Ended::Error {
        // Nothing came: the error line says it all.
    } else if args.json {
        let line = StreamJson {
            kind: "stream",
            device: arg,
            ended,
            wall_time_s,
            pushes,
            packets: PacketsJson::from(&counts),
            ft_steps_per_record: live.client().tracker().ft_steps_per_record(),
            error: failure.as_ref().map(|e| format!("{e:#}")),
        };
        crate::outln!("{}", serde_json::to_string(&line)?);
    } else {
        crate::outln!(
            "stream from {addr}: {wall_time_s:.2} s, ended {}; {pushes} push{}; {counts}",
            ended.as_str(),
            if pushes == 1 { "" } else { "es" }
        );
        // ft_sequence should advance by its rate over the sample rate per record.
        let expected = client_config.ft_sequence_rate_hz / sensor.sample_rate_hz;
        if let Some(steps) = live.client().tracker().ft_steps_per_record()
            && (steps / expected - 1.0).abs() > 0.01
        {
            crate::outln!(
                "  ft_sequence advanced {steps:.3} per record where {expected:.3} was expected: check --rate-hz and --ft-sequence-hz"
            );
        }
    }
    if let Some(rec) = recorder {
        rec.finish()?;
    }
    if let Some(e) = failure {
        return Err(e);
    }
    stopped.map_err(|e| device_error(arg, &e, &counts))?;
    Ok(match ended {
        Ended::Interrupted => ExitCode::from(interrupt::EXIT_INTERRUPTED),
        Ended::Duration | Ended::Error | Ended::OutputClosed => ExitCode::SUCCESS,
    })
}
