//! Streaming step detector on the contact location (paper §7.1.2): the [−1, 0, 1] gradient
//! kernel at the scale of the smoothing window, a threshold from the contact-location noise
//! (eq. 6), and hysteresis so that one landing gives one step.
//!
//! For contact locations `y[i]` the detector computes, at the centre sample `c`,
//!
//! ```text
//! g[c] = mean(y[c+1 ..= c+w]) − mean(y[c−w ..= c−1]),
//! ```
//!
//! which is the paper's kernel k̂ = [−1, 0, 1] applied to y smoothed by a w-sample box and
//! dilated by w: a step of height J gives a peak g = J, whatever w is, while the noise of g
//! falls as √(2/w). The contact slips along the fence while the part turns (§7.1.3): a ramp of
//! slope b adds (w + 1)·b to g, so b is estimated from the samples just before (since the last
//! step) and taken off where it points the same way as g. The variance of g follows from the per-sample variances of eq. 6 and
//! the weight each sample has in g, so a weak push (small f_x, large δy) raises the threshold
//! by itself.
//! All sums are running prefix sums in a fixed ring buffer: O(1) work and no allocation per
//! sample.

use crate::config::Derived;
use crate::{Rotation, SenseConfig, SenseError};

/// One step found by the detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectedStep {
    /// Time of the centre sample at the gradient's peak (s).
    pub t_s: f64,
    /// Signed change of the contact location (m): the gradient at its peak; > 0 towards +y.
    pub jump_m: f64,
    /// CW for a jump towards +y, CCW towards −y.
    pub direction: Rotation,
    /// Mean f_x over the force window that ends the guard time before the step started
    /// (paper §8.4: before the landing transient), or `None` when the contact began too
    /// shortly before the step to have one sample there (N).
    pub force_before_n: Option<f64>,
    /// Time of the centre sample where the gradient first crossed the threshold (s).
    pub onset_t_s: f64,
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

/// An early jump must exceed this multiple of `min_jump_m` (fast slip right after contact is
/// only partly taken off there).
pub const EARLY_JUMP_FLOOR: f64 = 3.0;

/// A jump right at the start of a contact run (see [`StepDetector::take_early_jump`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarlyJump {
    /// Time of the w-th sample of the run (s).
    pub t_s: f64,
    /// Mean contact location over samples 2w+1..=3w minus the mean over the first w, less
    /// the slip (m).
    pub jump_m: f64,
}

/// Exclusive prefix sums at one run index, and that sample's time.
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    t_s: f64,
    sum_y: f64,
    sum_fx: f64,
    sum_var: f64,
}

/// A step in progress.
#[derive(Debug, Clone, Copy)]
struct Active {
    positive: bool,
    release_m: f64,
    /// Slip per sample estimated at the onset, held while the step lasts (m).
    slip_m: f64,
    /// Samples since the onset.
    age: usize,
    peak_m: f64,
    peak_t_s: f64,
    onset_t_s: f64,
    force_before_n: Option<f64>,
}

impl Active {
    fn step(&self) -> DetectedStep {
        DetectedStep {
            t_s: self.peak_t_s,
            jump_m: self.peak_m,
            direction: if self.positive {
                Rotation::Cw
            } else {
                Rotation::Ccw
            },
            force_before_n: self.force_before_n,
            onset_t_s: self.onset_t_s,
        }
    }
}

/// The streaming step detector over one contact run at a time.
///
/// Feed it the contact samples with [`StepDetector::push`]; call
/// [`StepDetector::break_contact`] when contact is lost, so that no gradient spans the gap.
#[derive(Debug, Clone)]
pub struct StepDetector {
    w: usize,
    h: usize,
    guard: usize,
    force_window: usize,
    settle: usize,
    threshold_sigma2: f64,
    min_jump_m: f64,
    release_fraction: f64,
    ring: Vec<Slot>,
    /// Samples in the current contact run.
    n: usize,
    sum_y: f64,
    sum_fx: f64,
    sum_var: f64,
    /// Samples left during which no new step may start.
    holdoff: usize,
    /// First run index the slip estimate may use (after the last step).
    barrier: usize,
    active: Option<Active>,
    early_jump: Option<EarlyJump>,
}

impl StepDetector {
    /// A detector for this configuration (its ring buffer is the only allocation).
    pub fn new(config: &SenseConfig) -> Result<Self, SenseError> {
        let d: Derived = config.derive()?;
        let len = (2 * d.smoothing + 1)
            .max(d.smoothing + d.force_guard + d.force_window)
            .max(d.smoothing + 2 * d.slip_window + 1)
            .max(3 * d.smoothing + 2 * d.slip_window + 1)
            + 1;
        Ok(Self {
            w: d.smoothing,
            h: d.slip_window,
            guard: d.force_guard,
            force_window: d.force_window,
            settle: d.settle,
            threshold_sigma2: config.threshold_sigma * config.threshold_sigma,
            min_jump_m: config.min_jump_m,
            release_fraction: config.release_fraction,
            ring: vec![Slot::default(); len],
            n: 0,
            sum_y: 0.0,
            sum_fx: 0.0,
            sum_var: 0.0,
            holdoff: 0,
            barrier: 0,
            active: None,
            early_jump: None,
        })
    }

    /// The smoothing half-window w (samples).
    #[must_use]
    pub fn smoothing_samples(&self) -> usize {
        self.w
    }

    #[inline]
    fn slot(&self, k: usize) -> &Slot {
        &self.ring[k % self.ring.len()]
    }

    /// Mean f_x over run indices `[a, b]` (both stored), from the prefix sums.
    #[inline]
    fn mean_fx(&self, a: usize, b: usize) -> f64 {
        let hi = if b + 1 == self.n {
            self.sum_fx
        } else {
            self.slot(b + 1).sum_fx
        };
        (hi - self.slot(a).sum_fx) / (b - a + 1) as f64
    }

    /// The force window for a step whose gradient crossed the threshold at centre `c0`.
    fn force_before(&self, c0: usize) -> Option<f64> {
        let b = c0.checked_sub(self.guard)?;
        let a = (b + 1).saturating_sub(self.force_window);
        Some(self.mean_fx(a, b))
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

    /// Takes one in-contact sample: time (s), contact location (m), f_x (N) and the variance
    /// of the contact location (m², eq. 6). Returns a step when one has just ended.
    #[inline]
    pub fn push(&mut self, t_s: f64, y_m: f64, fx_n: f64, var_m2: f64) -> Option<DetectedStep> {
        let len = self.ring.len();
        self.ring[self.n % len] = Slot {
            t_s,
            sum_y: self.sum_y,
            sum_fx: self.sum_fx,
            sum_var: self.sum_var,
        };
        self.sum_y += y_m;
        self.sum_fx += fx_n;
        self.sum_var += var_m2;
        self.n += 1;
        let w = self.w;
        if self.n == 3 * w + 2 * self.h + 1 && self.barrier == 0 {
            self.check_contact_start();
        }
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
        let v = |s: &Slot| s.sum_var;
        let (ty, tv) = (self.sum_y, self.sum_var);
        let inv_w = 1.0 / w as f64;
        let g_raw = (self.window(c + 1, c + w, ty, y) - self.window(c - w, c - 1, ty, y)) * inv_w;
        let lever = (w + 1) as f64;
        match self.active {
            None => {
                // Slip: a ramp of slope b per sample adds (w + 1)·b to g. b is the difference of
                // the means of two h-sample windows ending at c − 1, over h; only samples since
                // the last step (and in this contact run) are used, and no step starts until
                // there are 2w of them.
                let avail = c.saturating_sub(self.barrier);
                let h = self.h.min(avail / 2);
                let var_after = self.window(c + 1, c + w, tv, v);
                let var_before = self.window(c - w, c - 1, tv, v);
                if h < w {
                    // No slip estimate yet (contact just began or a step just ended): wait.
                    return None;
                }
                let a2 = self.window(c - h, c - 1, ty, y);
                let a1 = self.window(c - 2 * h, c - h - 1, ty, y);
                let inv_h2 = 1.0 / (h * h) as f64;
                let slip = (a2 - a1) * inv_h2;
                let g = take_off_slip(g_raw, lever * slip);
                // g = mean(after) − mean(before) − (w+1)·b: the weight of each sample's noise,
                // by region, gives the variance exactly.
                let k = lever * inv_h2;
                let var_a2_only = if h > w {
                    self.window(c - h, c - w - 1, tv, v)
                } else {
                    0.0
                };
                let var_a1 = self.window(c - 2 * h, c - h - 1, tv, v);
                let var_g = var_after * inv_w * inv_w
                    + var_before * (inv_w + k) * (inv_w + k)
                    + (var_a2_only + var_a1) * k * k;
                let bound2 = self.threshold_sigma2 * var_g;
                if g.abs() > self.min_jump_m && g * g > bound2 {
                    let threshold = bound2.sqrt().max(self.min_jump_m);
                    self.active = Some(Active {
                        positive: g > 0.0,
                        release_m: self.release_fraction * threshold,
                        slip_m: slip,
                        age: 0,
                        peak_m: g,
                        peak_t_s: self.slot(c).t_s,
                        onset_t_s: self.slot(c).t_s,
                        force_before_n: self.force_before(c),
                    });
                }
                None
            }
            Some(ref mut a) => {
                let g = take_off_slip(g_raw, lever * a.slip_m);
                a.age += 1;
                // A clean step's gradient lasts 2w samples; the slip held from the onset is
                // not there after the step, so the age ends it too.
                if (g > 0.0) == a.positive && g.abs() >= a.release_m && a.age <= 2 * w {
                    if g.abs() > a.peak_m.abs() {
                        a.peak_m = g;
                        a.peak_t_s = self.ring[c % len].t_s;
                    }
                    None
                } else {
                    let step = a.step();
                    self.active = None;
                    self.holdoff = self.settle;
                    self.barrier = self.n;
                    Some(step)
                }
            }
        }
    }

    /// The first step can be found 2w samples into a contact run (the slip estimate needs
    /// them); a jump before that is looked for here, once, as the difference between the means
    /// of samples 2w+1..=3w and 0..w−1, less the slip over 2w + 1 samples estimated from the
    /// 2h samples after them (the same slip rule as for steps).
    fn check_contact_start(&mut self) {
        let (w, h) = (self.w, self.h);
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
        let var =
            (self.window(0, w - 1, tv, v) + self.window(2 * w + 1, 3 * w, tv, v)) * inv_w * inv_w
                + self.window(s1, s1 + 2 * h - 1, tv, v) * k * k;
        // The slip estimate after the windows may hold the first real step, so the floor is
        // higher here: EARLY_JUMP_FLOOR times the step floor.
        if jump.abs() > EARLY_JUMP_FLOOR * self.min_jump_m
            && jump * jump > self.threshold_sigma2 * var
        {
            self.early_jump = Some(EarlyJump {
                t_s: self.slot(w).t_s,
                jump_m: jump,
            });
        }
    }

    /// A jump of the contact location too early in a contact run to be measured as a step
    /// (within its first 2w samples), taken once: the part may have landed right as it met
    /// the fence, so "no step" would be a guess.
    pub fn take_early_jump(&mut self) -> Option<EarlyJump> {
        self.early_jump.take()
    }

    /// Contact was lost: ends the run (and a step in progress, which is returned).
    pub fn break_contact(&mut self) -> Option<DetectedStep> {
        self.n = 0;
        self.barrier = 0;
        self.sum_y = 0.0;
        self.sum_fx = 0.0;
        self.sum_var = 0.0;
        let step = self.active.take().map(|a| a.step());
        if step.is_some() {
            self.holdoff = self.settle;
        }
        step
    }

    /// The step in progress, if the gradient is above its release level now.
    #[must_use]
    pub fn pending(&self) -> Option<DetectedStep> {
        self.active.map(|a| a.step())
    }

    /// Whether a step is in progress or the settle time after one is running.
    #[must_use]
    pub fn is_busy(&self) -> bool {
        self.active.is_some() || self.holdoff > 0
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
        // The peak plateau of g is at centres 199 and 200.
        assert!((s.t_s - 0.1995).abs() < 0.0006, "{}", s.t_s);
        // Only pre-step forces are averaged.
        assert!((s.force_before_n.unwrap() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn steady_slip_is_not_a_step() {
        // Slip of 1 mm per sample: the raw gradient is (w + 1) · 1 mm = 5 mm, far above the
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
        // Slip ±0.2 mm per sample, then the contact jumps +8 mm and stays. Whichever way the
        // slip goes, the step is found once, CW, within (w + 1)·0.2 mm = 1 mm of 8 mm.
        let config = SenseConfig::for_sensor(crate::FtSensor::ideal());
        for slope in [2e-4, -2e-4] {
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
                (steps[0].jump_m - 0.008).abs() <= 0.001 + 1e-12,
                "{steps:?}"
            );
            assert_eq!(steps[0].direction, Rotation::Cw);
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
            let y = if i < 98 { 0.0 } else { -0.01 };
            assert!(d.push(i as f64 * 1e-3, y, 1.0, 0.0).is_none());
        }
        assert!(d.pending().is_some());
        let s = d.break_contact().unwrap();
        assert_eq!(s.direction, Rotation::Ccw);
        assert!(d.pending().is_none());
    }
}
