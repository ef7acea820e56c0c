//! One module per subcommand, each with its clap `Args` and a `run`.

use std::process::ExitCode;

use anyhow::Result;

use crate::cli::Command;

pub mod calibrate;
pub mod check;
pub mod compare;
pub mod netft_sim;
pub mod part;
pub mod plan;
pub mod push;
pub mod sense;
pub mod sensor_check;
pub mod show;
pub mod sim;

/// Runs one subcommand; only `main` turns the result into an exit code.
pub fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Part(args) => part::run(&args),
        Command::Push(args) => push::run(&args),
        Command::Check(args) => check::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Sense(args) => sense::run(&args),
        Command::NetftSim(args) => netft_sim::run(&args),
        Command::SensorCheck(args) => sensor_check::run(&args),
        Command::Sim(args) => sim::run(&args),
        Command::Show(args) => show::run(&args),
    }
}
