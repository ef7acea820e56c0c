//! `ros2msg` schemas in the form rosbag2 writes into an MCAP file: the type's own definition,
//! then each type it depends on (directly or not) once, after a line of 80 `=` and
//! `MSG: pkg/Type`. The definitions are the field lists of the ROS 2 interfaces (comments
//! left out), and fo's own `fo_msgs/msg/PushEvent`.

/// The line between two definitions in a concatenated schema.
pub const SEPARATOR: &str =
    "================================================================================";

/// Every interface definition fo writes, by full name (`pkg/msg/Type`).
const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"),
    (
        "builtin_interfaces/msg/Duration",
        "int32 sec\nuint32 nanosec\n",
    ),
    (
        "std_msgs/msg/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    (
        "geometry_msgs/msg/Vector3",
        "float64 x\nfloat64 y\nfloat64 z\n",
    ),
    (
        "geometry_msgs/msg/Point",
        "float64 x\nfloat64 y\nfloat64 z\n",
    ),
    (
        "geometry_msgs/msg/Quaternion",
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    ),
    (
        "geometry_msgs/msg/Pose",
        "Point position\nQuaternion orientation\n",
    ),
    (
        "geometry_msgs/msg/PoseStamped",
        "std_msgs/Header header\nPose pose\n",
    ),
    (
        "geometry_msgs/msg/Wrench",
        "Vector3 force\nVector3 torque\n",
    ),
    (
        "geometry_msgs/msg/WrenchStamped",
        "std_msgs/Header header\nWrench wrench\n",
    ),
    (
        "geometry_msgs/msg/Transform",
        "Vector3 translation\nQuaternion rotation\n",
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
    ),
    (
        "tf2_msgs/msg/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
    ),
    (
        "foxglove_msgs/msg/Color",
        "float64 r\nfloat64 g\nfloat64 b\nfloat64 a\n",
    ),
    (
        "foxglove_msgs/msg/KeyValuePair",
        "string key\nstring value\n",
    ),
    (
        "foxglove_msgs/msg/ArrowPrimitive",
        "geometry_msgs/Pose pose\nfloat64 shaft_length\nfloat64 shaft_diameter\n\
         float64 head_length\nfloat64 head_diameter\nfoxglove_msgs/Color color\n",
    ),
    (
        "foxglove_msgs/msg/CubePrimitive",
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 size\nfoxglove_msgs/Color color\n",
    ),
    (
        "foxglove_msgs/msg/SpherePrimitive",
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 size\nfoxglove_msgs/Color color\n",
    ),
    (
        "foxglove_msgs/msg/CylinderPrimitive",
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 size\nfloat64 bottom_scale\n\
         float64 top_scale\nfoxglove_msgs/Color color\n",
    ),
    (
        "foxglove_msgs/msg/LinePrimitive",
        "uint8 LINE_STRIP=0\nuint8 LINE_LOOP=1\nuint8 LINE_LIST=2\nuint8 type\n\
         geometry_msgs/Pose pose\nfloat64 thickness\nbool scale_invariant\n\
         geometry_msgs/Point[] points\nfoxglove_msgs/Color color\nfoxglove_msgs/Color[] colors\n\
         uint32[] indices\n",
    ),
    (
        "foxglove_msgs/msg/TriangleListPrimitive",
        "geometry_msgs/Pose pose\ngeometry_msgs/Point[] points\nfoxglove_msgs/Color color\n\
         foxglove_msgs/Color[] colors\nuint32[] indices\n",
    ),
    (
        "foxglove_msgs/msg/TextPrimitive",
        "geometry_msgs/Pose pose\nbool billboard\nfloat64 font_size\nbool scale_invariant\n\
         foxglove_msgs/Color color\nstring text\n",
    ),
    (
        "foxglove_msgs/msg/ModelPrimitive",
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nfoxglove_msgs/Color color\n\
         bool override_color\nstring url\nstring media_type\nuint8[] data\n",
    ),
    (
        "foxglove_msgs/msg/SceneEntityDeletion",
        "builtin_interfaces/Time timestamp\nuint8 MATCHING_ID=0\nuint8 ALL=1\nuint8 type\n\
         string id\n",
    ),
    (
        "foxglove_msgs/msg/SceneEntity",
        "builtin_interfaces/Time timestamp\nstring frame_id\nstring id\n\
         builtin_interfaces/Duration lifetime\nbool frame_locked\n\
         foxglove_msgs/KeyValuePair[] metadata\nfoxglove_msgs/ArrowPrimitive[] arrows\n\
         foxglove_msgs/CubePrimitive[] cubes\nfoxglove_msgs/SpherePrimitive[] spheres\n\
         foxglove_msgs/CylinderPrimitive[] cylinders\nfoxglove_msgs/LinePrimitive[] lines\n\
         foxglove_msgs/TriangleListPrimitive[] triangles\nfoxglove_msgs/TextPrimitive[] texts\n\
         foxglove_msgs/ModelPrimitive[] models\n",
    ),
    (
        "foxglove_msgs/msg/SceneUpdate",
        "foxglove_msgs/SceneEntityDeletion[] deletions\nfoxglove_msgs/SceneEntity[] entities\n",
    ),
    ("fo_msgs/msg/PushEvent", PUSH_EVENT),
];

/// `fo_msgs/msg/PushEvent`: one push-align operation of a plan run (DESIGN.md "MCAP logs").
const PUSH_EVENT: &str = "\
# One push-align operation of a plan run in fo's cell: what the plan asked, what the cell did,
# what the sensor read, and the truth the simulation knows.
std_msgs/Header header
# Trial number (0-based) and push number within the trial (1-based).
uint32 trial
uint32 push
# The counter-clockwise rotation the plan asked for and the one applied (degrees), and the
# action's margin (degrees): how far the rotation may err and still give the planned outcome.
float64 planned_rotation_deg
float64 applied_rotation_deg
float64 margin_deg
# Stable states (ids) the part may be in before the push.
uint8[] states_before
# The reading: rotation direction, the force just before the step (N; NaN if not read) and the
# width across the fence (mm; NaN if not read), and the sensing anomalies, one line each.
uint8 DIRECTION_NONE=0
uint8 DIRECTION_CW=1
uint8 DIRECTION_CCW=2
uint8 direction
float64 force_n
float64 width_mm
string[] anomalies
# Branch taken in the plan node (-1: the reading fit none, or the cell failed), and the states
# the part may be in after the push.
int32 branch
uint8[] states_after
# The truth: the state the part came to rest on (-1: the push failed before) and how it turned.
int32 true_state
uint8 true_direction
";

fn definition(name: &str) -> Option<&'static str> {
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// The full names of the non-primitive field types of a definition in package `pkg`.
fn field_types<'a>(pkg: &'a str, text: &'a str) -> impl Iterator<Item = String> + 'a {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty() && !l.contains('='))
        .filter_map(|l| l.split_whitespace().next())
        .map(|t| t.split('[').next().unwrap_or(t))
        .filter(|t| !is_primitive(t))
        .map(move |t| match t.split_once('/') {
            Some((p, ty)) => format!("{p}/msg/{ty}"),
            None => format!("{pkg}/msg/{t}"),
        })
}

fn is_primitive(t: &str) -> bool {
    matches!(
        t,
        "bool"
            | "byte"
            | "char"
            | "float32"
            | "float64"
            | "int8"
            | "uint8"
            | "int16"
            | "uint16"
            | "int32"
            | "uint32"
            | "int64"
            | "uint64"
            | "string"
            | "wstring"
    )
}

/// The concatenated schema of `name` (`pkg/msg/Type`), rosbag2's form; `None` for a type fo
/// does not know.
#[must_use]
pub fn concatenated(name: &str) -> Option<String> {
    let own = definition(name)?;
    let mut seen = vec![name.to_owned()];
    let mut order = Vec::new();
    collect(name, &mut seen, &mut order);
    let mut out = own.to_owned();
    for dep in order {
        let text = definition(&dep)?;
        out.push_str(SEPARATOR);
        out.push('\n');
        out.push_str("MSG: ");
        out.push_str(&dep.replacen("/msg/", "/", 1));
        out.push('\n');
        out.push_str(text);
    }
    Some(out)
}

/// Depth first: each dependency after the type that first names it, once.
fn collect(name: &str, seen: &mut Vec<String>, order: &mut Vec<String>) {
    let Some(text) = definition(name) else {
        return;
    };
    let pkg = name.split('/').next().unwrap_or("");
    for dep in field_types(pkg, text) {
        if !seen.contains(&dep) {
            seen.push(dep.clone());
            order.push(dep.clone());
            collect(&dep, seen, order);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_type_fo_names_is_defined() {
        for (name, _) in DEFINITIONS {
            let schema = concatenated(name).unwrap_or_else(|| panic!("{name}"));
            assert!(!schema.is_empty());
        }
    }

    #[test]
    fn wrench_stamped_carries_its_dependencies_once() {
        let s = concatenated("geometry_msgs/msg/WrenchStamped").unwrap();
        let sections: Vec<&str> = s.split(&format!("{SEPARATOR}\n")).collect();
        assert_eq!(sections[0], "std_msgs/Header header\nWrench wrench\n");
        let mut names: Vec<&str> = sections[1..]
            .iter()
            .map(|sec| sec.lines().next().unwrap())
            .collect();
        names.sort_unstable();
        assert_eq!(
            names,
            [
                "MSG: builtin_interfaces/Time",
                "MSG: geometry_msgs/Vector3",
                "MSG: geometry_msgs/Wrench",
                "MSG: std_msgs/Header",
            ]
        );
    }

    #[test]
    fn scene_update_names_every_primitive() {
        let s = concatenated("foxglove_msgs/msg/SceneUpdate").unwrap();
        for t in [
            "MSG: foxglove_msgs/SceneEntity\n",
            "MSG: foxglove_msgs/TriangleListPrimitive\n",
            "MSG: foxglove_msgs/ModelPrimitive\n",
            "MSG: builtin_interfaces/Duration\n",
            "MSG: geometry_msgs/Quaternion\n",
        ] {
            assert_eq!(s.matches(t).count(), 1, "{t}");
        }
    }
}
