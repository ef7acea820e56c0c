//! The wire format of the ATI Net F/T's Raw Data Transfer (RDT) protocol over UDP (the Net F/T
//! manual's RDT section), pure: requests, records, and the calibration that turns counts into
//! newtons and newton-metres.
//!
//! A request is 8 bytes: `u16` header 0x1234, `u16` command, `u32` sample count (0: stream
//! until told to stop). A record (one reply per sample) is 36 bytes: `u32` rdt_sequence, `u32`
//! ft_sequence, `u32` status, then six `i32` counts F_x F_y F_z T_x T_y T_z. All big-endian.

use nalgebra::Vector3;

use fo_sense::WrenchSample;

/// The device's RDT port.
pub const DEFAULT_PORT: u16 = 49152;
/// The first two bytes of every request.
pub const REQUEST_HEADER: u16 = 0x1234;
/// Length of a request (bytes).
pub const REQUEST_LEN: usize = 8;
/// Length of a record (bytes).
pub const RECORD_LEN: usize = 36;

/// A malformed packet, or a wrench that does not fit in counts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RdtError {
    /// The packet is not as long as its kind.
    #[error("{found} bytes where a {kind} has {expected}")]
    WrongLength {
        /// `request` or `record`.
        kind: &'static str,
        /// The length it must have (bytes).
        expected: usize,
        /// The length it has (bytes).
        found: usize,
    },
    /// A request whose first two bytes are not 0x1234.
    #[error("header 0x{found:04x} where a request has 0x1234")]
    WrongHeader {
        /// The header found.
        found: u16,
    },
    /// A request with a command this protocol does not have.
    #[error("unknown command 0x{code:04x}")]
    UnknownCommand {
        /// The command code found.
        code: u16,
    },
    /// A wrench component that is not finite or does not fit in an `i32` count.
    #[error("channel {channel} = {value} does not fit in a count at {per_unit} counts per unit")]
    NotEncodable {
        /// The channel: `fx_n`, `fy_n`, `fz_n`, `tx_nm`, `ty_nm` or `tz_nm`.
        channel: &'static str,
        /// The value (N or N·m).
        value: f64,
        /// The calibration's counts per N (or per N·m).
        per_unit: f64,
    },
}

/// An RDT command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Command {
    /// Stop streaming (0x0000).
    Stop,
    /// Start real-time streaming (0x0002): one record per sample, at the RDT output rate.
    StartRealTime,
    /// Set the software bias (0x0042): later readings have the current one subtracted.
    SetSoftwareBias,
}

impl Command {
    /// The command's code on the wire.
    #[must_use]
    pub fn code(self) -> u16 {
        match self {
            Self::Stop => 0x0000,
            Self::StartRealTime => 0x0002,
            Self::SetSoftwareBias => 0x0042,
        }
    }

    /// The command with this code, if there is one.
    #[must_use]
    pub fn from_code(code: u16) -> Option<Self> {
        match code {
            0x0000 => Some(Self::Stop),
            0x0002 => Some(Self::StartRealTime),
            0x0042 => Some(Self::SetSoftwareBias),
            _ => None,
        }
    }
}

/// A request to the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Request {
    /// What to do.
    pub command: Command,
    /// For [`Command::StartRealTime`], how many records to send; 0 streams until
    /// [`Command::Stop`]. Ignored by the other commands.
    pub sample_count: u32,
}

impl Request {
    /// Start streaming `sample_count` records (0: until stopped).
    #[must_use]
    pub fn start(sample_count: u32) -> Self {
        Self {
            command: Command::StartRealTime,
            sample_count,
        }
    }

    /// Stop streaming.
    #[must_use]
    pub fn stop() -> Self {
        Self {
            command: Command::Stop,
            sample_count: 0,
        }
    }

    /// Set the software bias to the current reading.
    #[must_use]
    pub fn bias() -> Self {
        Self {
            command: Command::SetSoftwareBias,
            sample_count: 0,
        }
    }

    /// The 8 bytes on the wire.
    #[must_use]
    pub fn encode(&self) -> [u8; REQUEST_LEN] {
        let mut b = [0u8; REQUEST_LEN];
        b[0..2].copy_from_slice(&REQUEST_HEADER.to_be_bytes());
        b[2..4].copy_from_slice(&self.command.code().to_be_bytes());
        b[4..8].copy_from_slice(&self.sample_count.to_be_bytes());
        b
    }

    /// Parses a request packet: exactly 8 bytes, header 0x1234, a known command.
    pub fn decode(bytes: &[u8]) -> Result<Self, RdtError> {
        let b: &[u8; REQUEST_LEN] = bytes.try_into().map_err(|_| RdtError::WrongLength {
            kind: "request",
            expected: REQUEST_LEN,
            found: bytes.len(),
        })?;
        let header = u16::from_be_bytes([b[0], b[1]]);
        if header != REQUEST_HEADER {
            return Err(RdtError::WrongHeader { found: header });
        }
        let code = u16::from_be_bytes([b[2], b[3]]);
        let command = Command::from_code(code).ok_or(RdtError::UnknownCommand { code })?;
        Ok(Self {
            command,
            sample_count: u32::from_be_bytes([b[4], b[5], b[6], b[7]]),
        })
    }
}

/// One RDT record: one sample of the six gauges, in counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Record {
    /// Position of the record in its stream (counts up by one per record sent; gaps are lost
    /// packets).
    pub rdt_sequence: u32,
    /// The device's internal sample number of this reading (counts up at its internal rate).
    pub ft_sequence: u32,
    /// The device's status word; 0 when all is well.
    pub status: u32,
    /// F_x, F_y, F_z (force counts) and T_x, T_y, T_z (torque counts).
    pub counts: [i32; 6],
}

impl Record {
    /// The 36 bytes on the wire.
    #[must_use]
    pub fn encode(&self) -> [u8; RECORD_LEN] {
        let mut b = [0u8; RECORD_LEN];
        b[0..4].copy_from_slice(&self.rdt_sequence.to_be_bytes());
        b[4..8].copy_from_slice(&self.ft_sequence.to_be_bytes());
        b[8..12].copy_from_slice(&self.status.to_be_bytes());
        for (k, c) in self.counts.iter().enumerate() {
            b[12 + 4 * k..16 + 4 * k].copy_from_slice(&c.to_be_bytes());
        }
        b
    }

    /// Parses a record packet: exactly 36 bytes (any content is a valid record).
    pub fn decode(bytes: &[u8]) -> Result<Self, RdtError> {
        let b: &[u8; RECORD_LEN] = bytes.try_into().map_err(|_| RdtError::WrongLength {
            kind: "record",
            expected: RECORD_LEN,
            found: bytes.len(),
        })?;
        let word = |i: usize| [b[i], b[i + 1], b[i + 2], b[i + 3]];
        let mut counts = [0i32; 6];
        for (k, c) in counts.iter_mut().enumerate() {
            *c = i32::from_be_bytes(word(12 + 4 * k));
        }
        Ok(Self {
            rdt_sequence: u32::from_be_bytes(word(0)),
            ft_sequence: u32::from_be_bytes(word(4)),
            status: u32::from_be_bytes(word(8)),
            counts,
        })
    }
}

/// The device's calibration: how many counts make one newton and one newton-metre (the Net
/// F/T's "counts per force" and "counts per torque"; its configuration page shows them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Counts per newton on F_x, F_y, F_z, > 0. Default 1 000 000, as the Net F/T ships.
    pub counts_per_force: f64,
    /// Counts per newton-metre on T_x, T_y, T_z, > 0. Default 1 000 000.
    pub counts_per_torque: f64,
}

impl Default for Calibration {
    fn default() -> Self {
        Self {
            counts_per_force: 1_000_000.0,
            counts_per_torque: 1_000_000.0,
        }
    }
}

/// The channel names of the six counts, in record order.
pub const CHANNELS: [&str; 6] = ["fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"];

/// Fewest counts per newton (or newton-metre) a calibration may have: below one count per
/// unit an `i32` count could not hold a wrench a sensor can bear.
pub const MIN_COUNTS_PER_UNIT: f64 = 1.0;
/// Most counts per newton (or newton-metre) a calibration may have: above, the `i32` counts
/// would overflow at a fraction of a newton.
pub const MAX_COUNTS_PER_UNIT: f64 = 1e9;

impl Calibration {
    /// Checks both fields: within [[`MIN_COUNTS_PER_UNIT`], [`MAX_COUNTS_PER_UNIT`]].
    pub fn validate(&self) -> Result<(), crate::NetFtError> {
        for (field, value) in [
            ("counts_per_force", self.counts_per_force),
            ("counts_per_torque", self.counts_per_torque),
        ] {
            if !(MIN_COUNTS_PER_UNIT..=MAX_COUNTS_PER_UNIT).contains(&value) {
                return Err(crate::NetFtError::InvalidConfig {
                    field,
                    value,
                    expected: "a number of counts from 1 to 1e9",
                });
            }
        }
        Ok(())
    }

    /// The wrench of a record's counts at time `t_s`: F = counts / counts_per_force (N),
    /// T = counts / counts_per_torque (N·m), in the device's frame (which must be fo's sensor
    /// frame, DESIGN.md: set the device's tool transform so that it is).
    #[must_use]
    pub fn sample(&self, t_s: f64, counts: &[i32; 6]) -> WrenchSample {
        let f = |c: i32| f64::from(c) / self.counts_per_force;
        let m = |c: i32| f64::from(c) / self.counts_per_torque;
        WrenchSample {
            t_s,
            force_n: Vector3::new(f(counts[0]), f(counts[1]), f(counts[2])),
            torque_nm: Vector3::new(m(counts[3]), m(counts[4]), m(counts[5])),
        }
    }

    /// The counts of a wrench, each rounded to the nearest count (the inverse of
    /// [`sample`](Self::sample) within half a count); a component that is not finite or
    /// does not fit in an `i32` is an error naming its channel.
    pub fn counts(&self, sample: &WrenchSample) -> Result<[i32; 6], RdtError> {
        let values = [
            sample.force_n.x,
            sample.force_n.y,
            sample.force_n.z,
            sample.torque_nm.x,
            sample.torque_nm.y,
            sample.torque_nm.z,
        ];
        let mut counts = [0i32; 6];
        for (k, (&v, c)) in values.iter().zip(counts.iter_mut()).enumerate() {
            let per_unit = if k < 3 {
                self.counts_per_force
            } else {
                self.counts_per_torque
            };
            let scaled = (v * per_unit).round();
            if !(scaled.is_finite()
                && scaled >= f64::from(i32::MIN)
                && scaled <= f64::from(i32::MAX))
            {
                return Err(RdtError::NotEncodable {
                    channel: CHANNELS[k],
                    value: v,
                    per_unit,
                });
            }
            // ok: finite, whole and within i32 here.
            *c = scaled as i32;
        }
        Ok(counts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn request_bytes_are_big_endian() {
        assert_eq!(
            Request::start(0).encode(),
            [0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0]
        );
        assert_eq!(
            Request::bias().encode(),
            [0x12, 0x34, 0x00, 0x42, 0, 0, 0, 0]
        );
        assert_eq!(
            Request::start(0x0102_0304).encode(),
            [0x12, 0x34, 0x00, 0x02, 1, 2, 3, 4]
        );
        assert_eq!(Request::stop().encode(), [0x12, 0x34, 0, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn record_bytes_are_big_endian_and_signed() {
        let r = Record {
            rdt_sequence: 1,
            ft_sequence: 0xA0B0_C0D0,
            status: 0x8000_0000,
            counts: [-1, 2, i32::MIN, i32::MAX, 0, 256],
        };
        let b = r.encode();
        assert_eq!(&b[0..4], &[0, 0, 0, 1]);
        assert_eq!(&b[4..8], &[0xA0, 0xB0, 0xC0, 0xD0]);
        assert_eq!(&b[8..12], &[0x80, 0, 0, 0]);
        assert_eq!(&b[12..16], &[0xFF; 4]);
        assert_eq!(&b[16..20], &[0, 0, 0, 2]);
        assert_eq!(&b[20..24], &[0x80, 0, 0, 0]);
        assert_eq!(&b[24..28], &[0x7F, 0xFF, 0xFF, 0xFF]);
        assert_eq!(&b[32..36], &[0, 0, 1, 0]);
    }

    #[test]
    fn malformed_packets_are_errors_not_panics() {
        assert_eq!(
            Request::decode(&[0x12, 0x34, 0, 2]),
            Err(RdtError::WrongLength {
                kind: "request",
                expected: 8,
                found: 4
            })
        );
        assert_eq!(
            Request::decode(&[0x43, 0x21, 0, 2, 0, 0, 0, 0]),
            Err(RdtError::WrongHeader { found: 0x4321 })
        );
        assert_eq!(
            Request::decode(&[0x12, 0x34, 0, 3, 0, 0, 0, 0]),
            Err(RdtError::UnknownCommand { code: 3 })
        );
        assert!(matches!(
            Record::decode(&[0; 35]),
            Err(RdtError::WrongLength { found: 35, .. })
        ));
        assert!(matches!(
            Record::decode(&[0; 37]),
            Err(RdtError::WrongLength { found: 37, .. })
        ));
        assert!(Record::decode(&[]).is_err());
    }

    #[test]
    fn counts_scale_by_the_calibration() {
        let cal = Calibration {
            counts_per_force: 1000.0,
            counts_per_torque: 20_000.0,
        };
        let s = cal.sample(0.5, &[1500, -250, 0, 20_000, 0, -10]);
        assert_eq!(s.t_s, 0.5);
        assert_eq!(s.force_n, Vector3::new(1.5, -0.25, 0.0));
        assert_eq!(s.torque_nm, Vector3::new(1.0, 0.0, -0.0005));
        let bad = WrenchSample::planar(0.0, f64::NAN, 0.0, 0.0);
        assert!(matches!(
            cal.counts(&bad),
            Err(RdtError::NotEncodable {
                channel: "fx_n",
                ..
            })
        ));
        let big = WrenchSample::planar(0.0, 0.0, 0.0, 1e6);
        assert!(matches!(
            cal.counts(&big),
            Err(RdtError::NotEncodable {
                channel: "tz_nm",
                ..
            })
        ));
        assert!(Calibration::default().validate().is_ok());
        assert!(
            Calibration {
                counts_per_force: 0.0,
                ..Calibration::default()
            }
            .validate()
            .is_err()
        );
    }

    proptest! {
        #![proptest_config(fo_testkit::proptest_config(256, 0x0dd_0001))]

        #[test]
        fn requests_round_trip(code in prop::sample::select(vec![0u16, 2, 0x42]), n: u32) {
            let Some(command) = Command::from_code(code) else {
                return Err(TestCaseError::fail("a listed code"));
            };
            let r = Request { command, sample_count: n };
            prop_assert_eq!(Request::decode(&r.encode()), Ok(r));
            prop_assert_eq!(command.code(), code);
        }

        #[test]
        fn records_round_trip(rdt: u32, ft: u32, status: u32, counts: [i32; 6]) {
            let r = Record { rdt_sequence: rdt, ft_sequence: ft, status, counts };
            prop_assert_eq!(Record::decode(&r.encode()), Ok(r));
        }

        #[test]
        fn any_36_bytes_are_a_record_that_encodes_back(bytes in prop::array::uniform32(any::<u8>()), tail: [u8; 4]) {
            let mut b = [0u8; RECORD_LEN];
            b[..32].copy_from_slice(&bytes);
            b[32..].copy_from_slice(&tail);
            let r = Record::decode(&b).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(r.encode(), b);
        }

        #[test]
        fn counts_round_trip(counts: [i32; 6], cpf in 1.0f64..1e7, cpt in 1.0f64..1e7) {
            let cal = Calibration { counts_per_force: cpf, counts_per_torque: cpt };
            let back = cal.counts(&cal.sample(0.0, &counts))
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(back, counts);
        }

        #[test]
        fn wrenches_round_trip_within_half_a_count(
            w in prop::array::uniform6(-2000.0f64..2000.0),
            cpf in 1.0f64..1e6,
            cpt in 1.0f64..1e6,
        ) {
            let cal = Calibration { counts_per_force: cpf, counts_per_torque: cpt };
            let s = WrenchSample {
                t_s: 0.0,
                force_n: Vector3::new(w[0], w[1], w[2]),
                torque_nm: Vector3::new(w[3], w[4], w[5]),
            };
            let counts = cal.counts(&s).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let back = cal.sample(0.0, &counts);
            for k in 0..3 {
                prop_assert!((back.force_n[k] - s.force_n[k]).abs() <= 0.5 / cpf * (1.0 + 1e-9));
                prop_assert!((back.torque_nm[k] - s.torque_nm[k]).abs() <= 0.5 / cpt * (1.0 + 1e-9));
            }
        }
    }
}
