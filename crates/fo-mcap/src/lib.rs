//! ROS 2 MCAP logs of **fo** (DESIGN.md "MCAP logs"): the CDR encoding of the messages fo
//! writes, their `ros2msg` schemas in rosbag2's concatenated form, a writer that produces files
//! the official MCAP readers, rosbag2 and Foxglove open, and a streaming reader of the
//! `geometry_msgs/msg/WrenchStamped` stream of any MCAP file (fo's logs or a real cell's
//! rosbag2 recording).
//!
//! - [`cdr`]: [`CdrWriter`] / [`CdrReader`], little-endian CDR with its encapsulation header.
//! - [`schema`]: the interface definitions and [`schema::concatenated`].
//! - [`msg`]: the messages ([`WrenchStamped`], [`PoseStamped`], [`TfMessage`],
//!   [`SceneUpdate`], fo's [`PushEvent`]).
//! - [`write`](mod@write): [`LogWriter`], channels with their QoS offer, messages, metadata.
//! - [`read`]: [`TopicReader`] ([`WrenchReader`] for the force/torque stream), one topic's
//!   messages in file order, a cut-short file read to its last complete chunk.
//!
//! ```
//! use fo_mcap::{Durability, Header, LogWriter, WrenchReader, WrenchStamped};
//! use nalgebra::Vector3;
//!
//! let path = std::env::temp_dir().join(format!("fo-mcap-doc-{}.mcap", std::process::id()));
//! let mut log = LogWriter::create(&path)?;
//! let wrench = log.channel::<WrenchStamped>("/fo/wrench", Durability::Volatile)?;
//! for i in 0..100u64 {
//!     let ns = 1_000_000 * i; // 1 kHz
//!     let sample = WrenchStamped {
//!         header: Header::at_ns(ns, "ft_sensor"),
//!         force_n: Vector3::new(1.0, 0.0, 0.0),
//!         torque_nm: Vector3::new(0.0, 0.0, 0.01 * i as f64),
//!     };
//!     log.write(&wrench, ns, &sample)?;
//! }
//! assert_eq!(log.finish()?.messages["/fo/wrench"], 100);
//!
//! let mut read = WrenchReader::open(&path, None)?;
//! let mut n = 0;
//! while let Some(m) = read.next_message()? {
//!     assert_eq!(m.message.torque_nm.z, 0.01 * n as f64);
//!     n += 1;
//! }
//! assert_eq!((n, read.topic()), (100, Some("/fo/wrench")));
//! assert!(read.truncation().is_none());
//! # std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod cdr;
pub mod error;
pub mod msg;
pub mod read;
pub mod schema;
pub mod write;

pub use cdr::{CdrError, CdrReader, CdrWriter};
pub use error::LogError;
pub use msg::{
    Color, Cube, EventDirection, Header, PoseStamped, PushEvent, RosDecode, RosMessage,
    SceneEntity, SceneUpdate, TfMessage, Time, TransformStamped, TriangleList, WrenchStamped,
};
pub use read::{
    Logged, Readable, TopicReader, Truncation, WrenchMessage, WrenchReader, is_mcap_magic,
};
pub use write::{Channel, Durability, LogSummary, LogWriter};
