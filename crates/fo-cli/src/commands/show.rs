//! `fo show`: figures as SVG for a part (five figures), a plan, a push trace (CSV, or one push
//! of an MCAP log) or a `fo sim --json` report; the kind of file is read from its content (the
//! extension decides only where the content does not).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use fo_geom::{Mechanics, Part};
use fo_plan::Plan;
use fo_sense::trace;
use fo_show::{Figure, SimReport};

use crate::commands::sense::recording::Recording;
use crate::commands::sense::{StreamFlags, configure, finite, positive};

/// Flags of `fo show`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// A part file (.toml or .json), a plan (`fo plan -o`), a trace (CSV, one push), an MCAP
    /// log (`fo sim --mcap`, a rosbag2 recording; one push of it) or a `fo sim --json` report.
    pub input: PathBuf,
    /// Where to write: for a part the directory of its five figures (part.svg, radius.svg,
    /// push.svg, ranges.svg, forces.svg; default: the current directory), else the SVG file
    /// (default: the input's name with .svg, in the current directory).
    #[arg(short = 'o', long = "output", value_name = "DIR|FILE.svg")]
    pub output: Option<PathBuf>,
    /// For a part: the relative force tolerance of the intervals in forces.svg, in (0, 1)
    /// (default 0.4, as `fo plan --sensor force`).
    #[arg(long, value_name = "TOL", allow_hyphen_values = true, value_parser = crate::args::open_fraction)]
    pub tolerance: Option<f64>,
    /// For a trace: the fence face x = X in the sensor frame (mm, signed); required unless
    /// the trace describes its sensor (a `# sensor:` line).
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub fence_x_mm: Option<f64>,
    /// For a trace: the sample rate (Hz); default: the trace's sensor, else its median time
    /// step.
    #[arg(long, value_name = "HZ")]
    pub rate_hz: Option<f64>,
    /// For an MCAP log: the push to draw (1 = the first in the log; default 1).
    #[arg(long, value_name = "N")]
    pub push: Option<usize>,
    /// For an MCAP log: the WrenchStamped topic (default: the log's only one).
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// For a report: the plan its trials ran (`fo plan -o`, the file given to `fo sim
    /// --plan`), to draw the readings against the plan's intervals; default: the plan the
    /// report carries (`fo sim --json` writes it).
    #[arg(long, value_name = "PLAN.json")]
    pub plan: Option<PathBuf>,
}

/// The kinds of file `fo show` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Part,
    Plan,
    Trace,
    Report,
    Mcap,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Self::Part => "a part",
            Self::Plan => "a plan",
            Self::Trace => "a trace",
            Self::Report => "a report",
            Self::Mcap => "an MCAP log",
        }
    }
}

/// The start of every MCAP file.
const MCAP_MAGIC: &[u8] = b"\x89MCAP";

/// What the file is, from its content, else its extension.
fn detect(path: &Path, bytes: &[u8]) -> Result<Kind> {
    if bytes.starts_with(MCAP_MAGIC) {
        return Ok(Kind::Mcap);
    }
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let by_extension = match extension.as_deref() {
        Some("toml") => Some(Kind::Part),
        Some("csv") => Some(Kind::Trace),
        Some("mcap") => Some(Kind::Mcap),
        _ => None,
    };
    let none = || {
        anyhow::anyhow!(
            "{}: none of the files fo show draws: a part (TOML or JSON with `outline`), a plan (JSON, format fo-plan/1), a trace (CSV with header t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm) or a fo sim --json report (format fo-sim-report/1)",
            path.display()
        )
    };
    let Ok(text) = std::str::from_utf8(bytes) else {
        return by_extension.ok_or_else(none);
    };
    let text = text.trim_start_matches('\u{feff}');
    if text.trim_start().starts_with('{') {
        let value: serde_json::Value = match serde_json::from_str(text) {
            Ok(v) => v,
            Err(e) if extension.as_deref() == Some("json") => {
                bail!("{}: not valid JSON: {e}", path.display())
            }
            Err(_) => return by_extension.ok_or_else(none),
        };
        let format = value.get("format").and_then(serde_json::Value::as_str);
        return match format {
            Some(f) if f.starts_with("fo-plan/") => Ok(Kind::Plan),
            Some(f) if f.starts_with("fo-sim-report/") => Ok(Kind::Report),
            _ if value.get("outline").is_some() => Ok(Kind::Part),
            _ => Err(none()),
        };
    }
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'));
    if first.is_some_and(|l| l.starts_with("t_s,")) {
        return Ok(Kind::Trace);
    }
    let has_outline = text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("outline"));
    if has_outline {
        return Ok(Kind::Part);
    }
    by_extension.ok_or_else(none)
}

/// Only the flags of the file's kind.
fn check_flags(args: &Args, kind: Kind) -> Result<()> {
    let misplaced = [
        ("--tolerance", args.tolerance.is_some(), Kind::Part),
        ("--fence-x-mm", args.fence_x_mm.is_some(), Kind::Trace),
        ("--rate-hz", args.rate_hz.is_some(), Kind::Trace),
        ("--push", args.push.is_some(), Kind::Mcap),
        ("--topic", args.topic.is_some(), Kind::Mcap),
        ("--plan", args.plan.is_some(), Kind::Report),
    ];
    for (flag, given, applies) in misplaced {
        // The sensor flags serve a log as they serve a trace.
        let serves = kind == applies || (applies == Kind::Trace && kind == Kind::Mcap);
        if given && !serves {
            bail!(
                "{flag} applies to {}; {} is {}",
                applies.name(),
                args.input.display(),
                kind.name()
            );
        }
    }
    Ok(())
}

fn write(path: &Path, svg: &str) -> Result<()> {
    std::fs::write(path, svg).with_context(|| format!("writing {}", path.display()))?;
    crate::outln!("wrote {}", path.display());
    Ok(())
}

/// The output file of a one-figure input: `-o`, else the input's name with `.svg`.
fn output_file(args: &Args) -> PathBuf {
    args.output.clone().unwrap_or_else(|| {
        let stem = args
            .input
            .file_stem()
            .map_or_else(|| "figure".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{stem}.svg"))
    })
}

/// Runs `fo show`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let path = &args.input;
    let name = || path.display().to_string();
    if let Some(out) = &args.output
        && !out.is_dir()
    {
        let mut inputs = vec![("input", path.as_path())];
        inputs.extend(args.plan.as_deref().map(|p| ("--plan", p)));
        crate::load::distinct_outputs(&inputs, &[("-o", out)])?;
    }
    // An MCAP log is streamed later; anything else is read whole, capped.
    let bytes = if crate::commands::sense::recording::is_mcap(path)? {
        MCAP_MAGIC.to_vec()
    } else {
        crate::load::bytes(path, &name())?
    };
    let kind = detect(path, &bytes)?;
    check_flags(args, kind)?;
    match kind {
        Kind::Part => show_part(args),
        Kind::Plan => {
            let text = String::from_utf8_lossy(&bytes);
            let plan = Plan::from_json(&text).with_context(name)?;
            write(&output_file(args), &fo_show::tree::plan_svg(&plan)?)
        }
        Kind::Trace => show_trace(args),
        Kind::Report => {
            let text = String::from_utf8_lossy(&bytes);
            let report = SimReport::from_json(&text).with_context(name)?;
            let plan = match &args.plan {
                Some(p) => {
                    let text = crate::load::text(p, &format!("--plan {}", p.display()))?;
                    Some(
                        Plan::from_json(&text)
                            .with_context(|| format!("--plan {}", p.display()))?,
                    )
                }
                // A report of `fo sim --json` carries the plan its trials ran.
                None => report.plan.clone(),
            };
            let svg = fo_show::report::report_svg(&report, plan.as_ref()).with_context(name)?;
            write(&output_file(args), &svg)
        }
        Kind::Mcap => show_log(args),
    }?;
    Ok(ExitCode::SUCCESS)
}

fn show_part(args: &Args) -> Result<()> {
    // In (0, 1): --tolerance is range-checked as it is parsed.
    let tolerance = args.tolerance.unwrap_or(fo_plan::DEFAULT_FORCE_TOLERANCE);
    let part = Part::from_path(&args.input)?;
    let mechanics = Mechanics::new(&part);
    let dir = args.output.clone().unwrap_or_else(|| PathBuf::from("."));
    if dir
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        bail!(
            "-o {}: a part draws five figures; -o takes the directory they go in",
            dir.display()
        );
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let model = mechanics.push_model();
    let name = || args.input.display().to_string();
    for figure in Figure::OF_PART {
        let svg = match figure {
            Figure::Part => fo_show::part::part_svg(&mechanics),
            Figure::Radius => fo_show::radius::radius_svg(model, part.name()),
            Figure::Push => fo_show::push::push_svg(model, part.name()),
            Figure::Ranges => fo_show::ranges::ranges_svg(&mechanics),
            _ => fo_show::forces::forces_svg(&mechanics, tolerance),
        }
        .with_context(name)?;
        write(&dir.join(figure.file_name()), &svg)?;
    }
    Ok(())
}

/// The sensor flags of `fo show`, checked.
fn stream_flags(args: &Args) -> Result<StreamFlags> {
    if let Some(x) = args.fence_x_mm {
        finite("fence-x-mm", x)?;
    }
    if let Some(r) = args.rate_hz {
        positive("rate-hz", r)?;
    }
    Ok(StreamFlags {
        fence_x_mm: args.fence_x_mm,
        rate_hz: args.rate_hz,
        ..StreamFlags::default()
    })
}

fn title_of(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |f| f.to_string_lossy().into_owned(),
    )
}

/// A trace read as `fo sense` reads it: its own sensor description, flag by flag
/// overridden, else `--fence-x-mm` and the rate of its time stamps, the noise measured on the
/// stream.
fn show_trace(args: &Args) -> Result<()> {
    let path = &args.input;
    let name = path.display().to_string();
    let flags = stream_flags(args)?;
    let recorded = trace::read_trace_path(path).with_context(|| name.clone())?;
    let config = configure(
        &flags,
        recorded.sensor,
        || Ok(trace::estimate_rate_hz(&recorded.samples)),
        &name,
    )?;
    let svg = fo_show::trace::trace_svg(&recorded.samples, &config, &title_of(path))
        .with_context(|| name.clone())?;
    write(&output_file(args), &svg)
}

/// One push of an MCAP log, split out of the stream as `fo sense` splits it.
fn show_log(args: &Args) -> Result<()> {
    let path = &args.input;
    let want = args.push.unwrap_or(1);
    if want == 0 {
        bail!("--push 0: pushes are numbered from 1");
    }
    let mut rec = Recording::open(path, args.topic.as_deref(), &stream_flags(args)?)?;
    let mut found = 0;
    while let Some((p, samples)) = rec.next_push(true)? {
        found = p.index;
        if p.index == want {
            let title = format!("{want} of {}", title_of(path));
            let svg = fo_show::trace::trace_svg(&samples, &rec.config, &title)
                .with_context(|| rec.name.clone())?;
            return write(&output_file(args), &svg);
        }
    }
    if let Some(warning) = rec.truncation_warning() {
        crate::errln!("{warning}");
    }
    bail!(
        "--push {want}: {} has {found} push{}",
        rec.name,
        if found == 1 { "" } else { "es" }
    )
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use clap::Parser;

    use super::{Kind, detect};
    use crate::cli::{Cli, Command};

    #[test]
    fn parses_show_flags() {
        let cli = Cli::try_parse_from(["fo", "show", "r.json", "-o", "r.svg", "--plan", "p.json"])
            .expect("parses");
        let Command::Show(args) = cli.command else {
            panic!("expected show")
        };
        assert_eq!(args.output, Some("r.svg".into()));
        assert_eq!(args.plan, Some("p.json".into()));
        assert!(Cli::try_parse_from(["fo", "show"]).is_err());
    }

    #[test]
    fn the_content_decides_the_kind() {
        let p = Path::new("x.txt");
        let part =
            b"name = \"a\"\nmass_kg = 1\nfriction = 0.3\noutline = [[0, 0], [1, 0], [0, 1]]\n";
        assert_eq!(detect(p, part).ok(), Some(Kind::Part));
        let json_part = br#"{"name": "a", "outline": [[0, 0], [1, 0], [0, 1]]}"#;
        assert_eq!(detect(p, json_part).ok(), Some(Kind::Part));
        assert_eq!(
            detect(p, br#"{"format": "fo-plan/1"}"#).ok(),
            Some(Kind::Plan)
        );
        assert_eq!(
            detect(p, br#"{"format": "fo-sim-report/1"}"#).ok(),
            Some(Kind::Report)
        );
        assert_eq!(
            detect(
                p,
                b"# sensor: {}\nt_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n0,1,0,0,0,0,0\n"
            )
            .ok(),
            Some(Kind::Trace)
        );
        assert_eq!(detect(p, b"\x89MCAP0\r\n").ok(), Some(Kind::Mcap));
        // A part named .csv is a part; a broken TOML part is a part by its extension.
        assert_eq!(detect(Path::new("x.csv"), part).ok(), Some(Kind::Part));
        assert_eq!(
            detect(Path::new("x.toml"), b"name = ").ok(),
            Some(Kind::Part)
        );
        let markdown = b"# A part\n\n```toml\noutline = [[0, 0], [1, 0], [0, 1]]\n```\n";
        for bad in [&b"hello"[..], br#"{"a": 1}"#, b"\xff\xfe", markdown] {
            let err = detect(p, bad).expect_err("none of the kinds");
            assert!(
                err.to_string().contains("none of the files fo show draws"),
                "{err}"
            );
        }
    }
}
