//! `forces.svg`: the ideal fence force just before each stable edge lands (paper §7.2, the
//! limit surface; DESIGN.md "Ideal forces"), per state and arrival direction, with the
//! interval f·(1 ± tolerance) the `force` sensor model accepts for it (DESIGN.md "Sensor
//! models and readings"): states whose intervals of one direction overlap cannot be told
//! apart by a force reading. μ·m·g, the force of a purely translating part, is drawn too.

use fo_geom::{Mechanics, Rotation};
use plotters::prelude::*;

use crate::chart::{
    DrawResult, GREY, direction_colour, label_font, legend, legend_box, legend_dot, legend_line,
    svg_string, tick_font, title_font,
};
use crate::{Figure, ShowError};

/// Horizontal offset of the CW and CCW bars from the state's position.
const OFFSET: f64 = 0.18;

/// `forces.svg` of a part's mechanics with the force sensor's relative `tolerance` (in (0, 1);
/// `fo plan --tolerance`, default [`fo_plan::DEFAULT_FORCE_TOLERANCE`]).
pub fn forces_svg(mechanics: &Mechanics, tolerance: f64) -> Result<String, ShowError> {
    let figure = Figure::Forces;
    if !(tolerance > 0.0 && tolerance < 1.0) {
        return Err(ShowError::BadTolerance { figure, tolerance });
    }
    let forces = mechanics
        .ideal_forces()
        .map_err(|source| ShowError::Geom { figure, source })?;
    let width = (260 + 70 * forces.len()).clamp(760, 2400) as u32;
    svg_string(figure, (width, 620), |root| {
        draw(root, mechanics, forces, tolerance)
    })
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    mechanics: &Mechanics,
    forces: &[fo_geom::IdealForces],
    tolerance: f64,
) -> DrawResult {
    let part = mechanics.part();
    let mu_mg = part.sliding_friction_n();
    let top = forces
        .iter()
        .map(|f| f.cw_n.max(f.ccw_n))
        .fold(mu_mg, f64::max)
        * (1.0 + tolerance)
        * 1.2;
    let n = forces.len();
    let area = root.titled(
        &format!(
            "Ideal fence forces of {} before landing, ±{:.0} % intervals",
            part.name(),
            tolerance * 100.0
        ),
        title_font(),
    )?;
    let mut chart = ChartBuilder::on(&area)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.6f64..(n as f64 - 0.4), 0f64..top)?;
    chart
        .configure_mesh()
        .x_labels(n.min(40) + 1)
        .x_label_formatter(&|v| {
            let k = v.round();
            if (v - k).abs() < 1e-6 && k >= 0.0 {
                format!("{k:.0}")
            } else {
                String::new()
            }
        })
        .disable_x_mesh()
        .x_desc("stable state (the edge that lands)")
        .y_desc("force on the fence (N)")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            [(-0.6, mu_mg), (n as f64 - 0.4, mu_mg)],
            GREY.stroke_width(2),
        ))?
        .label(format!("μ·m·g = {mu_mg:.3} N (translating part)"))
        .legend(legend_line(GREY));
    for d in Rotation::BOTH {
        let colour = direction_colour(d);
        let dx = match d {
            Rotation::Cw => -OFFSET,
            Rotation::Ccw => OFFSET,
        };
        let f = |k: usize| forces[k].for_direction(d);
        chart
            .draw_series((0..n).map(|k| {
                let x = k as f64 + dx;
                Rectangle::new(
                    [
                        (x - 0.12, f(k) * (1.0 - tolerance)),
                        (x + 0.12, f(k) * (1.0 + tolerance)),
                    ],
                    colour.mix(0.3).filled(),
                )
            }))?
            .label(format!(
                "{} interval f·(1 ± {tolerance})",
                d.as_str().to_uppercase()
            ))
            .legend(legend_box(colour.mix(0.3)));
        chart
            .draw_series((0..n).map(|k| Circle::new((k as f64 + dx, f(k)), 5, colour.filled())))?
            .label(format!(
                "ideal force, arriving {}",
                d.as_str().to_uppercase()
            ))
            .legend(legend_dot(colour));
    }
    legend(&mut chart)
}
