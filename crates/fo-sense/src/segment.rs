//! Splitting a continuous wrench stream into pushes: a push starts when the part presses on the
//! fence and ends when it has let go for a while, or when the stream stops for that long (a
//! recording of a cell holds no samples while the manipulator turns the part); each push's
//! samples (with a short pre-roll) go to a fresh [`PushObserver`], whose [`Observation`] is
//! handed out when the push completes.
//!
//! The contact thresholds are fo-sense's own ([`SenseConfig::contact_on_n`], and half of it
//! for the end of contact), so a push starts on the sample where the observer confirms
//! contact: f_x at or above `contact_on_n` for `SenseConfig::contact_confirm_samples` in a row.

use std::collections::VecDeque;

use crate::{Anomaly, Observation, PushObserver, SenseConfig, SenseError, WrenchSample};

/// How to split a stream into pushes. Every field has a default ([`SegmentConfig::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentConfig {
    /// The push observer's configuration: the sensor (fence, rate, noise) and the detector.
    /// Default [`SenseConfig::default`].
    pub sense: SenseConfig,
    /// A push ends when f_x has stayed below half of `contact_on_n` for this long (s), so
    /// that a bounce or a moment of lost contact stays inside the push (and is reported by
    /// the observer as a contact loss), or when no sample came for this long (the push
    /// ends at its last sample). Default 0.2.
    pub hold_s: f64,
    /// Samples from this long before the contact began are given to the observer too (s),
    /// so that it sees the stream before the push as a whole-trace observer does. Default 0.02.
    pub pre_roll_s: f64,
}

impl Default for SegmentConfig {
    fn default() -> Self {
        Self {
            sense: SenseConfig::default(),
            hold_s: 0.2,
            pre_roll_s: 0.02,
        }
    }
}

impl SegmentConfig {
    /// The default segmentation for this detector configuration.
    #[must_use]
    pub fn for_sense(sense: SenseConfig) -> Self {
        Self {
            sense,
            ..Self::default()
        }
    }
}

/// Longest pre-roll, in samples (keeps the buffer small).
const MAX_PRE_ROLL_SAMPLES: f64 = 1_000_000.0;

/// One push out of the stream.
#[derive(Debug, Clone, PartialEq)]
pub struct Push {
    /// 1-based number of the push in the stream.
    pub index: usize,
    /// Time of the first sample of the contact (s).
    pub start_t_s: f64,
    /// Time of the last sample in contact (s): f_x at or above half of `contact_on_n`.
    pub end_t_s: f64,
    /// Samples given to the observer (pre-roll and the hold after contact included).
    pub samples: usize,
    /// Whether the push ended by the part letting go; `false` for the push in progress when
    /// the stream ended ([`Segmenter::finish`]).
    pub complete: bool,
    /// The observer's reading of the push.
    pub observation: Observation,
}

#[derive(Debug, Clone)]
struct Current {
    observer: PushObserver,
    start_t_s: f64,
    last_contact_t_s: f64,
    below_since_t_s: Option<f64>,
    samples: usize,
}

/// Splits a stream of wrench samples into pushes. O(1) work and no allocation per sample (one
/// observer is cloned per push).
///
/// ```
/// use fo_sense::segment::{SegmentConfig, Segmenter};
/// use fo_sense::{FtSensor, Rotation, SenseConfig, WrenchSample};
///
/// let sense = SenseConfig::for_sensor(FtSensor::ideal().with_fence_sensor_x_m(-0.05));
/// let mut segmenter = Segmenter::new(&SegmentConfig::for_sense(sense))?;
/// let mut pushes = Vec::new();
/// // Two pushes at 1 kHz: 0.3 s of contact each, the contact jumping from −10 mm to +5 mm
/// // (a CW landing), with 0.5 s of unloaded sensor around them.
/// for i in 0..2200 {
///     let t = i as f64 / 1000.0;
///     let k = i % 1000;
///     let (y, fx) = match k {
///         500..650 => (-0.010, 1.2),
///         650..800 => (0.005, 1.5),
///         _ => (0.0, 0.0),
///     };
///     if let Some(push) = segmenter.push(&WrenchSample::planar(t, fx, 0.0, -y * fx)) {
///         pushes.push(push);
///     }
/// }
/// assert_eq!(pushes.len(), 2);
/// assert!(pushes.iter().all(|p| p.observation.direction == Some(Rotation::Cw)));
/// assert!((pushes[1].start_t_s - 1.5).abs() < 0.01);
/// # Ok::<(), fo_sense::SenseError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Segmenter {
    fresh: PushObserver,
    hold_s: f64,
    on_n: f64,
    off_n: f64,
    confirm: usize,
    ring: VecDeque<WrenchSample>,
    capacity: usize,
    streak: usize,
    current: Option<Current>,
    pushes: usize,
    blips: u64,
    last_t_s: Option<f64>,
}

impl Segmenter {
    /// A segmenter with this configuration (checked here, the observer's with it).
    pub fn new(config: &SegmentConfig) -> Result<Self, SenseError> {
        let fresh = PushObserver::new(&config.sense)?;
        if !(config.hold_s.is_finite() && config.hold_s > 0.0) {
            return Err(SenseError::config(
                "hold_s",
                format!("{} s is not a finite number > 0", config.hold_s),
            ));
        }
        if !(config.pre_roll_s.is_finite() && config.pre_roll_s >= 0.0) {
            return Err(SenseError::config(
                "pre_roll_s",
                format!("{} s is not a finite number ≥ 0", config.pre_roll_s),
            ));
        }
        let rate = config.sense.sensor.sample_rate_hz;
        let pre_roll = (config.pre_roll_s * rate).ceil();
        if pre_roll > MAX_PRE_ROLL_SAMPLES {
            return Err(SenseError::config(
                "pre_roll_s",
                format!("{} s is more than 1e6 samples", config.pre_roll_s),
            ));
        }
        // As the observer confirms a contact.
        let confirm = config.sense.contact_confirm_samples()?;
        let capacity = pre_roll as usize + confirm;
        let on_n = config.sense.contact_on_n();
        Ok(Self {
            fresh,
            hold_s: config.hold_s,
            on_n,
            off_n: 0.5 * on_n,
            confirm,
            ring: VecDeque::with_capacity(capacity),
            capacity,
            streak: 0,
            current: None,
            pushes: 0,
            blips: 0,
            last_t_s: None,
        })
    }

    /// Takes the next sample; the push that it completes, if any.
    pub fn push(&mut self, sample: &WrenchSample) -> Option<Push> {
        let fx = sample.force_n.x;
        let gap = self
            .last_t_s
            .is_some_and(|last| sample.t_s - last > self.hold_s);
        self.last_t_s = Some(sample.t_s);
        if gap {
            // The stream stopped: the push in progress ends at its last sample, and nothing
            // from before the gap is pre-roll of the next.
            self.ring.clear();
            self.streak = 0;
            let ended = self.end(true);
            self.idle(sample, fx);
            return ended;
        }
        let Some(cur) = self.current.as_mut() else {
            self.idle(sample, fx);
            return None;
        };
        cur.observer.push(sample);
        cur.samples += 1;
        if fx < self.off_n {
            let since = *cur.below_since_t_s.get_or_insert(sample.t_s);
            if sample.t_s - since >= self.hold_s {
                return self.end(true);
            }
        } else if fx.is_finite() {
            cur.below_since_t_s = None;
            cur.last_contact_t_s = sample.t_s;
        }
        None
    }

    /// A sample while no push is in progress: kept as pre-roll, and a push begins once the
    /// contact is confirmed.
    fn idle(&mut self, sample: &WrenchSample, fx: f64) {
        if self.ring.len() == self.capacity {
            self.ring.pop_front();
        }
        self.ring.push_back(*sample);
        if fx >= self.on_n {
            self.streak += 1;
        } else {
            self.streak = 0;
        }
        if self.streak >= self.confirm {
            self.begin();
        }
    }

    /// Ends the stream: the push in progress, if any (marked incomplete).
    pub fn finish(&mut self) -> Option<Push> {
        self.current.as_ref()?;
        self.end(false)
    }

    /// Whether a push is in progress.
    #[must_use]
    pub fn in_push(&self) -> bool {
        self.current.is_some()
    }

    /// Pushes handed out so far.
    #[must_use]
    pub fn pushes(&self) -> usize {
        self.pushes
    }

    /// Contacts that began here but that the observer never confirmed (so no push): counted,
    /// not reported as pushes. Zero while fo-sense confirms contact as this module assumes.
    #[must_use]
    pub fn unconfirmed_contacts(&self) -> u64 {
        self.blips
    }

    fn begin(&mut self) {
        let mut observer = self.fresh.clone();
        let start = self.ring.len() - self.streak;
        let start_t_s = self.ring[start].t_s;
        for s in &self.ring {
            observer.push(s);
        }
        let last_contact_t_s = self.ring.back().map_or(start_t_s, |s| s.t_s);
        self.current = Some(Current {
            observer,
            start_t_s,
            last_contact_t_s,
            below_since_t_s: None,
            samples: self.ring.len(),
        });
        self.ring.clear();
        self.streak = 0;
    }

    fn end(&mut self, complete: bool) -> Option<Push> {
        let cur = self.current.take()?;
        let observation = cur.observer.observation();
        if observation.steps.is_empty() && observation.anomalies.contains(&Anomaly::NoContact) {
            self.blips += 1;
            return None;
        }
        self.pushes += 1;
        Some(Push {
            index: self.pushes,
            start_t_s: cur.start_t_s,
            end_t_s: cur.last_contact_t_s,
            samples: cur.samples,
            complete,
            observation,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FtSensor, Rotation, observe};

    const XF: f64 = -0.05;

    fn config() -> SegmentConfig {
        SegmentConfig::for_sense(SenseConfig::for_sensor(
            FtSensor::ideal().with_fence_sensor_x_m(XF),
        ))
    }

    /// A sample at contact location y (m) pressing with fx (N) on a frictionless fence:
    /// f_y = 0, m_z = x_f·f_y − y·f_x (DESIGN.md sensor frame).
    fn at(t: f64, y: f64, fx: f64) -> WrenchSample {
        WrenchSample::planar(t, fx, 0.0, -y * fx)
    }

    /// One push at 1 kHz: unloaded for `idle` samples, contact at −10 mm for 150, a jump of
    /// `jump` (m) for 150 more, unloaded after.
    fn push_at(i0: usize, idle: usize, jump: f64, out: &mut Vec<WrenchSample>) {
        for k in 0..idle + 300 + idle {
            let t = (i0 + k) as f64 / 1000.0;
            out.push(match k {
                k if k < idle => at(t, 0.0, 0.0),
                k if k < idle + 150 => at(t, -0.010, 1.2),
                k if k < idle + 300 => at(t, -0.010 + jump, 1.5),
                _ => at(t, 0.0, 0.0),
            });
        }
    }

    fn run(seg: &mut Segmenter, samples: &[WrenchSample]) -> Vec<Push> {
        samples.iter().filter_map(|s| seg.push(s)).collect()
    }

    #[test]
    fn a_push_gives_the_whole_trace_observation() {
        let mut samples = Vec::new();
        push_at(0, 400, 0.015, &mut samples);
        let c = config();
        let whole = observe(&samples, &c.sense).unwrap();
        let mut seg = Segmenter::new(&c).unwrap();
        let pushes = run(&mut seg, &samples);
        assert_eq!(pushes.len(), 1);
        let p = &pushes[0];
        assert_eq!(p.observation, whole);
        assert_eq!(p.observation.direction, Some(Rotation::Cw));
        assert!(p.complete);
        assert_eq!(p.start_t_s, 0.4);
        assert_eq!(p.end_t_s, 0.699);
        // Pre-roll (20) + the contact (300) + the hold (200 ms at 1 kHz, the last sample
        // 0.2 s after the first unloaded one).
        assert_eq!(p.samples, 20 + 300 + 201);
        assert!(!seg.in_push());
    }

    #[test]
    fn pushes_are_split_and_numbered() {
        let mut samples = Vec::new();
        push_at(0, 300, 0.015, &mut samples);
        push_at(900, 300, -0.015, &mut samples);
        let mut seg = Segmenter::new(&config()).unwrap();
        let pushes = run(&mut seg, &samples);
        let dirs: Vec<_> = pushes.iter().map(|p| p.observation.direction).collect();
        assert_eq!(dirs, vec![Some(Rotation::Cw), Some(Rotation::Ccw)]);
        assert_eq!(pushes[1].index, 2);
        assert_eq!(seg.pushes(), 2);
        assert_eq!(pushes[1].start_t_s, 1.2);
    }

    #[test]
    fn a_short_loss_of_contact_stays_inside_the_push() {
        // 50 ms without contact in the middle of the push (shorter than the hold): one push,
        // and the observer reports the loss.
        let mut samples = Vec::new();
        push_at(0, 300, 0.015, &mut samples);
        for s in &mut samples[300 + 200..300 + 250] {
            s.force_n.x = 0.0;
            s.torque_nm.z = 0.0;
        }
        let mut seg = Segmenter::new(&config()).unwrap();
        let pushes = run(&mut seg, &samples);
        assert_eq!(pushes.len(), 1);
        assert!(
            pushes[0]
                .observation
                .anomalies
                .iter()
                .any(|a| matches!(a, Anomaly::ContactLost { .. })),
            "{:?}",
            pushes[0].observation.anomalies
        );
    }

    #[test]
    fn the_push_in_progress_is_handed_out_at_the_end() {
        let mut samples = Vec::new();
        push_at(0, 300, 0.015, &mut samples);
        samples.truncate(300 + 250);
        let mut seg = Segmenter::new(&config()).unwrap();
        assert!(run(&mut seg, &samples).is_empty());
        assert!(seg.in_push());
        let p = seg.finish().unwrap();
        assert!(!p.complete);
        assert_eq!(p.observation.direction, Some(Rotation::Cw));
        assert!(seg.finish().is_none());
    }

    #[test]
    fn a_noise_spike_is_no_push() {
        let c = config();
        let on = c.sense.contact_on_n();
        let mut seg = Segmenter::new(&c).unwrap();
        for i in 0..1000 {
            // Single samples over the threshold, shorter than the confirmation window.
            let fx = if i % 50 == 0 { 10.0 * on } else { 0.0 };
            assert!(seg.push(&at(i as f64 * 1e-3, 0.0, fx)).is_none());
            assert!(!seg.in_push());
        }
        assert!(seg.finish().is_none());
        assert_eq!(seg.unconfirmed_contacts(), 0);
    }

    #[test]
    fn lost_samples_leave_a_time_gap_the_observer_reports() {
        let mut samples = Vec::new();
        push_at(0, 300, 0.015, &mut samples);
        // 30 ms of samples lost while in contact, before the landing.
        samples.drain(300 + 60..300 + 90);
        let mut seg = Segmenter::new(&config()).unwrap();
        let pushes = run(&mut seg, &samples);
        assert_eq!(pushes.len(), 1);
        assert_eq!(pushes[0].observation.direction, Some(Rotation::Cw));
        assert!(
            pushes[0]
                .observation
                .anomalies
                .iter()
                .any(|a| matches!(a, Anomaly::TimeGap { .. }))
        );
    }

    #[test]
    fn a_pause_in_the_stream_ends_the_push_in_contact() {
        // A recording holds only the pushes: each ends pressing on the fence, the next begins
        // 1 s later. Each is one push, observed as the trace of that push alone.
        let mut first = Vec::new();
        push_at(0, 100, 0.015, &mut first);
        first.truncate(100 + 300);
        let mut second = Vec::new();
        push_at(1400, 100, -0.015, &mut second);
        second.truncate(100 + 300);
        let c = config();
        let mut seg = Segmenter::new(&c).unwrap();
        let mut pushes = run(&mut seg, &first);
        pushes.extend(run(&mut seg, &second));
        pushes.extend(seg.finish());
        assert_eq!(pushes.len(), 2);
        assert!(pushes[0].complete && !pushes[1].complete);
        assert_eq!(pushes[0].end_t_s, 0.399);
        assert_eq!(pushes[1].start_t_s, 1.5);
        for (p, alone) in pushes.iter().zip([&first, &second]) {
            assert_eq!(p.observation, observe(alone, &c.sense).unwrap());
            assert!(p.observation.anomalies.is_empty(), "{:?}", p.observation);
        }
    }

    #[test]
    fn bad_fields_are_named() {
        for (c, field) in [
            (
                SegmentConfig {
                    hold_s: 0.0,
                    ..config()
                },
                "hold_s",
            ),
            (
                SegmentConfig {
                    pre_roll_s: f64::NAN,
                    ..config()
                },
                "pre_roll_s",
            ),
            (
                SegmentConfig {
                    pre_roll_s: 1e9,
                    ..config()
                },
                "pre_roll_s",
            ),
        ] {
            let err = Segmenter::new(&c).unwrap_err().to_string();
            assert!(err.contains(field), "{err}");
        }
        let mut bad = config();
        bad.sense.sensor.sample_rate_hz = 0.0;
        assert!(Segmenter::new(&bad).is_err());
    }
}
