//! Rust mirrors of `msg/*.msg` (package `survfuse_msgs`): plain serde structs whose field
//! order is the wire contract (CDR through ros2-client). A test parses the `.msg` files and
//! decodes our CDR bytes with them, field by field.

use serde::{Deserialize, Serialize};

pub use crate::builtin::{HEADER_DEFINITION, Header, RosMessage, TIME_DEFINITION, Time};

macro_rules! message {
    ($(#[$m:meta])* $name:ident, $file:literal { $($(#[$fm:meta])* $f:ident : $t:ty),* $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        pub struct $name {
            $($(#[$fm])* pub $f: $t,)*
        }
        impl RosMessage for $name {
            const PACKAGE: &'static str = "survfuse_msgs";
            const NAME: &'static str = stringify!($name);
            const DEFINITION: &'static str = include_str!(concat!("../../../msg/", $file));
        }
    };
}

message!(
    /// `survfuse_msgs/AsterixPacket`: one raw datagram.
    AsterixPacket, "AsterixPacket.msg" {
        /// Receive time.
        header: Header,
        /// Origin.
        source: String,
        /// Index in its source.
        sequence: u64,
        /// ASTERIX bytes.
        data: Vec<u8>,
    }
);

message!(
    /// `survfuse_msgs/RadarPlot`.
    RadarPlot, "RadarPlot.msg" {
        /// Report time (radar clock).
        header: Header,
        /// Order among every report ingest published.
        sequence: u64,
        /// Index on this topic.
        topic_sequence: u64,
        /// Wall-clock time ingest received the datagram.
        received: Time,
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// Mode S address.
        target_address: u32,
        /// Whether the address is valid.
        has_target_address: bool,
        /// Mode 3/A.
        mode_3a: u16,
        /// Whether Mode 3/A is valid.
        has_mode_3a: bool,
        /// Identification.
        callsign: String,
        /// Seconds since midnight of the recording date, radar clock.
        time_s: f64,
        /// Plane x.
        x_m: f64,
        /// Plane y.
        y_m: f64,
        /// Height used.
        height_m: f64,
        /// Slant range.
        range_m: f64,
        /// Azimuth.
        azimuth_rad: f64,
        /// d(x, y)/dρ.
        d_range: [f64; 2],
        /// d(x, y)/dθ.
        d_azimuth_m: [f64; 2],
        /// d(x, y)/dh.
        d_height: [f64; 2],
        /// BDS 5,0 ground speed and track valid.
        has_ground_vector: bool,
        /// BDS 5,0 ground speed, m/s.
        ground_speed_mps: f64,
        /// BDS 5,0 true track, rad.
        track_angle_rad: f64,
        /// BDS 5,0 track angle rate valid.
        has_track_angle_rate: bool,
        /// BDS 5,0 track angle rate, rad/s.
        track_angle_rate_rad_s: f64,
    }
);

message!(
    /// `survfuse_msgs/AdsbReport`.
    AdsbReport, "AdsbReport.msg" {
        /// Time of applicability.
        header: Header,
        /// Order among every report ingest published.
        sequence: u64,
        /// Index on this topic.
        topic_sequence: u64,
        /// Wall-clock time ingest received the datagram.
        received: Time,
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// Mode S address.
        target_address: u32,
        /// Whether the address is valid.
        has_target_address: bool,
        /// Mode 3/A.
        mode_3a: u16,
        /// Whether Mode 3/A is valid.
        has_mode_3a: bool,
        /// Identification.
        callsign: String,
        /// Seconds since midnight of the recording date.
        time_s: f64,
        /// Plane x.
        x_m: f64,
        /// Plane y.
        y_m: f64,
        /// Height.
        height_m: f64,
        /// Latitude.
        latitude_deg: f64,
        /// Longitude.
        longitude_deg: f64,
        /// NACp.
        nacp: u8,
        /// Whether NACp is valid.
        has_nacp: bool,
        /// LSB of the position item.
        position_lsb_deg: f64,
        /// Ground speed.
        ground_speed_mps: f64,
        /// Track angle.
        track_rad: f64,
        /// Whether the ground vector is valid.
        has_ground_vector: bool,
    }
);

message!(
    /// `survfuse_msgs/RadarPlotArray`: the plots of one datagram, in one message.
    RadarPlotArray, "RadarPlotArray.msg" {
        /// The datagram's receive time and the system plane.
        header: Header,
        /// Index of this array on its topic.
        sequence: u64,
        /// Its plots, in order.
        plots: Vec<RadarPlot>,
    }
);

message!(
    /// `survfuse_msgs/AdsbReportArray`: the ADS-B reports of one datagram, in one message.
    AdsbReportArray, "AdsbReportArray.msg" {
        /// The datagram's receive time and the system plane.
        header: Header,
        /// Index of this array on its topic.
        sequence: u64,
        /// Its reports, in order.
        reports: Vec<AdsbReport>,
    }
);

message!(
    /// `survfuse_msgs/RadarNoise`.
    RadarNoise, "RadarNoise.msg" {
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// Range σ.
        sigma_range_m: f64,
        /// Azimuth σ.
        sigma_azimuth_rad: f64,
        /// Height σ.
        sigma_height_m: f64,
        /// Residuals used.
        samples: u64,
    }
);

message!(
    /// `survfuse_msgs/Segment`: a track event (a straight section or a track piece).
    Segment, "Segment.msg" {
        /// Time of the event's end.
        header: Header,
        /// Event number.
        sequence: u64,
        /// Target key.
        target: String,
        /// "straight" or "piece".
        kind: String,
        /// Which track of the target.
        track_instance: u64,
        /// Index in the track.
        index: u32,
        /// Start, s since midnight.
        start_s: f64,
        /// End.
        end_s: f64,
        /// Piece: the track's last.
        last: bool,
        /// Radars seeing a straight section.
        radars: Vec<String>,
        /// Radar noise with this event.
        noise: Vec<RadarNoise>,
        /// Radar plots.
        plots: Vec<RadarPlot>,
        /// ADS-B reports.
        adsb: Vec<AdsbReport>,
    }
);

message!(
    /// `survfuse_msgs/TrajectoryBias`.
    TrajectoryBias, "TrajectoryBias.msg" {
        /// Time of the section's end.
        header: Header,
        /// Target key.
        target: String,
        /// Section index.
        segment: u32,
        /// Start.
        start_s: f64,
        /// End.
        end_s: f64,
        /// Radars in block order.
        radars: Vec<String>,
        /// ADS-B sensors with a bias block.
        adsb: Vec<String>,
        /// Term names.
        terms: Vec<String>,
        /// Estimates, SI.
        estimate: Vec<f64>,
        /// Covariance, row-major.
        covariance: Vec<f64>,
        /// Prior σ.
        prior_sigma: Vec<f64>,
        /// Mean velocity.
        velocity_mps: [f64; 2],
        /// Reports used.
        used: u32,
        /// Reports gated.
        gated: u32,
    }
);

message!(
    /// `survfuse_msgs/RadarBias`.
    RadarBias, "RadarBias.msg" {
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// The six terms.
        estimate: [f64; 6],
        /// Their σ.
        sigma: [f64; 6],
        /// Trajectories used.
        trajectories: u32,
        /// Range noise.
        sigma_range_m: f64,
        /// Azimuth noise.
        sigma_azimuth_rad: f64,
        /// Height noise.
        sigma_height_m: f64,
    }
);

message!(
    /// `survfuse_msgs/SensorBias`.
    SensorBias, "SensorBias.msg" {
        /// Publication time.
        header: Header,
        /// Combination method.
        method: String,
        /// Time-offset convention.
        convention: String,
        /// Per radar.
        radars: Vec<RadarBias>,
        /// Covariance of all terms, row-major.
        covariance: Vec<f64>,
        /// Trajectories in all.
        trajectories: u32,
        /// Sequence number of the last event taken into account.
        version: u64,
        /// Whether this version added a section.
        changed: bool,
        /// Final.
        r#final: bool,
    }
);

message!(
    /// `survfuse_msgs/LatencyEstimate`.
    LatencyEstimate, "LatencyEstimate.msg" {
        /// Publication time.
        header: Header,
        /// Target key.
        target: String,
        /// Mode S address.
        target_address: u32,
        /// Whether the address is valid.
        has_target_address: bool,
        /// Callsign.
        callsign: String,
        /// UL, s.
        latency_s: f64,
        /// σ, s.
        sigma_s: f64,
        /// Pieces combined.
        pieces: u32,
        /// Time covered.
        coverage_s: f64,
        /// Final.
        r#final: bool,
    }
);

message!(
    /// `survfuse_msgs/ReferencePoint`.
    ReferencePoint, "ReferencePoint.msg" {
        /// Time (radars' mean clock).
        time_s: f64,
        /// Plane x.
        x_m: f64,
        /// Plane y.
        y_m: f64,
        /// Velocity x.
        vx_mps: f64,
        /// Velocity y.
        vy_mps: f64,
        /// σ x.
        sigma_x_m: f64,
        /// σ y.
        sigma_y_m: f64,
        /// Latitude.
        latitude_deg: f64,
        /// Longitude.
        longitude_deg: f64,
    }
);

message!(
    /// `survfuse_msgs/ReferenceTrajectory`.
    ReferenceTrajectory, "ReferenceTrajectory.msg" {
        /// Publication time.
        header: Header,
        /// Target key.
        target: String,
        /// "nacp" or "latency".
        model: String,
        /// Smoothed.
        smoothed: bool,
        /// UL applied.
        latency_s: f64,
        /// Which track of the target.
        track_instance: u64,
        /// Piece index in the track.
        piece: u32,
        /// The track's last piece.
        last: bool,
        /// Points.
        points: Vec<ReferencePoint>,
    }
);

message!(
    /// `survfuse_msgs/StreamStatus`.
    StreamStatus, "StreamStatus.msg" {
        /// Publication time.
        header: Header,
        /// Node name.
        node: String,
        /// Topics received.
        topics_in: Vec<String>,
        /// Counts received.
        counts_in: Vec<u64>,
        /// Topics published.
        topics_out: Vec<String>,
        /// Counts published.
        counts_out: Vec<u64>,
        /// Wall-clock time of the first message received or published.
        first_activity: Time,
        /// Wall-clock time of the last message received or published.
        last_activity: Time,
        /// Dropped.
        dropped: u64,
        /// Errors.
        errors: u64,
        /// Progress 0..1, negative if unknown.
        progress: f64,
        /// End of stream.
        end_of_stream: bool,
        /// Text.
        message: String,
    }
);

message!(
    /// `survfuse_msgs/CorrectedPlot`: a radar plot with its radar's bias removed.
    CorrectedPlot, "CorrectedPlot.msg" {
        /// Corrected time.
        header: Header,
        /// Ingest's report number.
        sequence: u64,
        /// Index on its topic.
        topic_sequence: u64,
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// Mode S address.
        target_address: u32,
        /// Whether the address is valid.
        has_target_address: bool,
        /// Mode 3/A.
        mode_3a: u16,
        /// Whether Mode 3/A is valid.
        has_mode_3a: bool,
        /// Identification.
        callsign: String,
        /// Corrected time, s since midnight.
        time_s: f64,
        /// Plane x.
        x_m: f64,
        /// Plane y.
        y_m: f64,
        /// Height.
        height_m: f64,
        /// Latitude.
        latitude_deg: f64,
        /// Longitude.
        longitude_deg: f64,
        /// Covariance, m² (xx, xy, yx, yy).
        covariance_m2: [f64; 4],
        /// The six terms removed.
        bias: [f64; 6],
        /// SensorBias version.
        bias_version: u64,
        /// Whether a bias was applied.
        corrected: bool,
        /// BDS 5,0 ground speed and track valid.
        has_ground_vector: bool,
        /// BDS 5,0 ground speed, m/s.
        ground_speed_mps: f64,
        /// BDS 5,0 true track, rad.
        track_angle_rad: f64,
        /// BDS 5,0 track angle rate valid.
        has_track_angle_rate: bool,
        /// BDS 5,0 track angle rate, rad/s.
        track_angle_rate_rad_s: f64,
        /// Ingest's receive time.
        received: Time,
        /// The corrector's publish time.
        published: Time,
    }
);

message!(
    /// `survfuse_msgs/CorrectedAdsbReport`: an ADS-B report moved forward by v·UL.
    CorrectedAdsbReport, "CorrectedAdsbReport.msg" {
        /// Time of applicability.
        header: Header,
        /// Ingest's report number.
        sequence: u64,
        /// Index on its topic.
        topic_sequence: u64,
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// Mode S address.
        target_address: u32,
        /// Mode 3/A.
        mode_3a: u16,
        /// Whether Mode 3/A is valid.
        has_mode_3a: bool,
        /// Identification.
        callsign: String,
        /// Seconds since midnight.
        time_s: f64,
        /// Plane x.
        x_m: f64,
        /// Plane y.
        y_m: f64,
        /// Height.
        height_m: f64,
        /// Latitude.
        latitude_deg: f64,
        /// Longitude.
        longitude_deg: f64,
        /// Ground speed, as reported.
        ground_speed_mps: f64,
        /// Track angle, as reported.
        track_rad: f64,
        /// Whether the ground vector is valid.
        has_ground_vector: bool,
        /// Covariance, m² (xx, xy, yx, yy).
        covariance_m2: [f64; 4],
        /// "latency" or "nacp".
        model: String,
        /// UL applied.
        latency_s: f64,
        /// Its σ.
        latency_sigma_s: f64,
        /// Whether a UL was applied.
        corrected: bool,
        /// Ingest's receive time.
        received: Time,
        /// The corrector's publish time.
        published: Time,
    }
);

message!(
    /// `survfuse_msgs/SystemTrack`: a system track of the fused air picture.
    SystemTrack, "SystemTrack.msg" {
        /// Output instant.
        header: Header,
        /// Track number.
        track_number: u16,
        /// Seconds since midnight.
        time_s: f64,
        /// Plane x.
        x_m: f64,
        /// Plane y.
        y_m: f64,
        /// Latitude.
        latitude_deg: f64,
        /// Longitude.
        longitude_deg: f64,
        /// Velocity east.
        vx_mps: f64,
        /// Velocity north.
        vy_mps: f64,
        /// Covariance of (x, y, vx, vy).
        covariance: [f64; 16],
        /// Turn rate.
        turn_rate_rad_s: f64,
        /// Probability of the CT model.
        turn_probability: f64,
        /// "straight", "right", "left".
        turn: String,
        /// Mode S address.
        target_address: u32,
        /// Whether the address is known.
        has_target_address: bool,
        /// Mode 3/A.
        mode_3a: u16,
        /// Whether Mode 3/A is known.
        has_mode_3a: bool,
        /// Identification.
        callsign: String,
        /// Last height.
        height_m: f64,
        /// Flight level.
        flight_level: f64,
        /// Whether a height is known.
        has_height: bool,
        /// Vertical rate.
        vertical_rate_mps: f64,
        /// Contributing sensors, "SAC/SIC".
        sensors: Vec<String>,
        /// Age of each one's last update.
        sensor_ages_s: Vec<f64>,
        /// Radar or not.
        sensor_is_radar: Vec<bool>,
        /// Updates.
        updates: u64,
        /// Last update time.
        last_update_s: f64,
        /// Creation time.
        created_s: f64,
        /// Ingest's receive time of the last update's report.
        received: Time,
        /// Publish time.
        published: Time,
    }
);

message!(
    /// `survfuse_msgs/AdsbVehicle`: traffic for drone stacks, laid out as
    /// `mavros_msgs/ADSBVehicle`.
    AdsbVehicle, "AdsbVehicle.msg" {
        /// Report time; the plane.
        header: Header,
        /// Mode S address.
        icao_address: u32,
        /// Identification.
        callsign: String,
        /// Latitude, degrees.
        latitude: f64,
        /// Longitude, degrees.
        longitude: f64,
        /// Height, m.
        altitude: f32,
        /// Track angle, degrees from north.
        heading: f32,
        /// Ground speed, m/s.
        hor_velocity: f32,
        /// Vertical rate, m/s.
        ver_velocity: f32,
        /// 0 pressure, 1 geometric.
        altitude_type: u8,
        /// Emitter category (0: no information).
        emitter_type: u8,
        /// Time since the report was received.
        tslc: super::stdmsg::Duration,
        /// Validity flags.
        flags: u16,
        /// Mode 3/A, octal digits as a decimal number.
        squawk: u16,
    }
);

/// [`AdsbVehicle`] under the type name MAVROS subscribes with (`mavros_msgs/ADSBVehicle`):
/// the same fields, so the same CDR bytes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct MavrosAdsbVehicle(pub AdsbVehicle);

impl RosMessage for MavrosAdsbVehicle {
    const PACKAGE: &'static str = "mavros_msgs";
    const NAME: &'static str = "ADSBVehicle";
    const DEFINITION: &'static str = AdsbVehicle::DEFINITION;
}

/// Every message of the package with its definition, for schemas and tests.
pub const MESSAGES: &[(&str, &str)] = &[
    ("AsterixPacket", AsterixPacket::DEFINITION),
    ("RadarPlot", RadarPlot::DEFINITION),
    ("AdsbReport", AdsbReport::DEFINITION),
    ("RadarPlotArray", RadarPlotArray::DEFINITION),
    ("AdsbReportArray", AdsbReportArray::DEFINITION),
    ("RadarNoise", RadarNoise::DEFINITION),
    ("Segment", Segment::DEFINITION),
    ("TrajectoryBias", TrajectoryBias::DEFINITION),
    ("RadarBias", RadarBias::DEFINITION),
    ("SensorBias", SensorBias::DEFINITION),
    ("LatencyEstimate", LatencyEstimate::DEFINITION),
    ("ReferencePoint", ReferencePoint::DEFINITION),
    ("ReferenceTrajectory", ReferenceTrajectory::DEFINITION),
    ("StreamStatus", StreamStatus::DEFINITION),
    ("CorrectedPlot", CorrectedPlot::DEFINITION),
    ("CorrectedAdsbReport", CorrectedAdsbReport::DEFINITION),
    ("SystemTrack", SystemTrack::DEFINITION),
    ("AdsbVehicle", AdsbVehicle::DEFINITION),
];
