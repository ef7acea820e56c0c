//! One module per subcommand, each with its clap `Args` and a `run`.

use std::process::ExitCode;

use anyhow::Result;

use crate::cli::Command;

pub mod part;

/// Runs one subcommand; only `main` turns the result into an exit code.
pub fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Part(args) => part::run(&args),
    }
}
