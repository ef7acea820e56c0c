//! `push.svg`: the push function φ → ψ (paper Def. 4.2–4.3, §4.3) as a step plot: from every
//! facing angle φ the stable facing angle ψ of the state the part lands on, the part below ψ
//! in each basin arriving clockwise (φ increases to ψ), the part above it counter-clockwise.

use fo_geom::{PushModel, Rotation};
use plotters::prelude::*;

use crate::chart::{
    CCW, CW, DrawResult, GREY, direction_colour, label_font, legend, legend_dot, legend_line,
    svg_string, tick_font, title_font, wrapped_spans_deg,
};
use crate::{Figure, ShowError};

/// `push.svg` of a part's push model; `name` is the part's name for the title.
pub fn push_svg(model: &PushModel, name: &str) -> Result<String, ShowError> {
    svg_string(Figure::Push, (900, 640), |root| draw(root, model, name))
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    model: &PushModel,
    name: &str,
) -> DrawResult {
    let area = root.titled(
        &format!("Push function of {name}: facing angle → final state"),
        title_font(),
    )?;
    let mut chart = ChartBuilder::on(&area)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..360f64, 0f64..360f64)?;
    chart
        .configure_mesh()
        .x_labels(13)
        .y_labels(13)
        .x_label_formatter(&|v| format!("{v:.0}°"))
        .y_label_formatter(&|v| format!("{v:.0}°"))
        .x_desc("facing angle φ before the push (°)")
        .y_desc("final facing angle ψ (°)")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            [(0.0, 0.0), (360.0, 360.0)],
            GREY.mix(0.5).stroke_width(1),
        ))?
        .label("φ = ψ")
        .legend(legend_line(GREY));
    // The risers between neighbouring basins.
    let n = model.n();
    for s in model.states() {
        let next = &model.states()[(s.id + 1) % n];
        let x = s.basin.hi_rad.to_degrees().rem_euclid(360.0);
        chart.draw_series(LineSeries::new(
            [(x, s.psi_rad.to_degrees()), (x, next.psi_rad.to_degrees())],
            GREY.stroke_width(1),
        ))?;
    }
    for d in Rotation::BOTH {
        let colour = direction_colour(d);
        let mut first = true;
        for s in model.states() {
            let (lo, hi) = s.resting_range(d);
            let psi = s.psi_rad.to_degrees();
            for (a, b) in wrapped_spans_deg(lo.to_degrees(), hi.to_degrees()) {
                let series = chart.draw_series(LineSeries::new(
                    [(a, psi), (b, psi)],
                    colour.stroke_width(4),
                ))?;
                if first {
                    series
                        .label(match d {
                            Rotation::Cw => "arrives CW (φ below ψ)",
                            Rotation::Ccw => "arrives CCW (φ above ψ)",
                        })
                        .legend(legend_line(colour));
                    first = false;
                }
            }
        }
    }
    chart
        .draw_series(model.states().iter().map(|s| {
            let psi = s.psi_rad.to_degrees();
            Circle::new((psi, psi), 5, BLACK.filled())
        }))?
        .label("φ = ψ: met flat, no rotation")
        .legend(legend_dot(BLACK));
    chart.draw_series(model.states().iter().map(|s| {
        let psi = s.psi_rad.to_degrees();
        Text::new(
            format!("state {}", s.id),
            (psi + 4.0, psi + 14.0),
            tick_font(),
        )
    }))?;
    let _ = (CW, CCW);
    legend(&mut chart)
}
