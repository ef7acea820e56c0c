//! The observation of one push: rotation direction, the steps seen, the forces before the
//! final step and after landing, and the anomalies that make the data untrustworthy.

use serde::{Deserialize, Serialize};

use crate::Rotation;

/// One step of the contact location (paper §7.1.2–7.1.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Time of the step (s): the centre sample at the gradient's peak.
    pub t_s: f64,
    /// Signed change of the contact location along the fence (m); > 0 is towards +y.
    pub jump_m: f64,
    /// CW for a jump towards +y, CCW towards −y (DESIGN.md).
    pub direction: Rotation,
}

/// Something in the data that makes the observation doubtful; reported instead of guessed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Anomaly {
    /// Steps in both directions: a landing goes one way only, so no direction is reported.
    StepsInBothDirections {
        /// CW steps seen.
        cw: usize,
        /// CCW steps seen.
        ccw: usize,
    },
    /// Contact was lost and found again in the middle of the push (a jittery conveyor, a
    /// bounce), after it had lasted at least `settle_s` (a bounce at the first impact is not
    /// reported): a step may have been missed in the gap.
    ContactLost {
        /// Time of the last in-contact sample before the loss (s).
        t_s: f64,
        /// Time until contact came back (s).
        duration_s: f64,
    },
    /// The contact location jumped within the first samples of a contact, too early to be
    /// measured as a step: the part landed as it met the fence (it arrived within a fraction
    /// of a degree of its stable angle, or the sample rate is too low for the belt speed). No
    /// step is listed for it, and no force before it can be measured.
    JumpAtContactStart {
        /// Time (s).
        t_s: f64,
        /// Size of the jump (m, signed).
        jump_m: f64,
    },
    /// Samples with a NaN or infinite time or wrench component; they were skipped.
    NonFiniteSamples {
        /// How many.
        count: usize,
        /// 0-based index of the first in the stream.
        first_index: usize,
    },
    /// Samples with a wrench component beyond ±[`crate::observer::WRENCH_LIMIT`]; skipped.
    OutOfRangeSamples {
        /// How many.
        count: usize,
        /// 0-based index of the first in the stream.
        first_index: usize,
    },
    /// Samples whose time is earlier than the sample before; they were skipped.
    TimeWentBackwards {
        /// How many.
        count: usize,
        /// 0-based index of the first in the stream.
        first_index: usize,
        /// Its time (s).
        t_s: f64,
    },
    /// A gap in time between consecutive samples longer than `max_gap_s` (at least five sample
    /// periods): dropped samples.
    TimeGap {
        /// Time of the sample after the gap (s).
        t_s: f64,
        /// Length of the gap (s).
        gap_s: f64,
    },
    /// The part never pressed on the fence with at least `contact_force_n`.
    NoContact,
    /// The stream ended before a contact could be confirmed (it holds fewer samples than the
    /// smoothing window, or the part was pressing when it ended): too short to tell whether the
    /// part pressed; no "no contact" is reported.
    TooShort {
        /// Samples taken (skipped ones not counted).
        samples: usize,
        /// Samples in a row above the contact force that confirm a contact.
        needed: usize,
    },
    /// Consecutive samples with the same time stamp (a logger writing a sample twice, or a
    /// clock too coarse for the rate); they were kept.
    RepeatedTimes {
        /// How many samples repeat the time before them.
        count: usize,
        /// The first repeated time (s).
        t_s: f64,
    },
    /// The time stamps advance at a rate more than
    /// [`RATE_TOLERANCE`](crate::observer::RATE_TOLERANCE) away from the configured sample
    /// rate (a wrong `--rate-hz`, or a trace's sensor line that is not its own): every window
    /// of the detector is off by that factor, and so may be the reading.
    RateMismatch {
        /// The configured sample rate (Hz).
        configured_hz: f64,
        /// The rate of the time stamps: time steps over their total length, gaps left out
        /// (Hz).
        timestamps_hz: f64,
    },
    /// After landing, the contact stepped back the other way, by not much more than the
    /// landing's jump and within `rebound_s` (the part rocked back onto its last vertex, a rigid impact): the
    /// direction and the force before are the landing's.
    Rebound {
        /// Time of the rebound step (s).
        t_s: f64,
        /// Its jump (m, signed).
        jump_m: f64,
    },
    /// The reading is at the edge of what the stream can show (the paper's rule 1, §7.1.4: a
    /// landing edge at least ten times the contact uncertainty). Either the final landing's
    /// jump is under `threshold_m`, five contact-location uncertainties (eq. 6, scaled by the
    /// stream's own noise), or (`jump_m` = `None`) at the end of the push the noise kept
    /// jumps under `threshold_m` from being seen, more than `confident_jump_m`, or a push with
    /// no step jumped at contact start by less than the early-jump floor
    /// ([`EARLY_JUMP_FLOOR`](crate::detector::EARLY_JUMP_FLOOR) × `min_jump_m`, then
    /// `threshold_m`), too little to tell a landing there from the slip right after contact:
    /// "no step", or "no step after the last one", would be a guess.
    LowConfidence {
        /// Time of the landing, or of the last contact sample when no step was seen (s).
        t_s: f64,
        /// The landing's jump (m, signed), if there was one.
        jump_m: Option<f64>,
        /// The jump threshold (m).
        threshold_m: f64,
    },
    /// The push ended while a step was still in progress: the step is reported, the steady
    /// force after it is not.
    EndedDuringStep {
        /// Time of the unfinished step (s).
        t_s: f64,
    },
    /// The final step came too soon after contact began to measure the force before it.
    NoForceBeforeStep {
        /// Time of the step (s).
        t_s: f64,
    },
    /// The final step holds several sub-steps the same way, closer together than the
    /// detector's windows (an unstable edge's step and the landing, paper §7.1.3), with too few
    /// samples between the last two to read the force the part pressed with there: the
    /// direction stands; the force before the landing is not reported. (With enough samples
    /// between them it is read there and nothing is reported.)
    MergedSteps {
        /// Time of the step (s).
        t_s: f64,
        /// Sub-steps seen.
        parts: usize,
    },
    /// The force before the final step was not steady: at a rate whose sample period is
    /// longer than the guard time, one of its samples there strayed from their median by more
    /// than 12 % of it and five standard deviations of its noise (an impact just before, a
    /// contact dropout within a sample). No force before the step is reported; the direction
    /// stands.
    UnsteadyForce {
        /// Time of the step (s).
        t_s: f64,
        /// The largest distance of a sample from the median (N).
        stray_n: f64,
    },
    /// More steps than `max_steps`: only the latest are listed.
    TooManySteps {
        /// Steps left out.
        dropped: usize,
    },
    /// More event anomalies than `max_anomalies`: only the first are listed.
    TooManyAnomalies {
        /// Anomalies left out.
        dropped: usize,
    },
}

impl std::fmt::Display for Anomaly {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::StepsInBothDirections { cw, ccw } => {
                write!(
                    f,
                    "steps in both directions ({cw} cw, {ccw} ccw): no direction"
                )
            }
            Self::ContactLost { t_s, duration_s } => {
                write!(
                    f,
                    "contact lost at {t_s:.4} s for {:.1} ms",
                    duration_s * 1e3
                )
            }
            Self::JumpAtContactStart { t_s, jump_m } => write!(
                f,
                "the contact jumped {:+.2} mm at {t_s:.4} s, right as contact began (too early to measure as a step)",
                jump_m * 1e3
            ),
            Self::NonFiniteSamples { count, first_index } => {
                write!(
                    f,
                    "{count} sample(s) with NaN or infinity skipped (first: sample {first_index})"
                )
            }
            Self::OutOfRangeSamples { count, first_index } => {
                write!(
                    f,
                    "{count} sample(s) beyond ±1e6 N or N·m skipped (first: sample {first_index})"
                )
            }
            Self::TimeWentBackwards {
                count,
                first_index,
                t_s,
            } => write!(
                f,
                "time went backwards in {count} sample(s), skipped (first: sample {first_index} at {t_s} s)"
            ),
            Self::TimeGap { t_s, gap_s } => write!(
                f,
                "gap of {:.1} ms in the samples before {t_s:.4} s",
                gap_s * 1e3
            ),
            Self::NoContact => f.write_str("no contact: the part never pressed on the fence"),
            Self::TooShort { samples, needed } => write!(
                f,
                "too short to judge: {samples} sample(s), and a contact needs {needed} in a row to be confirmed"
            ),
            Self::RepeatedTimes { count, t_s } => write!(
                f,
                "{count} sample(s) repeat the time stamp before them (first at {} s)",
                fo_geom::number::short(*t_s)
            ),
            Self::RateMismatch {
                configured_hz,
                timestamps_hz,
            } => write!(
                f,
                "the time stamps advance at {} Hz, not the {} Hz the sample rate says: every window is off by that factor",
                fo_geom::number::short(fo_geom::number::round_significant(*timestamps_hz, 4)),
                fo_geom::number::short(*configured_hz)
            ),
            Self::Rebound { t_s, jump_m } => write!(
                f,
                "rebound of {:+.2} mm at {t_s:.4} s after landing (the part rocked back; direction from the landing)",
                jump_m * 1e3
            ),
            Self::LowConfidence {
                t_s,
                jump_m: Some(j),
                threshold_m,
            } => write!(
                f,
                "low confidence: the landing at {t_s:.4} s jumped {:+.2} mm, under five contact uncertainties ({:.2} mm)",
                j * 1e3,
                threshold_m * 1e3
            ),
            Self::LowConfidence {
                t_s,
                jump_m: None,
                threshold_m,
            } => write!(
                f,
                "low confidence: up to {t_s:.4} s the noise hid jumps under {:.2} mm",
                threshold_m * 1e3
            ),
            Self::EndedDuringStep { t_s } => {
                write!(f, "the push ended during the step at {t_s:.4} s")
            }
            Self::NoForceBeforeStep { t_s } => {
                write!(
                    f,
                    "the step at {t_s:.4} s came too soon after contact to measure the force before it"
                )
            }
            Self::MergedSteps { t_s, parts } => write!(
                f,
                "the step at {t_s:.4} s holds {parts} steps too close together to tell apart: no force before the landing"
            ),
            Self::UnsteadyForce { t_s, stray_n } => write!(
                f,
                "the force before the step at {t_s:.4} s was not steady (a sample {stray_n:.4} N off the others): no force before the landing"
            ),
            Self::TooManySteps { dropped } => {
                write!(f, "too many steps: the first {dropped} are not listed")
            }
            Self::TooManyAnomalies { dropped } => {
                write!(f, "too many anomalies: {dropped} more not listed")
            }
        }
    }
}

/// What one push tells: the reading a plan branches on (direction and force), with the
/// evidence behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Rotation direction when at least one step was seen and all steps agree; `None` for "no
    /// step" (the part met the fence flat) or for steps in both directions (an anomaly).
    pub direction: Option<Rotation>,
    /// Force the part pressed with just before the final step, before the landing transient
    /// (paper §8.4; compare with the ideal force) (N).
    pub force_before_step_n: Option<f64>,
    /// Mean steady force after the final step has settled, or over the whole settled contact
    /// when there was no step; ≈ μ·m·g for a translating part (N).
    pub force_after_n: Option<f64>,
    /// Every step, in order; for a part with unstable edges several in the same direction, the
    /// last one the stable edge (paper §7.1.3).
    pub steps: Vec<Step>,
    /// Everything doubtful in the data.
    pub anomalies: Vec<Anomaly>,
}

impl Observation {
    /// The final step (the stable edge landing), if any.
    #[must_use]
    pub fn final_step(&self) -> Option<&Step> {
        self.steps.last()
    }

    /// Whether the push showed no step and nothing doubtful: the part met the fence flat.
    #[must_use]
    pub fn is_flat(&self) -> bool {
        self.steps.is_empty() && self.anomalies.is_empty()
    }
}
