//! The simulated push-align cell (DESIGN.md "Closed-loop trials", paper §8): its imperfections
//! ([`CellConfig`], with the `ideal` and `paper` presets and TOML cell files) and
//! [`SimulatedCell`], the rapier cell that implements [`fo_plan::Cell`]: the manipulator turns
//! the part with its own error, the belt pushes it into the fence, fo-sense reads the simulated
//! wrench stream.

use std::fmt;
use std::path::Path;

use fo_geom::angle::wrap_2pi;
use fo_geom::{Mechanics, Part, Rotation};
use fo_plan::{Cell, FailedPush, PushCommand, Reading, SensorKind};
use fo_sense::{Anomaly, FtSensor, Observation, SenseConfig, observe};
use serde::{Deserialize, Serialize};

use crate::config::{BeltSurface, SimConfig};
use crate::error::SimError;
use crate::push::{Pusher, TimedPose};
use crate::rng::Rng;

/// A named cell: `ideal` (nothing imperfect) or `paper` (the §8 testbed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CellPreset {
    /// No noise, exact rotations and placement, nominal friction and pressure, no added mass.
    Ideal,
    /// The paper's testbed (§8.1–8.3): an ATI 15/50 (0.04 N counts), 2 kg added to the part,
    /// μ varying ±20 % along the belt (0.30–0.44 around 0.37, so from push to push too),
    /// support pressure ±20 % off the model, rotation error σ 1°, placement σ 2 mm, one pick in
    /// a hundred failing and one push in a hundred with a conveyor jerk.
    Paper,
}

impl CellPreset {
    /// `"ideal"` or `"paper"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Paper => "paper",
        }
    }
}

impl fmt::Display for CellPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The cell's imperfections, each seeded from the trial's seed. Units are in the field names;
/// defaults are those of [`CellPreset::Ideal`] ([`CellConfig::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellConfig {
    /// Belt speed (m/s), positive. Default 0.015.
    pub belt_speed_m_s: f64,
    /// μ scaled per push by a factor drawn uniformly in 1 ± this, in [0, 1). Default 0.
    pub friction_push_spread: f64,
    /// μ varying along the belt by ± this, in [0, 1) (see [`BeltSurface`]). Default 0.
    pub friction_belt_spread: f64,
    /// Knot spacing of the variation along the belt (m). Default 0.03.
    pub friction_wavelength_m: f64,
    /// Relative deviation of the support pressure from the model's, in [0, 1). Default 0.
    pub pressure_deviation: f64,
    /// Mass added on top of the part, centred on its centre of mass (kg), ≥ 0 (the paper's
    /// 2 kg). Plans are made for the loaded part. Default 0.
    pub added_mass_kg: f64,
    /// The F/T sensor. Default [`FtSensor::ideal`].
    pub sensor: FtSensor,
    /// Standard deviation of the manipulator's rotation error (degrees), ≥ 0, on every push but
    /// the first. Default 0.
    pub rotation_sigma_deg: f64,
    /// Standard deviation of where across the belt the part is put down (mm), ≥ 0.
    /// Default 0.
    pub placement_sigma_mm: f64,
    /// Probability that a pick fails, in [0, 1] (every push but the first, which pushes the
    /// part as it arrives). Default 0.
    pub pick_failure_probability: f64,
    /// Probability that a push has a conveyor jerk, in [0, 1]: the belt's controller jerks and
    /// the F/T sensor rings (a damped 25 Hz oscillation for 0.1 s) at a random moment of the
    /// contact (paper §8.3's one failure). Default 0.
    pub jerk_probability: f64,
    /// Amplitude of that ringing on f_x and f_y (N), ≥ 0; on m_z it is this times 30 mm.
    /// Default 1.
    pub jerk_force_n: f64,
    /// Standard deviation of a diameter sensor's width reading (mm), ≥ 0. Default 0.
    pub width_noise_mm: f64,
    /// Where the part's centre of mass really is, this far from the one its file gives (mm,
    /// part frame; each component within ±100 mm, and inside the hull): the cell pushes that
    /// part, while plans are made for the file's. A plan for a centre-of-mass range
    /// (`fo plan --uncertainty`) holds for it where it lies in the range. Default `[0, 0]`.
    #[serde(deserialize_with = "pair")]
    pub center_of_mass_offset_mm: [f64; 2],
}

/// An `[x, y]` pair, refusing any other number of elements.
fn pair<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let values = Vec::<f64>::deserialize(d)?;
    match values[..] {
        [x, y] => Ok([x, y]),
        _ => Err(serde::de::Error::invalid_length(
            values.len(),
            &"an array of two numbers [x, y]",
        )),
    }
}

impl Default for CellConfig {
    fn default() -> Self {
        Self::preset(CellPreset::Ideal)
    }
}

/// Fastest belt simulated (m/s): pushes stay quasi-static well below it.
const MAX_BELT_SPEED_M_S: f64 = 0.2;

/// The slowest belt accepted (m/s): 0.1 mm/s; slower, a push takes hours of simulated time
/// and never settles in the trial's time.
const MIN_BELT_SPEED_M_S: f64 = 1e-4;
/// Longest sensor filter accepted in a cell (s).
const MAX_FILTER_S: f64 = 0.05;

/// Ringing of the sensor after a conveyor jerk: frequency (Hz) and decay time (s).
const JERK_FREQUENCY_HZ: f64 = 25.0;
const JERK_DECAY_S: f64 = 0.1;
const JERK_ARM_M: f64 = 0.03;

impl CellConfig {
    /// The preset's settings.
    #[must_use]
    pub fn preset(preset: CellPreset) -> Self {
        let ideal = Self {
            belt_speed_m_s: 0.015,
            friction_push_spread: 0.0,
            friction_belt_spread: 0.0,
            friction_wavelength_m: 0.03,
            pressure_deviation: 0.0,
            added_mass_kg: 0.0,
            sensor: FtSensor::ideal(),
            rotation_sigma_deg: 0.0,
            placement_sigma_mm: 0.0,
            pick_failure_probability: 0.0,
            jerk_probability: 0.0,
            jerk_force_n: 1.0,
            width_noise_mm: 0.0,
            center_of_mass_offset_mm: [0.0, 0.0],
        };
        match preset {
            CellPreset::Ideal => ideal,
            CellPreset::Paper => Self {
                // §8.2: μ ranged over 0.30–0.44 during one 50 s push, i.e. along the belt;
                // pushes see different stretches of it.
                friction_push_spread: 0.0,
                friction_belt_spread: 0.2,
                pressure_deviation: 0.2,
                added_mass_kg: 2.0,
                sensor: FtSensor::ati_15_50(),
                rotation_sigma_deg: 1.0,
                placement_sigma_mm: 2.0,
                pick_failure_probability: 0.01,
                jerk_probability: 0.01,
                jerk_force_n: 1.0,
                width_noise_mm: 0.1,
                ..ideal
            },
        }
    }

    /// Parses a cell file: TOML with the fields of [`CellConfig`] and an optional
    /// `preset = "ideal" | "paper"` the other fields override (default `ideal`); a `[sensor]`
    /// table overrides the preset's sensor field by field. `origin` names the file in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, SimError> {
        let bad = |why: String| SimError::CellFile {
            file: origin.to_owned(),
            why,
        };
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| bad(e.message().to_owned() + &line_of(text, e.span())))?;
        let preset = match table.remove("preset") {
            None => CellPreset::Ideal,
            Some(v) => v
                .try_into()
                .map_err(|_| bad("field `preset`: expected \"ideal\" or \"paper\"".to_owned()))?,
        };
        let mut base =
            toml::Table::try_from(Self::preset(preset)).map_err(|e| bad(e.to_string()))?;
        for (key, value) in table {
            match (base.get_mut(&key), value) {
                (Some(toml::Value::Table(into)), toml::Value::Table(from)) => into.extend(from),
                (_, value) => {
                    base.insert(key, value);
                }
            }
        }
        // Read back from text, so that a bad value's error points at its key.
        let merged = toml::to_string(&base).map_err(|e| bad(e.to_string()))?;
        let config: Self = toml::from_str(&merged).map_err(|e| bad(field_error(&merged, &e)))?;
        config.validate().map_err(|e| bad(e.to_string()))?;
        Ok(config)
    }

    /// Reads a cell file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        // A cell file is a few lines: one that never ends (a link to /dev/zero) is refused.
        let mut text = String::new();
        let read = std::fs::File::open(path).and_then(|f| {
            std::io::Read::read_to_string(
                &mut std::io::Read::take(f, MAX_CELL_FILE_BYTES + 1),
                &mut text,
            )
        });
        read.map_err(|e| SimError::CellFile {
            file: origin.clone(),
            why: e.to_string(),
        })?;
        if text.len() as u64 > MAX_CELL_FILE_BYTES {
            return Err(SimError::CellFile {
                file: origin,
                why: "more than 1 MiB: not a cell file".to_owned(),
            });
        }
        Self::from_toml_str(&text, &origin)
    }

    /// Checks every field against the range the simulation is meaningful in; the error names
    /// the first bad one.
    pub fn validate(&self) -> Result<(), SimError> {
        let check = |field: &'static str, value: f64, ok: bool, why: &'static str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SimError::InvalidConfig { field, value, why })
            }
        };
        let v = self.belt_speed_m_s;
        check(
            "belt_speed_m_s",
            v,
            (MIN_BELT_SPEED_M_S..=MAX_BELT_SPEED_M_S).contains(&v),
            "must be a speed in [0.0001, 0.2] m/s (quasi-static pushing that settles)",
        )?;
        for (field, v) in [
            ("friction_push_spread", self.friction_push_spread),
            ("friction_belt_spread", self.friction_belt_spread),
            ("pressure_deviation", self.pressure_deviation),
        ] {
            check(field, v, (0.0..1.0).contains(&v), "must be in [0, 1)")?;
        }
        let v = self.friction_wavelength_m;
        check(
            "friction_wavelength_m",
            v,
            (0.001..=1.0).contains(&v),
            "must be between 0.001 and 1 m",
        )?;
        for (field, v, max, why) in [
            (
                "added_mass_kg",
                self.added_mass_kg,
                1000.0,
                "must be between 0 and 1000 kg",
            ),
            (
                "rotation_sigma_deg",
                self.rotation_sigma_deg,
                90.0,
                "must be between 0 and 90°",
            ),
            (
                "placement_sigma_mm",
                self.placement_sigma_mm,
                100.0,
                "must be between 0 and 100 mm",
            ),
            (
                "jerk_force_n",
                self.jerk_force_n,
                1000.0,
                "must be between 0 and 1000 N",
            ),
            (
                "width_noise_mm",
                self.width_noise_mm,
                10.0,
                "must be between 0 and 10 mm",
            ),
        ] {
            check(field, v, (0.0..=max).contains(&v), why)?;
        }
        for (field, v) in [
            ("pick_failure_probability", self.pick_failure_probability),
            ("jerk_probability", self.jerk_probability),
        ] {
            check(
                field,
                v,
                (0.0..=1.0).contains(&v),
                "must be a probability in [0, 1]",
            )?;
        }
        for v in self.center_of_mass_offset_mm {
            check(
                "center_of_mass_offset_mm",
                v,
                v.abs() <= 100.0,
                "must be within ±100 mm on each axis",
            )?;
        }
        self.sensor
            .validate()
            .map_err(|e| SimError::Sensor(e.into()))?;
        let rate = self.sensor.sample_rate_hz;
        let physics_hz = 1.0 / SimConfig::default().time_step_s;
        check(
            "sensor.sample_rate_hz",
            rate,
            rate <= physics_hz + 1e-9,
            "must not exceed the simulation's 1000 Hz physics rate",
        )?;
        let filter = self.sensor.filter_s;
        check(
            "sensor.filter_s",
            filter,
            filter <= MAX_FILTER_S,
            "must be at most 0.05 s (a longer filter smears the landing step away)",
        )
    }

    /// The nominal simulated world of this cell (its belt speed and sensor; each push varies
    /// the belt's surface, the start and the noise around it).
    #[must_use]
    pub fn sim_config(&self) -> SimConfig {
        SimConfig::default()
            .belt_speed_m_s(self.belt_speed_m_s)
            .sensor(self.sensor.clone())
    }

    /// Whether the cell pushes the part with its centre of mass moved
    /// ([`CellConfig::center_of_mass_offset_mm`] is not zero).
    #[must_use]
    pub fn moves_center_of_mass(&self) -> bool {
        self.center_of_mass_offset_mm != [0.0, 0.0]
    }

    /// The part the cell really pushes: the part as it carries it ([`CellConfig::loaded_part`])
    /// with its centre of mass moved by [`CellConfig::center_of_mass_offset_mm`]; the part
    /// itself without an offset. Fails where the moved centre of mass leaves the hull.
    pub fn true_part(&self, loaded: &Part) -> Result<Part, SimError> {
        if !self.moves_center_of_mass() {
            return Ok(loaded.clone());
        }
        let [x, y] = self.center_of_mass_offset_mm;
        let mut spec = loaded.to_spec();
        spec.center_of_mass_m = Some(loaded.center_of_mass() + nalgebra::Vector2::new(x, y) * 1e-3);
        Part::new(spec).map_err(|_| SimError::InvalidConfig {
            field: "center_of_mass_offset_mm",
            value: x.hypot(y),
            why: "moves the centre of mass out of the part",
        })
    }

    /// The part as the cell carries it: with the added mass (same outline, centre of mass and
    /// friction; its support pressure and inertia scale with the total mass).
    pub fn loaded_part(&self, part: &Part) -> Result<Part, SimError> {
        if self.added_mass_kg == 0.0 {
            return Ok(part.clone());
        }
        let mut spec = part.to_spec();
        spec.mass_kg += self.added_mass_kg;
        spec.center_of_mass_m = Some(part.center_of_mass());
        Part::new(spec).map_err(SimError::Part)
    }
}

/// A deserialisation error of the merged cell text as "field `table.key`: message".
fn field_error(text: &str, e: &toml::de::Error) -> String {
    let Some(span) = e.span() else {
        return e.message().to_owned();
    };
    let start = text[..span.start.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let line = text[start..].lines().next().unwrap_or("");
    let key = line.split('=').next().unwrap_or("").trim();
    let table = text[..start]
        .lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix('[')?.strip_suffix(']'))
        .map_or_else(String::new, |t| format!("{t}."));
    format!("field `{table}{key}`: {}", e.message())
}

fn line_of(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    span.map_or_else(String::new, |s| {
        let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
        format!(" (line {line})")
    })
}

/// Why a simulated push gave no reading.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum CellFailure {
    /// The manipulator failed to pick the part up.
    #[error("the pick failed")]
    PickFailed,
    /// The sensed push cannot be trusted: steps both ways, contact lost, no force before the
    /// step where the plan needs one, or no contact at all.
    #[error("sensing anomaly: {}", anomalies.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    SensingAnomaly {
        /// What fo-sense reported.
        anomalies: Vec<Anomaly>,
    },
    /// The part did not settle on the fence within the time limit.
    #[error("the part did not settle on the fence")]
    DidNotSettle,
    /// The simulation failed otherwise.
    #[error("simulation failed")]
    Sim(#[source] SimError),
}

/// The truth of one simulated push, kept beside the reading the plan saw.
#[derive(Debug, Clone, PartialEq)]
pub struct PushTruth {
    /// The rotation the plan asked for (degrees).
    pub rotate_ccw_deg: f64,
    /// The rotation the manipulator applied (degrees).
    pub applied_ccw_deg: f64,
    /// Facing angle the push started from (rad).
    pub facing_rad: f64,
    /// The state the part came to rest on (`None` when the push failed before that).
    pub true_state: Option<usize>,
    /// How the part really turned.
    pub direction_true: Option<Rotation>,
    /// The observation fo-sense made of the stream (`None` when the push failed before).
    pub observation: Option<Observation>,
    /// Whether a conveyor jerk happened in this push.
    pub jerked: bool,
    /// Simulated time of the push (s).
    pub sim_time_s: f64,
    /// The sensor stream and the part's poses, when the cell records
    /// ([`SimulatedCell::recording`]; `None` otherwise, or when the push failed before).
    pub recording: Option<PushRecording>,
}

/// What a recording cell keeps of one push: what its sensor reported and where the part was.
#[derive(Debug, Clone, PartialEq)]
pub struct PushRecording {
    /// The sensor samples as the sensor reported them (noise, bias, quantisation and a jerk's
    /// ringing included), time since the push began: the stream the reading came from.
    pub samples: Vec<fo_sense::WrenchSample>,
    /// The part's true pose over the push ([`crate::push::POSE_PERIOD_S`] apart).
    pub poses: Vec<TimedPose>,
}

/// Largest cell file read (bytes).
pub const MAX_CELL_FILE_BYTES: u64 = 1 << 20;

/// The rapier cell: one part, pushed again and again as a plan says.
#[derive(Debug)]
pub struct SimulatedCell {
    /// The part's pusher in the cell's nominal world; each push varies it.
    pusher: Pusher,
    cell: CellConfig,
    reads: SensorKind,
    rng: Rng,
    facing_rad: f64,
    record: bool,
    /// The truth of every push so far, in order.
    pub truth: Vec<PushTruth>,
}

impl SimulatedCell {
    /// A cell carrying the part of `mechanics` (the loaded part, see
    /// [`CellConfig::loaded_part`]) at facing angle `facing_rad`, for a plan that reads `reads`,
    /// its randomness from `seed`.
    pub fn new(
        mechanics: &Mechanics,
        cell: &CellConfig,
        reads: SensorKind,
        facing_rad: f64,
        seed: u64,
    ) -> Result<Self, SimError> {
        cell.validate()?;
        Ok(Self {
            pusher: Pusher::new(mechanics, &cell.sim_config())?,
            cell: cell.clone(),
            reads,
            rng: Rng::new(seed),
            facing_rad: wrap_2pi(facing_rad),
            record: false,
            truth: Vec::new(),
        })
    }

    /// This cell, keeping each push's sensor stream and poses in its truth
    /// ([`PushTruth::recording`]) for a log.
    #[must_use]
    pub fn recording(mut self) -> Self {
        self.record = true;
        self
    }

    /// The part's facing angle now (rad).
    #[must_use]
    pub fn facing_rad(&self) -> f64 {
        self.facing_rad
    }

    /// The stable state the part lies on after the last push that moved it (a failed pick
    /// leaves it where it was).
    #[must_use]
    pub fn true_state(&self) -> Option<usize> {
        self.truth.iter().rev().find_map(|t| t.true_state)
    }

    fn simulate(&mut self, truth: &mut PushTruth) -> Result<Reading, CellFailure> {
        let c = &self.cell;
        let mut config = self.pusher.config().clone();
        config.noise_seed = self.rng.next_u64();
        config.start_y_m = c.placement_sigma_mm * 1e-3 * self.rng.normal();
        config.belt = BeltSurface {
            friction_scale: 1.0 + c.friction_push_spread * self.rng.symmetric(),
            friction_spread: c.friction_belt_spread,
            friction_wavelength_m: c.friction_wavelength_m,
            pressure_deviation: c.pressure_deviation,
        };
        let jerk = self.rng.uniform() < c.jerk_probability;
        let jerk_at = self.rng.uniform();
        let report = match self.pusher.push_with(truth.facing_rad, &config) {
            Ok(r) => r,
            Err(SimError::DidNotSettle { limit_s }) => {
                truth.sim_time_s = limit_s;
                return Err(CellFailure::DidNotSettle);
            }
            Err(e) => return Err(CellFailure::Sim(e)),
        };
        truth.true_state = Some(report.final_state);
        truth.direction_true = report.direction_true;
        truth.sim_time_s = report.sim_time_s;
        // The part lies with its edge flush on the fence: its facing angle is the state's ψ.
        // (The simulation stops within a few tenths of a degree of it, the contact's allowed
        // penetration over a short edge; a rigid fence leaves none, and plans of parts with
        // many small facets have margins below a tenth of a degree.)
        self.facing_rad = report.psi_rad;
        let mut samples = report.samples;
        let observation = if jerk {
            truth.jerked = true;
            let sense = self.pusher.sense_config();
            ring(&mut samples, jerk_at, c.jerk_force_n, sense);
            observe(&samples, sense).map_err(|e| CellFailure::Sim(SimError::Sense(e.into())))?
        } else {
            report.observation
        };
        if self.record {
            truth.recording = Some(PushRecording {
                samples,
                poses: report.poses,
            });
        }
        truth.observation = Some(observation.clone());
        let untrusted = observation.anomalies.iter().any(|a| {
            matches!(
                a,
                Anomaly::StepsInBothDirections { .. }
                    | Anomaly::LowConfidence { .. }
                    | Anomaly::NoContact
                    | Anomaly::ContactLost { .. }
                    | Anomaly::EndedDuringStep { .. }
            )
        }) || (observation.direction.is_none()
            && observation.steps.len() > rebounds(&observation));
        let needs_force = self.reads == SensorKind::Force && observation.direction.is_some();
        if untrusted || (needs_force && observation.force_before_step_n.is_none()) {
            return Err(CellFailure::SensingAnomaly {
                anomalies: observation.anomalies,
            });
        }
        let mut reading = Reading::from(&observation);
        if self.reads == SensorKind::Diameter {
            let width_m = self.pusher.model().width(self.facing_rad);
            reading = reading.with_width_mm(width_m * 1e3 + c.width_noise_mm * self.rng.normal());
        }
        Ok(reading)
    }
}

/// The steps of an observation that are rebounds after a landing.
fn rebounds(observation: &Observation) -> usize {
    observation
        .anomalies
        .iter()
        .filter(|a| matches!(a, Anomaly::Rebound { .. }))
        .count()
}

impl Cell for SimulatedCell {
    type Failure = CellFailure;

    fn push(&mut self, command: &PushCommand) -> Result<Reading, CellFailure> {
        // The first push is of the part as it arrives on the belt: nothing picks or turns it.
        let handled = !self.truth.is_empty();
        let error_deg = self.cell.rotation_sigma_deg * self.rng.normal();
        let applied = command.rotate_ccw_deg + if handled { error_deg } else { 0.0 };
        // DESIGN.md: an action θ turns the part CCW, so the push starts at φ − θ.
        let mut truth = PushTruth {
            rotate_ccw_deg: command.rotate_ccw_deg,
            applied_ccw_deg: applied,
            facing_rad: wrap_2pi(self.facing_rad - applied.to_radians()),
            true_state: None,
            direction_true: None,
            observation: None,
            jerked: false,
            sim_time_s: 0.0,
            recording: None,
        };
        let pick_fails = self.rng.uniform() < self.cell.pick_failure_probability;
        let result = if handled && pick_fails {
            Err(CellFailure::PickFailed)
        } else {
            self.simulate(&mut truth)
        };
        self.truth.push(truth);
        result
    }

    /// A failed pick leaves the part where it was; a sensing anomaly comes after the push, so
    /// the part lies where the push took it; a part that did not settle is lost.
    fn failed_push(&self, failure: &CellFailure) -> FailedPush {
        match failure {
            CellFailure::PickFailed => FailedPush::NotMade,
            CellFailure::SensingAnomaly { .. } => FailedPush::Unread,
            CellFailure::DidNotSettle | CellFailure::Sim(_) => FailedPush::Unknown,
        }
    }
}

/// Adds the ringing of a jerked sensor to a stream: a damped oscillation on f_x, f_y and m_z
/// starting at fraction `at` of the contact.
fn ring(samples: &mut [fo_sense::WrenchSample], at: f64, amplitude_n: f64, sense: &SenseConfig) {
    let on = sense.contact_on_n();
    let contact: Vec<usize> = (0..samples.len())
        .filter(|&k| samples[k].force_n.x >= on)
        .collect();
    let (Some(&first), Some(&last)) = (contact.first(), contact.last()) else {
        return;
    };
    let t0 = samples[first].t_s + at * (samples[last].t_s - samples[first].t_s);
    let w = std::f64::consts::TAU * JERK_FREQUENCY_HZ;
    for s in samples.iter_mut().filter(|s| s.t_s >= t0) {
        let dt = s.t_s - t0;
        let a = amplitude_n * (-dt / JERK_DECAY_S).exp();
        if a < 1e-6 * amplitude_n {
            break;
        }
        s.force_n.x += a * (w * dt).sin();
        s.force_n.y += 0.5 * a * (w * dt + 1.0).sin();
        s.torque_nm.z += a * JERK_ARM_M * (w * dt + 2.0).sin();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_files_override_a_preset_and_name_bad_fields() {
        let c = CellConfig::from_toml_str(
            "preset = \"paper\"\nrotation_sigma_deg = 0.5\n[sensor]\nsample_rate_hz = 500.0\n",
            "c.toml",
        )
        .unwrap();
        assert_eq!(c.rotation_sigma_deg, 0.5);
        assert_eq!(c.added_mass_kg, 2.0);
        assert_eq!(c.sensor.sample_rate_hz, 500.0);
        assert_eq!(c.sensor.force_resolution_n, Some(0.04));
        for (text, want) in [
            ("rotation_sigma_deg = -1.0\n", "rotation_sigma_deg"),
            ("rotaton_sigma_deg = 1.0\n", "rotaton_sigma_deg"),
            ("preset = \"lab\"\n", "preset"),
            ("[sensor]\nsample_rate_hz = 0.0\n", "sensor.sample_rate_hz"),
            ("jerk_probability = 2.0\n", "jerk_probability"),
            ("belt_speed_m_s = \"fast\"\n", "belt_speed_m_s"),
            ("belt_speed_m_s = 1e-300\n", "belt_speed_m_s"),
            (
                "[sensor]\nforce_bias_n = [1e300, 0, 0]\n",
                "sensor.force_bias_n",
            ),
        ] {
            let err = CellConfig::from_toml_str(text, "c.toml")
                .unwrap_err()
                .to_string();
            assert!(err.starts_with("c.toml: "), "{err}");
            assert!(err.contains(want), "{err} lacks {want}");
        }
    }

    #[test]
    fn presets_are_valid_and_ideal_is_the_default() {
        assert!(CellConfig::preset(CellPreset::Paper).validate().is_ok());
        assert_eq!(CellConfig::default(), CellConfig::preset(CellPreset::Ideal));
    }
}
