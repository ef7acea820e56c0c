//! `fo part`: a summary of a part's push mechanics, as text or JSON.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use fo_geom::{Mechanics, Part};
use nalgebra::Point2;
use serde::Serialize;

use crate::{args, load};

/// Flags of `fo part`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json).
    pub part: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also predict one push from this facing angle (degrees).
    #[arg(long, value_name = "PHI", allow_hyphen_values = true, value_parser = args::facing_deg)]
    pub facing_deg: Option<f64>,
}

/// The JSON summary (field names are a stable interface).
#[derive(Debug, Serialize)]
struct Summary {
    name: String,
    n: usize,
    period_count: usize,
    area_mm2: f64,
    center_of_mass_mm: [f64; 2],
    mass_kg: f64,
    friction: f64,
    sliding_friction_n: f64,
    hull_mm: Vec<[f64; 2]>,
    unstable_edges: Vec<UnstableJson>,
    stable_states: Vec<StateJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    push: Option<PushJson>,
}

#[derive(Debug, Serialize)]
struct UnstableJson {
    edge_mm: [[f64; 2]; 2],
    normal_deg: f64,
}

#[derive(Debug, Serialize)]
struct StateJson {
    id: usize,
    psi_deg: f64,
    edge_mm: [[f64; 2]; 2],
    edge_length_mm: f64,
    basin_deg: [f64; 2],
    width_mm: f64,
    ideal_force_n: ForcesJson,
}

#[derive(Debug, Serialize)]
struct ForcesJson {
    cw: f64,
    ccw: f64,
}

#[derive(Debug, Serialize)]
struct PushJson {
    facing_deg: f64,
    final_state: usize,
    direction: &'static str,
}

fn mm(p: Point2<f64>) -> [f64; 2] {
    [p.x * 1e3, p.y * 1e3]
}

fn summarise(part: &Part, facing_deg: Option<f64>) -> Result<Summary> {
    let mechanics = Mechanics::new(part);
    let model = mechanics.push_model();
    let forces = mechanics.ideal_forces()?;
    let push = match facing_deg {
        None => None,
        Some(phi) => {
            let out = model
                .push(phi.to_radians())
                .with_context(|| format!("--facing-deg {phi}"))?;
            let Some(direction) = out.direction else {
                anyhow::bail!(
                    "--facing-deg {phi}: the part meets the fence flat on state {} (a stable angle): no rotation, the push model predicts no direction",
                    out.state
                );
            };
            Some(PushJson {
                facing_deg: phi,
                final_state: out.state,
                direction: direction.as_str(),
            })
        }
    };
    Ok(Summary {
        name: part.name().to_owned(),
        n: model.n(),
        period_count: model.period_count(),
        area_mm2: part.area_m2() * 1e6,
        center_of_mass_mm: mm(part.center_of_mass()),
        mass_kg: part.mass_kg(),
        friction: part.friction(),
        sliding_friction_n: part.sliding_friction_n(),
        hull_mm: part.hull().iter().copied().map(mm).collect(),
        unstable_edges: model
            .unstable_edges()
            .iter()
            .map(|e| UnstableJson {
                edge_mm: e.edge_m.map(mm),
                normal_deg: e.normal_rad.to_degrees(),
            })
            .collect(),
        stable_states: model
            .states()
            .iter()
            .zip(forces)
            .map(|(s, f)| StateJson {
                id: s.id,
                psi_deg: s.psi_rad.to_degrees(),
                edge_mm: s.edge_m.map(mm),
                edge_length_mm: s.edge_length_m() * 1e3,
                basin_deg: [s.basin.lo_rad.to_degrees(), s.basin.hi_rad.to_degrees()],
                width_mm: model.width(s.psi_rad) * 1e3,
                ideal_force_n: ForcesJson {
                    cw: f.cw_n,
                    ccw: f.ccw_n,
                },
            })
            .collect(),
        push,
    })
}

fn print_text(s: &Summary) {
    crate::outln!("part {}", s.name);
    crate::outln!(
        "  area {:.1} mm², centre of mass ({:.3}, {:.3}) mm, mass {} kg, friction {}, μmg {:.4} N",
        s.area_mm2,
        s.center_of_mass_mm[0],
        s.center_of_mass_mm[1],
        s.mass_kg,
        s.friction,
        s.sliding_friction_n
    );
    crate::outln!(
        "  stable states n = {}, push-function periods p = {}",
        s.n,
        s.period_count
    );
    if s.unstable_edges.is_empty() {
        crate::outln!("  unstable edges: none");
    } else {
        crate::outln!("  unstable edges: {}", s.unstable_edges.len());
        for e in &s.unstable_edges {
            crate::outln!(
                "    normal {:7.2}°  ({:.2}, {:.2}) – ({:.2}, {:.2}) mm",
                e.normal_deg,
                e.edge_mm[0][0],
                e.edge_mm[0][1],
                e.edge_mm[1][0],
                e.edge_mm[1][1]
            );
        }
    }
    crate::outln!();
    crate::outln!(
        "  {:>3} {:>8}  {:<34} {:>9}  {:>19}  {:>9}  {:>8}  {:>8}",
        "id",
        "ψ (°)",
        "edge (mm)",
        "len (mm)",
        "basin (°)",
        "width (mm)",
        "f_cw (N)",
        "f_ccw (N)"
    );
    for st in &s.stable_states {
        let edge = format!(
            "({:.2}, {:.2}) – ({:.2}, {:.2})",
            st.edge_mm[0][0], st.edge_mm[0][1], st.edge_mm[1][0], st.edge_mm[1][1]
        );
        crate::outln!(
            "  {:>3} {:>8.3}  {:<34} {:>9.2}  [{:>8.3}, {:>8.3}]  {:>9.3}  {:>8.4}  {:>8.4}",
            st.id,
            st.psi_deg,
            edge,
            st.edge_length_mm,
            st.basin_deg[0],
            st.basin_deg[1],
            st.width_mm,
            st.ideal_force_n.cw,
            st.ideal_force_n.ccw
        );
    }
    if let Some(p) = &s.push {
        crate::outln!();
        crate::outln!(
            "  push from facing {}°: lands on state {} turning {}",
            p.facing_deg,
            p.final_state,
            p.direction
        );
    }
}

/// Runs `fo part`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let part = load::part(&args.part)?;
    let summary =
        summarise(&part, args.facing_deg).with_context(|| format!("{}", args.part.display()))?;
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_text(&summary);
    }
    Ok(ExitCode::SUCCESS)
}
