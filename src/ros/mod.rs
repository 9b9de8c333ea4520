//! ROS 2 interface of survfuse: message types (`msg/*.msg`, package `survfuse_msgs`, and the
//! standard ones it publishes, [`stdmsg`]),
//! their `.msg` definitions, conversions from the core types, topic names and QoS.

pub mod cdr;
pub mod convert;
pub mod msg;
pub mod msgdef;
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
                type $T = $crate::ros::msg::AsterixPacket;
                $body
            }
            "RadarPlot" => {
                type $T = $crate::ros::msg::RadarPlot;
                $body
            }
            "AdsbReport" => {
                type $T = $crate::ros::msg::AdsbReport;
                $body
            }
            "RadarPlotArray" => {
                type $T = $crate::ros::msg::RadarPlotArray;
                $body
            }
            "AdsbReportArray" => {
                type $T = $crate::ros::msg::AdsbReportArray;
                $body
            }
            "Segment" => {
                type $T = $crate::ros::msg::Segment;
                $body
            }
            "TrajectoryBias" => {
                type $T = $crate::ros::msg::TrajectoryBias;
                $body
            }
            "SensorBias" => {
                type $T = $crate::ros::msg::SensorBias;
                $body
            }
            "LatencyEstimate" => {
                type $T = $crate::ros::msg::LatencyEstimate;
                $body
            }
            "ReferenceTrajectory" => {
                type $T = $crate::ros::msg::ReferenceTrajectory;
                $body
            }
            "StreamStatus" => {
                type $T = $crate::ros::msg::StreamStatus;
                $body
            }
            "CorrectedPlot" => {
                type $T = $crate::ros::msg::CorrectedPlot;
                $body
            }
            "CorrectedAdsbReport" => {
                type $T = $crate::ros::msg::CorrectedAdsbReport;
                $body
            }
            "SystemTrack" => {
                type $T = $crate::ros::msg::SystemTrack;
                $body
            }
            "AdsbVehicle" => {
                type $T = $crate::ros::msg::AdsbVehicle;
                $body
            }
            "ADSBVehicle" => {
                type $T = $crate::ros::msg::MavrosAdsbVehicle;
                $body
            }
            "MarkerArray" => {
                type $T = $crate::ros::stdmsg::MarkerArray;
                $body
            }
            "NavSatFix" => {
                type $T = $crate::ros::stdmsg::NavSatFix;
                $body
            }
            _ => $other,
        }
    }};
}
