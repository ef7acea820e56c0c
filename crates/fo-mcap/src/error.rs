//! Typed errors of fo-mcap: the file, the MCAP records, or a message in them.

use crate::cdr::CdrError;

/// Why a log could not be written or read. Displays as one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// Reading or writing the file failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The MCAP library refused a record. Its reason is in the line (and so not a separate
    /// source, which would print it twice).
    #[error("MCAP: {0}")]
    Mcap(mcap::McapError),
    /// The file ends before its first complete chunk: nothing in it can be read.
    #[error("the file is cut short before its first complete chunk ({reason})")]
    CutBeforeData {
        /// What the MCAP reader found at the cut.
        reason: String,
    },
    /// The file does not start with the MCAP magic.
    #[error("not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap,
    /// fo has no schema for this message type.
    #[error("no schema for message type {0}")]
    UnknownType(&'static str),
    /// The file has no topic of the type wanted (`geometry_msgs/msg/WrenchStamped`, say).
    #[error("no {wanted} topic (topics: {})", list(.topics))]
    NoTopicOfType {
        /// The type wanted.
        wanted: &'static str,
        /// The topics the file has, with their types.
        topics: Vec<String>,
    },
    /// More than one topic of the type wanted, and none chosen.
    #[error("several {wanted} topics ({}): choose one with --topic", list(.topics))]
    SeveralTopics {
        /// The type wanted.
        wanted: &'static str,
        /// Those topics.
        topics: Vec<String>,
    },
    /// The topic asked for is not in the file.
    #[error("no topic {topic} (topics: {})", list(.topics))]
    NoTopic {
        /// The topic asked for.
        topic: String,
        /// The topics the file has, with their types.
        topics: Vec<String>,
    },
    /// The topic asked for carries another type.
    #[error("topic {topic} carries {schema}, not {wanted}")]
    WrongType {
        /// The topic.
        topic: String,
        /// Its schema name and encoding.
        schema: String,
        /// The type wanted.
        wanted: &'static str,
    },
    /// A message could not be decoded.
    #[error("topic {topic}, message {index}: {source}")]
    Decode {
        /// The topic.
        topic: String,
        /// 1-based index of the message on the topic.
        index: u64,
        /// What is wrong with its bytes.
        #[source]
        source: CdrError,
    },
    /// A message holds values that are not usable (a WrenchStamped's force or torque not
    /// finite).
    #[error("topic {topic}, message {index} (t = {t_s} s): a value is not finite")]
    NonFinite {
        /// The topic.
        topic: String,
        /// 1-based index of the message on the topic.
        index: u64,
        /// Its time since the first message (s).
        t_s: f64,
    },
}

fn list(items: &[String]) -> String {
    if items.is_empty() {
        "none".to_owned()
    } else {
        items.join(", ")
    }
}

impl From<mcap::McapError> for LogError {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e)
    }
}
