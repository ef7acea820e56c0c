//! The stand-in device: a UDP server on loopback that answers the RDT protocol as a Net F/T
//! does, streaming a recorded trace, so that the live path can be tried (and tested) without
//! hardware; with faults on request (lost, duplicated, reordered, truncated packets, non-zero
//! status words).
//!
//! Start streams records at the trace's rate (times a speed-up factor for tests), one per trace
//! sample in order, whatever the trace's own timestamps; after the trace the unloaded sensor
//! (zero wrench) follows, forever or, with `repeat_gap_s`, until the trace starts again. The
//! software bias subtracts the reading of the latest record from later ones, stop stops. Its
//! ft_sequence counts up by one per record over the device's life (across streams), its
//! rdt_sequence from 1 in each stream. Malformed requests are counted, never fatal.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use fo_sense::WrenchSample;

use crate::NetFtError;
use crate::error::{at_most, fraction, non_negative, positive};
use crate::rdt::{Calibration, Command, RdtError, Record, Request};

/// The status word of a record the stand-in marks bad (the high bit set, the rest clear).
pub const BAD_STATUS: u32 = 0x8000_0000;
/// How long a truncated record is (bytes).
pub const SHORT_LEN: usize = 20;
/// Most records sent per second of wall time (rate × speed).
pub const MAX_SEND_RATE_HZ: f64 = 200_000.0;
/// How often the idle device looks for requests.
const IDLE_POLL: Duration = Duration::from_millis(2);
/// Most records sent in one go when the sender has fallen behind.
const MAX_BURST: u32 = 4096;

/// Faults the stand-in puts into its stream, each a fraction of the records in [0, 1], drawn
/// from a seeded generator so that a seed gives the same faults every time. Default: none.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Records not sent (lost in the network).
    pub drop: f64,
    /// Records sent twice.
    pub duplicate: f64,
    /// Records held back and sent after the next one.
    pub reorder: f64,
    /// Records sent truncated to [`SHORT_LEN`] bytes.
    pub short: f64,
    /// Records sent with the status word [`BAD_STATUS`].
    pub bad_status: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl Faults {
    /// Checks every fraction.
    pub fn validate(&self) -> Result<(), NetFtError> {
        fraction("faults.drop", self.drop)?;
        fraction("faults.duplicate", self.duplicate)?;
        fraction("faults.reorder", self.reorder)?;
        fraction("faults.short", self.short)?;
        fraction("faults.bad_status", self.bad_status)
    }
}

/// How the stand-in replays its trace. Every field has a default ([`StandInConfig::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandInConfig {
    /// The trace's sample rate (Hz): records per second of trace time, > 0. Default 1000.
    pub rate_hz: f64,
    /// Wall-clock speed-up: records go out at `rate_hz × speed` per second (at most
    /// [`MAX_SEND_RATE_HZ`]); ft_sequence still counts trace samples. Default 1.
    pub speed: f64,
    /// Counts per newton and per newton-metre of the records. Default
    /// [`Calibration::default`].
    pub calibration: Calibration,
    /// Faults in the stream. Default none.
    pub faults: Faults,
    /// `None`: after the trace, the unloaded sensor forever. `Some(gap)`: the trace again
    /// after `gap` seconds (≥ 0) of unloaded sensor, over and over. Default `None`.
    pub repeat_gap_s: Option<f64>,
    /// The ft_sequence of the device's first record (it counts on from there, wrapping).
    /// Default 0.
    pub ft_sequence_start: u32,
}

impl Default for StandInConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            speed: 1.0,
            calibration: Calibration::default(),
            faults: Faults::default(),
            repeat_gap_s: None,
            ft_sequence_start: 0,
        }
    }
}

impl StandInConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), NetFtError> {
        positive("rate_hz", self.rate_hz)?;
        positive("speed", self.speed)?;
        at_most(
            "speed",
            self.rate_hz * self.speed,
            MAX_SEND_RATE_HZ,
            "within 200 000 records per second (rate × speed)",
        )?;
        self.calibration.validate()?;
        self.faults.validate()?;
        if let Some(gap) = self.repeat_gap_s {
            non_negative("repeat_gap_s", gap)?;
            at_most("repeat_gap_s", gap, 3600.0, "at most 3600 s")?;
        }
        Ok(())
    }
}

/// What the stand-in did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DeviceStats {
    /// Request packets received, well-formed or not.
    pub requests: u64,
    /// Requests that were not 8 bytes with header 0x1234 and a known command.
    pub malformed_requests: u64,
    /// What was wrong with the first of them.
    pub first_malformed: Option<RdtError>,
    /// Start requests.
    pub starts: u64,
    /// Stop requests.
    pub stops: u64,
    /// Bias requests.
    pub biases: u64,
    /// Records made (each takes the next rdt_sequence, sent or not).
    pub records: u64,
    /// Records dropped on purpose ([`Faults::drop`]).
    pub dropped: u64,
    /// Records sent twice.
    pub duplicated: u64,
    /// Records sent after a later one.
    pub reordered: u64,
    /// Records sent truncated.
    pub short: u64,
    /// Records sent with a bad status word.
    pub bad_status: u64,
    /// Sends that the operating system refused.
    pub send_errors: u64,
}

/// SplitMix64 (Steele, Lea and Flood 2014): the fault generator.
#[derive(Debug, Clone)]
struct SplitMix(u64);

impl SplitMix {
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[derive(Debug, Clone)]
struct Stream {
    peer: SocketAddr,
    started: Instant,
    /// Index of the next record in this stream (0-based).
    next: u64,
    /// Records still to make, for a counted stream.
    remaining: Option<u64>,
    /// A record held back, to be sent after the next one.
    held: Option<Record>,
}

/// The stand-in device, bound to its address.
#[derive(Debug)]
pub struct StandIn {
    socket: UdpSocket,
    local: SocketAddr,
    counts: Vec<[i32; 6]>,
    config: StandInConfig,
    /// Unloaded samples between repeats.
    gap_records: u64,
    rng: SplitMix,
    stats: DeviceStats,
    stream: Option<Stream>,
    ft_next: u32,
    /// The raw counts of the latest record made (the current reading).
    current: [i32; 6],
    bias: [i32; 6],
}

impl StandIn {
    /// A stand-in replaying `samples` (a trace, in order), bound to `addr` (port 0: an
    /// ephemeral port, see [`local_addr`](Self::local_addr)). Every sample must fit in counts
    /// at the calibration.
    pub fn bind(
        addr: SocketAddr,
        samples: &[WrenchSample],
        config: StandInConfig,
    ) -> Result<Self, NetFtError> {
        config.validate()?;
        if samples.is_empty() {
            return Err(NetFtError::EmptyTrace);
        }
        let counts = samples
            .iter()
            .enumerate()
            .map(|(index, s)| {
                config
                    .calibration
                    .counts(s)
                    .map_err(|source| NetFtError::Unencodable { index, source })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let socket = UdpSocket::bind(addr).map_err(|source| NetFtError::Socket {
            operation: "bind",
            addr,
            source,
        })?;
        let local = socket.local_addr().map_err(|source| NetFtError::Socket {
            operation: "read the address of",
            addr,
            source,
        })?;
        socket
            .set_nonblocking(true)
            .map_err(|source| NetFtError::Socket {
                operation: "set non-blocking",
                addr: local,
                source,
            })?;
        // ok: validated finite, ≥ 0, at most 3600 s × 200 kHz.
        let gap_records = config
            .repeat_gap_s
            .map_or(0, |g| (g * config.rate_hz).round() as u64);
        Ok(Self {
            socket,
            local,
            current: counts[0],
            counts,
            config,
            gap_records,
            rng: SplitMix(config.faults.seed),
            stats: DeviceStats::default(),
            stream: None,
            ft_next: config.ft_sequence_start,
            bias: [0; 6],
        })
    }

    /// The address it listens on.
    #[must_use]
    pub fn local_addr(&self) -> SocketAddr {
        self.local
    }

    /// What it did so far.
    #[must_use]
    pub fn stats(&self) -> &DeviceStats {
        &self.stats
    }

    /// Serves requests and streams until `stop` is set; what it did.
    pub fn run(&mut self, stop: &AtomicBool) -> Result<DeviceStats, NetFtError> {
        let per_s = self.config.rate_hz * self.config.speed;
        while !stop.load(Ordering::Relaxed) {
            self.serve_requests()?;
            let Some(stream) = self.stream.as_ref() else {
                std::thread::sleep(IDLE_POLL);
                continue;
            };
            let elapsed = stream.started.elapsed().as_secs_f64();
            // ok: finite and ≥ 0; the records due by now (the first at once).
            let due = (elapsed * per_s) as u64 + 1;
            let mut burst = 0;
            while self
                .stream
                .as_ref()
                .is_some_and(|s| s.next < due && burst < MAX_BURST)
            {
                self.emit();
                burst += 1;
            }
            if let Some(s) = &self.stream {
                let wait = s.next as f64 / per_s - s.started.elapsed().as_secs_f64();
                if wait > 0.0 {
                    std::thread::sleep(Duration::from_secs_f64(wait).min(IDLE_POLL));
                }
            }
        }
        Ok(self.stats.clone())
    }

    /// Runs on a thread of its own until [`StandInThread::stop`].
    #[must_use]
    pub fn spawn(mut self) -> StandInThread {
        let stop = Arc::new(AtomicBool::new(false));
        let addr = self.local;
        let flag = Arc::clone(&stop);
        let handle = std::thread::spawn(move || self.run(&flag));
        StandInThread {
            addr,
            stop,
            handle: Some(handle),
        }
    }

    fn serve_requests(&mut self) -> Result<(), NetFtError> {
        let mut buf = [0u8; 64];
        loop {
            let (len, from) = match self.socket.recv_from(&mut buf) {
                Ok(got) => got,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(()),
                // An ICMP error about an earlier send (some systems report them here), or a
                // signal: not this request's business.
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::ConnectionReset
                            | ErrorKind::ConnectionRefused
                            | ErrorKind::Interrupted
                    ) =>
                {
                    continue;
                }
                Err(source) => {
                    return Err(NetFtError::Socket {
                        operation: "receive on",
                        addr: self.local,
                        source,
                    });
                }
            };
            self.stats.requests += 1;
            match Request::decode(&buf[..len]) {
                Err(e) => {
                    self.stats.malformed_requests += 1;
                    self.stats.first_malformed.get_or_insert(e);
                }
                Ok(request) => self.handle(request, from),
            }
        }
    }

    fn handle(&mut self, request: Request, from: SocketAddr) {
        match request.command {
            Command::StartRealTime => {
                self.stats.starts += 1;
                self.flush_held(false);
                self.stream = Some(Stream {
                    peer: from,
                    started: Instant::now(),
                    next: 0,
                    remaining: (request.sample_count > 0)
                        .then_some(u64::from(request.sample_count)),
                    held: None,
                });
            }
            Command::Stop => {
                self.stats.stops += 1;
                self.flush_held(false);
                self.stream = None;
            }
            Command::SetSoftwareBias => {
                self.stats.biases += 1;
                self.bias = self.current;
            }
        }
    }

    /// The raw counts of the stream's record `k`.
    fn raw(&self, k: u64) -> [i32; 6] {
        let n = self.counts.len() as u64;
        let p = match self.config.repeat_gap_s {
            Some(_) => k % (n + self.gap_records),
            None => k,
        };
        // ok: p < n fits in usize as the trace's length does.
        if p < n {
            self.counts[p as usize]
        } else {
            [0; 6]
        }
    }

    fn send(&mut self, bytes: &[u8]) {
        let Some(peer) = self.stream.as_ref().map(|s| s.peer) else {
            return;
        };
        if self.socket.send_to(bytes, peer).is_err() {
            self.stats.send_errors += 1;
        }
    }

    /// Sends the record held back, if any; `after_newer`: a later record went out before it.
    fn flush_held(&mut self, after_newer: bool) {
        if let Some(held) = self.stream.as_mut().and_then(|s| s.held.take()) {
            self.send(&held.encode());
            if after_newer {
                self.stats.reordered += 1;
            }
        }
    }

    /// Makes the next record and sends it, with the faults drawn for it.
    fn emit(&mut self) {
        let Some(stream) = self.stream.as_ref() else {
            return;
        };
        let k = stream.next;
        self.current = self.raw(k);
        let mut counts = self.current;
        for (c, b) in counts.iter_mut().zip(self.bias) {
            *c = c.saturating_sub(b);
        }
        // The same five draws for every record, so that a seed fixes the faults.
        let f = self.config.faults;
        let (u_drop, u_short, u_reorder, u_dup, u_status) = (
            self.rng.uniform(),
            self.rng.uniform(),
            self.rng.uniform(),
            self.rng.uniform(),
            self.rng.uniform(),
        );
        let record = Record {
            // ok: rdt_sequence counts from 1 and wraps as a u32 does.
            rdt_sequence: (k as u32).wrapping_add(1),
            ft_sequence: self.ft_next,
            status: if u_status < f.bad_status {
                BAD_STATUS
            } else {
                0
            },
            counts,
        };
        self.ft_next = self.ft_next.wrapping_add(1);
        self.stats.records += 1;
        if record.status != 0 {
            self.stats.bad_status += 1;
        }
        let has_held = stream.held.is_some();
        if u_drop < f.drop {
            self.stats.dropped += 1;
        } else if u_short < f.short {
            self.stats.short += 1;
            self.send(&record.encode()[..SHORT_LEN]);
        } else if !has_held && u_reorder < f.reorder {
            if let Some(s) = self.stream.as_mut() {
                s.held = Some(record);
            }
        } else {
            let bytes = record.encode();
            self.send(&bytes);
            if u_dup < f.duplicate {
                self.stats.duplicated += 1;
                self.send(&bytes);
            }
            self.flush_held(true);
        }
        let Some(s) = self.stream.as_mut() else {
            return;
        };
        s.next += 1;
        if let Some(left) = s.remaining.as_mut() {
            *left -= 1;
            if *left == 0 {
                self.flush_held(false);
                self.stream = None;
            }
        }
    }
}

/// A stand-in running on its own thread. Dropping it stops it too.
#[derive(Debug)]
pub struct StandInThread {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<Result<DeviceStats, NetFtError>>>,
}

impl StandInThread {
    /// The address it listens on.
    #[must_use]
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Stops it; what it did.
    pub fn stop(mut self) -> Result<DeviceStats, NetFtError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) | None => Err(NetFtError::StandInPanicked),
        }
    }
}

impl Drop for StandInThread {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(handle) = self.handle.take() {
            let _ = handle.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace() -> Vec<WrenchSample> {
        (0..5)
            .map(|i| WrenchSample::planar(i as f64 * 1e-3, i as f64, 0.0, 0.0))
            .collect()
    }

    #[test]
    fn refuses_bad_config_and_unencodable_traces() {
        let lo: SocketAddr = "127.0.0.1:0".parse().unwrap();
        for (c, field) in [
            (
                StandInConfig {
                    rate_hz: 0.0,
                    ..StandInConfig::default()
                },
                "rate_hz",
            ),
            (
                StandInConfig {
                    speed: 1e6,
                    ..StandInConfig::default()
                },
                "speed",
            ),
            (
                StandInConfig {
                    faults: Faults {
                        drop: 1.5,
                        ..Faults::default()
                    },
                    ..StandInConfig::default()
                },
                "faults.drop",
            ),
            (
                StandInConfig {
                    repeat_gap_s: Some(-1.0),
                    ..StandInConfig::default()
                },
                "repeat_gap_s",
            ),
        ] {
            let err = StandIn::bind(lo, &trace(), c).unwrap_err().to_string();
            assert!(err.contains(field), "{err}");
        }
        let mut bad = trace();
        bad[3].torque_nm.z = f64::NAN;
        let err = StandIn::bind(lo, &bad, StandInConfig::default())
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("sample 3: channel tz_nm = NaN"), "{err}");
        assert!(matches!(
            StandIn::bind(lo, &[], StandInConfig::default()),
            Err(NetFtError::EmptyTrace)
        ));
    }

    #[test]
    fn records_replay_the_trace_then_the_unloaded_sensor() {
        let lo: SocketAddr = "127.0.0.1:0".parse().unwrap();
        let dev = StandIn::bind(lo, &trace(), StandInConfig::default()).unwrap();
        assert_eq!(dev.raw(2)[0], 2_000_000);
        assert_eq!(dev.raw(4)[0], 4_000_000);
        assert_eq!(dev.raw(5), [0; 6]);
        assert_eq!(dev.raw(500), [0; 6]);
        let config = StandInConfig {
            repeat_gap_s: Some(0.003),
            ..StandInConfig::default()
        };
        let dev = StandIn::bind(lo, &trace(), config).unwrap();
        // 5 samples, 3 unloaded, then again.
        assert_eq!(dev.raw(6), [0; 6]);
        assert_eq!(dev.raw(9)[0], 1_000_000);
    }
}
