//! Writing a ROS 2 MCAP log as rosbag2 does: profile `ros2`, every channel `cdr` with its
//! concatenated `ros2msg` schema ([`crate::schema`]) and `offered_qos_profiles` metadata, zstd
//! chunks with message and chunk indexes, Statistics and summary offsets.

use std::collections::BTreeMap;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::marker::PhantomData;
use std::path::Path;

use mcap::records::MessageHeader;

use crate::cdr::CdrWriter;
use crate::error::LogError;
use crate::msg::RosMessage;
use crate::schema;

/// A topic's durability, as its publisher offered it (rosbag2 records the offer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Only subscribers present when a message is published get it.
    Volatile,
    /// Late subscribers get the last message (`/tf_static`, a scene).
    TransientLocal,
}

impl Durability {
    /// rosbag2's YAML of one offered QoS profile (Jazzy's form), reliable, keep-last 10, or 1
    /// for a latched topic.
    fn offered_qos_yaml(self) -> String {
        let (durability, depth) = match self {
            Self::Volatile => ("volatile", 10),
            Self::TransientLocal => ("transient_local", 1),
        };
        format!(
            "- history: keep_last\n  depth: {depth}\n  reliability: reliable\n  \
             durability: {durability}\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    \
             sec: 0\n    nsec: 0\n  liveliness: automatic\n  liveliness_lease_duration:\n    \
             sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false"
        )
    }
}

/// A channel of a [`LogWriter`] carrying messages of type `M`.
#[derive(Debug)]
pub struct Channel<M> {
    id: u16,
    topic: String,
    _message: PhantomData<fn(&M)>,
}

impl<M> Channel<M> {
    /// The channel's topic.
    #[must_use]
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

/// What a finished log holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LogSummary {
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
}

/// A ROS 2 MCAP log being written. Messages may come in any time order within a chunk; fo
/// writes them in time order.
pub struct LogWriter<W: Write + Seek> {
    inner: mcap::Writer<W>,
    schemas: HashMap<&'static str, u16>,
    topics: BTreeMap<u16, String>,
    counts: BTreeMap<u16, u64>,
    sequence: u32,
    scratch: CdrWriter,
}

impl<W: Write + Seek> std::fmt::Debug for LogWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogWriter")
            .field("topics", &self.topics)
            .field("counts", &self.counts)
            .finish_non_exhaustive()
    }
}

impl LogWriter<BufWriter<File>> {
    /// A log written to a new file at `path` (replaced if it exists).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let file = File::create(path.as_ref())?;
        Self::new(BufWriter::new(file))
    }
}

impl<W: Write + Seek> LogWriter<W> {
    /// A log written to `out`.
    pub fn new(out: W) -> Result<Self, LogError> {
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("fo ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .chunk_size(Some(mcap::WriteOptions::DEFAULT_CHUNK_SIZE));
        Ok(Self {
            inner: options.create(out)?,
            schemas: HashMap::new(),
            topics: BTreeMap::new(),
            counts: BTreeMap::new(),
            sequence: 0,
            scratch: CdrWriter::new(),
        })
    }

    /// A channel for messages of type `M` on `topic`, offered with `durability`.
    pub fn channel<M: RosMessage>(
        &mut self,
        topic: &str,
        durability: Durability,
    ) -> Result<Channel<M>, LogError> {
        let schema_id = match self.schemas.get(M::NAME) {
            Some(&id) => id,
            None => {
                let text = schema::concatenated(M::NAME).ok_or(LogError::UnknownType(M::NAME))?;
                let id = self.inner.add_schema(M::NAME, "ros2msg", text.as_bytes())?;
                self.schemas.insert(M::NAME, id);
                id
            }
        };
        let metadata = BTreeMap::from([(
            "offered_qos_profiles".to_owned(),
            durability.offered_qos_yaml(),
        )]);
        let id = self.inner.add_channel(schema_id, topic, "cdr", &metadata)?;
        self.topics.insert(id, topic.to_owned());
        Ok(Channel {
            id,
            topic: topic.to_owned(),
            _message: PhantomData,
        })
    }

    /// Writes `message` on `channel` at `log_time_ns` (ns since the epoch; fo's messages carry
    /// the same time in their header).
    pub fn write<M: RosMessage>(
        &mut self,
        channel: &Channel<M>,
        log_time_ns: u64,
        message: &M,
    ) -> Result<(), LogError> {
        self.scratch.clear();
        message.encode(&mut self.scratch);
        self.sequence = self.sequence.wrapping_add(1);
        self.inner.write_to_known_channel(
            &MessageHeader {
                channel_id: channel.id,
                sequence: self.sequence,
                log_time: log_time_ns,
                publish_time: log_time_ns,
            },
            self.scratch.as_bytes(),
        )?;
        *self.counts.entry(channel.id).or_insert(0) += 1;
        Ok(())
    }

    /// Writes a metadata record `name` with `entries` (readers find it before the messages
    /// that follow).
    pub fn metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        self.inner.write_metadata(&mcap::records::Metadata {
            name: name.to_owned(),
            metadata: entries,
        })?;
        Ok(())
    }

    /// Finishes the file (the last chunk, the summary, the footer) and flushes it.
    pub fn finish(mut self) -> Result<LogSummary, LogError> {
        self.inner.finish()?;
        let mut out = self.inner.into_inner();
        out.flush()?;
        let messages = self
            .topics
            .iter()
            .map(|(id, topic)| (topic.clone(), self.counts.get(id).copied().unwrap_or(0)))
            .collect();
        Ok(LogSummary { messages })
    }
}
