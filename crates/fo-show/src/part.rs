//! `part.svg`: the part in its own frame (paper §3, Fig. 1 and §4.1): the outline, its convex
//! hull, the centre of mass, each stable edge numbered with its stable facing angle ψ and an
//! arrow to the side the fence is on when the part lies on it, the unstable edges, the fence
//! as the part faces φ = 0°, and a scale bar in millimetres.
//!
//! The drawing maps millimetres to pixels through a [`PartLayout`], a uniform scale with the
//! y axis up: x_px = ox + s·x_mm, y_px = oy − s·y_mm. The root `<svg>` element carries it as
//! `data-px-per-mm="s"` and `data-origin-px="ox oy"`, so that a reader can find any point of
//! the part on the picture.

use fo_geom::{Mechanics, Part};
use nalgebra::Point2;

use crate::chart::state_colour;
use crate::svg::{FONT, Svg, px, text_width};
use crate::{Figure, ShowError};

/// Figure width (px).
pub const WIDTH_PX: f64 = 760.0;
/// Figure height (px).
pub const HEIGHT_PX: f64 = 640.0;
/// Free space left of the drawing (px).
const LEFT_PX: f64 = 130.0;
/// Free space right of the drawing, for the fence and the labels (px).
const RIGHT_PX: f64 = 150.0;
/// Free space above the drawing, for the title and the labels (px).
const TOP_PX: f64 = 90.0;
/// Free space below the drawing, for the labels, the scale bar and the legend (px).
const BOTTOM_PX: f64 = 140.0;

/// How the part drawing maps the part frame (mm) to the picture (px): the hull's bounding box
/// scaled uniformly to fill the drawing area ([`WIDTH_PX`] × [`HEIGHT_PX`] less fixed margins)
/// and centred in it, the y axis pointing up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartLayout {
    /// Scale s (px per mm).
    pub px_per_mm: f64,
    /// Pixel (ox, oy) of the part frame's origin (0, 0) mm.
    pub origin_px: (f64, f64),
}

impl PartLayout {
    /// The layout of `part`'s drawing.
    #[must_use]
    pub fn new(part: &Part) -> Self {
        let (lo, hi) = bounding_box_mm(part.hull());
        let (dx, dy) = ((hi.0 - lo.0).max(1e-9), (hi.1 - lo.1).max(1e-9));
        let avail_w = WIDTH_PX - LEFT_PX - RIGHT_PX;
        let avail_h = HEIGHT_PX - TOP_PX - BOTTOM_PX;
        let s = (avail_w / dx).min(avail_h / dy);
        Self {
            px_per_mm: s,
            origin_px: (
                LEFT_PX + 0.5 * (avail_w - s * dx) - s * lo.0,
                TOP_PX + 0.5 * (avail_h + s * dy) + s * lo.1,
            ),
        }
    }

    /// The pixel of the part-frame point (x, y) mm: (ox + s·x, oy − s·y).
    #[must_use]
    pub fn to_px_mm(&self, x_mm: f64, y_mm: f64) -> (f64, f64) {
        (
            self.origin_px.0 + self.px_per_mm * x_mm,
            self.origin_px.1 - self.px_per_mm * y_mm,
        )
    }

    /// The pixel of a part-frame point given in metres.
    #[must_use]
    pub fn to_px(&self, p_m: Point2<f64>) -> (f64, f64) {
        self.to_px_mm(p_m.x * 1e3, p_m.y * 1e3)
    }
}

/// The bounding box of points (m) in mm: ((x_min, y_min), (x_max, y_max)).
fn bounding_box_mm(points: &[Point2<f64>]) -> ((f64, f64), (f64, f64)) {
    points.iter().fold(
        (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), p| {
            let (x, y) = (p.x * 1e3, p.y * 1e3);
            ((lo.0.min(x), lo.1.min(y)), (hi.0.max(x), hi.1.max(y)))
        },
    )
}

/// The largest 1, 2 or 5 × 10^k not above `limit` (> 0).
fn nice_length(limit: f64) -> f64 {
    let decade = 10f64.powf(limit.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&l| l <= limit)
        .unwrap_or(decade)
}

fn colour_hex(id: usize) -> String {
    let c = state_colour(id);
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Text anchor and baseline shift for a label placed in direction `n` (unit, y down) of its
/// point: labels to the right start there, labels to the left end there.
fn anchor_for(n: (f64, f64)) -> (&'static str, f64) {
    let anchor = if n.0 > 0.35 {
        "start"
    } else if n.0 < -0.35 {
        "end"
    } else {
        "middle"
    };
    (anchor, if n.1 > 0.35 { 12.0 } else { 0.0 })
}

/// `part.svg` for the part of `mechanics`.
pub fn part_svg(mechanics: &Mechanics) -> Result<String, ShowError> {
    let part = mechanics.part();
    let model = mechanics.push_model();
    let layout = PartLayout::new(part);
    let s = layout.px_per_mm;
    let map = |p: &Point2<f64>| layout.to_px(*p);
    let mut svg = Svg::new(
        WIDTH_PX,
        HEIGHT_PX,
        &[
            ("data-figure", Figure::Part.file_name().into()),
            ("data-px-per-mm", format!("{s}")),
            (
                "data-origin-px",
                format!("{} {}", layout.origin_px.0, layout.origin_px.1),
            ),
        ],
    );
    svg.text(
        WIDTH_PX / 2.0,
        28.0,
        20.0,
        "middle",
        &format!(
            "Part {}: {} stable states, {} unstable edges",
            part.name(),
            model.n(),
            model.unstable_edges().len()
        ),
    );
    svg.text(
        WIDTH_PX / 2.0,
        50.0,
        13.0,
        "middle",
        "part frame (mm, y up); fence drawn as the part faces φ = 0° (belt moving +x)",
    );

    // Hull under the outline (it shows where the outline is not convex), outline, hull edge.
    let hull: Vec<(f64, f64)> = part.hull().iter().map(map).collect();
    let outline: Vec<(f64, f64)> = part.outline().iter().map(map).collect();
    svg.elem(
        "polygon",
        &[
            ("id", "hull-fill".into()),
            ("points", Svg::points(&hull)),
            ("fill", "#eeeeee".into()),
        ],
    );
    svg.elem(
        "polygon",
        &[
            ("id", "outline".into()),
            ("points", Svg::points(&outline)),
            ("fill", "#c6dbef".into()),
            ("stroke", "#000000".into()),
            ("stroke-width", "2".into()),
            ("stroke-linejoin", "round".into()),
        ],
    );
    svg.elem(
        "polygon",
        &[
            ("id", "hull".into()),
            ("points", Svg::points(&hull)),
            ("fill", "none".into()),
            ("stroke", "#555555".into()),
            ("stroke-width", "1".into()),
            ("stroke-dasharray", "5 4".into()),
        ],
    );

    // The fence, touching the part's support point at φ = 0 (the largest x of the hull).
    let (lo, hi) = bounding_box_mm(part.hull());
    let (fence_x, top_y) = layout.to_px_mm(hi.0, hi.1);
    let (_, bottom_y) = layout.to_px_mm(hi.0, lo.1);
    let (f0, f1) = (top_y - 30.0, bottom_y + 30.0);
    svg.elem(
        "rect",
        &[
            ("id", "fence".into()),
            ("x", px(fence_x)),
            ("y", px(f0)),
            ("width", "8".into()),
            ("height", px(f1 - f0)),
            ("fill", "#777777".into()),
        ],
    );
    let mut y = f0;
    while y + 8.0 <= f1 {
        svg.line(
            (fence_x + 8.0, y + 8.0),
            (fence_x + 16.0, y),
            &[("stroke", "#777777".into()), ("stroke-width", "1".into())],
        );
        y += 8.0;
    }
    svg.text(fence_x + 4.0, f1 + 16.0, 13.0, "middle", "fence");

    // Unstable edges: dashed red, crossed at the middle.
    for e in model.unstable_edges() {
        let (a, b) = (map(&e.edge_m[0]), map(&e.edge_m[1]));
        svg.line(
            a,
            b,
            &[
                ("class", "unstable-edge".into()),
                ("stroke", "#d62728".into()),
                ("stroke-width", "3".into()),
                ("stroke-dasharray", "6 4".into()),
            ],
        );
        let m = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        for (dx, dy) in [(1.0, 1.0), (1.0, -1.0)] {
            svg.line(
                (m.0 - 5.0 * dx, m.1 - 5.0 * dy),
                (m.0 + 5.0 * dx, m.1 + 5.0 * dy),
                &[("stroke", "#d62728".into()), ("stroke-width", "2".into())],
            );
        }
    }

    // Stable edges: thick, in the state's colour, an arrow along the outward normal (the side
    // the fence is on when the part lies on this edge) and "j: ψ = …°" (only j where there are
    // so many states that the labels would run into each other; radius.svg gives their ψ).
    let crowded = model.n() > 12;
    let arrow = if crowded { 12.0 } else { 24.0 };
    for st in model.states() {
        let colour = colour_hex(st.id);
        let (a, b) = (map(&st.edge_m[0]), map(&st.edge_m[1]));
        svg.line(
            a,
            b,
            &[
                ("class", "stable-edge".into()),
                ("data-state", st.id.to_string()),
                ("stroke", colour.clone()),
                ("stroke-width", "4".into()),
                ("stroke-linecap", "round".into()),
            ],
        );
        // Outward normal in picture coordinates (y down): (cos ψ, −sin ψ).
        let n = (st.psi_rad.cos(), -st.psi_rad.sin());
        let m = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        let tip = (m.0 + arrow * n.0, m.1 + arrow * n.1);
        svg.line(
            (m.0 + 4.0 * n.0, m.1 + 4.0 * n.1),
            tip,
            &[("stroke", colour.clone()), ("stroke-width", "2".into())],
        );
        let side = (-n.1, n.0);
        let head = [
            (tip.0 + 6.0 * n.0, tip.1 + 6.0 * n.1),
            (tip.0 + 4.0 * side.0, tip.1 + 4.0 * side.1),
            (tip.0 - 4.0 * side.0, tip.1 - 4.0 * side.1),
        ];
        svg.elem(
            "polygon",
            &[("points", Svg::points(&head)), ("fill", colour.clone())],
        );
        let (anchor, shift) = anchor_for(n);
        let label = if crowded {
            st.id.to_string()
        } else {
            format!("{}: ψ = {:.1}°", st.id, st.psi_rad.to_degrees())
        };
        // Kept inside the picture.
        let w = text_width(&label, 13.0);
        let x = tip.0 + 10.0 * n.0;
        let x = match anchor {
            "start" => x.min(WIDTH_PX - 4.0 - w),
            "end" => x.max(4.0 + w),
            _ => x.clamp(4.0 + w / 2.0, WIDTH_PX - 4.0 - w / 2.0),
        };
        svg.text_styled(x, tip.1 + 10.0 * n.1 + shift, 13.0, anchor, &colour, &label);
    }

    // Centre of mass: a circle with a cross.
    let c = map(&part.center_of_mass());
    svg.elem(
        "circle",
        &[
            ("id", "center-of-mass".into()),
            ("cx", px(c.0)),
            ("cy", px(c.1)),
            ("r", "6".into()),
            ("fill", "#ffffff".into()),
            ("stroke", "#000000".into()),
            ("stroke-width", "1.5".into()),
        ],
    );
    for (a, b) in [((-6.0, 0.0), (6.0, 0.0)), ((0.0, -6.0), (0.0, 6.0))] {
        svg.line(
            (c.0 + a.0, c.1 + a.1),
            (c.0 + b.0, c.1 + b.1),
            &[("stroke", "#000000".into()), ("stroke-width", "1.5".into())],
        );
    }

    // Scale bar, about a third of the part's width.
    let bar_mm = nice_length(0.35 * (hi.0 - lo.0));
    let (bx, by) = (LEFT_PX, HEIGHT_PX - BOTTOM_PX + 62.0);
    let bar_px = bar_mm * s;
    svg.line(
        (bx, by),
        (bx + bar_px, by),
        &[
            ("id", "scale-bar".into()),
            ("data-mm", format!("{bar_mm}")),
            ("stroke", "#000000".into()),
            ("stroke-width", "3".into()),
        ],
    );
    for x in [bx, bx + bar_px] {
        svg.line(
            (x, by - 6.0),
            (x, by + 6.0),
            &[("stroke", "#000000".into()), ("stroke-width", "2".into())],
        );
    }
    svg.text(
        bx + bar_px / 2.0,
        by - 10.0,
        13.0,
        "middle",
        &format!("{bar_mm} mm"),
    );
    svg.text(
        bx + bar_px + 40.0,
        by + 5.0,
        13.0,
        "start",
        "belt motion → (+x, towards the fence)",
    );

    legend(&mut svg, HEIGHT_PX - 36.0);
    Ok(svg.finish())
}

/// The legend row at `y` (px).
fn legend(svg: &mut Svg, y: f64) {
    let entries: [(&str, &str); 6] = [
        ("outline", "outline"),
        ("hull", "convex hull"),
        ("stable", "stable edge j: ψ_j (arrow: the fence's side)"),
        ("unstable", "unstable edge"),
        ("com", "centre of mass"),
        ("fence", "fence"),
    ];
    let mut x = 20.0;
    let mut row_y = y;
    for (kind, label) in entries {
        let width = 30.0 + text_width(label, 12.0) + 18.0;
        if x + width > WIDTH_PX - 10.0 {
            x = 20.0;
            row_y += 20.0;
        }
        let (sx, sy) = (x, row_y - 4.0);
        match kind {
            "outline" => svg.elem(
                "rect",
                &[
                    ("x", px(sx)),
                    ("y", px(sy - 6.0)),
                    ("width", "22".into()),
                    ("height", "12".into()),
                    ("fill", "#c6dbef".into()),
                    ("stroke", "#000000".into()),
                ],
            ),
            "hull" => svg.line(
                (sx, sy),
                (sx + 22.0, sy),
                &[
                    ("stroke", "#555555".into()),
                    ("stroke-dasharray", "5 4".into()),
                ],
            ),
            "stable" => svg.line(
                (sx, sy),
                (sx + 22.0, sy),
                &[("stroke", colour_hex(0)), ("stroke-width", "4".into())],
            ),
            "unstable" => svg.line(
                (sx, sy),
                (sx + 22.0, sy),
                &[
                    ("stroke", "#d62728".into()),
                    ("stroke-width", "3".into()),
                    ("stroke-dasharray", "6 4".into()),
                ],
            ),
            "com" => svg.elem(
                "circle",
                &[
                    ("cx", px(sx + 11.0)),
                    ("cy", px(sy)),
                    ("r", "5".into()),
                    ("fill", "#ffffff".into()),
                    ("stroke", "#000000".into()),
                ],
            ),
            _ => svg.elem(
                "rect",
                &[
                    ("x", px(sx + 7.0)),
                    ("y", px(sy - 7.0)),
                    ("width", "8".into()),
                    ("height", "14".into()),
                    ("fill", "#777777".into()),
                ],
            ),
        }
        svg.raw(&format!(
            "<text x=\"{}\" y=\"{}\" font-family=\"{FONT}\" font-size=\"12\">{}</text>\n",
            px(x + 30.0),
            px(row_y),
            crate::svg::escape(label)
        ));
        x += width;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block() -> Part {
        Part::from_toml_str(
            "name = \"b\"\nmass_kg = 0.2\nfriction = 0.37\noutline = [[0, 0], [40, 0], [40, 20], [0, 20]]\n",
            "b.toml",
        )
        .expect("a valid part")
    }

    #[test]
    fn the_layout_is_uniform_with_y_up_and_centres_the_hull() {
        let layout = PartLayout::new(&block());
        let (x0, y0) = layout.to_px_mm(0.0, 0.0);
        let (x1, y1) = layout.to_px_mm(40.0, 20.0);
        // Uniform scale, y up: 40 mm across, 20 mm up.
        assert!(((x1 - x0) - 40.0 * layout.px_per_mm).abs() < 1e-9);
        assert!(((y0 - y1) - 20.0 * layout.px_per_mm).abs() < 1e-9);
        // The 2:1 box is limited by the width: it fills the drawing area's width exactly.
        let avail_w = WIDTH_PX - LEFT_PX - RIGHT_PX;
        assert!((x1 - x0 - avail_w).abs() < 1e-9);
        let avail_h = HEIGHT_PX - TOP_PX - BOTTOM_PX;
        assert!((0.5 * (y0 + y1) - (TOP_PX + 0.5 * avail_h)).abs() < 1e-9);
    }

    #[test]
    fn nice_lengths_are_one_two_five() {
        assert_eq!(nice_length(14.0), 10.0);
        assert_eq!(nice_length(21.0), 20.0);
        assert_eq!(nice_length(7.0), 5.0);
        assert_eq!(nice_length(0.3), 0.2);
    }
}
