//! `trace.svg`: one push from the wrench samples of a fence-mounted force/torque sensor
//! (paper §7.1, §8.4): the contact location along the fence y = (x_f·f_y − m_z)/f_x (eq. 5–6,
//! [`fo_sense::contact_location_m`]) and the force f_x over time, with what the
//! [`PushObserver`] made of them: the steps (coloured by direction), the window the force
//! before the final step was averaged over and that force, the steady force after, and the
//! anomalies (marked at their time and listed).
//!
//! The samples may come from any source (a CSV trace, a log, a live stream kept in memory):
//! the figure takes a slice of [`WrenchSample`]s and the [`SenseConfig`] (sensor, fence, rate)
//! to read them with.

use fo_sense::{Anomaly, PushObserver, SenseConfig, WrenchSample, contact_location_m};
use plotters::prelude::*;

use crate::chart::{
    ALERT, DrawResult, GOOD, GREY, direction_colour, label_font, legend_at, legend_box,
    legend_line, svg_string, tick_font, title_font,
};
use crate::{Figure, ShowError};

/// Lines of the anomaly list under the charts, at most.
const MAX_LISTED: usize = 6;

/// The time of an anomaly that happened at one time (s).
fn anomaly_time(a: &Anomaly) -> Option<f64> {
    match a {
        Anomaly::ContactLost { t_s, .. }
        | Anomaly::JumpAtContactStart { t_s, .. }
        | Anomaly::TimeWentBackwards { t_s, .. }
        | Anomaly::TimeGap { t_s, .. }
        | Anomaly::Rebound { t_s, .. }
        | Anomaly::LowConfidence { t_s, .. }
        | Anomaly::EndedDuringStep { t_s }
        | Anomaly::NoForceBeforeStep { t_s }
        | Anomaly::MergedSteps { t_s, .. }
        | Anomaly::UnsteadyForce { t_s, .. } => Some(*t_s),
        _ => None,
    }
}

/// What the figure draws besides the samples.
struct Read {
    obs: fo_sense::Observation,
    window_s: Option<[f64; 2]>,
}

/// `trace.svg` of one push's samples read with `config`; `name` names the push in the title
/// (e.g. the trace's file name).
pub fn trace_svg(
    samples: &[WrenchSample],
    config: &SenseConfig,
    name: &str,
) -> Result<String, ShowError> {
    let figure = Figure::Trace;
    if samples.is_empty() {
        return Err(ShowError::EmptyTrace { figure });
    }
    let mut observer =
        PushObserver::new(config).map_err(|source| ShowError::Sense { figure, source })?;
    for s in samples {
        observer.push(s);
    }
    let read = Read {
        obs: observer.observation(),
        window_s: observer.force_before_window_s(),
    };
    let listed = read.obs.anomalies.len().min(MAX_LISTED + 1);
    let height = 780 + 18 * listed as u32;
    svg_string(figure, (1100, height), |root| {
        draw(root, samples, config, name, &read)
    })
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    samples: &[WrenchSample],
    config: &SenseConfig,
    name: &str,
    read: &Read,
) -> DrawResult {
    let sensor = &config.sensor;
    let obs = &read.obs;
    let finite: Vec<&WrenchSample> = samples.iter().filter(|s| s.is_finite()).collect();
    let (t0, t1) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.t_s), b.max(s.t_s))
        });
    let (t0, t1) = if t0.is_finite() && t1 > t0 {
        (t0, t1)
    } else {
        (0.0, 1.0)
    };
    // Contact location where the part presses (the observer's contact-off level), in runs.
    let min_force = 0.5 * config.contact_on_n();
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for s in &finite {
        match contact_location_m(s, sensor.fence_sensor_x_m, min_force) {
            Some(y) if y.is_finite() => {
                if let Some(run) = runs.last_mut() {
                    run.push((s.t_s, y * 1e3));
                }
            }
            _ => {
                if runs.last().is_some_and(|r| !r.is_empty()) {
                    runs.push(Vec::new());
                }
            }
        }
    }
    let ys = runs.iter().flatten().map(|p| p.1);
    let (y_lo, y_hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    let (y_lo, y_data, y_hi) = if y_lo.is_finite() {
        // Room above the data for the step labels and the legend.
        let span = (y_hi - y_lo).max(2.0);
        (y_lo - 0.1 * span, y_hi + 0.08 * span, y_hi + 0.7 * span)
    } else {
        (-10.0, 8.0, 10.0)
    };
    let fx: Vec<(f64, f64)> = finite.iter().map(|s| (s.t_s, s.force_n.x)).collect();
    // Room above the data for the legend.
    let f_hi = fx.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3) * 1.75;
    let f_lo = fx.iter().map(|p| p.1).fold(0.0, f64::min) * 1.2;

    let area = root.titled(
        &format!(
            "Push {name}: {} samples at {:.0} Hz, fence at x = {} mm",
            samples.len(),
            sensor.sample_rate_hz,
            sensor.fence_sensor_x_m * 1e3
        ),
        title_font(),
    )?;
    let (_, h) = area.dim_in_pixel();
    let listed = obs.anomalies.len().min(MAX_LISTED + 1) as u32;
    let (charts, list) = area.split_vertically(h - 30 - 18 * listed);
    let (upper, lower) = charts.split_vertically(380);
    let summary = format!(
        "direction {}, force before the final step {}, steady force after {}, {} step(s), {} anomal{}",
        obs.direction.map_or("none", |d| d.as_str()),
        obs.force_before_step_n
            .map_or_else(|| "—".to_owned(), |f| format!("{f:.3} N")),
        obs.force_after_n
            .map_or_else(|| "—".to_owned(), |f| format!("{f:.3} N")),
        obs.steps.len(),
        obs.anomalies.len(),
        if obs.anomalies.len() == 1 { "y" } else { "ies" }
    );
    upper.draw(&Text::new(summary, (80, 2), tick_font()))?;

    let mut top = ChartBuilder::on(&upper)
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, y_lo..y_hi)?;
    top.configure_mesh()
        .x_desc("time t (s)")
        .y_desc("contact location y (mm)")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    if let Some([a, b]) = read.window_s {
        top.draw_series(std::iter::once(Rectangle::new(
            [(a, y_lo), (b, y_hi)],
            GOOD.mix(0.18).filled(),
        )))?;
    }
    let mut first = true;
    for run in runs.iter().filter(|r| !r.is_empty()) {
        let series = top.draw_series(LineSeries::new(run.clone(), BLACK.stroke_width(1)))?;
        if first {
            series
                .label("contact location y = (x_f·f_y − m_z)/f_x")
                .legend(legend_line(BLACK));
            first = false;
        }
    }
    let mut labelled = [false; 2];
    for step in &obs.steps {
        let colour = direction_colour(step.direction);
        let series = top.draw_series(LineSeries::new(
            [(step.t_s, y_lo), (step.t_s, y_hi)],
            colour.stroke_width(2),
        ))?;
        let k = usize::from(step.direction == fo_geom::Rotation::Ccw);
        if !labelled[k] {
            series
                .label(format!("step, {}", step.direction.as_str().to_uppercase()))
                .legend(legend_line(colour));
            labelled[k] = true;
        }
        top.draw_series(std::iter::once(Text::new(
            format!("{} {:+.1} mm", step.direction, step.jump_m * 1e3),
            (step.t_s, y_data),
            tick_font().color(&colour),
        )))?;
    }
    mark_anomalies(&mut top, obs, y_lo, y_hi, true)?;
    legend_at(&mut top, SeriesLabelPosition::UpperRight)?;

    let mut bottom = ChartBuilder::on(&lower)
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, f_lo..f_hi)?;
    bottom
        .configure_mesh()
        .x_desc("time t (s)")
        .y_desc("force f_x on the fence (N)")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    if let Some([a, b]) = read.window_s {
        bottom
            .draw_series(std::iter::once(Rectangle::new(
                [(a, f_lo), (b, f_hi)],
                GOOD.mix(0.18).filled(),
            )))?
            .label("window of the force before the step")
            .legend(legend_box(GOOD.mix(0.3)));
    }
    bottom
        .draw_series(LineSeries::new(fx, GREY.stroke_width(1)))?
        .label("f_x")
        .legend(legend_line(GREY));
    for step in &obs.steps {
        bottom.draw_series(LineSeries::new(
            [(step.t_s, f_lo), (step.t_s, f_hi)],
            direction_colour(step.direction).stroke_width(2),
        ))?;
    }
    if let (Some([a, b]), Some(f)) = (read.window_s, obs.force_before_step_n) {
        // A window of one sample still shows as a short bar.
        let (a, b) = if b - a < 0.004 * (t1 - t0) {
            (a - 0.002 * (t1 - t0), b + 0.002 * (t1 - t0))
        } else {
            (a, b)
        };
        bottom
            .draw_series(LineSeries::new([(a, f), (b, f)], GOOD.stroke_width(4)))?
            .label(format!("force before the final step {f:.3} N"))
            .legend(legend_line(GOOD));
    }
    if let Some(f) = obs.force_after_n {
        let from = obs.final_step().map_or(t0, |s| s.t_s);
        bottom
            .draw_series(LineSeries::new(
                [(from, f), (t1, f)],
                RGBColor(148, 103, 189).stroke_width(2),
            ))?
            .label(format!("steady force after {f:.3} N"))
            .legend(legend_line(RGBColor(148, 103, 189)));
    }
    mark_anomalies(&mut bottom, obs, f_lo, f_hi, false)?;
    legend_at(&mut bottom, SeriesLabelPosition::UpperRight)?;

    // The anomalies in words.
    let font = tick_font();
    let mut y = 4;
    if obs.anomalies.is_empty() {
        list.draw(&Text::new("anomalies: none", (80, y), font))?;
        return Ok(());
    }
    list.draw(&Text::new(
        "anomalies (red marks at their time):",
        (80, y),
        font.clone(),
    ))?;
    for a in obs.anomalies.iter().take(MAX_LISTED) {
        y += 18;
        let at = anomaly_time(a).map_or_else(String::new, |t| format!("[{t:.4} s] "));
        list.draw(&Text::new(
            format!("• {at}{a}"),
            (96, y),
            font.color(&ALERT),
        ))?;
    }
    if obs.anomalies.len() > MAX_LISTED {
        y += 18;
        list.draw(&Text::new(
            format!("… and {} more", obs.anomalies.len() - MAX_LISTED),
            (96, y),
            font,
        ))?;
    }
    Ok(())
}

/// Red vertical lines at the anomalies' times, labelled in the legend once.
fn mark_anomalies<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    obs: &fo_sense::Observation,
    lo: f64,
    hi: f64,
    markers: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut first = true;
    for t in obs.anomalies.iter().filter_map(anomaly_time) {
        if markers {
            chart.draw_series(std::iter::once(TriangleMarker::new(
                (t, lo + 0.03 * (hi - lo)),
                6,
                ALERT.filled(),
            )))?;
        }
        let series = chart.draw_series(LineSeries::new(
            [(t, lo), (t, hi)],
            ALERT.mix(0.8).stroke_width(1),
        ))?;
        if first && markers {
            series.label("anomaly").legend(legend_line(ALERT));
            first = false;
        }
    }
    Ok(())
}
