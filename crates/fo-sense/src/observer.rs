//! The streaming push observer: wrench samples in, one [`Observation`] out, with O(1) work and
//! no allocation per sample (steps and event anomalies go into buffers reserved up front).

use crate::contact::location_variance_m2;
use crate::detector::{DetectedStep, StepDetector};
use crate::{Anomaly, Observation, Rotation, SenseConfig, SenseError, Step, WrenchSample};

/// Largest magnitude of a wrench component accepted (N, N·m): no conveyor-cell F/T sensor
/// measures a meganewton, and the running sums stay far from overflow.
pub const WRENCH_LIMIT: f64 = 1e6;

/// Contact needs f_x at least this many standard deviations of the force noise, so that
/// noise alone never makes one.
pub const CONTACT_NOISE_SIGMA: f64 = 5.0;

/// A landing whose jump is less than this many contact-location uncertainties is reported as
/// [`Anomaly::LowConfidence`]: the paper's rule 1 (§7.1.4) asks an edge ten times the contact
/// uncertainty, and the jump to the centre of pressure is about half the edge.
pub const LOW_CONFIDENCE_FACTOR: f64 = 5.0;

/// A rebound may step back up to this many times the landing's jump: after a rigid impact the
/// part can rock all the way back onto its last vertex, and the two measurements differ by
/// their noise and slip.
pub const REBOUND_FACTOR: f64 = 1.25;

/// The time stamps' own rate may differ from the configured sample rate by this fraction
/// before [`Anomaly::RateMismatch`] is reported: more is a wrong rate (every window and
/// threshold of the detector is counted in samples at that rate), not jitter.
pub const RATE_TOLERANCE: f64 = 0.05;

/// Time steps needed before the time stamps' rate is compared with the configured one.
const MIN_STEPS_FOR_RATE: usize = 8;

/// Running count of one kind of skipped sample.
#[derive(Debug, Clone, Copy, Default)]
struct Skipped {
    count: usize,
    first_index: usize,
    first_t_s: f64,
}

impl Skipped {
    fn note(&mut self, index: usize, t_s: f64) {
        if self.count == 0 {
            self.first_index = index;
            self.first_t_s = t_s;
        }
        self.count += 1;
    }
}

/// Observes one push, one sample at a time (a cell controller runs it at the sensor's rate).
///
/// ```
/// use fo_sense::{Rotation, PushObserver, SenseConfig, WrenchSample};
///
/// let config = SenseConfig::default(); // fence at x = −50 mm, 1 kHz
/// let mut observer = PushObserver::new(&config)?;
/// for i in 0..300 {
///     // Contact at y = −10 mm, then the edge lands and the contact jumps to y = +5 mm.
///     let (y, fx) = if i < 150 { (-0.010, 1.2) } else { (0.005, 1.5) };
///     observer.push(&WrenchSample::planar(i as f64 / 1000.0, fx, 0.0, -y * fx));
/// }
/// let obs = observer.observation();
/// assert_eq!(obs.direction, Some(Rotation::Cw));
/// assert!(obs.force_before_step_n.is_some_and(|f| (f - 1.2).abs() < 1e-9));
/// assert!(obs.force_after_n.is_some_and(|f| (f - 1.5).abs() < 1e-9));
/// # Ok::<(), fo_sense::SenseError>(())
/// ```
#[derive(Debug, Clone)]
pub struct PushObserver {
    fence_x_m: f64,
    force_noise_n: f64,
    torque_noise_nm: f64,
    contact_on_n: f64,
    contact_off_n: f64,
    max_gap_s: f64,
    settle: usize,
    max_steps: usize,
    max_anomalies: usize,
    detector: StepDetector,

    index: usize,
    last_t_s: Option<f64>,
    in_contact: bool,
    had_contact: bool,
    /// Samples in a row at or above the contact force while not in contact.
    on_streak: usize,
    /// Time of the first of them (s).
    streak_start_t_s: f64,
    /// Samples in a row that confirm a contact (the smoothing window).
    confirm: usize,
    /// The samples of the streak so far (reserved up front).
    streak: Vec<WrenchSample>,
    /// Samples in the current contact run.
    run_samples: usize,
    /// Whether a loss of contact now is one in the middle of the push: contact had lasted
    /// the settle time at least once before.
    loss_counts: bool,
    last_contact_t_s: f64,

    steps: Vec<Step>,
    dropped_steps: usize,
    cw_steps: usize,
    ccw_steps: usize,
    last_force_before_n: Option<f64>,
    /// The time span of the window `last_force_before_n` was averaged over (s).
    last_force_window_s: Option<[f64; 2]>,
    rebound_s: f64,
    confident_jump_m: f64,
    smallest_jump_m: Option<f64>,
    /// The latest landing step (not a rebound) and whether the part has rebounded from it.
    landing: Option<(DetectedStep, bool)>,
    /// Time of the latest step (s).
    last_step_t_s: f64,
    /// The landing's jump: its step and those in its direction just before it (m).
    landing_jump_m: f64,
    /// The contact's way back since the landing: rebounds less falls back (m).
    rebound_m: f64,
    /// The way the contact jumped right at contact start, if it did.
    early_direction: Option<Rotation>,
    /// That jump (m).
    early_jump_m: f64,
    /// Whether the smoothing window is held at its fewest samples (its time is under
    /// [`MIN_WINDOW_SAMPLES`](crate::detector::MIN_WINDOW_SAMPLES) samples at this rate).
    few_samples_per_window: bool,

    /// Contact samples still to skip before the steady force is averaged.
    steady_wait: usize,
    steady_sum_n: f64,
    steady_count: usize,

    events: Vec<Anomaly>,
    dropped_events: usize,
    non_finite: Skipped,
    out_of_range: Skipped,
    backwards: Skipped,
    /// Samples with the time of the sample before (kept).
    repeated_times: Skipped,
    /// Samples taken (not skipped).
    accepted: usize,
    sample_rate_hz: f64,
    /// Positive time steps no longer than `max_gap_s`: their sum (s) and count; and of all.
    step_sum_s: f64,
    step_count: usize,
    any_step_sum_s: f64,
    any_step_count: usize,
}

impl PushObserver {
    /// An observer for one push with this configuration (checked here).
    pub fn new(config: &SenseConfig) -> Result<Self, SenseError> {
        let derived = config.derive()?;
        Ok(Self {
            fence_x_m: config.sensor.fence_sensor_x_m,
            force_noise_n: config.sensor.force_sigma_n(),
            torque_noise_nm: config.sensor.torque_sigma_nm(),
            contact_on_n: config.contact_on_n(),
            contact_off_n: 0.5 * config.contact_on_n(),
            max_gap_s: config.max_gap_s.max(5.0 / config.sensor.sample_rate_hz),
            settle: derived.landing,
            max_steps: config.max_steps,
            max_anomalies: config.max_anomalies,
            detector: StepDetector::new(config)?,
            index: 0,
            last_t_s: None,
            in_contact: false,
            had_contact: false,
            on_streak: 0,
            streak_start_t_s: 0.0,
            confirm: derived.smoothing,
            streak: Vec::with_capacity(derived.smoothing),
            run_samples: 0,
            loss_counts: false,
            last_contact_t_s: 0.0,
            steps: Vec::with_capacity(config.max_steps),
            dropped_steps: 0,
            cw_steps: 0,
            ccw_steps: 0,
            last_force_before_n: None,
            last_force_window_s: None,
            rebound_s: config.rebound_s,
            confident_jump_m: config.confident_jump_m,
            smallest_jump_m: config.smallest_jump_m,
            landing: None,
            last_step_t_s: f64::NEG_INFINITY,
            landing_jump_m: 0.0,
            rebound_m: 0.0,
            early_direction: None,
            early_jump_m: 0.0,
            few_samples_per_window: config.smoothing_s * config.sensor.sample_rate_hz
                < crate::detector::MIN_WINDOW_SAMPLES as f64,
            steady_wait: 0,
            steady_sum_n: 0.0,
            steady_count: 0,
            events: Vec::with_capacity(config.max_anomalies),
            dropped_events: 0,
            non_finite: Skipped::default(),
            out_of_range: Skipped::default(),
            backwards: Skipped::default(),
            repeated_times: Skipped::default(),
            accepted: 0,
            sample_rate_hz: config.sensor.sample_rate_hz,
            step_sum_s: 0.0,
            step_count: 0,
            any_step_sum_s: 0.0,
            any_step_count: 0,
        })
    }

    fn event(&mut self, anomaly: Anomaly) {
        if self.events.len() < self.max_anomalies {
            self.events.push(anomaly);
        } else {
            self.dropped_events += 1;
        }
    }

    /// Whether step `s` belongs to the landing before it: within `rebound_s` of the previous
    /// step and at most [`REBOUND_FACTOR`] times the landing's jump (the steps in its direction
    /// in a row), either against it (a rebound: the part rocked back onto its last vertex) or,
    /// after a rebound, with it again (it fell back flat).
    fn grouped_with_landing(&self, s: &DetectedStep) -> Option<bool> {
        let (landing, rebounded) = self.landing?;
        // The last move of the step before's transient (it came no farther): the way back,
        // or on again, the step before went.
        if s.settles_previous {
            return Some(s.direction != landing.direction);
        }
        if s.t_s - self.last_step_t_s > self.rebound_s {
            return None;
        }
        let limit = REBOUND_FACTOR * self.landing_jump_m.abs();
        if s.direction != landing.direction {
            // Back, in one step or several: in all no more than the landing came.
            ((self.rebound_m + s.jump_m).abs() <= limit).then_some(true)
        } else {
            // On again after a rebound: the part falls back flat, in one step or several,
            // each no more than the way back still to go. A step on without one is the next
            // landing.
            let back = self.way_back_m(landing.direction);
            (rebounded && back > 0.0 && s.jump_m.abs() <= REBOUND_FACTOR * back).then_some(false)
        }
    }

    /// How far the contact is back towards where the landing came from (m, > 0 while the
    /// part is rocked back): the rebounds less the falls back.
    fn way_back_m(&self, landing: Rotation) -> f64 {
        match landing {
            Rotation::Cw => -self.rebound_m,
            Rotation::Ccw => self.rebound_m,
        }
    }

    fn record(&mut self, s: DetectedStep) {
        if self.steps.len() == self.max_steps {
            // Bounded: only on a step, and max_steps is small.
            self.steps.remove(0);
            self.dropped_steps += 1;
        }
        self.steps.push(Step {
            t_s: s.t_s,
            jump_m: s.jump_m,
            direction: s.direction,
        });
        match self.grouped_with_landing(&s) {
            Some(true) => {
                self.event(Anomaly::Rebound {
                    t_s: s.t_s,
                    jump_m: s.jump_m,
                });
                self.rebound_m += s.jump_m;
                if let Some((_, rebounded)) = &mut self.landing {
                    *rebounded = true;
                }
            }
            Some(false) => {
                self.rebound_m += s.jump_m;
                // Still rocked back (fallen only part of the way): a further step on is a
                // fall back too.
                let still_back = self
                    .landing
                    .is_some_and(|(l, _)| self.way_back_m(l.direction) > 0.0);
                if let Some((_, rebounded)) = &mut self.landing {
                    *rebounded = still_back;
                }
            }
            None => {
                match s.direction {
                    Rotation::Cw => self.cw_steps += 1,
                    Rotation::Ccw => self.ccw_steps += 1,
                }
                // Steps on in the same direction in quick succession (unstable edges, then
                // the stable one) add up to the landing a rebound is measured against.
                let continues = self.landing.is_some_and(|(l, rebounded)| {
                    !rebounded
                        && l.direction == s.direction
                        && s.t_s - self.last_step_t_s <= self.rebound_s
                });
                self.landing_jump_m = if continues {
                    self.landing_jump_m + s.jump_m
                } else {
                    s.jump_m
                };
                self.last_force_before_n = s.force_before_n;
                self.last_force_window_s = s.force_window_s;
                self.landing = Some((s, false));
                self.rebound_m = 0.0;
            }
        }
        self.last_step_t_s = s.t_s;
        // The steady force is the one after the final step: start again once the detector's
        // settle time is over.
        self.steady_sum_n = 0.0;
        self.steady_count = 0;
        self.steady_wait = 0;
    }

    /// Takes the next sample of the push.
    #[inline]
    pub fn push(&mut self, sample: &WrenchSample) {
        let index = self.index;
        self.index += 1;
        if !sample.is_finite() {
            self.non_finite.note(index, sample.t_s);
            return;
        }
        if sample.force_n.amax() > WRENCH_LIMIT || sample.torque_nm.amax() > WRENCH_LIMIT {
            self.out_of_range.note(index, sample.t_s);
            return;
        }
        let t = sample.t_s;
        if let Some(prev) = self.last_t_s {
            if t < prev {
                self.backwards.note(index, t);
                return;
            }
            let dt = t - prev;
            if dt == 0.0 {
                self.repeated_times.note(index, t);
            } else {
                self.any_step_sum_s += dt;
                self.any_step_count += 1;
            }
            if dt > self.max_gap_s {
                self.event(Anomaly::TimeGap { t_s: t, gap_s: dt });
            } else if dt > 0.0 {
                self.step_sum_s += dt;
                self.step_count += 1;
            }
        }
        self.last_t_s = Some(t);
        self.accepted += 1;
        let fx = sample.force_n.x;
        if self.in_contact {
            if fx < self.contact_off_n {
                self.in_contact = false;
                // A bounce at the first impact, shorter than the settle time, is no loss in
                // the middle of the push.
                self.loss_counts = self.loss_counts || self.run_samples >= self.settle;
                if let Some(s) = self.detector.break_contact() {
                    self.record(s);
                }
                return;
            }
        } else {
            if fx < self.contact_on_n {
                self.on_streak = 0;
                self.streak.clear();
                return;
            }
            if self.on_streak == 0 {
                self.streak_start_t_s = t;
            }
            self.on_streak += 1;
            if self.on_streak < self.confirm {
                // Held until the contact is confirmed: the contact run starts where the
                // contact did (a part that lands as it meets the fence lands in these).
                self.streak.push(*sample);
                return;
            }
            self.on_streak = 0;
            if self.loss_counts {
                let lost = self.last_contact_t_s;
                self.event(Anomaly::ContactLost {
                    t_s: lost,
                    duration_s: self.streak_start_t_s - lost,
                });
            }
            self.in_contact = true;
            self.had_contact = true;
            self.run_samples = 0;
            self.steady_wait = self.settle;
            let held = std::mem::take(&mut self.streak);
            for s in &held {
                self.contact_sample(s);
            }
            self.streak = held;
            self.streak.clear();
        }
        self.contact_sample(sample);
    }

    /// One sample of a confirmed contact run.
    #[inline]
    fn contact_sample(&mut self, sample: &WrenchSample) {
        let (t, fx) = (sample.t_s, sample.force_n.x);
        self.last_contact_t_s = t;
        self.run_samples += 1;
        // Paper eq. 6 form: y = (x_f·f_y − m_z)/f_x, with f_x ≥ contact_force_n / 2 > 0.
        let y = (self.fence_x_m * sample.force_n.y - sample.torque_nm.z) / fx;
        let var = location_variance_m2(
            y,
            fx,
            self.fence_x_m,
            self.force_noise_n,
            self.torque_noise_nm,
        );
        if let Some(s) = self.detector.push(t, y, fx, var) {
            self.record(s);
        }
        if let Some(e) = self.detector.take_early_jump()
            // A step seen near contact start the same way is this jump, measured.
            && !self.landing.is_some_and(|(l, _)| {
                l.near_contact_start && Rotation::from_jump(e.jump_m) == Some(l.direction)
            })
        {
            self.early_direction = Rotation::from_jump(e.jump_m);
            self.early_jump_m = e.jump_m;
            self.event(Anomaly::JumpAtContactStart {
                t_s: e.t_s,
                jump_m: e.jump_m,
            });
            // No step: the part landed as it met the fence, within a fraction of a degree of
            // its stable angle (or the rate is too low for the belt), and what it pressed with
            // before cannot be measured; the reading is that of a flat push, and the jump is
            // said. A step back measured from these samples is its rebound.
        }
        if self.detector.is_busy() {
            return;
        }
        if self.steady_wait > 0 {
            self.steady_wait -= 1;
        } else {
            self.steady_sum_n += fx;
            self.steady_count += 1;
        }
    }

    /// Samples taken so far (skipped ones included).
    #[must_use]
    pub fn sample_count(&self) -> usize {
        self.index
    }

    /// The observation of the push so far; call it at the end of the push.
    #[must_use]
    pub fn observation(&self) -> Observation {
        self.observation_and_window().0
    }

    /// The time span of the samples the observation's `force_before_step_n` was averaged over:
    /// the first and the last sample's time (s), or `None` when the observation has no force
    /// before the step. The window ends a guard time before the landing began (paper §8.4),
    /// so a figure of the push can show where the force was read.
    #[must_use]
    pub fn force_before_window_s(&self) -> Option<[f64; 2]> {
        self.observation_and_window().1
    }

    /// The observation and the span of its force window.
    fn observation_and_window(&self) -> (Observation, Option<[f64; 2]>) {
        // A step still in progress counts as if it had ended now.
        let pending = self.detector.pending();
        let mut this = std::borrow::Cow::Borrowed(self);
        if let Some(p) = pending {
            this.to_mut().record(p);
        }
        let this = this.as_ref();
        let steps = this.steps.clone();
        let (mut cw, mut ccw, dropped) = (this.cw_steps, this.ccw_steps, this.dropped_steps);
        let mut force_before = this.last_force_before_n;
        let mut force_window = this.last_force_window_s;
        // A jump at contact start, then a step back measured from those samples, no larger: the
        // part landed as it met the fence and rocked back (or overshot and settled); the step
        // is a rebound of that landing, and the push reads as one that landed at contact.
        let mut anomalies = this.events.clone();
        let mut landing = this.landing;
        if let (Some(e), Some((l, _))) = (this.early_direction, this.landing)
            && e != l.direction
            && l.near_contact_start
            && cw + ccw == 1
        {
            match l.direction {
                Rotation::Cw => cw -= 1,
                Rotation::Ccw => ccw -= 1,
            }
            force_before = None;
            force_window = None;
            landing = None;
            // Every step is then of that landing's transient: the landing's own, and those
            // grouped with it (its rock-back, fall back, settling).
            for s in &this.steps {
                if !anomalies
                    .iter()
                    .any(|a| matches!(a, Anomaly::Rebound { t_s, .. } if *t_s == s.t_s))
                {
                    anomalies.push(Anomaly::Rebound {
                        t_s: s.t_s,
                        jump_m: s.jump_m,
                    });
                }
            }
        }

        if self.non_finite.count > 0 {
            anomalies.push(Anomaly::NonFiniteSamples {
                count: self.non_finite.count,
                first_index: self.non_finite.first_index,
            });
        }
        if self.out_of_range.count > 0 {
            anomalies.push(Anomaly::OutOfRangeSamples {
                count: self.out_of_range.count,
                first_index: self.out_of_range.first_index,
            });
        }
        if self.backwards.count > 0 {
            anomalies.push(Anomaly::TimeWentBackwards {
                count: self.backwards.count,
                first_index: self.backwards.first_index,
                t_s: self.backwards.first_t_s,
            });
        }
        if self.repeated_times.count > 0 {
            anomalies.push(Anomaly::RepeatedTimes {
                count: self.repeated_times.count,
                t_s: self.repeated_times.first_t_s,
            });
        }
        // The time stamps' rate, from the steps between gaps (or from all, if every step is
        // a gap at the configured rate).
        let (sum, count) = if self.step_count >= MIN_STEPS_FOR_RATE {
            (self.step_sum_s, self.step_count)
        } else {
            (self.any_step_sum_s, self.any_step_count)
        };
        if count >= MIN_STEPS_FOR_RATE && sum > 0.0 {
            let timestamps_hz = count as f64 / sum;
            if (timestamps_hz / self.sample_rate_hz - 1.0).abs() > RATE_TOLERANCE {
                anomalies.push(Anomaly::RateMismatch {
                    configured_hz: self.sample_rate_hz,
                    timestamps_hz,
                });
            }
        }
        // A contact the stream ended before it could be confirmed, or a stream shorter than
        // a confirmation: too short to say there was none.
        if !self.had_contact && (self.on_streak > 0 || self.accepted < self.confirm) {
            anomalies.push(Anomaly::TooShort {
                samples: self.accepted,
                needed: self.confirm,
            });
        } else if !self.had_contact {
            anomalies.push(Anomaly::NoContact);
        }
        // A jump at contact start larger than the landing and the other way: which of the two
        // was the landing the stream cannot tell (the later step may be the part settling
        // after it landed as it met the fence). Both ways, then.
        if let (Some(e), Some((l, _))) = (this.early_direction, landing)
            && e != l.direction
            && this.early_jump_m.abs() > this.landing_jump_m.abs()
        {
            match e {
                Rotation::Cw => cw += 1,
                Rotation::Ccw => ccw += 1,
            }
        }
        if cw > 0 && ccw > 0 {
            anomalies.push(Anomaly::StepsInBothDirections { cw, ccw });
        }
        if let Some(p) = pending {
            anomalies.push(Anomaly::EndedDuringStep { t_s: p.t_s });
        }
        // Several steps in one whose last plateau was too short to read the force on.
        let merged = landing.filter(|(l, _)| l.parts > 1 && l.force_before_n.is_none());
        if let Some((l, _)) = landing
            && let Some(stray_n) = l.unsteady_force_n
            && force_before.is_none()
        {
            anomalies.push(Anomaly::UnsteadyForce {
                t_s: l.t_s,
                stray_n,
            });
        } else if let Some((l, _)) = merged {
            anomalies.push(Anomaly::MergedSteps {
                t_s: l.t_s,
                parts: l.parts,
            });
        } else if let Some((l, _)) = landing
            && force_before.is_none()
        {
            anomalies.push(Anomaly::NoForceBeforeStep { t_s: l.t_s });
        }
        match landing {
            Some((landing, _))
                if landing.jump_m.abs() < LOW_CONFIDENCE_FACTOR * landing.location_sigma_m =>
            {
                anomalies.push(Anomaly::LowConfidence {
                    t_s: landing.t_s,
                    jump_m: Some(landing.jump_m),
                    threshold_m: LOW_CONFIDENCE_FACTOR * landing.location_sigma_m,
                });
            }
            l if self.had_contact
                && self.detector.noise_threshold_m() > {
                    // No step: a jump this small could have been missed. After a step no larger
                    // than four times the smallest landing to expect (it may have been an
                    // unstable edge's, of that size), or after any step at a low rate (an
                    // unstable edge's step can be the larger): a landing after it could have
                    // been.
                    match (l, self.smallest_jump_m) {
                        (None, Some(j)) => self.confident_jump_m.min(j),
                        (None, None) => self.confident_jump_m,
                        // At a rate where the smoothing window is held at its fewest samples
                        // (a landing's jump is then read on few samples), after any step.
                        (Some((s, _)), Some(j))
                            if s.jump_m.abs() < 4.0 * j || self.few_samples_per_window =>
                        {
                            j
                        }
                        (Some(_), _) => f64::INFINITY,
                    }
                } =>
            {
                anomalies.push(Anomaly::LowConfidence {
                    t_s: self.last_contact_t_s,
                    jump_m: None,
                    threshold_m: self.detector.noise_threshold_m(),
                });
            }
            _ => {}
        }
        // No step at all, and a jump at contact start too small to tell from slip there: a
        // landing as the part met the fence may hide in it.
        if let Some(e) = self.detector.weak_early_jump()
            && landing.is_none()
            && this.steps.is_empty()
            && this.early_direction.is_none()
            && !anomalies
                .iter()
                .any(|a| matches!(a, Anomaly::LowConfidence { .. }))
        {
            anomalies.push(Anomaly::LowConfidence {
                t_s: e.t_s,
                jump_m: None,
                threshold_m: self.detector.early_jump_floor_m(),
            });
        }
        if dropped > 0 {
            anomalies.push(Anomaly::TooManySteps { dropped });
        }
        if this.dropped_events > 0 {
            anomalies.push(Anomaly::TooManyAnomalies {
                dropped: this.dropped_events,
            });
        }

        let direction = match (cw, ccw) {
            (0, 0) => None,
            (_, 0) => Some(Rotation::Cw),
            (0, _) => Some(Rotation::Ccw),
            _ => None,
        };
        let force_after = (pending.is_none() && self.steady_count > 0)
            .then(|| self.steady_sum_n / self.steady_count as f64);
        let observation = Observation {
            direction,
            force_before_step_n: force_before,
            force_after_n: force_after,
            steps,
            anomalies,
        };
        (observation, force_window.filter(|_| force_before.is_some()))
    }
}

/// Observes a whole push at once: the same as feeding the samples one by one to a
/// [`PushObserver`] and asking for its observation.
pub fn observe(samples: &[WrenchSample], config: &SenseConfig) -> Result<Observation, SenseError> {
    let mut observer = PushObserver::new(config)?;
    for s in samples {
        observer.push(s);
    }
    Ok(observer.observation())
}
