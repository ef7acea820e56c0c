//! `fo sense LOG.mcap`: every push in an MCAP recording (a `fo sim --mcap` or `fo push --mcap`
//! log, or a real cell's rosbag2 recording): the WrenchStamped stream of one topic, split into
//! pushes (contact on → contact off, or a pause in the stream) as a live stream is, each push
//! observed as a trace is. A log fo wrote describes its sensor in its metadata; another
//! recording needs --fence-x-mm (and its rate comes from its time stamps unless given).

use std::collections::VecDeque;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow};
use fo_mcap::{WrenchMessage, WrenchReader};
use fo_sense::{FtSensor, Push, SegmentConfig, Segmenter, SenseConfig, WrenchSample, trace};
use serde::Serialize;

use super::{Args, ObservationJson, StreamFlags, configure, print_observation, to_json};

/// Samples read before the rate is estimated from their time stamps.
const RATE_SAMPLES: usize = 2000;

/// Whether `path` is an MCAP file: its name ends in `.mcap`, or it is a regular file that starts
/// with the MCAP magic. A pipe or a device (`/dev/stdin`) is not looked into: what is read from
/// it to look is gone for the reader that follows.
pub(crate) fn is_mcap(path: &Path) -> Result<bool> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
    {
        return Ok(true);
    }
    // Asked of the path, not of an open file: opening a pipe waits for its writer, and
    // closing it again would leave the reader that follows waiting for another.
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return Ok(false);
    }
    let Ok(mut file) = File::open(path) else {
        // The trace reader names the file and the problem.
        return Ok(false);
    };
    let mut magic = [0u8; 8];
    Ok(std::io::Read::read_exact(&mut file, &mut magic).is_ok() && fo_mcap::is_mcap_magic(&magic))
}

/// An MCAP recording being split into pushes.
pub(crate) struct Recording {
    /// The file, as the user named it.
    pub name: String,
    /// The topic read.
    pub topic: String,
    /// How its pushes are observed.
    pub config: SenseConfig,
    reader: WrenchReader<BufReader<File>>,
    head: VecDeque<WrenchSample>,
    segmenter: Segmenter,
    pre_roll_s: f64,
    /// The segmenter's hold: a longer pause in the stream ends a push (s).
    hold_s: f64,
    /// Samples of the push in progress (and the pre-roll before it), when kept.
    kept: VecDeque<WrenchSample>,
    ended: bool,
}

impl Recording {
    /// Opens `path` (its `topic`, or its only WrenchStamped one) for reading with the sensor
    /// of its metadata or of `flags`.
    pub fn open(path: &Path, topic: Option<&str>, flags: &StreamFlags) -> Result<Self> {
        let name = path.display().to_string();
        let in_file = |e: fo_mcap::LogError| anyhow!("{name}: {e}");
        let mut reader = WrenchReader::open(path, topic).map_err(in_file)?;
        let mut head = VecDeque::new();
        while head.len() < RATE_SAMPLES {
            match reader.next_message().map_err(in_file)? {
                Some(m) => head.push_back(sample_of(&reader, &m)),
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
        let samples: Vec<WrenchSample> = head.iter().copied().collect();
        let mut config = configure(
            flags,
            described,
            || Ok(trace::estimate_rate_hz(&samples)),
            &name,
        )?;
        config.smallest_jump_m = smallest_jump_m;
        let segment = SegmentConfig::for_sense(config.clone());
        let segmenter = Segmenter::new(&segment).with_context(|| name.clone())?;
        Ok(Self {
            name,
            topic,
            config,
            reader,
            head,
            segmenter,
            pre_roll_s: segment.pre_roll_s,
            hold_s: segment.hold_s,
            kept: VecDeque::new(),
            ended: false,
        })
    }

    /// The next push and, with `keep`, its samples (from its pre-roll to its last sample);
    /// `None` at the end of the recording.
    pub fn next_push(&mut self, keep: bool) -> Result<Option<(Push, Vec<WrenchSample>)>> {
        loop {
            let sample = match self.head.pop_front() {
                Some(s) => s,
                None if self.ended => return Ok(None),
                None => match self
                    .reader
                    .next_message()
                    .map_err(|e| anyhow!("{}: {e}", self.name))?
                {
                    Some(m) => sample_of(&self.reader, &m),
                    None => {
                        self.ended = true;
                        let last = self.segmenter.finish();
                        // fo writes a push's samples once the push is over, so a whole fo log
                        // ends with its last push, not during it.
                        let whole =
                            self.metadata_part().is_some() && self.reader.truncation().is_none();
                        return Ok(last.map(|mut p| {
                            p.complete |= whole;
                            let samples = self.take(&p, None);
                            (p, samples)
                        }));
                    }
                },
            };
            let ended = self.segmenter.push(&sample);
            if let Some(p) = ended {
                let samples = if keep {
                    self.take(&p, Some(sample))
                } else {
                    Vec::new()
                };
                return Ok(Some((p, samples)));
            }
            if keep {
                self.kept.push_back(sample);
                if !self.segmenter.in_push() {
                    // Only the pre-roll is kept between pushes.
                    while self
                        .kept
                        .front()
                        .is_some_and(|s| sample.t_s - s.t_s > self.pre_roll_s)
                    {
                        self.kept.pop_front();
                    }
                }
            }
        }
    }

    /// The samples of push `p` out of those kept; `next`, the sample that ended it, belongs
    /// to it unless it came after a pause (then it starts what follows).
    fn take(&mut self, p: &Push, next: Option<WrenchSample>) -> Vec<WrenchSample> {
        let from = p.start_t_s - self.pre_roll_s - 1e-9;
        let mut samples: Vec<WrenchSample> =
            self.kept.drain(..).filter(|s| s.t_s >= from).collect();
        if let Some(s) = next {
            if s.t_s - samples.last().map_or(s.t_s, |l| l.t_s) <= self.hold_s {
                samples.push(s);
            } else {
                self.kept.push_back(s);
            }
        }
        samples
    }

    /// The part a fo log names in its `fo` metadata record.
    pub fn metadata_part(&self) -> Option<&str> {
        self.reader
            .metadata()
            .get("fo")
            .and_then(|m| m.get("part"))
            .map(String::as_str)
    }

    /// Samples read so far.
    pub fn samples_read(&self) -> u64 {
        self.reader.messages()
    }

    /// The warning for a file cut short, once the recording has ended.
    pub fn truncation_warning(&self) -> Option<String> {
        self.reader.truncation().map(|cut| {
            format!(
                "fo: warning: {}: the file is cut short ({}): read to its last complete chunk, {} samples",
                self.name,
                cut.reason,
                self.reader.messages()
            )
        })
    }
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
    let mut rec = Recording::open(path, args.topic.as_deref(), &args.stream_flags())?;
    if !args.json {
        crate::outln!(
            "{}: topic {}, {:.0} Hz, fence at x = {} mm",
            rec.name,
            rec.topic,
            rec.config.sensor.sample_rate_hz,
            rec.config.sensor.fence_sensor_x_m * 1e3
        );
    }
    let mut pushes = Vec::new();
    while let Some((p, _)) = rec.next_push(false)? {
        if !args.json {
            print_push(&p);
        }
        pushes.push(p);
    }
    if let Some(warning) = rec.truncation_warning() {
        crate::errln!("{warning}");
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
            rec.samples_read()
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
