//! MCAP logs of the cell (DESIGN.md "MCAP logs"): every sensor sample on `/fo/wrench`, the
//! part's true pose on `/fo/part_pose` and `/tf`, the static frames on `/tf_static`, the belt,
//! fence and part on `/fo/scene`, and one `/fo/push` event per push, in ROS 2 form through
//! fo-mcap. Time is simulated time from [`LOG_EPOCH_NS`]: each push's samples keep their own
//! spacing, pushes follow each other [`HANDLING_S`] apart (the manipulator's turn, when the
//! sensor records nothing), trials [`BETWEEN_TRIALS_S`] apart.
//!
//! The file's `fo` metadata record describes the sensor as the CSV trace's `# sensor:` line
//! does (`sensor`: the [`fo_sense::FtSensor`] as JSON) and the smallest landing jump the cell's detector
//! was set for (`smallest_jump_m`), so that `fo sense` reads the log exactly as the cell did.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;

use fo_geom::{Mechanics, Part, Rotation};
use fo_mcap::{
    Channel, Color, Cube, Durability, EventDirection, Header, LogSummary, LogWriter, PoseStamped,
    PushEvent, SceneEntity, SceneUpdate, TfMessage, Time, TransformStamped, TriangleList,
    WrenchStamped,
};
use fo_plan::{PushCommand, Reading};
use fo_sense::{SenseConfig, WrenchSample};
use nalgebra::{Point2, Point3, Rotation2, UnitQuaternion, Vector3};

use crate::cell::{CellConfig, PushRecording, PushTruth};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::push::{PushReport, Pusher, TimedPose};
use crate::trials::TrialRun;

/// The log's time zero: 2026-01-01T00:00:00Z (ns since the Unix epoch).
pub const LOG_EPOCH_NS: u64 = 1_767_225_600 * 1_000_000_000;
/// Time between the end of one push and the start of the next (s).
pub const HANDLING_S: f64 = 1.0;
/// Time between the end of one trial and the start of the next (s).
pub const BETWEEN_TRIALS_S: f64 = 2.0;
/// Height of the part's prism in the scene (m).
const PRISM_HEIGHT_M: f64 = 0.01;
/// Outlines with more vertices are drawn as their convex hull (the ear clipping is quadratic).
const MAX_DRAWN_VERTICES: usize = 4096;

/// Frame names.
const WORLD: &str = "world";
const SENSOR: &str = "ft_sensor";
const BELT: &str = "belt";
const PART: &str = "part";

/// One push of a plan run, as the log records it.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedPush {
    /// The push the plan asked for (rotation, margin, states before).
    pub command: PushCommand,
    /// The reading the plan saw (`None` when the cell failed).
    pub reading: Option<Reading>,
    /// Branch taken (`None`: none).
    pub branch: Option<usize>,
    /// States the part may be in after the push.
    pub states_after: Vec<usize>,
    /// The simulation's truth of the push, with its recording; its true state is the plan's id
    /// (`None` where the plan has no state at that stable angle).
    pub truth: PushTruth,
}

/// An MCAP log of the cell being written.
pub struct CellLog {
    writer: LogWriter<BufWriter<File>>,
    wrench: Channel<WrenchStamped>,
    pose: Channel<PoseStamped>,
    tf: Channel<TfMessage>,
    push: Channel<PushEvent>,
    clock_ns: u64,
    com_m: Point2<f64>,
}

impl std::fmt::Debug for CellLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CellLog")
            .field("clock_ns", &self.clock_ns)
            .finish_non_exhaustive()
    }
}

fn log_error(e: fo_mcap::LogError) -> SimError {
    SimError::Log(Arc::new(e))
}

impl CellLog {
    /// A log at `path` of trials in the cell `cell` carrying the part of `mechanics`.
    pub fn for_cell(
        path: impl AsRef<Path>,
        mechanics: &Mechanics,
        cell: &CellConfig,
    ) -> Result<Self, SimError> {
        let config = cell.sim_config();
        let sense = SenseConfig::for_part(cell.sensor.clone(), mechanics.push_model());
        Self::create(path, mechanics.part(), &config, &sense)
    }

    /// A log at `path` of the pushes of `pusher`.
    pub fn for_pusher(path: impl AsRef<Path>, pusher: &Pusher) -> Result<Self, SimError> {
        Self::create(path, pusher.part(), pusher.config(), pusher.sense_config())
    }

    fn create(
        path: impl AsRef<Path>,
        part: &Part,
        config: &SimConfig,
        sense: &SenseConfig,
    ) -> Result<Self, SimError> {
        let mut writer = LogWriter::create(path).map_err(log_error)?;
        let mut meta = BTreeMap::new();
        let sensor_json = serde_json::to_string(&sense.sensor)
            .map_err(|e| log_error(std::io::Error::other(e).into()))?;
        meta.insert("sensor".to_owned(), sensor_json);
        if let Some(j) = sense.smallest_jump_m {
            meta.insert("smallest_jump_m".to_owned(), format!("{j:e}"));
        }
        meta.insert("part".to_owned(), part.name().to_owned());
        writer.metadata("fo", meta).map_err(log_error)?;
        let wrench = writer
            .channel("/fo/wrench", Durability::Volatile)
            .map_err(log_error)?;
        let pose = writer
            .channel("/fo/part_pose", Durability::Volatile)
            .map_err(log_error)?;
        let tf = writer
            .channel("/tf", Durability::Volatile)
            .map_err(log_error)?;
        let tf_static = writer
            .channel::<TfMessage>("/tf_static", Durability::TransientLocal)
            .map_err(log_error)?;
        let scene = writer
            .channel::<SceneUpdate>("/fo/scene", Durability::TransientLocal)
            .map_err(log_error)?;
        let push = writer
            .channel("/fo/push", Durability::Volatile)
            .map_err(log_error)?;
        let t0 = LOG_EPOCH_NS;
        writer
            .write(&tf_static, t0, &static_frames(t0, config))
            .map_err(log_error)?;
        writer
            .write(&scene, t0, &scene_of(t0, part, config))
            .map_err(log_error)?;
        Ok(Self {
            writer,
            wrench,
            pose,
            tf,
            push,
            clock_ns: t0,
            com_m: part.center_of_mass(),
        })
    }

    /// Writes one trial: each of its pushes' streams, poses and event.
    pub fn write_trial(&mut self, run: &TrialRun, pushes: &[LoggedPush]) -> Result<(), SimError> {
        for (k, p) in pushes.iter().enumerate() {
            let event = PushEvent {
                header: Header::default(),
                trial: u32::try_from(run.trial).unwrap_or(u32::MAX),
                push: u32::try_from(k + 1).unwrap_or(u32::MAX),
                planned_rotation_deg: p.command.rotate_ccw_deg,
                applied_rotation_deg: p.truth.applied_ccw_deg,
                margin_deg: p.command.margin_deg,
                states_before: ids(&p.command.states),
                direction: direction(p.reading.and_then(|r| r.direction)),
                force_n: p.reading.and_then(|r| r.force_n).unwrap_or(f64::NAN),
                width_mm: p.reading.and_then(|r| r.width_mm).unwrap_or(f64::NAN),
                anomalies: p
                    .truth
                    .observation
                    .iter()
                    .flat_map(|o| o.anomalies.iter().map(ToString::to_string))
                    .collect(),
                branch: p.branch.and_then(|b| i32::try_from(b).ok()).unwrap_or(-1),
                states_after: ids(&p.states_after),
                true_state: p
                    .truth
                    .true_state
                    .and_then(|s| i32::try_from(s).ok())
                    .unwrap_or(-1),
                true_direction: direction(p.truth.direction_true),
            };
            let empty = PushRecording {
                samples: Vec::new(),
                poses: Vec::new(),
            };
            let recording = p.truth.recording.as_ref().unwrap_or(&empty);
            self.write_push_stream(recording, p.truth.sim_time_s, event)?;
        }
        self.clock_ns += seconds_ns(BETWEEN_TRIALS_S - HANDLING_S);
        Ok(())
    }

    /// Writes one push of `fo push`: its stream, poses and an event with the reading (trial
    /// 0, push 1, no plan: no rotation, no branch).
    pub fn write_report(&mut self, report: &PushReport) -> Result<(), SimError> {
        let o = &report.observation;
        let event = PushEvent {
            header: Header::default(),
            trial: 0,
            push: 1,
            planned_rotation_deg: 0.0,
            applied_rotation_deg: 0.0,
            margin_deg: f64::NAN,
            states_before: Vec::new(),
            direction: direction(o.direction),
            force_n: o.force_before_step_n.unwrap_or(f64::NAN),
            width_mm: f64::NAN,
            anomalies: o.anomalies.iter().map(ToString::to_string).collect(),
            branch: -1,
            states_after: Vec::new(),
            true_state: i32::try_from(report.final_state).unwrap_or(-1),
            true_direction: direction(report.direction_true),
        };
        let recording = PushRecording {
            samples: report.samples.clone(),
            poses: report.poses.clone(),
        };
        self.write_push_stream(&recording, report.sim_time_s, event)
    }

    /// The samples and poses of one push in time order from the log's clock, the event at the
    /// push's end; the clock then moves on past the handling time.
    fn write_push_stream(
        &mut self,
        recording: &PushRecording,
        sim_time_s: f64,
        mut event: PushEvent,
    ) -> Result<(), SimError> {
        let t0 = self.clock_ns;
        let at = |t_s: f64| t0 + seconds_ns(t_s);
        let (samples, poses) = (&recording.samples, &recording.poses);
        let (mut i, mut j) = (0, 0);
        while i < samples.len() || j < poses.len() {
            let take_sample = match (samples.get(i), poses.get(j)) {
                (Some(s), Some(p)) => s.t_s <= p.t_s,
                (Some(_), None) => true,
                _ => false,
            };
            if take_sample {
                let s = &samples[i];
                let ns = at(s.t_s);
                self.writer
                    .write(&self.wrench, ns, &wrench_of(ns, s))
                    .map_err(log_error)?;
                i += 1;
            } else {
                let p = &poses[j];
                let ns = at(p.t_s);
                let (pose, tf) = pose_of(ns, p, self.com_m);
                self.writer
                    .write(&self.pose, ns, &pose)
                    .map_err(log_error)?;
                self.writer.write(&self.tf, ns, &tf).map_err(log_error)?;
                j += 1;
            }
        }
        let last = samples
            .last()
            .map_or(0.0, |s| s.t_s)
            .max(poses.last().map_or(0.0, |p| p.t_s))
            .max(sim_time_s);
        let end = at(last);
        event.header = Header::at_ns(end, WORLD);
        self.writer
            .write(&self.push, end, &event)
            .map_err(log_error)?;
        self.clock_ns = end + seconds_ns(HANDLING_S);
        Ok(())
    }

    /// Finishes the file.
    pub fn finish(self) -> Result<LogSummary, SimError> {
        self.writer.finish().map_err(log_error)
    }
}

/// Nanoseconds in `s` seconds (rounded; negative times count as zero).
fn seconds_ns(s: f64) -> u64 {
    (s.max(0.0) * 1e9).round() as u64
}

fn ids(states: &[usize]) -> Vec<u8> {
    states
        .iter()
        .filter_map(|&s| u8::try_from(s).ok())
        .collect()
}

fn direction(d: Option<Rotation>) -> EventDirection {
    match d {
        None => EventDirection::None,
        Some(Rotation::Cw) => EventDirection::Cw,
        Some(Rotation::Ccw) => EventDirection::Ccw,
    }
}

fn wrench_of(ns: u64, s: &WrenchSample) -> WrenchStamped {
    WrenchStamped {
        header: Header::at_ns(ns, SENSOR),
        force_n: s.force_n,
        torque_nm: s.torque_nm,
    }
}

/// The part frame's pose in the world (its origin is not the centre of mass: the pose's
/// position is the centre of mass's, so the origin is `position − R(α)·c`).
fn pose_of(ns: u64, p: &TimedPose, com_m: Point2<f64>) -> (PoseStamped, TfMessage) {
    let r = Rotation2::new(p.pose.angle_rad);
    let origin = p.pose.position_m - r * com_m.coords;
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.pose.angle_rad);
    let position = Point3::new(origin.x, origin.y, 0.0);
    let pose = PoseStamped {
        header: Header::at_ns(ns, WORLD),
        position_m: position,
        orientation: rotation,
    };
    let tf = TfMessage {
        transforms: vec![TransformStamped {
            header: Header::at_ns(ns, WORLD),
            child_frame_id: PART.to_owned(),
            translation_m: position.coords,
            rotation,
        }],
    };
    (pose, tf)
}

/// world → ft_sensor (the sensor frame is parallel to the world, DESIGN.md; the fence face
/// is x = x_f in it) and world → belt (the belt's surface, z = 0, origin under the fence).
fn static_frames(ns: u64, config: &SimConfig) -> TfMessage {
    let fence_x = config.fence_world_x_m;
    let sensor_x = fence_x - config.sensor.fence_sensor_x_m;
    let frame = |child: &str, x: f64| TransformStamped {
        header: Header::at_ns(ns, WORLD),
        child_frame_id: child.to_owned(),
        translation_m: Vector3::new(x, 0.0, 0.0),
        rotation: UnitQuaternion::identity(),
    };
    TfMessage {
        transforms: vec![frame(SENSOR, sensor_x), frame(BELT, fence_x)],
    }
}

/// The belt (a slab upstream of the fence), the fence (a wall downstream of its face) and
/// the part (its outline extruded [`PRISM_HEIGHT_M`] up, in the part frame).
fn scene_of(ns: u64, part: &Part, config: &SimConfig) -> SceneUpdate {
    let span = (20.0 * part.extent_m()).max(0.3);
    let width = (4.0 * part.extent_m()).max(0.1);
    let cube = |x: f64, z: f64, size: Vector3<f64>, color: Color| Cube {
        position_m: Point3::new(x, 0.0, z),
        orientation: UnitQuaternion::identity(),
        size_m: size,
        color,
    };
    let belt = SceneEntity {
        timestamp: Time::from_ns(ns),
        frame_id: BELT.to_owned(),
        id: "belt".to_owned(),
        frame_locked: true,
        cubes: vec![cube(
            -0.5 * span,
            -0.0025,
            Vector3::new(span, width, 0.005),
            Color {
                r: 0.25,
                g: 0.25,
                b: 0.28,
                a: 1.0,
            },
        )],
        triangles: Vec::new(),
    };
    let fence = SceneEntity {
        timestamp: Time::from_ns(ns),
        frame_id: WORLD.to_owned(),
        id: "fence".to_owned(),
        frame_locked: true,
        cubes: vec![cube(
            config.fence_world_x_m + 0.005,
            0.015,
            Vector3::new(0.01, width, 0.03),
            Color {
                r: 0.7,
                g: 0.7,
                b: 0.75,
                a: 1.0,
            },
        )],
        triangles: Vec::new(),
    };
    let part_entity = SceneEntity {
        timestamp: Time::from_ns(ns),
        frame_id: PART.to_owned(),
        id: "part".to_owned(),
        frame_locked: true,
        cubes: Vec::new(),
        triangles: vec![TriangleList {
            points_m: prism(part),
            color: Color {
                r: 0.95,
                g: 0.6,
                b: 0.1,
                a: 1.0,
            },
        }],
    };
    SceneUpdate {
        entities: vec![belt, fence, part_entity],
    }
}

/// The triangles of the part's outline extruded [`PRISM_HEIGHT_M`] up: bottom, top and sides.
fn prism(part: &Part) -> Vec<Point3<f64>> {
    let outline = if part.outline().len() <= MAX_DRAWN_VERTICES {
        part.outline()
    } else {
        part.hull()
    };
    let faces = ear_clip(outline);
    let h = PRISM_HEIGHT_M;
    let at = |p: Point2<f64>, z: f64| Point3::new(p.x, p.y, z);
    let mut out = Vec::with_capacity(6 * faces.len() + 6 * outline.len());
    for [a, b, c] in faces {
        let (a, b, c) = (outline[a], outline[b], outline[c]);
        out.extend([at(a, 0.0), at(c, 0.0), at(b, 0.0)]);
        out.extend([at(a, h), at(b, h), at(c, h)]);
    }
    for (k, &a) in outline.iter().enumerate() {
        let b = outline[(k + 1) % outline.len()];
        out.extend([at(a, 0.0), at(b, 0.0), at(b, h)]);
        out.extend([at(a, 0.0), at(b, h), at(a, h)]);
    }
    out
}

/// Triangles (vertex indices) of a simple polygon by ear clipping; the orientation is made
/// counter-clockwise first. O(n²) for the outlines fo draws.
fn ear_clip(outline: &[Point2<f64>]) -> Vec<[usize; 3]> {
    let n = outline.len();
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    let mut idx: Vec<usize> = (0..n).collect();
    if area2 < 0.0 {
        idx.reverse();
    }
    let cross = |o: Point2<f64>, a: Point2<f64>, b: Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut out = Vec::with_capacity(n.saturating_sub(2));
    let mut k = 0;
    let mut since_ear = 0;
    while idx.len() > 3 {
        let m = idx.len();
        let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k % m], idx[(k + 1) % m]);
        let (a, b, c) = (outline[ia], outline[ib], outline[ic]);
        let convex = cross(a, b, c) > 0.0;
        let empty = convex
            && idx.iter().all(|&q| {
                if q == ia || q == ib || q == ic {
                    return true;
                }
                let p = outline[q];
                !(cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0)
            });
        if empty || since_ear > m {
            // An ear; or, after a full round without one (a degenerate outline), take it
            // anyway so that the loop ends.
            out.push([ia, ib, ic]);
            idx.remove(k % m);
            since_ear = 0;
        } else {
            k += 1;
            since_ear += 1;
        }
        if !idx.is_empty() {
            k %= idx.len();
        }
    }
    if let [a, b, c] = idx[..] {
        out.push([a, b, c]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(points: &[Point2<f64>], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|&[a, b, c]| {
                let (a, b, c) = (points[a], points[b], points[c]);
                0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x))
            })
            .sum()
    }

    #[test]
    fn ear_clipping_covers_an_l_shape_with_ccw_triangles() {
        // An L of area 3 (three unit squares), either orientation.
        let l: Vec<Point2<f64>> = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
            .iter()
            .map(|&(x, y)| Point2::new(x, y))
            .collect();
        for outline in [l.clone(), l.iter().rev().copied().collect()] {
            let tris = ear_clip(&outline);
            assert_eq!(tris.len(), 4);
            assert!((area(&outline, &tris) - 3.0).abs() < 1e-12);
            for &[a, b, c] in &tris {
                assert!(area(&outline, &[[a, b, c]]) > 0.0);
            }
        }
    }

    #[test]
    fn seconds_to_nanoseconds_rounds() {
        assert_eq!(seconds_ns(0.001), 1_000_000);
        assert_eq!(seconds_ns(-1.0), 0);
        assert_eq!(seconds_ns(1.5e-9), 2);
    }
}
