//! `fo sense LOG.mcap`: every push in an MCAP recording (a `fo sim --mcap` or `fo push --mcap`
//! log, or a real cell's rosbag2 recording): the WrenchStamped stream of one topic, split into
//! pushes (contact on → contact off, or a pause in the stream) as a live stream is, each push
//! observed as a trace is. A log fo wrote describes its sensor in its metadata; another
//! recording needs --fence-x-mm (and its rate comes from its time stamps unless given).

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow};
use fo_mcap::{WrenchMessage, WrenchReader};
use fo_sense::{FtSensor, Push, SegmentConfig, Segmenter, WrenchSample, trace};
use serde::Serialize;

use super::{Args, ObservationJson, configure, print_observation, to_json};

/// Samples read before the rate is estimated from their time stamps.
const RATE_SAMPLES: usize = 2000;

/// Whether `path` is an MCAP file: its name ends in `.mcap`, or it starts with the MCAP magic.
pub(super) fn is_mcap(path: &Path) -> Result<bool> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
    {
        return Ok(true);
    }
    let Ok(mut file) = std::fs::File::open(path) else {
        // The trace reader names the file and the problem.
        return Ok(false);
    };
    let mut magic = [0u8; 8];
    Ok(std::io::Read::read_exact(&mut file, &mut magic).is_ok() && fo_mcap::is_mcap_magic(&magic))
}

/// One push in JSON: the observation's fields and the push's place in the recording.
#[derive(Debug, Serialize)]
struct PushJson<'a> {
    push: usize,
    t_start_s: f64,
    t_end_s: f64,
    samples: usize,
    complete: bool,
    #[serde(flatten)]
    observation: ObservationJson<'a>,
}

fn sample_of(reader: &WrenchReader<impl std::io::Read>, m: &WrenchMessage) -> WrenchSample {
    WrenchSample {
        t_s: reader.seconds_since_start(m),
        force_n: m.message.force_n,
        torque_nm: m.message.torque_nm,
    }
}

/// Runs `fo sense LOG.mcap`.
pub(super) fn run(args: &Args, path: &Path) -> Result<ExitCode> {
    let name = path.display().to_string();
    let in_file = |e: fo_mcap::LogError| anyhow!("{name}: {e}");
    let mut reader = WrenchReader::open(path, args.topic.as_deref()).map_err(in_file)?;
    let mut head = Vec::new();
    while head.len() < RATE_SAMPLES {
        match reader.next_message().map_err(in_file)? {
            Some(m) => head.push(sample_of(&reader, &m)),
            None => break,
        }
    }
    let topic = reader.topic().unwrap_or("?").to_owned();
    // fo's logs describe their sensor and detector in the `fo` metadata record.
    let meta = reader.metadata().get("fo");
    let described = meta
        .and_then(|m| m.get("sensor"))
        .map(|json| {
            serde_json::from_str::<FtSensor>(json)
                .with_context(|| format!("{name}: metadata fo.sensor"))
        })
        .transpose()?;
    let smallest_jump_m = meta
        .and_then(|m| m.get("smallest_jump_m"))
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|j| j.is_finite() && *j > 0.0);
    let mut config = configure(args, described, || trace::estimate_rate_hz(&head), &name)?;
    config.smallest_jump_m = smallest_jump_m;
    let sensor = config.sensor.clone();
    let mut segmenter =
        Segmenter::new(&SegmentConfig::for_sense(config)).with_context(|| name.clone())?;
    if !args.json {
        crate::outln!(
            "{name}: topic {topic}, {:.0} Hz, fence at x = {} mm",
            sensor.sample_rate_hz,
            sensor.fence_sensor_x_m * 1e3
        );
    }
    let mut pushes = Vec::new();
    let mut emit = |p: Push| {
        if !args.json {
            print_push(&p);
        }
        pushes.push(p);
    };
    for s in &head {
        if let Some(p) = segmenter.push(s) {
            emit(p);
        }
    }
    while let Some(m) = reader.next_message().map_err(in_file)? {
        if let Some(p) = segmenter.push(&sample_of(&reader, &m)) {
            emit(p);
        }
    }
    if let Some(p) = segmenter.finish() {
        emit(p);
    }
    if let Some(cut) = reader.truncation() {
        eprintln!(
            "fo: warning: {name}: the file is cut short ({}): read to its last complete chunk, {} samples",
            cut.reason,
            reader.messages()
        );
    }
    if args.json {
        let json: Vec<PushJson<'_>> = pushes
            .iter()
            .map(|p| PushJson {
                push: p.index,
                t_start_s: p.start_t_s,
                t_end_s: p.end_t_s,
                samples: p.samples,
                complete: p.complete,
                observation: to_json(&p.observation),
            })
            .collect();
        crate::outln!("{}", serde_json::to_string_pretty(&json)?);
    } else if pushes.is_empty() {
        crate::outln!(
            "  no push: f_x never stayed above the contact threshold ({} samples)",
            reader.messages()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn print_push(push: &Push) {
    let progress = if push.complete {
        ""
    } else {
        " (in progress when the recording ended)"
    };
    crate::outln!(
        "push {}{progress}: t = {:.4}–{:.4} s, {} samples",
        push.index,
        push.start_t_s,
        push.end_t_s,
        push.samples
    );
    print_observation(&push.observation, !push.complete);
}
