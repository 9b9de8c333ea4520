//! Sensor-neutral target reports: ASTERIX records turned into positions in the system plane,
//! with what each error model needs kept beside them (a radar's polar measurement and the
//! Jacobian of the plane position with respect to it; an ADS-B report's NACp and position
//! LSB).
//!
//! [`ReportBuilder`] does the conversion: it knows sensor positions from a sensor table or
//! learns them from CAT034 I120, unwraps each sensor's time of day across midnight, and
//! rejects (and counts, by reason) what it cannot place.
//!
//! ```
//! use survfuse_core::report::{ReportBuilder, ReportOptions};
//! use survfuse_core::sim::{Scenario, Simulation};
//! let sim = Simulation::run(&Scenario::load("turn").unwrap()).unwrap();
//! let mut b = ReportBuilder::new(ReportOptions::for_plane(sim.scenario.plane()));
//! let mut n = 0;
//! for d in &sim.datagrams {
//!     b.push_datagram(&d.bytes, |_| n += 1);
//! }
//! b.finish(|_| n += 1);
//! assert_eq!(n, sim.radar_reports.len() + sim.adsb_reports.len());
//! ```

mod atmosphere;
mod plane_finder;

pub use plane_finder::PlaneFinder;

use std::collections::BTreeMap;

use crate::geo::{Geodetic, PlanePoint, RadarSite, SystemPlane, flight_level_to_height_m};
use crate::sensors::{SensorInfo, SensorKind, Sensors};
use crate::time::TodUnwrapper;
use atmosphere::AtmosphereFit;
use survfuse_asterix::item::{Callsign, DataSourceId};
use survfuse_asterix::redundancy::{LineCounts, Redundancy};
use survfuse_asterix::{
    Decoder, Record,
    cat021::{HIGH_RES_POSITION_LSB_DEG, POSITION_LSB_DEG},
};

/// What the radar measured, for the radar error models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarObs {
    /// Measured slant range, m.
    pub range_m: f64,
    /// Measured azimuth, rad.
    pub azimuth_rad: f64,
    /// ∂(x, y)/∂ρ in the system plane.
    pub d_range: [f64; 2],
    /// ∂(x, y)/∂θ in the system plane, m/rad.
    pub d_azimuth: [f64; 2],
    /// ∂(x, y)/∂h (height), for the height error's share of the covariance.
    pub d_height: [f64; 2],
    /// Mode S EHS (BDS 5,0 in I048/250): the aircraft's ground speed (m/s) and true track
    /// (rad from true north, clockwise), as its register held them.
    pub ground_vector: Option<[f64; 2]>,
    /// … and its track angle rate, rad/s, clockwise (a right turn) positive.
    pub track_rate_rad_s: Option<f64>,
}

/// What an ADS-B report carries for the ADS-B error models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdsbObs {
    /// NACp (from I021/090), if sent.
    pub nacp: Option<u8>,
    /// LSB of the position item decoded, degrees (I130: 180/2²³, I131: 180/2³⁰).
    pub position_lsb_deg: f64,
    /// Latitude of the report, rad (converts the angular LSB to metres).
    pub lat_rad: f64,
    /// Ground speed (I021/160), m/s.
    pub ground_speed_mps: Option<f64>,
    /// Track angle (I021/160), rad.
    pub track_rad: Option<f64>,
}

/// Sensor-specific part of a report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Observation {
    /// A radar plot.
    Radar(RadarObs),
    /// An ADS-B report.
    Adsb(AdsbObs),
}

/// A target report in the system plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// Time stamp on the sensor's clock, seconds since midnight of the recording date
    /// (continuous across midnight).
    pub t_s: f64,
    /// The reporting sensor.
    pub sensor: DataSourceId,
    /// Mode S address.
    pub address: Option<u32>,
    /// Mode 3/A code.
    pub mode_3a: Option<u16>,
    /// Identification.
    pub callsign: Option<Callsign>,
    /// Position in the system plane (from the measurement as reported).
    pub position: PlanePoint,
    /// Height used (Mode C + offset for radar; geometric or barometric for ADS-B), m.
    pub height_m: f64,
    /// Sensor-specific data.
    pub obs: Observation,
}

impl Report {
    /// Whether a radar made it.
    pub fn is_radar(&self) -> bool {
        matches!(self.obs, Observation::Radar(_))
    }

    /// What tells this report from any other, whoever converted it: its time, sensor and
    /// identity, and what the sensor measured (a radar's range and azimuth, an ADS-B
    /// position), not what depends on the converter's state (a plot's height and so its
    /// place in the plane). Two ingest processes on two lines give one report the same
    /// fingerprint.
    pub fn fingerprint(&self) -> [u64; 4] {
        let (a, b) = match &self.obs {
            Observation::Radar(r) => (r.range_m.to_bits(), r.azimuth_rad.to_bits()),
            Observation::Adsb(_) => (self.position.x_m.to_bits(), self.position.y_m.to_bits()),
        };
        let id = u64::from(self.sensor.sac) << 56
            | u64::from(self.sensor.sic) << 48
            | u64::from(self.mode_3a.map_or(0, |m| m | 0x8000)) << 32
            | u64::from(self.address.unwrap_or(0));
        [self.t_s.to_bits(), id, a, b]
    }

    /// Whether every number in it is finite.
    pub fn is_finite(&self) -> bool {
        let base = self.t_s.is_finite()
            && self.position.x_m.is_finite()
            && self.position.y_m.is_finite()
            && self.height_m.is_finite();
        base && match &self.obs {
            Observation::Radar(r) => [
                r.range_m,
                r.azimuth_rad,
                r.d_range[0],
                r.d_range[1],
                r.d_azimuth[0],
                r.d_azimuth[1],
                r.ground_vector.map_or(0.0, |g| g[0] + g[1]),
                r.track_rate_rad_s.unwrap_or(0.0),
            ]
            .iter()
            .all(|v| v.is_finite()),
            Observation::Adsb(a) => a.lat_rad.is_finite() && a.position_lsb_deg.is_finite(),
        }
    }
}

/// A radar report from a polar measurement: the plane position and the Jacobians of the
/// exact radar-to-plane conversion at the given height, without identity fields.
///
/// The position needs the elevation that puts the target at its height (a Newton solve,
/// [`RadarSite::locate_elevation`]); the Jacobians do not: central differences in range,
/// azimuth and elevation of the point itself (plane position and height), then, at fixed
/// height, d/dρ = ∂/∂ρ − (∂h/∂ρ / ∂h/∂ε)·∂/∂ε (and so for θ), d/dh = ∂/∂ε / ∂h/∂ε. Six
/// points instead of six more solves — those solves had been a ninth of the instructions of
/// `eval --no-tracker` on the thesis feed — and no solver tolerance in the differences.
pub fn radar_report(
    site: &RadarSite,
    plane: &SystemPlane,
    sensor: DataSourceId,
    t_s: f64,
    range_m: f64,
    azimuth_rad: f64,
    height_m: f64,
) -> Option<Report> {
    let (g, el) = site.locate_elevation(range_m, azimuth_rad, height_m)?;
    let p = plane.project(&g);
    // ∂(x, y, h)/∂q by central differences of the point at (ρ, θ, ε)
    let partial = |q: usize, step: f64| {
        let at = |sign: f64| {
            let mut v = [range_m, azimuth_rad, el];
            v[q] += sign * step;
            let g = site.point(v[0], v[1], v[2]);
            (plane.project(&g), g.height_m)
        };
        let ((a, ha), (b, hb)) = (at(1.0), at(-1.0));
        [
            (a.x_m - b.x_m) / (2.0 * step),
            (a.y_m - b.y_m) / (2.0 * step),
            (ha - hb) / (2.0 * step),
        ]
    };
    let (pr, pa, pe) = (partial(0, 1.0), partial(1, 1e-6), partial(2, 1e-5));
    if pe[2].is_nan() || pe[2].abs() <= 1e-3 {
        // the ray runs along the height surface: no elevation puts a height on it
        return None;
    }
    let at_fixed_height = |q: [f64; 3]| {
        let k = q[2] / pe[2];
        [q[0] - k * pe[0], q[1] - k * pe[1]]
    };
    let d_range = at_fixed_height(pr);
    let d_azimuth = at_fixed_height(pa);
    let d_height = [pe[0] / pe[2], pe[1] / pe[2]];
    let rep = Report {
        t_s,
        sensor,
        address: None,
        mode_3a: None,
        callsign: None,
        position: p,
        height_m,
        obs: Observation::Radar(RadarObs {
            range_m,
            azimuth_rad,
            d_range,
            d_azimuth,
            d_height,
            ground_vector: None,
            track_rate_rad_s: None,
        }),
    };
    rep.is_finite().then_some(rep)
}

/// How many of a sensor's latest reports a new one is compared with for [`Reject::Duplicate`].
pub const DUPLICATE_WINDOW: usize = 64;

/// Why a record did not become a report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Reject {
    /// No data source identifier.
    NoSource,
    /// No time item.
    NoTime,
    /// CAT048 without a measured polar position (I040).
    NoPolarPosition,
    /// CAT048 without Mode C (I090): the height is needed to place a plot.
    NoModeC,
    /// CAT021 without a position (I130/I131).
    NoAdsbPosition,
    /// The radar's position is unknown (not in the sensor table, no CAT034 I120 seen).
    UnknownRadarPosition,
    /// The geometry has no solution (range shorter than the height difference, …).
    Geometry,
    /// A value is NaN or infinite.
    NotFinite,
    /// The same report again: a record equal to one of its sensor's last
    /// [`DUPLICATE_WINDOW`] reports (time, position, identity), sent twice by the network or
    /// the sensor.
    Duplicate,
    /// CAT034 and other non-target messages (not an error).
    ServiceMessage,
    /// Records that are not sensor reports the chain uses: system tracks (CAT062), SDPS
    /// status (CAT063, CAT065), radar tracks (CAT001 tracks).
    NotASensorReport,
}

impl Reject {
    /// Whether the record is simply not a sensor report (service messages, system tracks,
    /// status) or a copy of one already taken; the others are reports rejected for a reason
    /// (input no geometry or sensor table can place, or that lacks what a report needs).
    /// Neither is data lost: a rejection is counted by its reason, and the raw record is
    /// still what a recorder keeps.
    pub fn is_not_a_report(&self) -> bool {
        matches!(
            self,
            Reject::ServiceMessage | Reject::NotASensorReport | Reject::Duplicate
        )
    }

    /// A short name for tables and JSON.
    pub fn name(&self) -> &'static str {
        match self {
            Reject::NoSource => "no_data_source",
            Reject::NoTime => "no_time",
            Reject::NoPolarPosition => "no_polar_position",
            Reject::NoModeC => "no_mode_c",
            Reject::NoAdsbPosition => "no_adsb_position",
            Reject::UnknownRadarPosition => "unknown_radar_position",
            Reject::Geometry => "geometry",
            Reject::NotFinite => "not_finite",
            Reject::Duplicate => "duplicate",
            Reject::ServiceMessage => "service_message",
            Reject::NotASensorReport => "not_a_sensor_report",
        }
    }
}

/// Options of the conversion.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// The system plane.
    pub plane: SystemPlane,
    /// Known sensors (others are learned from CAT034 I120).
    pub sensors: Sensors,
    /// Added to Mode C pressure altitude to get height above the ellipsoid, m.
    pub mode_c_offset_m: f64,
    /// Place a radar plot of a Mode S aircraft at its ADS-B geometric height (I021/140)
    /// rather than at its Mode C pressure altitude taken as height, as OpenATS COMPASS does:
    /// the plot's Mode C plus the aircraft's latest geometric-minus-pressure difference
    /// (I021/140 − I021/145), if that is at most [`Self::geometric_height_max_age_s`] old.
    /// In a non-standard atmosphere the two differ by hundreds of metres at cruise levels,
    /// which moves a plot's ground range by tens of metres.
    pub geometric_height: bool,
    /// The oldest geometric-minus-pressure difference used, s.
    pub geometric_height_max_age_s: f64,
    /// Radar reports held while their radar's position is unknown, at most, per radar.
    pub max_pending: usize,
    /// Category editions to decode with (default: auto).
    pub editions: survfuse_asterix::Editions,
    /// Several redundant lines: pass each record once, dropping the copies of one passed
    /// within this window, s ([`survfuse_asterix::redundancy`]). None: one line.
    pub redundancy_window_s: Option<f64>,
}

impl ReportOptions {
    /// Defaults for a plane, with no known sensors.
    pub fn for_plane(plane: SystemPlane) -> Self {
        ReportOptions {
            plane,
            sensors: Sensors::default(),
            mode_c_offset_m: 0.0,
            geometric_height: true,
            geometric_height_max_age_s: 60.0,
            max_pending: 100_000,
            editions: survfuse_asterix::Editions::default(),
            redundancy_window_s: None,
        }
    }
}

/// Turns decoded records into reports.
#[derive(Debug)]
pub struct ReportBuilder {
    options: ReportOptions,
    decoder: Decoder,
    sites: BTreeMap<DataSourceId, RadarSite>,
    clocks: BTreeMap<DataSourceId, TodUnwrapper>,
    /// The latest full time of day of each legacy radar (CAT002 I030, or a CAT001 plot's
    /// unwrapped I141), which its next plots' truncated times are read against.
    legacy_tod: BTreeMap<DataSourceId, f64>,
    pending: BTreeMap<DataSourceId, Vec<Record>>,
    /// Rejected records by reason.
    pub rejected: BTreeMap<Reject, u64>,
    /// Radars whose position was learned from CAT034 I120.
    pub learned: BTreeMap<DataSourceId, Geodetic>,
    /// Reports produced.
    pub reports: u64,
    /// The latest time (s of the recording day's clock) of any record seen: reports and
    /// service messages; NaN before the first.
    pub latest_time_s: f64,
    /// Per Mode S address: the time and the geometric-minus-pressure height difference of
    /// its latest ADS-B report with both (see [`ReportOptions::geometric_height`]).
    height_difference: std::collections::HashMap<u32, (f64, f64)>,
    /// The regional atmosphere learned from every ADS-B aircraft (for aircraft without
    /// their own difference).
    atmosphere: AtmosphereFit,
    /// Radar plots placed at a geometric height: from their aircraft's own ADS-B, and from
    /// the regional atmosphere.
    pub geometric_height_plots: (u64, u64),
    /// Each sensor's latest reports, for [`Reject::Duplicate`].
    recent: BTreeMap<DataSourceId, std::collections::VecDeque<[u64; 4]>>,
    /// With several lines: the records passed so far, for dropping their copies.
    redundancy: Option<Redundancy>,
}

impl ReportBuilder {
    /// A builder with `options`.
    pub fn new(options: ReportOptions) -> Self {
        let sites = options
            .sensors
            .iter()
            .filter(|s| s.kind == SensorKind::Radar)
            .map(|s| (s.id(), RadarSite::new(s.position())))
            .collect();
        let mut decoder = Decoder::default();
        decoder.editions = options.editions.clone();
        let redundancy = options.redundancy_window_s.map(Redundancy::new);
        ReportBuilder {
            redundancy,
            options,
            decoder,
            sites,
            clocks: BTreeMap::new(),
            legacy_tod: BTreeMap::new(),
            pending: BTreeMap::new(),
            rejected: BTreeMap::new(),
            learned: BTreeMap::new(),
            height_difference: std::collections::HashMap::new(),
            atmosphere: AtmosphereFit::default(),
            geometric_height_plots: (0, 0),
            recent: BTreeMap::new(),
            reports: 0,
            latest_time_s: f64::NAN,
        }
    }

    /// The decoder's counters (records, errors).
    pub fn decoder(&self) -> &Decoder {
        &self.decoder
    }

    /// The sensor table, with learned radar positions added.
    pub fn sensors(&self) -> Sensors {
        let mut s = self.options.sensors.clone();
        for (id, g) in &self.learned {
            if s.get(*id).is_none() {
                s.insert(SensorInfo {
                    kind: SensorKind::Radar,
                    sac: id.sac,
                    sic: id.sic,
                    lat_deg: g.lat_deg(),
                    lon_deg: g.lon_deg(),
                    height_m: g.height_m,
                    name: None,
                });
            }
        }
        s
    }

    /// Decodes a datagram and converts its records; decode errors are counted by the
    /// decoder (see [`ReportBuilder::decoder`]) and passed to `on_error`.
    pub fn push_datagram_with_errors(
        &mut self,
        data: &[u8],
        on_report: impl FnMut(Report),
        on_error: impl FnMut(survfuse_asterix::DecodeError),
    ) {
        self.push_line_datagram(0, data, on_report, on_error);
    }

    /// As [`ReportBuilder::push_datagram_with_errors`], for a datagram that came on `line`
    /// of several redundant ones: with [`ReportOptions::redundancy_window_s`], the copies of
    /// records already passed are dropped and counted ([`ReportBuilder::lines`]).
    pub fn push_line_datagram(
        &mut self,
        line: usize,
        data: &[u8],
        mut on_report: impl FnMut(Report),
        mut on_error: impl FnMut(survfuse_asterix::DecodeError),
    ) {
        let mut records = Vec::new();
        let redundancy = &mut self.redundancy;
        self.decoder.decode(
            data,
            0,
            |r| {
                if let Some(red) = redundancy.as_mut()
                    && !red.pass(line, &r)
                {
                    return;
                }
                let mut rec = r.record.clone();
                // a CAT001 record without I010 is from the radar named before it in its block
                if let (None, Some(id)) = (rec.data_source(), r.source) {
                    rec.set_carried_data_source(id);
                }
                records.push(rec)
            },
            &mut on_error,
        );
        for r in records {
            self.push_record(r, &mut on_report);
        }
    }

    /// As [`ReportBuilder::push_datagram_with_errors`], ignoring errors beyond counting them.
    pub fn push_datagram(&mut self, data: &[u8], on_report: impl FnMut(Report)) {
        self.push_datagram_with_errors(data, on_report, |_| {});
    }

    fn reject(&mut self, r: Reject) {
        *self.rejected.entry(r).or_default() += 1;
    }

    /// Converts one record.
    pub fn push_record(&mut self, record: Record, on_report: &mut impl FnMut(Report)) {
        match record {
            Record::Cat034(r) => {
                self.reject(Reject::ServiceMessage);
                if let (Some(id), Some(t)) = (r.i010, r.i030)
                    && t.time_of_day_s.is_finite()
                {
                    let t = self.time(id, t.time_of_day_s);
                    self.latest_time_s = self.latest_time_s.max(t);
                }
                if let (Some(id), Some(p)) = (r.i010, r.i120) {
                    let g = Geodetic::from_degrees(p.latitude_deg, p.longitude_deg, p.height_m);
                    if g.is_valid() && !self.sites.contains_key(&id) {
                        self.sites.insert(id, RadarSite::new(g));
                        self.learned.insert(id, g);
                        if let Some(held) = self.pending.remove(&id) {
                            for rec in held {
                                self.push_record(rec, on_report);
                            }
                        }
                    }
                }
            }
            Record::Cat048(_) | Record::Cat001Plot(_) => {
                let Some(id) = record.data_source() else {
                    return self.reject(Reject::NoSource);
                };
                if !self.sites.contains_key(&id) {
                    let held = self.pending.entry(id).or_default();
                    if held.len() < self.options.max_pending {
                        held.push(record);
                    } else {
                        self.reject(Reject::UnknownRadarPosition);
                    }
                    return;
                }
                let rep = match &record {
                    Record::Cat048(r) => self.radar_report(r, id),
                    Record::Cat001Plot(r) => self.legacy_radar_report(r, id),
                    _ => return,
                };
                match rep {
                    Ok(rep) => self.emit(rep, on_report),
                    Err(e) => self.reject(e),
                }
            }
            Record::Cat021Legacy(ref r) => match self.adsb_report(&r.to_v2()) {
                Ok(rep) => self.emit(rep, on_report),
                Err(e) => self.reject(e),
            },
            Record::Cat021(ref r) => match self.adsb_report(r) {
                Ok(rep) => self.emit(rep, on_report),
                Err(e) => self.reject(e),
            },
            Record::Cat002(r) => {
                self.reject(Reject::ServiceMessage);
                if let (Some(id), Some(t)) = (r.i010, r.i030)
                    && t.time_of_day_s.is_finite()
                {
                    self.legacy_tod.insert(id, t.time_of_day_s);
                    let t = self.time(id, t.time_of_day_s);
                    self.latest_time_s = self.latest_time_s.max(t);
                }
            }
            Record::Cat001Track(_) | Record::Cat062(_) | Record::Cat063(_) | Record::Cat065(_) => {
                self.reject(Reject::NotASensorReport)
            }
        }
    }

    /// Ends the input: radar reports still waiting for a position are rejected.
    pub fn finish(&mut self, _on_report: impl FnMut(Report)) {
        if let Some(red) = self.redundancy.as_mut() {
            red.finish();
        }
        let held: u64 = self.pending.values().map(|v| v.len() as u64).sum();
        self.pending.clear();
        if held > 0 {
            *self
                .rejected
                .entry(Reject::UnknownRadarPosition)
                .or_default() += held;
        }
    }

    /// The reports rejected for a reason, `name count` each (`unknown_radar_position 90`);
    /// the records that are simply not reports ([`Reject::is_not_a_report`]) are left out.
    pub fn rejections(&self) -> Vec<String> {
        self.rejected
            .iter()
            .filter(|(k, _)| !k.is_not_a_report())
            .map(|(k, n)| format!("{} {n}", k.name()))
            .collect()
    }

    /// With several lines ([`ReportOptions::redundancy_window_s`]): each line's records,
    /// copies dropped, and records only it had (complete after [`ReportBuilder::finish`]).
    pub fn lines(&self) -> Option<&[LineCounts]> {
        self.redundancy.as_ref().map(|r| r.lines())
    }

    /// Radars whose reports are still held for lack of a position.
    pub fn radars_without_position(&self) -> Vec<DataSourceId> {
        self.pending.keys().copied().collect()
    }

    /// What to add to the Mode C height `h_m` of a plot at time `t_s` of aircraft
    /// `address`: its own latest difference, else the regional atmosphere's (0 when off or
    /// neither is known).
    fn height_difference_at(&mut self, address: Option<u32>, t_s: f64, h_m: f64) -> f64 {
        if !self.options.geometric_height {
            return 0.0;
        }
        if let Some(&(t, d)) = address.and_then(|a| self.height_difference.get(&a))
            && (t_s - t).abs() <= self.options.geometric_height_max_age_s
        {
            self.geometric_height_plots.0 += 1;
            return d;
        }
        match self.atmosphere.at(h_m) {
            Some(d) => {
                self.geometric_height_plots.1 += 1;
                d
            }
            None => 0.0,
        }
    }

    fn note_height_difference(&mut self, address: u32, t_s: f64, h_m: f64, d_m: f64) {
        // a difference beyond any atmosphere is a wrong report, not weather
        if !(d_m.abs() <= 3000.0 && t_s.is_finite() && h_m.is_finite()) {
            return;
        }
        self.atmosphere.add(t_s, h_m, d_m);
        self.height_difference.insert(address, (t_s, d_m));
        // bounded by the aircraft in flight: forget the stale ones now and then
        if self.height_difference.len() >= 4096 && self.height_difference.len().is_power_of_two() {
            let max_age = self.options.geometric_height_max_age_s;
            self.height_difference
                .retain(|_, (t, _)| t_s - *t <= max_age);
        }
    }

    /// Hands a report on, unless it repeats one of its sensor's latest.
    fn emit(&mut self, rep: Report, on_report: &mut impl FnMut(Report)) {
        let fp = [
            rep.t_s.to_bits(),
            rep.position.x_m.to_bits(),
            rep.position.y_m.to_bits(),
            u64::from(rep.address.unwrap_or(u32::MAX)) << 16 | u64::from(rep.mode_3a.unwrap_or(0)),
        ];
        let recent = self.recent.entry(rep.sensor).or_default();
        if recent.contains(&fp) {
            return self.reject(Reject::Duplicate);
        }
        if recent.len() == DUPLICATE_WINDOW {
            recent.pop_front();
        }
        recent.push_back(fp);
        self.reports += 1;
        self.latest_time_s = self.latest_time_s.max(rep.t_s);
        on_report(rep)
    }

    fn time(&mut self, id: DataSourceId, tod: f64) -> f64 {
        self.clocks.entry(id).or_default().unwrap(tod)
    }

    fn radar_report(
        &mut self,
        r: &survfuse_asterix::cat048::Cat048Record,
        id: DataSourceId,
    ) -> Result<Report, Reject> {
        let tod = r.i140.ok_or(Reject::NoTime)?.time_of_day_s;
        let polar = r.i040.ok_or(Reject::NoPolarPosition)?;
        let fl = r.i090.ok_or(Reject::NoModeC)?;
        let h = flight_level_to_height_m(fl.pressure_altitude_m, self.options.mode_c_offset_m);
        if !(tod.is_finite()
            && polar.rho_m.is_finite()
            && polar.theta_rad.is_finite()
            && h.is_finite())
        {
            return Err(Reject::NotFinite);
        }
        let site = *self.sites.get(&id).ok_or(Reject::UnknownRadarPosition)?;
        let t = self.time(id, tod);
        let address = r.i220.map(|a| a.0);
        let h = h + self.height_difference_at(address, t, h);
        let mut rep = radar_report(
            &site,
            &self.options.plane,
            id,
            t,
            polar.rho_m,
            polar.theta_rad,
            h,
        )
        .ok_or(Reject::Geometry)?;
        rep.address = address;
        rep.mode_3a = r.i070.filter(|m| m.v == 0 && m.g == 0).map(|m| m.mode_3a.0);
        rep.callsign = r.i240;
        if let (Observation::Radar(o), Some(regs)) = (&mut rep.obs, &r.i250)
            && let Some(t) = regs.0.iter().find_map(|b| b.track_and_turn())
        {
            o.ground_vector = t.ground_speed_mps.zip(t.track_rad).map(|(v, a)| [v, a]);
            o.track_rate_rad_s = t.track_rate_rad_s;
        }
        Ok(rep)
    }

    /// A CAT001 plot: like CAT048, with the time of day read from I141 (modulo 512 s)
    /// against the radar's latest full time (its CAT002 messages, its previous plots, else
    /// the latest time of any sensor) and no Mode S data.
    fn legacy_radar_report(
        &mut self,
        r: &survfuse_asterix::cat001::Cat001PlotRecord,
        id: DataSourceId,
    ) -> Result<Report, Reject> {
        let truncated = r.i141.ok_or(Reject::NoTime)?;
        let near = match self.legacy_tod.get(&id) {
            Some(t) => *t,
            None if self.latest_time_s.is_finite() => {
                self.latest_time_s.rem_euclid(crate::time::DAY_S)
            }
            None => return Err(Reject::NoTime),
        };
        let tod = truncated.near(near).rem_euclid(crate::time::DAY_S);
        let polar = r.i040.ok_or(Reject::NoPolarPosition)?;
        let fl = r.i090.ok_or(Reject::NoModeC)?;
        let h = flight_level_to_height_m(fl.pressure_altitude_m, self.options.mode_c_offset_m);
        if !(tod.is_finite()
            && polar.rho_m.is_finite()
            && polar.theta_rad.is_finite()
            && h.is_finite())
        {
            return Err(Reject::NotFinite);
        }
        let site = *self.sites.get(&id).ok_or(Reject::UnknownRadarPosition)?;
        self.legacy_tod.insert(id, tod);
        let t = self.time(id, tod);
        let h = h + self.height_difference_at(None, t, h);
        let mut rep = radar_report(
            &site,
            &self.options.plane,
            id,
            t,
            polar.rho_m,
            polar.theta_rad,
            h,
        )
        .ok_or(Reject::Geometry)?;
        rep.mode_3a = r.i070.filter(|m| m.v == 0 && m.g == 0).map(|m| m.mode_3a.0);
        Ok(rep)
    }

    fn adsb_report(
        &mut self,
        r: &survfuse_asterix::cat021::Cat021Record,
    ) -> Result<Report, Reject> {
        let id = r.i010.ok_or(Reject::NoSource)?;
        let tod = r
            .i071
            .or(r.i073)
            .or(r.i075)
            .or(r.i077)
            .ok_or(Reject::NoTime)?
            .time_of_day_s;
        let (lat, lon, lsb) = match (r.i131, r.i130) {
            (Some(p), _) => (p.latitude_deg, p.longitude_deg, HIGH_RES_POSITION_LSB_DEG),
            (None, Some(p)) => (p.latitude_deg, p.longitude_deg, POSITION_LSB_DEG),
            (None, None) => return Err(Reject::NoAdsbPosition),
        };
        let baro = r
            .i145
            .map(|f| flight_level_to_height_m(f.pressure_altitude_m, self.options.mode_c_offset_m));
        let h = r.i140.map(|h| h.height_m).or(baro).unwrap_or(0.0);
        let g = Geodetic::from_degrees(lat, lon, h);
        if !(g.is_valid() && tod.is_finite()) {
            return Err(Reject::NotFinite);
        }
        let t = self.time(id, tod);
        if let (Some(geo), Some(baro), Some(a)) = (r.i140, baro, r.i080) {
            self.note_height_difference(a.0, t, baro, geo.height_m - baro);
        }
        let rep = Report {
            t_s: t,
            sensor: id,
            address: r.i080.map(|a| a.0),
            mode_3a: r.i070.map(|m| m.mode_3a.0),
            callsign: r.i170,
            position: self.options.plane.project(&g),
            height_m: h,
            obs: Observation::Adsb(AdsbObs {
                nacp: r.i090.as_ref().filter(|q| q.extents >= 2).map(|q| q.nacp),
                position_lsb_deg: lsb,
                lat_rad: g.lat_rad,
                ground_speed_mps: r.i160.map(|v| v.ground_speed_mps),
                track_rad: r.i160.map(|v| v.track_angle_rad),
            }),
        };
        if rep.is_finite() {
            Ok(rep)
        } else {
            Err(Reject::NotFinite)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Jacobians at fixed height against central differences of full solves (each
    /// offset point located anew at its height), over near and far, low and high targets.
    #[test]
    fn jacobians_match_differences_of_located_points() {
        let site = RadarSite::new(Geodetic::from_degrees(44.0, 4.0, 60.0));
        let plane = SystemPlane::new(Geodetic::from_degrees(44.5, 4.5, 0.0));
        let sensor = DataSourceId { sac: 20, sic: 1 };
        let solved = |r: f64, a: f64, h: f64| plane.project(&site.locate(r, a, h).unwrap());
        let diff = |p: PlanePoint, q: PlanePoint, step: f64| {
            [
                (p.x_m - q.x_m) / (2.0 * step),
                (p.y_m - q.y_m) / (2.0 * step),
            ]
        };
        let mut worst = 0f64;
        for (range, az, h) in [
            (20e3, 0.3, 1_000.0),
            (80e3, 2.0, 6_000.0),
            (200e3, 4.0, 11_000.0),
            (350e3, 5.5, 12_500.0),
        ] {
            let r = radar_report(&site, &plane, sensor, 0.0, range, az, h).unwrap();
            let Observation::Radar(o) = r.obs else {
                unreachable!()
            };
            let (dr, da, dh) = (10.0, 1e-5, 10.0);
            let want = [
                diff(solved(range + dr, az, h), solved(range - dr, az, h), dr),
                diff(solved(range, az + da, h), solved(range, az - da, h), da),
                diff(solved(range, az, h + dh), solved(range, az, h - dh), dh),
            ];
            for (got, want) in [o.d_range, o.d_azimuth, o.d_height].iter().zip(want) {
                let scale = want[0].hypot(want[1]);
                let err = (got[0] - want[0]).hypot(got[1] - want[1]) / scale;
                worst = worst.max(err);
                // measured: 1.8e-7 at worst
                assert!(err < 1e-5, "{range} {az} {h}: {got:?} vs {want:?}");
            }
        }
        eprintln!("worst relative difference {worst:.1e}");
    }
}
