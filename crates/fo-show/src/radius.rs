//! `radius.svg`: the radius function r(φ) (paper Def. 4.1, DESIGN.md "Radius function") over
//! 0–360° with the stable angles ψ (its minima), the basins shaded and labelled, and the
//! maxima (the basin boundaries) marked, as in the paper's radius-function figure; under it
//! the width function w(φ) = r(φ) + r(φ + π) (§4.2, the diameter sensor's reading) with each
//! state's width.

use fo_geom::PushModel;
use plotters::prelude::*;

use crate::chart::{
    DrawResult, GREY, label_font, legend, legend_box, legend_dot, legend_line, state_colour,
    svg_string, tick_font, title_font, wrapped_spans_deg,
};
use crate::{Figure, ShowError};

/// Samples of the curves over the circle (0.1° apart), with the stable angles added so that
/// the kinks at the minima are drawn exactly.
fn curve(model: &PushModel, f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let mut phis: Vec<f64> = (0..=3600).map(|k| f64::from(k) * 0.1).collect();
    phis.extend(model.states().iter().map(|s| s.psi_rad.to_degrees()));
    phis.sort_by(f64::total_cmp);
    phis.into_iter()
        .map(|deg| (deg, f(deg.to_radians()) * 1e3))
        .collect()
}

/// `radius.svg` of a part's push model; `name` is the part's name for the title.
pub fn radius_svg(model: &PushModel, name: &str) -> Result<String, ShowError> {
    svg_string(Figure::Radius, (960, 760), |root| draw(root, model, name))
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    model: &PushModel,
    name: &str,
) -> DrawResult {
    let area = root.titled(
        &format!("Radius and width functions of {name}"),
        title_font(),
    )?;
    let (upper, lower) = area.split_vertically(430);
    let r = curve(model, |phi| model.radius(phi));
    let w = curve(model, |phi| model.width(phi));
    let r_max = r.iter().map(|p| p.1).fold(0.0, f64::max) * 1.12;
    let w_lo = w.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let w_hi = w.iter().map(|p| p.1).fold(0.0, f64::max);
    let pad = 0.08 * (w_hi - w_lo).max(1e-3);

    let mut top = ChartBuilder::on(&upper)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..360f64, 0f64..r_max)?;
    top.configure_mesh()
        .x_labels(13)
        .x_label_formatter(&|v| format!("{v:.0}°"))
        .x_desc("facing angle φ (°)")
        .y_desc("r(φ) (mm)")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    shade_basins(&mut top, model, 0.0, r_max, true)?;
    top.draw_series(LineSeries::new(r.clone(), BLACK.stroke_width(2)))?
        .label("r(φ): centre of mass to fence")
        .legend(legend_line(BLACK));
    let minima: Vec<(f64, f64)> = model
        .states()
        .iter()
        .map(|s| (s.psi_rad.to_degrees(), model.radius(s.psi_rad) * 1e3))
        .collect();
    top.draw_series(
        minima
            .iter()
            .map(|&p| Circle::new(p, 5, state_colour(0).filled())),
    )?
    .label("stable angle ψ (minimum)")
    .legend(legend_dot(state_colour(0)));
    let maxima: Vec<(f64, f64)> = model
        .states()
        .iter()
        .map(|s| {
            (
                s.basin.hi_rad.to_degrees().rem_euclid(360.0),
                model.radius(s.basin.hi_rad) * 1e3,
            )
        })
        .collect();
    top.draw_series(
        maxima
            .iter()
            .map(|&p| TriangleMarker::new(p, 6, RGBColor(214, 39, 40).filled())),
    )?
    .label("maximum (basin boundary)")
    .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, RGBColor(214, 39, 40).filled()));
    top.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label("basin of state j (shaded, j at the top)")
        .legend(legend_box(state_colour(1).mix(0.3)));
    legend(&mut top)?;

    let mut bottom = ChartBuilder::on(&lower)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..360f64, (w_lo - pad)..(w_hi + pad))?;
    bottom
        .configure_mesh()
        .x_labels(13)
        .x_label_formatter(&|v| format!("{v:.0}°"))
        .x_desc("facing angle φ (°)")
        .y_desc("w(φ) (mm)")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    shade_basins(&mut bottom, model, w_lo - pad, w_hi + pad, false)?;
    bottom
        .draw_series(LineSeries::new(w, GREY.stroke_width(2)))?
        .label("width w(φ) = r(φ) + r(φ + 180°)")
        .legend(legend_line(GREY));
    bottom
        .draw_series(model.states().iter().map(|s| {
            Circle::new(
                (s.psi_rad.to_degrees(), model.width(s.psi_rad) * 1e3),
                5,
                state_colour(0).filled(),
            )
        }))?
        .label("width on state j (diameter reading)")
        .legend(legend_dot(state_colour(0)));
    legend(&mut bottom)?;
    Ok(())
}

/// Shades each state's basin from `y0` to `y1`; with `labels`, writes j near the top.
fn shade_basins<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    model: &PushModel,
    y0: f64,
    y1: f64,
    labels: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for s in model.states() {
        let spans = wrapped_spans_deg(s.basin.lo_rad.to_degrees(), s.basin.hi_rad.to_degrees());
        let colour = state_colour(s.id).mix(0.16);
        chart.draw_series(
            spans
                .iter()
                .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], colour.filled())),
        )?;
        if labels {
            let y = y1 - 0.05 * (y1 - y0);
            chart.draw_series(std::iter::once(Text::new(
                s.id.to_string(),
                (s.psi_rad.to_degrees(), y),
                tick_font().color(&state_colour(s.id)),
            )))?;
        }
    }
    Ok(())
}
