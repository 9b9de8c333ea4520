//! Topic names, message types and QoS of the node set.
//!
//! [`TOPICS`] lists every topic with its message type and QoS (history depth, latched or
//! not, what flow control lets be in flight); the topic table of the book's node-set page
//! (`docs/src/nodes.md`) shows the same.
//! SensorBias keeps its last 1 000 versions and is latched: a subscriber that takes the
//! segment events itself (the corrector) needs every version, a late one gets the latest.
//!
//! Reliable writers block (rather than drop) when their window is full, so a fast input is
//! slowed to what the subscribers keep up with instead of losing messages.

/// Raw datagrams.
pub const PACKETS: &str = "/asterix/packets";
/// Radar plots.
pub const PLOTS: &str = "/surveillance/radar/plots";
/// The radar plots of each datagram in one message (ingest's `publish_arrays`).
pub const PLOT_ARRAYS: &str = "/surveillance/radar/plot_arrays";
/// ADS-B reports.
pub const ADSB: &str = "/surveillance/adsb/reports";
/// The ADS-B reports of each datagram in one message (ingest's `publish_arrays`).
pub const ADSB_ARRAYS: &str = "/surveillance/adsb/report_arrays";
/// Sections and tracks.
pub const SEGMENTS: &str = "/surveillance/segments";
/// Per-trajectory radar biases.
pub const TRAJECTORY_BIAS: &str = "/surveillance/radar/trajectory_bias";
/// Sensor biases (latched).
pub const SENSOR_BIAS: &str = "/surveillance/radar/bias";
/// UL per aircraft.
pub const LATENCY: &str = "/surveillance/adsb/latency";
/// Reference trajectories.
pub const REFERENCE: &str = "/surveillance/reference";
/// Progress and end of stream.
pub const STATUS: &str = "/surveillance/status";
/// Bias-corrected radar plots.
pub const PLOTS_CORRECTED: &str = "/surveillance/radar/plots_corrected";
/// Latency-corrected ADS-B reports.
pub const ADSB_CORRECTED: &str = "/surveillance/adsb/reports_corrected";

/// System tracks.
pub const TRACKS: &str = "/surveillance/tracks";

/// Aircraft, references and system tracks as RViz/Foxglove markers (standard_outputs).
pub const MARKERS: &str = "/surveillance/markers";
/// One NavSatFix per aircraft and period, frame_id the aircraft (standard_outputs).
pub const FIX: &str = "/surveillance/adsb/fix";
/// Traffic in the fields of mavros_msgs/ADSBVehicle (standard_outputs).
pub const TRAFFIC: &str = "/surveillance/traffic";

/// How a topic is delivered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicQos {
    /// Keep-last depth.
    pub depth: usize,
    /// Transient local (late subscribers get the last `depth` messages).
    pub latched: bool,
    /// Flow control: a publishing node holds while a subscribing node has taken this many
    /// fewer than were published (0: never held). Half the depth leaves room for
    /// statuses that are late.
    pub in_flight: u64,
    /// And at most this many bytes of it (CDR; 0: no limit): what a reader holds back while
    /// a lost fragment is repaired must stay under RustDDS's 16 MiB, or it gives the
    /// missing sample up.
    pub in_flight_bytes: u64,
}

/// Segments in flight to a subscriber: half the history, and at most 8 MiB of them — they
/// are large (all reports of up to 10 min of a target: about 0.1 MB on the thesis feed,
/// 0.5–1.5 MB on the busy-FIR one), and RustDDS gives up a missing sample when more than
/// 16 MiB wait behind it.
const SEGMENTS_IN_FLIGHT: u64 = 150;
const SEGMENTS_IN_FLIGHT_BYTES: u64 = 8 << 20;

/// The history of the per-report topics (packets, plots, ADS-B reports and their corrected
/// forms), and what may be in flight on them: half of it, as for every topic. Each sample
/// costs about 0.5 KB in the writer's history and again in each subscribing process's
/// cache (RustDDS keeps `depth` samples, taken or not), so the depth is memory; 25 000 in
/// flight is half a second at the node set's 50 000 reports/s, several status periods.
const REPORTS_DEPTH: usize = 50_000;
const REPORTS_IN_FLIGHT: u64 = 25_000;

/// The same for the per-datagram arrays of reports (5.5 reports a datagram on the thesis
/// feed, up to a few dozen on real radar feeds): 5 000 arrays, and at most 8 MiB of them in
/// flight, as for the segments (RustDDS gives a missing sample up when more than 16 MiB
/// wait behind it).
const ARRAYS_DEPTH: usize = 10_000;
const ARRAYS_IN_FLIGHT: u64 = 5_000;
const ARRAYS_IN_FLIGHT_BYTES: u64 = 8 << 20;

/// Every topic with its message type and QoS.
pub const TOPICS: &[(&str, &str, TopicQos)] = &[
    (
        PACKETS,
        "AsterixPacket",
        TopicQos {
            depth: REPORTS_DEPTH,
            latched: false,
            in_flight: REPORTS_IN_FLIGHT,
            in_flight_bytes: 0,
        },
    ),
    (
        PLOTS,
        "RadarPlot",
        TopicQos {
            depth: REPORTS_DEPTH,
            latched: false,
            in_flight: REPORTS_IN_FLIGHT,
            in_flight_bytes: 0,
        },
    ),
    (
        PLOT_ARRAYS,
        "RadarPlotArray",
        TopicQos {
            depth: ARRAYS_DEPTH,
            latched: false,
            in_flight: ARRAYS_IN_FLIGHT,
            in_flight_bytes: ARRAYS_IN_FLIGHT_BYTES,
        },
    ),
    (
        ADSB_ARRAYS,
        "AdsbReportArray",
        TopicQos {
            depth: ARRAYS_DEPTH,
            latched: false,
            in_flight: ARRAYS_IN_FLIGHT,
            in_flight_bytes: ARRAYS_IN_FLIGHT_BYTES,
        },
    ),
    (
        ADSB,
        "AdsbReport",
        TopicQos {
            depth: REPORTS_DEPTH,
            latched: false,
            in_flight: REPORTS_IN_FLIGHT,
            in_flight_bytes: 0,
        },
    ),
    (
        SEGMENTS,
        "Segment",
        TopicQos {
            // latched: a restarted estimator or corrector gets the events published before
            // it started (the last 300: the thesis hour has 282), and its results equal an
            // undisturbed run's. The writer retains them, and each subscribing process
            // keeps as many: 0.5–1.5 MB each on the busy-FIR feed, where 300 are two
            // minutes of events
            depth: 300,
            latched: true,
            in_flight: SEGMENTS_IN_FLIGHT,
            in_flight_bytes: SEGMENTS_IN_FLIGHT_BYTES,
        },
    ),
    (
        TRAJECTORY_BIAS,
        "TrajectoryBias",
        TopicQos {
            // one per section, 29 KB each at ten radars (the covariance of all their
            // terms): the end-of-stream burst of every open section's is held by flow
            // control, not by the history
            depth: 1_000,
            latched: false,
            in_flight: 500,
            in_flight_bytes: 0,
        },
    ),
    (
        SENSOR_BIAS,
        "SensorBias",
        TopicQos {
            // one per new bias version; a subscriber that falls behind must not miss one
            depth: 1_000,
            latched: true,
            in_flight: 500,
            in_flight_bytes: 0,
        },
    ),
    (
        LATENCY,
        "LatencyEstimate",
        TopicQos {
            depth: 1_000,
            latched: false,
            in_flight: 500,
            in_flight_bytes: 0,
        },
    ),
    (
        REFERENCE,
        "ReferenceTrajectory",
        TopicQos {
            depth: 1_000,
            latched: false,
            in_flight: 100,
            in_flight_bytes: 0,
        },
    ),
    (
        STATUS,
        "StreamStatus",
        TopicQos {
            depth: 100,
            latched: false,
            in_flight: 0,
            in_flight_bytes: 0,
        },
    ),
    (
        PLOTS_CORRECTED,
        "CorrectedPlot",
        TopicQos {
            depth: REPORTS_DEPTH,
            latched: false,
            in_flight: REPORTS_IN_FLIGHT,
            in_flight_bytes: 0,
        },
    ),
    (
        ADSB_CORRECTED,
        "CorrectedAdsbReport",
        TopicQos {
            depth: REPORTS_DEPTH,
            latched: false,
            in_flight: REPORTS_IN_FLIGHT,
            in_flight_bytes: 0,
        },
    ),
    (
        TRACKS,
        "SystemTrack",
        TopicQos {
            depth: 10_000,
            latched: false,
            in_flight: 5_000,
            in_flight_bytes: 0,
        },
    ),
    (
        MARKERS,
        "visualization_msgs/msg/MarkerArray",
        TopicQos {
            // large messages (every aircraft of a period): a short history
            depth: 100,
            latched: false,
            in_flight: 20,
            in_flight_bytes: 0,
        },
    ),
    (
        FIX,
        "sensor_msgs/msg/NavSatFix",
        TopicQos {
            depth: 10_000,
            latched: false,
            in_flight: 5_000,
            in_flight_bytes: 0,
        },
    ),
    (
        TRAFFIC,
        "AdsbVehicle",
        TopicQos {
            depth: 10_000,
            latched: false,
            in_flight: 5_000,
            in_flight_bytes: 0,
        },
    ),
];

/// The QoS of a topic (unknown topics: a data topic's).
pub fn qos_of(topic: &str) -> TopicQos {
    TOPICS.iter().find(|(t, _, _)| *t == topic).map_or(
        TopicQos {
            depth: 1_000,
            latched: false,
            in_flight: 500,
            in_flight_bytes: 0,
        },
        |(_, _, q)| *q,
    )
}

/// The message type of a topic.
pub fn type_of(topic: &str) -> Option<&'static str> {
    TOPICS
        .iter()
        .find(|(t, _, _)| *t == topic)
        .map(|(_, ty, _)| *ty)
}
