//! What every message stands on: the [`RosMessage`] trait, `builtin_interfaces/Time` and
//! `std_msgs/Header`.

use serde::{Deserialize, Serialize};

/// A ROS 2 message of ours (or one of its standard dependencies).
pub trait RosMessage:
    Serialize + for<'de> Deserialize<'de> + Clone + Send + Sync + 'static
{
    /// Package, e.g. `survfuse_msgs`.
    const PACKAGE: &'static str;
    /// Type name, e.g. `RadarPlot`.
    const NAME: &'static str;
    /// The `.msg` text.
    const DEFINITION: &'static str;

    /// For a message that does not begin with a `std_msgs/Header`: the time it is about
    /// (the recorder's stamp for it). Messages with a header leave it `None`.
    fn stamp(&self) -> Option<Time> {
        None
    }
}

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds since the Unix epoch.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

impl Time {
    /// From Unix seconds (clamped to the i32 range of the field).
    pub fn from_unix_s(t: f64) -> Self {
        if !t.is_finite() {
            return Time::default();
        }
        let sec = t.floor();
        let mut nanosec = ((t - sec) * 1e9).round();
        let mut sec = sec;
        if nanosec >= 1e9 {
            nanosec -= 1e9;
            sec += 1.0;
        }
        Time {
            sec: sec.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32,
            nanosec: nanosec as u32,
        }
    }

    /// The host's wall-clock time now.
    pub fn now() -> Self {
        Time::from_unix_s(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64()),
        )
    }

    /// Unix seconds.
    pub fn unix_s(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Frame of the data.
    pub frame_id: String,
}

/// `builtin_interfaces/Time` definition.
pub const TIME_DEFINITION: &str = "int32 sec\nuint32 nanosec\n";
/// `std_msgs/Header` definition.
pub const HEADER_DEFINITION: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";

impl RosMessage for Header {
    const PACKAGE: &'static str = "std_msgs";
    const NAME: &'static str = "Header";
    const DEFINITION: &'static str = HEADER_DEFINITION;
}

impl RosMessage for Time {
    const PACKAGE: &'static str = "builtin_interfaces";
    const NAME: &'static str = "Time";
    const DEFINITION: &'static str = TIME_DEFINITION;
}
