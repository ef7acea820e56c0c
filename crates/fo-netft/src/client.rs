//! The RDT client: a UDP socket connected to the device, the requests (bias, start, stop), and
//! the records received turned into wrench samples, with every packet counted.

use std::io::ErrorKind;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

use fo_sense::WrenchSample;

use crate::NetFtError;
use crate::error::{at_most, positive};
use crate::rdt::{Calibration, DEFAULT_PORT, Record, Request};
use crate::sequence::{PacketCounts, SequenceTracker, Verdict};

/// The Net F/T's top RDT output rate, which is also the rate its ft_sequence counts at (Hz).
pub const NETFT_RATE_HZ: f64 = 7000.0;

/// The longest packet read whole (bytes): an Ethernet frame's payload.
const MAX_PACKET: usize = 1500;

/// How the client talks to the device. Every field has a default ([`ClientConfig::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClientConfig {
    /// A device that sends no well-formed record for this long is silent: an error (s).
    /// Default 2.
    pub timeout_s: f64,
    /// [`NetFtClient::next_sample`] waits at most this long for a packet before it returns
    /// `None`, so that the caller can check for Ctrl-C or a deadline (s). Default 0.05.
    pub poll_s: f64,
    /// Counts per newton and per newton-metre. Default [`Calibration::default`].
    pub calibration: Calibration,
    /// The rate at which the device's ft_sequence counts up (Hz): a sample's time is
    /// (ft_sequence − the first record's) / this rate. The Net F/T counts its internal
    /// samples; where its RDT output rate is its internal rate (or for the stand-in device)
    /// this is the sample rate. Default [`NETFT_RATE_HZ`], 7000.
    pub ft_sequence_rate_hz: f64,
}

impl Default for ClientConfig {
    fn default() -> Self {
        Self {
            timeout_s: 2.0,
            poll_s: 0.05,
            calibration: Calibration::default(),
            ft_sequence_rate_hz: NETFT_RATE_HZ,
        }
    }
}

impl ClientConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), NetFtError> {
        positive("timeout_s", self.timeout_s)?;
        at_most("timeout_s", self.timeout_s, 3600.0, "at most 3600 s")?;
        positive("poll_s", self.poll_s)?;
        at_most("poll_s", self.poll_s, 10.0, "at most 10 s")?;
        self.calibration.validate()?;
        positive("ft_sequence_rate_hz", self.ft_sequence_rate_hz)
    }
}

/// Resolves a device address written as `HOST`, `HOST:PORT`, `IPV4`, `IPV4:PORT`, `IPV6` or
/// `[IPV6]:PORT`; the port defaults to the RDT port 49152, and port 0 is refused.
pub fn resolve(input: &str) -> Result<SocketAddr, NetFtError> {
    let bad = || NetFtError::BadAddress {
        input: input.to_owned(),
    };
    let port_of = |p: &str| match p.parse::<u16>() {
        Ok(0) | Err(_) => Err(NetFtError::BadPort { port: p.to_owned() }),
        Ok(port) => Ok(port),
    };
    if let Ok(ip) = input.parse::<IpAddr>() {
        return Ok(SocketAddr::new(ip, DEFAULT_PORT));
    }
    let (host, port) = if let Some(rest) = input.strip_prefix('[') {
        let (ip, after) = rest.split_once(']').ok_or_else(bad)?;
        let ip: Ipv6Addr = ip.parse().map_err(|_| bad())?;
        let port = match after {
            "" => DEFAULT_PORT,
            p => port_of(p.strip_prefix(':').ok_or_else(bad)?)?,
        };
        return Ok(SocketAddr::new(IpAddr::V6(ip), port));
    } else {
        match input.rsplit_once(':') {
            Some((host, port)) => (host, port_of(port)?),
            None => (input, DEFAULT_PORT),
        }
    };
    let name_char = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '.' || c == '_';
    if host.is_empty() || !host.chars().all(name_char) {
        return Err(bad());
    }
    if let Ok(ip) = host.parse::<Ipv4Addr>() {
        return Ok(SocketAddr::new(IpAddr::V4(ip), port));
    }
    let mut addrs = (host, port)
        .to_socket_addrs()
        .map_err(|source| NetFtError::Resolve {
            host: host.to_owned(),
            source,
        })?;
    addrs.next().ok_or_else(|| NetFtError::NoAddress {
        host: host.to_owned(),
    })
}

/// A connection to a Net F/T (or the stand-in device) over RDT.
///
/// It sends [`Request::stop`] when dropped while streaming. A record is passed on as a sample
/// only when it is new and in order ([`SequenceTracker`]); everything else is counted in
/// [`counts`](Self::counts).
#[derive(Debug)]
pub struct NetFtClient {
    socket: UdpSocket,
    addr: SocketAddr,
    config: ClientConfig,
    tracker: SequenceTracker,
    streaming: bool,
    /// When the last well-formed record arrived, or the stream started.
    last_record: Instant,
    /// Malformed packets since then.
    malformed_since: u64,
}

impl NetFtClient {
    /// A client for the device at `addr`: a UDP socket on an ephemeral local port, connected to
    /// it (so that only its packets are received). Nothing is sent yet.
    pub fn connect(addr: SocketAddr, config: &ClientConfig) -> Result<Self, NetFtError> {
        config.validate()?;
        if addr.port() == 0 {
            return Err(NetFtError::BadPort {
                port: "0".to_owned(),
            });
        }
        let local: SocketAddr = match addr {
            SocketAddr::V4(_) => (Ipv4Addr::UNSPECIFIED, 0).into(),
            SocketAddr::V6(_) => (Ipv6Addr::UNSPECIFIED, 0).into(),
        };
        let socket = UdpSocket::bind(local).map_err(|source| NetFtError::Socket {
            operation: "bind",
            addr: local,
            source,
        })?;
        socket.connect(addr).map_err(|source| NetFtError::Socket {
            operation: "connect to",
            addr,
            source,
        })?;
        socket
            .set_read_timeout(Some(Duration::from_secs_f64(config.poll_s)))
            .map_err(|source| NetFtError::Socket {
                operation: "set a timeout on the socket to",
                addr,
                source,
            })?;
        Ok(Self {
            socket,
            addr,
            config: *config,
            tracker: SequenceTracker::new(config.ft_sequence_rate_hz),
            streaming: false,
            last_record: Instant::now(),
            malformed_since: 0,
        })
    }

    /// The device's address.
    #[must_use]
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    fn send(&self, request: Request) -> Result<(), NetFtError> {
        match self.socket.send(&request.encode()) {
            Ok(_) => Ok(()),
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                Err(NetFtError::Refused { addr: self.addr })
            }
            Err(source) => Err(NetFtError::Socket {
                operation: "send to",
                addr: self.addr,
                source,
            }),
        }
    }

    /// Sets the device's software bias to its current reading: later records have it
    /// subtracted (tare the fence before the part arrives).
    pub fn tare(&mut self) -> Result<(), NetFtError> {
        self.send(Request::bias())
    }

    /// Starts real-time streaming of `sample_count` records (0: until [`stop`](Self::stop)).
    /// The counts start afresh.
    pub fn start(&mut self, sample_count: u32) -> Result<(), NetFtError> {
        self.tracker.reset();
        self.send(Request::start(sample_count))?;
        self.streaming = true;
        self.last_record = Instant::now();
        self.malformed_since = 0;
        Ok(())
    }

    /// Stops streaming. Records already under way may still arrive; they are counted if read.
    pub fn stop(&mut self) -> Result<(), NetFtError> {
        self.streaming = false;
        self.send(Request::stop())
    }

    /// The next new, in-order sample, or `None` when no packet came within `poll_s` or the
    /// packet that came was counted and dropped (duplicate, late, malformed). An error when
    /// the device has sent no well-formed record for `timeout_s`, when nothing listens at its
    /// address, or when the socket fails.
    pub fn next_sample(&mut self) -> Result<Option<WrenchSample>, NetFtError> {
        // Room for any packet a network delivers whole, so that a malformed one's length is
        // reported as it was.
        let mut buf = [0u8; MAX_PACKET];
        let received = self.socket.recv(&mut buf);
        let len = match received {
            Ok(len) => len,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return self.check_silence();
            }
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                return Err(NetFtError::Refused { addr: self.addr });
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => return Ok(None),
            Err(source) => {
                return Err(NetFtError::Socket {
                    operation: "receive from",
                    addr: self.addr,
                    source,
                });
            }
        };
        let Ok(record) = Record::decode(&buf[..len]) else {
            self.tracker.malformed(len);
            self.malformed_since += 1;
            return self.check_silence();
        };
        self.last_record = Instant::now();
        self.malformed_since = 0;
        Ok(match self.tracker.record(&record) {
            Verdict::Sample { t_s } => Some(self.config.calibration.sample(t_s, &record.counts)),
            Verdict::Duplicate | Verdict::Reordered | Verdict::Stale => None,
        })
    }

    fn check_silence(&self) -> Result<Option<WrenchSample>, NetFtError> {
        if self.last_record.elapsed().as_secs_f64() >= self.config.timeout_s {
            Err(NetFtError::Silent {
                addr: self.addr,
                timeout_s: self.config.timeout_s,
                malformed: self.malformed_since,
            })
        } else {
            Ok(None)
        }
    }

    /// The packet counts of the current stream.
    #[must_use]
    pub fn counts(&self) -> &PacketCounts {
        self.tracker.counts()
    }

    /// The stream's bookkeeping (newest sequence number, ft_sequence steps per record).
    #[must_use]
    pub fn tracker(&self) -> &SequenceTracker {
        &self.tracker
    }
}

impl Drop for NetFtClient {
    fn drop(&mut self) {
        if self.streaming {
            // Best effort: the device stops on its own when nobody reads, but a real Net F/T
            // would keep streaming at its full rate.
            let _ = self.send(Request::stop());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_with_and_without_port() {
        let a = |s: &str| resolve(s).unwrap();
        assert_eq!(a("127.0.0.1"), "127.0.0.1:49152".parse().unwrap());
        assert_eq!(a("127.0.0.1:5000"), "127.0.0.1:5000".parse().unwrap());
        assert_eq!(a("::1"), "[::1]:49152".parse().unwrap());
        assert_eq!(a("[::1]:7"), "[::1]:7".parse().unwrap());
        assert_eq!(a("[::1]"), "[::1]:49152".parse().unwrap());
        assert_eq!(a("localhost:9").port(), 9);
    }

    #[test]
    fn bad_addresses_are_refused() {
        for (input, want) in [
            ("127.0.0.1:0", "port `0`"),
            ("127.0.0.1:70000", "port `70000`"),
            ("127.0.0.1:", "port ``"),
            ("[::1]:0", "port `0`"),
            ("", "is not HOST"),
            (":80", "is not HOST"),
            ("a b:80", "is not HOST"),
            ("[::1", "is not HOST"),
            ("[::1]x", "is not HOST"),
            ("[nonsense]:80", "is not HOST"),
        ] {
            let err = resolve(input).unwrap_err().to_string();
            assert!(err.contains(want), "{input}: {err}");
        }
    }

    #[test]
    fn config_fields_are_checked() {
        assert!(ClientConfig::default().validate().is_ok());
        for (c, field) in [
            (
                ClientConfig {
                    timeout_s: 0.0,
                    ..ClientConfig::default()
                },
                "timeout_s",
            ),
            (
                ClientConfig {
                    poll_s: f64::INFINITY,
                    ..ClientConfig::default()
                },
                "poll_s",
            ),
            (
                ClientConfig {
                    ft_sequence_rate_hz: -1.0,
                    ..ClientConfig::default()
                },
                "ft_sequence_rate_hz",
            ),
        ] {
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains(field), "{err}");
        }
        let err = NetFtClient::connect("127.0.0.1:0".parse().unwrap(), &ClientConfig::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("port `0`"), "{err}");
    }
}
