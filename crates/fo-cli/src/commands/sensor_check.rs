//! `fo sensor-check`: the paper's two rules of thumb for choosing a force/torque sensor
//! (§7.1.4), checked for every stable edge of a part.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use fo_geom::{Mechanics, Rotation};
use fo_sense::FtSensor;
use fo_sense::sensitivity::{EdgeLoad, RulesOfThumb, SensorCheck};
use serde::Serialize;

use crate::{args, load};
use fo_geom::number::short;

/// Lever arm (m) that turns the force resolution into the default torque resolution.
const DEFAULT_TORQUE_ARM_M: f64 = 0.05;

/// Flags of `fo sensor-check`.
#[derive(Debug, clap::Args, PartialEq)]
pub struct Args {
    /// Part file (.toml, or .json).
    pub part: PathBuf,
    /// Force resolution of the sensor (N), e.g. 0.04 for the paper's sensor.
    #[arg(long, value_name = "R", allow_negative_numbers = true, value_parser = args::positive)]
    pub resolution_n: f64,
    /// Fence face x = X in the sensor frame (mm, signed).
    #[arg(long, value_name = "X", allow_hyphen_values = true, value_parser = args::fence_x_mm)]
    pub fence_x_mm: f64,
    /// Torque resolution about z (N·m); default: the force resolution times 50 mm.
    #[arg(long, value_name = "NM", allow_negative_numbers = true, value_parser = args::positive)]
    pub torque_resolution_nm: Option<f64>,
    /// Where the centre of mass meets the fence, across it, from the sensor axis (mm).
    #[arg(
        long,
        value_name = "Y",
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_parser = args::fence_x_mm
    )]
    pub offset_y_mm: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One stable edge in the JSON report (field names are a stable interface).
#[derive(Debug, Serialize)]
struct EdgeJson {
    state: usize,
    psi_deg: f64,
    edge_length_mm: f64,
    /// Contact jump on landing, CW and CCW: the contact vertex's distance to the foot of the
    /// centre of mass (mm).
    jump_mm: [f64; 2],
    ideal_force_n: [f64; 2],
    /// Worst contact-location uncertainty of the two arrivals (mm, eq. 6).
    contact_uncertainty_mm: f64,
    edge_ratio: f64,
    force_ratio: f64,
    edge_ok: bool,
    force_ok: bool,
}

#[derive(Debug, Serialize)]
struct Report {
    part: String,
    resolution_n: f64,
    torque_resolution_nm: f64,
    fence_x_mm: f64,
    offset_y_mm: f64,
    edge_factor: f64,
    force_factor: f64,
    edges: Vec<EdgeJson>,
}

fn finite(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        bail!("--{name}: {v} is not a finite number");
    }
    Ok(())
}

fn positive(name: &str, v: f64) -> Result<()> {
    finite(name, v)?;
    if v <= 0.0 {
        bail!("--{name}: {v} must be > 0");
    }
    Ok(())
}

fn report(args: &Args) -> Result<Report> {
    positive("resolution-n", args.resolution_n)?;
    finite("fence-x-mm", args.fence_x_mm)?;
    finite("offset-y-mm", args.offset_y_mm)?;
    let torque = args
        .torque_resolution_nm
        .unwrap_or(args.resolution_n * DEFAULT_TORQUE_ARM_M);
    positive("torque-resolution-nm", torque)?;
    // No sensor resolves coarser (the bounds of a sensor description, FtSensor::validate).
    use fo_sense::sensor::{MAX_FORCE_N, MAX_TORQUE_NM};
    if args.resolution_n > MAX_FORCE_N {
        bail!(
            "--resolution-n {:e}: at most {MAX_FORCE_N:e} N",
            args.resolution_n
        );
    }
    if torque > MAX_TORQUE_NM {
        bail!(
            "--torque-resolution-nm {torque}: at most {MAX_TORQUE_NM:e} N·m (--resolution-n × {DEFAULT_TORQUE_ARM_M} m where not given)"
        );
    }
    let part = load::part(&args.part)?;
    let mechanics = Mechanics::new(&part);
    let model = mechanics.push_model();
    let forces = mechanics.ideal_forces()?;
    let rules = RulesOfThumb::default();
    let check = SensorCheck {
        sensor: FtSensor::ideal()
            .with_resolution(Some(args.resolution_n), Some(torque))
            .with_fence_sensor_x_m(args.fence_x_mm * 1e-3),
        rules,
    };
    let c = part.center_of_mass();
    let mut edges = Vec::new();
    for (st, f) in model.states().iter().zip(forces) {
        let [a, b] = st.edge_m;
        let d = b - a;
        let foot = a + d * ((c - a).dot(&d) / d.norm_squared());
        let mut worst: Option<fo_sense::EdgeCheck> = None;
        let mut jumps = [0.0; 2];
        for (k, dir) in Rotation::BOTH.into_iter().enumerate() {
            let jump_m = (st.contact_vertex(dir) - foot).norm();
            jumps[k] = jump_m * 1e3;
            let edge = EdgeLoad {
                edge_length_m: st.edge_length_m(),
                force_n: f.for_direction(dir),
                // Before landing the contact is at the vertex, up to the jump away from the
                // foot of the centre of mass, on either side of the offset.
                contact_y_m: args.offset_y_mm.abs() * 1e-3 + jump_m,
            };
            let e = check.edge(&edge)?;
            worst = Some(match worst {
                None => e,
                Some(w) => fo_sense::EdgeCheck {
                    contact_uncertainty_m: w.contact_uncertainty_m.max(e.contact_uncertainty_m),
                    edge_ratio: w.edge_ratio.min(e.edge_ratio),
                    force_ratio: w.force_ratio.min(e.force_ratio),
                    edge_ok: w.edge_ok && e.edge_ok,
                    force_ok: w.force_ok && e.force_ok,
                },
            });
        }
        let Some(w) = worst else { continue };
        edges.push(EdgeJson {
            state: st.id,
            psi_deg: st.psi_rad.to_degrees(),
            edge_length_mm: st.edge_length_m() * 1e3,
            jump_mm: jumps,
            ideal_force_n: [f.cw_n, f.ccw_n],
            contact_uncertainty_mm: w.contact_uncertainty_m * 1e3,
            edge_ratio: w.edge_ratio,
            force_ratio: w.force_ratio,
            edge_ok: w.edge_ok,
            force_ok: w.force_ok,
        });
    }
    Ok(Report {
        part: part.name().to_owned(),
        resolution_n: args.resolution_n,
        torque_resolution_nm: torque,
        fence_x_mm: args.fence_x_mm,
        offset_y_mm: args.offset_y_mm,
        edge_factor: rules.edge_factor,
        force_factor: rules.force_factor,
        edges,
    })
}

/// A table number: `decimals` after the point, or three significant digits in scientific
/// notation once it would not fit its column (a resolution of 1e-9 N makes ratios of 1e8).
fn fixed(x: f64, decimals: usize) -> String {
    if x.is_finite() && x.abs() < 1e5 {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

fn yes_no(ok: bool) -> &'static str {
    if ok { "yes" } else { "NO" }
}

fn print_text(r: &Report) {
    crate::outln!(
        "sensor check for part {} (paper §7.1.4 rules of thumb)",
        r.part
    );
    crate::outln!(
        "  resolution {} N, {} N·m; fence at x = {} mm; centre of mass {} mm off the sensor axis",
        short(r.resolution_n),
        short(r.torque_resolution_nm),
        short(r.fence_x_mm),
        short(r.offset_y_mm)
    );
    crate::outln!(
        "  rule 1: edge ≥ {}× contact uncertainty δy (eq. 6 at the ideal force); rule 2: force ≥ {}× resolution",
        r.edge_factor,
        r.force_factor
    );
    crate::outln!();
    crate::outln!(
        "  {:>5} {:>8} {:>9} {:>17} {:>17} {:>8} {:>8} {:>6} {:>8} {:>6}",
        "state",
        "ψ (°)",
        "edge (mm)",
        "jump cw/ccw (mm)",
        "f cw/ccw (N)",
        "δy (mm)",
        "edge/δy",
        "rule 1",
        "f/R",
        "rule 2"
    );
    for e in &r.edges {
        crate::outln!(
            "  {:>5} {:>8.2} {:>9.2} {:>8.2}/{:<8.2} {:>8}/{:<8} {:>8} {:>8} {:>6} {:>8} {:>6}",
            e.state,
            e.psi_deg,
            e.edge_length_mm,
            e.jump_mm[0],
            e.jump_mm[1],
            fixed(e.ideal_force_n[0], 3),
            fixed(e.ideal_force_n[1], 3),
            fixed(e.contact_uncertainty_mm, 3),
            fixed(e.edge_ratio, 1),
            yes_no(e.edge_ok),
            fixed(e.force_ratio, 1),
            yes_no(e.force_ok)
        );
    }
    let n = r.edges.len();
    let edge_ok = r.edges.iter().filter(|e| e.edge_ok).count();
    let force_ok = r.edges.iter().filter(|e| e.force_ok).count();
    crate::outln!();
    crate::outln!("  rule 1 holds for {edge_ok} of {n} stable edges, rule 2 for {force_ok} of {n}");
}

/// Runs `fo sensor-check`.
pub fn run(args: &Args) -> Result<ExitCode> {
    let r = report(args)?;
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print_text(&r);
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    #[test]
    fn parses_sensor_check_flags() {
        let cli = Cli::try_parse_from([
            "fo",
            "sensor-check",
            "p.toml",
            "--resolution-n",
            "0.04",
            "--fence-x-mm",
            "-50",
            "--offset-y-mm",
            "-3",
        ])
        .expect("parses");
        let Command::SensorCheck(args) = cli.command else {
            panic!("expected the sensor-check subcommand")
        };
        assert_eq!(
            (args.resolution_n, args.fence_x_mm, args.offset_y_mm),
            (0.04, -50.0, -3.0)
        );
        assert_eq!(args.torque_resolution_nm, None);
        assert!(
            Cli::try_parse_from(["fo", "sensor-check", "p.toml", "--fence-x-mm", "-50"]).is_err()
        );
    }
}
