//! survfuse on ROS 2: the message types (`msg/*.msg`, package `survfuse_msgs`, and the
//! standard ones it publishes, [`stdmsg`]), their `.msg` definitions and CDR encoding,
//! conversions from the core types, topic names and QoS; rosbag2 MCAP bags ([`bag`]); the
//! node set ([`nodes`]) with its transports and the launch files that start it ([`launch`]).
#![warn(missing_docs)]
// Numeric code indexes several arrays by the same index; iterator chains would obscure it.
#![allow(clippy::needless_range_loop)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod bag;
pub mod bench;
pub mod builtin;
pub mod cdr;
pub mod convert;
pub mod corrected;
pub mod error;
pub mod launch;
pub mod msg;
pub mod msgdef;
pub mod nodes;
pub mod stdmsg;
pub mod topics;

/// Runs `$body` with `$T` bound to the message type named `$name` (`RadarPlot`, or
/// `survfuse_msgs/msg/RadarPlot`), or evaluates `$other` for a type we do not have.
#[macro_export]
macro_rules! with_message_type {
    ($name:expr, $T:ident => $body:expr, else => $other:expr) => {{
        let n: &str = $name;
        let n = n.rsplit('/').next().unwrap_or(n);
        match n {
            "AsterixPacket" => {
                type $T = $crate::msg::AsterixPacket;
                $body
            }
            "RadarPlot" => {
                type $T = $crate::msg::RadarPlot;
                $body
            }
            "AdsbReport" => {
                type $T = $crate::msg::AdsbReport;
                $body
            }
            "RadarPlotArray" => {
                type $T = $crate::msg::RadarPlotArray;
                $body
            }
            "AdsbReportArray" => {
                type $T = $crate::msg::AdsbReportArray;
                $body
            }
            "Segment" => {
                type $T = $crate::msg::Segment;
                $body
            }
            "TrajectoryBias" => {
                type $T = $crate::msg::TrajectoryBias;
                $body
            }
            "SensorBias" => {
                type $T = $crate::msg::SensorBias;
                $body
            }
            "LatencyEstimate" => {
                type $T = $crate::msg::LatencyEstimate;
                $body
            }
            "ReferenceTrajectory" => {
                type $T = $crate::msg::ReferenceTrajectory;
                $body
            }
            "StreamStatus" => {
                type $T = $crate::msg::StreamStatus;
                $body
            }
            "CorrectedPlot" => {
                type $T = $crate::msg::CorrectedPlot;
                $body
            }
            "CorrectedAdsbReport" => {
                type $T = $crate::msg::CorrectedAdsbReport;
                $body
            }
            "SystemTrack" => {
                type $T = $crate::msg::SystemTrack;
                $body
            }
            "AdsbVehicle" => {
                type $T = $crate::msg::AdsbVehicle;
                $body
            }
            "ADSBVehicle" => {
                type $T = $crate::msg::MavrosAdsbVehicle;
                $body
            }
            "MarkerArray" => {
                type $T = $crate::stdmsg::MarkerArray;
                $body
            }
            "NavSatFix" => {
                type $T = $crate::stdmsg::NavSatFix;
                $body
            }
            _ => $other,
        }
    }};
}
