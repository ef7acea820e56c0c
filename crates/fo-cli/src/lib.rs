//! The `fo` binary: plan and simulate force-sensing part orienting (its `main` is the root
//! package's `src/main.rs`, which calls [`main`]).

use std::process::ExitCode;

use clap::Parser;

mod cli;
mod commands;
mod load;

/// Parses the command line, runs the subcommand and turns its result into the exit code.
#[must_use]
pub fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match commands::run(cli.command) {
        Ok(code) => code,
        Err(err) => {
            // One line: the error and its causes, joined by ": ".
            eprintln!("fo: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
