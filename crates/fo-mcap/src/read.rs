//! Reading one topic of an MCAP file: its messages of one type (the
//! `geometry_msgs/msg/WrenchStamped` force/torque stream, fo's `/fo/push` events), streamed in
//! file order with bounded memory (one chunk at a time), from fo's logs or a rosbag2
//! recording. A file cut short (a writer killed mid-run) is read up to its last complete chunk
//! and says so.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::error::LogError;
use crate::msg::{Header, PushEvent, RosDecode, RosMessage, WrenchStamped};

/// Largest record the reader accepts (bytes): a chunk of a hostile file cannot make it
/// allocate more.
const MAX_RECORD_BYTES: usize = 256 << 20;
/// Footer record (opcode, length, two offsets, CRC) and the closing magic.
const FOOTER_TAIL: u64 = 1 + 8 + 8 + 8 + 4 + 8;

/// Whether `bytes` (a file's first eight bytes, or more) start with the MCAP magic.
#[must_use]
pub fn is_mcap_magic(bytes: &[u8]) -> bool {
    bytes.starts_with(mcap::MAGIC)
}

/// A message type a [`TopicReader`] reads: decodable, with a header, and a check of its
/// values.
pub trait Readable: RosMessage + RosDecode {
    /// The message's header.
    fn header(&self) -> &Header;
    /// Whether its values are usable (a WrenchStamped's are finite).
    fn is_valid(&self) -> bool {
        true
    }
}

impl Readable for WrenchStamped {
    fn header(&self) -> &Header {
        &self.header
    }
    fn is_valid(&self) -> bool {
        self.force_n
            .iter()
            .chain(&self.torque_nm)
            .all(|v| v.is_finite())
    }
}

impl Readable for PushEvent {
    fn header(&self) -> &Header {
        &self.header
    }
}

/// One message with its place in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Logged<M> {
    /// The message's log time (ns since the epoch).
    pub log_time_ns: u64,
    /// The message.
    pub message: M,
}

/// A WrenchStamped message of a log.
pub type WrenchMessage = Logged<WrenchStamped>;

impl<M: Readable> Logged<M> {
    /// When the sample was taken (ns since the epoch): the header stamp, or the log time if
    /// the stamp is zero or before the epoch (a driver that does not stamp its messages).
    #[must_use]
    pub fn time_ns(&self) -> u64 {
        match self.message.header().stamp.to_ns() {
            Some(ns) if ns > 0 => ns,
            _ => self.log_time_ns,
        }
    }
}

/// How the stream ended when it was not a clean end of file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Truncation {
    /// Bytes in the file.
    pub file_bytes: u64,
    /// What the MCAP reader found at the cut.
    pub reason: String,
}

#[derive(Debug, Clone)]
struct ChannelInfo {
    topic: String,
    schema_id: u16,
    encoding: String,
}

/// The messages of type `M` on one topic of an MCAP file, in file order.
pub struct TopicReader<M, R: Read> {
    input: R,
    _message: std::marker::PhantomData<fn() -> M>,
    reader: LinearReader,
    file_bytes: u64,
    topic: Option<String>,
    chosen: Option<u16>,
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, ChannelInfo>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    messages: u64,
    first_ns: Option<u64>,
    truncated: Option<Truncation>,
    done: bool,
    explicit: bool,
    reader_at_eof: bool,
}

/// The WrenchStamped stream of one topic.
pub type WrenchReader<R> = TopicReader<WrenchStamped, R>;

impl<M, R: Read> std::fmt::Debug for TopicReader<M, R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TopicReader")
            .field("topic", &self.topic)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

impl<M: Readable> TopicReader<M, BufReader<File>> {
    /// The messages of `topic` in the file at `path`; without a topic, those of the file's
    /// only topic of type `M`. The topic is checked against the file's summary
    /// when it has one; a file without (cut short) is checked as it is read.
    pub fn open(path: impl AsRef<Path>, topic: Option<&str>) -> Result<Self, LogError> {
        let mut file = File::open(path.as_ref())?;
        let file_bytes = file.metadata()?.len();
        let summary = summary_channels(&mut file, file_bytes)?;
        file.seek(SeekFrom::Start(0))?;
        let mut reader = Self::new(BufReader::new(file), file_bytes)?;
        if let Some((schemas, channels)) = summary {
            reader.choose_from(&schemas, &channels, topic)?;
        } else {
            reader.topic = topic.map(str::to_owned);
            reader.explicit = topic.is_some();
        }
        Ok(reader)
    }
}

impl<M: Readable, R: Read> TopicReader<M, R> {
    /// A reader of the MCAP stream `input` of `file_bytes` bytes (for messages; 0 if not
    /// known), taking the first topic of type `M` it meets.
    pub fn new(mut input: R, file_bytes: u64) -> Result<Self, LogError> {
        let mut magic = [0u8; 8];
        let mut got = 0;
        while got < magic.len() {
            match input.read(&mut magic[got..])? {
                0 => break,
                n => got += n,
            }
        }
        if got < magic.len() || magic != mcap::MAGIC {
            return Err(LogError::NotMcap);
        }
        let reader = LinearReader::new_with_options(
            LinearReaderOptions::default()
                .with_skip_start_magic(true)
                .with_prevalidate_chunk_crcs(true)
                .with_record_length_limit(MAX_RECORD_BYTES),
        );
        Ok(Self {
            input,
            _message: std::marker::PhantomData,
            reader,
            file_bytes,
            topic: None,
            chosen: None,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            metadata: BTreeMap::new(),
            messages: 0,
            first_ns: None,
            truncated: None,
            done: false,
            explicit: false,
            reader_at_eof: false,
        })
    }

    /// The topic read (once known).
    #[must_use]
    pub fn topic(&self) -> Option<&str> {
        let id = self.chosen?;
        self.channels.get(&id).map(|c| c.topic.as_str())
    }

    /// Metadata records met so far, by name.
    #[must_use]
    pub fn metadata(&self) -> &BTreeMap<String, BTreeMap<String, String>> {
        &self.metadata
    }

    /// Where the file was cut short, if it was (known once the stream has ended).
    #[must_use]
    pub fn truncation(&self) -> Option<&Truncation> {
        self.truncated.as_ref()
    }

    /// Messages handed out so far.
    #[must_use]
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Seconds of `message` since the first message handed out.
    #[must_use]
    pub fn seconds_since_start(&self, message: &Logged<M>) -> f64 {
        let first = self.first_ns.unwrap_or(0);
        let ns = message.time_ns();
        if ns >= first {
            (ns - first) as f64 * 1e-9
        } else {
            -((first - ns) as f64 * 1e-9)
        }
    }

    fn choose_from(
        &mut self,
        schemas: &HashMap<u16, (String, String)>,
        channels: &HashMap<u16, ChannelInfo>,
        topic: Option<&str>,
    ) -> Result<(), LogError> {
        let type_of = |c: &ChannelInfo| {
            schemas
                .get(&c.schema_id)
                .map_or("(no schema)", |(n, _)| n.as_str())
                .to_owned()
        };
        let mut listed: Vec<String> = channels.values().map(|c| listing(c, &type_of(c))).collect();
        listed.sort();
        let is_wanted = |c: &ChannelInfo| type_of(c) == M::NAME && c.encoding == "cdr";
        let id = match topic {
            Some(t) => {
                let Some((&id, c)) = channels.iter().find(|(_, c)| c.topic == t) else {
                    return Err(LogError::NoTopic {
                        topic: t.to_owned(),
                        topics: listed,
                    });
                };
                if !is_wanted(c) {
                    return Err(LogError::WrongType {
                        topic: t.to_owned(),
                        schema: format!("{} ({})", type_of(c), c.encoding),
                        wanted: M::NAME,
                    });
                }
                id
            }
            None => {
                let mut wrench: Vec<(&u16, &ChannelInfo)> =
                    channels.iter().filter(|(_, c)| is_wanted(c)).collect();
                wrench.sort_by(|a, b| a.1.topic.cmp(&b.1.topic));
                match wrench.as_slice() {
                    [] => {
                        return Err(LogError::NoTopicOfType {
                            wanted: M::NAME,
                            topics: listed,
                        });
                    }
                    [(id, _)] => **id,
                    many => {
                        return Err(LogError::SeveralTopics {
                            wanted: M::NAME,
                            topics: many.iter().map(|(_, c)| c.topic.clone()).collect(),
                        });
                    }
                }
            }
        };
        self.chosen = Some(id);
        self.topic = channels.get(&id).map(|c| c.topic.clone());
        self.explicit = true;
        Ok(())
    }

    /// A channel met in the data: chosen if it is the topic asked for (or, with none asked
    /// for, the first of type `M`); a second such topic with none asked for is an error, as
    /// it is with a summary.
    fn meet_channel(&mut self, id: u16, info: ChannelInfo) -> Result<(), LogError> {
        let schema = self.schemas.get(&info.schema_id).map(|(n, _)| n.clone());
        let wrench = schema.as_deref() == Some(M::NAME) && info.encoding == "cdr";
        match (&self.topic, self.chosen) {
            (Some(t), None) if *t == info.topic => {
                if !wrench {
                    return Err(LogError::WrongType {
                        topic: info.topic.clone(),
                        schema: format!(
                            "{} ({})",
                            schema.unwrap_or_else(|| "(no schema)".to_owned()),
                            info.encoding
                        ),
                        wanted: M::NAME,
                    });
                }
                self.chosen = Some(id);
            }
            (None, None) if wrench => {
                self.chosen = Some(id);
                self.topic = Some(info.topic.clone());
            }
            (Some(t), Some(_)) if !self.explicit && wrench && *t != info.topic => {
                return Err(LogError::SeveralTopics {
                    wanted: M::NAME,
                    topics: vec![t.clone(), info.topic.clone()],
                });
            }
            _ => {}
        }
        self.channels.insert(id, info);
        Ok(())
    }

    /// The next message of the topic; `None` at the end (clean, or cut short: see
    /// [`truncation`](Self::truncation)).
    pub fn next_message(&mut self) -> Result<Option<Logged<M>>, LogError> {
        while !self.done {
            let event = match self.reader.next_event() {
                None => {
                    self.done = true;
                    break;
                }
                Some(Err(e)) => {
                    // An error once the whole file is in: it ends mid-record, or lacks its
                    // footer — the file was cut short. Before that, a damaged file.
                    if self.reader_at_eof {
                        self.done = true;
                        self.truncated = Some(Truncation {
                            file_bytes: self.file_bytes,
                            reason: e.to_string(),
                        });
                        break;
                    }
                    return Err(e.into());
                }
                Some(Ok(event)) => event,
            };
            match event {
                LinearReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n);
                    let read = self.input.read(buf)?;
                    if read == 0 {
                        self.reader_at_eof = true;
                    }
                    self.reader.notify_read(read);
                }
                LinearReadEvent::Record { data, opcode } => {
                    let record = mcap::parse_record(opcode, data)?;
                    match record {
                        Record::Schema { header, .. } => {
                            self.schemas
                                .insert(header.id, (header.name, header.encoding));
                        }
                        Record::Channel(c) => {
                            let info = ChannelInfo {
                                topic: c.topic,
                                schema_id: c.schema_id,
                                encoding: c.message_encoding,
                            };
                            self.meet_channel(c.id, info)?;
                        }
                        Record::Metadata(m) => {
                            self.metadata.insert(m.name, m.metadata);
                        }
                        Record::Message { header, data }
                            if Some(header.channel_id) == self.chosen =>
                        {
                            let index = self.messages + 1;
                            let topic = || self.topic.clone().unwrap_or_default();
                            let message =
                                M::from_cdr(&data).map_err(|source| LogError::Decode {
                                    topic: topic(),
                                    index,
                                    source,
                                })?;
                            let m = Logged {
                                log_time_ns: header.log_time,
                                message,
                            };
                            let first = *self.first_ns.get_or_insert(m.time_ns());
                            if !m.message.is_valid() {
                                return Err(LogError::NonFinite {
                                    topic: topic(),
                                    index,
                                    t_s: m.time_ns().saturating_sub(first) as f64 * 1e-9,
                                });
                            }
                            self.messages = index;
                            return Ok(Some(m));
                        }
                        _ => {}
                    }
                }
            }
        }
        if self.chosen.is_none() {
            let mut topics: Vec<String> = self
                .channels
                .values()
                .map(|c| {
                    let schema = self
                        .schemas
                        .get(&c.schema_id)
                        .map_or("(no schema)", |(n, _)| n);
                    listing(c, schema)
                })
                .collect();
            topics.sort();
            if let Some(cut) = &self.truncated
                && self.channels.is_empty()
            {
                return Err(LogError::CutBeforeData {
                    reason: cut.reason.clone(),
                });
            }
            return Err(match &self.topic {
                Some(t) => LogError::NoTopic {
                    topic: t.clone(),
                    topics,
                },
                None => LogError::NoTopicOfType {
                    wanted: M::NAME,
                    topics,
                },
            });
        }
        Ok(None)
    }
}

/// A channel as an error lists it: topic, type, and the encoding when it is not CDR (the only
/// one fo decodes).
fn listing(c: &ChannelInfo, schema: &str) -> String {
    if c.encoding == "cdr" {
        format!("{} [{schema}]", c.topic)
    } else {
        format!(
            "{} [{schema}, {} encoded: fo reads cdr]",
            c.topic, c.encoding
        )
    }
}

type SummaryChannels = (HashMap<u16, (String, String)>, HashMap<u16, ChannelInfo>);

/// The schemas and channels of the file's summary section; `None` if it has none (cut short,
/// or written without one).
fn summary_channels(file: &mut File, file_bytes: u64) -> Result<Option<SummaryChannels>, LogError> {
    if file_bytes < 8 + FOOTER_TAIL {
        return Ok(None);
    }
    let mut tail = [0u8; FOOTER_TAIL as usize];
    file.seek(SeekFrom::Start(file_bytes - FOOTER_TAIL))?;
    file.read_exact(&mut tail)?;
    if &tail[29..] != mcap::MAGIC || tail[0] != mcap::records::op::FOOTER {
        return Ok(None);
    }
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&tail[i..i + 8]);
        u64::from_le_bytes(b)
    };
    let summary_start = u64_at(9);
    let summary_end = file_bytes - FOOTER_TAIL;
    if summary_start == 0 || summary_start >= summary_end || summary_start < 8 {
        return Ok(None);
    }
    let len = summary_end - summary_start;
    if len > MAX_RECORD_BYTES as u64 {
        return Ok(None);
    }
    let mut buf = vec![0u8; len as usize];
    file.seek(SeekFrom::Start(summary_start))?;
    file.read_exact(&mut buf)?;
    let mut schemas = HashMap::new();
    let mut channels = HashMap::new();
    for record in mcap::read::LinearReader::sans_magic(&buf) {
        match record? {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, (header.name, header.encoding));
            }
            Record::Channel(c) => {
                channels.insert(
                    c.id,
                    ChannelInfo {
                        topic: c.topic,
                        schema_id: c.schema_id,
                        encoding: c.message_encoding,
                    },
                );
            }
            _ => {}
        }
    }
    if channels.is_empty() {
        return Ok(None);
    }
    Ok(Some((schemas, channels)))
}
