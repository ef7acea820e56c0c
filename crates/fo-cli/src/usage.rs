//! Usage errors found after parsing: a flag given where it does not apply (`--tolerance`
//! without `--sensor force`). They exit with status 2, as clap's own usage errors do.

use std::fmt;

/// A flag given where it does not apply; the message names it as the user wrote it.
#[derive(Debug)]
pub struct Usage(pub String);

impl fmt::Display for Usage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// Whether `err` is a [`Usage`] error or was caused by one.
pub fn is_usage(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| cause.is::<Usage>())
}
