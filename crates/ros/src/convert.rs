//! Conversions between the core types and the messages. Times in messages are seconds since
//! midnight of the recording date (`time_s`), plus a UTC header stamp computed from the
//! recording date.

use std::collections::BTreeMap;

use super::msg;
use survfuse_asterix::item::{Callsign, DataSourceId};
use survfuse_core::associate::Segment;
use survfuse_core::estimate::bias::{BiasSet, RADAR_TERMS, SensorBias, TrajectoryBias};
use survfuse_core::estimate::bias::{BiasTerm, Combine};
use survfuse_core::estimate::latency::LatencyEstimate;
use survfuse_core::estimate::noise::RadarNoise;
use survfuse_core::estimate::reference::{ErrorModel, ReferencePoint, ReferenceTrajectory};
use survfuse_core::geo::{PlanePoint, SystemPlane};
use survfuse_core::report::{AdsbObs, Observation, RadarObs, Report};
use survfuse_core::results::{self, AircraftLatency, RadarBiases};
use survfuse_core::stream::correct::Corrected;
use survfuse_core::stream::{TrackEvent, TrackPiece};

/// A header stamped `time_s` after midnight of `date_days`, with no frame (messages without
/// positions).
pub fn header(date_days: i64, time_s: f64) -> msg::Header {
    msg::Header {
        stamp: msg::Time::from_unix_s(date_days as f64 * survfuse_core::time::DAY_S + time_s),
        frame_id: String::new(),
    }
}

/// A header for positions in `plane`: frame_id names the plane by its reference point
/// ([`SystemPlane::frame_id`]).
pub fn header_in(date_days: i64, time_s: f64, plane: &SystemPlane) -> msg::Header {
    msg::Header {
        frame_id: plane.frame_id(),
        ..header(date_days, time_s)
    }
}

/// How ingest numbered a report and when it received it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ingested {
    /// Order among every report published.
    pub sequence: u64,
    /// Index on its topic.
    pub topic_sequence: u64,
    /// Wall-clock receive time.
    pub received: msg::Time,
}

/// `SAC/SIC` text.
pub fn sensor_name(id: DataSourceId) -> String {
    id.to_string()
}

/// Parses `SAC/SIC`.
pub fn parse_sensor(s: &str) -> Option<DataSourceId> {
    let (a, b) = s.split_once('/')?;
    Some(DataSourceId {
        sac: a.parse().ok()?,
        sic: b.parse().ok()?,
    })
}

fn callsign_text(c: &Option<Callsign>) -> String {
    c.map(|c| c.trimmed()).unwrap_or_default()
}

fn callsign_of(s: &str) -> Option<Callsign> {
    if s.is_empty() {
        None
    } else {
        Callsign::from_text(s)
    }
}

/// A report message of type `$msg` (`RadarPlot`, `AdsbReport`): the fields every report
/// message has, from the report `$r` and how ingest took it (`$ingested`), then the fields
/// of its kind.
macro_rules! report_message {
    ($msg:path, $r:expr, $date_days:expr, $plane:expr, $ingested:expr, {
        $($field:ident: $value:expr),* $(,)?
    }) => {{
        let (r, ingested): (&Report, Ingested) = ($r, $ingested);
        $msg {
            header: header_in($date_days, r.t_s, $plane),
            sequence: ingested.sequence,
            topic_sequence: ingested.topic_sequence,
            received: ingested.received,
            sac: r.sensor.sac,
            sic: r.sensor.sic,
            target_address: r.address.unwrap_or(0),
            has_target_address: r.address.is_some(),
            mode_3a: r.mode_3a.unwrap_or(0),
            has_mode_3a: r.mode_3a.is_some(),
            callsign: callsign_text(&r.callsign),
            time_s: r.t_s,
            x_m: r.position.x_m,
            y_m: r.position.y_m,
            height_m: r.height_m,
            $($field: $value,)*
        }
    }};
}

/// The report a report message `$m` (`RadarPlot`, `AdsbReport`) carries: the fields every
/// report message has, and the observation `$obs` of its kind.
macro_rules! report_of {
    ($m:expr, $obs:expr) => {{
        let m = $m;
        Report {
            t_s: m.time_s,
            sensor: DataSourceId {
                sac: m.sac,
                sic: m.sic,
            },
            address: m.has_target_address.then_some(m.target_address),
            mode_3a: m.has_mode_3a.then_some(m.mode_3a),
            callsign: callsign_of(&m.callsign),
            position: PlanePoint {
                x_m: m.x_m,
                y_m: m.y_m,
            },
            height_m: m.height_m,
            obs: $obs,
        }
    }};
}

/// A radar report as a message (`None` for an ADS-B report).
pub fn radar_plot(
    r: &Report,
    date_days: i64,
    plane: &SystemPlane,
    ingested: Ingested,
) -> Option<msg::RadarPlot> {
    let Observation::Radar(o) = &r.obs else {
        return None;
    };
    Some(
        report_message!(msg::RadarPlot, r, date_days, plane, ingested, {
            range_m: o.range_m,
            azimuth_rad: o.azimuth_rad,
            d_range: o.d_range,
            d_azimuth_m: o.d_azimuth,
            d_height: o.d_height,
            has_ground_vector: o.ground_vector.is_some(),
            ground_speed_mps: o.ground_vector.map_or(0.0, |g| g[0]),
            track_angle_rad: o.ground_vector.map_or(0.0, |g| g[1]),
            has_track_angle_rate: o.track_rate_rad_s.is_some(),
            track_angle_rate_rad_s: o.track_rate_rad_s.unwrap_or(0.0),
        }),
    )
}

/// An ADS-B report as a message (`None` for a radar report); `plane` gives lat/lon.
pub fn adsb_report(
    r: &Report,
    date_days: i64,
    plane: &SystemPlane,
    ingested: Ingested,
) -> Option<msg::AdsbReport> {
    let Observation::Adsb(o) = &r.obs else {
        return None;
    };
    let g = plane.unproject(&r.position, r.height_m);
    Some(
        report_message!(msg::AdsbReport, r, date_days, plane, ingested, {
            latitude_deg: g.lat_deg(),
            longitude_deg: g.lon_deg(),
            nacp: o.nacp.unwrap_or(0),
            has_nacp: o.nacp.is_some(),
            position_lsb_deg: o.position_lsb_deg,
            ground_speed_mps: o.ground_speed_mps.unwrap_or(0.0),
            track_rad: o.track_rad.unwrap_or(0.0),
            has_ground_vector: o.ground_speed_mps.is_some() && o.track_rad.is_some(),
        }),
    )
}

/// A radar plot as the corrector publishes it: `c` is what [`Corrections::correct`] made
/// of it, `topic_sequence` its index on the corrected topic. Stamped `published` now.
///
/// [`Corrections::correct`]: survfuse_core::stream::correct::Corrections::correct
pub fn corrected_plot(
    m: &msg::RadarPlot,
    c: &Corrected,
    date_days: i64,
    plane: &SystemPlane,
    topic_sequence: u64,
) -> msg::CorrectedPlot {
    let cov = c.covariance_m2;
    let g = plane.unproject(&c.report.position, c.report.height_m);
    msg::CorrectedPlot {
        header: header_in(date_days, c.report.t_s, plane),
        sequence: m.sequence,
        topic_sequence,
        sac: m.sac,
        sic: m.sic,
        target_address: m.target_address,
        has_target_address: m.has_target_address,
        mode_3a: m.mode_3a,
        has_mode_3a: m.has_mode_3a,
        callsign: m.callsign.clone(),
        time_s: c.report.t_s,
        x_m: c.report.position.x_m,
        y_m: c.report.position.y_m,
        height_m: c.report.height_m,
        latitude_deg: g.lat_deg(),
        longitude_deg: g.lon_deg(),
        covariance_m2: [cov[0][0], cov[0][1], cov[1][0], cov[1][1]],
        bias: c.bias,
        bias_version: c.bias_version,
        corrected: c.corrected,
        has_ground_vector: m.has_ground_vector,
        ground_speed_mps: m.ground_speed_mps,
        track_angle_rad: m.track_angle_rad,
        has_track_angle_rate: m.has_track_angle_rate,
        track_angle_rate_rad_s: m.track_angle_rate_rad_s,
        received: m.received,
        published: msg::Time::now(),
    }
}

/// An ADS-B report as the corrector publishes it (see [`corrected_plot`]): its time stays
/// the report's; the position is the corrected one.
pub fn corrected_adsb(
    m: &msg::AdsbReport,
    c: &Corrected,
    date_days: i64,
    plane: &SystemPlane,
    topic_sequence: u64,
) -> msg::CorrectedAdsbReport {
    let cov = c.covariance_m2;
    let pos = c.report.position;
    let g = plane.unproject(&pos, m.height_m);
    msg::CorrectedAdsbReport {
        header: header_in(date_days, m.time_s, plane),
        sequence: m.sequence,
        topic_sequence,
        sac: m.sac,
        sic: m.sic,
        target_address: m.target_address,
        mode_3a: m.mode_3a,
        has_mode_3a: m.has_mode_3a,
        callsign: m.callsign.clone(),
        time_s: m.time_s,
        x_m: pos.x_m,
        y_m: pos.y_m,
        height_m: m.height_m,
        latitude_deg: g.lat_deg(),
        longitude_deg: g.lon_deg(),
        ground_speed_mps: m.ground_speed_mps,
        track_rad: m.track_rad,
        has_ground_vector: m.has_ground_vector,
        covariance_m2: [cov[0][0], cov[0][1], cov[1][0], cov[1][1]],
        model: c.ul.model().into(),
        latency_s: c.latency.map_or(0.0, |u| u.0),
        latency_sigma_s: c.latency.map_or(0.0, |u| u.1),
        corrected: c.corrected,
        received: m.received,
        published: msg::Time::now(),
    }
}

/// A radar plot message back to a report.
pub fn from_radar_plot(m: &msg::RadarPlot) -> Report {
    report_of!(
        m,
        Observation::Radar(RadarObs {
            range_m: m.range_m,
            azimuth_rad: m.azimuth_rad,
            d_range: m.d_range,
            d_azimuth: m.d_azimuth_m,
            d_height: m.d_height,
            ground_vector: m
                .has_ground_vector
                .then_some([m.ground_speed_mps, m.track_angle_rad]),
            track_rate_rad_s: m.has_track_angle_rate.then_some(m.track_angle_rate_rad_s),
        })
    )
}

/// An ADS-B report message back to a report.
pub fn from_adsb_report(m: &msg::AdsbReport) -> Report {
    report_of!(
        m,
        Observation::Adsb(AdsbObs {
            nacp: m.has_nacp.then_some(m.nacp),
            position_lsb_deg: m.position_lsb_deg,
            lat_rad: m.latitude_deg.to_radians(),
            ground_speed_mps: m.has_ground_vector.then_some(m.ground_speed_mps),
            track_rad: m.has_ground_vector.then_some(m.track_rad),
        })
    )
}

/// What makes the corrected message `C` of a report message `M` ([`corrected_plot`],
/// [`corrected_adsb`]).
pub type CorrectFn<M, C> = fn(&M, &Corrected, i64, &SystemPlane, u64) -> C;

/// A report message (`RadarPlot`, `AdsbReport`) as the corrector takes it: the report it
/// carries and the message the correction of it makes.
pub trait ReportMessage: Sized {
    /// The corrected message (`CorrectedPlot`, `CorrectedAdsbReport`).
    type Corrected: msg::RosMessage;
    /// The report it carries ([`from_radar_plot`], [`from_adsb_report`]).
    const REPORT: fn(&Self) -> Report;
    /// Its corrected message.
    const CORRECTED: CorrectFn<Self, Self::Corrected>;
}

impl ReportMessage for msg::RadarPlot {
    type Corrected = msg::CorrectedPlot;
    const REPORT: fn(&Self) -> Report = from_radar_plot;
    const CORRECTED: CorrectFn<Self, msg::CorrectedPlot> = corrected_plot;
}

impl ReportMessage for msg::AdsbReport {
    type Corrected = msg::CorrectedAdsbReport;
    const REPORT: fn(&Self) -> Report = from_adsb_report;
    const CORRECTED: CorrectFn<Self, msg::CorrectedAdsbReport> = corrected_adsb;
}

fn split(
    reports: &[Report],
    date_days: i64,
    plane: &SystemPlane,
) -> (Vec<msg::RadarPlot>, Vec<msg::AdsbReport>) {
    (
        reports
            .iter()
            .filter_map(|r| radar_plot(r, date_days, plane, Ingested::default()))
            .collect(),
        reports
            .iter()
            .filter_map(|r| adsb_report(r, date_days, plane, Ingested::default()))
            .collect(),
    )
}

/// Radar noise as messages.
pub fn noise_msgs(noise: &BTreeMap<DataSourceId, RadarNoise>) -> Vec<msg::RadarNoise> {
    noise
        .iter()
        .map(|(id, n)| msg::RadarNoise {
            sac: id.sac,
            sic: id.sic,
            sigma_range_m: n.sigma_range_m,
            sigma_azimuth_rad: n.sigma_azimuth_rad,
            sigma_height_m: n.sigma_height_m,
            samples: n.samples as u64,
        })
        .collect()
}

/// Radar noise messages back.
pub fn from_noise_msgs(m: &[msg::RadarNoise]) -> BTreeMap<DataSourceId, RadarNoise> {
    m.iter()
        .map(|n| {
            (
                DataSourceId {
                    sac: n.sac,
                    sic: n.sic,
                },
                RadarNoise {
                    sigma_range_m: n.sigma_range_m,
                    sigma_azimuth_rad: n.sigma_azimuth_rad,
                    sigma_height_m: n.sigma_height_m,
                    samples: n.samples as usize,
                },
            )
        })
        .collect()
}

/// A track event as a Segment message.
pub fn event(ev: &TrackEvent, date_days: i64, plane: &SystemPlane) -> msg::Segment {
    match ev {
        TrackEvent::Section {
            seq,
            segment: s,
            noise,
        } => {
            let (plots, adsb) = split(&s.reports, date_days, plane);
            msg::Segment {
                header: header_in(date_days, s.t_end_s, plane),
                sequence: *seq,
                target: s.key.to_string(),
                kind: "straight".into(),
                track_instance: 0,
                index: s.index,
                start_s: s.t_start_s,
                end_s: s.t_end_s,
                last: false,
                radars: s.radars.iter().map(|r| sensor_name(*r)).collect(),
                noise: noise_msgs(noise),
                plots,
                adsb,
            }
        }
        TrackEvent::Piece { seq, piece, noise } => {
            let (plots, adsb) = split(&piece.reports, date_days, plane);
            msg::Segment {
                header: header_in(date_days, piece.t_end_s, plane),
                sequence: *seq,
                target: piece.key.to_string(),
                kind: "piece".into(),
                track_instance: piece.instance,
                index: piece.index,
                start_s: piece.t_start_s,
                end_s: piece.t_end_s,
                last: piece.last,
                radars: Vec::new(),
                noise: noise_msgs(noise),
                plots,
                adsb,
            }
        }
    }
}

/// A straight section as a Segment message (event number 0, no noise).
pub fn segment(s: &Segment, date_days: i64, plane: &SystemPlane) -> msg::Segment {
    event(
        &TrackEvent::Section {
            seq: 0,
            segment: s.clone(),
            noise: BTreeMap::new(),
        },
        date_days,
        plane,
    )
}

/// The reports of a Segment message, merged in time order.
pub fn reports_of(m: &msg::Segment) -> Vec<Report> {
    let mut v: Vec<Report> = m
        .plots
        .iter()
        .map(from_radar_plot)
        .chain(m.adsb.iter().map(from_adsb_report))
        .collect();
    v.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    v
}

/// Errors converting a message back.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message} {field}: '{value}'")]
pub struct ConvertError {
    /// Message type.
    pub message: &'static str,
    /// Field.
    pub field: &'static str,
    /// Offending value.
    pub value: String,
}

/// A Segment message back to the track event it carries.
pub fn from_event(m: &msg::Segment) -> Result<TrackEvent, ConvertError> {
    let key = m.target.parse().map_err(|_| ConvertError {
        message: "Segment",
        field: "target",
        value: m.target.clone(),
    })?;
    let reports = reports_of(m);
    let noise = from_noise_msgs(&m.noise);
    match m.kind.as_str() {
        "piece" => Ok(TrackEvent::Piece {
            seq: m.sequence,
            piece: TrackPiece {
                key,
                instance: m.track_instance,
                index: m.index,
                t_start_s: m.start_s,
                t_end_s: m.end_s,
                last: m.last,
                reports,
            },
            noise,
        }),
        "straight" => {
            let radars = m
                .radars
                .iter()
                .map(|r| {
                    parse_sensor(r).ok_or_else(|| ConvertError {
                        message: "Segment",
                        field: "radars",
                        value: r.clone(),
                    })
                })
                .collect::<Result<_, _>>()?;
            Ok(TrackEvent::Section {
                seq: m.sequence,
                segment: Segment {
                    key,
                    index: m.index,
                    t_start_s: m.start_s,
                    t_end_s: m.end_s,
                    radars,
                    reports,
                },
                noise,
            })
        }
        other => Err(ConvertError {
            message: "Segment",
            field: "kind",
            value: other.into(),
        }),
    }
}

/// A trajectory bias as a message.
pub fn trajectory_bias(t: &TrajectoryBias, date_days: i64) -> msg::TrajectoryBias {
    let mut terms = Vec::new();
    for r in &t.radars {
        for k in RADAR_TERMS {
            terms.push(format!("{r}:{k}"));
        }
    }
    for a in &t.adsb {
        let n = (t.estimate.len() - t.radars.len() * 6) / t.adsb.len().max(1);
        for k in ["x_m", "y_m"].iter().take(n) {
            terms.push(format!("{a}:adsb_bias_{k}"));
        }
    }
    msg::TrajectoryBias {
        header: header(date_days, t.t_end_s),
        target: t.key.to_string(),
        segment: t.segment,
        start_s: t.t_start_s,
        end_s: t.t_end_s,
        radars: t.radars.iter().map(|r| sensor_name(*r)).collect(),
        adsb: t.adsb.iter().map(|r| sensor_name(*r)).collect(),
        terms,
        estimate: t.estimate.clone(),
        covariance: t.covariance.clone(),
        prior_sigma: t.prior_sigma.clone(),
        velocity_mps: t.velocity_mps,
        used: t.used as u32,
        gated: t.gated as u32,
    }
}

/// Sensor biases and noise as a message.
#[allow(clippy::too_many_arguments)]
pub fn sensor_bias(
    set: &BiasSet,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    method: &str,
    trajectories: usize,
    version: (u64, bool),
    is_final: bool,
    date_days: i64,
    time_s: f64,
) -> msg::SensorBias {
    msg::SensorBias {
        header: header(date_days, time_s),
        method: method.into(),
        convention: results::TIME_CONVENTION.into(),
        covariance: set.covariance.clone(),
        radars: set
            .biases
            .iter()
            .map(|s| {
                let n = noise.get(&s.sensor);
                msg::RadarBias {
                    sac: s.sensor.sac,
                    sic: s.sensor.sic,
                    estimate: s.estimate,
                    sigma: s.sigma,
                    trajectories: s.trajectories as u32,
                    sigma_range_m: n.map_or(0.0, |n| n.sigma_range_m),
                    sigma_azimuth_rad: n.map_or(0.0, |n| n.sigma_azimuth_rad),
                    sigma_height_m: n.map_or(0.0, |n| n.sigma_height_m),
                }
            })
            .collect(),
        trajectories: trajectories as u32,
        version: version.0,
        changed: version.1,
        r#final: is_final,
    }
}

/// A SensorBias message back to biases (with their covariance) and noise.
pub fn from_sensor_bias(m: &msg::SensorBias) -> (BiasSet, BTreeMap<DataSourceId, RadarNoise>) {
    let mut noise = BTreeMap::new();
    let b = m
        .radars
        .iter()
        .map(|r| {
            let id = DataSourceId {
                sac: r.sac,
                sic: r.sic,
            };
            noise.insert(
                id,
                RadarNoise {
                    sigma_range_m: r.sigma_range_m,
                    sigma_azimuth_rad: r.sigma_azimuth_rad,
                    sigma_height_m: r.sigma_height_m,
                    samples: 0,
                },
            );
            SensorBias {
                sensor: id,
                estimate: r.estimate,
                sigma: r.sigma,
                trajectories: r.trajectories as usize,
            }
        })
        .collect();
    let n = m.radars.len() * 6;
    let set = if m.covariance.len() == n * n {
        BiasSet {
            biases: b,
            covariance: m.covariance.clone(),
        }
    } else {
        BiasSet::diagonal(b)
    };
    (set, noise)
}

/// A SensorBias message as results (its method parsed once).
pub fn radar_biases(m: &msg::SensorBias) -> Result<RadarBiases, ConvertError> {
    let method: Combine = m.method.parse().map_err(|_| ConvertError {
        message: "SensorBias",
        field: "method",
        value: m.method.clone(),
    })?;
    Ok(RadarBiases {
        method: method.into(),
        is_final: m.r#final,
        radars: m
            .radars
            .iter()
            .map(|r| results::RadarBias {
                sensor: DataSourceId {
                    sac: r.sac,
                    sic: r.sic,
                },
                trajectories: u64::from(r.trajectories),
                terms: BiasTerm::ALL
                    .iter()
                    .map(|&term| results::TermEstimate {
                        term,
                        estimate: r.estimate[term.index()],
                        sigma: r.sigma[term.index()],
                        truth: None,
                        error: None,
                        crlb: None,
                    })
                    .collect(),
                noise: Some(results::RadarNoise {
                    sigma_range_m: r.sigma_range_m,
                    sigma_azimuth_rad: r.sigma_azimuth_rad,
                    sigma_height_m: Some(r.sigma_height_m),
                    samples: None,
                }),
            })
            .collect(),
        covariance: m.covariance.clone(),
    })
}

/// A LatencyEstimate message as results (its target parsed once).
pub fn aircraft_latency(m: &msg::LatencyEstimate) -> Result<AircraftLatency, ConvertError> {
    Ok(AircraftLatency {
        target: m.target.parse().map_err(|_| ConvertError {
            message: "LatencyEstimate",
            field: "target",
            value: m.target.clone(),
        })?,
        callsign: (!m.callsign.is_empty()).then(|| m.callsign.clone()),
        latency_s: m.latency_s,
        sigma_s: m.sigma_s,
        coverage_s: m.coverage_s,
        pieces: m.pieces,
        truth_s: None,
        error_s: None,
        crlb_s: None,
    })
}

/// A UL estimate as a message.
pub fn latency(
    l: &LatencyEstimate,
    is_final: bool,
    date_days: i64,
    time_s: f64,
) -> msg::LatencyEstimate {
    msg::LatencyEstimate {
        header: header(date_days, time_s),
        target: l.key.to_string(),
        target_address: l.address.unwrap_or(0),
        has_target_address: l.address.is_some(),
        callsign: l.callsign.clone().unwrap_or_default(),
        latency_s: l.latency_s,
        sigma_s: l.sigma_s,
        pieces: l.pieces.len() as u32,
        coverage_s: l.coverage_s(),
        r#final: is_final,
    }
}

/// A reference trajectory (one piece of a track) as a message.
pub fn reference(
    r: &ReferenceTrajectory,
    date_days: i64,
    plane: &SystemPlane,
) -> msg::ReferenceTrajectory {
    msg::ReferenceTrajectory {
        header: header_in(date_days, r.points.last().map_or(0.0, |p| p.t_s), plane),
        target: r.key.to_string(),
        model: r.model.name().into(),
        smoothed: r.smoothed,
        latency_s: r.latency_s,
        track_instance: r.instance,
        piece: r.piece,
        last: r.last,
        points: r
            .points
            .iter()
            .map(|p| {
                let g = plane.unproject(
                    &PlanePoint {
                        x_m: p.x_m,
                        y_m: p.y_m,
                    },
                    0.0,
                );
                msg::ReferencePoint {
                    time_s: p.t_s,
                    x_m: p.x_m,
                    y_m: p.y_m,
                    vx_mps: p.vx_mps,
                    vy_mps: p.vy_mps,
                    sigma_x_m: p.sigma_x_m,
                    sigma_y_m: p.sigma_y_m,
                    latitude_deg: g.lat_deg(),
                    longitude_deg: g.lon_deg(),
                }
            })
            .collect(),
    }
}

/// A reference trajectory message back (ADS-B count unknown: 1 if the model is latency).
pub fn from_reference(m: &msg::ReferenceTrajectory) -> Result<ReferenceTrajectory, ConvertError> {
    let key = m.target.parse().map_err(|_| ConvertError {
        message: "ReferenceTrajectory",
        field: "target",
        value: m.target.clone(),
    })?;
    let model: ErrorModel = m.model.parse().map_err(|_| ConvertError {
        message: "ReferenceTrajectory",
        field: "model",
        value: m.model.clone(),
    })?;
    Ok(ReferenceTrajectory {
        key,
        model,
        smoothed: m.smoothed,
        instance: m.track_instance,
        piece: m.piece,
        last: m.last,
        points: m
            .points
            .iter()
            .map(|p| ReferencePoint {
                t_s: p.time_s,
                x_m: p.x_m,
                y_m: p.y_m,
                vx_mps: p.vx_mps,
                vy_mps: p.vy_mps,
                sigma_x_m: p.sigma_x_m,
                sigma_y_m: p.sigma_y_m,
            })
            .collect(),
        latency_s: m.latency_s,
        adsb_reports: 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use survfuse_core::associate::TrackKey;

    #[test]
    fn keys_and_sensors_round_trip() {
        for k in [TrackKey::Address(0x3C65A1), TrackKey::Mode3A(0o1234, 7)] {
            assert_eq!(k.to_string().parse::<TrackKey>(), Ok(k));
        }
        assert_eq!(parse_sensor("20/1"), Some(DataSourceId { sac: 20, sic: 1 }));
        assert_eq!(parse_sensor("20-1"), None);
        let t = msg::Time::from_unix_s(1_700_000_000.999_999_999_6);
        assert_eq!(t.sec, 1_700_000_001);
        assert_eq!(t.nanosec, 0);
    }
}
