//! Command-line structure of `fo` (clap derive); each subcommand's flags live beside its `run`.

use clap::{Parser, Subcommand};

use crate::commands;

/// Plan and simulate force-sensing part orienting: push-align plans for parts on a conveyor,
/// sensed with a force/torque fence.
#[derive(Debug, Parser, PartialEq)]
#[command(name = "fo", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands of `fo`.
#[derive(Debug, Subcommand, PartialEq)]
pub enum Command {
    /// Summarise a part: stable states, basins, ideal forces, symmetry.
    Part(commands::part::Args),
    // (more subcommands are registered here)
    /// Observe one push from a force/torque trace, or every push of a live Net F/T stream
    /// (`--netft`): direction, steps, forces, anomalies.
    Sense(commands::sense::Args),
    /// A stand-in ATI Net F/T on loopback replaying a trace over RDT, for `fo sense --netft`.
    NetftSim(commands::netft_sim::Args),
    /// Check a force/torque sensor against a part with the paper's rules of thumb.
    SensorCheck(commands::sensor_check::Args),
    /// Simulate one push of a part from a facing angle and compare it with the push model.
    Push(commands::push::Args),
    /// Physics check: simulated pushes over the circle against the push model.
    Check(commands::check::Args),
    /// Run whole plans in the simulated cell: trials from random orientations (paper §8).
    Sim(commands::sim::Args),
    /// Compute an orienting plan for a part and a sensor model.
    Plan(commands::plan::Args),
    /// Calibrate force readings per state and direction from recorded pushes (MCAP logs, CSV
    /// traces), for `fo plan --readings`.
    Calibrate(commands::calibrate::Args),
    /// Compare plan lengths across sensor models and parts (Markdown table).
    Compare(commands::compare::Args),
    /// Draw figures as SVG: a part's outline and push mechanics, a plan tree, a push trace,
    /// a `fo sim --json` report.
    Show(commands::show::Args),
}

/// A sensor model, as `--sensor` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SensorArg {
    /// No sensing: sensorless orienting to symmetry.
    None,
    /// Rotation direction of each push.
    Direction,
    /// Rotation direction and the force just before the step.
    Force,
    /// Width across the fence.
    Diameter,
}

impl From<SensorArg> for fo_plan::SensorKind {
    fn from(s: SensorArg) -> Self {
        match s {
            SensorArg::None => Self::None,
            SensorArg::Direction => Self::Direction,
            SensorArg::Force => Self::Force,
            SensorArg::Diameter => Self::Diameter,
        }
    }
}

/// A planner, as `--planner` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum PlannerArg {
    /// Minimal worst-case length (paper §5.1).
    #[default]
    Optimal,
    /// The greedy polynomial planner (paper §6.4).
    Greedy,
}

impl From<PlannerArg> for fo_plan::Algorithm {
    fn from(p: PlannerArg) -> Self {
        match p {
            PlannerArg::Optimal => Self::Optimal,
            PlannerArg::Greedy => Self::Greedy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_part_flags() {
        let cli = Cli::try_parse_from([
            "fo",
            "part",
            "parts/a.toml",
            "--json",
            "--facing-deg",
            "-20",
        ])
        .expect("parses");
        let Command::Part(args) = cli.command else {
            panic!("expected the part subcommand")
        };
        assert!(args.json);
        assert_eq!(args.facing_deg, Some(-20.0));
    }

    #[test]
    fn rejects_missing_part() {
        assert!(Cli::try_parse_from(["fo", "part"]).is_err());
    }
}
