//! Cost per record of the live path without the network: decoding a 36-byte RDT record,
//! counting it, turning it into a wrench sample and giving it to the push segmenter (and so
//! to the push observer), over a seeded stream of pushes at 7 kHz.
#![allow(missing_docs)] // criterion's macros generate undocumented items

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fo_netft::{Calibration, Record, SequenceTracker, Verdict};
use fo_sense::{FtSensor, SegmentConfig, Segmenter, SenseConfig};

const RATE_HZ: f64 = 7000.0;
const RECORDS: usize = 1 << 18;

/// SplitMix64 noise of about one count of 0.005 N.
struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Pushes of 1 s (7000 records): 0.3 s unloaded, a vertex contact at −12 mm with 1.2 N, a CW
/// landing to +4 mm at 0.6 s with 1.5 N, unloaded from 0.9 s; encoded as records.
fn stream() -> Vec<[u8; 36]> {
    let cal = Calibration::default();
    let mut rng = SplitMix(3);
    (0..RECORDS)
        .map(|i| {
            let k = i % 7000;
            let (y, fx) = match k {
                0..2100 => (0.0, 0.0),
                2100..4200 => (-0.012, 1.2),
                4200..6300 => (0.004, 1.5),
                _ => (0.0, 0.0),
            };
            let fx = fx + 0.005 * (rng.next_f64() - 0.5);
            let s = fo_sense::WrenchSample::planar(0.0, fx, 0.0, -y * fx);
            let counts = cal.counts(&s).unwrap_or([0; 6]);
            Record {
                rdt_sequence: i as u32 + 1,
                ft_sequence: i as u32,
                status: 0,
                counts,
            }
            .encode()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let packets = stream();
    let sensor = FtSensor::default()
        .with_sample_rate_hz(RATE_HZ)
        .with_noise(0.005, 0.0002);
    let config = SegmentConfig::for_sense(SenseConfig::for_sensor(sensor));
    let cal = Calibration::default();
    let mut group = c.benchmark_group("live");
    group.throughput(Throughput::Elements(RECORDS as u64));
    group.sample_size(10);
    group.bench_function("decode+track+segment", |b| {
        b.iter(|| {
            let mut tracker = SequenceTracker::new(RATE_HZ);
            let mut seg = Segmenter::new(&config).unwrap_or_else(|e| panic!("{e}"));
            let mut pushes = 0;
            for p in &packets {
                let Ok(r) = Record::decode(p) else { continue };
                if let Verdict::Sample { t_s } = tracker.record(&r) {
                    pushes += usize::from(seg.push(&cal.sample(t_s, &r.counts)).is_some());
                }
            }
            black_box(pushes)
        });
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
