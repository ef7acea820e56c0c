//! Shared pieces of the `plotters` charts: the SVG backend into a string, fonts, the state
//! palette, and turning backend errors into [`ShowError::Draw`].

use plotters::prelude::*;

use crate::{Figure, ShowError};

/// Any error of the drawing backend, boxed.
pub(crate) type DrawResult<T = ()> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

/// Font family of every text (the naive font metrics of `plotters`; the viewer's face).
pub(crate) const FONT: &str = "sans-serif";
/// Title size (px).
pub(crate) const TITLE_PX: u32 = 20;
/// Axis label size (px).
pub(crate) const LABEL_PX: u32 = 15;
/// Tick and legend text size (px).
pub(crate) const TICK_PX: u32 = 13;

/// Ten well separated colours (the "tab10" palette), cycled for state ids.
const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The colour of state `id` (cycled through ten).
pub(crate) fn state_colour(id: usize) -> RGBColor {
    let (r, g, b) = PALETTE[id % PALETTE.len()];
    RGBColor(r, g, b)
}

/// The colour of clockwise arrivals and readings.
pub(crate) const CW: RGBColor = RGBColor(31, 119, 180);
/// The colour of counter-clockwise arrivals and readings.
pub(crate) const CCW: RGBColor = RGBColor(255, 127, 14);
/// Marks of trouble: anomalies, failures, readings that fit no branch.
pub(crate) const ALERT: RGBColor = RGBColor(214, 39, 40);
/// Success.
pub(crate) const GOOD: RGBColor = RGBColor(44, 160, 44);
/// Neutral lines and shading.
pub(crate) const GREY: RGBColor = RGBColor(127, 127, 127);

/// The colour of a rotation direction.
pub(crate) fn direction_colour(d: fo_geom::Rotation) -> RGBColor {
    match d {
        fo_geom::Rotation::Cw => CW,
        fo_geom::Rotation::Ccw => CCW,
    }
}

/// Draws a `width` × `height` px chart with `draw` into an SVG string.
pub(crate) fn svg_string(
    figure: Figure,
    (width, height): (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> DrawResult,
) -> Result<String, ShowError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .map_err(Into::into)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(Into::into));
        drawn.map_err(|source| ShowError::Draw { figure, source })?;
    }
    Ok(buf)
}

/// Tick text style.
pub(crate) fn tick_font() -> TextStyle<'static> {
    (FONT, TICK_PX).into_font().into()
}

/// Axis label text style.
pub(crate) fn label_font() -> TextStyle<'static> {
    (FONT, LABEL_PX).into_font().into()
}

/// Title text style.
pub(crate) fn title_font() -> TextStyle<'static> {
    (FONT, TITLE_PX).into_font().into()
}

/// A legend box in the upper right corner of a chart.
pub(crate) fn legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> DrawResult
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    legend_at(chart, SeriesLabelPosition::UpperRight)
}

/// A legend box at `position` in a chart.
pub(crate) fn legend_at<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(tick_font())
        .draw()
        .map_err(|e| Box::new(e) as _)
}

/// A short horizontal line for a legend entry.
pub(crate) fn legend_line(colour: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
}

/// A filled square for a legend entry.
pub(crate) fn legend_box(colour: RGBAColor) -> impl Fn((i32, i32)) -> Rectangle<(i32, i32)> {
    move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
}

/// A filled circle for a legend entry.
pub(crate) fn legend_dot(colour: RGBColor) -> impl Fn((i32, i32)) -> Circle<(i32, i32), i32> {
    move |(x, y)| Circle::new((x + 7, y), 4, colour.filled())
}

/// The interval (lo, hi) of angles (degrees, unwrapped, lo < hi, hi − lo ≤ 360) as pieces
/// within [0, 360].
pub(crate) fn wrapped_spans_deg(lo_deg: f64, hi_deg: f64) -> Vec<(f64, f64)> {
    let width = (hi_deg - lo_deg).min(360.0);
    let start = lo_deg.rem_euclid(360.0);
    let end = start + width;
    if end <= 360.0 {
        vec![(start, end)]
    } else {
        vec![(start, 360.0), (0.0, end - 360.0)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_split_at_360() {
        assert_eq!(wrapped_spans_deg(10.0, 50.0), vec![(10.0, 50.0)]);
        assert_eq!(
            wrapped_spans_deg(-20.0, 30.0),
            vec![(340.0, 360.0), (0.0, 30.0)]
        );
        assert_eq!(
            wrapped_spans_deg(350.0, 370.0),
            vec![(350.0, 360.0), (0.0, 10.0)]
        );
        assert_eq!(wrapped_spans_deg(0.0, 360.0), vec![(0.0, 360.0)]);
    }
}
