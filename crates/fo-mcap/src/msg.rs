//! The ROS 2 messages fo writes and reads, with their CDR encoding (field order and types as
//! in the definitions of [`crate::schema`]).

use nalgebra::{Point3, UnitQuaternion, Vector3};

use crate::cdr::{CdrError, CdrReader, CdrWriter};

/// A ROS 2 message type fo can write.
pub trait RosMessage {
    /// Full type name, `pkg/msg/Type`.
    const NAME: &'static str;
    /// Appends the message's fields.
    fn encode(&self, w: &mut CdrWriter);
    /// The whole CDR message, header included.
    fn to_cdr(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.encode(&mut w);
        w.into_bytes()
    }
}

/// A ROS 2 message type fo can read.
pub trait RosDecode: Sized {
    /// Reads the message's fields.
    fn decode(r: &mut CdrReader<'_>) -> Result<Self, CdrError>;
    /// Decodes a whole CDR message, header included.
    fn from_cdr(bytes: &[u8]) -> Result<Self, CdrError> {
        Self::decode(&mut CdrReader::new(bytes)?)
    }
}

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Time {
    /// Whole seconds (s).
    pub sec: i32,
    /// Nanoseconds, in [0, 1e9).
    pub nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the epoch (saturating at `i32::MAX` s, in 2038).
    #[must_use]
    pub fn from_ns(ns: u64) -> Self {
        Self {
            sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX),
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// Nanoseconds since the epoch; `None` before it.
    #[must_use]
    pub fn to_ns(self) -> Option<u64> {
        let sec = u64::try_from(self.sec).ok()?;
        Some(sec * 1_000_000_000 + u64::from(self.nanosec))
    }

    fn encode(self, w: &mut CdrWriter) {
        w.i32(self.sec);
        w.u32(self.nanosec);
    }

    fn decode(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Self {
            sec: r.i32()?,
            nanosec: r.u32()?,
        })
    }
}

/// `std_msgs/msg/Header`: a time stamp and the frame the data is in.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame's name.
    pub frame_id: String,
}

impl Header {
    /// A header at `ns` nanoseconds after the epoch in frame `frame_id`.
    #[must_use]
    pub fn at_ns(ns: u64, frame_id: &str) -> Self {
        Self {
            stamp: Time::from_ns(ns),
            frame_id: frame_id.to_owned(),
        }
    }

    fn encode(&self, w: &mut CdrWriter) {
        self.stamp.encode(w);
        w.string(&self.frame_id);
    }

    fn decode(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Self {
            stamp: Time::decode(r)?,
            frame_id: r.string()?,
        })
    }
}

fn vector(w: &mut CdrWriter, v: &Vector3<f64>) {
    w.f64(v.x);
    w.f64(v.y);
    w.f64(v.z);
}

fn read_vector(r: &mut CdrReader<'_>) -> Result<Vector3<f64>, CdrError> {
    Ok(Vector3::new(r.f64()?, r.f64()?, r.f64()?))
}

fn quaternion(w: &mut CdrWriter, q: &UnitQuaternion<f64>) {
    w.f64(q.i);
    w.f64(q.j);
    w.f64(q.k);
    w.f64(q.w);
}

/// `geometry_msgs/msg/Pose`.
fn pose(w: &mut CdrWriter, position: &Point3<f64>, orientation: &UnitQuaternion<f64>) {
    vector(w, &position.coords);
    quaternion(w, orientation);
}

/// `geometry_msgs/msg/WrenchStamped`: a force/torque sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WrenchStamped {
    /// Time of the sample and the sensor's frame.
    pub header: Header,
    /// Force (N).
    pub force_n: Vector3<f64>,
    /// Torque (N·m).
    pub torque_nm: Vector3<f64>,
}

impl RosMessage for WrenchStamped {
    const NAME: &'static str = "geometry_msgs/msg/WrenchStamped";
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        vector(w, &self.force_n);
        vector(w, &self.torque_nm);
    }
}

impl RosDecode for WrenchStamped {
    fn decode(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Self {
            header: Header::decode(r)?,
            force_n: read_vector(r)?,
            torque_nm: read_vector(r)?,
        })
    }
}

/// `geometry_msgs/msg/PoseStamped`: a pose in a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseStamped {
    /// Time and the frame the pose is in.
    pub header: Header,
    /// Position (m).
    pub position_m: Point3<f64>,
    /// Orientation.
    pub orientation: UnitQuaternion<f64>,
}

impl RosMessage for PoseStamped {
    const NAME: &'static str = "geometry_msgs/msg/PoseStamped";
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        pose(w, &self.position_m, &self.orientation);
    }
}

/// `geometry_msgs/msg/TransformStamped`: where frame `child_frame_id` is in the header's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformStamped {
    /// Time and the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child frame's origin in the parent frame (m).
    pub translation_m: Vector3<f64>,
    /// The child frame's orientation in the parent frame.
    pub rotation: UnitQuaternion<f64>,
}

impl TransformStamped {
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.string(&self.child_frame_id);
        vector(w, &self.translation_m);
        quaternion(w, &self.rotation);
    }
}

/// `tf2_msgs/msg/TFMessage`: a set of transforms (`/tf`, `/tf_static`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

impl RosMessage for TfMessage {
    const NAME: &'static str = "tf2_msgs/msg/TFMessage";
    fn encode(&self, w: &mut CdrWriter) {
        w.seq_len(self.transforms.len());
        for t in &self.transforms {
            t.encode(w);
        }
    }
}

/// `foxglove_msgs/msg/Color`: RGBA, each in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

impl Color {
    fn encode(self, w: &mut CdrWriter) {
        w.f64(self.r);
        w.f64(self.g);
        w.f64(self.b);
        w.f64(self.a);
    }
}

/// `foxglove_msgs/msg/CubePrimitive`: a box centred on its pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Cube {
    /// Centre (m) in the entity's frame.
    pub position_m: Point3<f64>,
    /// Orientation in the entity's frame.
    pub orientation: UnitQuaternion<f64>,
    /// Edge lengths along its own axes (m).
    pub size_m: Vector3<f64>,
    /// Colour.
    pub color: Color,
}

/// `foxglove_msgs/msg/TriangleListPrimitive`: triangles, three points each, in the entity's
/// frame (identity pose).
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleList {
    /// Corners (m), three per triangle.
    pub points_m: Vec<Point3<f64>>,
    /// Colour of every triangle.
    pub color: Color,
}

/// `foxglove_msgs/msg/SceneEntity`, with the primitives fo draws (cubes and triangle lists;
/// the other kinds are written empty).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneEntity {
    /// When the entity is valid from.
    pub timestamp: Time,
    /// The frame it is drawn in.
    pub frame_id: String,
    /// Its id (an update with the same id replaces it).
    pub id: String,
    /// Whether it moves with its frame after `timestamp`.
    pub frame_locked: bool,
    /// Boxes.
    pub cubes: Vec<Cube>,
    /// Triangle lists.
    pub triangles: Vec<TriangleList>,
}

impl SceneEntity {
    fn encode(&self, w: &mut CdrWriter) {
        self.timestamp.encode(w);
        w.string(&self.frame_id);
        w.string(&self.id);
        // lifetime: 0 = forever
        Time::default().encode(w);
        w.bool(self.frame_locked);
        w.seq_len(0); // metadata
        w.seq_len(0); // arrows
        w.seq_len(self.cubes.len());
        for c in &self.cubes {
            pose(w, &c.position_m, &c.orientation);
            vector(w, &c.size_m);
            c.color.encode(w);
        }
        w.seq_len(0); // spheres
        w.seq_len(0); // cylinders
        w.seq_len(0); // lines
        w.seq_len(self.triangles.len());
        for t in &self.triangles {
            pose(w, &Point3::origin(), &UnitQuaternion::identity());
            w.seq_len(t.points_m.len());
            for p in &t.points_m {
                vector(w, &p.coords);
            }
            t.color.encode(w);
            w.seq_len(0); // colors: `color` for all
            w.seq_len(0); // indices: the points in order
        }
        w.seq_len(0); // texts
        w.seq_len(0); // models
    }
}

/// `foxglove_msgs/msg/SceneUpdate`: entities to add or replace (fo deletes none).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneUpdate {
    /// The entities.
    pub entities: Vec<SceneEntity>,
}

impl RosMessage for SceneUpdate {
    const NAME: &'static str = "foxglove_msgs/msg/SceneUpdate";
    fn encode(&self, w: &mut CdrWriter) {
        w.seq_len(0); // deletions
        w.seq_len(self.entities.len());
        for e in &self.entities {
            e.encode(w);
        }
    }
}

/// The rotation direction constants of [`PushEvent`] (`DIRECTION_NONE`, `_CW`, `_CCW`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum EventDirection {
    /// No rotation seen (or not known).
    #[default]
    None = 0,
    /// Clockwise.
    Cw = 1,
    /// Counter-clockwise.
    Ccw = 2,
}

impl EventDirection {
    fn from_u8(v: u8) -> Self {
        match v {
            1 => Self::Cw,
            2 => Self::Ccw,
            _ => Self::None,
        }
    }
}

/// `fo_msgs/msg/PushEvent`: one push of a plan run (its definition is in [`crate::schema`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PushEvent {
    /// When the push ended (its last sensor sample), frame `world`.
    pub header: Header,
    /// Trial number (0-based).
    pub trial: u32,
    /// Push number in the trial (1-based).
    pub push: u32,
    /// CCW rotation the plan asked for (degrees).
    pub planned_rotation_deg: f64,
    /// CCW rotation applied (degrees).
    pub applied_rotation_deg: f64,
    /// The action's margin (degrees).
    pub margin_deg: f64,
    /// States the part may be in before the push.
    pub states_before: Vec<u8>,
    /// Rotation direction read.
    pub direction: EventDirection,
    /// Force just before the step (N; NaN if not read).
    pub force_n: f64,
    /// Width across the fence (mm; NaN if not read).
    pub width_mm: f64,
    /// Sensing anomalies, one line each.
    pub anomalies: Vec<String>,
    /// Branch taken (-1: none).
    pub branch: i32,
    /// States the part may be in after the push.
    pub states_after: Vec<u8>,
    /// The state the part came to rest on (-1: the push failed before).
    pub true_state: i32,
    /// How the part really turned.
    pub true_direction: EventDirection,
}

fn bytes(w: &mut CdrWriter, v: &[u8]) {
    w.seq_len(v.len());
    for &b in v {
        w.u8(b);
    }
}

fn read_bytes(r: &mut CdrReader<'_>) -> Result<Vec<u8>, CdrError> {
    let n = r.seq_len(1)?;
    (0..n).map(|_| r.u8()).collect()
}

impl RosMessage for PushEvent {
    const NAME: &'static str = "fo_msgs/msg/PushEvent";
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.u32(self.trial);
        w.u32(self.push);
        w.f64(self.planned_rotation_deg);
        w.f64(self.applied_rotation_deg);
        w.f64(self.margin_deg);
        bytes(w, &self.states_before);
        w.u8(self.direction as u8);
        w.f64(self.force_n);
        w.f64(self.width_mm);
        w.seq_len(self.anomalies.len());
        for a in &self.anomalies {
            w.string(a);
        }
        w.i32(self.branch);
        bytes(w, &self.states_after);
        w.i32(self.true_state);
        w.u8(self.true_direction as u8);
    }
}

impl RosDecode for PushEvent {
    fn decode(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Self {
            header: Header::decode(r)?,
            trial: r.u32()?,
            push: r.u32()?,
            planned_rotation_deg: r.f64()?,
            applied_rotation_deg: r.f64()?,
            margin_deg: r.f64()?,
            states_before: read_bytes(r)?,
            direction: EventDirection::from_u8(r.u8()?),
            force_n: r.f64()?,
            width_mm: r.f64()?,
            anomalies: {
                let n = r.seq_len(5)?;
                (0..n).map(|_| r.string()).collect::<Result<_, _>>()?
            },
            branch: r.i32()?,
            states_after: read_bytes(r)?,
            true_state: r.i32()?,
            true_direction: EventDirection::from_u8(r.u8()?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrench_stamped_bytes_by_hand() {
        let m = WrenchStamped {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "ft".to_owned(),
            },
            force_n: Vector3::new(1.5, -2.0, 0.0),
            torque_nm: Vector3::new(0.0, 0.0, 0.25),
        };
        let b = m.to_cdr();
        let mut want = vec![0, 1, 0, 0];
        want.extend_from_slice(&[1, 0, 0, 0, 2, 0, 0, 0]); // stamp
        want.extend_from_slice(&[3, 0, 0, 0, b'f', b't', 0]); // "ft", 7 bytes: offset 15
        want.push(0); // pad to offset 16, a multiple of 8
        for v in [1.5f64, -2.0, 0.0, 0.0, 0.0, 0.25] {
            want.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(b, want);
        assert_eq!(WrenchStamped::from_cdr(&b).unwrap(), m);
        // Cut short anywhere: an error, never a panic.
        for n in 0..b.len() {
            assert!(WrenchStamped::from_cdr(&b[..n]).is_err(), "{n}");
        }
    }

    #[test]
    fn tf_message_bytes_by_hand() {
        let m = TfMessage {
            transforms: vec![TransformStamped {
                header: Header::at_ns(3_000_000_004, "world"),
                child_frame_id: "p".to_owned(),
                translation_m: Vector3::new(1.0, 2.0, 3.0),
                rotation: UnitQuaternion::identity(),
            }],
        };
        let b = m.to_cdr();
        let mut want = vec![0, 1, 0, 0, 1, 0, 0, 0]; // one transform
        want.extend_from_slice(&[3, 0, 0, 0, 4, 0, 0, 0]); // stamp 3 s 4 ns
        want.extend_from_slice(&[6, 0, 0, 0]);
        want.extend_from_slice(b"world\0"); // offset 22
        want.extend_from_slice(&[0, 0]); // pad to 24
        want.extend_from_slice(&[2, 0, 0, 0, b'p', 0]); // offset 30
        want.extend_from_slice(&[0, 0]); // pad to 32
        for v in [1.0f64, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
            want.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(b, want);
    }

    fn le(out: &mut Vec<u8>, values: &[f64]) {
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    #[test]
    fn pose_stamped_bytes_by_hand() {
        let m = PoseStamped {
            header: Header::at_ns(7, "world"),
            position_m: Point3::new(0.5, -0.25, 0.0),
            orientation: UnitQuaternion::identity(),
        };
        let mut want = vec![0, 1, 0, 0, 0, 0, 0, 0, 7, 0, 0, 0, 6, 0, 0, 0];
        want.extend_from_slice(b"world\0"); // offset 18
        want.extend_from_slice(&[0; 6]); // pad to 24
        le(&mut want, &[0.5, -0.25, 0.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(m.to_cdr(), want);
    }

    #[test]
    fn scene_update_bytes_by_hand() {
        let red = Color {
            r: 1.0,
            g: 0.0,
            b: 0.0,
            a: 1.0,
        };
        let m = SceneUpdate {
            entities: vec![SceneEntity {
                timestamp: Time { sec: 2, nanosec: 0 },
                frame_id: "w".to_owned(),
                id: "e".to_owned(),
                frame_locked: true,
                cubes: vec![Cube {
                    position_m: Point3::new(1.0, 2.0, 3.0),
                    orientation: UnitQuaternion::identity(),
                    size_m: Vector3::new(4.0, 5.0, 6.0),
                    color: red,
                }],
                triangles: vec![TriangleList {
                    points_m: vec![Point3::new(7.0, 8.0, 9.0)],
                    color: red,
                }],
            }],
        };
        let mut w = vec![0, 1, 0, 0];
        w.extend_from_slice(&[0, 0, 0, 0, 1, 0, 0, 0]); // no deletions, one entity
        w.extend_from_slice(&[2, 0, 0, 0, 0, 0, 0, 0]); // timestamp (offset 8..16)
        w.extend_from_slice(&[2, 0, 0, 0, b'w', 0]); // frame_id, ends at 22
        w.extend_from_slice(&[0, 0, 2, 0, 0, 0, b'e', 0]); // pad to 24, id, ends at 30
        w.extend_from_slice(&[0, 0]); // pad to 32
        w.extend_from_slice(&[0; 8]); // lifetime 0
        w.push(1); // frame_locked, offset 40
        w.extend_from_slice(&[0, 0, 0]); // pad to 44
        w.extend_from_slice(&[0; 8]); // no metadata, no arrows (44..52)
        w.extend_from_slice(&[1, 0, 0, 0]); // one cube, ends at 56: aligned for f64
        le(
            &mut w,
            &[
                1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0, 4.0, 5.0, 6.0, 1.0, 0.0, 0.0, 1.0,
            ],
        );
        // 56 + 14·8 = 168: no spheres, cylinders, lines; one triangle list (168..184)
        w.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0]);
        le(&mut w, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]); // identity pose, to 240
        w.extend_from_slice(&[1, 0, 0, 0, 0, 0, 0, 0]); // one point, pad to 248
        le(&mut w, &[7.0, 8.0, 9.0, 1.0, 0.0, 0.0, 1.0]); // the point and the colour
        w.extend_from_slice(&[0; 16]); // no colours, indices, texts, models
        assert_eq!(m.to_cdr(), w);
    }

    #[test]
    fn push_event_bytes_by_hand() {
        let e = PushEvent {
            header: Header::at_ns(0, ""),
            trial: 1,
            push: 2,
            planned_rotation_deg: 3.0,
            applied_rotation_deg: 4.0,
            margin_deg: 5.0,
            states_before: vec![6],
            direction: EventDirection::Cw,
            force_n: 7.0,
            width_mm: 8.0,
            anomalies: vec!["x".to_owned()],
            branch: -1,
            states_after: vec![],
            true_state: 9,
            true_direction: EventDirection::Ccw,
        };
        let mut w = vec![0, 1, 0, 0];
        w.extend_from_slice(&[0; 8]); // stamp
        w.extend_from_slice(&[1, 0, 0, 0, 0]); // "" is its NUL alone, ends at 13
        w.extend_from_slice(&[0, 0, 0]); // pad to 16
        w.extend_from_slice(&[1, 0, 0, 0, 2, 0, 0, 0]); // trial, push: to 24
        le(&mut w, &[3.0, 4.0, 5.0]); // to 48
        w.extend_from_slice(&[1, 0, 0, 0, 6, 1]); // states_before, direction: to 54
        w.extend_from_slice(&[0, 0]); // pad to 56
        le(&mut w, &[7.0, 8.0]); // to 72
        w.extend_from_slice(&[1, 0, 0, 0, 2, 0, 0, 0, b'x', 0]); // anomalies: to 82
        w.extend_from_slice(&[0, 0]); // pad to 84
        w.extend_from_slice(&(-1i32).to_le_bytes()); // branch: to 88
        w.extend_from_slice(&[0, 0, 0, 0, 9, 0, 0, 0, 2]); // no states after, true state
        assert_eq!(e.to_cdr(), w);
        assert_eq!(PushEvent::from_cdr(&w).unwrap(), e);
    }

    #[test]
    fn push_events_round_trip() {
        let e = PushEvent {
            header: Header::at_ns(5, "world"),
            trial: 3,
            push: 2,
            planned_rotation_deg: 90.0,
            applied_rotation_deg: 90.5,
            margin_deg: 12.0,
            states_before: vec![0, 2, 5],
            direction: EventDirection::Ccw,
            force_n: 0.75,
            width_mm: f64::NAN,
            anomalies: vec!["a".to_owned(), "bb".to_owned()],
            branch: -1,
            states_after: vec![2],
            true_state: 2,
            true_direction: EventDirection::Ccw,
        };
        let d = PushEvent::from_cdr(&e.to_cdr()).unwrap();
        assert!(d.width_mm.is_nan());
        assert_eq!(
            PushEvent { width_mm: 0.0, ..d },
            PushEvent { width_mm: 0.0, ..e }
        );
    }

    #[test]
    fn time_from_and_to_nanoseconds() {
        let t = Time::from_ns(12_345_678_901);
        assert_eq!((t.sec, t.nanosec), (12, 345_678_901));
        assert_eq!(t.to_ns(), Some(12_345_678_901));
        assert_eq!(
            Time {
                sec: -1,
                nanosec: 0
            }
            .to_ns(),
            None
        );
    }
}
