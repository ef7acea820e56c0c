//! Typed errors of fo-netft: a refused address or configuration, a device that does not
//! answer, a socket that fails, a packet or trace that cannot be encoded.

use std::net::SocketAddr;

use crate::rdt::RdtError;

/// Why a fo-netft call failed. Displays as one line; the values are kept for the caller.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NetFtError {
    /// A device address that is not `HOST`, `HOST:PORT`, `[IPV6]:PORT` or an IP address.
    #[error("`{input}` is not HOST, HOST:PORT or [IPV6]:PORT")]
    BadAddress {
        /// The address as given.
        input: String,
    },
    /// The port is 0 (or not a number from 1 to 65535).
    #[error("port `{port}` is not a port number from 1 to 65535")]
    BadPort {
        /// The port as given.
        port: String,
    },
    /// The host name could not be resolved.
    #[error("cannot resolve host `{host}`: {source}")]
    Resolve {
        /// The host as given.
        host: String,
        /// The resolver's error.
        source: std::io::Error,
    },
    /// The host name resolved to no address.
    #[error("host `{host}` has no address")]
    NoAddress {
        /// The host as given.
        host: String,
    },
    /// The device did not send a well-formed record for the timeout.
    #[error("no answer from {addr} within {timeout_s} s")]
    Silent {
        /// The device's address.
        addr: SocketAddr,
        /// How long the client waited (s).
        timeout_s: f64,
        /// Malformed packets that did arrive in that time.
        malformed: u64,
    },
    /// Nothing listens at the address: the host answered that the port is unreachable.
    #[error("nothing listens at {addr} (port unreachable)")]
    Refused {
        /// The device's address.
        addr: SocketAddr,
    },
    /// A socket operation failed.
    #[error("{operation} {addr}: {source}")]
    Socket {
        /// What was being done: `bind`, `connect to`, `send to`, `receive from`.
        operation: &'static str,
        /// The address it was done with.
        addr: SocketAddr,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A configuration field is out of range.
    #[error("config field `{field}`: {value} is not {expected}")]
    InvalidConfig {
        /// The field name, as in the config struct.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be, e.g. `> 0`.
        expected: &'static str,
    },
    /// A sample of a trace to replay cannot be sent as RDT counts.
    #[error("sample {index}: {source}")]
    Unencodable {
        /// 0-based index of the sample in the trace.
        index: usize,
        /// What is wrong with it.
        source: RdtError,
    },
    /// A trace to replay has no samples.
    #[error("the trace has no samples")]
    EmptyTrace,
    /// The stand-in's thread ended by a panic.
    #[error("the stand-in device's thread panicked")]
    StandInPanicked,
    /// fo-sense refused the detector configuration.
    #[error(transparent)]
    Sense(#[from] fo_sense::SenseError),
}

/// Checks that `value` is finite and positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), NetFtError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(NetFtError::InvalidConfig {
            field,
            value,
            expected: "a finite number > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), NetFtError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(NetFtError::InvalidConfig {
            field,
            value,
            expected: "a finite number ≥ 0",
        })
    }
}

/// Checks that `value` is a fraction in [0, 1].
pub(crate) fn fraction(field: &'static str, value: f64) -> Result<(), NetFtError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(NetFtError::InvalidConfig {
            field,
            value,
            expected: "a fraction in [0, 1]",
        })
    }
}

/// Checks that `value` is at most `max`.
pub(crate) fn at_most(
    field: &'static str,
    value: f64,
    max: f64,
    expected: &'static str,
) -> Result<(), NetFtError> {
    if value <= max {
        Ok(())
    } else {
        Err(NetFtError::InvalidConfig {
            field,
            value,
            expected,
        })
    }
}
