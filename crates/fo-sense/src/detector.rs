//! Streaming step detector on the contact location (paper §7.1.2–7.1.3): the [−1, 0, 1]
//! gradient kernel at the scale of a smoothing window given in time, the slow slip of the
//! contact along the fence taken off, a threshold from the noise of the stream itself, and
//! hysteresis so that one landing gives one step.
//!
//! For contact locations `y[i]` the detector computes, at the centre sample `c`,
//!
//! ```text
//! g[c] = mean(y[c+1 ..= c+w]) − mean(y[c−w ..= c−1]),
//! ```
//!
//! the paper's kernel k̂ = [−1, 0, 1] applied to y smoothed by a w-sample box and dilated by w:
//! a step of height J gives a peak g = J whatever w is, and a landing that takes up to w
//! samples still gives most of J. w is the smoothing time at the sample rate, at least
//! [`MIN_WINDOW_SAMPLES`], so the detector sees the same landing at 100 Hz and at 10 kHz; it
//! grows (up to `long_smoothing_s`) only as far as the stream's noise needs.
//!
//! The contact slips along the fence while the part turns (§7.1.3): a ramp of slope b per
//! sample adds (w + 1)·b to g. b is estimated from two windows *before* g's own (so that a slow
//! landing, spread over w samples, is not taken for slip) and taken off where it points the
//! same way as g; right after a step, while those windows do not fit, b from before that step.
//!
//! The threshold is `threshold_sigma` standard deviations of g's noise, never less than
//! `min_jump_m`. The noise is measured on the stream: the median absolute deviation of g over
//! blocks of independent (decimated) samples, the largest of the last blocks (robust to the
//! steps themselves and to slow drift), relative to the noise eq. 6 predicts from the
//! configured sensor, so that a weak push (small f_x) still raises the threshold by itself.
//! Until two blocks are in, the configured sensor's noise alone sets it; with
//! [`NoiseModel::Sensor`] the stream can only raise it.
//!
//! When a step ends, its jump is measured level to level (after-window now, before-window at
//! the onset), the landing's start is found from its quarter and three-quarter points, and
//! the force before it is averaged over the window that ends a guard before that start (or,
//! when the step holds several moves with a plateau between, before the last of them). The
//! first samples of each contact run, too early for the windows, are checked once for a jump
//! from where the part arrived to where the contact settled.
//!
//! All sums are running prefix sums in a fixed ring buffer: O(1) work per sample (a bounded
//! scan when a step ends) and no allocation.

use crate::config::{Derived, NoiseModel};
use crate::{Rotation, SenseConfig, SenseError};

/// Fewest samples in a smoothing, slip or noise window, whatever the rate: the mean of fewer
/// is too noisy to tell a step from a sample's noise.
pub const MIN_WINDOW_SAMPLES: usize = 3;

/// Decimated gradient values per noise block.
const NOISE_BLOCK: usize = 16;
/// Noise blocks kept; their median is the estimate.
const NOISE_BLOCKS: usize = 5;
/// Blocks needed before the stream's own noise is used.
const NOISE_BLOCKS_NEEDED: usize = 2;
/// Standard deviation of a normal distribution over its median absolute deviation.
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// One step found by the detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectedStep {
    /// Time of the centre sample at the gradient's peak (s).
    pub t_s: f64,
    /// Signed change of the contact location (m): the gradient at its peak; > 0 towards +y.
    pub jump_m: f64,
    /// CW for a jump towards +y, CCW towards −y.
    pub direction: Rotation,
    /// Mean f_x over the force window that ends the guard time before the landing began
    /// (paper §8.4: before the landing transient), or `None` when the contact began too
    /// shortly before it to have one sample there (N).
    pub force_before_n: Option<f64>,
    /// Times of the first and the last sample of that force window (s), `None` with
    /// `force_before_n`.
    pub force_window_s: Option<[f64; 2]>,
    /// Time the contact location began to move: the first of the samples joined to the peak
    /// (across single samples) that are a quarter of the jump or more from the level before
    /// (s).
    pub onset_t_s: f64,
    /// The jump threshold the step crossed (m): `min_jump_m` or the noise-limited one.
    pub threshold_m: f64,
    /// Whether the slip windows of its onset reached into the first 3w samples of the contact
    /// run (the early-jump check's), so that what happened there may have shaped it.
    pub near_contact_start: bool,
    /// Sub-steps seen in its samples (1 for one clean step): more when an unstable edge's step
    /// and the landing came closer together than the windows can tell apart; the force before
    /// is then read on the samples before the last of them.
    pub parts: usize,
    /// The contact-location uncertainty of one sample at the onset (m): eq. 6 for the
    /// configured sensor, scaled by the stream's own noise once measured (for rule 1, §7.1.4).
    pub location_sigma_m: f64,
    /// Whether this step only settles the step before it: the same way, beginning within
    /// `landing_s` of that step's end, and ending at a level short of the farthest level (a
    /// mean over the smoothing window) the contact reached since that step began. A landing
    /// with a rigid impact hits the edge's far vertex and rocks back onto the centre of
    /// pressure; the transient's last move is no new landing. Every further edge of a real
    /// sequence (an unstable edge's step, then the stable one's) takes the contact past where
    /// it has been (§7.1.3).
    pub settles_previous: bool,
    /// How far an f_x sample before the landing strayed from the others' median (N), when more
    /// than [`UNSTEADY_FORCE_FRACTION`] of the force and [`UNSTEADY_FORCE_SIGMA`] standard
    /// deviations of its noise (checked where the sample period exceeds the guard time): the
    /// force was not steady there, and `force_before_n` is `None`.
    pub unsteady_force_n: Option<f64>,
}

/// The step before the current one, for [`DetectedStep::settles_previous`].
#[derive(Debug, Clone, Copy)]
struct Previous {
    positive: bool,
    /// Run index where it began and the number of samples in the run when it ended.
    onset_c: usize,
    end_n: usize,
}

/// The gradient with the slip's share taken off: a slip in the gradient's direction reduces it
/// (never past zero); a slip against it is ignored. The correction can only hide a ramp, never
/// make a step — a step inside the slip windows (one too early after contact to be detected)
/// must not turn into a false step the other way.
#[inline]
fn take_off_slip(g_m: f64, slip_share_m: f64) -> f64 {
    if g_m > 0.0 {
        g_m - slip_share_m.clamp(0.0, g_m)
    } else {
        g_m - slip_share_m.clamp(g_m, 0.0)
    }
}

/// A sample before a landing is free of it when its contact location is within this
/// fraction of the jump of the line through the two samples before it (see
/// [`StepDetector`]'s force window).
pub const UNTOUCHED_JUMP_FRACTION: f64 = 0.02;

/// … and its f_x within this fraction of that line.
pub const UNTOUCHED_FORCE_FRACTION: f64 = 0.005;

/// At a rate whose sample period is longer than the guard time, the force before a landing
/// is unsteady when one of its last samples strays from their median by more than this
/// fraction of the force … (a force chattering between a contact solver's or a sensor's
/// steps shows up to about ±4 % at 200 Hz; a contact dropout within one sample, 20 %)
pub const UNSTEADY_FORCE_FRACTION: f64 = 0.12;

/// Fewest samples of the line the force before a landing is carried along at a low rate
/// (twice the force window's where that is more): fewer let a force that chatters from sample
/// to sample tilt it.
const FORCE_FIT_SAMPLES: usize = 5;

/// A force before a landing chatters when its samples' high-frequency scatter exceeds this
/// fraction of it (plus the sensor's noise): a quarter of the 2 % a reading is held to.
pub const CHATTER_FRACTION: f64 = 0.005;

/// … and when the samples' deviations from their line alternate: their lag-1 autocorrelation
/// is below minus this (a chatter repeating every two samples has −1, every three −0.5).
pub const CHATTER_CORRELATION: f64 = 0.3;

/// A chattering force is read off the line through the samples of this long before the
/// landing (s), where they follow a line: its samples average the chatter out.
pub const CHATTER_FIT_S: f64 = 0.15;

/// A chattering force is unsteady when the standard error of its reading exceeds this
/// fraction of it (plus the sensor's noise): 2.5 standard errors within the 2 % a reading is
/// held to.
pub const CHATTER_ERROR_FRACTION: f64 = 0.008;

/// … or when the samples stray from that line by more than this multiple of their
/// high-frequency scatter (a trend that bends within the fit; chatter alone strays by at most
/// its scatter).
pub const CHATTER_BEND: f64 = 1.5;

/// The force before a landing as read at a low rate ([`StepDetector::force_before`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct ForceRead {
    /// The force (N).
    force_n: f64,
    /// How far the last samples (eight at most) stray from their median (N).
    stray_n: f64,
    /// The reading's standard error where the force chatters (N; 0 elsewhere).
    error_n: f64,
}

/// A least-squares line through samples by index.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Line {
    /// Mean value (N), at the samples' centre.
    mean_n: f64,
    /// Change per sample (N).
    slope_n: f64,
    /// Σ (i − centre)² over the samples.
    sxx: f64,
}

/// Samples, at most, whose spread tells an unsteady force.
const UNSTEADY_SAMPLES: usize = 8;

/// … plus this many standard deviations of the force noise.
pub const UNSTEADY_FORCE_SIGMA: f64 = 5.0;

/// An early jump must exceed this multiple of `min_jump_m` (fast slip right after contact is
/// only partly taken off there).
pub const EARLY_JUMP_FLOOR: f64 = 3.0;

/// A jump right at the start of a contact run (see [`StepDetector::take_early_jump`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarlyJump {
    /// Time of the w-th sample of the run, or of its first when the jump is measured from it
    /// (s).
    pub t_s: f64,
    /// Mean contact location over samples 2w+1..=3w minus the mean over the first w, less
    /// the slip; or, when that is too small, minus the first sample (the jump came within the
    /// first window, or a transient followed it) (m).
    pub jump_m: f64,
}

/// One sample of the run and the exclusive prefix sums before it.
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    t_s: f64,
    y_m: f64,
    sum_y: f64,
    sum_fx: f64,
    sum_var: f64,
}

/// A step in progress.
#[derive(Debug, Clone, Copy)]
struct Active {
    positive: bool,
    release_m: f64,
    threshold_m: f64,
    /// Slip per sample estimated at the onset, held while the step lasts (m).
    slip_m: f64,
    /// Samples since the onset.
    age: usize,
    peak_m: f64,
    peak_c: usize,
    onset_c: usize,
    /// Mean contact location of the before-window at the onset (m).
    level_m: f64,
    location_sigma_m: f64,
    near_contact_start: bool,
    /// The smoothing window of the step (samples).
    w: usize,
}

/// The stream's own noise: robust spread of the decimated gradient, per block.
#[derive(Debug, Clone)]
struct NoiseEstimate {
    block: [f64; NOISE_BLOCK],
    filled: usize,
    spreads: [f64; NOISE_BLOCKS],
    blocks: usize,
    /// The estimate, updated as each block completes.
    spread: Option<f64>,
}

impl NoiseEstimate {
    fn new() -> Self {
        Self {
            block: [0.0; NOISE_BLOCK],
            filled: 0,
            spreads: [0.0; NOISE_BLOCKS],
            blocks: 0,
            spread: None,
        }
    }

    /// Median of `v` (reordered; the mean of the two middle values for an even count).
    fn median(v: &mut [f64]) -> f64 {
        let odd = v.len() % 2 == 1;
        let (below, m, _) = v.select_nth_unstable_by(v.len() / 2, f64::total_cmp);
        if odd {
            return *m;
        }
        let lower = below.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + *m)
    }

    fn add(&mut self, value: f64) {
        self.block[self.filled] = value;
        self.filled += 1;
        if self.filled < NOISE_BLOCK {
            return;
        }
        self.filled = 0;
        let mut v = self.block;
        let centre = Self::median(&mut v);
        for x in &mut v {
            *x = (*x - centre).abs();
        }
        let spread = MAD_TO_SIGMA * Self::median(&mut v);
        self.spreads[self.blocks % NOISE_BLOCKS] = spread;
        self.blocks += 1;
        self.spread = (self.blocks >= NOISE_BLOCKS_NEEDED).then(|| {
            let k = self.blocks.min(NOISE_BLOCKS);
            self.spreads[..k].iter().copied().fold(0.0, f64::max)
        });
    }

    /// The largest spread of the blocks kept, once enough are in. One block's median absolute
    /// deviation of 16 values is within about ±30 % of σ; the largest of the last five errs
    /// on the safe side (a higher threshold), while a stream far quieter than the configured
    /// sensor still lowers the threshold by as much as it is quieter.
    #[inline]
    fn spread(&self) -> Option<f64> {
        self.spread
    }
}

/// The streaming step detector over one contact run at a time.
///
/// Feed it the contact samples with [`StepDetector::push`]; call
/// [`StepDetector::break_contact`] when contact is lost, so that no gradient spans the gap.
#[derive(Debug, Clone)]
pub struct StepDetector {
    /// The smoothing window at its shortest (samples) …
    w_lo: usize,
    /// … and at its longest.
    w: usize,
    h: usize,
    guard: usize,
    /// The guard time in samples, rounded (0 at a rate below one sample per guard time).
    guard_time: usize,
    force_window: usize,
    /// Samples of [`CHATTER_FIT_S`] where the guard time is under a sample (0 elsewhere).
    chatter_fit: usize,
    /// The configured sensor's f_x noise (N).
    force_sigma_n: f64,
    settle: usize,
    landing: usize,
    decimate: usize,
    decimate_left: usize,
    threshold_sigma: f64,
    min_jump_m: f64,
    confident_jump_m: f64,
    release_fraction: f64,
    ring: Vec<Slot>,
    /// `ring.len() − 1`.
    mask: usize,
    /// Samples in the current contact run.
    n: usize,
    sum_y: f64,
    sum_fx: f64,
    sum_var: f64,
    /// Samples left during which no new step may start.
    holdoff: usize,
    /// First run index the slip estimate and force windows may use (after the last step).
    barrier: usize,
    active: Option<Active>,
    early_jump: Option<EarlyJump>,
    weak_early_jump: Option<EarlyJump>,
    /// The last step of this run, if any.
    previous: Option<Previous>,
    /// The slip per sample estimated at the last step's onset (m).
    last_slip_m: f64,
    noise: NoiseEstimate,
    /// Whether the configured sensor predicts any noise (else the noise blocks hold absolute
    /// spreads, not ratios to the prediction).
    model_noise: bool,
    noise_model: NoiseModel,
    /// The noise-limited threshold at the latest sample with full windows (m).
    noise_threshold_m: f64,
}

impl StepDetector {
    /// A detector for this configuration (its ring buffer is the only allocation).
    pub fn new(config: &SenseConfig) -> Result<Self, SenseError> {
        let d: Derived = config.derive()?;
        let (w, h) = (d.long_smoothing, d.slip_window);
        let guard_time = (config.force_guard_s * config.sensor.sample_rate_hz).round() as usize;
        // ok: the rate is validated finite and bounded, so the product is a small count.
        let chatter_fit = if guard_time < d.force_guard {
            (CHATTER_FIT_S * config.sensor.sample_rate_hz).ceil() as usize
        } else {
            0
        };
        let len = (4 * w + d.landing + d.force_guard + d.force_window)
            .max(3 * w + d.landing + d.force_guard + chatter_fit)
            .max(2 * w + 2 * h + 1)
            .max(3 * w + 2 * h + 1)
            + 2;
        Ok(Self {
            w_lo: d.smoothing,
            w,
            h,
            guard: d.force_guard,
            guard_time,
            force_window: d.force_window,
            chatter_fit,
            force_sigma_n: config.sensor.force_sigma_n(),
            settle: d.settle,
            landing: d.landing,
            // One gradient value per 2w + 1 samples: their windows do not overlap, so the
            // values of a block are independent draws of the noise.
            decimate: 2 * w + 1,
            decimate_left: 2 * w + 1,
            threshold_sigma: config.threshold_sigma,
            min_jump_m: config.min_jump_m,
            confident_jump_m: config.confident_jump_m,
            release_fraction: config.release_fraction,
            // A power of two: the ring index is a mask, not a division.
            ring: vec![Slot::default(); len.next_power_of_two()],
            mask: len.next_power_of_two() - 1,
            n: 0,
            sum_y: 0.0,
            sum_fx: 0.0,
            sum_var: 0.0,
            holdoff: 0,
            barrier: 0,
            active: None,
            early_jump: None,
            weak_early_jump: None,
            previous: None,
            last_slip_m: 0.0,
            noise: NoiseEstimate::new(),
            model_noise: config.sensor.force_sigma_n() > 0.0
                || config.sensor.torque_sigma_nm() > 0.0,
            noise_threshold_m: 0.0,
            noise_model: config.noise_model,
        })
    }

    /// The smoothing window w at its longest (samples).
    #[must_use]
    pub fn smoothing_samples(&self) -> usize {
        self.w
    }

    #[inline]
    fn slot(&self, k: usize) -> &Slot {
        &self.ring[k & self.mask]
    }

    /// Sum of one prefix-summed quantity over run indices `[a, b]` (inclusive, stored).
    #[inline]
    fn window(&self, a: usize, b: usize, total: f64, field: fn(&Slot) -> f64) -> f64 {
        let hi = if b + 1 == self.n {
            total
        } else {
            field(self.slot(b + 1))
        };
        hi - field(self.slot(a))
    }

    /// Mean f_x over run indices `[a, b]` (both stored).
    #[inline]
    fn mean_fx(&self, a: usize, b: usize) -> f64 {
        self.window(a, b, self.sum_fx, |s| s.sum_fx) / (b - a + 1) as f64
    }

    /// The standard deviation of g that the configured sensor predicts (eq. 6 propagated
    /// through the windows), and the noise-limited part of the threshold (m).
    #[inline]
    fn noise_threshold(&self, sigma_model_m: f64) -> f64 {
        self.threshold_sigma
            * self.noise_ratio().map_or(sigma_model_m, |r| {
                if self.model_noise {
                    r * sigma_model_m
                } else {
                    r
                }
            })
    }

    /// The stream's noise over the configured sensor's (or, for a noiseless sensor, the
    /// absolute spread of g, m), once measured: with [`NoiseModel::Sensor`] never below 1.
    #[inline]
    fn noise_ratio(&self) -> Option<f64> {
        let r = self.noise.spread()?;
        Some(match self.noise_model {
            NoiseModel::Sensor if self.model_noise => r.max(1.0),
            _ => r,
        })
    }

    /// The contact-location uncertainty of one sample (m): eq. 6's standard deviation for
    /// `var_m2`, scaled by the stream's own noise once measured.
    #[inline]
    fn location_sigma_m(&self, var_m2: f64) -> f64 {
        let model = var_m2.sqrt();
        match self.noise_ratio() {
            Some(r) if self.model_noise => r * model,
            // Without a sensor noise the ratio is g's spread: about a sample's σ·√(2/w).
            Some(spread) => spread * (0.5 * self.w as f64).sqrt(),
            None => model,
        }
    }

    /// Takes one in-contact sample: time (s), contact location (m), f_x (N) and the variance
    /// of the contact location the sensor model predicts (m², eq. 6). Returns a step when one
    /// has just ended.
    #[inline]
    pub fn push(&mut self, t_s: f64, y_m: f64, fx_n: f64, var_m2: f64) -> Option<DetectedStep> {
        self.ring[self.n & self.mask] = Slot {
            t_s,
            y_m,
            sum_y: self.sum_y,
            sum_fx: self.sum_fx,
            sum_var: self.sum_var,
        };
        self.sum_y += y_m;
        self.sum_fx += fx_n;
        self.sum_var += var_m2;
        self.n += 1;
        // Once per contact run, whether or not a step has been found in it yet (a step seen
        // there may be the rebound of a landing at contact start).
        if self.n == 3 * self.w_lo + 2 * self.h + 1 {
            self.check_contact_start();
        }
        // The window grows with the samples since contact began or the last step ended, from
        // its shortest (a landing soon after contact is still seen) to its longest (a landing
        // spread over time is seen whole, at lower noise); a step keeps its onset's window.
        // In a new contact the first 3w samples are the early-jump check's: the window grows
        // only after them, so that its slip windows, which keep out of them, always fit.
        let early = if self.barrier == 0 {
            3 * self.w_lo + 1
        } else {
            0
        };
        let since = (self.n - self.barrier).saturating_sub(early);
        let w = match self.active {
            Some(a) => a.w,
            None => {
                // As long as the noise needs: the window at which the noise-limited threshold,
                // threshold_sigma·σ_y·√(2/w), is half `confident_jump_m`; the shortest for a
                // quiet stream, so that steps close together stay apart.
                let sigma = self.location_sigma_m(var_m2);
                let r = self.threshold_sigma * sigma / (0.5 * self.confident_jump_m);
                let need = (2.0 * r * r).min(self.w as f64).ceil() as usize;
                (since / 4).min(need).clamp(self.w_lo, self.w)
            }
        };
        if self.holdoff > 0 {
            // Settling after a step (no step is in progress then): nothing can start.
            self.holdoff -= 1;
            return None;
        }
        if self.n < 2 * w + 1 {
            return None;
        }
        // Centre c = newest − w; after-window [c+1, c+w], before-window [c−w, c−1].
        let c = self.n - 1 - w;
        let y = |s: &Slot| s.sum_y;
        let (ty, tv) = (self.sum_y, self.sum_var);
        let inv_w = 1.0 / w as f64;
        let before = self.window(c - w, c - 1, ty, y) * inv_w;
        let g_raw = self.window(c + 1, c + w, ty, y) * inv_w - before;
        let lever = (w + 1) as f64;
        match self.active {
            None => {
                // Slip: a ramp of slope b per sample adds (w + 1)·b to g. b is the difference
                // of the means of two h-sample windows ending just before the before-window,
                // over h; only samples since the last step (and in this contact run) are used.
                // Once the window has grown past its shortest, the slip windows keep out of
                // the first 3w samples of a contact (the early-jump check's: a jump there must
                // not pass for slip against a later ramp).
                let floor = if self.barrier == 0 && w > self.w_lo {
                    3 * self.w_lo + 1
                } else {
                    self.barrier
                };
                let end = (c - w).checked_sub(1)?;
                let avail = (end + 1).saturating_sub(floor);
                let h = self.h.min(avail / 2);
                let v = |s: &Slot| s.sum_var;
                let var_windows = (self.window(c + 1, c + w, tv, v)
                    + self.window(c - w, c - 1, tv, v))
                    * inv_w
                    * inv_w;
                let (slip, var_g) = if h >= self.h.min(MIN_WINDOW_SAMPLES) {
                    let a2 = self.window(end + 1 - h, end, ty, y);
                    let a1 = self.window(end + 1 - 2 * h, end - h, ty, y);
                    let inv_h2 = 1.0 / (h * h) as f64;
                    // g = mean(after) − mean(before) − (w+1)·b: the weight of each sample's
                    // noise, by region, gives the variance eq. 6 predicts.
                    let k = lever * inv_h2;
                    (
                        (a2 - a1) * inv_h2,
                        var_windows + self.window(end + 1 - 2 * h, end, tv, v) * k * k,
                    )
                } else if self.barrier > 0 && c - w >= self.barrier {
                    // Just after a step (an unstable edge's, the landing may follow within a
                    // few samples): the slip from before that step, while the windows lie
                    // after it.
                    (self.last_slip_m, var_windows)
                } else {
                    // No slip estimate yet (contact just began): wait.
                    return None;
                };
                let g = take_off_slip(g_raw, lever * slip);
                let sigma_model = var_g.sqrt();
                let due = {
                    // One value every `decimate` samples (a countdown, not a division).
                    self.decimate_left = self.decimate_left.saturating_sub(1);
                    self.decimate_left == 0
                };
                if due {
                    self.decimate_left = self.decimate;
                    // The signed gradient less the whole slip share, relative to the predicted
                    // noise where there is a prediction.
                    let residual = g_raw - lever * slip;
                    if !self.model_noise {
                        self.noise.add(residual);
                    } else if sigma_model > 0.0 {
                        self.noise.add(residual / sigma_model);
                    }
                }
                let noise_threshold = self.noise_threshold(sigma_model);
                if h == self.h {
                    self.noise_threshold_m = noise_threshold;
                }
                let threshold = noise_threshold.max(self.min_jump_m);
                if g.abs() > threshold {
                    self.active = Some(Active {
                        positive: g > 0.0,
                        release_m: self.release_fraction * threshold,
                        threshold_m: threshold,
                        slip_m: slip,
                        age: 0,
                        peak_m: g,
                        peak_c: c,
                        onset_c: c,
                        level_m: before,
                        location_sigma_m: self.location_sigma_m(var_m2),
                        near_contact_start: self.barrier == 0
                            && end + 1 - 2 * h < 3 * self.w_lo + 1,
                        w,
                    });
                }
                None
            }
            Some(ref mut a) => {
                let g = take_off_slip(g_raw, lever * a.slip_m);
                a.age += 1;
                // A clean step's gradient lasts 2w samples, a landing spread over time longer;
                // the slip held from the onset may not be there after the step, so the age
                // (2w and the landing time) ends it too.
                if (g > 0.0) == a.positive
                    && g.abs() >= a.release_m
                    && a.age <= 2 * w + self.landing
                {
                    if g.abs() > a.peak_m.abs() {
                        a.peak_m = g;
                        a.peak_c = c;
                    }
                    None
                } else {
                    let a = *a;
                    self.active = None;
                    let step = self.finish(&a);
                    self.previous = Some(Previous {
                        positive: a.positive,
                        onset_c: a.onset_c,
                        end_n: self.n,
                    });
                    self.last_slip_m = a.slip_m;
                    self.holdoff = self.settle;
                    // The next step's windows start after this one's peak: the level after a
                    // jump is there from the sample after the peak on.
                    self.barrier = self.barrier.max(a.peak_c + 1);
                    Some(step)
                }
            }
        }
    }

    /// The step of an active record: where the landing began (the first sample a quarter of
    /// the jump away from the level before, scanning from the onset's before-window) and the
    /// force window that ends the guard before it.
    fn finish(&self, a: &Active) -> DetectedStep {
        let w = a.w;
        // The jump: the level after the step (the after-window now) less the level before it
        // (the before-window at the onset) less the slip between their centres, or the
        // gradient's peak if that is larger (a step cut short by its age).
        let newest = self.n - 1;
        let after = self.window(newest + 1 - w, newest, self.sum_y, |s| s.sum_y) / w as f64;
        let centres = (newest + 1 - a.onset_c) as f64;
        let level_jump = take_off_slip(after - a.level_m, a.slip_m * centres);
        let jump_m = if (level_jump > 0.0) == a.positive && level_jump.abs() > a.peak_m.abs() {
            level_jump
        } else {
            a.peak_m
        };
        let from = (a.onset_c + 1).saturating_sub(w).max(self.barrier);
        let quarter = 0.25 * jump_m.abs();
        let sign = if a.positive { 1.0 } else { -1.0 };
        // Back from the peak over the samples a quarter of the jump or more from the level
        // before, across single samples that are not (noise within a slow landing); noise
        // before the landing, not joined to it, does not move its start.
        let joined_from = |fraction: f64| {
            let beyond = |i: usize| (self.slot(i).y_m - a.level_m) * sign >= fraction * quarter;
            let mut k = (a.peak_c + 1).min(self.n - 1);
            loop {
                if k > from && beyond(k - 1) {
                    k -= 1;
                } else if k > from + 1 && beyond(k - 2) {
                    k -= 2;
                } else {
                    return k;
                }
            }
        };
        // A landing spread over time: its quarter point and the first two samples in a row
        // past three quarters, extrapolated back to where it began (the same sample for a
        // sharp jump); noise delays the quarter point, and the extrapolation makes up for it.
        let q1 = joined_from(1.0);
        let at_three_quarters = |i: usize| (self.slot(i).y_m - a.level_m) * sign >= 3.0 * quarter;
        let q3 = (q1..newest)
            .find(|&i| at_three_quarters(i) && at_three_quarters(i + 1))
            .unwrap_or(q1);
        let start = q1
            .saturating_sub(q3.saturating_sub(q1) / 2)
            .max(from.min(q1));
        // Sub-steps: runs of large single-sample moves the step's way, split by quiet samples
        // (an unstable edge's step and the landing closer together than the windows). Only
        // where the noise lets a quiet sample be told from a moving one: a tenth of the jump
        // at least three standard deviations of a sample-to-sample difference.
        let inc_sigma = std::f64::consts::SQRT_2 * a.location_sigma_m;
        let big = (0.2 * jump_m.abs()).max(6.0 * inc_sigma);
        let quiet = 0.1 * jump_m.abs();
        let (mut parts, mut in_part) = (0usize, false);
        let oldest = self.n.saturating_sub(self.ring.len() - 1).max(self.barrier);
        let resolvable = quiet >= 3.0 * inc_sigma;
        // Moves over half the shortest window, so that a jump a sensor's filter spreads over a
        // few samples is still one move.
        let span = (self.w_lo / 2).max(1);
        let (first, last) = (start.max(oldest + span), newest);
        // A plateau between two parts lasts half a window at least (a landing transient's
        // excursion is shorter).
        let (plateau, mut still) = ((w / 2).max(1), 0usize);
        // Where the last part began, and the first quiet sample before it (the plateau).
        let (mut last_part, mut plateau_from) = (start, start);
        // The farthest the contact has come the step's way: a part takes it farther (a fall
        // back after the part rocked back from the far vertex is no new part).
        let mut farthest = f64::NEG_INFINITY;
        let inc_at = |i: usize| (self.slot(i).y_m - self.slot(i - span).y_m) * sign;
        // Whether the still run began with a valley (see below): its first sample is the
        // sensor's blend of the two levels, not the plateau.
        let mut blended = false;
        for i in (first..=last).filter(|_| resolvable) {
            let inc = inc_at(i);
            let here = self.slot(i).y_m * sign;
            let new_ground = here > farthest;
            farthest = farthest.max(here);
            // A valley between two moves: a move smaller, by `quiet` at least, than the move
            // before and the one after, both large. At a low rate the sensor's own filter
            // blends a move into the sample after it, so one sample at the level between two
            // moves need not be within `quiet` of the sample before; but one jump, blended,
            // only spreads its move evenly over the samples of the filter, and slows down
            // and speeds up again only between two jumps.
            let valley = i >= first + span
                && i + span <= last
                && inc.abs() < inc_at(i - span).min(inc_at(i + span)) - quiet
                && inc_at(i - span) >= big
                && inc_at(i + span) >= big;
            if inc >= big && !valley {
                if !in_part && new_ground {
                    parts += 1;
                    // The move over (i − span, i] began after i − span.
                    last_part = (i + 1).saturating_sub(span);
                    plateau_from = i.saturating_sub(still + span) + usize::from(blended);
                }
                in_part = true;
                still = 0;
            } else if inc.abs() < quiet || valley {
                if still == 0 {
                    blended = inc.abs() >= quiet;
                }
                still += 1;
                if still >= plateau {
                    in_part = false;
                }
            } else {
                still = 0;
            }
        }
        // The force window ends the guard before the landing began: before the last part
        // when there are several (the paper's force before the final step), then within the
        // plateau before it, and `None` when the plateau is shorter than the guard.
        let (end_at, floor) = if parts > 1 {
            // The guard after the part before, too, a sample at least: its impact is in the
            // first samples of the plateau.
            (
                last_part,
                (plateau_from + self.guard_time.max(1)).max(self.barrier),
            )
        } else {
            (start, self.barrier)
        };
        // At a rate too low for the guard time to be a whole sample, the sample just before
        // the landing is taken when nothing of the landing is in it (it follows the samples
        // before it), else the guard is one sample.
        let guard = if self.guard_time < self.guard
            && end_at > floor + self.guard_time
            && end_at >= self.n.saturating_sub(self.ring.len() - 1) + 3 + self.guard_time
            && self.untouched(end_at - 1 - self.guard_time, jump_m)
        {
            self.guard_time
        } else {
            self.guard
        };
        let window = end_at
            .checked_sub(guard + 1)
            .filter(|&b| b >= floor)
            .map(|b| {
                let lo = (b + 1)
                    .saturating_sub(self.force_window)
                    .max(floor)
                    .max((self.n).saturating_sub(self.ring.len() - 1));
                (lo.min(b), b)
            });
        let read = window.map(|(lo, b)| self.force_before(lo, b, floor));
        // A sample this far from the others is no force the part pressed with steadily (an
        // impact, a contact dropout, the landing's start); nor is a chatter whose reading is
        // this uncertain.
        let sigma = self.force_sigma_n();
        let unsteady_force_n = read
            .filter(|r| {
                r.stray_n > UNSTEADY_FORCE_FRACTION * r.force_n.abs() + UNSTEADY_FORCE_SIGMA * sigma
                    || r.error_n > CHATTER_ERROR_FRACTION * r.force_n.abs() + sigma
            })
            .map(|r| r.stray_n);
        let window = window.filter(|_| unsteady_force_n.is_none());
        let force_before_n = read
            .filter(|_| unsteady_force_n.is_none())
            .map(|r| r.force_n);
        let force_window_s = window.map(|(lo, b)| [self.slot(lo).t_s, self.slot(b).t_s]);
        let settles_previous = self.settles_previous(a, after, sign);
        DetectedStep {
            t_s: self.slot(a.peak_c).t_s,
            jump_m,
            direction: if a.positive {
                Rotation::Cw
            } else {
                Rotation::Ccw
            },
            force_before_n,
            force_window_s,
            onset_t_s: self.slot(start).t_s,
            threshold_m: a.threshold_m,
            location_sigma_m: a.location_sigma_m,
            near_contact_start: a.near_contact_start,
            parts: parts.max(1),
            settles_previous,
            unsteady_force_n,
        }
    }

    /// The force before a landing from the force window `[lo, b]` (run indices), no sample
    /// before `floor` used (see [`ForceRead`]).
    ///
    /// The force is the mean f_x over the window (paper §8.4). Where the guard time is under
    /// one sample period, each sample averages over its whole period and the window's mean is
    /// the force half the window's length (m·T/2 for m samples) before the end of the last
    /// sample, so long before the landing that a force changing at a fast belt is off by more
    /// than the 2 % the ideal force is compared with: the mean is carried to that end along the
    /// slope of the least-squares line through the window and the samples before it (twice
    /// the window's samples and [`FORCE_FIT_SAMPLES`] at least, where there are).
    ///
    /// A force that chatters from sample to sample (a contact that alternates faster than the
    /// sensor samples) makes the last samples a poor reading whatever the window: where the
    /// samples' high-frequency scatter (the spread of their second differences, which a smooth
    /// trend does not have) is more than [`CHATTER_FRACTION`] of the force above the sensor's
    /// noise, and the samples alternate about their line ([`CHATTER_CORRELATION`]), the
    /// reading is the end of the line through the samples of the last
    /// [`CHATTER_FIT_S`] (the whole window and fit at least), and its standard error is that
    /// line's at its end from the samples' spread about it and its correlation from sample to
    /// sample (infinite where the samples bend away from the line).
    fn force_before(&self, lo: usize, b: usize, floor: usize) -> ForceRead {
        let mean = self.mean_fx(lo, b);
        let steady = |force_n| ForceRead {
            force_n,
            stray_n: 0.0,
            error_n: 0.0,
        };
        let oldest = self.n.saturating_sub(self.ring.len() - 1);
        let m = b - lo + 1;
        let first = (b + 1)
            .saturating_sub((2 * m).max(FORCE_FIT_SAMPLES))
            .max(floor)
            .max(oldest)
            .min(lo);
        if b < first + 2 || self.guard_time >= self.guard {
            return steady(mean);
        }
        let fx = |i: usize| self.window(i, i, self.sum_fx, |s| s.sum_fx);
        let line = self.line_fx(first, b);
        let carried = mean + line.slope_n * 0.5 * m as f64;
        // The median of the last samples (a fixed buffer: at such a rate the window holds a
        // few samples).
        let mut last = [0.0; UNSTEADY_SAMPLES];
        let k = (b - first + 1).min(UNSTEADY_SAMPLES);
        for (j, v) in last[..k].iter_mut().enumerate() {
            *v = fx(b - j);
        }
        let median = NoiseEstimate::median(&mut last[..k]);
        let stray_n = last[..k]
            .iter()
            .map(|v| (v - median).abs())
            .fold(0.0, f64::max);
        // High-frequency scatter: for independent samples of spread σ a second difference
        // has spread √6·σ.
        let (mut s2, mut count) = (0.0, 0usize);
        for i in first + 1..b {
            let d2 = fx(i - 1) - 2.0 * fx(i) + fx(i + 1);
            s2 += d2 * d2;
            count += 1;
        }
        let scatter_n = (s2 / (6.0 * count as f64)).sqrt();
        let last_samples = ForceRead {
            force_n: carried,
            stray_n,
            error_n: 0.0,
        };
        if scatter_n <= CHATTER_FRACTION * carried.abs() + self.force_sigma_n() {
            return last_samples;
        }
        let span = self.chatter_fit.max(b + 1 - first);
        let from = (b + 1)
            .saturating_sub(span)
            .max(floor)
            .max(oldest)
            .min(first);
        let wide = self.line_fx(from, b);
        let centre = 0.5 * (from + b) as f64;
        let end = b as f64 + 0.5 - centre;
        let samples = (b + 1 - from) as f64;
        let residual = |i: usize| fx(i) - wide.mean_n - wide.slope_n * (i as f64 - centre);
        let (mut rr, mut lag) = (0.0, 0.0);
        for i in from..=b {
            rr += residual(i).powi(2);
            if i > from {
                lag += residual(i) * residual(i - 1);
            }
        }
        let off_line = (rr / samples).sqrt();
        let rho = if rr > 0.0 { lag / rr } else { 0.0 };
        // Scatter that does not alternate (a contact dropout, bumps now and then) is no
        // chatter the line would average out: the last samples stand, as for a steady force.
        if rho > -CHATTER_CORRELATION {
            return last_samples;
        }
        // The line's standard error at its end, from the samples' own spread about it (two
        // degrees of freedom taken by the line), for residuals correlated from sample to
        // sample as their lag-1 autocorrelation ρ says: the variance of a mean of such
        // samples is (1 + ρ)/(1 − ρ) times that of independent ones (a chatter that alternates
        // from sample to sample, ρ near −1, averages out). ρ is held above −0.8 so that no
        // reading is trusted for its pattern alone.
        let error_n = if off_line > CHATTER_BEND * scatter_n + self.force_sigma_n() {
            f64::INFINITY
        } else {
            let spread_n = off_line * (samples / (samples - 2.0).max(1.0)).sqrt();
            let rho = rho.max(-0.8);
            spread_n
                * (1.0 / samples + end * end / wide.sxx).sqrt()
                * ((1.0 + rho) / (1.0 - rho)).sqrt()
        };
        ForceRead {
            force_n: wide.mean_n + wide.slope_n * end,
            stray_n,
            error_n,
        }
    }

    /// The least-squares line through f_x of samples `[a, b]` (run indices, b ≥ a + 1).
    fn line_fx(&self, a: usize, b: usize) -> Line {
        let fx = |i: usize| self.window(i, i, self.sum_fx, |s| s.sum_fx);
        let centre = 0.5 * (a + b) as f64;
        let mean_n = self.mean_fx(a, b);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for i in a..=b {
            let dx = i as f64 - centre;
            sxy += dx * (fx(i) - mean_n);
            sxx += dx * dx;
        }
        Line {
            mean_n,
            slope_n: sxy / sxx,
            sxx,
        }
    }

    /// The standard deviation of one f_x sample (N): the configured sensor's, scaled by the
    /// stream's own noise once measured (as the contact location's is).
    fn force_sigma_n(&self) -> f64 {
        match self.noise_ratio() {
            Some(r) if self.model_noise => r * self.force_sigma_n,
            _ => self.force_sigma_n,
        }
    }

    /// Whether sample `k` (with the two before it stored) shows nothing of a landing of
    /// `jump_m`: its contact location and f_x lie on the line through the two samples before
    /// it, within [`UNTOUCHED_JUMP_FRACTION`] of the jump and [`UNTOUCHED_FORCE_FRACTION`] of
    /// the force. The location is f_x-weighted within a sample, so an impact's force in it
    /// moves the location too; a noisy sample fails and keeps the guard.
    fn untouched(&self, k: usize, jump_m: f64) -> bool {
        let fx = |i: usize| self.window(i, i, self.sum_fx, |s| s.sum_fx);
        let y = |i: usize| self.slot(i).y_m;
        let on_line = |dy: f64, dfx: f64| {
            dy.abs() <= UNTOUCHED_JUMP_FRACTION * jump_m.abs()
                && dfx.abs() <= UNTOUCHED_FORCE_FRACTION * fx(k).abs()
        };
        // On the line through the two samples before, or level with the one before (a
        // plateau whose first sample follows a move).
        on_line(
            y(k) - 2.0 * y(k - 1) + y(k - 2),
            fx(k) - 2.0 * fx(k - 1) + fx(k - 2),
        ) || on_line(y(k) - y(k - 1), fx(k) - fx(k - 1))
    }

    /// Whether the step of `a`, its level after `after_m`, settles the step before it (see
    /// [`DetectedStep::settles_previous`]): the farthest mean over w samples the step's way
    /// (`sign`), from the previous step's onset to this one's, against the level after.
    fn settles_previous(&self, a: &Active, after_m: f64, sign: f64) -> bool {
        let Some(p) = self.previous else {
            return false;
        };
        if p.positive != a.positive || a.onset_c > p.end_n + self.landing {
            return false;
        }
        let w = a.w;
        let oldest = self.n.saturating_sub(self.ring.len() - 1);
        let from = p.onset_c.max(oldest);
        let farthest = (from..=a.onset_c.saturating_sub(w).max(from))
            .filter(|&k| k + w <= self.n)
            .map(|k| self.window(k, k + w - 1, self.sum_y, |s| s.sum_y) / w as f64 * sign)
            .fold(f64::NEG_INFINITY, f64::max);
        after_m * sign < farthest
    }

    /// A step can be measured once its two windows and two slip windows fit into the run
    /// (about 2w + 6 samples); a jump in the first 3w samples is looked for here, once per
    /// run: the difference between the means of samples 2w+1..=3w and 0..w−1, less the slip
    /// over 2w + 1 samples estimated from the 2h samples after them (the same slip rule as for
    /// steps), or else from the first sample to that last mean.
    fn check_contact_start(&mut self) {
        let (w, h) = (self.w_lo, self.h);
        let (y, v) = (|s: &Slot| s.sum_y, |s: &Slot| s.sum_var);
        let (ty, tv) = (self.sum_y, self.sum_var);
        let (inv_w, inv_h) = (1.0 / w as f64, 1.0 / h as f64);
        let first = self.window(0, w - 1, ty, y) * inv_w;
        let last = self.window(2 * w + 1, 3 * w, ty, y) * inv_w;
        let s1 = 3 * w + 1;
        let slip = (self.window(s1 + h, s1 + 2 * h - 1, ty, y)
            - self.window(s1, s1 + h - 1, ty, y))
            * inv_h
            * inv_h;
        let lever = (2 * w + 1) as f64;
        let jump = take_off_slip(last - first, lever * slip);
        let k = lever * inv_h * inv_h;
        let var_first = self.window(0, w - 1, tv, v) * inv_w * inv_w;
        let var_last = self.window(2 * w + 1, 3 * w, tv, v) * inv_w * inv_w;
        let var = var_first + var_last + self.window(s1, s1 + 2 * h - 1, tv, v) * k * k;
        let t2 = self.threshold_sigma * self.threshold_sigma;
        // The slip estimate after the windows may hold the first real step, so the floor is
        // higher here: EARLY_JUMP_FLOOR times the step floor.
        let floor = EARLY_JUMP_FLOOR * self.min_jump_m;
        if jump.abs() > floor && jump * jump > t2 * var {
            self.early_jump = Some(EarlyJump {
                t_s: self.slot(w).t_s,
                jump_m: jump,
            });
            return;
        }
        // A jump within the first window itself (the first window's mean straddles it), or
        // one with a transient after it (an overshoot, a rebound): from the first sample, at
        // the vertex the part arrived on, to the last window's level, where the landing left
        // the contact.
        let (y0, var0) = (self.slot(0).y_m, self.window(0, 0, tv, v));
        let net = last - y0;
        if net.abs() > floor && net * net > t2 * (var0 + var_last) {
            self.early_jump = Some(EarlyJump {
                t_s: self.slot(0).t_s,
                jump_m: net,
            });
            return;
        }
        // Over a step's floor, under the early floor: a landing as small as this right at
        // contact cannot be told from the slip there.
        if jump.abs() > self.min_jump_m && jump * jump > t2 * var {
            self.weak_early_jump = Some(EarlyJump {
                t_s: self.slot(w).t_s,
                jump_m: jump,
            });
        }
    }

    /// A jump of the contact location too early in a contact run to be measured as a step
    /// (within its first 3w samples), looked for once per run when 3w + 2h samples are in:
    /// the part may have landed right as it met the fence, so "no step" would be a guess.
    pub fn take_early_jump(&mut self) -> Option<EarlyJump> {
        self.early_jump.take()
    }

    /// A jump in the first 3w samples of a contact run over `min_jump_m` (and the noise) but
    /// under the early-jump floor ([`EARLY_JUMP_FLOOR`] × `min_jump_m`), in the latest run
    /// that had one: too small to tell a landing there from the slip right after contact.
    #[must_use]
    pub fn weak_early_jump(&self) -> Option<EarlyJump> {
        self.weak_early_jump
    }

    /// The early-jump floor (m): jumps at contact start under it are not reported as such.
    #[must_use]
    pub fn early_jump_floor_m(&self) -> f64 {
        EARLY_JUMP_FLOOR * self.min_jump_m
    }

    /// Contact was lost: ends the run (and a step in progress, which is returned).
    pub fn break_contact(&mut self) -> Option<DetectedStep> {
        let step = self.active.take().map(|a| self.finish(&a));
        self.n = 0;
        self.barrier = 0;
        self.previous = None;
        self.sum_y = 0.0;
        self.sum_fx = 0.0;
        self.sum_var = 0.0;
        if step.is_some() {
            self.holdoff = self.settle;
        }
        step
    }

    /// The step in progress, if the gradient is above its release level now.
    #[must_use]
    pub fn pending(&self) -> Option<DetectedStep> {
        self.active.map(|a| self.finish(&a))
    }

    /// Whether a step is in progress or the settle time after one is running.
    #[must_use]
    pub fn is_busy(&self) -> bool {
        self.active.is_some() || self.holdoff > 0
    }

    /// The noise-limited jump threshold at the latest sample with full windows (m), from the
    /// stream's own noise once that is known, else from the configured sensor's: jumps below it
    /// (and below `min_jump_m`) cannot be seen now.
    #[must_use]
    pub fn noise_threshold_m(&self) -> f64 {
        self.noise_threshold_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detector(config: &SenseConfig) -> StepDetector {
        StepDetector::new(config).unwrap()
    }

    /// Noise-free steps: the gradient peaks at exactly the jump.
    #[test]
    fn a_clean_step_gives_its_height_once() {
        let config = SenseConfig::for_sensor(crate::FtSensor::ideal());
        let mut d = detector(&config);
        let mut steps = Vec::new();
        for i in 0..400 {
            let y = if i < 200 { 0.01 } else { 0.017 };
            let fx = if i < 200 { 1.5 } else { 2.0 };
            steps.extend(d.push(i as f64 * 1e-3, y, fx, 0.0));
        }
        assert_eq!(steps.len(), 1, "{steps:?}");
        let s = steps[0];
        assert!((s.jump_m - 0.007).abs() < 1e-12);
        assert_eq!(s.direction, Rotation::Cw);
        // The peak plateau of g is at centres 199 and 200; the landing began at sample 200.
        assert!((s.t_s - 0.1995).abs() < 0.0006, "{}", s.t_s);
        assert!((s.onset_t_s - 0.200).abs() < 1e-12, "{}", s.onset_t_s);
        // Only pre-step forces are averaged.
        assert!((s.force_before_n.unwrap() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn steady_slip_is_not_a_step() {
        // Slip of 1 mm per sample: the raw gradient is (w + 1) · 1 mm = 11 mm, far above the
        // floor, but the slip estimate takes it off.
        let config = SenseConfig::for_sensor(crate::FtSensor::ideal());
        let mut d = detector(&config);
        for i in 0..300 {
            assert!(
                d.push(i as f64 * 1e-3, -i as f64 * 1e-3, 1.0, 0.0)
                    .is_none()
            );
            assert!(d.pending().is_none(), "at {i}");
        }
    }

    #[test]
    fn a_step_on_a_slip_is_measured_within_one_window_of_slip() {
        // Slip ±0.1 mm per sample, then the contact jumps +8 mm and stays. Whichever way the
        // slip goes, the step is found once, CW, within (w + 1)·0.1 mm = 1.1 mm of 8 mm.
        let config = SenseConfig::for_sensor(crate::FtSensor::ideal());
        for slope in [1e-4, -1e-4] {
            let mut d = detector(&config);
            let mut steps = Vec::new();
            for i in 0..300 {
                let y = if i < 150 {
                    slope * i as f64
                } else {
                    slope * 149.0 + 0.008
                };
                steps.extend(d.push(i as f64 * 1e-3, y, 1.0, 0.0));
            }
            assert_eq!(steps.len(), 1, "{steps:?}");
            assert!(
                (steps[0].jump_m - 0.008).abs() <= 0.0011 + 1e-12,
                "{steps:?}"
            );
            assert_eq!(steps[0].direction, Rotation::Cw);
        }
    }

    #[test]
    fn a_slow_landing_is_not_taken_for_slip() {
        // The contact drifts 1 mm/s, then moves +12 mm over 20 ms (a landing spread over
        // twice the smoothing window), at 1 kHz and at 200 Hz.
        for rate in [1000.0, 200.0] {
            let config =
                SenseConfig::for_sensor(crate::FtSensor::ideal().with_sample_rate_hz(rate));
            let mut d = detector(&config);
            let mut steps = Vec::new();
            let n = (2.0 * rate) as usize;
            for i in 0..n {
                let t = i as f64 / rate;
                let ramp = ((t - 1.0) / 0.02).clamp(0.0, 1.0);
                let y = -0.006 - 0.001 * t + 0.012 * ramp;
                steps.extend(d.push(t, y, 1.0, 0.0));
            }
            assert_eq!(steps.len(), 1, "{rate} Hz: {steps:?}");
            assert_eq!(steps[0].direction, Rotation::Cw);
            assert!(steps[0].jump_m > 0.004, "{rate} Hz: {steps:?}");
            // The first sample a quarter of the way up: within a quarter of the 20 ms and one
            // sample period of the start.
            let late = 0.25 * 0.02 + 1.0 / rate + 1e-9;
            assert!(
                (steps[0].onset_t_s - 1.0).abs() <= late,
                "{rate} Hz: {steps:?}"
            );
            // The whole jump, whatever the window: 12 mm less the 1 mm/s drift.
            assert!(
                (steps[0].jump_m - 0.012).abs() < 5e-4,
                "{rate} Hz: {steps:?}"
            );
        }
    }

    #[test]
    fn the_noise_floor_comes_from_the_stream() {
        // A sensor configured far noisier than the stream, its noise only a guess: the
        // configured noise alone puts the threshold above the 5 mm jump; the stream's own
        // noise does not. With the noise known, the configured noise stays the floor.
        let sensor = crate::FtSensor::ideal().with_noise(0.05, 0.005);
        let known = SenseConfig::for_sensor(sensor.clone());
        let config = SenseConfig {
            noise_model: NoiseModel::Stream,
            ..known.clone()
        };
        let mut d = detector(&config);
        let var = crate::contact::location_variance_m2(0.01, 0.2, -0.05, 0.05, 0.005);
        assert!(6.0 * (2.0 * var / 10.0).sqrt() > 0.005);
        let mut steps = Vec::new();
        for i in 0..3000 {
            let y = if i < 2500 { 0.01 } else { 0.005 };
            steps.extend(d.push(i as f64 * 1e-3, y, 0.2, var));
        }
        assert_eq!(steps.len(), 1, "{steps:?}");
        assert_eq!(steps[0].direction, Rotation::Ccw);
        let mut d = detector(&known);
        for i in 0..3000 {
            let y = if i < 2500 { 0.01 } else { 0.005 };
            assert!(d.push(i as f64 * 1e-3, y, 0.2, var).is_none());
        }
    }

    #[test]
    fn slip_correction_only_shrinks_the_gradient() {
        assert_eq!(take_off_slip(0.005, 0.002), 0.003);
        assert_eq!(take_off_slip(0.005, 0.009), 0.0);
        assert_eq!(take_off_slip(0.005, -0.004), 0.005);
        assert_eq!(take_off_slip(-0.005, -0.002), -0.003);
        assert_eq!(take_off_slip(-0.005, 0.004), -0.005);
        assert_eq!(take_off_slip(0.0, 0.004), 0.0);
    }

    #[test]
    fn an_undetectable_early_step_does_not_make_a_false_one() {
        // A −5 mm step 5 samples after contact (too early to detect), then a slow +y slip: the
        // slip windows span the step, which must not show as a +y step.
        let config = SenseConfig::for_sensor(crate::FtSensor::ideal());
        let mut d = detector(&config);
        for i in 0..200 {
            let y = if i < 5 {
                0.006
            } else {
                0.001 + 6e-5 * i as f64
            };
            assert!(d.push(i as f64 * 1e-3, y, 8.0, 0.0).is_none());
            assert!(d.pending().is_none(), "at {i}");
        }
    }

    #[test]
    fn contact_loss_ends_a_pending_step() {
        let config = SenseConfig::for_sensor(crate::FtSensor::ideal());
        let mut d = detector(&config);
        for i in 0..100 {
            let y = if i < 96 { 0.0 } else { -0.01 };
            assert!(d.push(i as f64 * 1e-3, y, 1.0, 0.0).is_none());
        }
        assert!(d.pending().is_some());
        let s = d.break_contact().unwrap();
        assert_eq!(s.direction, Rotation::Ccw);
        assert!(d.pending().is_none());
    }

    #[test]
    fn noise_spread_is_the_standard_deviation_and_ignores_outliers() {
        let mut e = NoiseEstimate::new();
        // A deterministic normal-ish sequence (sum of uniforms) with σ = 1, one outlier per
        // block.
        let mut state = 12345u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..NOISE_BLOCK * 200 {
            let x: f64 = (0..12).map(|_| uniform()).sum::<f64>() - 6.0;
            e.add(if i % NOISE_BLOCK == 3 { 1e3 } else { x });
        }
        // An upper envelope of σ = 1, untouched by the outliers.
        let s = e.spread().unwrap();
        assert!((0.9..2.0).contains(&s), "{s}");
    }
}
