//! `plan.svg`: a plan tree (paper §5, DESIGN.md "What a plan means"): each push node with its
//! state set and action (CCW rotation and margin), each done node with the state or class it
//! reaches, each edge with its reading condition (direction, force or width interval, or no
//! step).
//!
//! Layout: leaves take consecutive slots from left to right in depth-first order, a push node
//! sits centred over its first and last child, and each level is one row. Every subtree then
//! holds a contiguous run of slots that no other subtree enters, so no two edges cross. The
//! slot is as wide as the widest node or edge label, so no two labels overlap.

use fo_plan::{BranchCondition, Node, Plan, SensorModel};

use crate::svg::{Svg, px, state_set, text_width};
use crate::{Figure, ShowError};

/// Text size of node and edge labels (px).
const TEXT_PX: f64 = 12.0;
/// Height of a node box (px).
const BOX_PX: f64 = 40.0;
/// Vertical distance between levels (px).
const LEVEL_PX: f64 = 100.0;
/// Space above the tree for the title lines (px).
const HEADER_PX: f64 = 96.0;
/// Free space left and right of the tree (px).
const SIDE_PX: f64 = 20.0;

/// One node as laid out.
struct Laid {
    x: f64,
    depth: usize,
    lines: [String; 2],
    done: bool,
    /// The parent's index and the edge's reading condition.
    parent: Option<(usize, String)>,
}

fn node_lines(plan: &Plan, node: &Node) -> [String; 2] {
    match node {
        Node::Push(p) => [
            state_set(&p.states),
            format!(
                "rotate {:.2}° CCW (±{})",
                p.action.rotate_ccw_deg,
                margin(p.action.margin_deg)
            ),
        ],
        Node::Done(d) => {
            let psi = |id: usize| plan.psi_deg(id).unwrap_or(f64::NAN);
            let reached = match d.states.as_slice() {
                [one] => format!("done: state {one}, ψ = {:.2}°", psi(*one)),
                [first, ..] => format!("done: class of {first}, ψ = {:.2}°", psi(*first)),
                [] => "done".to_owned(),
            };
            [state_set(&d.states), reached]
        }
    }
}

/// A margin with enough digits for the small ones of many-sided parts.
fn margin(deg: f64) -> String {
    if deg >= 1.0 || deg == 0.0 {
        format!("{deg:.2}°")
    } else {
        let decimals = (2.0 - deg.log10().floor()).clamp(2.0, 12.0) as usize;
        format!("{deg:.decimals$}°")
    }
}

/// Lays out `node` and its subtree; returns its index. `next_slot` is the next free leaf slot.
fn lay(
    plan: &Plan,
    node: &Node,
    depth: usize,
    parent: Option<(usize, String)>,
    senses_direction: bool,
    next_slot: &mut usize,
    out: &mut Vec<Laid>,
) -> usize {
    let me = out.len();
    out.push(Laid {
        x: 0.0,
        depth,
        lines: node_lines(plan, node),
        done: matches!(node, Node::Done(_)),
        parent,
    });
    let x = match node {
        Node::Push(p) if !p.branches.is_empty() => {
            let children: Vec<usize> = p
                .branches
                .iter()
                .map(|b| {
                    let condition = BranchCondition::of(b, senses_direction).to_string();
                    lay(
                        plan,
                        &b.node,
                        depth + 1,
                        Some((me, condition)),
                        senses_direction,
                        next_slot,
                        out,
                    )
                })
                .collect();
            let (first, last) = (children[0], children[children.len() - 1]);
            0.5 * (out[first].x + out[last].x)
        }
        _ => {
            let slot = *next_slot as f64;
            *next_slot += 1;
            slot
        }
    };
    out[me].x = x;
    me
}

fn sensor_text(plan: &Plan) -> String {
    let mut s = plan.sensor.kind.to_string();
    if let Some(t) = plan.sensor.tolerance {
        s.push_str(&format!(" ±{:.0} %", t * 100.0));
    }
    if let Some(d) = plan.sensor.delta_mm {
        s.push_str(&format!(" ±{d} mm"));
    }
    s
}

/// `plan.svg` of a plan.
pub fn plan_svg(plan: &Plan) -> Result<String, ShowError> {
    let senses_direction = plan.sensor.model().is_ok_and(SensorModel::senses_direction);
    let mut laid = Vec::new();
    let mut slots = 0usize;
    lay(
        plan,
        &plan.root,
        0,
        None,
        senses_direction,
        &mut slots,
        &mut laid,
    );
    let widest = laid
        .iter()
        .flat_map(|l| {
            l.lines
                .iter()
                .map(String::as_str)
                .chain(l.parent.as_ref().map(|(_, c)| c.as_str()))
        })
        .map(|t| text_width(t, TEXT_PX))
        .fold(0.0, f64::max);
    let slot_px = widest + 28.0;
    let depth = laid.iter().map(|l| l.depth).max().unwrap_or(0);
    let title = format!(
        "Plan for {} ({} planner, sensor {}): {} pushes worst case, {} if the first push rotates; goal: {}",
        plan.part.name,
        plan.planner,
        sensor_text(plan),
        plan.length,
        plan.length_if_first_push_rotates,
        plan.goal
    );
    let states: Vec<String> = plan
        .states
        .iter()
        .map(|s| format!("{}: {:.2}°", s.id, s.psi_deg))
        .collect();
    let mut states_line = format!("states (ψ): {}", states.join(", "));
    if states_line.chars().count() > 160 {
        states_line = states_line.chars().take(157).collect::<String>() + "…";
    }
    let width = (2.0 * SIDE_PX + slots as f64 * slot_px)
        .max(text_width(&title, 16.0) + 2.0 * SIDE_PX)
        .max(760.0);
    let height = HEADER_PX + depth as f64 * LEVEL_PX + BOX_PX + 30.0;
    // The tree centred in the width.
    let left = 0.5 * (width - slots as f64 * slot_px) + 0.5 * slot_px;
    let at = |l: &Laid| (left + l.x * slot_px, HEADER_PX + l.depth as f64 * LEVEL_PX);
    let mut svg = Svg::new(
        width,
        height,
        &[
            ("data-figure", Figure::Plan.file_name().into()),
            ("data-nodes", laid.len().to_string()),
        ],
    );
    svg.text(width / 2.0, 26.0, 16.0, "middle", &title);
    svg.text(width / 2.0, 46.0, 12.0, "middle", &states_line);
    svg.text(
        width / 2.0,
        66.0,
        12.0,
        "middle",
        "box: rotate CCW by θ (± margin), then push; rounded green: done; edge: the reading that leads there",
    );

    // Edges first, under the boxes and their labels.
    for l in &laid {
        if let Some((p, _)) = &l.parent {
            let (cx, cy) = at(l);
            let (px_, py) = at(&laid[*p]);
            svg.line(
                (px_, py + BOX_PX),
                (cx, cy),
                &[
                    ("class", "edge".into()),
                    ("stroke", "#555555".into()),
                    ("stroke-width", "1.5".into()),
                ],
            );
        }
    }
    for l in &laid {
        let (cx, cy) = at(l);
        if let Some((_, condition)) = &l.parent {
            let w = text_width(condition, TEXT_PX) + 8.0;
            svg.elem(
                "rect",
                &[
                    ("x", px(cx - w / 2.0)),
                    ("y", px(cy - 24.0)),
                    ("width", px(w)),
                    ("height", "16".into()),
                    ("fill", "#ffffff".into()),
                    ("opacity", "0.9".into()),
                ],
            );
            svg.text_styled(cx, cy - 12.0, TEXT_PX, "middle", "#1f3f77", condition);
        }
        let w = l
            .lines
            .iter()
            .map(|t| text_width(t, TEXT_PX))
            .fold(0.0, f64::max)
            + 16.0;
        let (fill, rx) = if l.done {
            ("#dff0d8", "16")
        } else {
            ("#eef3fa", "3")
        };
        svg.elem(
            "rect",
            &[
                ("class", if l.done { "done" } else { "push" }.into()),
                ("x", px(cx - w / 2.0)),
                ("y", px(cy)),
                ("width", px(w)),
                ("height", px(BOX_PX)),
                ("rx", rx.into()),
                ("fill", fill.into()),
                ("stroke", "#333333".into()),
                ("stroke-width", "1.2".into()),
            ],
        );
        svg.text(cx, cy + 16.0, TEXT_PX, "middle", &l.lines[0]);
        svg.text(cx, cy + 32.0, TEXT_PX, "middle", &l.lines[1]);
    }
    Ok(svg.finish())
}

#[cfg(test)]
mod tests {
    use super::margin;

    #[test]
    fn small_margins_keep_three_digits() {
        assert_eq!(margin(11.5), "11.50°");
        assert_eq!(margin(0.0101), "0.0101°");
        assert_eq!(margin(0.5), "0.500°");
    }
}
