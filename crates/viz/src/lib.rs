//! Rerun logging of the node set's topics (feature `rerun`): a map (WGS-84), the system
//! plane, each radar's six bias terms converging (estimate ± σ, per-trajectory estimates,
//! truth), each aircraft's uncompensated latency, reference-trajectory errors against truth,
//! and a per-aircraft table, with the measurement UTC time as the `time` timeline and a
//! default blueprint sent with the recording so that it opens laid out.
//!
//! [`Logger`] is synchronous and owns its [`re_sdk::RecordingStream`]; Rerun's current time is
//! per thread, so the `viz` node feeds one from a single thread through a channel. Point
//! layers (plots, reports, reference points, truth) are buffered per entity and sent as
//! columns (`send_columns`, one row per point), which is what keeps a one-hour scenario's
//! logging to a fraction of a second; a live viewer gets them at least every
//! [`Logger::tick`] interval.
//!
//! Entity paths:
//!
//! | path | what |
//! |---|---|
//! | `world/radar/{sac}_{sic}/plots`, `plane/radar/{sac}_{sic}/plots` | radar plots |
//! | `world/radar/{sac}_{sic}/position` | the radar (static) |
//! | `world/aircraft/{id}/adsb` | ADS-B reports |
//! | `world/aircraft/{id}/reference/{model}` | final reference points, 4-state filter (`nacp` red, `latency` blue) |
//! | `world/aircraft/{id}/reference/{model}_rts` | the same with the RTS smoother |
//! | `world/aircraft/{id}/reference/{model}/track` | the reference as a line (static, latest) |
//! | `world/aircraft/{id}/truth`, `…/truth/track` | truth at 1 Hz and as a line (when given) |
//! | `plane/…` | the same layers in the system plane, km, north up |
//! | `bias/{term}/{sac}_{sic}` (+ `/plus_sigma`, `/minus_sigma`, `/truth`, `/trajectories`) | sensor biases over time |
//! | `latency/{id}` (+ `/truth`) | UL estimates, ms |
//! | `errors/along_track/{model}` (+ `_rts`) | along-track error of reference points against truth, m |
//! | `aircraft` | a Markdown table: address, callsign, UL ± σ, truth |
//! | `tracks` | a Markdown table of the live system tracks (fusion_tracker), every 10 s of data |
//! | `log` | end-of-stream and progress messages of the nodes |
//!
//! `{id}` is the track key in lower case (`3c65a1`, or `a1234_0` for a Mode 3/A track).
//! Rerun's 2D views grow downwards, so the plane layers are logged as (x, −y) to show north
//! up.
#![warn(missing_docs)]
// Numeric code indexes several arrays by the same index; iterator chains would obscure it.
#![allow(clippy::needless_range_loop)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod node;

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::PathBuf;

use re_sdk::RecordingStream;
use re_sdk::log::TimeColumn;
use re_sdk_types::archetypes::{
    GeoLineStrings, GeoPoints, LineStrips2D, Points2D, Scalars, SeriesLines, SeriesPoints,
    TextDocument, TextLog,
};
use re_sdk_types::blueprint::archetypes as bpa;
use re_sdk_types::blueprint::components as bpc;
use re_sdk_types::components::{Color, Radius};
use re_sdk_types::datatypes as dt;

use survfuse_core::estimate::bias::RADAR_TERMS;
use survfuse_core::estimate::reference::ErrorModel;
use survfuse_core::geo::{PlanePoint, SystemPlane};
use survfuse_core::sensors::Sensors;
use survfuse_core::sim::truth::Truth;
use survfuse_ros::msg::{
    AdsbReport, LatencyEstimate, RadarPlot, ReferenceTrajectory, SensorBias, StreamStatus,
    TrajectoryBias,
};

/// The application id of survfuse recordings.
pub const APP_ID: &str = "survfuse";
/// The timeline.
pub const TIMELINE: &str = "time";

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// An .rrd file.
    Rrd(PathBuf),
    /// A running viewer (`rerun+http://127.0.0.1:9876/proxy` by default).
    Connect(String),
}

/// The default viewer address (a `rerun` viewer started on this machine).
pub const DEFAULT_VIEWER: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Settings.
#[derive(Debug, Clone)]
pub struct VizOptions {
    /// The system plane of the messages.
    pub plane: SystemPlane,
    /// Recording date, Unix days (reference points carry seconds of the day).
    pub date_days: i64,
    /// The map and plane views show the last `trail_s` seconds.
    pub trail_s: f64,
}

/// Errors of the logger.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// Rerun refused.
    #[error("rerun: {0}")]
    Rerun(String),
    /// A bad viewer address.
    #[error("viewer address '{url}': {reason}")]
    Url {
        /// The address.
        url: String,
        /// Why.
        reason: String,
    },
}

fn rr<E: std::fmt::Display>(e: E) -> VizError {
    VizError::Rerun(e.to_string())
}

/// What was logged: rows per layer.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct VizCounts {
    /// Radar plots (one row each, on the map and on the plane).
    pub plots: u64,
    /// ADS-B reports.
    pub adsb: u64,
    /// Final reference points, by entity suffix (`nacp`, `nacp_rts`, `latency`, `latency_rts`).
    pub reference_points: BTreeMap<String, u64>,
    /// Truth points (1 Hz).
    pub truth_points: u64,
    /// SensorBias messages.
    pub sensor_bias: u64,
    /// TrajectoryBias messages.
    pub trajectory_bias: u64,
    /// LatencyEstimate messages.
    pub latency: u64,
    /// Reference points compared with truth (error layer).
    pub error_points: u64,
    /// System track points (fusion_tracker).
    pub tracks: u64,
    /// Messages that could not be placed (non-finite values).
    pub skipped: u64,
}

#[derive(Default)]
struct PointBuf {
    times: Vec<i64>,
    xy: Vec<(f64, f64)>,
}

#[derive(Default)]
struct ScalarBuf {
    times: Vec<i64>,
    values: Vec<f64>,
}

#[derive(Clone, Copy)]
enum Layer {
    Plots(usize),
    Adsb,
    Tracks,
    Reference { latency: bool, rts: bool },
    Truth,
}

const RADAR_COLORS: [(u8, u8, u8); 6] = [
    (255, 150, 20),
    (40, 170, 70),
    (170, 60, 200),
    (200, 180, 0),
    (0, 170, 170),
    (150, 90, 40),
];

fn layer_style(l: Layer) -> (Color, f32) {
    let c = |(r, g, b): (u8, u8, u8)| Color::from_rgb(r, g, b);
    match l {
        Layer::Plots(i) => (c(RADAR_COLORS[i % RADAR_COLORS.len()]), 1.5),
        Layer::Adsb => (c((120, 120, 120)), 1.5),
        Layer::Tracks => (c((30, 90, 230)), 2.5),
        Layer::Reference {
            latency: false,
            rts: false,
        } => (c((220, 30, 30)), 2.0),
        Layer::Reference {
            latency: false,
            rts: true,
        } => (c((240, 130, 130)), 1.5),
        Layer::Reference {
            latency: true,
            rts: false,
        } => (c((30, 80, 230)), 2.0),
        Layer::Reference {
            latency: true,
            rts: true,
        } => (c((130, 160, 245)), 1.5),
        Layer::Truth => (c((20, 20, 20)), 1.0),
    }
}

/// A system-plane point as logged: km, y negated (Rerun's 2D views grow downwards).
fn plane_km(x_m: f64, y_m: f64) -> (f32, f32) {
    ((x_m / 1e3) as f32, (-y_m / 1e3) as f32)
}

/// The entity name of a track key: lower case, `#` → `_`.
pub fn entity_id(target: &str) -> String {
    target.to_ascii_lowercase().replace(['#', '/', ' '], "_")
}

const MDEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI * 1e3;

/// Display factor and unit of a radar bias term.
fn term_display(i: usize) -> (f64, &'static str, &'static str) {
    match i {
        0 => (1.0, "m", "range bias"),
        1 => (1e6, "ppm", "range gain"),
        2 => (MDEG_PER_RAD, "mdeg", "azimuth bias"),
        3 => (MDEG_PER_RAD, "mdeg", "eccentricity × sin θ"),
        4 => (MDEG_PER_RAD, "mdeg", "eccentricity × cos θ"),
        _ => (1e3, "ms", "time offset"),
    }
}

/// One aircraft's line in the table.
#[derive(Default, Clone)]
struct AircraftRow {
    callsign: String,
    address: String,
    ul_s: Option<(f64, f64, bool)>,
    truth_ul_s: Option<f64>,
}

/// A system track's line in the tracks table: its latest message.
type TrackRow = survfuse_ros::msg::SystemTrack;

/// Data time between two logs of the tracks table, ns.
const TRACKS_TABLE_EVERY_NS: i64 = 10_000_000_000;

/// A track not updated for this long (data time, ns) is off the table: deleted.
const TRACKS_TABLE_KEEP_NS: i64 = 30_000_000_000;

/// Logs survfuse messages to Rerun.
pub struct Logger {
    rec: RecordingStream,
    o: VizOptions,
    geo: HashMap<String, PointBuf>,
    plane: HashMap<String, PointBuf>,
    scalars: HashMap<String, ScalarBuf>,
    series_points: HashMap<String, ScalarBuf>,
    styled: HashSet<String>,
    radars: Vec<String>,
    truth: Option<Truth>,
    aircraft: BTreeMap<String, AircraftRow>,
    table_dirty: bool,
    /// The live system tracks by number, and when their table was last logged.
    tracks: BTreeMap<u16, TrackRow>,
    tracks_logged_ns: Option<i64>,
    tracks_dirty: bool,
    last_time_ns: i64,
    last_flush: std::time::Instant,
    counts: VizCounts,
    viewer: Option<String>,
}

/// How long [`Logger::finish`] waits for a viewer to take what was logged.
pub const DELIVERY_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);

/// Fails early, with a clear message, when nothing listens at a viewer address.
pub fn probe_viewer(url: &str) -> Result<(), VizError> {
    use std::net::ToSocketAddrs;
    let Some(rest) = url.split("://").nth(1) else {
        return Ok(());
    };
    let hostport = rest.split('/').next().unwrap_or(rest);
    let Ok(mut addrs) = hostport.to_socket_addrs() else {
        return Ok(());
    };
    let Some(addr) = addrs.next() else {
        return Ok(());
    };
    std::net::TcpStream::connect_timeout(&addr, std::time::Duration::from_secs(2))
        .map(|_| ())
        .map_err(|e| VizError::Url {
            url: url.to_string(),
            reason: format!("no viewer listens at {addr} ({e}); start one with `rerun`"),
        })
}

/// Buffered rows per entity before they are sent.
const BATCH: usize = 8192;

impl Logger {
    /// A logger writing to `sinks` (at least one), with the default blueprint.
    pub fn new(o: VizOptions, sinks: &[Sink]) -> Result<Self, VizError> {
        let mut boxed: Vec<Box<dyn re_sdk::sink::LogSink>> = Vec::new();
        for s in sinks {
            match s {
                Sink::Rrd(p) => boxed.push(Box::new(re_sdk::sink::FileSink::new(p).map_err(rr)?)),
                Sink::Connect(url) => {
                    let uri = url.parse().map_err(|e| VizError::Url {
                        url: url.clone(),
                        reason: format!("{e}"),
                    })?;
                    probe_viewer(url)?;
                    boxed.push(Box::new(re_sdk::sink::GrpcSink::new(uri)));
                }
            }
        }
        if boxed.is_empty() {
            return Err(VizError::Rerun(
                "no sink: give an .rrd path or a viewer to connect to".into(),
            ));
        }
        let rec = re_sdk::RecordingStreamBuilder::new(APP_ID)
            .set_sinks(boxed)
            .map_err(rr)?;
        let l = Logger {
            rec,
            o,
            geo: HashMap::new(),
            plane: HashMap::new(),
            scalars: HashMap::new(),
            series_points: HashMap::new(),
            styled: HashSet::new(),
            radars: Vec::new(),
            truth: None,
            aircraft: BTreeMap::new(),
            table_dirty: false,
            tracks: BTreeMap::new(),
            tracks_logged_ns: None,
            tracks_dirty: false,
            last_time_ns: 0,
            last_flush: std::time::Instant::now(),
            counts: VizCounts::default(),
            viewer: sinks.iter().find_map(|s| match s {
                Sink::Connect(u) => Some(u.clone()),
                Sink::Rrd(_) => None,
            }),
        };
        l.send_blueprint()?;
        Ok(l)
    }

    fn ns(&self, unix_s: f64) -> i64 {
        (unix_s * 1e9).round() as i64
    }

    fn day_ns(&self, time_of_day_s: f64) -> i64 {
        self.ns(self.o.date_days as f64 * 86_400.0 + time_of_day_s)
    }

    fn set_time(&mut self, ns: i64) {
        self.last_time_ns = self.last_time_ns.max(ns);
        self.rec
            .set_timestamp_nanos_since_epoch(TIMELINE, self.last_time_ns.max(ns));
    }

    fn style(&mut self, layer: Layer, geo_path: &str, plane_path: &str) -> Result<(), VizError> {
        if self.styled.insert(geo_path.to_string()) {
            let (c, r) = layer_style(layer);
            self.rec
                .log_static(
                    geo_path,
                    &GeoPoints::update_fields()
                        .with_colors([c])
                        .with_radii([Radius::new_ui_points(r)]),
                )
                .map_err(rr)?;
            self.rec
                .log_static(
                    plane_path,
                    &Points2D::update_fields()
                        .with_colors([c])
                        .with_radii([Radius::new_ui_points(r)]),
                )
                .map_err(rr)?;
        }
        Ok(())
    }

    /// Buffers one point of a layer on the map and the plane.
    fn point(
        &mut self,
        layer: Layer,
        path: &str,
        ns: i64,
        lat_lon: (f64, f64),
        plane: (f64, f64),
    ) -> Result<bool, VizError> {
        if !(lat_lon.0.is_finite()
            && lat_lon.1.is_finite()
            && plane.0.is_finite()
            && plane.1.is_finite())
        {
            self.counts.skipped += 1;
            return Ok(false);
        }
        let g = format!("world/{path}");
        let p = format!("plane/{path}");
        self.style(layer, &g, &p)?;
        let b = self.geo.entry(g.clone()).or_default();
        b.times.push(ns);
        b.xy.push(lat_lon);
        let full = b.times.len() >= BATCH;
        let b = self.plane.entry(p.clone()).or_default();
        b.times.push(ns);
        let (x, y) = plane_km(plane.0, plane.1);
        b.xy.push((f64::from(x), f64::from(y)));
        if full {
            self.flush_points(&g, &p)?;
        }
        Ok(true)
    }

    fn flush_points(&mut self, g: &str, p: &str) -> Result<(), VizError> {
        if let Some(b) = self.geo.get_mut(g).filter(|b| !b.times.is_empty()) {
            let times = std::mem::take(&mut b.times);
            let xy = std::mem::take(&mut b.xy);
            self.rec
                .send_columns(
                    g,
                    [TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE, times)],
                    GeoPoints::update_fields()
                        .with_positions(xy)
                        .columns_of_unit_batches()
                        .map_err(rr)?,
                )
                .map_err(rr)?;
        }
        if let Some(b) = self.plane.get_mut(p).filter(|b| !b.times.is_empty()) {
            let times = std::mem::take(&mut b.times);
            let xy: Vec<(f32, f32)> = std::mem::take(&mut b.xy)
                .into_iter()
                .map(|(x, y)| (x as f32, y as f32))
                .collect();
            self.rec
                .send_columns(
                    p,
                    [TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE, times)],
                    Points2D::update_fields()
                        .with_positions(xy)
                        .columns_of_unit_batches()
                        .map_err(rr)?,
                )
                .map_err(rr)?;
        }
        Ok(())
    }

    fn series_style(
        &mut self,
        path: &str,
        name: &str,
        color: Color,
        width: f32,
    ) -> Result<(), VizError> {
        if self.styled.insert(path.to_string()) {
            self.rec
                .log_static(
                    path,
                    &SeriesLines::new()
                        .with_colors([color])
                        .with_names([name])
                        .with_widths([width]),
                )
                .map_err(rr)?;
        }
        Ok(())
    }

    fn scalar(&mut self, path: &str, ns: i64, v: f64) -> Result<(), VizError> {
        if !v.is_finite() {
            self.counts.skipped += 1;
            return Ok(());
        }
        let b = self.scalars.entry(path.to_string()).or_default();
        b.times.push(ns);
        b.values.push(v);
        if b.times.len() >= BATCH {
            self.flush_scalar(path, false)?;
        }
        Ok(())
    }

    fn marker(
        &mut self,
        path: &str,
        name: &str,
        color: Color,
        ns: i64,
        v: f64,
    ) -> Result<(), VizError> {
        if !v.is_finite() {
            self.counts.skipped += 1;
            return Ok(());
        }
        if self.styled.insert(path.to_string()) {
            self.rec
                .log_static(
                    path,
                    &SeriesPoints::new()
                        .with_colors([color])
                        .with_names([name])
                        .with_marker_sizes([2.0]),
                )
                .map_err(rr)?;
        }
        let b = self.series_points.entry(path.to_string()).or_default();
        b.times.push(ns);
        b.values.push(v);
        if b.times.len() >= BATCH {
            self.flush_scalar(path, true)?;
        }
        Ok(())
    }

    fn flush_scalar(&mut self, path: &str, points: bool) -> Result<(), VizError> {
        let map = if points {
            &mut self.series_points
        } else {
            &mut self.scalars
        };
        let Some(b) = map.get_mut(path).filter(|b| !b.times.is_empty()) else {
            return Ok(());
        };
        let times = std::mem::take(&mut b.times);
        let values = std::mem::take(&mut b.values);
        self.rec
            .send_columns(
                path,
                [TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE, times)],
                Scalars::new(values).columns_of_unit_batches().map_err(rr)?,
            )
            .map_err(rr)?;
        Ok(())
    }

    /// Sends everything buffered.
    pub fn flush(&mut self) -> Result<(), VizError> {
        let mut geo: Vec<String> = self.geo.keys().cloned().collect();
        geo.sort();
        for g in geo {
            let p = format!("plane/{}", g.trim_start_matches("world/"));
            self.flush_points(&g, &p)?;
        }
        let mut s: Vec<String> = self.scalars.keys().cloned().collect();
        s.sort();
        for k in s {
            self.flush_scalar(&k, false)?;
        }
        let mut s: Vec<String> = self.series_points.keys().cloned().collect();
        s.sort();
        for k in s {
            self.flush_scalar(&k, true)?;
        }
        if self.table_dirty {
            self.table_dirty = false;
            self.set_time(self.last_time_ns);
            let doc = self.table();
            self.rec
                .log("aircraft", &TextDocument::from_markdown(doc))
                .map_err(rr)?;
        }
        self.last_flush = std::time::Instant::now();
        Ok(())
    }

    /// Flushes if nothing was sent for `every`: call it on a timer when a viewer watches live.
    pub fn tick(&mut self, every: std::time::Duration) -> Result<(), VizError> {
        if self.last_flush.elapsed() >= every {
            self.flush()?;
        }
        Ok(())
    }

    /// A layer's whole line on the map and the plane (static: the latest replaces it).
    fn track(
        &mut self,
        path: &str,
        layer: Layer,
        geo: Vec<(f64, f64)>,
        plane: Vec<(f32, f32)>,
        radius: f32,
    ) -> Result<(), VizError> {
        let (c, _) = layer_style(layer);
        self.rec
            .log_static(
                format!("world/{path}/track"),
                &GeoLineStrings::from_lat_lon([geo])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(radius)]),
            )
            .map_err(rr)?;
        self.rec
            .log_static(
                format!("plane/{path}/track"),
                &LineStrips2D::new([plane])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(radius)]),
            )
            .map_err(rr)?;
        Ok(())
    }

    /// Sensor positions (static).
    pub fn sensors(&mut self, sensors: &Sensors) -> Result<(), VizError> {
        for s in sensors.iter() {
            let id = s.id();
            let kind = match s.kind {
                survfuse_core::sensors::SensorKind::Radar => "radar",
                _ => "adsb_station",
            };
            let name = format!("{kind}/{}_{}", id.sac, id.sic);
            let label = s
                .name
                .clone()
                .unwrap_or_else(|| format!("{}/{}", id.sac, id.sic));
            self.sensor(&name, s.lat_deg, s.lon_deg, &label)?;
        }
        Ok(())
    }

    fn sensor(&mut self, name: &str, lat: f64, lon: f64, label: &str) -> Result<(), VizError> {
        let pp = self
            .o
            .plane
            .project(&survfuse_core::geo::Geodetic::from_degrees(lat, lon, 0.0));
        let c = Color::from_rgb(230, 0, 200);
        self.rec
            .log_static(
                format!("world/{name}/position"),
                &GeoPoints::from_lat_lon([(lat, lon)])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(6.0)]),
            )
            .map_err(rr)?;
        self.rec
            .log_static(
                format!("plane/{name}/position"),
                &Points2D::new([plane_km(pp.x_m, pp.y_m)])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(6.0)])
                    .with_labels([label]),
            )
            .map_err(rr)?;
        Ok(())
    }

    /// The scenario's truth: trajectories at 1 Hz and as lines, sensors, true biases and UL.
    pub fn truth(&mut self, truth: Truth) -> Result<(), VizError> {
        let tplane = truth.plane();
        for r in &truth.radars {
            self.sensor(
                &format!("radar/{}_{}", r.sac, r.sic),
                r.lat_deg,
                r.lon_deg,
                &r.name,
            )?;
        }
        for (id, p) in &truth.adsb_stations {
            self.sensor(
                &format!("adsb_station/{}_{}", id.sac, id.sic),
                p.lat_deg(),
                p.lon_deg(),
                "ADS-B",
            )?;
        }
        for t in &truth.aircraft {
            let key = match t.address {
                Some(a) => format!("{a:06x}"),
                None => continue,
            };
            let path = format!("aircraft/{key}/truth");
            let (t0, t1) = (t.trajectory.start_s(), t.trajectory.end_s());
            let mut line_geo = Vec::new();
            let mut line_plane = Vec::new();
            let mut s = t0.ceil();
            while s <= t1 {
                if let Some(st) = t.trajectory.state(s) {
                    let p = survfuse_core::eval::to_plane(&tplane, &self.o.plane, &st.position);
                    let g = self.o.plane.unproject(&p, 0.0);
                    let ns = self.day_ns(s);
                    if self.point(
                        Layer::Truth,
                        &path,
                        ns,
                        (g.lat_deg(), g.lon_deg()),
                        (p.x_m, p.y_m),
                    )? {
                        self.counts.truth_points += 1;
                    }
                    line_geo.push((g.lat_deg(), g.lon_deg()));
                    line_plane.push(plane_km(p.x_m, p.y_m));
                }
                s += 1.0;
            }
            self.track(&path, Layer::Truth, line_geo, line_plane, 0.5)?;
            let row = self.aircraft.entry(key.clone()).or_default();
            row.address = key.to_ascii_uppercase();
            if let Some(cs) = &t.info.callsign {
                row.callsign = cs.clone();
            }
            if t.info.adsb {
                row.truth_ul_s = Some(t.info.latency_s - truth.mean_radar_time_offset_s());
            }
        }
        self.truth = Some(truth);
        self.table_dirty = true;
        Ok(())
    }

    /// A radar plot.
    pub fn plot(&mut self, m: &RadarPlot) -> Result<(), VizError> {
        let radar = format!("{}_{}", m.sac, m.sic);
        let i = match self.radars.iter().position(|r| *r == radar) {
            Some(i) => i,
            None => {
                self.radars.push(radar.clone());
                self.radars.len() - 1
            }
        };
        let ns = self.ns(m.header.stamp.unix_s());
        let g = self.o.plane.unproject(
            &PlanePoint {
                x_m: m.x_m,
                y_m: m.y_m,
            },
            0.0,
        );
        if self.point(
            Layer::Plots(i),
            &format!("radar/{radar}/plots"),
            ns,
            (g.lat_deg(), g.lon_deg()),
            (m.x_m, m.y_m),
        )? {
            self.counts.plots += 1;
        }
        Ok(())
    }

    /// An ADS-B report.
    pub fn adsb(&mut self, m: &AdsbReport) -> Result<(), VizError> {
        let key = if m.has_target_address {
            format!("{:06x}", m.target_address)
        } else {
            format!("a{:04o}", m.mode_3a)
        };
        let ns = self.ns(m.header.stamp.unix_s());
        if self.point(
            Layer::Adsb,
            &format!("aircraft/{key}/adsb"),
            ns,
            (m.latitude_deg, m.longitude_deg),
            (m.x_m, m.y_m),
        )? {
            self.counts.adsb += 1;
        }
        if !m.callsign.is_empty() && m.has_target_address {
            let row = self.aircraft.entry(key.clone()).or_default();
            if row.callsign != m.callsign {
                row.callsign = m.callsign.clone();
                row.address = format!("{:06X}", m.target_address);
                self.table_dirty = true;
            }
        }
        Ok(())
    }

    /// A system track at an output instant: a point of the aircraft's `track` layer, on the
    /// map and on the plane.
    pub fn system_track(&mut self, m: &survfuse_ros::msg::SystemTrack) -> Result<(), VizError> {
        let key = if m.has_target_address {
            format!("{:06x}", m.target_address)
        } else {
            format!("t{}", m.track_number)
        };
        let ns = self.ns(m.header.stamp.unix_s());
        if self.point(
            Layer::Tracks,
            &format!("aircraft/{key}/track"),
            ns,
            (m.latitude_deg, m.longitude_deg),
            (m.x_m, m.y_m),
        )? {
            self.counts.tracks += 1;
        }
        self.tracks.insert(m.track_number, m.clone());
        self.tracks_dirty = true;
        let last = *self.tracks_logged_ns.get_or_insert(ns);
        if ns - last >= TRACKS_TABLE_EVERY_NS {
            self.log_tracks_table(ns)?;
        }
        Ok(())
    }

    /// Logs the tracks table at data time `ns`, without the tracks not updated for
    /// [`TRACKS_TABLE_KEEP_NS`].
    fn log_tracks_table(&mut self, ns: i64) -> Result<(), VizError> {
        self.tracks
            .retain(|_, t| ns - (t.header.stamp.unix_s() * 1e9) as i64 <= TRACKS_TABLE_KEEP_NS);
        let doc = tracks_table(self.tracks.values());
        self.set_time(ns);
        self.rec
            .log("tracks", &TextDocument::from_markdown(doc))
            .map_err(rr)?;
        self.tracks_logged_ns = Some(ns);
        self.tracks_dirty = false;
        Ok(())
    }

    /// The sensor biases: estimate ± σ per radar and term, and the truth when known.
    pub fn sensor_bias(&mut self, m: &SensorBias) -> Result<(), VizError> {
        self.counts.sensor_bias += 1;
        let ns = self.ns(m.header.stamp.unix_s());
        let truth: Vec<(String, [f64; 6])> = self
            .truth
            .as_ref()
            .map(|t| {
                let mean = t.mean_radar_time_offset_s();
                t.radars
                    .iter()
                    .map(|r| {
                        let b = &r.bias;
                        (
                            format!("{}_{}", r.sac, r.sic),
                            [
                                b.range_bias_m,
                                b.range_gain,
                                b.azimuth_bias_rad,
                                b.eccentricity_sin_rad,
                                b.eccentricity_cos_rad,
                                b.time_offset_s - mean,
                            ],
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        for r in &m.radars {
            let radar = format!("{}_{}", r.sac, r.sic);
            let ci = self
                .radars
                .iter()
                .position(|x| *x == radar)
                .unwrap_or(self.radars.len());
            let (cr, cg, cb) = RADAR_COLORS[ci % RADAR_COLORS.len()];
            for (i, term) in RADAR_TERMS.iter().enumerate() {
                let (f, unit, _) = term_display(i);
                let base = format!("bias/{term}/{radar}");
                let (e, s) = (r.estimate[i] * f, r.sigma[i] * f);
                let name = format!("{} {radar} [{unit}]", term_display(i).2);
                self.series_style(&base, &name, Color::from_rgb(cr, cg, cb), 2.0)?;
                self.scalar(&base, ns, e)?;
                for (suffix, v) in [("plus_sigma", e + s), ("minus_sigma", e - s)] {
                    let p = format!("{base}/{suffix}");
                    self.series_style(
                        &p,
                        &format!("{radar} {suffix}"),
                        Color::from_unmultiplied_rgba(cr, cg, cb, 110),
                        1.0,
                    )?;
                    self.scalar(&p, ns, v)?;
                }
                if let Some((_, tv)) = truth.iter().find(|(n, _)| *n == radar) {
                    let p = format!("{base}/truth");
                    self.series_style(
                        &p,
                        &format!("{radar} truth"),
                        Color::from_rgb(20, 20, 20),
                        1.0,
                    )?;
                    self.scalar(&p, ns, tv[i] * f)?;
                }
            }
        }
        Ok(())
    }

    /// One trajectory's radar biases, as points around the combined estimate.
    pub fn trajectory_bias(&mut self, m: &TrajectoryBias) -> Result<(), VizError> {
        self.counts.trajectory_bias += 1;
        let ns = self.day_ns(m.end_s);
        for (k, name) in m.terms.iter().enumerate() {
            let Some((radar, term)) = name.split_once(':') else {
                continue;
            };
            let Some(i) = RADAR_TERMS.iter().position(|t| *t == term) else {
                continue;
            };
            let radar = radar.replace('/', "_");
            let Some(v) = m.estimate.get(k) else {
                continue;
            };
            let (f, _, _) = term_display(i);
            let ci = self
                .radars
                .iter()
                .position(|x| *x == radar)
                .unwrap_or(self.radars.len());
            let (cr, cg, cb) = RADAR_COLORS[ci % RADAR_COLORS.len()];
            self.marker(
                &format!("bias/{term}/{radar}/trajectories"),
                &format!("{radar} per trajectory"),
                Color::from_unmultiplied_rgba(cr, cg, cb, 150),
                ns,
                v * f,
            )?;
        }
        Ok(())
    }

    /// A UL estimate.
    pub fn latency(&mut self, m: &LatencyEstimate) -> Result<(), VizError> {
        self.counts.latency += 1;
        let id = entity_id(&m.target);
        let ns = self.ns(m.header.stamp.unix_s());
        let path = format!("latency/{id}");
        let label = if m.callsign.is_empty() {
            m.target.clone()
        } else {
            format!("{} {}", m.target, m.callsign)
        };
        let hue = (id
            .bytes()
            .fold(0u32, |a, b| a.wrapping_mul(31).wrapping_add(u32::from(b)))
            % 360) as f32;
        let (r, g, b) = hsv(hue, 0.75, 0.85);
        self.series_style(&path, &label, Color::from_rgb(r, g, b), 1.5)?;
        self.scalar(&path, ns, m.latency_s * 1e3)?;
        let row = self.aircraft.entry(id.clone()).or_default();
        row.address = m.target.clone();
        if !m.callsign.is_empty() {
            row.callsign = m.callsign.clone();
        }
        row.ul_s = Some((m.latency_s, m.sigma_s, m.r#final));
        let truth = row.truth_ul_s;
        self.table_dirty = true;
        if let Some(t) = truth {
            let p = format!("{path}/truth");
            self.series_style(&p, &format!("{label} truth"), Color::from_rgb(r, g, b), 0.5)?;
            self.scalar(&p, ns, t * 1e3)?;
        }
        Ok(())
    }

    /// A reference trajectory (one piece of a track): its points (and errors against truth),
    /// and the piece as the aircraft's current line.
    pub fn reference(&mut self, m: &ReferenceTrajectory) -> Result<(), VizError> {
        let id = entity_id(&m.target);
        let model = m.model.parse().unwrap_or(ErrorModel::Nacp);
        let latency = model == ErrorModel::Latency;
        let suffix = if m.smoothed {
            format!("{model}_rts")
        } else {
            model.to_string()
        };
        let layer = Layer::Reference {
            latency,
            rts: m.smoothed,
        };
        let path = format!("aircraft/{id}/reference/{suffix}");
        if !m.smoothed {
            let geo: Vec<(f64, f64)> = m
                .points
                .iter()
                .map(|p| (p.latitude_deg, p.longitude_deg))
                .collect();
            let plane: Vec<(f32, f32)> = m.points.iter().map(|p| plane_km(p.x_m, p.y_m)).collect();
            self.track(&path, layer, geo, plane, 1.0)?;
        }
        let truth = self.truth.take();
        // the truth aircraft, its plane and the radars' mean clock offset, once per message
        let tt = truth.as_ref().and_then(|t| {
            m.target
                .parse()
                .ok()
                .and_then(|k| survfuse_core::eval::truth_target(t, &k))
                .map(|a| (a, t.plane(), t.mean_radar_time_offset_s()))
        });
        let mut errors = Vec::new();
        for p in &m.points {
            let ns = self.day_ns(p.time_s);
            if self.point(
                layer,
                &path,
                ns,
                (p.latitude_deg, p.longitude_deg),
                (p.x_m, p.y_m),
            )? {
                *self
                    .counts
                    .reference_points
                    .entry(suffix.clone())
                    .or_default() += 1;
            }
            if let Some((a, tplane, dt)) = &tt
                && let Some(st) = a.trajectory.state(p.time_s - dt)
            {
                let tp = survfuse_core::eval::to_plane(tplane, &self.o.plane, &st.position);
                let (along, _) = survfuse_core::estimate::cv::to_along_cross(
                    st.track_rad,
                    p.x_m - tp.x_m,
                    p.y_m - tp.y_m,
                );
                errors.push((ns, along));
            }
        }
        self.truth = truth;
        let (c, _) = layer_style(layer);
        let epath = format!("errors/along_track/{suffix}");
        for (ns, e) in errors {
            self.marker(&epath, &format!("{suffix} along-track error [m]"), c, ns, e)?;
            self.counts.error_points += 1;
        }
        Ok(())
    }

    /// A node's status: end of stream and messages go to the text log.
    pub fn status(&mut self, m: &StreamStatus) -> Result<(), VizError> {
        if !m.end_of_stream && m.message.is_empty() {
            return Ok(());
        }
        let ns = self.ns(m.header.stamp.unix_s());
        if ns > 0 {
            self.set_time(ns);
        }
        let text = if m.end_of_stream {
            format!("{}: end of stream. {}", m.node, m.message)
        } else {
            format!("{}: {}", m.node, m.message)
        };
        self.rec.log("log", &TextLog::new(text)).map_err(rr)?;
        Ok(())
    }

    fn table(&self) -> String {
        let mut s = String::from(
            "| aircraft | callsign | UL (ms) | σ (ms) | truth (ms) |\n|---|---|---:|---:|---:|\n",
        );
        for (id, r) in &self.aircraft {
            let addr = if r.address.is_empty() {
                id.to_ascii_uppercase()
            } else {
                r.address.clone()
            };
            let (ul, sg) = match r.ul_s {
                Some((u, g, fin)) => (
                    format!("{:.1}{}", u * 1e3, if fin { "" } else { " (provisional)" }),
                    format!("{:.1}", g * 1e3),
                ),
                None => ("–".into(), "–".into()),
            };
            let tr = r
                .truth_ul_s
                .map_or("–".into(), |t| format!("{:.1}", t * 1e3));
            s.push_str(&format!(
                "| {addr} | {} | {ul} | {sg} | {tr} |\n",
                r.callsign
            ));
        }
        s
    }

    /// Sends what is buffered and waits until the sinks have it (a viewer: at most
    /// [`DELIVERY_TIMEOUT`]); returns what was logged.
    pub fn finish(mut self) -> Result<VizCounts, VizError> {
        if self.tracks_dirty {
            // the tracks as they stood at the last one's time
            let ns = self
                .tracks
                .values()
                .map(|t| (t.header.stamp.unix_s() * 1e9) as i64)
                .max()
                .unwrap_or(self.last_time_ns);
            self.log_tracks_table(ns)?;
        }
        self.flush()?;
        let timeout = if self.viewer.is_some() {
            DELIVERY_TIMEOUT
        } else {
            std::time::Duration::from_secs(3600)
        };
        match self.rec.flush_with_timeout(timeout) {
            Ok(()) => Ok(self.counts.clone()),
            Err(e) => {
                let to = self.viewer.clone().unwrap_or_else(|| "the sinks".into());
                // dropping the stream would wait for the viewer without end
                std::mem::forget(self);
                Err(VizError::Rerun(format!(
                    "{to} did not take the recording within {} s ({e}); is the viewer still running?",
                    timeout.as_secs()
                )))
            }
        }
    }

    fn send_blueprint(&self) -> Result<(), VizError> {
        let (bp, storage) = re_sdk::RecordingStreamBuilder::new(APP_ID)
            .blueprint()
            .memory()
            .map_err(rr)?;
        bp.set_time_sequence("blueprint", 0);
        let trail_ns = (self.o.trail_s * 1e9) as i64;
        let view = |class: &str,
                    name: &str,
                    origin: &str,
                    trail: bool|
         -> Result<String, VizError> {
            let id = uuid::Uuid::new_v4();
            let path = format!("view/{id}");
            bp.log(
                format!("{path}/ViewContents"),
                &bpa::ViewContents::new([bpc::QueryExpression("$origin/**".into())]),
            )
            .map_err(rr)?;
            bp.log(
                path.as_str(),
                &bpa::ViewBlueprint::new(bpc::ViewClass(class.into()))
                    .with_display_name(re_sdk_types::components::Name(name.into()))
                    .with_space_origin(origin),
            )
            .map_err(rr)?;
            if trail {
                bp.log(
                    format!("{path}/VisibleTimeRanges"),
                    &bpa::VisibleTimeRanges::new([bpc::VisibleTimeRange(dt::VisibleTimeRange {
                        timeline: TIMELINE.into(),
                        range: dt::TimeRange {
                            start: dt::TimeRangeBoundary::CursorRelative(dt::TimeInt(-trail_ns)),
                            end: dt::TimeRangeBoundary::CursorRelative(dt::TimeInt(0)),
                        },
                    })]),
                )
                .map_err(rr)?;
            }
            Ok(path)
        };
        let container = |kind: bpc::ContainerKind,
                         name: &str,
                         children: Vec<String>,
                         shares: Option<Vec<f32>>|
         -> Result<(String, uuid::Uuid), VizError> {
            let id = uuid::Uuid::new_v4();
            let mut arch = bpa::ContainerBlueprint::new(kind)
                .with_display_name(re_sdk_types::components::Name(name.into()))
                .with_contents(
                    children
                        .iter()
                        .map(|c| bpc::IncludedContent(c.as_str().into())),
                );
            if let Some(s) = shares {
                let s = s.into_iter().map(|x| bpc::ColumnShare(x.into()));
                arch = match kind {
                    bpc::ContainerKind::Vertical => {
                        arch.with_row_shares(s.map(|c| bpc::RowShare(c.0)).collect::<Vec<_>>())
                    }
                    _ => arch.with_col_shares(s.collect::<Vec<_>>()),
                };
            }
            if kind == bpc::ContainerKind::Grid {
                arch = arch.with_grid_columns(bpc::GridColumns(2u32.into()));
            }
            let path = format!("container/{id}");
            bp.log(path.as_str(), &arch).map_err(rr)?;
            Ok((path, id))
        };
        let map = view("Map", "Map", "world", true)?;
        let plane = view("2D", "System plane (km, north up)", "plane", true)?;
        let table = view("TextDocument", "Aircraft", "aircraft", false)?;
        let log = view("TextLog", "Log", "log", false)?;
        let mut bias_views = Vec::new();
        for (i, term) in RADAR_TERMS.iter().enumerate() {
            let (_, unit, name) = term_display(i);
            bias_views.push(view(
                "TimeSeries",
                &format!("{name} [{unit}]"),
                &format!("bias/{term}"),
                false,
            )?);
        }
        let ul = view("TimeSeries", "UL [ms]", "latency", false)?;
        let err = view(
            "TimeSeries",
            "Reference along-track error vs truth [m]",
            "errors/along_track",
            false,
        )?;
        let (maps, _) = container(
            bpc::ContainerKind::Tabs,
            "Air picture",
            vec![map, plane],
            None,
        )?;
        let (texts, _) = container(bpc::ContainerKind::Tabs, "Aircraft", vec![table, log], None)?;
        let (left, _) = container(
            bpc::ContainerKind::Vertical,
            "Picture",
            vec![maps, texts],
            Some(vec![3.0, 1.0]),
        )?;
        let (biases, _) = container(bpc::ContainerKind::Grid, "Radar biases", bias_views, None)?;
        let (right, _) = container(
            bpc::ContainerKind::Vertical,
            "Estimates",
            vec![biases, ul, err],
            Some(vec![3.0, 1.5, 1.5]),
        )?;
        let (_, root) = container(
            bpc::ContainerKind::Horizontal,
            "survfuse",
            vec![left, right],
            Some(vec![1.2, 1.0]),
        )?;
        bp.log(
            "viewport",
            &bpa::ViewportBlueprint::new()
                .with_root_container(bpc::RootContainer(root.into()))
                .with_auto_views(bpc::AutoViews(false.into()))
                .with_auto_layout(bpc::AutoLayout(false.into())),
        )
        .map_err(rr)?;
        drop(bp);
        let msgs = storage.take();
        let Some(id) = msgs.iter().find_map(|m| match m {
            re_sdk::log::LogMsg::SetStoreInfo(i) => Some(i.info.store_id.clone()),
            _ => None,
        }) else {
            return Err(VizError::Rerun("the blueprint has no store info".into()));
        };
        self.rec.send_blueprint(
            msgs,
            re_sdk::external::re_log_types::BlueprintActivationCommand {
                blueprint_id: id,
                make_active: true,
                make_default: true,
            },
        );
        Ok(())
    }
}

fn hsv(h: f32, s: f32, v: f32) -> (u8, u8, u8) {
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let m = v - c;
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let q = |v: f32| ((v + m) * 255.0).round() as u8;
    (q(r), q(g), q(b))
}

/// The tracks table: one line per system track, as its latest message has it.
fn tracks_table<'a>(tracks: impl Iterator<Item = &'a TrackRow>) -> String {
    let mut s = String::from(
        "| track | address | callsign | Mode 3/A | FL | speed (kt) | course (°, plane) | movement | sensors (age, s) | updates |\n|---:|---|---|---|---:|---:|---:|---|---|---:|\n",
    );
    for t in tracks {
        let addr = if t.has_target_address {
            format!("{:06X}", t.target_address)
        } else {
            "–".into()
        };
        let m3a = if t.has_mode_3a {
            format!("{:04o}", t.mode_3a)
        } else {
            "–".into()
        };
        let fl = if t.has_height {
            format!("{:.0}", t.flight_level)
        } else {
            "–".into()
        };
        let speed_kt = t.vx_mps.hypot(t.vy_mps) / 0.514_444;
        let course = t.vx_mps.atan2(t.vy_mps).to_degrees().rem_euclid(360.0);
        let sensors: Vec<String> = t
            .sensors
            .iter()
            .zip(&t.sensor_ages_s)
            .map(|(n, a)| format!("{n} {a:.1}"))
            .collect();
        s.push_str(&format!(
            "| {} | {addr} | {} | {m3a} | {fl} | {speed_kt:.0} | {course:.0} | {} ({:.0} % turn) | {} | {} |\n",
            t.track_number,
            t.callsign.trim(),
            t.turn,
            t.turn_probability * 100.0,
            sensors.join(", "),
            t.updates
        ));
    }
    s
}

#[cfg(test)]
mod testing;
#[cfg(test)]
mod tests;
