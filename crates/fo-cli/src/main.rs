//! The `fo` binary: plan and simulate force-sensing part orienting.

use std::process::ExitCode;

use clap::Parser;

mod cli;
mod commands;
mod load;

fn main() -> ExitCode {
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
