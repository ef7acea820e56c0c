//! Configuration of the push observer: fence geometry, sample rate, sensor noise model and
//! detector thresholds, each with its unit and documented default.

use crate::detector::MIN_WINDOW_SAMPLES;
use crate::observer::CONTACT_NOISE_SIGMA;
use crate::{FtSensor, SenseError};

/// How to turn one push's wrench stream into an observation: the sensor it comes from and the
/// detector's settings. Every field has a unit suffix and a default ([`SenseConfig::default`]);
/// times are converted to sample counts at the sensor's rate, so the smoothing follows it.
#[derive(Debug, Clone, PartialEq)]
pub struct SenseConfig {
    /// The sensor: fence placement in its frame, rate, resolution and noise. Default
    /// [`FtSensor::default`].
    pub sensor: FtSensor,
    /// Whether the sensor's noise is known or only a guess that the stream's own noise
    /// replaces. Default [`NoiseModel::Sensor`].
    pub noise_model: NoiseModel,
    /// f_x at or above which the part is in contact and its contact location is computed (N),
    /// raised to five standard deviations of the sensor's force error
    /// ([`FtSensor::force_sigma_n`]) if that is more (0.1 N for the default sensor); contact
    /// begins after one smoothing window of samples above it and ends when f_x falls below
    /// half of it (hysteresis). Default 0.005.
    pub contact_force_n: f64,
    /// Length of each of the two averaging windows of the step kernel (s): the paper's
    /// [−1, 0, 1] gradient taken between the mean contact location over this long after a
    /// sample and the mean over this long before it; at least
    /// [`MIN_WINDOW_SAMPLES`] samples. A landing that takes
    /// up to this long still crosses the threshold with most of its jump. Default 0.005.
    pub smoothing_s: f64,
    /// The smoothing window grows up to this (s) where the stream's noise needs it (until the
    /// noise-limited threshold is half `confident_jump_m`), as far as the time since contact
    /// began or since the last step allows (a quarter of it), so that a noisy landing spread
    /// over time is still seen; a quiet stream keeps `smoothing_s`, so that steps close
    /// together stay apart. At least `smoothing_s`. Default 0.01.
    pub long_smoothing_s: f64,
    /// A step starts when the gradient exceeds this many standard deviations of its own noise,
    /// which follows from the contact-location noise of eq. 6. Default 6.
    pub threshold_sigma: f64,
    /// Floor of the jump threshold (m). Default 0.001.
    pub min_jump_m: f64,
    /// The contact slips along the fence while the part turns (paper §7.1.3), a ramp that the
    /// gradient sees as (w + 1)·slope. The slope is estimated from two windows of this length
    /// just before the gradient's before-window (s; at least
    /// [`MIN_WINDOW_SAMPLES`] samples) and taken off.
    /// Default 0.03.
    pub slip_window_s: f64,
    /// Hysteresis: a step ends when the gradient falls below this fraction of the threshold it
    /// started at, changes sign, or has lasted two smoothing windows (a clean step's gradient
    /// lasts that long). Default 0.5.
    pub release_fraction: f64,
    /// A step against the one before it, starting within this long after it and not much
    /// larger than the landing ([`REBOUND_FACTOR`](crate::observer::REBOUND_FACTOR)), is a
    /// rebound (s): the part rocked back onto its last vertex after the impact of landing (a
    /// rigid impact at a fast belt). It does not change the direction, and the force before the
    /// landing is the one read. Default 0.3.
    pub rebound_s: f64,
    /// A push with no step is trusted as flat only if the stream's noise at its end lets jumps
    /// of this size (or `smallest_jump_m`, if smaller) be seen (m); else it carries
    /// [`Anomaly::LowConfidence`](crate::Anomaly::LowConfidence). Default 0.003.
    pub confident_jump_m: f64,
    /// The smallest landing jump to expect of the part pushed (m), when known: then a push
    /// whose last landing jumped less than four times this (it may have been an unstable
    /// edge's step) is trusted as complete (no landing missed after it) only if the noise at
    /// its end lets a jump this small be seen. Default `None`; [`SenseConfig::for_part`] sets
    /// it.
    pub smallest_jump_m: Option<f64>,
    /// After a step ends, no new step starts for this long (one landing, one step), and the
    /// steady force is averaged only from then on (s). Short, so that a landing soon after an
    /// unstable edge's step is a step of its own (its force before is the one read). Default
    /// 0.005.
    pub settle_s: f64,
    /// A landing may take this long (s): a step ends at the latest two smoothing windows and
    /// this after its onset, and a first impact shorter than this that loses contact is a
    /// bounce, not a loss of contact. Default 0.03.
    pub landing_s: f64,
    /// Length of the window the force before a step is averaged over (s). Default 0.01.
    pub force_window_s: f64,
    /// Gap between the end of that window and the sample where the landing began (s, at least
    /// one sample), so that the landing transient is left out (paper §8.4). Default 0.002.
    pub force_guard_s: f64,
    /// A time step between samples longer than this is reported as a gap (s); never less than
    /// five sample periods. Default 0.01.
    pub max_gap_s: f64,
    /// At most this many steps are kept (the latest); more are counted. Default 16.
    pub max_steps: usize,
    /// At most this many event anomalies (contact losses, time gaps) are kept; more are
    /// counted. Default 16.
    pub max_anomalies: usize,
}

impl Default for SenseConfig {
    fn default() -> Self {
        Self {
            sensor: FtSensor::default(),
            noise_model: NoiseModel::Sensor,
            contact_force_n: 0.005,
            smoothing_s: 0.005,
            long_smoothing_s: 0.01,
            threshold_sigma: 6.0,
            min_jump_m: 0.001,
            slip_window_s: 0.03,
            rebound_s: 0.3,
            confident_jump_m: 0.003,
            smallest_jump_m: None,
            release_fraction: 0.5,
            settle_s: 0.005,
            landing_s: 0.03,
            force_window_s: 0.01,
            force_guard_s: 0.002,
            max_gap_s: 0.01,
            max_steps: 16,
            max_anomalies: 16,
        }
    }
}

/// What the configured sensor noise means for the jump threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum NoiseModel {
    /// The sensor's noise is known (a described sensor): the stream's own noise, once measured,
    /// can only raise the threshold (vibration, contact chatter the sensor model lacks).
    #[default]
    Sensor,
    /// The configured noise is a guess (a trace that does not describe its sensor): once the
    /// stream's own noise is measured it sets the threshold, lower or higher.
    Stream,
}

/// A validated configuration with its times in samples.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Derived {
    pub smoothing: usize,
    pub long_smoothing: usize,
    pub slip_window: usize,
    pub settle: usize,
    pub landing: usize,
    pub force_window: usize,
    pub force_guard: usize,
}

pub(crate) fn finite(field: &'static str, v: f64) -> Result<(), SenseError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SenseError::config(
            field,
            format!("{v} is not a finite number"),
        ))
    }
}

pub(crate) fn non_negative(field: &'static str, v: f64) -> Result<(), SenseError> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(SenseError::config(field, format!("{v} is negative")))
    }
}

pub(crate) fn positive(field: &'static str, v: f64) -> Result<(), SenseError> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(SenseError::config(field, format!("{v} must be > 0")))
    }
}

/// Longest window in samples: keeps the ring buffer small (a few kB).
const MAX_WINDOW_SAMPLES: f64 = 1_000_000.0;

fn samples(
    field: &'static str,
    seconds: f64,
    rate_hz: f64,
    min: usize,
) -> Result<usize, SenseError> {
    let n = (seconds * rate_hz).round();
    if n > MAX_WINDOW_SAMPLES {
        return Err(SenseError::config(
            field,
            format!("{seconds} s is more than {MAX_WINDOW_SAMPLES} samples"),
        ));
    }
    // ok: n is finite, non-negative and at most MAX_WINDOW_SAMPLES here.
    Ok((n as usize).max(min))
}

impl SenseConfig {
    /// The default detector settings for `sensor`.
    #[must_use]
    pub fn for_sensor(sensor: FtSensor) -> Self {
        Self {
            sensor,
            ..Self::default()
        }
    }

    /// The default detector settings for `sensor` pushing the part of `model`, with
    /// `smallest_jump_m` half its smallest landing jump in the model of at least twice
    /// `min_jump_m` ([`fo_geom::PushModel::smallest_landing_jump_above_m`]; smaller ones no
    /// detector floor lets through, and a real landing's centre of pressure need not come to
    /// rest on the centre of mass's foot, so its jump can be smaller than the model's).
    #[must_use]
    pub fn for_part(sensor: FtSensor, model: &fo_geom::PushModel) -> Self {
        let base = Self::for_sensor(sensor);
        let smallest = 0.5 * model.smallest_landing_jump_above_m(2.0 * base.min_jump_m);
        Self {
            smallest_jump_m: (smallest.is_finite() && smallest > 0.0).then_some(smallest),
            ..base
        }
    }

    /// f_x at which contact begins (N): `contact_force_n`, or five standard deviations of the
    /// sensor's force error if that is more.
    #[must_use]
    pub fn contact_on_n(&self) -> f64 {
        self.contact_force_n
            .max(CONTACT_NOISE_SIGMA * self.sensor.force_sigma_n())
    }

    /// Samples in a row at or above [`contact_on_n`](Self::contact_on_n) that confirm a
    /// contact (one shortest smoothing window, at least
    /// [`MIN_WINDOW_SAMPLES`]): where a push starts for
    /// the observer, so that a stream splitter can start it on the same sample.
    pub fn contact_confirm_samples(&self) -> Result<usize, SenseError> {
        Ok(self.derive()?.smoothing)
    }

    /// Checks every field and converts the times to sample counts.
    pub(crate) fn derive(&self) -> Result<Derived, SenseError> {
        self.sensor.validate()?;
        positive("contact_force_n", self.contact_force_n)?;
        positive("smoothing_s", self.smoothing_s)?;
        positive("long_smoothing_s", self.long_smoothing_s)?;
        positive("threshold_sigma", self.threshold_sigma)?;
        non_negative("min_jump_m", self.min_jump_m)?;
        positive("slip_window_s", self.slip_window_s)?;
        non_negative("rebound_s", self.rebound_s)?;
        positive("confident_jump_m", self.confident_jump_m)?;
        if let Some(j) = self.smallest_jump_m {
            positive("smallest_jump_m", j)?;
        }
        finite("release_fraction", self.release_fraction)?;
        if !(self.release_fraction > 0.0 && self.release_fraction <= 1.0) {
            return Err(SenseError::config(
                "release_fraction",
                format!("{} is outside (0, 1]", self.release_fraction),
            ));
        }
        non_negative("settle_s", self.settle_s)?;
        non_negative("landing_s", self.landing_s)?;
        positive("force_window_s", self.force_window_s)?;
        non_negative("force_guard_s", self.force_guard_s)?;
        positive("max_gap_s", self.max_gap_s)?;
        if self.max_steps == 0 {
            return Err(SenseError::config("max_steps", "must be at least 1"));
        }
        let rate = self.sensor.sample_rate_hz;
        let smoothing = samples("smoothing_s", self.smoothing_s, rate, MIN_WINDOW_SAMPLES)?;
        Ok(Derived {
            smoothing,
            long_smoothing: samples("long_smoothing_s", self.long_smoothing_s, rate, smoothing)?,
            slip_window: samples(
                "slip_window_s",
                self.slip_window_s,
                rate,
                MIN_WINDOW_SAMPLES,
            )?,
            settle: samples("settle_s", self.settle_s, rate, 1)?,
            landing: samples("landing_s", self.landing_s, rate, 1)?,
            force_window: samples("force_window_s", self.force_window_s, rate, 1)?,
            force_guard: samples("force_guard_s", self.force_guard_s, rate, 1)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_derives_sample_counts() {
        let d = SenseConfig::default().derive().unwrap();
        assert_eq!(
            d,
            Derived {
                smoothing: 5,
                long_smoothing: 10,
                slip_window: 30,
                settle: 5,
                landing: 30,
                force_window: 10,
                force_guard: 2
            }
        );
    }

    #[test]
    fn smoothing_follows_the_sample_rate() {
        let c = SenseConfig::for_sensor(FtSensor::default().with_sample_rate_hz(7000.0));
        assert_eq!(c.derive().unwrap().smoothing, 35);
        // At 100 Hz 5 ms is half a sample: the window keeps its minimum count.
        let c = SenseConfig::for_sensor(FtSensor::default().with_sample_rate_hz(100.0));
        assert_eq!(c.derive().unwrap().smoothing, MIN_WINDOW_SAMPLES);
    }

    #[test]
    fn refuses_bad_fields_by_name() {
        let bad = [
            SenseConfig::for_sensor(FtSensor::default().with_sample_rate_hz(0.0)),
            SenseConfig::for_sensor(FtSensor::default().with_fence_sensor_x_m(f64::NAN)),
            SenseConfig {
                release_fraction: 1.5,
                ..SenseConfig::default()
            },
            SenseConfig {
                smoothing_s: 1e9,
                ..SenseConfig::default()
            },
            SenseConfig {
                max_steps: 0,
                ..SenseConfig::default()
            },
        ];
        let names = [
            "sensor.sample_rate_hz",
            "sensor.fence_sensor_x_m",
            "release_fraction",
            "smoothing_s",
            "max_steps",
        ];
        for (c, name) in bad.iter().zip(names) {
            let err = c.derive().unwrap_err().to_string();
            assert!(err.contains(name), "{err}");
        }
    }
}
