//! The `fo` binary: plan and simulate force-sensing part orienting (its `main` is the root
//! package's `src/main.rs`, which calls [`main`]).

use std::process::ExitCode;

use clap::Parser;

mod args;
mod cli;
mod commands;
mod interrupt;
mod load;
pub mod out;

/// Parses the command line, runs the subcommand and turns its result into the exit code.
#[must_use]
pub fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout as clap writes them.
        Err(err) if !err.use_stderr() => {
            let _ = err.print();
            return ExitCode::SUCCESS;
        }
        // A usage error in one line: clap's message without its hint, exit status 2.
        Err(err) => {
            let text = err.to_string();
            let message: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with("For more information"))
                .collect();
            let message = message.join(" ");
            eprintln!(
                "fo: {}",
                message
                    .strip_prefix("error: ")
                    .map_or(message.clone(), |m| format!("error: {m}"))
            );
            return ExitCode::from(2);
        }
    };
    match commands::run(cli.command).and_then(|code| out::finish().map(|()| code)) {
        Ok(code) => code,
        Err(err) => {
            // One line: the error and its causes, joined by ": ".
            eprintln!("fo: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
