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

/// A wrench held over one physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Held {
    /// Start of the step (s).
    from_s: f64,
    /// End of the step (s).
    to_s: f64,
    wrench: Planar,
}

/// Samples the fence wrench at a fixed rate.
#[derive(Debug, Clone)]
pub struct SimulatedSensor {
    config: FtSensor,
    origin_m: Point2<f64>,
    period_s: f64,
    window_s: f64,
    rng: Rng,
    /// The physics steps that reach into the next sample's filter window.
    recent: VecDeque<Held>,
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

    /// Holds `planar` over `[t_end_s − dt_s, t_end_s]` and emits the sample whose instant τ
    /// that step reaches: the time-weighted mean of the held wrenches over exactly
    /// `[τ − window, τ]` (a step that τ or the window's start cuts counts for its share). The
    /// windows of consecutive samples so tile time when the window is one sample period: the
    /// mean of the samples is the mean of the wrench, whatever it does between samples.
    fn feed_planar(&mut self, t_end_s: f64, dt_s: f64, planar: Planar) -> Option<WrenchSample> {
        self.recent.push_back(Held {
            from_s: t_end_s - dt_s,
            to_s: t_end_s,
            wrench: planar,
        });
        let due_s = self.next_index as f64 * self.period_s;
        // Round-off in the step times must not put a sample one step late: a step ending
        // within a millionth of a step of the instant reaches it.
        if t_end_s < due_s - 1e-6 * dt_s {
            return None;
        }
        let from_s = due_s - self.window_s;
        let (mut sum, mut weight) = (Planar::default(), 0.0);
        for h in &self.recent {
            let share = h.to_s.min(due_s) - h.from_s.max(from_s);
            if share > 0.0 {
                sum.fx += h.wrench.fx * share;
                sum.fy += h.wrench.fy * share;
                sum.mz += h.wrench.mz * share;
                weight += share;
            }
        }
        // The first sample of a stream may find less than a window held; a step shorter than
        // round-off, none (then the wrench of the newest step).
        let mean = if weight > 0.0 {
            Planar {
                fx: sum.fx / weight,
                fy: sum.fy / weight,
                mz: sum.mz / weight,
            }
        } else {
            planar
        };
        self.next_index += 1;
        // Steps that end before the next sample's window are no longer needed.
        let next_from_s = self.next_index as f64 * self.period_s - self.window_s;
        while self.recent.front().is_some_and(|h| h.to_s <= next_from_s) {
            self.recent.pop_front();
        }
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
    fn samples_of_a_chattering_force_average_to_its_mean() {
        // A contact force alternating step by step (1 and 3 N, 1 ms steps) read at 150 Hz,
        // whose period is no whole number of steps: the sample windows tile time, so the
        // samples' mean is the force's mean, 2 N (overlapping windows of whole steps gave
        // 2 + 1/21 N), and each sample is off by at most the cut step's share of the window.
        let cfg = FtSensor::ideal().with_sample_rate_hz(150.0);
        let mut s = SimulatedSensor::new(&cfg, Point2::new(0.05, 0.0), 1);
        let out: Vec<f64> = (1..=3000)
            .filter_map(|k| {
                let f = if k % 2 == 1 { 3.0 } else { 1.0 };
                s.feed(k as f64 * 0.001, 0.001, &push_at(0.0, f))
            })
            .map(|x| x.force_n.x)
            .collect();
        assert_eq!(out.len(), 450);
        let mean = out.iter().sum::<f64>() / out.len() as f64;
        assert!((mean - 2.0).abs() < 1e-9, "{mean}");
        let cut_share = 1.0 / (1000.0 / 150.0);
        assert!(
            out.iter().all(|x| (x - 2.0).abs() <= cut_share + 1e-9),
            "{out:?}"
        );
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
