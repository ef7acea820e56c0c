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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_part_flags() {
        let cli = Cli::try_parse_from(["fo", "part", "parts/a.toml", "--json", "--facing-deg", "-20"])
            .expect("parses");
        let Command::Part(args) = cli.command;
        assert!(args.json);
        assert_eq!(args.facing_deg, Some(-20.0));
    }

    #[test]
    fn rejects_missing_part() {
        assert!(Cli::try_parse_from(["fo", "part"]).is_err());
    }
}
