//! `report.svg`: the closed-loop trials of a `fo sim --json` report (paper §8; DESIGN.md
//! "Closed-loop trials"): the outcomes by cause, the pushes of every trial against the plan's
//! length, and, given the plan the trials ran, every reading per branch against the branch's
//! interval (force, or width for a diameter plan), readings that fit no branch apart.

use std::collections::{BTreeMap, HashMap};

use fo_geom::Rotation;
use fo_plan::{Node, Plan, SensorKind};
use plotters::prelude::*;
use serde::Deserialize;

use crate::chart::{
    ALERT, DrawResult, GOOD, direction_colour, label_font, legend, legend_box, legend_dot,
    legend_line, svg_string, tick_font, title_font,
};
use crate::svg::state_set;
use crate::{Figure, ShowError};

/// The format tag of the reports this version reads (`fo sim --json`).
pub const REPORT_FORMAT: &str = "fo-sim-report/1";

/// A `fo sim --json` report: the fields the figure reads (others are ignored).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SimReport {
    /// Always [`REPORT_FORMAT`].
    pub format: String,
    /// The part's name.
    pub part: String,
    /// The plan's sensor model.
    pub sensor: SensorKind,
    /// The plan's length (pushes, worst case).
    pub plan_length: usize,
    /// Number of trials.
    pub trials: usize,
    /// The seed of all the randomness.
    pub seed: u64,
    /// The cell the trials ran in.
    pub cell: CellName,
    /// Clean successes.
    pub successes: usize,
    /// Successes after a re-plan.
    pub recovered: usize,
    /// Failures by cause (`fo sim`'s cause names).
    pub failures: BTreeMap<String, usize>,
    /// Every trial.
    pub runs: Vec<TrialRun>,
    /// The plan the trials ran, when the report carries it (`fo sim --json` does).
    #[serde(default)]
    pub plan: Option<Plan>,
}

/// The cell of a report.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct CellName {
    /// Its name: a preset or a cell file.
    pub name: String,
}

/// One trial of a report.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TrialRun {
    /// Trial number.
    pub trial: usize,
    /// `success`, `recovered`, or the failure cause.
    pub outcome: String,
    /// Every push, in order.
    pub pushes: Vec<TrialPush>,
}

/// One push of a trial.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TrialPush {
    /// What the sensor read, if anything.
    pub reading: Option<TrialReading>,
    /// The branch of the plan node the reading took (`None`: it fit no branch, or the push
    /// was not made by the plan).
    pub branch: Option<usize>,
}

/// A reading as a report holds it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct TrialReading {
    /// Rotation direction; `None` for no step.
    pub direction: Option<Rotation>,
    /// Force before the step (N), for `force`.
    pub force_n: Option<f64>,
    /// Width across the fence (mm), for `diameter`.
    pub width_mm: Option<f64>,
}

/// How a trial ended, in three classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutcomeClass {
    /// Oriented as planned.
    Success,
    /// Oriented after a re-plan.
    Recovered,
    /// Failed (any cause).
    Failed,
}

impl TrialRun {
    /// The class of the trial's outcome.
    #[must_use]
    pub fn class(&self) -> OutcomeClass {
        match self.outcome.as_str() {
            "success" => OutcomeClass::Success,
            "recovered" => OutcomeClass::Recovered,
            _ => OutcomeClass::Failed,
        }
    }
}

impl SimReport {
    /// Parses a report's JSON and checks its format tag.
    pub fn from_json(text: &str) -> Result<Self, ShowError> {
        let figure = Figure::Report;
        let report: Self =
            serde_json::from_str(text).map_err(|source| ShowError::BadReport { figure, source })?;
        if report.format != REPORT_FORMAT {
            return Err(ShowError::UnsupportedReportFormat {
                figure,
                format: report.format,
            });
        }
        Ok(report)
    }
}

const RECOVERED: RGBColor = RGBColor(188, 189, 34);

fn class_colour(c: OutcomeClass) -> RGBColor {
    match c {
        OutcomeClass::Success => GOOD,
        OutcomeClass::Recovered => RECOVERED,
        OutcomeClass::Failed => ALERT,
    }
}

/// One branch with an interval, and the readings that took it.
struct Category {
    /// The push node's number and states, for the list under the chart.
    node: Option<(usize, String)>,
    label: String,
    interval: Option<[f64; 2]>,
    readings: Vec<(f64, Option<Rotation>)>,
}

/// The value of a reading that the third panel compares.
type ReadingValue = fn(&TrialReading) -> Option<f64>;

/// What the third panel compares: force or width (its axis label and value).
fn quantity(sensor: SensorKind) -> Option<(&'static str, ReadingValue)> {
    match sensor {
        SensorKind::Force => Some(("force before the step (N)", |r| r.force_n)),
        SensorKind::Diameter => Some(("width across the fence (mm)", |r| r.width_mm)),
        _ => None,
    }
}

fn interval_of(sensor: SensorKind, b: &fo_plan::Branch) -> Option<[f64; 2]> {
    match sensor {
        SensorKind::Force => b.force_n,
        SensorKind::Diameter => b.width_mm,
        _ => None,
    }
}

/// The branches of `plan` in depth-first order (push nodes numbered from 0, the root), and
/// the readings of the report along them: a trial's pushes follow the plan from its root by
/// their branches, until a reading fits no branch (the readings after it belong to a re-plan).
fn categories(report: &SimReport, plan: &Plan) -> Vec<Category> {
    let sensor = plan.sensor.kind;
    let Some((_, value)) = quantity(sensor) else {
        return Vec::new();
    };
    let mut cats = Vec::new();
    let mut index: HashMap<(usize, usize), usize> = HashMap::new();
    let mut number: HashMap<usize, usize> = HashMap::new();
    let mut stack = vec![&plan.root];
    while let Some(node) = stack.pop() {
        if let Node::Push(p) = node {
            let id = number.len();
            number.insert(std::ptr::from_ref(p) as usize, id);
            for (b, branch) in p.branches.iter().enumerate() {
                let dir = branch.direction.map_or("no step", Rotation::as_str);
                index.insert((std::ptr::from_ref(p) as usize, b), cats.len());
                cats.push(Category {
                    label: format!("n{id} {dir}"),
                    node: Some((id, state_set(&p.states))),
                    interval: interval_of(sensor, branch),
                    readings: Vec::new(),
                });
            }
            stack.extend(p.branches.iter().rev().map(|b| &b.node));
        }
    }
    let misfit = cats.len();
    cats.push(Category {
        label: "fits no branch".to_owned(),
        node: None,
        interval: None,
        readings: Vec::new(),
    });
    for run in &report.runs {
        let mut node = &plan.root;
        for push in &run.pushes {
            let Node::Push(p) = node else { break };
            let reading = push.reading.as_ref();
            let v = reading.and_then(value);
            let d = reading.and_then(|r| r.direction);
            match push.branch.filter(|&b| b < p.branches.len()) {
                Some(b) => {
                    if let (Some(v), Some(&k)) =
                        (v, index.get(&(std::ptr::from_ref(p) as usize, b)))
                    {
                        cats[k].readings.push((v, d));
                    }
                    node = &p.branches[b].node;
                }
                None => {
                    if let Some(v) = v {
                        cats[misfit].readings.push((v, d));
                    }
                    break;
                }
            }
        }
    }
    // Big plans: only the branches some reading took.
    if cats.len() > 40 {
        cats.retain(|c| !c.readings.is_empty());
    } else if cats[misfit].readings.is_empty() {
        cats.pop();
    }
    cats
}

/// `report.svg` of a `fo sim --json` report; with the `plan` its trials ran, the third panel
/// draws every reading against its branch's interval.
pub fn report_svg(report: &SimReport, plan: Option<&Plan>) -> Result<String, ShowError> {
    let figure = Figure::Report;
    if let Some(plan) = plan
        && (plan.part.name != report.part || plan.sensor.kind != report.sensor)
    {
        return Err(ShowError::PlanNotOfReport {
            figure,
            plan_part: plan.part.name.clone(),
            plan_sensor: plan.sensor.kind,
            report_part: report.part.clone(),
            report_sensor: report.sensor,
        });
    }
    svg_string(figure, (1100, 1180), |root| draw(root, report, plan))
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    report: &SimReport,
    plan: Option<&Plan>,
) -> DrawResult {
    let area = root.titled(
        &format!(
            "Trials of the {} plan for {} in the {} cell: {} trials, seed {}",
            report.sensor, report.part, report.cell.name, report.trials, report.seed
        ),
        title_font(),
    )?;
    let panels = area.split_evenly((3, 1));
    outcomes(&panels[0], report)?;
    pushes(&panels[1], report)?;
    readings(&panels[2], report, plan)
}

/// Panel 1: trials per outcome.
fn outcomes(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    report: &SimReport,
) -> DrawResult {
    let mut bars: Vec<(String, usize, OutcomeClass)> = vec![
        ("success".into(), report.successes, OutcomeClass::Success),
        (
            "recovered".into(),
            report.recovered,
            OutcomeClass::Recovered,
        ),
    ];
    bars.extend(
        report
            .failures
            .iter()
            .map(|(c, &n)| (c.clone(), n, OutcomeClass::Failed)),
    );
    let top = bars.iter().map(|b| b.1).max().unwrap_or(0).max(1) as f64 * 1.2;
    let k = bars.len();
    let labels: Vec<String> = bars.iter().map(|b| b.0.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .caption("Outcomes by cause", label_font())
        .build_cartesian_2d(-0.6f64..(k as f64 - 0.4), 0f64..top)?;
    chart
        .configure_mesh()
        .x_labels(k + 1)
        .x_label_formatter(&|v| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .disable_x_mesh()
        .y_desc("trials")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .draw()?;
    for (i, (_, n, class)) in bars.iter().enumerate() {
        let x = i as f64;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x - 0.3, 0.0), (x + 0.3, *n as f64)],
            class_colour(*class).filled(),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            n.to_string(),
            (x - 0.05, *n as f64 + 0.06 * top),
            tick_font(),
        )))?;
    }
    for class in [
        OutcomeClass::Success,
        OutcomeClass::Recovered,
        OutcomeClass::Failed,
    ] {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(match class {
                OutcomeClass::Success => "success",
                OutcomeClass::Recovered => "recovered (after a re-plan)",
                OutcomeClass::Failed => "failed (by cause)",
            })
            .legend(legend_box(class_colour(class).mix(1.0)));
    }
    legend(&mut chart)
}

/// Panel 2: pushes per trial against the plan's length.
fn pushes(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    report: &SimReport,
) -> DrawResult {
    let most = report
        .runs
        .iter()
        .map(|r| r.pushes.len())
        .max()
        .unwrap_or(0)
        .max(report.plan_length)
        .max(1);
    let count = report.runs.len().max(1);
    let mean = report.runs.iter().map(|r| r.pushes.len()).sum::<usize>() as f64 / count as f64;
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .caption(
            format!("Pushes per trial (mean {mean:.2}) against the plan length"),
            label_font(),
        )
        .build_cartesian_2d(-0.6f64..(count as f64 - 0.4), 0f64..(most as f64 * 1.35))?;
    chart
        .configure_mesh()
        .x_desc("trial")
        .y_desc("pushes")
        .x_label_formatter(&integer)
        .y_label_formatter(&integer)
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .disable_x_mesh()
        .draw()?;
    let half = 0.4f64.min(0.45);
    for run in &report.runs {
        let x = run.trial as f64;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x - half, 0.0), (x + half, run.pushes.len() as f64)],
            class_colour(run.class()).filled(),
        )))?;
    }
    let length = report.plan_length as f64;
    chart
        .draw_series(LineSeries::new(
            [(-0.6, length), (count as f64 - 0.4, length)],
            BLACK.stroke_width(2),
        ))?
        .label(format!("plan length {} (worst case)", report.plan_length))
        .legend(legend_line(BLACK));
    for class in [
        OutcomeClass::Success,
        OutcomeClass::Recovered,
        OutcomeClass::Failed,
    ] {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(match class {
                OutcomeClass::Success => "trial: success",
                OutcomeClass::Recovered => "trial: recovered",
                OutcomeClass::Failed => "trial: failed",
            })
            .legend(legend_box(class_colour(class).mix(1.0)));
    }
    legend(&mut chart)
}

/// An axis value as an integer, or nothing between integers.
fn integer(v: &f64) -> String {
    let k = v.round();
    if (v - k).abs() < 1e-6 {
        format!("{k:.0}")
    } else {
        String::new()
    }
}

/// A deterministic spread of the i-th point of a column in (−0.5, 0.5).
fn jitter(i: usize) -> f64 {
    (i as f64 * 0.618_033_988_75).fract() - 0.5
}

/// Panel 3: readings per branch against the branch's interval (or per push without a plan).
fn readings(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    report: &SimReport,
    plan: Option<&Plan>,
) -> DrawResult {
    let Some((what, value)) = quantity(report.sensor) else {
        area.draw(&Text::new(
            format!(
                "The {} plan reads no force or width: no readings to compare with intervals.",
                report.sensor
            ),
            (80, 60),
            label_font(),
        ))?;
        return Ok(());
    };
    let Some(plan) = plan else {
        return readings_by_push(area, report, what, value);
    };
    let cats = categories(report, plan);
    let k = cats.len().max(1);
    let (lo, hi) = cats
        .iter()
        .flat_map(|c| {
            c.interval
                .into_iter()
                .flatten()
                .chain(c.readings.iter().map(|r| r.0))
        })
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() {
        (0f64.min(lo), hi * 1.25 + 1e-9)
    } else {
        (0.0, 1.0)
    };
    let labels: Vec<String> = cats.iter().map(|c| c.label.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(70)
        .y_label_area_size(60)
        .caption(
            "Readings per branch against the plan's intervals",
            label_font(),
        )
        .build_cartesian_2d(-0.6f64..(k as f64 - 0.4), lo..hi)?;
    chart
        .configure_mesh()
        .x_labels((k + 1).min(41))
        .x_label_formatter(&|v| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .disable_x_mesh()
        .x_desc("branch: push node n (depth-first from the root n0) and the direction read")
        .y_desc(what)
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .draw()?;
    chart
        .draw_series(cats.iter().enumerate().filter_map(|(i, c)| {
            c.interval.map(|[a, b]| {
                let x = i as f64;
                Rectangle::new(
                    [(x - 0.3, a), (x + 0.3, b)],
                    RGBColor(127, 127, 127).mix(0.3).filled(),
                )
            })
        }))?
        .label("the branch's interval")
        .legend(legend_box(RGBColor(127, 127, 127).mix(0.3)));
    for d in Rotation::BOTH {
        chart
            .draw_series(cats.iter().enumerate().flat_map(|(i, c)| {
                c.readings
                    .iter()
                    .enumerate()
                    .filter(move |(_, r)| r.1 == Some(d))
                    .map(move |(j, r)| {
                        let colour = if c.interval.is_some() {
                            direction_colour(d)
                        } else {
                            ALERT
                        };
                        Circle::new((i as f64 + 0.5 * jitter(j), r.0), 3, colour.filled())
                    })
            }))?
            .label(format!("reading, {}", d.as_str().to_uppercase()))
            .legend(legend_dot(direction_colour(d)));
    }
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label("reading that fit no branch")
        .legend(legend_dot(ALERT));
    legend(&mut chart)?;
    // The push nodes' states, under the chart.
    let mut nodes: Vec<String> = cats
        .iter()
        .filter_map(|c| c.node.as_ref().map(|(id, s)| format!("n{id} {s}")))
        .collect();
    nodes.dedup();
    let mut line = String::from("states at the nodes: ");
    line.push_str(&nodes.join(", "));
    if line.chars().count() > 150 {
        line = line.chars().take(147).collect::<String>() + "…";
    }
    let (_, h) = area.dim_in_pixel();
    area.draw(&Text::new(line, (80, h as i32 - 16), tick_font()))?;
    Ok(())
}

/// Panel 3 without the plan: every reading by its push number.
fn readings_by_push(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    report: &SimReport,
    what: &str,
    value: ReadingValue,
) -> DrawResult {
    let points: Vec<(f64, f64, Option<Rotation>)> = report
        .runs
        .iter()
        .flat_map(|r| {
            r.pushes.iter().enumerate().filter_map(|(k, p)| {
                let reading = p.reading.as_ref()?;
                Some(((k + 1) as f64, value(reading)?, reading.direction))
            })
        })
        .collect();
    let most = points.iter().map(|p| p.0).fold(1.0, f64::max);
    let hi = points.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3) * 1.25;
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(60)
        .caption(
            "Readings by push (give the plan, fo show REPORT --plan PLAN.json, for its intervals)",
            label_font(),
        )
        .build_cartesian_2d(0.4f64..(most + 0.6), 0f64..hi)?;
    chart
        .configure_mesh()
        .x_desc("push of the trial")
        .y_desc(what)
        .x_label_formatter(&integer)
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .draw()?;
    for d in Rotation::BOTH {
        chart
            .draw_series(
                points
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| p.2 == Some(d))
                    .map(|(j, p)| {
                        Circle::new(
                            (p.0 + 0.4 * jitter(j), p.1),
                            3,
                            direction_colour(d).filled(),
                        )
                    }),
            )?
            .label(format!("reading, {}", d.as_str().to_uppercase()))
            .legend(legend_dot(direction_colour(d)));
    }
    legend(&mut chart)
}
