//! `standard_outputs`: the node set's results in standard ROS 2 messages, for tools that know
//! only those — RViz and Foxglove's 3D panel, map panels, drone stacks:
//!
//! - `/surveillance/markers` (`visualization_msgs/MarkerArray`, once per period of data time):
//!   each aircraft (an arrow along its track, or a sphere without a ground vector; green once
//!   its UL is applied, orange before) with a label, its reference trajectories (line strips,
//!   one per piece and model) and the system tracks (cylinders, with their track numbers) —
//!   in the frame `frame_id`, the system plane (x east, y north at the reference point, z up,
//!   metres). Aircraft and tracks get `marker_lifetime_s`; an aircraft silent for `stale_s`
//!   is deleted explicitly.
//! - `/surveillance/adsb/fix` (`sensor_msgs/NavSatFix`): one per aircraft and period, from its
//!   latest latency-corrected ADS-B report; `header.frame_id` is the aircraft's Mode S address
//!   (six hex digits), the covariance the report's (east, north from the plane; up from
//!   `vertical_sigma_m`).
//! - `/surveillance/traffic` (`survfuse_msgs/AdsbVehicle`, the fields of
//!   `mavros_msgs/ADSBVehicle`; with `traffic_type:=mavros` that type name, for MAVROS's
//!   `adsb/send`): the same reports as traffic — position, height, track, speed, vertical rate
//!   (from the heights of the aircraft's reports 4 to 10 s apart), callsign, squawk, the time
//!   since ingest received the report.
//!
//! Everything is driven by data time (the reports' own times), so a replay at any speed gives
//! the same messages.

use std::collections::{BTreeMap, HashMap, VecDeque};
use survfuse_core::associate::TrackKey;
use survfuse_core::estimate::reference::ErrorModel;

use super::params::{Positive, Seconds};
use super::runner::{Ending, Node, Pub, Setup};
use crate::msg::{
    AdsbVehicle, CorrectedAdsbReport, Header, MavrosAdsbVehicle, ReferenceTrajectory, SystemTrack,
    Time,
};
use crate::stdmsg::{
    ColorRGBA, Duration, Marker, MarkerArray, NavSatFix, NavSatStatus, Point, Pose, Quaternion,
    Vector3, marker,
};
use crate::topics;
use survfuse_core::geo::SystemPlane;

crate::node_params! {
    /// Parameters of `standard_outputs`.
    pub struct OutputsParams {
        /// Period of data time, s (at least 1 ms): at most one NavSatFix and one traffic
        /// message per aircraft, and one MarkerArray, per period.
        period_s: Seconds = Seconds(1.0),
        /// The frame of the markers (RViz's fixed frame): the system plane.
        frame_id: String = "survfuse_plane".to_string(),
        /// Size of an aircraft's marker, m (a FIR-wide view needs about a kilometre).
        marker_scale_m: Positive = Positive(1000.0),
        /// How long a viewer shows an aircraft or a track marker that is not renewed, s
        /// (0: until deleted).
        marker_lifetime_s: Seconds = Seconds(10.0),
        /// Markers of the reference trajectories too.
        references: bool = true,
        /// Take the system tracks (`/surveillance/tracks`) and end after fusion_tracker.
        tracks: bool = true,
        /// An aircraft not heard of for this long (data time) is forgotten and its markers
        /// deleted, s.
        stale_s: Seconds = Seconds(60.0),
        /// Message type of `/surveillance/traffic`: `survfuse` (survfuse_msgs/AdsbVehicle) or
        /// `mavros` (mavros_msgs/ADSBVehicle: the same fields).
        traffic_type: String = "survfuse".to_string(),
        /// What the reports' heights are: `geometric` (ingest's default) or `pressure`
        /// (ingest with geometric_height:=false), for altitude_type.
        altitude_type: String = "geometric".to_string(),
        /// Vertical σ of the NavSatFix covariance, m: ADS-B reports carry no vertical
        /// accuracy survfuse decodes; 23 m is GVA 2's 45 m bound taken as 95 %.
        vertical_sigma_m: Positive = Positive(23.0),
    }
}

/// What the node receives.
pub enum Input {
    /// A latency-corrected ADS-B report.
    Adsb(CorrectedAdsbReport),
    /// A piece of reference trajectory.
    Reference(ReferenceTrajectory),
    /// A system track.
    Track(SystemTrack),
}

enum Traffic {
    Ours(Pub<AdsbVehicle>),
    Mavros(Pub<MavrosAdsbVehicle>),
}

impl Traffic {
    async fn send(&self, m: AdsbVehicle) -> anyhow::Result<()> {
        match self {
            Traffic::Ours(p) => p.send(m).await,
            Traffic::Mavros(p) => p.send(MavrosAdsbVehicle(m)).await,
        }
    }
}

/// What the node keeps of one aircraft.
struct Aircraft {
    last_s: f64,
    published_s: f64,
    height_m: f64,
    /// (time, height) of the last 10 s of reports, for the vertical rate.
    heights: VecDeque<(f64, f64)>,
}

/// The vertical rate from reports 4 to 10 s apart (None before there are such).
fn vertical_rate(heights: &VecDeque<(f64, f64)>, t_s: f64, h_m: f64) -> Option<f64> {
    // the oldest report at most 10 s back, if it is at least 4 s back
    let &(t0, h0) = heights.iter().find(|(t, _)| t_s - t <= 10.0)?;
    let dt = t_s - t0;
    (dt >= 4.0).then(|| (h_m - h0) / dt)
}

/// A Mode 3/A code (12 bits, four octal digits) as MAVLink's squawk: the digits as a
/// decimal number.
fn squawk(code: u16) -> u16 {
    let d = |k: u16| (code >> (3 * k)) & 7;
    d(3) * 1000 + d(2) * 100 + d(1) * 10 + d(0)
}

/// Track angle (rad clockwise from north) → yaw in the plane (rad counter-clockwise from x).
fn yaw_of_track(track_rad: f64) -> f64 {
    std::f64::consts::FRAC_PI_2 - track_rad
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

/// A text marker `dz` above `at`, `size` high (namespace, id and colour to be set).
fn label(
    header: Header,
    at: &Point,
    dz: f64,
    size: f64,
    lifetime: Duration,
    text: String,
) -> Marker {
    Marker {
        header,
        kind: marker::TEXT_VIEW_FACING,
        action: marker::ADD,
        pose: Pose {
            position: Point {
                z: at.z + dz,
                ..at.clone()
            },
            orientation: Quaternion::yaw(0.0),
        },
        scale: Vector3 {
            x: 0.0,
            y: 0.0,
            z: size,
        },
        lifetime,
        text,
        ..Default::default()
    }
}

/// A stable marker id for a reference piece.
fn piece_id(target: &str, instance: u64, piece: u32) -> i32 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (target, instance, piece).hash(&mut h);
    (h.finish() & 0x7fff_ffff) as i32
}

/// The node.
pub struct StandardOutputs {
    p: OutputsParams,
    plane: Option<SystemPlane>,
    markers: Pub<MarkerArray>,
    fix: Pub<NavSatFix>,
    traffic: Traffic,
    aircraft: HashMap<u32, Aircraft>,
    /// Markers to send with the next MarkerArray, by (namespace, id).
    pending: BTreeMap<(String, i32), Marker>,
    /// Data time of the next MarkerArray.
    next_markers_s: Option<f64>,
    newest_s: f64,
    newest_stamp: Time,
    geometric: bool,
    counts: Counts,
}

#[derive(Default)]
struct Counts {
    reports: u64,
    references: u64,
    tracks: u64,
    fixes: u64,
    traffic: u64,
    marker_arrays: u64,
    markers: u64,
    deleted: u64,
    other_plane: u64,
}

impl StandardOutputs {
    fn header(&self, stamp: Time) -> Header {
        Header {
            stamp,
            frame_id: self.p.frame_id.clone(),
        }
    }

    fn lifetime(&self) -> Duration {
        Duration::from_s(self.p.marker_lifetime_s.0)
    }

    fn period(&self) -> f64 {
        self.p.period_s.0.max(1e-3)
    }

    /// Whether a message in `frame` is in our plane (learning it from the first).
    fn same_plane(&mut self, frame: &str) -> bool {
        match (SystemPlane::from_frame_id(frame), self.plane) {
            (Some(p), None) => {
                self.plane = Some(p);
                true
            }
            (Some(p), Some(q)) => p.same_as(&q),
            (None, _) => true,
        }
    }

    fn queue(&mut self, m: Marker) {
        self.pending.insert((m.ns.clone(), m.id), m);
    }

    async fn adsb(&mut self, m: CorrectedAdsbReport) -> anyhow::Result<()> {
        self.counts.reports += 1;
        if !self.same_plane(&m.header.frame_id) {
            self.counts.other_plane += 1;
            return Ok(());
        }
        let t = m.time_s;
        if !(t.is_finite() && m.latitude_deg.is_finite() && m.longitude_deg.is_finite()) {
            return Ok(());
        }
        if t >= self.newest_s {
            self.newest_stamp = m.header.stamp;
        }
        self.advance(t).await?;
        let period = self.period();
        let a = self.aircraft.entry(m.target_address).or_insert(Aircraft {
            last_s: t,
            published_s: f64::NEG_INFINITY,
            height_m: m.height_m,
            heights: VecDeque::new(),
        });
        while a.heights.front().is_some_and(|(tf, _)| t - tf > 10.0) {
            a.heights.pop_front();
        }
        let vz = vertical_rate(&a.heights, t, m.height_m);
        if a.heights.back().is_none_or(|(tb, _)| t > *tb) {
            a.heights.push_back((t, m.height_m));
        }
        a.last_s = a.last_s.max(t);
        a.height_m = m.height_m;
        if t - a.published_s < period {
            return Ok(());
        }
        a.published_s = t;
        self.publish_aircraft(&m, vz).await
    }

    async fn publish_aircraft(
        &mut self,
        m: &CorrectedAdsbReport,
        vz: Option<f64>,
    ) -> anyhow::Result<()> {
        let stamp = m.header.stamp;
        let name = format!("{:06X}", m.target_address);
        // NavSatFix: the plane's x, y are east and north at the reference point
        let c = m.covariance_m2;
        let vs = self.p.vertical_sigma_m.0;
        self.fix
            .send(NavSatFix {
                header: Header {
                    stamp,
                    frame_id: name.clone(),
                },
                status: NavSatStatus {
                    status: 0,
                    service: 0,
                },
                latitude: m.latitude_deg,
                longitude: m.longitude_deg,
                altitude: m.height_m,
                position_covariance: [c[0], c[1], 0.0, c[2], c[3], 0.0, 0.0, 0.0, vs * vs],
                position_covariance_type: 1,
            })
            .await?;
        self.counts.fixes += 1;
        let callsign = m.callsign.trim().to_string();
        let mut flags = 1 | 2; // coordinates, altitude
        if m.has_ground_vector {
            flags |= 4 | 8;
        }
        if !callsign.is_empty() {
            flags |= 16;
        }
        if m.has_mode_3a {
            flags |= 32;
        }
        if vz.is_some() {
            flags |= 128;
        }
        let heading = m.track_rad.to_degrees().rem_euclid(360.0);
        let tslc = Time::now().unix_s() - m.received.unix_s();
        self.traffic
            .send(AdsbVehicle {
                header: Header {
                    stamp,
                    frame_id: m.header.frame_id.clone(),
                },
                icao_address: m.target_address,
                callsign: callsign.clone(),
                latitude: m.latitude_deg,
                longitude: m.longitude_deg,
                altitude: m.height_m as f32,
                heading: if m.has_ground_vector {
                    heading as f32
                } else {
                    0.0
                },
                hor_velocity: if m.has_ground_vector {
                    m.ground_speed_mps as f32
                } else {
                    0.0
                },
                ver_velocity: vz.unwrap_or(0.0) as f32,
                altitude_type: u8::from(self.geometric),
                emitter_type: 0,
                tslc: if m.received.sec > 0 {
                    Duration::from_s(tslc)
                } else {
                    Duration::default()
                },
                flags,
                squawk: if m.has_mode_3a { squawk(m.mode_3a) } else { 0 },
            })
            .await?;
        self.counts.traffic += 1;
        // the aircraft and its label
        let s = self.p.marker_scale_m.0;
        let position = Point {
            x: m.x_m,
            y: m.y_m,
            z: m.height_m,
        };
        let id = (m.target_address & 0x7fff_ffff) as i32;
        let (kind, orientation, scale) = if m.has_ground_vector {
            (
                marker::ARROW,
                Quaternion::yaw(yaw_of_track(m.track_rad)),
                Vector3 {
                    x: 2.0 * s,
                    y: s / 2.0,
                    z: s / 2.0,
                },
            )
        } else {
            (
                marker::SPHERE,
                Quaternion::yaw(0.0),
                Vector3 { x: s, y: s, z: s },
            )
        };
        let header = self.header(stamp);
        let lifetime = self.lifetime();
        self.queue(Marker {
            header: header.clone(),
            ns: "aircraft".into(),
            id,
            kind,
            action: marker::ADD,
            pose: Pose {
                position: position.clone(),
                orientation,
            },
            scale,
            color: if m.corrected {
                color(0.25, 0.75, 0.25, 1.0)
            } else {
                color(1.0, 0.5, 0.0, 1.0)
            },
            lifetime: lifetime.clone(),
            ..Default::default()
        });
        self.queue(Marker {
            ns: "aircraft_label".into(),
            id,
            color: color(1.0, 1.0, 1.0, 1.0),
            ..label(
                header,
                &position,
                1.5 * s,
                s,
                lifetime,
                if callsign.is_empty() { name } else { callsign },
            )
        });
        Ok(())
    }

    fn reference(&mut self, r: ReferenceTrajectory) {
        self.counts.references += 1;
        if !self.p.references || r.points.is_empty() || !self.same_plane(&r.header.frame_id) {
            return;
        }
        let z = match r.target.parse() {
            Ok(TrackKey::Address(a)) => self.aircraft.get(&a).map_or(0.0, |a| a.height_m),
            _ => 0.0,
        };
        let latency = r.model.parse() == Ok(ErrorModel::Latency);
        let header = self.header(r.header.stamp);
        self.queue(Marker {
            header,
            ns: format!("reference_{}", r.model),
            id: piece_id(&r.target, r.track_instance, r.piece),
            kind: marker::LINE_STRIP,
            action: marker::ADD,
            pose: Pose {
                position: Point::default(),
                orientation: Quaternion::yaw(0.0),
            },
            scale: Vector3 {
                x: self.p.marker_scale_m.0 / 10.0,
                y: 0.0,
                z: 0.0,
            },
            color: if latency {
                color(0.25, 0.5, 1.0, 1.0)
            } else {
                color(0.75, 0.75, 0.75, 0.75)
            },
            points: r
                .points
                .iter()
                .filter(|p| p.x_m.is_finite() && p.y_m.is_finite())
                .map(|p| Point {
                    x: p.x_m,
                    y: p.y_m,
                    z,
                })
                .collect(),
            ..Default::default()
        });
    }

    fn track(&mut self, t: SystemTrack) {
        self.counts.tracks += 1;
        if !(self.same_plane(&t.header.frame_id) && t.x_m.is_finite() && t.y_m.is_finite()) {
            return;
        }
        let s = self.p.marker_scale_m.0;
        let header = self.header(t.header.stamp);
        let lifetime = self.lifetime();
        let id = i32::from(t.track_number);
        let position = Point {
            x: t.x_m,
            y: t.y_m,
            z: if t.has_height { t.height_m } else { 0.0 },
        };
        self.queue(Marker {
            header: header.clone(),
            ns: "tracks".into(),
            id,
            kind: marker::CYLINDER,
            action: marker::ADD,
            pose: Pose {
                position: position.clone(),
                orientation: Quaternion::yaw(0.0),
            },
            scale: Vector3 {
                x: 1.5 * s,
                y: 1.5 * s,
                z: s / 4.0,
            },
            color: color(0.25, 0.5, 1.0, 0.5),
            lifetime: lifetime.clone(),
            ..Default::default()
        });
        self.queue(Marker {
            ns: "track_label".into(),
            id,
            color: color(0.5, 0.75, 1.0, 1.0),
            ..label(
                header,
                &position,
                -1.5 * s,
                s,
                lifetime,
                format!("T{}", t.track_number),
            )
        });
    }

    /// Moves data time to `t`: at each period boundary passed, forgets stale aircraft and
    /// sends what is pending.
    async fn advance(&mut self, t: f64) -> anyhow::Result<()> {
        self.newest_s = self.newest_s.max(t);
        let period = self.period();
        let next = *self
            .next_markers_s
            .get_or_insert_with(|| ((t / period).floor() + 1.0) * period);
        if t < next {
            return Ok(());
        }
        self.next_markers_s = Some(((t / period).floor() + 1.0) * period);
        let stale = self.p.stale_s.0;
        let gone: Vec<u32> = self
            .aircraft
            .iter()
            .filter(|(_, a)| t - a.last_s > stale)
            .map(|(k, _)| *k)
            .collect();
        let stamp = self.newest_stamp;
        for k in gone {
            self.aircraft.remove(&k);
            self.counts.deleted += 1;
            let id = (k & 0x7fff_ffff) as i32;
            for ns in ["aircraft", "aircraft_label"] {
                self.queue(Marker {
                    header: self.header(stamp),
                    ns: ns.into(),
                    id,
                    action: marker::DELETE,
                    ..Default::default()
                });
            }
        }
        self.flush().await
    }

    async fn flush(&mut self) -> anyhow::Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let markers: Vec<Marker> = std::mem::take(&mut self.pending).into_values().collect();
        self.counts.markers += markers.len() as u64;
        self.markers.send(MarkerArray { markers }).await?;
        self.counts.marker_arrays += 1;
        Ok(())
    }
}

impl Node for StandardOutputs {
    type Params = OutputsParams;
    type Input = Input;
    const EXEC: &'static str = "standard_outputs";
    const ABOUT: &'static str = "puts the aircraft, references and system tracks out as standard ROS 2 messages: MarkerArray (RViz, Foxglove), NavSatFix, and traffic in the fields of mavros_msgs/ADSBVehicle";

    fn upstream(p: &OutputsParams) -> Vec<String> {
        let mut u = vec!["adsb_latency_corrector".to_string()];
        if p.tracks {
            u.push("fusion_tracker".into());
        }
        u
    }

    async fn create(p: OutputsParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        let bad = |name: &str, reason: String| super::params::ParamError::Value {
            name: name.into(),
            reason,
        };
        let traffic = match p.traffic_type.as_str() {
            "survfuse" => Traffic::Ours(s.publisher(topics::TRAFFIC)?),
            "mavros" => Traffic::Mavros(s.publisher(topics::TRAFFIC)?),
            other => {
                return Err(bad("traffic_type", format!("'{other}' (survfuse or mavros)")).into());
            }
        };
        let geometric = match p.altitude_type.as_str() {
            "geometric" => true,
            "pressure" => false,
            other => {
                return Err(bad(
                    "altitude_type",
                    format!("'{other}' (geometric or pressure)"),
                )
                .into());
            }
        };
        if p.frame_id.trim().is_empty() {
            return Err(bad("frame_id", "empty".into()).into());
        }
        s.subscribe_seq::<CorrectedAdsbReport>(topics::ADSB_CORRECTED, Input::Adsb, |m| {
            m.topic_sequence
        })?;
        if p.references {
            s.subscribe::<ReferenceTrajectory>(topics::REFERENCE, Input::Reference)?;
        }
        if p.tracks {
            s.subscribe::<SystemTrack>(topics::TRACKS, Input::Track)?;
        }
        Ok(StandardOutputs {
            plane: s.common.plane,
            markers: s.publisher(topics::MARKERS)?,
            fix: s.publisher(topics::FIX)?,
            traffic,
            aircraft: HashMap::new(),
            pending: BTreeMap::new(),
            next_markers_s: None,
            newest_s: 0.0,
            newest_stamp: Time::default(),
            geometric,
            counts: Counts::default(),
            p,
        })
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        match i {
            Input::Adsb(m) => self.adsb(m).await,
            Input::Reference(r) => {
                self.reference(r);
                Ok(())
            }
            Input::Track(t) => {
                self.track(t);
                Ok(())
            }
        }
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        self.flush().await?;
        let c = &self.counts;
        Ok(Ending {
            summary: format!(
                "{} corrected ADS-B reports, {} reference pieces, {} system track messages in; {} NavSatFix, {} traffic, {} MarkerArrays ({} markers, {} aircraft deleted) out{}",
                c.reports,
                c.references,
                c.tracks,
                c.fixes,
                c.traffic,
                c.marker_arrays,
                c.markers,
                c.deleted,
                if c.other_plane > 0 {
                    format!("; {} reports in another plane skipped", c.other_plane)
                } else {
                    String::new()
                }
            ),
            lost_data: c.other_plane > 0,
            dropped: c.other_plane,
            errors: 0,
        })
    }

    fn progress(&self) -> (f64, f64) {
        (-1.0, self.newest_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squawks_are_octal_digits_in_decimal() {
        assert_eq!(squawk(0o7000), 7000);
        assert_eq!(squawk(0o7700), 7700);
        assert_eq!(squawk(0o1234), 1234);
        assert_eq!(squawk(0), 0);
    }

    #[test]
    fn vertical_rate_needs_four_to_ten_seconds() {
        let mut h = VecDeque::new();
        assert_eq!(vertical_rate(&h, 0.0, 100.0), None);
        h.push_back((0.0, 100.0));
        assert_eq!(vertical_rate(&h, 3.0, 110.0), None);
        assert_eq!(vertical_rate(&h, 5.0, 150.0), Some(10.0));
        assert_eq!(vertical_rate(&h, 11.0, 150.0), None);
        // a report more than 10 s back is passed over for a later one
        h.push_back((2.0, 120.0));
        assert_eq!(vertical_rate(&h, 10.5, 137.0), Some(2.0));
    }

    #[test]
    fn track_angles_become_plane_yaws() {
        // north → +y (yaw 90°), east → +x (yaw 0)
        assert!((yaw_of_track(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(yaw_of_track(std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
