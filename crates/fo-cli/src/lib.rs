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
mod usage;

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
            crate::errln!(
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
        // An output that is a closed pipe (`--trace /dev/stdout | head -c1`) ends the program
        // quietly, as a closed standard output does.
        Err(err) if closed_pipe(&err) => ExitCode::SUCCESS,
        Err(err) => {
            crate::errln!("fo: error: {}", one_line(&err));
            if usage::is_usage(&err) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// Whether `err` comes from writing into a pipe whose reader has gone (an I/O error of its own,
/// or one the trace and log writers pass on as theirs).
fn closed_pipe(err: &anyhow::Error) -> bool {
    let broken = |e: &std::io::Error| e.kind() == std::io::ErrorKind::BrokenPipe;
    err.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().is_some_and(broken)
            || matches!(cause.downcast_ref(), Some(fo_sense::SenseError::Io(e)) if broken(e))
            || matches!(cause.downcast_ref(), Some(fo_mcap::LogError::Io(e)) if broken(e))
    })
}

/// The error and its causes in one line, joined by ": ", each cause once: a library error that
/// already says its cause in its own message is not followed by that cause again.
fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = cause.to_string().replace('\n', " ");
        if line.ends_with(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("inner")]
    struct Inner;

    #[derive(Debug, thiserror::Error)]
    #[error("outer: {0}")]
    struct SaysItsCause(#[source] Inner);

    #[derive(Debug, thiserror::Error)]
    #[error("outer")]
    struct Wraps(#[source] Inner);

    #[test]
    fn causes_are_joined_once() {
        let said = anyhow::Error::new(SaysItsCause(Inner)).context("file.json");
        assert_eq!(one_line(&said), "file.json: outer: inner");
        let wrapped = anyhow::Error::new(Wraps(Inner)).context("file.json");
        assert_eq!(one_line(&wrapped), "file.json: outer: inner");
    }
}
