//! The simulated force/torque sensor under the fence: the wrench the part applies to the fence in
//! the sensor frame of DESIGN.md, low-pass filtered (a moving average), with seeded Gaussian
//! noise, a constant bias and quantisation.

use std::collections::VecDeque;

use nalgebra::{Point2, Vector2, Vector3};

use crate::WrenchSample;

use crate::rng::Rng;
use fo_sense::FtSensor;

/// One force the part applies to the fence (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Where it acts: the contact point on the part's surface (m, world).
    pub point_m: Point2<f64>,
    /// The force on the fence (N, world).
    pub force_n: Vector2<f64>,
}

/// The sensor's true (noise-free) planar wrench about its origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Planar {
    fx: f64,
    fy: f64,
    mz: f64,
}

/// Samples the fence wrench at a fixed rate.
#[derive(Debug, Clone)]
pub struct SimulatedSensor {
    config: FtSensor,
    origin_m: Point2<f64>,
    period_s: f64,
    window_s: f64,
    rng: Rng,
    /// The physics steps inside the filter window: (duration, wrench).
    recent: VecDeque<(f64, Planar)>,
    next_index: u64,
}

impl SimulatedSensor {
    /// A sensor whose frame origin is at world `origin_m` (axes parallel to the world), its
    /// noise drawn from a generator seeded with `seed`.
    #[must_use]
    pub fn new(config: &FtSensor, origin_m: Point2<f64>, seed: u64) -> Self {
        Self {
            config: config.clone(),
            origin_m,
            period_s: 1.0 / config.sample_rate_hz,
            window_s: config.filter_s.max(1.0 / config.sample_rate_hz),
            rng: Rng::new(seed),
            recent: VecDeque::new(),
            next_index: 1,
        }
    }

    /// The sensor origin (m, world).
    #[must_use]
    pub fn origin_m(&self) -> Point2<f64> {
        self.origin_m
    }

    /// The true planar wrench about the sensor origin of a set of contact forces:
    /// f = Σ f_k, m_z = Σ (p_k − o) × f_k (paper §7.1.1, Figure 17).
    fn planar(&self, contacts: &[ContactForce]) -> Planar {
        contacts.iter().fold(Planar::default(), |acc, c| {
            let r = c.point_m - self.origin_m;
            Planar {
                fx: acc.fx + c.force_n.x,
                fy: acc.fy + c.force_n.y,
                mz: acc.mz + r.perp(&c.force_n),
            }
        })
    }

    /// The noise-free wrench (sensor frame) of a set of contact forces.
    #[must_use]
    pub fn true_wrench(&self, t_s: f64, contacts: &[ContactForce]) -> WrenchSample {
        let p = self.planar(contacts);
        WrenchSample::planar(t_s, p.fx, p.fy, p.mz)
    }

    /// Feeds the contact forces held over the physics step that ends at `t_end_s` and lasts
    /// `dt_s`; returns a sample when a sample instant k/rate falls in the step. Each sample is
    /// the time-weighted mean wrench over the filter window before it, then biased, noised and
    /// quantised.
    pub fn feed(
        &mut self,
        t_end_s: f64,
        dt_s: f64,
        contacts: &[ContactForce],
    ) -> Option<WrenchSample> {
        let planar = self.planar(contacts);
        self.feed_planar(t_end_s, dt_s, planar)
    }

    fn feed_planar(&mut self, t_end_s: f64, dt_s: f64, planar: Planar) -> Option<WrenchSample> {
        self.recent.push_back((dt_s, planar));
        let mut span: f64 = self.recent.iter().map(|(d, _)| d).sum();
        // ok: indexing [0] only while more than one step is held.
        while self.recent.len() > 1 && span - self.recent[0].0 >= self.window_s - 1e-12 {
            span -= self.recent[0].0;
            self.recent.pop_front();
        }
        let due_s = self.next_index as f64 * self.period_s;
        // The step ending nearest after the due instant emits (half a step of slack, so
        // round-off in the step times never skips or doubles a sample).
        if t_end_s < due_s - 0.5 * dt_s {
            return None;
        }
        let mut sum = Planar::default();
        for (d, p) in &self.recent {
            sum.fx += p.fx * d;
            sum.fy += p.fy * d;
            sum.mz += p.mz * d;
        }
        let w = span.max(f64::MIN_POSITIVE);
        let mean = Planar {
            fx: sum.fx / w,
            fy: sum.fy / w,
            mz: sum.mz / w,
        };
        self.next_index += 1;
        Some(self.measure(due_s, mean))
    }

    /// Feeds a noise-free sensor-frame wrench held over the physics step that ends at
    /// `t_end_s` and lasts `dt_s` (as [`SimulatedSensor::feed`] does for contact forces).
    pub fn feed_wrench(
        &mut self,
        t_end_s: f64,
        dt_s: f64,
        wrench: &WrenchSample,
    ) -> Option<WrenchSample> {
        let planar = Planar {
            fx: wrench.force_n.x,
            fy: wrench.force_n.y,
            mz: wrench.torque_nm.z,
        };
        self.feed_planar(t_end_s, dt_s, planar)
    }

    /// Bias, noise and quantisation of one true wrench.
    fn measure(&mut self, t_s: f64, w: Planar) -> WrenchSample {
        let c = &self.config;
        let force = Vector3::new(w.fx, w.fy, 0.0) + c.force_bias_n;
        let torque = Vector3::new(0.0, 0.0, w.mz) + c.torque_bias_nm;
        let (sf, st) = (c.force_noise_n, c.torque_noise_nm);
        let (qf, qt) = (c.force_resolution_n, c.torque_resolution_nm);
        let mut noisy = |x: f64, sigma: f64, step: Option<f64>| {
            let y = if sigma > 0.0 {
                x + sigma * self.rng.normal()
            } else {
                x
            };
            match step {
                // `+ 0.0` turns a rounded −0 into 0.
                Some(q) => (y / q).round() * q + 0.0,
                None => y,
            }
        };
        let force_n = Vector3::new(
            noisy(force.x, sf, qf),
            noisy(force.y, sf, qf),
            noisy(force.z, sf, qf),
        );
        let torque_nm = Vector3::new(
            noisy(torque.x, st, qt),
            noisy(torque.y, st, qt),
            noisy(torque.z, st, qt),
        );
        WrenchSample {
            t_s,
            force_n,
            torque_nm,
        }
    }
}

/// The samples `sensor` takes of a recorded noise-free wrench stream (sensor frame): `stream[i]`
/// is the mean wrench over physics step i, which ends at `stream[i].t_s` and lasts
/// `time_step_s` (as [`crate::PushReport::true_wrench`] holds them). One physics run so gives
/// the streams of sensors of any rate, noise, bias and resolution. Above the physics rate each
/// step is held for its whole length (zero-order hold) and split into as many sub-steps as
/// samples fall in it, so that no sample instant is skipped.
#[must_use]
pub fn resample(
    stream: &[WrenchSample],
    time_step_s: f64,
    sensor: &FtSensor,
    origin_m: Point2<f64>,
    seed: u64,
) -> Vec<WrenchSample> {
    let mut s = SimulatedSensor::new(sensor, origin_m, seed);
    let split = (time_step_s * sensor.sample_rate_hz).ceil().max(1.0);
    // ok: split is finite and at least 1; a sensor's rate is bounded by FtSensor::validate.
    let k = split.min(1e6) as usize;
    let sub = time_step_s / k as f64;
    let mut out = Vec::with_capacity(
        (stream.len() as f64 * time_step_s * sensor.sample_rate_hz) as usize + 1,
    );
    for w in stream {
        let start = w.t_s - time_step_s;
        for j in 1..=k {
            out.extend(s.feed_wrench(start + j as f64 * sub, sub, w));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn push_at(y: f64, f: f64) -> Vec<ContactForce> {
        vec![ContactForce {
            point_m: Point2::new(0.0, y),
            force_n: Vector2::new(f, 0.0),
        }]
    }

    #[test]
    fn ideal_sensor_gives_back_the_contact_location() {
        // Fence face at world x = 0, sensor 50 mm downstream: x_f = −0.05 in the sensor frame.
        let cfg = FtSensor::ideal();
        let mut s = SimulatedSensor::new(&cfg, Point2::new(0.05, 0.0), 1);
        assert!(s.feed(0.001, 0.001, &push_at(0.012, 0.7)).is_some());
        let sample = s
            .feed(0.002, 0.001, &push_at(0.012, 0.7))
            .expect("one sample per step at 1 kHz");
        let (fx, fy, mz) = (sample.force_n.x, sample.force_n.y, sample.torque_nm.z);
        let y = (cfg.fence_sensor_x_m * fy - mz) / fx;
        assert!((y - 0.012).abs() < 1e-15, "{y}");
        assert!((fx - 0.7).abs() < 1e-15);
    }

    #[test]
    fn samples_average_over_their_period() {
        let cfg = FtSensor::ideal()
            .with_sample_rate_hz(250.0)
            .with_filter_s(0.004);
        let mut s = SimulatedSensor::new(&cfg, Point2::new(0.05, 0.0), 1);
        let mut out = Vec::new();
        for k in 1..=8 {
            let f = if k <= 4 { 1.0 } else { 3.0 };
            if let Some(x) = s.feed(k as f64 * 0.001, 0.001, &push_at(0.0, f)) {
                out.push(x);
            }
        }
        assert_eq!(out.len(), 2);
        assert!((out[0].t_s - 0.004).abs() < 1e-12 && (out[1].t_s - 0.008).abs() < 1e-12);
        assert!((out[0].force_n.x - 1.0).abs() < 1e-12 && (out[1].force_n.x - 3.0).abs() < 1e-12);
    }

    #[test]
    fn quantisation_and_bias_apply() {
        let cfg = FtSensor::ideal()
            .with_bias(Vector3::new(0.1, 0.0, 0.0), Vector3::zeros())
            .with_resolution(Some(0.1), None);
        let mut s = SimulatedSensor::new(&cfg, Point2::new(0.05, 0.0), 1);
        let x = s.feed(0.001, 0.001, &push_at(0.0, 0.73)).expect("sample");
        // One step of 0.73 N in a 2 ms window holds the mean of what it has seen.
        assert!((x.force_n.x - 0.8).abs() < 1e-12, "{}", x.force_n.x);
    }

    #[test]
    fn noise_has_the_configured_spread_and_replays() {
        let cfg = FtSensor::ideal().with_noise(0.01, 0.0);
        let run = || {
            let mut s = SimulatedSensor::new(&cfg, Point2::new(0.05, 0.0), 42);
            (1..=20_000)
                .filter_map(|k| s.feed(k as f64 * 0.001, 0.001, &push_at(0.0, 1.0)))
                .map(|x| x.force_n.x - 1.0)
                .collect::<Vec<_>>()
        };
        let a = run();
        assert_eq!(a, run());
        let sd = (a.iter().map(|e| e * e).sum::<f64>() / a.len() as f64).sqrt();
        assert!((sd - 0.01).abs() < 0.0005, "{sd}");
    }
}
