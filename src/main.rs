//! The `fo` binary; the command itself lives in the `fo-cli` crate.

fn main() -> std::process::ExitCode {
    fo_cli::main()
}
