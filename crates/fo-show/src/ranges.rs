//! `ranges.svg`: the sensor action ranges (paper §4.4, eq. 3, as its action-range figures):
//! for each state i, the CCW rotations θ ∈ [0°, 360°) split into the ranges that take it to
//! one state with one rotation direction (θ ∈ (ψ_i − ψ_j, ψ_i − lo_j) arrives CW on j,
//! θ ∈ (ψ_i − hi_j, ψ_i − ψ_j) CCW), coloured by the state reached; and the representative
//! actions of the set of all states (§4.5: the midpoints of the overlap ranges of every
//! state's action ranges), the actions a planner chooses from for the first push after an
//! unknown one.

use fo_geom::{Mechanics, Rotation};
use fo_plan::{Planner, RepresentativeAction, SensorModel};
use plotters::prelude::*;

use crate::chart::{
    DrawResult, label_font, state_colour, svg_string, tick_font, title_font, wrapped_spans_deg,
};
use crate::{Figure, ShowError};

/// Opacity of the CW and the CCW ranges' fill.
const CW_ALPHA: f64 = 0.85;
const CCW_ALPHA: f64 = 0.35;

/// Width of the legend panel (px).
const LEGEND_PX: u32 = 230;

/// `ranges.svg` of a part's mechanics.
pub fn ranges_svg(mechanics: &Mechanics) -> Result<String, ShowError> {
    let figure = Figure::Ranges;
    let model = mechanics.push_model();
    let ranges = (0..model.n())
        .map(|i| model.action_ranges(i))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|source| ShowError::Geom { figure, source })?;
    let planner = Planner::new(mechanics, SensorModel::Direction)
        .map_err(|source| ShowError::Plan { figure, source })?;
    let mut actions = Vec::new();
    planner.representative_actions(planner.all_states(), &mut actions);
    actions.sort_by(|a, b| a.theta_rad.total_cmp(&b.theta_rad));
    let n = model.n();
    let height = (150 + 36 * n).clamp(420, 1500) as u32;
    svg_string(figure, (1100, height), |root| {
        draw(root, mechanics.part().name(), &ranges, &actions)
    })
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    name: &str,
    ranges: &[Vec<fo_geom::ActionRange>],
    actions: &[RepresentativeAction],
) -> DrawResult {
    let n = ranges.len();
    let area = root.titled(
        &format!("Sensor action ranges of {name}: rotation θ → state reached, direction"),
        title_font(),
    )?;
    let (width, _) = area.dim_in_pixel();
    let (plot, key) = area.split_horizontally(width - LEGEND_PX);
    let row = |i: usize| (n - 1 - i) as f64;
    let mut chart = ChartBuilder::on(&plot)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(100)
        .build_cartesian_2d(0f64..360f64, -0.6f64..(n as f64 - 0.4))?;
    chart
        .configure_mesh()
        .x_labels(13)
        .y_labels(n.min(40) + 1)
        .x_label_formatter(&|v| format!("{v:.0}°"))
        .y_label_formatter(&|v| {
            let k = v.round();
            if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < n {
                format!("from {}", n - 1 - k as usize)
            } else {
                String::new()
            }
        })
        .disable_y_mesh()
        .x_desc("rotation θ before the push, CCW (°)")
        .y_desc("state before the rotation")
        .label_style(tick_font())
        .axis_desc_style(label_font())
        .draw()?;
    let px_per_deg = f64::from(plot.dim_in_pixel().0.saturating_sub(130)) / 360.0;
    for (i, list) in ranges.iter().enumerate() {
        let y = row(i);
        for r in list {
            let colour = state_colour(r.to_state);
            let alpha = match r.direction {
                Rotation::Cw => CW_ALPHA,
                Rotation::Ccw => CCW_ALPHA,
            };
            let start = r.start_rad.to_degrees();
            for (a, b) in wrapped_spans_deg(start, start + r.width_rad.to_degrees()) {
                chart.draw_series([
                    Rectangle::new([(a, y - 0.36), (b, y + 0.36)], colour.mix(alpha).filled()),
                    Rectangle::new([(a, y - 0.36), (b, y + 0.36)], BLACK.stroke_width(1)),
                ])?;
                let label = format!("{} {}", r.to_state, r.direction);
                if (b - a) * px_per_deg > 8.0 * label.len() as f64 {
                    chart.draw_series(std::iter::once(Text::new(
                        label,
                        (0.5 * (a + b), y),
                        tick_font().pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        )),
                    )))?;
                }
            }
        }
    }
    for a in actions {
        let theta = a.theta_rad.to_degrees();
        chart.draw_series(LineSeries::new(
            [(theta, -0.5), (theta, n as f64 - 0.5)],
            BLACK.mix(0.75).stroke_width(2),
        ))?;
    }
    draw_key(&key, ranges.len(), actions.len())
}

/// The legend panel: the colour of each state reached, the two directions, the actions.
fn draw_key(
    key: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    n: usize,
    action_count: usize,
) -> DrawResult {
    let font = tick_font();
    let mut y = 30;
    key.draw(&Text::new("state reached:", (10, y), font.clone()))?;
    y += 20;
    let shown = n.min(12);
    for j in 0..shown {
        key.draw(&Rectangle::new(
            [(14, y - 6), (34, y + 6)],
            state_colour(j).mix(CW_ALPHA).filled(),
        ))?;
        key.draw(&Text::new(format!("state {j}"), (42, y - 6), font.clone()))?;
        y += 20;
    }
    if n > shown {
        key.draw(&Text::new(
            "… (colours repeat every 10)",
            (14, y - 6),
            font.clone(),
        ))?;
        y += 20;
    }
    y += 10;
    key.draw(&Rectangle::new(
        [(14, y - 6), (34, y + 6)],
        state_colour(0).mix(CW_ALPHA).filled(),
    ))?;
    key.draw(&Text::new("arrives CW (dark)", (42, y - 6), font.clone()))?;
    y += 20;
    key.draw(&Rectangle::new(
        [(14, y - 6), (34, y + 6)],
        state_colour(0).mix(CCW_ALPHA).filled(),
    ))?;
    key.draw(&Text::new("arrives CCW (light)", (42, y - 6), font.clone()))?;
    y += 20;
    key.draw(&Text::new(
        "label: state, direction",
        (14, y - 6),
        font.clone(),
    ))?;
    y += 26;
    key.draw(&PathElement::new(
        vec![(24, y - 10), (24, y + 10)],
        BLACK.stroke_width(2),
    ))?;
    key.draw(&Text::new(
        format!("representative action ({action_count})"),
        (42, y - 6),
        font.clone(),
    ))?;
    key.draw(&Text::new("of all states (§4.5)", (42, y + 10), font))?;
    Ok(())
}
