//! Typed errors of fo-sense: a refused configuration, or a trace file that cannot be read.

/// Why a fo-sense call was refused. Displays as one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SenseError {
    /// A configuration field is out of range.
    #[error("config field `{field}`: {reason}")]
    InvalidConfig {
        /// The field name, as in [`crate::SenseConfig`] or the sensitivity inputs.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A trace CSV is malformed.
    #[error("line {line}: {reason}")]
    Trace {
        /// 1-based line number in the file (the header is line 1).
        line: usize,
        /// What is wrong on that line.
        reason: String,
    },
    /// A trace file could not be read or written.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl SenseError {
    pub(crate) fn config(field: &'static str, reason: impl Into<String>) -> Self {
        Self::InvalidConfig {
            field,
            reason: reason.into(),
        }
    }
}
