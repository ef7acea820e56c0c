//! Live input of **fo**: the wrench stream of an ATI Net F/T under the fence, over its Raw Data
//! Transfer (RDT) protocol on UDP port 49152, split into pushes whose observations come out as
//! each push ends; and a stand-in device that answers the same protocol by replaying a trace.
//!
//! - [`rdt`]: the wire format (requests, 36-byte records) and the [`Calibration`] from counts
//!   to newtons and newton-metres.
//! - [`sequence`]: the stream's bookkeeping: lost, duplicated, reordered and malformed packets
//!   and non-zero status words counted ([`PacketCounts`]), in-order samples dated by
//!   ft_sequence.
//! - [`client`]: [`NetFtClient`], the UDP client (tare, start, samples, stop), with a timeout
//!   for a silent device.
//! - [`live`]: [`LiveSensor`], the client through fo-sense's [`fo_sense::Segmenter`], each push with its packet
//!   counts.
//! - [`device`]: [`StandIn`], the stand-in device, with [`Faults`] for tests.
//!
//! The device's frame must be fo's sensor frame (DESIGN.md: x downstream, y across the belt, z
//! up, the wrench the part applies to the fence, so f_x > 0 while it pushes); on a Net F/T set
//! the tool transform so that it is.
//!
//! ```
//! use std::time::{Duration, Instant};
//!
//! use fo_netft::{
//!     ClientConfig, LiveSensor, NetFtClient, StandIn, StandInConfig,
//! };
//! use fo_sense::{FtSensor, Rotation, SegmentConfig, SenseConfig, WrenchSample};
//!
//! // A trace of one push at 1 kHz: 0.2 s unloaded, the part at a vertex 10 mm towards −y
//! // pressing with 1.2 N, then its edge lands CW and the contact jumps to +5 mm.
//! let trace: Vec<WrenchSample> = (0..600)
//!     .map(|i| {
//!         let (y, fx) = match i {
//!             0..200 => (0.0, 0.0),
//!             200..350 => (-0.010, 1.2),
//!             _ => (0.005, 1.5),
//!         };
//!         WrenchSample::planar(i as f64 / 1000.0, fx, 0.0, -y * fx)
//!     })
//!     .collect();
//! // The stand-in on an ephemeral loopback port, ten times faster than real time.
//! let config = StandInConfig { rate_hz: 1000.0, speed: 10.0, ..StandInConfig::default() };
//! let device = StandIn::bind("127.0.0.1:0".parse()?, &trace, config)?.spawn();
//!
//! let client_config = ClientConfig { ft_sequence_rate_hz: 1000.0, ..ClientConfig::default() };
//! let mut client = NetFtClient::connect(device.addr(), &client_config)?;
//! client.start(0)?;
//! let sensor = FtSensor::ideal().with_fence_sensor_x_m(-0.05).with_sample_rate_hz(1000.0);
//! let mut live = LiveSensor::new(client, &SegmentConfig::for_sense(SenseConfig::for_sensor(sensor)))?;
//! let deadline = Instant::now() + Duration::from_secs(10);
//! let push = loop {
//!     if let Some(push) = live.poll()?.push {
//!         break push;
//!     }
//!     assert!(Instant::now() < deadline, "no push");
//! };
//! assert_eq!(push.push.observation.direction, Some(Rotation::Cw));
//! assert!(push.packets.is_clean());
//! live.client_mut().stop()?;
//! let stats = device.stop()?;
//! assert_eq!(stats.starts, 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod client;
pub mod device;
pub mod error;
pub mod live;
pub mod rdt;
pub mod sequence;

pub use client::{ClientConfig, NETFT_RATE_HZ, NetFtClient, resolve};
pub use device::{DeviceStats, Faults, StandIn, StandInConfig, StandInThread};
pub use error::NetFtError;
pub use live::{LivePush, LiveSensor, Polled};
pub use rdt::{
    Calibration, Command, MAX_COUNTS_PER_UNIT, MIN_COUNTS_PER_UNIT, RdtError, Record, Request,
};
pub use sequence::{PacketCounts, SequenceTracker, Verdict};
