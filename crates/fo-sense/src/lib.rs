//! Force/torque sensing of **fo** (paper "Flexible Part Orienting Using Rotation Direction and
//! Force Measurements", §7.1 and §8.4): from the wrench samples of a fence-mounted 6-axis
//! sensor to the reading a plan branches on.
//!
//! - [`contact_location_m`] and [`WrenchAxis`]: where along the fence the part touches
//!   (eq. 5 and its planar form y = (x_f·f_y − m_z)/f_x).
//! - [`StepDetector`]: the streaming step detector, the [−1, 0, 1] gradient of §7.1.2 between
//!   two smoothing windows given in time, the slip of the contact along the fence (§7.1.3)
//!   taken off, a threshold from the contact-location noise (eq. 6, checked against the noise
//!   the stream shows) and hysteresis; right at any rate from 100 Hz to 10 kHz.
//! - [`PushObserver`] / [`observe`]: one push's [`Observation`] — rotation direction, every
//!   step, the force just before the final step, the steady force after it, and
//!   [`Anomaly`]s instead of guesses.
//! - [`FtSensor`]: the one description of the physical sensor (fence placement in its frame,
//!   rate, resolution, noise, bias, filter).
//! - [`sensitivity`]: the contact-location uncertainty of eq. 6 and the rules of thumb of §7.1.4.
//! - [`Segmenter`]: a continuous stream (a live sensor, a recording) split into pushes, each
//!   observed by a fresh [`PushObserver`].
//! - [`trace`]: the CSV trace format of `fo sense`.
//!
//! Frames and signs follow DESIGN.md: the sensor frame is parallel to the world (x
//! downstream, y across, z up), the fence face is x = x_f, the wrench is the one the part
//! applies to the fence (f_x > 0 while pushing), and a CW landing makes the contact jump
//! towards +y.
//!
//! ```
//! use fo_sense::{observe, FtSensor, Rotation, SenseConfig, WrenchSample};
//!
//! // A part touches the fence (x_f = −50 mm) at a vertex 12 mm towards −y, slipping slowly,
//! // then its edge lands CCW and the contact jumps to the foot of its centre of mass at −20 mm.
//! let config = SenseConfig::for_sensor(FtSensor::default().with_fence_sensor_x_m(-0.05));
//! let samples: Vec<WrenchSample> = (0..400)
//!     .map(|i| {
//!         let t = i as f64 / config.sensor.sample_rate_hz;
//!         let (y, fx) = if i < 250 { (-0.012 + 0.002 * t, 0.8) } else { (-0.020, 1.1) };
//!         // The fence is frictionless: f_y = 0 and m_z = x_f·f_y − y·f_x.
//!         WrenchSample::planar(t, fx, 0.0, -y * fx)
//!     })
//!     .collect();
//! let obs = observe(&samples, &config)?;
//! assert_eq!(obs.direction, Some(Rotation::Ccw));
//! assert_eq!(obs.steps.len(), 1);
//! assert!((obs.steps[0].jump_m + 0.0075).abs() < 1e-3);
//! assert!(obs.force_before_step_n.is_some_and(|f| (f - 0.8).abs() < 1e-9));
//! assert!(obs.force_after_n.is_some_and(|f| (f - 1.1).abs() < 1e-9));
//! assert!(obs.anomalies.is_empty());
//! # Ok::<(), fo_sense::SenseError>(())
//! ```

#![deny(missing_docs)]

pub mod config;
pub mod contact;
pub mod detector;
pub mod error;
pub mod observation;
pub mod observer;
pub mod sample;
pub mod segment;
pub mod sensitivity;
pub mod sensor;
pub mod trace;

pub use config::{NoiseModel, SenseConfig};
pub use contact::{WrenchAxis, contact_location_m};
pub use detector::{DetectedStep, EarlyJump, StepDetector};
pub use error::SenseError;
pub use fo_geom::Rotation;
pub use observation::{Anomaly, Observation, Step};
pub use observer::{PushObserver, observe};
pub use sample::WrenchSample;
pub use segment::{Push, SegmentConfig, Segmenter};
pub use sensitivity::{EdgeCheck, EdgeLoad, RulesOfThumb, SensorCheck, SensorResolution};
pub use sensor::FtSensor;
