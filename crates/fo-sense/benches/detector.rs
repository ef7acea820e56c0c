//! Throughput of the streaming push observer and of its step detector (samples per second on
//! one core), over a seeded synthetic stream of noisy pushes with a landing step each.
#![allow(missing_docs)] // criterion's macros generate undocumented items

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fo_sense::{PushObserver, SenseConfig, StepDetector, WrenchSample};

/// SplitMix64: a small seeded generator, so every run sees the same stream.
struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Roughly Gaussian (sum of four uniforms), enough for a load generator.
    fn noise(&mut self) -> f64 {
        (self.next_f64() + self.next_f64() + self.next_f64() + self.next_f64() - 2.0) * 1.7
    }
}

const SAMPLES: usize = 1 << 20;

/// Pushes of 1000 samples (1 s at 1 kHz): a vertex contact slipping at −12 mm, a CW landing
/// to +4 mm halfway, noise of 0.02 N and 0.001 N·m on every channel.
fn stream() -> Vec<WrenchSample> {
    let mut rng = SplitMix(7);
    let xf = -0.05;
    (0..SAMPLES)
        .map(|i| {
            let k = i % 1000;
            let t = i as f64 * 1e-3;
            let (y, fx) = if k < 500 {
                (-0.012 - 1e-5 * k as f64, 1.2)
            } else {
                (0.004, 1.6)
            };
            let fx = fx + 0.02 * rng.noise();
            let fy = 0.02 * rng.noise();
            WrenchSample::planar(t, fx, fy, xf * fy - y * fx + 0.001 * rng.noise())
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let samples = stream();
    let config = SenseConfig::default();
    // The stream must exercise the whole path: contact, steps both ways, forces.
    let obs = fo_sense::observe(&samples, &config).expect("default config is valid");
    assert!(
        obs.steps.len() >= 10 && obs.force_after_n.is_some(),
        "{obs:?}"
    );
    let mut g = c.benchmark_group("fo-sense");
    g.throughput(Throughput::Elements(SAMPLES as u64));
    g.bench_function("push_observer_1M_samples", |b| {
        b.iter(|| {
            let mut observer = PushObserver::new(&config).expect("default config is valid");
            for s in &samples {
                observer.push(black_box(s));
            }
            black_box(observer.sample_count())
        });
    });
    let located: Vec<(f64, f64, f64, f64)> = samples
        .iter()
        .map(|s| {
            let fx = s.force_n.x;
            let y = (config.sensor.fence_sensor_x_m * s.force_n.y - s.torque_nm.z) / fx;
            (s.t_s, y, fx, 1e-8)
        })
        .collect();
    g.bench_function("step_detector_1M_samples", |b| {
        b.iter(|| {
            let mut detector = StepDetector::new(&config).expect("default config is valid");
            let mut steps = 0usize;
            for &(t, y, fx, var) in &located {
                steps += usize::from(detector.push(black_box(t), black_box(y), fx, var).is_some());
            }
            black_box(steps)
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
