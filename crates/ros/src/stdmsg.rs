//! The standard ROS 2 messages survfuse publishes for tools that know only those
//! (`standard_outputs`): `visualization_msgs/MarkerArray` for RViz and Foxglove's 3D panel,
//! `sensor_msgs/NavSatFix` for map panels, with the messages they are made of.
//!
//! The structs mirror the definitions of ROS 2 Jazzy and Kilted field for field (their CDR is
//! the field order); the definition texts below are those messages' fields and constants
//! without comments, for bag schemas and type hashes (REP 2011 hashes ignore comments and
//! defaults). The test in `tests/ros2.rs` deserializes what we publish with rclpy and the
//! standard message wheels; `tests/bag.rs` with `rosbags`' built-in type store.

use serde::{Deserialize, Serialize};

use crate::builtin::{Header, RosMessage};

macro_rules! standard {
    ($(#[$m:meta])* $name:ident, $pkg:literal, $def:expr, { $($(#[$fm:meta])* $f:ident : $t:ty),* $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        pub struct $name {
            $($(#[$fm])* pub $f: $t,)*
        }
        impl RosMessage for $name {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = stringify!($name);
            const DEFINITION: &'static str = $def;
        }
    };
}

const DURATION: &str = "int32 sec\nuint32 nanosec\n";
const POINT: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const POSE: &str = "Point position\nQuaternion orientation\n";
const VECTOR3: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const COLOR_RGBA: &str = "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n";
const COMPRESSED_IMAGE: &str = "std_msgs/Header header\nstring format\nuint8[] data\n";
const UV_COORDINATE: &str = "float32 u\nfloat32 v\n";
const MESH_FILE: &str = "string filename\nuint8[] data\n";
const MARKER: &str = "int32 ARROW=0
int32 CUBE=1
int32 SPHERE=2
int32 CYLINDER=3
int32 LINE_STRIP=4
int32 LINE_LIST=5
int32 CUBE_LIST=6
int32 SPHERE_LIST=7
int32 POINTS=8
int32 TEXT_VIEW_FACING=9
int32 MESH_RESOURCE=10
int32 TRIANGLE_LIST=11
int32 ARROW_STRIP=12
int32 ADD=0
int32 MODIFY=0
int32 DELETE=2
int32 DELETEALL=3
std_msgs/Header header
string ns
int32 id
int32 type
int32 action
geometry_msgs/Pose pose
geometry_msgs/Vector3 scale
std_msgs/ColorRGBA color
builtin_interfaces/Duration lifetime
bool frame_locked
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] colors
string texture_resource
sensor_msgs/CompressedImage texture
UVCoordinate[] uv_coordinates
string text
string mesh_resource
MeshFile mesh_file
bool mesh_use_embedded_materials
";
const MARKER_ARRAY: &str = "Marker[] markers\n";
const NAV_SAT_STATUS: &str = "int8 STATUS_NO_FIX = -1
int8 STATUS_FIX = 0
int8 STATUS_SBAS_FIX = 1
int8 STATUS_GBAS_FIX = 2
int8 status
uint16 SERVICE_GPS = 1
uint16 SERVICE_GLONASS = 2
uint16 SERVICE_COMPASS = 4
uint16 SERVICE_GALILEO = 8
uint16 service
";
const NAV_SAT_FIX: &str = "std_msgs/Header header
NavSatStatus status
float64 latitude
float64 longitude
float64 altitude
float64[9] position_covariance
uint8 COVARIANCE_TYPE_UNKNOWN = 0
uint8 COVARIANCE_TYPE_APPROXIMATED = 1
uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2
uint8 COVARIANCE_TYPE_KNOWN = 3
uint8 position_covariance_type
";

/// Every standard message here (and `std_msgs/Header`, `builtin_interfaces/Time` of
/// [`crate::builtin`]) by `pkg/Type`, with its definition.
pub const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/Duration", DURATION),
    ("geometry_msgs/Point", POINT),
    ("geometry_msgs/Quaternion", QUATERNION),
    ("geometry_msgs/Pose", POSE),
    ("geometry_msgs/Vector3", VECTOR3),
    ("std_msgs/ColorRGBA", COLOR_RGBA),
    ("sensor_msgs/CompressedImage", COMPRESSED_IMAGE),
    ("sensor_msgs/NavSatStatus", NAV_SAT_STATUS),
    ("sensor_msgs/NavSatFix", NAV_SAT_FIX),
    ("visualization_msgs/UVCoordinate", UV_COORDINATE),
    ("visualization_msgs/MeshFile", MESH_FILE),
    ("visualization_msgs/Marker", MARKER),
    ("visualization_msgs/MarkerArray", MARKER_ARRAY),
];

standard!(
    /// `builtin_interfaces/Duration`.
    Duration, "builtin_interfaces", DURATION, {
        /// Seconds.
        sec: i32,
        /// Nanoseconds.
        nanosec: u32,
    }
);

impl Duration {
    /// From seconds (negative or non-finite: zero; clamped to the i32 range).
    pub fn from_s(s: f64) -> Self {
        if !(s.is_finite() && s > 0.0) {
            return Duration::default();
        }
        let sec = s.floor().min(f64::from(i32::MAX));
        let nanosec = ((s - sec) * 1e9).round().clamp(0.0, 999_999_999.0);
        Duration {
            sec: sec as i32,
            nanosec: nanosec as u32,
        }
    }
}

standard!(
    /// `geometry_msgs/Point`.
    Point, "geometry_msgs", POINT, {
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    }
);

standard!(
    /// `geometry_msgs/Quaternion`.
    Quaternion, "geometry_msgs", QUATERNION, {
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
        /// w.
        w: f64,
    }
);

impl Quaternion {
    /// A rotation by `yaw` (rad, counter-clockwise) about z.
    pub fn yaw(yaw: f64) -> Self {
        let (s, c) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
}

standard!(
    /// `geometry_msgs/Pose`.
    Pose, "geometry_msgs", POSE, {
        /// Position.
        position: Point,
        /// Orientation.
        orientation: Quaternion,
    }
);

standard!(
    /// `geometry_msgs/Vector3`.
    Vector3, "geometry_msgs", VECTOR3, {
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    }
);

standard!(
    /// `std_msgs/ColorRGBA`.
    ColorRGBA, "std_msgs", COLOR_RGBA, {
        /// Red, 0..1.
        r: f32,
        /// Green.
        g: f32,
        /// Blue.
        b: f32,
        /// Opacity.
        a: f32,
    }
);

standard!(
    /// `sensor_msgs/CompressedImage` (a marker's texture; survfuse sends none).
    CompressedImage, "sensor_msgs", COMPRESSED_IMAGE, {
        /// Header.
        header: Header,
        /// Format.
        format: String,
        /// Bytes.
        data: Vec<u8>,
    }
);

standard!(
    /// `visualization_msgs/UVCoordinate`.
    UVCoordinate, "visualization_msgs", UV_COORDINATE, {
        /// u.
        u: f32,
        /// v.
        v: f32,
    }
);

standard!(
    /// `visualization_msgs/MeshFile`.
    MeshFile, "visualization_msgs", MESH_FILE, {
        /// Name.
        filename: String,
        /// Bytes.
        data: Vec<u8>,
    }
);

/// `Marker.type` values.
pub mod marker {
    /// An arrow.
    pub const ARROW: i32 = 0;
    /// A sphere.
    pub const SPHERE: i32 = 2;
    /// A cylinder.
    pub const CYLINDER: i32 = 3;
    /// A line through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Text facing the viewer.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// `Marker.action`: add or modify.
    pub const ADD: i32 = 0;
    /// `Marker.action`: delete this id.
    pub const DELETE: i32 = 2;
}

standard!(
    /// `visualization_msgs/Marker`.
    Marker, "visualization_msgs", MARKER, {
        /// Frame and time.
        header: Header,
        /// Namespace.
        ns: String,
        /// Id within the namespace.
        id: i32,
        /// Shape ([`marker`]).
        #[serde(rename = "type")]
        kind: i32,
        /// ADD / DELETE.
        action: i32,
        /// Pose.
        pose: Pose,
        /// Size, m.
        scale: Vector3,
        /// Colour.
        color: ColorRGBA,
        /// How long the viewer keeps it (0: until replaced or deleted).
        lifetime: Duration,
        /// Re-transformed every frame.
        frame_locked: bool,
        /// Points of lines.
        points: Vec<Point>,
        /// Per-point colours.
        colors: Vec<ColorRGBA>,
        /// Texture (unused).
        texture_resource: String,
        /// Texture (unused).
        texture: CompressedImage,
        /// Texture coordinates (unused).
        uv_coordinates: Vec<UVCoordinate>,
        /// Text of TEXT_VIEW_FACING.
        text: String,
        /// Mesh (unused).
        mesh_resource: String,
        /// Mesh (unused).
        mesh_file: MeshFile,
        /// Mesh materials (unused).
        mesh_use_embedded_materials: bool,
    }
);

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}

impl RosMessage for MarkerArray {
    const PACKAGE: &'static str = "visualization_msgs";
    const NAME: &'static str = "MarkerArray";
    const DEFINITION: &'static str = MARKER_ARRAY;

    /// The newest stamp of its markers (it has no header of its own).
    fn stamp(&self) -> Option<crate::builtin::Time> {
        self.markers
            .iter()
            .map(|m| m.header.stamp)
            .max_by_key(|t| (t.sec, t.nanosec))
    }
}

standard!(
    /// `sensor_msgs/NavSatStatus`.
    NavSatStatus, "sensor_msgs", NAV_SAT_STATUS, {
        /// -1 no fix, 0 fix, 1 SBAS, 2 GBAS.
        status: i8,
        /// GNSS constellations (bits).
        service: u16,
    }
);

standard!(
    /// `sensor_msgs/NavSatFix`.
    NavSatFix, "sensor_msgs", NAV_SAT_FIX, {
        /// Time of the fix; frame_id names the aircraft.
        header: Header,
        /// Fix status.
        status: NavSatStatus,
        /// Latitude, degrees (WGS-84).
        latitude: f64,
        /// Longitude, degrees.
        longitude: f64,
        /// Altitude, m.
        altitude: f64,
        /// Covariance in east, north, up, m², row-major.
        position_covariance: [f64; 9],
        /// 0 unknown, 1 approximated, 2 diagonal known, 3 known.
        position_covariance_type: u8,
    }
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgdef;

    #[test]
    fn durations_from_seconds() {
        assert_eq!(
            Duration::from_s(1.5),
            Duration {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(Duration::from_s(-1.0), Duration::default());
        assert_eq!(Duration::from_s(f64::NAN), Duration::default());
        assert_eq!(Duration::from_s(1e300).sec, i32::MAX);
    }

    #[test]
    fn type_hashes_match_ros_2() {
        // as rosidl generated them in the ROS 2 Kilted wheels (share/<pkg>/msg/<Type>.json)
        for (full, hash) in [
            (
                "sensor_msgs/NavSatFix",
                "RIHS01_62223ab3fe210a15976021da7afddc9e200dc9ec75231c1b6a557fc598a65404",
            ),
            (
                "visualization_msgs/MarkerArray",
                "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf",
            ),
            (
                "builtin_interfaces/Duration",
                "RIHS01_e8d009f659816f758b75334ee1a9ca5b5c0b859843261f14c7f937349599d93b",
            ),
        ] {
            assert_eq!(msgdef::type_hash(full).unwrap(), hash, "{full}");
        }
        assert!(!msgdef::starts_with_header(
            "visualization_msgs/MarkerArray"
        ));
        assert!(msgdef::starts_with_header("sensor_msgs/NavSatFix"));
        assert!(msgdef::starts_with_header("survfuse_msgs/AdsbVehicle"));
    }

    #[test]
    fn every_standard_message_parses_and_resolves() {
        for (full, _) in DEFINITIONS {
            assert!(msgdef::schema_text(full).is_ok(), "{full}");
            assert!(msgdef::type_hash(full).is_ok(), "{full}");
        }
        let deps = msgdef::dependencies("visualization_msgs/MarkerArray").unwrap();
        for d in [
            "visualization_msgs/Marker",
            "geometry_msgs/Pose",
            "sensor_msgs/CompressedImage",
            "builtin_interfaces/Duration",
            "visualization_msgs/MeshFile",
        ] {
            assert!(deps.iter().any(|x| x == d), "{d}: {deps:?}");
        }
    }
}
