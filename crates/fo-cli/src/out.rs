//! Writing a command's output (STYLE "a CLI is a Unix citizen"): through a locked stdout, a
//! closed pipe (`fo plan … | head -1`) ending the output quietly (nothing more is written and
//! the command exits with status 0, as ripgrep and most Rust tools do; a command that runs
//! until stopped checks [`closed`] and stops), any other write error (a full disk) kept for
//! `main` to report as one `fo: error:` line and exit status 1. Commands write with
//! [`outln!`](macro@crate::outln) and [`out!`](macro@crate::out); `main` calls [`finish`].

use std::fmt;
use std::io::{ErrorKind, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Result, bail};

/// Set once stdout has failed: later output is dropped.
static STOPPED: AtomicBool = AtomicBool::new(false);
/// The first write error that was not a closed pipe.
static ERROR: Mutex<Option<String>> = Mutex::new(None);

/// Writes formatted text to standard output (no newline added).
pub fn write(args: fmt::Arguments<'_>) {
    if STOPPED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        stop(&e);
    }
}

fn stop(e: &std::io::Error) {
    STOPPED.store(true, Ordering::Relaxed);
    if e.kind() != ErrorKind::BrokenPipe
        && let Ok(mut slot) = ERROR.lock()
    {
        slot.get_or_insert_with(|| e.to_string());
    }
}

/// Whether standard output has failed (a closed pipe or a write error): nothing more will be
/// written.
pub fn closed() -> bool {
    STOPPED.load(Ordering::Relaxed)
}

/// Flushes standard output; the error of any failed write (a closed pipe is none).
pub fn finish() -> Result<()> {
    if !STOPPED.load(Ordering::Relaxed)
        && let Err(e) = std::io::stdout().lock().flush()
    {
        stop(&e);
    }
    match ERROR.lock().ok().and_then(|slot| slot.clone()) {
        Some(e) => bail!("writing to standard output: {e}"),
        None => Ok(()),
    }
}

/// `println!` through [`write`](fn@crate::out::write).
#[macro_export]
macro_rules! outln {
    () => {
        $crate::out::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::out::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`write`](fn@crate::out::write).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write(format_args!($($arg)*))
    };
}

/// Writes formatted text to standard error, ignoring a failure: a closed or full standard
/// error (`fo … 2>&1 | head -1`) has nowhere left to report to, and must not end the command.
pub fn write_err(args: fmt::Arguments<'_>) {
    // ok: the error is dropped on purpose (see above).
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// `eprintln!` through [`write_err`](fn@crate::out::write_err): warnings and errors that never
/// panic on a closed standard error.
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::out::write_err(format_args!("{}\n", format_args!($($arg)*)))
    };
}
