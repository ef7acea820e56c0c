//! fo-mcap's logs read back with the `mcap` crate's own readers (not fo-mcap's): message
//! counts, the summary's Statistics and chunk indexes, the WrenchStamped bytes; and fo-mcap's
//! reader on logs cut short and on files that are not what it needs.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::PathBuf;

use fo_mcap::{
    Durability, EventDirection, Header, LogError, LogWriter, PushEvent, RosDecode, WrenchReader,
    WrenchStamped,
};
use nalgebra::Vector3;

struct Temp(PathBuf);

impl Temp {
    fn new(name: &str) -> Self {
        Self(std::env::temp_dir().join(format!("fo-mcap-{}-{name}.mcap", std::process::id())))
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// A sample whose every value differs from its neighbours' (bit-for-bit checks mean
/// something), at 1 kHz.
fn sample(i: u64) -> WrenchStamped {
    let x = i as f64;
    WrenchStamped {
        header: Header::at_ns(1_000_000_000 + i * 1_000_000, "ft_sensor"),
        force_n: Vector3::new(0.1 + 1e-3 * x, (x * 0.7).sin(), -1.0 / (1.0 + x)),
        torque_nm: Vector3::new(1e-9 * x, -(x * 0.3).cos(), 0.013 * x.sqrt()),
    }
}

/// A log of `n` wrench samples and one push event every 1000 samples; the bytes and what was
/// written.
fn write_log(path: &PathBuf, n: u64) -> (Vec<u8>, Vec<WrenchStamped>, u64) {
    let mut log = LogWriter::create(path).unwrap();
    let wrench = log
        .channel::<WrenchStamped>("/fo/wrench", Durability::Volatile)
        .unwrap();
    let push = log
        .channel::<PushEvent>("/fo/push", Durability::Volatile)
        .unwrap();
    let mut written = Vec::new();
    let mut events = 0;
    for i in 0..n {
        let s = sample(i);
        let ns = s.header.stamp.to_ns().unwrap();
        log.write(&wrench, ns, &s).unwrap();
        written.push(s);
        if i % 1000 == 999 {
            let e = PushEvent {
                header: Header::at_ns(ns, "world"),
                push: (i / 1000) as u32 + 1,
                direction: EventDirection::Cw,
                force_n: 0.5,
                ..PushEvent::default()
            };
            log.write(&push, ns, &e).unwrap();
            events += 1;
        }
    }
    let summary = log.finish().unwrap();
    assert_eq!(summary.messages["/fo/wrench"], n);
    assert_eq!(summary.messages["/fo/push"], events);
    (std::fs::read(path).unwrap(), written, events)
}

#[test]
fn counts_statistics_and_chunk_indexes_agree_with_what_was_written() {
    let t = Temp::new("stats");
    let n = 40_000;
    let (bytes, written, events) = write_log(&t.0, n);
    // A linear scan with the mcap crate: every message, decoded, bit for bit.
    let mut per_topic: BTreeMap<String, u64> = BTreeMap::new();
    let mut k = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
        assert_eq!(m.channel.message_encoding, "cdr");
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        assert!(m.channel.metadata.contains_key("offered_qos_profiles"));
        if m.channel.topic == "/fo/wrench" {
            assert_eq!(&m.data[..4], &[0, 1, 0, 0]);
            let back = WrenchStamped::from_cdr(&m.data).unwrap();
            let w = &written[k];
            assert_eq!(back.header, w.header);
            for (a, b) in back
                .force_n
                .iter()
                .chain(&back.torque_nm)
                .zip(w.force_n.iter().chain(&w.torque_nm))
            {
                assert_eq!(a.to_bits(), b.to_bits());
            }
            assert_eq!(m.log_time, w.header.stamp.to_ns().unwrap());
            k += 1;
        }
    }
    assert_eq!(per_topic["/fo/wrench"], n);
    assert_eq!(per_topic["/fo/push"], events);
    // The summary: Statistics, and chunk indexes that cover every chunk.
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, n + events);
    assert_eq!(
        stats.channel_message_counts.values().sum::<u64>(),
        n + events
    );
    let chunks = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .filter(|r| matches!(r, Ok(mcap::records::Record::Chunk { .. })))
        .count();
    assert!(chunks >= 2, "{chunks} chunks: the test needs several");
    assert_eq!(summary.chunk_indexes.len(), chunks);
    assert_eq!(stats.chunk_count as usize, chunks);
    let mut through_index = 0;
    for index in &summary.chunk_indexes {
        assert_eq!(index.compression, "zstd");
        through_index += summary.stream_chunk(&bytes, index).unwrap().count() as u64;
    }
    assert_eq!(through_index, n + events);
    let header = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let mcap::records::Record::Header(h) = header else {
        panic!("the first record is not the header")
    };
    assert_eq!(h.profile, "ros2");
}

#[test]
fn a_cut_log_is_read_to_its_last_complete_chunk() {
    let t = Temp::new("cut");
    let n = 40_000;
    let (bytes, written, _) = write_log(&t.0, n);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let wrench_id = summary
        .channels
        .values()
        .find(|c| c.topic == "/fo/wrench")
        .unwrap()
        .id;
    // Wrench messages in the chunks that end at or before `cut`.
    let complete = |cut: usize| -> u64 {
        summary
            .chunk_indexes
            .iter()
            .filter(|c| (c.chunk_start_offset + c.chunk_length) as usize <= cut)
            .map(|c| {
                summary
                    .stream_chunk(&bytes, c)
                    .unwrap()
                    .filter(|m| m.as_ref().unwrap().channel.id == wrench_id)
                    .count() as u64
            })
            .sum()
    };
    let first_chunk_end = (summary.chunk_indexes[0].chunk_start_offset
        + summary.chunk_indexes[0].chunk_length) as usize;
    for cut in [
        40,
        first_chunk_end - 1,
        first_chunk_end + 1,
        bytes.len() / 3,
        2 * bytes.len() / 3,
        bytes.len() - 30,
        bytes.len() - 1,
    ] {
        let mut reader = WrenchReader::new(Cursor::new(&bytes[..cut]), cut as u64).unwrap();
        let mut k = 0;
        loop {
            match reader.next_message() {
                Ok(Some(m)) => {
                    assert_eq!(m.message, written[k], "cut {cut}");
                    k += 1;
                }
                Ok(None) => break,
                // Cut before the channel record: nothing to read, named as such.
                Err(LogError::CutBeforeData { .. }) if cut < first_chunk_end => break,
                Err(e) => panic!("cut {cut}: {e}"),
            }
        }
        assert_eq!(k as u64, complete(cut), "cut at {cut} of {}", bytes.len());
        if k > 0 {
            assert!(reader.truncation().is_some(), "cut {cut}");
        }
    }
    // The whole file: everything, no truncation.
    let mut reader = WrenchReader::open(&t.0, None).unwrap();
    let mut k = 0;
    while reader.next_message().unwrap().is_some() {
        k += 1;
    }
    assert_eq!(k, n);
    assert!(reader.truncation().is_none());
}

#[test]
fn files_without_what_fo_needs_get_one_typed_error() {
    // Not an MCAP file.
    let csv = b"t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n0,1,0,0,0,0,0\n";
    assert!(matches!(
        WrenchReader::new(Cursor::new(&csv[..]), csv.len() as u64),
        Err(LogError::NotMcap)
    ));
    // Only push events: no WrenchStamped topic, and the error lists what there is.
    let t = Temp::new("events");
    let mut log = LogWriter::create(&t.0).unwrap();
    let push = log
        .channel::<PushEvent>("/fo/push", Durability::Volatile)
        .unwrap();
    log.write(&push, 1, &PushEvent::default()).unwrap();
    log.finish().unwrap();
    let err = WrenchReader::open(&t.0, None).unwrap_err();
    assert!(matches!(err, LogError::NoTopicOfType { .. }), "{err}");
    assert!(
        err.to_string().contains("/fo/push [fo_msgs/msg/PushEvent]"),
        "{err}"
    );
    let err = WrenchReader::open(&t.0, Some("/wrench")).unwrap_err();
    assert!(matches!(err, LogError::NoTopic { .. }), "{err}");
    let err = WrenchReader::open(&t.0, Some("/fo/push")).unwrap_err();
    assert!(matches!(err, LogError::WrongType { .. }), "{err}");
    // Two WrenchStamped topics: choose one.
    let t = Temp::new("two");
    let mut log = LogWriter::create(&t.0).unwrap();
    let a = log
        .channel::<WrenchStamped>("/left/wrench", Durability::Volatile)
        .unwrap();
    let b = log
        .channel::<WrenchStamped>("/right/wrench", Durability::Volatile)
        .unwrap();
    log.write(&a, 1, &sample(0)).unwrap();
    log.write(&b, 2, &sample(1)).unwrap();
    log.finish().unwrap();
    let err = WrenchReader::open(&t.0, None).unwrap_err();
    assert!(matches!(err, LogError::SeveralTopics { .. }), "{err}");
    let mut right = WrenchReader::open(&t.0, Some("/right/wrench")).unwrap();
    assert_eq!(right.next_message().unwrap().unwrap().message, sample(1));
    assert!(right.next_message().unwrap().is_none());
    // A NaN force: named with its message number.
    let t = Temp::new("nan");
    let mut log = LogWriter::create(&t.0).unwrap();
    let w = log
        .channel::<WrenchStamped>("/fo/wrench", Durability::Volatile)
        .unwrap();
    let mut bad = sample(3);
    bad.force_n.y = f64::NAN;
    for m in [sample(1), sample(2), bad] {
        log.write(&w, m.header.stamp.to_ns().unwrap(), &m).unwrap();
    }
    log.finish().unwrap();
    let mut r = WrenchReader::open(&t.0, None).unwrap();
    assert!(r.next_message().unwrap().is_some());
    assert!(r.next_message().unwrap().is_some());
    let err = r.next_message().unwrap_err();
    assert!(matches!(err, LogError::NonFinite { index: 3, .. }), "{err}");
}

mod garbage {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Bytes after the magic, or a valid log with bytes flipped: an error or messages,
        /// never a panic.
        #[test]
        fn never_panics(tail in proptest::collection::vec(any::<u8>(), 0..2000), flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8)) {
            let mut bytes = mcap::MAGIC.to_vec();
            bytes.extend(&tail);
            let mut r = WrenchReader::new(Cursor::new(&bytes), bytes.len() as u64).unwrap();
            while let Ok(Some(_)) = r.next_message() {}
            let t = Temp::new(&format!("flip-{}", tail.len()));
            let (mut log, _, _) = write_log(&t.0, 300);
            for (at, v) in flips {
                let k = 8 + at % (log.len() - 8);
                log[k] ^= v | 1;
            }
            let mut r = WrenchReader::new(Cursor::new(&log), log.len() as u64).unwrap();
            while let Ok(Some(_)) = r.next_message() {}
        }
    }
}
