//! The bookkeeping of one RDT stream: which records are new and in order (passed on, with their
//! time from ft_sequence), and which were lost, duplicated, reordered or malformed, or carried
//! a non-zero status word, all counted, none silently absorbed.
//!
//! Sequence numbers are compared in serial-number arithmetic (RFC 1982): record b is after
//! record a when `b − a (mod 2³²)` is below 2³¹, so both counters may wrap around. A record that
//! arrives after a later one is dropped (the push detector needs samples in time order) and
//! counted as reordered; the last [`WINDOW`] sequence numbers are remembered so that a late
//! record can be told from a duplicate.

use crate::rdt::Record;

/// How many sequence numbers behind the newest are remembered, to tell a late record from a
/// duplicate.
pub const WINDOW: u32 = 64;

/// The counts of one stream (or, from [`PacketCounts::since`], of a part of it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PacketCounts {
    /// Packets received, well-formed or not.
    pub received: u64,
    /// New records in order: the samples passed on.
    pub samples: u64,
    /// Sequence numbers skipped and not received since (within the window): lost packets.
    pub lost: u64,
    /// Records received a second time (dropped).
    pub duplicated: u64,
    /// Records that arrived after a later one (dropped: samples must come in time order).
    pub reordered: u64,
    /// Records more than [`WINDOW`] sequence numbers late (dropped; whether each was a
    /// duplicate or a reordered record is not known).
    pub stale: u64,
    /// Packets that are not a 36-byte record (dropped).
    pub malformed: u64,
    /// Length of the first malformed packet (bytes).
    pub first_malformed_len: Option<usize>,
    /// Samples passed on whose status word was not zero.
    pub status_errors: u64,
    /// The first non-zero status word.
    pub first_bad_status: Option<u32>,
    /// The latest non-zero status word.
    pub last_bad_status: Option<u32>,
}

impl PacketCounts {
    /// Whether nothing went wrong: no loss, duplicate, reordering, malformed packet or status.
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.lost == 0
            && self.duplicated == 0
            && self.reordered == 0
            && self.stale == 0
            && self.malformed == 0
            && self.status_errors == 0
    }

    /// The counts between `earlier` (a snapshot of the same stream) and `self`. A loss counted
    /// before `earlier` and found to be a reordering after it counts as −1 lost, so the
    /// difference saturates at zero. The first malformed length and first bad status are
    /// those of the interval when nothing of the kind came before it (else `None`); the
    /// latest bad status is the interval's when it had any.
    #[must_use]
    pub fn since(&self, earlier: &PacketCounts) -> PacketCounts {
        let d = |a: u64, b: u64| a.saturating_sub(b);
        PacketCounts {
            received: d(self.received, earlier.received),
            samples: d(self.samples, earlier.samples),
            lost: d(self.lost, earlier.lost),
            duplicated: d(self.duplicated, earlier.duplicated),
            reordered: d(self.reordered, earlier.reordered),
            stale: d(self.stale, earlier.stale),
            malformed: d(self.malformed, earlier.malformed),
            first_malformed_len: if earlier.malformed == 0 {
                self.first_malformed_len
            } else {
                None
            },
            status_errors: d(self.status_errors, earlier.status_errors),
            first_bad_status: if earlier.status_errors == 0 {
                self.first_bad_status
            } else {
                None
            },
            last_bad_status: if self.status_errors > earlier.status_errors {
                self.last_bad_status
            } else {
                None
            },
        }
    }
}

impl std::fmt::Display for PacketCounts {
    /// One line: `4120 samples of 4130 packets; lost 3, duplicated 2, …`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} samples of {} packets; lost {}, duplicated {}, reordered {}",
            self.samples, self.received, self.lost, self.duplicated, self.reordered
        )?;
        if self.stale > 0 {
            write!(f, ", stale {}", self.stale)?;
        }
        write!(f, ", malformed {}", self.malformed)?;
        if let Some(len) = self.first_malformed_len {
            write!(f, " (first {len} bytes)")?;
        }
        write!(f, ", status errors {}", self.status_errors)?;
        match (self.first_bad_status, self.last_bad_status) {
            (Some(a), Some(b)) if a != b => write!(f, " (first 0x{a:08x}, latest 0x{b:08x})"),
            (Some(s), _) | (None, Some(s)) => write!(f, " (0x{s:08x})"),
            (None, None) => Ok(()),
        }
    }
}

/// What became of one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// New and in order: a sample at this time (s) since the stream's first record, from
    /// its ft_sequence.
    Sample {
        /// (ft_sequence − first ft_sequence) / ft_sequence rate (s).
        t_s: f64,
    },
    /// Received before: dropped.
    Duplicate,
    /// Later than a newer record: dropped.
    Reordered,
    /// Too late to tell: dropped.
    Stale,
}

#[derive(Debug, Clone, Copy)]
struct Newest {
    rdt: u32,
    /// The rdt_sequence unwrapped, counted from the first record (0).
    rdt_unwrapped: i64,
    ft: u32,
    /// The ft_sequence unwrapped, counted from the first record's (0).
    ft_unwrapped: i64,
}

/// Counts one RDT stream's records and dates the new ones. O(1) per record, no allocation.
#[derive(Debug, Clone)]
pub struct SequenceTracker {
    ft_rate_hz: f64,
    counts: PacketCounts,
    /// The rdt_sequence of the first record that arrived: the stream's origin.
    first_rdt: Option<u32>,
    newest: Option<Newest>,
    /// Bit k set: the record k sequence numbers before the newest was received.
    seen: u64,
}

impl SequenceTracker {
    /// A tracker for a stream whose ft_sequence counts up at `ft_rate_hz` (Hz, > 0; checked
    /// by [`crate::ClientConfig::validate`]).
    #[must_use]
    pub fn new(ft_rate_hz: f64) -> Self {
        Self {
            ft_rate_hz,
            counts: PacketCounts::default(),
            first_rdt: None,
            newest: None,
            seen: 0,
        }
    }

    /// Forgets the stream (a new one starts; its sequence numbers start afresh).
    pub fn reset(&mut self) {
        *self = Self::new(self.ft_rate_hz);
    }

    /// The counts so far.
    #[must_use]
    pub fn counts(&self) -> &PacketCounts {
        &self.counts
    }

    /// The rdt_sequence of the first record that arrived (the origin of the samples' time;
    /// records sent before it are not counted as lost).
    #[must_use]
    pub fn first_rdt_sequence(&self) -> Option<u32> {
        self.first_rdt
    }

    /// The rdt_sequence of the newest record passed on.
    #[must_use]
    pub fn newest_rdt_sequence(&self) -> Option<u32> {
        self.newest.map(|n| n.rdt)
    }

    /// The mean advance of ft_sequence per rdt_sequence over the records passed on: 1 when the
    /// device sends every internal sample, more when its RDT output rate is lower than its
    /// internal rate. `None` before two records.
    #[must_use]
    pub fn ft_steps_per_record(&self) -> Option<f64> {
        self.newest
            .filter(|n| n.rdt_unwrapped > 0)
            .map(|n| n.ft_unwrapped as f64 / n.rdt_unwrapped as f64)
    }

    /// Counts a packet that is not a record.
    pub fn malformed(&mut self, len: usize) {
        self.counts.received += 1;
        self.counts.malformed += 1;
        self.counts.first_malformed_len.get_or_insert(len);
    }

    /// Counts a record and says what became of it.
    pub fn record(&mut self, record: &Record) -> Verdict {
        self.counts.received += 1;
        let Some(newest) = self.newest else {
            self.first_rdt = Some(record.rdt_sequence);
            self.newest = Some(Newest {
                rdt: record.rdt_sequence,
                rdt_unwrapped: 0,
                ft: record.ft_sequence,
                ft_unwrapped: 0,
            });
            self.seen = 1;
            return self.accept(record, 0);
        };
        // Serial-number difference: positive when the record is after the newest.
        let ahead = i64::from(record.rdt_sequence.wrapping_sub(newest.rdt) as i32);
        if ahead > 0 {
            self.counts.lost += (ahead - 1) as u64;
            // ok: 0 < ahead < 2^31, so the shift below happens only for ahead < 64.
            self.seen = if ahead >= i64::from(WINDOW) {
                1
            } else {
                (self.seen << ahead) | 1
            };
            let ft_ahead = i64::from(record.ft_sequence.wrapping_sub(newest.ft) as i32);
            let next = Newest {
                rdt: record.rdt_sequence,
                rdt_unwrapped: newest.rdt_unwrapped + ahead,
                ft: record.ft_sequence,
                ft_unwrapped: newest.ft_unwrapped + ft_ahead,
            };
            self.newest = Some(next);
            return self.accept(record, next.ft_unwrapped);
        }
        if ahead == 0 {
            self.counts.duplicated += 1;
            return Verdict::Duplicate;
        }
        let behind = -ahead;
        if behind >= i64::from(WINDOW) {
            self.counts.stale += 1;
            return Verdict::Stale;
        }
        let bit = 1u64 << behind;
        if self.seen & bit != 0 {
            self.counts.duplicated += 1;
            return Verdict::Duplicate;
        }
        self.seen |= bit;
        // It was counted as lost when a newer record skipped it, unless it was sent before
        // the first record that arrived.
        if newest.rdt_unwrapped - behind >= 0 {
            self.counts.lost = self.counts.lost.saturating_sub(1);
        }
        self.counts.reordered += 1;
        Verdict::Reordered
    }

    fn accept(&mut self, record: &Record, ft_unwrapped: i64) -> Verdict {
        self.counts.samples += 1;
        if record.status != 0 {
            self.counts.status_errors += 1;
            self.counts.first_bad_status.get_or_insert(record.status);
            self.counts.last_bad_status = Some(record.status);
        }
        Verdict::Sample {
            t_s: ft_unwrapped as f64 / self.ft_rate_hz,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    fn rec(rdt: u32, ft: u32) -> Record {
        Record {
            rdt_sequence: rdt,
            ft_sequence: ft,
            ..Record::default()
        }
    }

    fn feed(t: &mut SequenceTracker, seqs: &[u32]) -> Vec<Verdict> {
        seqs.iter().map(|&s| t.record(&rec(s, s))).collect()
    }

    #[test]
    fn in_order_records_are_samples_timed_by_ft_sequence() {
        let mut t = SequenceTracker::new(1000.0);
        let v: Vec<_> = [(1, 500), (2, 507), (3, 514)]
            .iter()
            .map(|&(r, f)| t.record(&rec(r, f)))
            .collect();
        assert_eq!(
            v,
            vec![
                Verdict::Sample { t_s: 0.0 },
                Verdict::Sample { t_s: 0.007 },
                Verdict::Sample { t_s: 0.014 }
            ]
        );
        assert!(t.counts().is_clean());
        assert_eq!(t.counts().samples, 3);
        assert_eq!(t.ft_steps_per_record(), Some(7.0));
    }

    #[test]
    fn a_gap_is_lost_packets_and_a_time_gap() {
        let mut t = SequenceTracker::new(100.0);
        let v = feed(&mut t, &[10, 11, 15, 16]);
        assert_eq!(v[2], Verdict::Sample { t_s: 0.05 });
        assert_eq!(t.counts().lost, 3);
        assert_eq!(t.counts().samples, 4);
    }

    #[test]
    fn duplicates_are_dropped_and_counted() {
        let mut t = SequenceTracker::new(1.0);
        let v = feed(&mut t, &[1, 1, 2, 3, 2, 3, 3]);
        assert_eq!(v[1], Verdict::Duplicate);
        assert_eq!(v[4], Verdict::Duplicate);
        let c = t.counts();
        assert_eq!((c.samples, c.duplicated, c.lost, c.reordered), (3, 4, 0, 0));
    }

    #[test]
    fn a_late_record_is_reordered_not_lost() {
        let mut t = SequenceTracker::new(1.0);
        let v = feed(&mut t, &[1, 3, 2, 4, 2]);
        assert_eq!(v[2], Verdict::Reordered);
        assert_eq!(v[4], Verdict::Duplicate);
        let c = t.counts();
        assert_eq!((c.samples, c.lost, c.reordered, c.duplicated), (3, 0, 1, 1));
        // A record from before the first one that arrived was never counted as lost.
        let mut t = SequenceTracker::new(1.0);
        assert_eq!(feed(&mut t, &[5, 4])[1], Verdict::Reordered);
        assert_eq!(t.counts().lost, 0);
    }

    #[test]
    fn records_beyond_the_window_are_stale() {
        let mut t = SequenceTracker::new(1.0);
        let v = feed(&mut t, &[1, 2, 100, 3, 36, 37]);
        // 3 and 36 are 97 and 64 behind 100: too late to tell; 37 is 63 behind.
        assert_eq!(v[3], Verdict::Stale);
        assert_eq!(v[4], Verdict::Stale);
        assert_eq!(v[5], Verdict::Reordered);
        let c = t.counts();
        assert_eq!((c.lost, c.stale, c.reordered), (96, 2, 1));
    }

    #[test]
    fn both_counters_wrap_around() {
        let mut t = SequenceTracker::new(1000.0);
        let start = u32::MAX - 2;
        let v: Vec<_> = (0..6u32)
            .filter(|k| *k != 3)
            .map(|k| {
                let s = start.wrapping_add(k);
                t.record(&rec(s, s.wrapping_sub(1)))
            })
            .collect();
        assert_eq!(v[3], Verdict::Sample { t_s: 0.004 });
        assert_eq!(t.counts().lost, 1);
        assert_eq!(t.counts().samples, 5);
        assert_eq!(t.newest_rdt_sequence(), Some(2));
        // Late across the wrap.
        assert_eq!(t.record(&rec(0, 0)), Verdict::Reordered);
        assert_eq!(t.counts().lost, 0);
    }

    #[test]
    fn a_backwards_ft_sequence_gives_an_earlier_time() {
        // A device reset: fo-sense reports the time going backwards.
        let mut t = SequenceTracker::new(10.0);
        feed(&mut t, &[5]);
        assert_eq!(t.record(&rec(6, 2)), Verdict::Sample { t_s: -0.3 });
    }

    #[test]
    fn status_words_and_malformed_packets_are_counted() {
        let mut t = SequenceTracker::new(1.0);
        t.record(&rec(1, 1));
        t.record(&Record {
            status: 0x8000_0001,
            ..rec(2, 2)
        });
        t.record(&Record {
            status: 0x0000_0100,
            ..rec(3, 3)
        });
        t.malformed(20);
        t.malformed(40);
        let c = *t.counts();
        assert_eq!(c.status_errors, 2);
        assert_eq!(c.first_bad_status, Some(0x8000_0001));
        assert_eq!(c.last_bad_status, Some(0x100));
        assert_eq!(
            (c.malformed, c.first_malformed_len, c.received),
            (2, Some(20), 5)
        );
        assert!(!c.is_clean());
        let text = c.to_string();
        assert!(text.contains("malformed 2 (first 20 bytes)"), "{text}");
        assert!(
            text.contains("(first 0x80000001, latest 0x00000100)"),
            "{text}"
        );
    }

    #[test]
    fn counts_since_a_snapshot() {
        let mut t = SequenceTracker::new(1.0);
        feed(&mut t, &[1, 3]);
        let snap = *t.counts();
        feed(&mut t, &[2, 4, 4, 7]);
        let d = t.counts().since(&snap);
        assert_eq!(d.received, 4);
        assert_eq!(d.samples, 2);
        assert_eq!(d.reordered, 1);
        assert_eq!(d.duplicated, 1);
        // One lost before the snapshot was found (reordered), two lost after: 1 + 2 − 1.
        assert_eq!(t.counts().lost, 2);
        assert_eq!(d.lost, 1);
    }

    proptest! {
        #![proptest_config(fo_testkit::proptest_config(256, 0x0dd_0002))]

        /// Delivered in order with some records missing: every gap is counted, nothing else.
        #[test]
        fn lost_counts_the_gaps(keep in prop::collection::vec(any::<bool>(), 1..300), start: u32) {
            let seqs: Vec<u32> = keep
                .iter()
                .enumerate()
                .filter(|(_, k)| **k)
                .map(|(i, _)| start.wrapping_add(i as u32))
                .collect();
            prop_assume!(!seqs.is_empty());
            let mut t = SequenceTracker::new(1.0);
            for v in feed(&mut t, &seqs) {
                prop_assert!(matches!(v, Verdict::Sample { .. }), "{:?}", v);
            }
            let first = keep.iter().position(|k| *k).unwrap_or(0);
            let last = keep.iter().rposition(|k| *k).unwrap_or(0);
            let missing = keep[first..=last].iter().filter(|k| !**k).count() as u64;
            prop_assert_eq!(t.counts().lost, missing);
            prop_assert_eq!(t.counts().samples, seqs.len() as u64);
        }

        /// Any delivery with records displaced by less than the window and some repeated: the
        /// counts add up, the lost ones are exactly those never delivered between the first
        /// and the newest, the samples come out in increasing sequence order.
        #[test]
        fn counts_add_up_under_drops_duplicates_and_reordering(
            n in 1usize..200,
            keys in prop::collection::vec((0.0f64..40.0, any::<bool>(), any::<bool>()), 200),
            start: u32,
        ) {
            // Record i (kept unless its drop flag) is sent at i + jitter, sorted: each is
            // displaced by fewer than 40 positions; the duplicate flag sends it twice.
            let mut sends: Vec<(f64, u32)> = Vec::new();
            for (i, &(jitter, drop, dup)) in keys.iter().take(n).enumerate() {
                if drop && i % 3 == 0 {
                    continue;
                }
                sends.push((i as f64 + jitter, i as u32));
                if dup {
                    sends.push((i as f64 + jitter + 0.5, i as u32));
                }
            }
            prop_assume!(!sends.is_empty());
            sends.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut t = SequenceTracker::new(1.0);
            let mut passed = Vec::new();
            for &(_, i) in &sends {
                if let Verdict::Sample { .. } = t.record(&rec(start.wrapping_add(i), i)) {
                    passed.push(i);
                }
            }
            let c = *t.counts();
            prop_assert_eq!(c.received, sends.len() as u64);
            prop_assert_eq!(c.received, c.samples + c.duplicated + c.reordered + c.stale);
            prop_assert_eq!(c.stale, 0);
            prop_assert!(passed.windows(2).all(|w| w[0] < w[1]));
            let distinct: BTreeSet<u32> = sends.iter().map(|s| s.1).collect();
            prop_assert_eq!(c.duplicated, (sends.len() - distinct.len()) as u64);
            let first = sends[0].1;
            let newest = passed.last().copied().unwrap_or(first);
            let never = (first..=newest).filter(|i| !distinct.contains(i)).count() as u64;
            prop_assert_eq!(c.lost, never);
        }
    }
}
