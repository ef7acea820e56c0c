//! `fo calibrate`: force intervals per state and direction from recorded pushes (MCAP logs of a
//! cell, `fo sim --mcap` logs, CSV traces), written as a readings file that `fo plan --readings`
//! and `fo sim --readings` plan with. Each push's final state comes from the log's `/fo/push`
//! event where it has one, else from its landing jump.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow, bail};
use fo_geom::{Mechanics, Part};
use fo_mcap::{EventDirection, LogError, PushEvent, TopicReader};
use fo_plan::{
    CalibrationConfig, ForceIntervals, PartRef, ReadingsFile, RecordedPush, Unfit, calibrate,
};
use fo_sense::{Observation, PushObserver, trace};

use crate::args;
use crate::commands::sense::recording::{Recording, is_mcap};
use crate::commands::sense::{StreamFlags, configure};
use crate::load;

/// Flags of `fo calibrate`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json).
    pub part: PathBuf,
    /// Recorded pushes: MCAP logs (every push in each) or CSV traces (one push each).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Write the readings file (TOML) here.
    #[arg(short = 'o', long = "output", value_name = "FILE.toml")]
    pub output: PathBuf,
    /// The WrenchStamped topic of the MCAP logs (default: each log's only one).
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// Fence face x = X in the sensor frame (mm, signed), for recordings that do not say.
    #[arg(long, value_name = "X", allow_hyphen_values = true, value_parser = args::fence_x_mm)]
    pub fence_x_mm: Option<f64>,
    /// Sample rate (Hz), for recordings that do not say (default: their time stamps).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true, value_parser = args::rate_hz)]
    pub rate_hz: Option<f64>,
    /// Share of future readings each interval is to hold, in (0, 1).
    #[arg(long, value_name = "P", default_value_t = 0.99, allow_hyphen_values = true, value_parser = args::open_fraction)]
    pub coverage: f64,
    /// Confidence that it does, in (0, 1).
    #[arg(long, value_name = "G", default_value_t = 0.95, allow_hyphen_values = true, value_parser = args::open_fraction)]
    pub confidence: f64,
    /// Take the final state of a push without a `/fo/push` event (a CSV trace, another cell's
    /// recording) from its landing jump, when one state alone lands with a jump near it.
    /// Off by default: the jump of a landing that follows an unstable edge's step is not the
    /// model's, and such pushes would be counted for the wrong state.
    #[arg(long)]
    pub states_from_jumps: bool,
    /// Fewest pushes of a state and direction to calibrate it (at least 2); fewer leave it to
    /// the model's interval.
    #[arg(long, value_name = "N", default_value_t = 5, allow_hyphen_values = true, value_parser = args::count_usize::<2, 1_000_000>)]
    pub min_pushes: usize,
}

/// The reading of one push to calibrate with: its direction, force and landing jump.
fn reading(obs: &Observation, state: Option<usize>) -> Option<RecordedPush> {
    let direction = obs.direction?;
    let force_n = obs.force_before_step_n?;
    let landing = obs.steps.iter().rev().find(|s| s.direction == direction)?;
    Some(RecordedPush {
        direction,
        force_n,
        jump_m: landing.jump_m,
        state,
    })
}

/// The `/fo/push` events of a log whose push was simulated (their true state is known), or
/// none if the log has no events.
fn simulated_events(path: &Path) -> Result<Vec<PushEvent>> {
    let mut reader = match TopicReader::<PushEvent, _>::open(path, Some("/fo/push")) {
        Ok(r) => r,
        Err(LogError::NoTopic { .. } | LogError::NoTopicOfType { .. }) => return Ok(Vec::new()),
        Err(e) => return Err(anyhow!("{}: {e}", path.display())),
    };
    let mut out = Vec::new();
    loop {
        match reader.next_message() {
            Ok(Some(m)) => {
                // Events of pushes that were made: a failed pick has no state, no motion and no
                // reading (and no stream). A push whose final state the plan does not know
                // (true state −1: a part whose centre of mass the cell moved) was made.
                let e = &m.message;
                let made = e.true_state >= 0
                    || e.true_direction != EventDirection::None
                    || e.direction != EventDirection::None
                    || e.force_n.is_finite();
                if made {
                    out.push(m.message);
                }
            }
            Ok(None) => break,
            Err(LogError::NoTopic { .. } | LogError::NoTopicOfType { .. }) => break,
            Err(e) => return Err(anyhow!("{}: {e}", path.display())),
        }
    }
    Ok(out)
}

/// The pushes of one input, with their final states where the input says.
fn pushes_of(
    path: &Path,
    args: &Args,
    part_name: &str,
    flags: &StreamFlags,
    out: &mut Vec<RecordedPush>,
) -> Result<usize> {
    let name = path.display().to_string();
    if is_mcap(path)? {
        let events = simulated_events(path)?;
        let mut rec = Recording::open(path, args.topic.as_deref(), flags)?;
        // fo's logs name their part: a log of another part calibrates nothing of this one.
        if let Some(logged) = rec.metadata_part()
            && logged != part_name
        {
            bail!("{name}: a log of part {logged:?}, not {part_name:?}");
        }
        let mut observations = Vec::new();
        while let Some((p, _)) = rec.next_push(false)? {
            observations.push(p.observation);
        }
        if let Some(w) = rec.truncation_warning() {
            crate::errln!("{w}");
        }
        // A log of fo's cell holds one event per simulated push, in order.
        let states: Vec<Option<usize>> = if events.len() == observations.len() {
            events
                .iter()
                .map(|e| usize::try_from(e.true_state).ok())
                .collect()
        } else {
            if !events.is_empty() {
                crate::errln!(
                    "fo: warning: {name}: {} push events for {} pushes: the events are not used",
                    events.len(),
                    observations.len()
                );
            }
            vec![None; observations.len()]
        };
        let before = out.len();
        out.extend(
            observations
                .iter()
                .zip(states)
                .filter_map(|(o, s)| reading(o, s)),
        );
        return Ok(observations.len() - (out.len() - before));
    }
    let recorded = trace::read_trace_path(path).with_context(|| name.clone())?;
    let config = configure(
        flags,
        recorded.sensor,
        || Ok(trace::estimate_rate_hz(&recorded.samples)),
        &name,
    )?;
    let mut observer = PushObserver::new(&config)?;
    for s in &recorded.samples {
        observer.push(s);
    }
    match reading(&observer.observation(), None) {
        Some(r) => {
            out.push(r);
            Ok(0)
        }
        None => Ok(1),
    }
}

/// The intervals of a readings file for `part`, to plan with (`--readings`).
pub fn readings_intervals(path: &Path, part: &Part) -> Result<ForceIntervals> {
    let name = || format!("--readings {}", path.display());
    let text = load::text(path, &name())?;
    let file: ReadingsFile = load::toml(&text, &name())?;
    file.intervals(&part.content_hash(), &path.display().to_string())
        .with_context(name)
}

/// Runs `fo calibrate`.
pub fn run(args: &Args) -> Result<ExitCode> {
    for (flag, v) in [
        ("--coverage", args.coverage),
        ("--confidence", args.confidence),
    ] {
        if !(v > 0.0 && v < 1.0) {
            bail!("{flag} {v}: must be more than 0 and less than 1");
        }
    }
    let inputs: Vec<(&str, &Path)> = std::iter::once(("part", args.part.as_path()))
        .chain(args.inputs.iter().map(|p| ("input", p.as_path())))
        .collect();
    load::distinct_outputs(&inputs, &[("-o", &args.output)])?;
    let part = load::part(&args.part)?;
    let mechanics = Mechanics::new(&part);
    let flags = StreamFlags {
        fence_x_mm: args.fence_x_mm,
        rate_hz: args.rate_hz,
        ..StreamFlags::default()
    };
    for (k, a) in args.inputs.iter().enumerate() {
        if args.inputs[..k].iter().any(|b| load::same_file(a, b)) {
            bail!(
                "{}: given twice (its pushes would count twice)",
                a.display()
            );
        }
    }
    let mut pushes = Vec::new();
    let mut unread = 0;
    for path in &args.inputs {
        unread += pushes_of(path, args, part.name(), &flags, &mut pushes)?;
    }
    let unknown = pushes.iter().filter(|p| p.state.is_none()).count();
    if !args.states_from_jumps && unknown > 0 {
        crate::errln!(
            "fo: warning: {unknown} push(es) have no final state of the part in their push event (no event, or a state the part file lacks): left out (--states-from-jumps takes it from the landing jump)"
        );
        pushes.retain(|p| p.state.is_some());
    }
    let config = CalibrationConfig {
        coverage: args.coverage,
        confidence: args.confidence,
        min_pushes: args.min_pushes,
        ..CalibrationConfig::default()
    };
    let calibration = calibrate(mechanics.push_model(), &pushes, &config)
        .with_context(|| args.part.display().to_string())?;
    let file = ReadingsFile::of(
        PartRef {
            name: part.name().to_owned(),
            hash: part.content_hash(),
        },
        &calibration,
    );
    let text = toml::to_string(&file)?;
    std::fs::write(&args.output, text).with_context(|| format!("-o {}", args.output.display()))?;
    let ideal = mechanics.ideal_forces()?;
    crate::outln!(
        "{}: {} pushes read from {} file(s); {} without a direction and force, {} fitting no state",
        part.name(),
        pushes.len() + unread,
        args.inputs.len(),
        unread,
        calibration.unfit.len()
    );
    crate::outln!("  state dir   pushes   mean (N)   interval (N)        model f (N)");
    for o in &calibration.observed {
        let f = ideal
            .get(o.state)
            .map_or(f64::NAN, |f| f.for_direction(o.direction));
        crate::outln!(
            "  {:5} {:4} {:7}   {:8.4}   [{:.4}, {:.4}]   {:.4}",
            o.state,
            o.direction,
            o.pushes,
            o.mean_n,
            o.lo_n,
            o.hi_n,
            f
        );
    }
    for &(s, d, n) in &calibration.unobserved {
        crate::outln!("  {s:5} {d:4} {n:7}   too few pushes: planned with the model's interval");
    }
    for u in calibration.unfit.iter().take(10) {
        crate::outln!("  unfit: {}", describe(u));
    }
    if calibration.unfit.len() > 10 {
        crate::outln!("  unfit: … {} more", calibration.unfit.len() - 10);
    }
    crate::outln!("wrote {}", args.output.display());
    Ok(ExitCode::SUCCESS)
}

fn describe(u: &Unfit) -> String {
    match u {
        Unfit::NoStateForJump {
            push,
            direction,
            jump_m,
        } => format!(
            "push {}: {direction}, jump {:+.2} mm: no state lands so",
            push + 1,
            jump_m * 1e3
        ),
        Unfit::Ambiguous {
            push,
            direction,
            jump_m,
            states,
        } => format!(
            "push {}: {direction}, jump {:+.2} mm: could be states {states:?}",
            push + 1,
            jump_m * 1e3
        ),
        Unfit::Impossible {
            push,
            state,
            direction,
        } => format!(
            "push {}: state {state} cannot be reached {direction}",
            push + 1
        ),
        Unfit::BadForce { push, force_n } => format!("push {}: force {force_n} N", push + 1),
        Unfit::Outlier {
            state,
            direction,
            force_n,
        } => format!(
            "state {state} {direction}: {force_n:.4} N is far from the state's other readings (left out)"
        ),
        _ => format!("{u:?}"),
    }
}
