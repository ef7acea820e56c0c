//! What the CLI's process tests share: running `fo` from the workspace, its output as text,
//! shipped parts by name, and a scratch directory per test.
#![allow(dead_code)] // each test file uses its own share of these

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The workspace root, where `parts/` is.
pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `fo args…`, run from the workspace root with no standard input, not yet started.
pub fn fo_command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fo"));
    c.args(args).current_dir(workspace()).stdin(Stdio::null());
    c
}

/// Runs `fo args…` from the workspace root.
pub fn fo(args: &[&str]) -> Output {
    fo_in(&workspace(), args)
}

/// Runs `fo args…` from `dir`.
pub fn fo_in(dir: &Path, args: &[&str]) -> Output {
    fo_command(args).current_dir(dir).output().expect("fo runs")
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The path of the shipped part `parts/{name}.toml`.
pub fn part(name: &str) -> String {
    workspace()
        .join("parts")
        .join(format!("{name}.toml"))
        .display()
        .to_string()
}

/// A fresh directory under the system temp dir for one test, removed when dropped.
pub struct TempDir(PathBuf);

impl TempDir {
    /// The directory of `test` in this test file and process.
    pub fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "fo-{}-{}-{test}",
            env!("CARGO_CRATE_NAME"),
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).expect("temp dir");
        Self(dir)
    }

    /// The file `name` in it.
    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The file `name` in it, as an argument.
    pub fn path(&self, name: &str) -> String {
        self.join(name).display().to_string()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        // ok: a directory left in the temp dir is harmless.
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
