//! Human-readable output of a plan: an indented tree and Graphviz DOT.

use std::fmt::Write;

use crate::executor::BranchCondition;
use crate::plan::{Node, Plan};
use crate::sensor::SensorModel;

fn senses_direction(plan: &Plan) -> bool {
    plan.sensor.model().is_ok_and(SensorModel::senses_direction)
}

fn ids(states: &[usize]) -> String {
    let s: Vec<String> = states.iter().map(usize::to_string).collect();
    format!("{{{}}}", s.join(","))
}

fn sensor_text(plan: &Plan) -> String {
    let mut s = plan.sensor.kind.to_string();
    if let Some(t) = plan.sensor.tolerance {
        let _ = write!(s, " ±{}%", fo_geom::number::short(t * 100.0));
    }
    if let Some(d) = plan.sensor.delta_mm {
        let _ = write!(s, " ±{} mm", fo_geom::number::short(d));
    }
    if let Some(iv) = &plan.sensor.force_intervals {
        let _ = write!(
            s,
            ", {} state-direction intervals from {}",
            iv.intervals.len(),
            iv.source
        );
    }
    s
}

/// The plan as an indented tree, one line per node, with a header giving its lengths.
#[must_use]
pub fn tree_text(plan: &Plan) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "plan for {} ({} planner, sensor {}): {} pushes worst case, {} if the first push rotates; goal: {}",
        plan.part.name,
        plan.planner,
        sensor_text(plan),
        plan.length,
        plan.length_if_first_push_rotates,
        plan.goal
    );
    let state = |s: &crate::plan::StateEntry| format!("{}: {:.2}°", s.id, s.psi_deg);
    if plan.is_multi_part() {
        // Several parts: each part's states (ψ in its own frame), ids counted over all parts.
        let parts: Vec<String> = plan
            .parts
            .iter()
            .map(|p| {
                let states: Vec<String> = plan
                    .states
                    .iter()
                    .skip(p.first_state)
                    .take(p.n)
                    .map(state)
                    .collect();
                format!("{} {}", p.name, states.join(", "))
            })
            .collect();
        let _ = writeln!(out, "states (ψ): {}", parts.join("; "));
    } else if !plan.centres_of_mass.is_empty() {
        // Centres of mass: each stable angle with the ids of every sample's state there.
        let mut angles: Vec<(f64, Vec<usize>)> = Vec::new();
        for s in &plan.states {
            match angles
                .iter_mut()
                .find(|(psi, _)| same_angle(*psi, s.psi_deg))
            {
                Some((_, ids)) => ids.push(s.id),
                None => angles.push((s.psi_deg, vec![s.id])),
            }
        }
        angles.sort_by(|a, b| a.0.total_cmp(&b.0));
        let list: Vec<String> = angles
            .iter()
            .map(|(psi, states)| format!("{psi:.2}° {}", ids(states)))
            .collect();
        let _ = writeln!(
            out,
            "states (ψ) over {} centres of mass: {}",
            plan.centres_of_mass.len(),
            list.join(", ")
        );
    } else {
        let states: Vec<String> = plan.states.iter().map(state).collect();
        let _ = writeln!(out, "states (ψ): {}", states.join(", "));
    }
    let dir = senses_direction(plan);
    write_node(&mut out, plan, &plan.root, "", dir);
    out
}

/// The part a done node ends with, as its label names it: `"hammer, "` for a plan of several
/// parts, nothing for one part's.
fn leaf_part(plan: &Plan, states: &[usize]) -> String {
    match states.first().and_then(|&s| plan.part_of_state(s)) {
        Some(p) => format!("{}, ", p.name),
        None => String::new(),
    }
}

/// Whether every state of `states` lies on one stable angle: one state, or for a plan of
/// centres of mass one edge whichever the centre of mass.
fn one_edge(plan: &Plan, states: &[usize]) -> bool {
    let psi = |s: &usize| plan.psi_deg(*s).unwrap_or(f64::NAN);
    states
        .first()
        .is_some_and(|f| states.iter().all(|s| same_angle(psi(s), psi(f))))
}

/// Whether two stable angles (degrees) are one: the same edge's ψ, computed for two centres of
/// mass, differs by round-off only.
fn same_angle(a_deg: f64, b_deg: f64) -> bool {
    (a_deg - b_deg).abs() < 1e-9
}

fn node_label(plan: &Plan, node: &Node) -> String {
    match node {
        Node::Done(d) if d.states.len() > 1 && one_edge(plan, &d.states) => format!(
            "{} done: state {} (ψ = {:.2}°) whichever the centre of mass",
            ids(&d.states),
            d.states[0],
            plan.psi_deg(d.states[0]).unwrap_or(f64::NAN)
        ),
        Node::Done(d) => match d.states.as_slice() {
            [one] => format!(
                "{} done: {}state {one} (ψ = {:.2}°)",
                ids(&d.states),
                leaf_part(plan, &d.states),
                plan.psi_deg(*one).unwrap_or(f64::NAN)
            ),
            [] => "{} done".to_owned(),
            more @ [first, ..] => format!(
                "{} done: {}symmetry class of state {first} (ψ = {:.2}°)",
                ids(more),
                leaf_part(plan, more),
                plan.psi_deg(*first).unwrap_or(f64::NAN)
            ),
        },
        Node::Push(p) => format!(
            "{} rotate {:.2}° CCW (±{:.2}°), push",
            ids(&p.states),
            p.action.rotate_ccw_deg,
            p.action.margin_deg
        ),
    }
}

fn write_node(out: &mut String, plan: &Plan, node: &Node, indent: &str, dir: bool) {
    if indent.is_empty() {
        let _ = writeln!(out, "{}", node_label(plan, node));
    }
    if let Node::Push(p) = node {
        let count = p.branches.len();
        for (k, b) in p.branches.iter().enumerate() {
            let last = k + 1 == count;
            let _ = writeln!(
                out,
                "{indent}{}{} → {}",
                if last { "└─ " } else { "├─ " },
                BranchCondition::of(b, dir),
                node_label(plan, &b.node)
            );
            let deeper = format!("{indent}{}", if last { "   " } else { "│  " });
            write_node_children(out, plan, &b.node, &deeper, dir);
        }
    }
}

fn write_node_children(out: &mut String, plan: &Plan, node: &Node, indent: &str, dir: bool) {
    if matches!(node, Node::Push(_)) {
        write_node(out, plan, node, indent, dir);
    }
}

/// The plan as a Graphviz digraph: one box per push node, one ellipse per goal, edges labelled
/// with the reading conditions.
#[must_use]
pub fn dot(plan: &Plan) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph plan {{");
    let _ = writeln!(
        out,
        "  label=\"{} — {} planner, sensor {}, {} pushes\";",
        dot_escape(&plan.part.name),
        plan.planner,
        sensor_text(plan),
        plan.length
    );
    let _ = writeln!(out, "  node [fontname=\"Helvetica\"];");
    let mut next = 0usize;
    dot_node(
        &mut out,
        plan,
        &plan.root,
        &mut next,
        senses_direction(plan),
    );
    let _ = writeln!(out, "}}");
    out
}

/// `text` inside a DOT double-quoted string: quotes and backslashes escaped, a line end as
/// DOT's `\n`, other control characters dropped (a plan file's part name is anybody's text).
fn dot_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

fn dot_node(out: &mut String, plan: &Plan, node: &Node, next: &mut usize, dir: bool) -> usize {
    let id = *next;
    *next += 1;
    match node {
        Node::Done(d) => {
            let _ = writeln!(
                out,
                "  n{id} [shape=ellipse, label=\"{}{}\\ndone, ψ = {:.2}°\"];",
                dot_escape(&leaf_part(plan, &d.states)),
                ids(&d.states),
                d.states
                    .first()
                    .and_then(|&s| plan.psi_deg(s))
                    .unwrap_or(f64::NAN)
            );
        }
        Node::Push(p) => {
            let _ = writeln!(
                out,
                "  n{id} [shape=box, label=\"{}\\nrotate {:.2}° (±{:.2}°)\"];",
                ids(&p.states),
                p.action.rotate_ccw_deg,
                p.action.margin_deg
            );
            for b in &p.branches {
                let child = dot_node(out, plan, &b.node, next, dir);
                let condition = BranchCondition::of(b, dir);
                let _ = writeln!(out, "  n{id} -> n{child} [label=\"{condition}\"];");
            }
        }
    }
    id
}

#[cfg(test)]
mod tests {
    #[test]
    fn dot_strings_are_escaped() {
        assert_eq!(super::dot_escape("a\"b\\c\nd\te|f"), "a\\\"b\\\\c\\nde|f");
    }
}
