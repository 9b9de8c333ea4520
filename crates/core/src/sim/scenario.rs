//! Scenario files (YAML): sensors with their noise and biases, the ADS-B model, traffic
//! (explicit flight plans and/or a random generator), seed. The presets of [`PRESETS`]
//! (`thesis`, `smoke`, `turn`, `three_radar`, `fir`; `presets/*.yaml` beside this file) are
//! built in; `survfuse simulate --scenario NAME --print-scenario` prints one to start a file
//! from. The aircraft they resolve into are in [`super::traffic`].
//!
//! Angles in the file are in degrees (`_deg`), everything else in SI units.

use serde::{Deserialize, Serialize};

use super::trajectory::{FlightPlan, PlanError, Trajectory};
use crate::geo::{Geodetic, PlanePoint, SystemPlane};
use survfuse_asterix::item::{Callsign, DataSourceId, Mode3ACode};

/// A latitude/longitude pair in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatLon {
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
}

/// The site and identity of sensor configurations, from their `sac`, `sic`, `lat_deg`,
/// `lon_deg` and `height_m`.
macro_rules! sensor_site {
    ($($t:ty),+) => {$(
        impl $t {
            /// The site.
            pub fn position(&self) -> Geodetic {
                Geodetic::from_degrees(self.lat_deg, self.lon_deg, self.height_m)
            }

            /// Its data source identifier (I010), from its SAC and SIC.
            pub fn source_id(&self) -> DataSourceId {
                DataSourceId {
                    sac: self.sac,
                    sic: self.sic,
                }
            }
        }
    )+};
}

fn default_max_range_m() -> f64 {
    463_000.0
}
fn default_max_elevation_deg() -> f64 {
    45.0
}
fn default_pd() -> f64 {
    0.98
}

/// A simulated radar: site, rotation, noise, the six biases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarConfig {
    /// Name for messages.
    pub name: String,
    /// SAC.
    pub sac: u8,
    /// SIC.
    pub sic: u8,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Antenna height above the ellipsoid, m.
    pub height_m: f64,
    /// Antenna rotation period, s.
    pub rotation_period_s: f64,
    /// Beam azimuth at the scenario start, degrees.
    #[serde(default)]
    pub initial_azimuth_deg: f64,
    /// Instrumented range, m (at most 256 NM, the I048/040 limit).
    #[serde(default = "default_max_range_m")]
    pub max_range_m: f64,
    /// Highest elevation the antenna sees, degrees: above it is the radar's cone of silence,
    /// where it makes no plots (an en-route antenna's vertical coverage ends at about
    /// 40–45°). It also keeps every simulated plot placeable: at most 45° the slant range is
    /// at least √2 × the height above the radar, far beyond any range noise.
    #[serde(default = "default_max_elevation_deg")]
    pub max_elevation_deg: f64,
    /// Probability of detection per scan.
    #[serde(default = "default_pd")]
    pub detection_probability: f64,
    /// Range noise σ, m.
    pub sigma_range_m: f64,
    /// Azimuth noise σ, degrees.
    pub sigma_azimuth_deg: f64,
    /// Range bias, m (measured = true × (1 + gain) + bias).
    #[serde(default)]
    pub range_bias_m: f64,
    /// Range gain (dimensionless; 1e-4 = 100 ppm).
    #[serde(default)]
    pub range_gain: f64,
    /// Azimuth bias a₀, degrees.
    #[serde(default)]
    pub azimuth_bias_deg: f64,
    /// Eccentricity term a₁ (× sin θ), degrees.
    #[serde(default)]
    pub eccentricity_sin_deg: f64,
    /// Eccentricity term a₂ (× cos θ), degrees.
    #[serde(default)]
    pub eccentricity_cos_deg: f64,
    /// Time-stamp offset, s (reported = true detection time + offset).
    #[serde(default)]
    pub time_offset_s: f64,
    /// Destination UDP port of its datagrams in the pcap.
    pub udp_port: u16,
    /// What it sends: `cat048` (plots, with CAT034 north markers carrying its position;
    /// the default) or `cat001` (a legacy radar: CAT001 plots with truncated times and no
    /// Mode S data, CAT002 north markers without a position).
    #[serde(default, skip_serializing_if = "RadarFormat::is_default")]
    pub format: RadarFormat,
    /// Whether it is a Mode S EHS radar: its CAT048 plots of EHS aircraft carry BDS 5,0
    /// (I048/250). A CAT001 radar never does.
    #[serde(default = "default_true")]
    pub ehs: bool,
}

/// The ASTERIX categories a simulated radar sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RadarFormat {
    /// CAT048 plots and CAT034 service messages.
    #[default]
    Cat048,
    /// CAT001 plots and CAT002 service messages.
    Cat001,
}

impl RadarFormat {
    fn is_default(&self) -> bool {
        *self == RadarFormat::Cat048
    }
}

/// A simulated ADS-B ground station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdsbStationConfig {
    /// Name for messages.
    pub name: String,
    /// SAC.
    pub sac: u8,
    /// SIC.
    pub sic: u8,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Antenna height above the ellipsoid, m.
    pub height_m: f64,
    /// Reception range limit, m.
    #[serde(default = "default_max_range_m")]
    pub max_range_m: f64,
    /// Probability of receiving a squitter in coverage.
    #[serde(default = "default_pd")]
    pub detection_probability: f64,
    /// Destination UDP port of its datagrams in the pcap.
    pub udp_port: u16,
}

sensor_site!(RadarConfig, AdsbStationConfig);

/// The ADS-B report model shared by all aircraft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdsbModel {
    /// Shortest report period, s.
    pub period_min_s: f64,
    /// Longest report period, s (each aircraft draws its period in between).
    pub period_max_s: f64,
    /// Uniform jitter on each period, ± s.
    pub period_jitter_s: f64,
    /// GNSS position noise σ per axis, m.
    pub gnss_sigma_m: f64,
    /// GNSS noise correlation time, s (0: white).
    pub gnss_correlation_s: f64,
    /// Ground speed noise σ in I160, m/s.
    pub ground_speed_sigma_mps: f64,
    /// Track angle noise σ in I160, degrees.
    pub track_sigma_deg: f64,
    /// Delay from reception to the report's transmission (I077), s.
    pub transmission_delay_s: f64,
}

impl Default for AdsbModel {
    fn default() -> Self {
        AdsbModel {
            period_min_s: 0.5,
            period_max_s: 1.0,
            period_jitter_s: 0.05,
            gnss_sigma_m: 3.0,
            gnss_correlation_s: 0.0,
            ground_speed_sigma_mps: 0.5,
            track_sigma_deg: 0.3,
            transmission_delay_s: 0.1,
        }
    }
}

/// Mode S Enhanced Surveillance: what an EHS radar reads from an aircraft's BDS 5,0 (track
/// and turn report, I048/250) with each Mode S reply. The aircraft refreshes the register
/// at least every 1.3 s (ICAO Doc 9871), so the values a radar reads are up to that old plus
/// the avionics' own delay; the values come from the aircraft's navigation system (GNSS/IRS
/// accuracy, then the register's LSBs). The simulated atmosphere has no wind: true airspeed
/// is the ground speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EhsModel {
    /// The register's refresh interval, s: its data are uniformly 0 … this old, plus the
    /// delay.
    pub refresh_s: f64,
    /// Avionics delay of the register's data, s.
    pub delay_s: f64,
    /// Ground speed noise σ, m/s.
    pub ground_speed_sigma_mps: f64,
    /// True track angle noise σ, degrees.
    pub track_sigma_deg: f64,
    /// Track angle rate noise σ, degrees/s.
    pub track_rate_sigma_deg_s: f64,
    /// Roll angle noise σ, degrees.
    pub roll_sigma_deg: f64,
}

impl Default for EhsModel {
    fn default() -> Self {
        EhsModel {
            refresh_s: 1.3,
            delay_s: 0.2,
            ground_speed_sigma_mps: 0.5,
            track_sigma_deg: 0.2,
            track_rate_sigma_deg_s: 0.05,
            roll_sigma_deg: 0.2,
        }
    }
}

/// The atmosphere of a scenario: the simulation flies geometric heights (above the
/// ellipsoid) and reports pressure altitude, which differs from it in a non-standard
/// atmosphere — by a QNH-like offset and by a temperature deviation from ISA, which scales
/// the height between pressure levels: geometric = offset + pressure · (1 + ΔT/T₀),
/// T₀ = 288.15 K (about 4 ft per 1 000 ft per kelvin). Both zero (the default): pressure
/// altitude is the geometric height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Atmosphere {
    /// Geometric height minus pressure altitude at pressure altitude 0, m.
    pub offset_m: f64,
    /// Temperature deviation from ISA, K.
    pub temperature_deviation_k: f64,
}

/// Gross faults in the data a scenario writes, each drawn per record from its own random
/// stream (so a scenario without faults writes the same bytes as before there were any): what
/// real feeds carry now and then and what the chain must survive. The truth stays clean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// Share of radar plots with a gross position error, half in range and half in azimuth.
    pub plot_jump_probability: f64,
    /// Size of a range jump, m (either sign).
    pub plot_jump_range_m: f64,
    /// Size of an azimuth jump, degrees (either sign).
    pub plot_jump_azimuth_deg: f64,
    /// Share of plots and ADS-B reports with a wrong Mode S address (one no aircraft has).
    pub wrong_address_probability: f64,
    /// Share of records sent twice.
    pub duplicate_probability: f64,
    /// Share of records whose time stamp goes back by [`Self::time_back_s`].
    pub time_back_probability: f64,
    /// How far back, s.
    pub time_back_s: f64,
    /// Share of ADS-B reports whose velocity item (I021/160) says zero ground speed.
    pub zero_ground_speed_probability: f64,
}

impl Default for Faults {
    fn default() -> Self {
        Faults {
            plot_jump_probability: 0.0,
            plot_jump_range_m: 1852.0,
            plot_jump_azimuth_deg: 1.0,
            wrong_address_probability: 0.0,
            duplicate_probability: 0.0,
            time_back_probability: 0.0,
            time_back_s: 30.0,
            zero_ground_speed_probability: 0.0,
        }
    }
}

impl Faults {
    /// Whether any fault is on.
    pub fn any(&self) -> bool {
        self.plot_jump_probability > 0.0
            || self.wrong_address_probability > 0.0
            || self.duplicate_probability > 0.0
            || self.time_back_probability > 0.0
            || self.zero_ground_speed_probability > 0.0
    }
}

/// ISA sea-level temperature, K.
const ISA_T0_K: f64 = 288.15;

impl Atmosphere {
    /// The pressure altitude at geometric height `h_m`, m.
    pub fn pressure_altitude_m(&self, h_m: f64) -> f64 {
        (h_m - self.offset_m) / (1.0 + self.temperature_deviation_k / ISA_T0_K)
    }
}

/// Which CAT021 position item an aircraft's reports carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum PositionItem {
    /// I021/130, LSB 180/2²³ °.
    #[serde(rename = "I130")]
    I130,
    /// I021/131, LSB 180/2³⁰ °.
    #[serde(rename = "I131")]
    #[default]
    I131,
}

fn default_true() -> bool {
    true
}
fn default_nacp() -> u8 {
    9
}

/// One aircraft with an explicit flight plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftConfig {
    /// Mode S address, hex (absent: a Mode A/C-only aircraft, no ADS-B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub address: Option<String>,
    /// Callsign (up to 8 characters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub callsign: Option<String>,
    /// Mode 3/A code, 4 octal digits.
    pub mode_3a: String,
    /// Whether it transmits ADS-B (needs an address).
    #[serde(default = "default_true")]
    pub adsb: bool,
    /// Whether its transponder answers EHS radars with BDS 5,0 (needs an address).
    #[serde(default = "default_true")]
    pub ehs: bool,
    /// ADS-B uncompensated latency, s (> 0: the reported position lies behind the aircraft).
    #[serde(default)]
    pub latency_s: f64,
    /// NACp it reports.
    #[serde(default = "default_nacp")]
    pub nacp: u8,
    /// Position item of its reports.
    #[serde(default)]
    pub position_item: PositionItem,
    /// The flight plan.
    pub plan: FlightPlan,
}

/// A random traffic generator: trajectories of a given length with straight legs and
/// sharp or gentle turns, kept within a disc of the system plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomTraffic {
    /// Number of aircraft.
    pub count: usize,
    /// Centre of the disc every trajectory stays in (system plane).
    pub centre: PlanePoint,
    /// Radius of that disc, m.
    pub radius_m: f64,
    /// Path length range, m.
    pub length_min_m: f64,
    /// Path length range, m.
    pub length_max_m: f64,
    /// Speed range, m/s.
    pub speed_min_mps: f64,
    /// Speed range, m/s.
    pub speed_max_mps: f64,
    /// Flight level range.
    pub flight_level_min: f64,
    /// Flight level range.
    pub flight_level_max: f64,
    /// Turns per trajectory, at least.
    pub turns_min: usize,
    /// Turns per trajectory, at most.
    pub turns_max: usize,
    /// Fraction of turns that are sharp.
    pub sharp_fraction: f64,
    /// Sharp turn rate, degrees/s.
    pub sharp_rate_deg_s: f64,
    /// Sharp turn angle range, degrees.
    pub sharp_angle_min_deg: f64,
    /// Sharp turn angle range, degrees.
    pub sharp_angle_max_deg: f64,
    /// Gentle turn rate range, degrees/s.
    pub gentle_rate_min_deg_s: f64,
    /// Gentle turn rate range, degrees/s.
    pub gentle_rate_max_deg_s: f64,
    /// Gentle turn angle range, degrees.
    pub gentle_angle_min_deg: f64,
    /// Gentle turn angle range, degrees.
    pub gentle_angle_max_deg: f64,
    /// Shortest straight leg, s.
    pub straight_min_s: f64,
    /// Fraction of Mode S aircraft without ADS-B.
    pub without_adsb_fraction: f64,
    /// Fraction of Mode A/C-only aircraft (no address, no ADS-B).
    pub mode_ac_only_fraction: f64,
    /// Fraction of Mode S aircraft without Enhanced Surveillance (no BDS 5,0), drawn
    /// independently of ADS-B.
    #[serde(default)]
    pub without_ehs_fraction: f64,
    /// Uncompensated latency range, s.
    pub latency_min_s: f64,
    /// Uncompensated latency range, s.
    pub latency_max_s: f64,
    /// NACp values drawn from.
    pub nacp_values: Vec<u8>,
    /// Fraction of ADS-B aircraft whose reports carry I021/130 instead of I021/131.
    pub i130_fraction: f64,
}

/// The traffic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Traffic {
    /// Explicit aircraft.
    #[serde(default)]
    pub aircraft: Vec<AircraftConfig>,
    /// Generated aircraft, added after the explicit ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomTraffic>,
}

/// A scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// Seed of every random draw.
    pub seed: u64,
    /// UTC date of the recording, `YYYY-MM-DD`.
    pub date: String,
    /// Start, seconds since midnight UTC.
    pub start_time_of_day_s: f64,
    /// Length, s.
    pub duration_s: f64,
    /// Tangent point of the system plane.
    pub system_reference: LatLon,
    /// Radars.
    pub radars: Vec<RadarConfig>,
    /// ADS-B ground stations.
    #[serde(default)]
    pub adsb_stations: Vec<AdsbStationConfig>,
    /// ADS-B model.
    #[serde(default)]
    pub adsb: AdsbModel,
    /// Mode S EHS model (BDS 5,0 in the plots of EHS radars).
    #[serde(default)]
    pub ehs: EhsModel,
    /// The atmosphere: how pressure altitude (Mode C, I021/145) differs from geometric
    /// height (the truth, I021/140).
    #[serde(default)]
    pub atmosphere: Atmosphere,
    /// Gross faults put into the data (not into the truth).
    #[serde(default)]
    pub faults: Faults,
    /// Traffic.
    pub traffic: Traffic,
}

/// The built-in presets, by name.
pub const PRESETS: &[(&str, &str)] = &[
    ("thesis", include_str!("presets/thesis.yaml")),
    ("smoke", include_str!("presets/smoke.yaml")),
    ("turn", include_str!("presets/turn.yaml")),
    ("three_radar", include_str!("presets/three_radar.yaml")),
    ("fir", include_str!("presets/fir.yaml")),
];

/// Errors in a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Unreadable file.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Not valid YAML for a scenario (the message names line and column).
    #[error("{path}: {message}")]
    Parse {
        /// File or preset.
        path: String,
        /// Parser message.
        message: String,
    },
    /// Values that cannot be simulated.
    #[error("{path}: {what}: {reason}")]
    Invalid {
        /// File or preset.
        path: String,
        /// Where in the scenario.
        what: String,
        /// Why.
        reason: String,
    },
}

impl Scenario {
    /// A preset by name, or a YAML file.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some((_, text)) = PRESETS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::parse(text, name_or_path);
        }
        let text = std::fs::read_to_string(name_or_path).map_err(|source| ScenarioError::Io {
            path: name_or_path.to_string(),
            source,
        })?;
        Self::parse(&text, name_or_path)
    }

    /// Parses and validates YAML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = serde_yaml_ng::from_str(text).map_err(|e| ScenarioError::Parse {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        s.validate(origin)?;
        Ok(s)
    }

    fn validate(&self, origin: &str) -> Result<(), ScenarioError> {
        let bad = |what: String, reason: &str| ScenarioError::Invalid {
            path: origin.to_string(),
            what,
            reason: reason.to_string(),
        };
        crate::time::parse_date(&self.date).map_err(|e| bad("date".into(), &e))?;
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && self.duration_s <= 86_400.0) {
            return Err(bad("duration_s".into(), "must be in (0, 86400]"));
        }
        if !(self.start_time_of_day_s.is_finite()
            && (0.0..86_400.0).contains(&self.start_time_of_day_s))
        {
            return Err(bad("start_time_of_day_s".into(), "must be in [0, 86400)"));
        }
        let ll = |lat: f64, lon: f64| {
            lat.is_finite() && lon.is_finite() && lat.abs() < 89.0 && lon.abs() <= 180.0
        };
        if !ll(self.system_reference.lat_deg, self.system_reference.lon_deg) {
            return Err(bad(
                "system_reference".into(),
                "latitude must be within ±89°, longitude ±180°",
            ));
        }
        let mut ids = std::collections::BTreeSet::new();
        for r in &self.radars {
            let w = format!("radar {}", r.name);
            if !ll(r.lat_deg, r.lon_deg) || !r.height_m.is_finite() {
                return Err(bad(w, "bad position"));
            }
            if !(r.rotation_period_s.is_finite() && r.rotation_period_s >= 1.0) {
                return Err(bad(w, "rotation_period_s must be at least 1 s"));
            }
            if !(r.max_range_m > 0.0 && r.max_range_m <= 256.0 * 1852.0) {
                return Err(bad(w, "max_range_m must be in (0, 256 NM]"));
            }
            if !(r.max_elevation_deg > 0.0 && r.max_elevation_deg <= 90.0) {
                return Err(bad(w, "max_elevation_deg must be in (0, 90]"));
            }
            if !(0.0..=1.0).contains(&r.detection_probability) {
                return Err(bad(w, "detection_probability must be in [0, 1]"));
            }
            let finite = [
                r.sigma_range_m,
                r.sigma_azimuth_deg,
                r.range_bias_m,
                r.range_gain,
                r.azimuth_bias_deg,
                r.eccentricity_sin_deg,
                r.eccentricity_cos_deg,
                r.time_offset_s,
            ];
            if finite.iter().any(|v| !v.is_finite())
                || r.sigma_range_m < 0.0
                || r.sigma_azimuth_deg < 0.0
            {
                return Err(bad(
                    w,
                    "noise and biases must be finite, sigmas non-negative",
                ));
            }
            if !ids.insert((r.sac, r.sic)) {
                return Err(bad(w, "SAC/SIC used twice"));
            }
        }
        for s in &self.adsb_stations {
            let w = format!("ADS-B station {}", s.name);
            if !ll(s.lat_deg, s.lon_deg)
                || !s.height_m.is_finite()
                || s.max_range_m.is_nan()
                || s.max_range_m <= 0.0
            {
                return Err(bad(w, "bad position or range"));
            }
            if !ids.insert((s.sac, s.sic)) {
                return Err(bad(w, "SAC/SIC used twice"));
            }
        }
        let m = &self.adsb;
        if !(m.period_min_s > 0.0
            && m.period_max_s >= m.period_min_s
            && m.period_jitter_s >= 0.0
            && m.period_jitter_s < m.period_min_s)
        {
            return Err(bad(
                "adsb".into(),
                "need 0 < period_min_s ≤ period_max_s and 0 ≤ jitter < period_min_s",
            ));
        }
        if !(m.gnss_sigma_m >= 0.0 && m.gnss_correlation_s >= 0.0) {
            return Err(bad(
                "adsb".into(),
                "GNSS sigma and correlation must be non-negative",
            ));
        }
        let f = &self.faults;
        let probabilities = [
            f.plot_jump_probability,
            f.wrong_address_probability,
            f.duplicate_probability,
            f.time_back_probability,
            f.zero_ground_speed_probability,
        ];
        if !(probabilities.iter().all(|p| (0.0..=1.0).contains(p))
            && f.plot_jump_range_m.abs() <= 100_000.0
            && f.plot_jump_azimuth_deg.abs() <= 180.0
            && (0.0..=3600.0).contains(&f.time_back_s))
        {
            return Err(bad(
                "faults".into(),
                "probabilities must be in [0, 1], plot_jump_range_m within ±100 km, plot_jump_azimuth_deg within ±180°, time_back_s in [0, 3600]",
            ));
        }
        let atm = &self.atmosphere;
        if !(atm.offset_m.abs() <= 2000.0 && atm.temperature_deviation_k.abs() <= 80.0) {
            return Err(bad(
                "atmosphere".into(),
                "offset_m must be within ±2000 m and temperature_deviation_k within ±80 K",
            ));
        }
        for (i, a) in self.traffic.aircraft.iter().enumerate() {
            let w = format!("aircraft {i}");
            if let Some(addr) = &a.address
                && (addr.len() != 6 || u32::from_str_radix(addr, 16).is_err())
            {
                return Err(bad(w, "address must be 6 hex digits"));
            }
            if a.callsign
                .as_deref()
                .is_some_and(|c| Callsign::from_text(c).is_none())
            {
                return Err(bad(w, "callsign must be up to 8 of A-Z, 0-9, space"));
            }
            if Mode3ACode::from_octal(&a.mode_3a).is_none() {
                return Err(bad(w, "mode_3a must be 4 octal digits"));
            }
            if !a.latency_s.is_finite() || a.latency_s.abs() > 5.0 {
                return Err(bad(w, "latency_s must be within ±5 s"));
            }
            Trajectory::from_plan(&a.plan, 0.0).map_err(|e: PlanError| bad(w, &e.to_string()))?;
        }
        if let Some(r) = &self.traffic.random {
            let ok = r.radius_m > 0.0
                && r.length_min_m > 0.0
                && r.length_max_m >= r.length_min_m
                && r.speed_min_mps > 10.0
                && r.speed_max_mps >= r.speed_min_mps
                && r.flight_level_max >= r.flight_level_min
                && r.turns_max >= r.turns_min
                && r.sharp_rate_deg_s > 0.0
                && r.gentle_rate_min_deg_s > 0.0
                && r.gentle_rate_max_deg_s >= r.gentle_rate_min_deg_s
                && r.straight_min_s > 0.0
                && !r.nacp_values.is_empty()
                && r.latency_max_s >= r.latency_min_s;
            if !ok {
                return Err(bad(
                    "traffic.random".into(),
                    "inconsistent ranges (min above max, or non-positive)",
                ));
            }
            // the shortest trajectory there can be: the shortest length at the top speed
            let shortest_s = r.length_min_m / r.speed_max_mps;
            if r.count > 0 && shortest_s > self.duration_s {
                return Err(bad(
                    "traffic.random".into(),
                    &format!(
                        "its shortest trajectory ({} m at {} m/s) lasts {shortest_s:.0} s, longer \
                         than duration_s {}: lengthen the scenario or shorten length_min_m",
                        r.length_min_m, r.speed_max_mps, self.duration_s
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The system plane.
    pub fn plane(&self) -> SystemPlane {
        SystemPlane::new(Geodetic::from_degrees(
            self.system_reference.lat_deg,
            self.system_reference.lon_deg,
            0.0,
        ))
    }

    /// Scenario start, seconds since midnight of `date`.
    pub fn start_s(&self) -> f64 {
        self.start_time_of_day_s
    }

    /// Scenario end, seconds since midnight of `date`.
    pub fn end_s(&self) -> f64 {
        self.start_time_of_day_s + self.duration_s
    }

    /// Sets the duration, scaling the generated traffic's aircraft count with it (same
    /// density); checks the result like a loaded scenario.
    pub fn set_duration(&mut self, duration_s: f64) -> Result<(), ScenarioError> {
        let old = self.duration_s;
        self.duration_s = duration_s;
        if let Some(r) = &mut self.traffic.random
            && old > 0.0
            && duration_s.is_finite()
        {
            r.count = ((r.count as f64) * duration_s / old).round().max(1.0) as usize;
        }
        self.validate(&format!("{} (--duration-s {duration_s})", self.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_resolve() {
        for (name, _) in PRESETS {
            let s = Scenario::load(name).unwrap();
            let ac = s.aircraft().unwrap();
            assert!(!ac.is_empty(), "{name}");
        }
        let t = Scenario::load("thesis").unwrap();
        let ac = t.aircraft().unwrap();
        assert!(ac.len() >= 40);
        for a in &ac {
            let len = a.trajectory.length_m();
            assert!((260_000.0..=280_000.0).contains(&len), "{len}");
        }
    }

    #[test]
    fn bad_files_name_the_problem() {
        let e = Scenario::parse("name: x\nseed: 1\n", "f.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("f.yaml:"), "{e}");
        let mut s = Scenario::load("smoke").unwrap();
        s.radars[0].rotation_period_s = 0.1;
        let text = serde_yaml_ng::to_string(&s).unwrap();
        let e = Scenario::parse(&text, "g.yaml").unwrap_err().to_string();
        assert!(e.contains("rotation_period_s"), "{e}");
        let e = Scenario::parse("name: x\nbogus: 1\n", "h.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bogus"), "{e}");
    }

    #[test]
    fn longer_runs_keep_the_density_and_reuse_codes_apart() {
        let mut s = Scenario::load("fir").unwrap();
        let n1 = s.aircraft().unwrap().len();
        s.set_duration(4.0 * 3600.0).unwrap();
        let ac = s.aircraft().unwrap();
        assert_eq!(ac.len(), 4 * n1);
        assert!(ac.len() > CODES_FOR_TEST, "{} aircraft", ac.len());
        let mut by_code: std::collections::BTreeMap<u16, Vec<(f64, f64)>> = Default::default();
        for a in &ac {
            by_code
                .entry(a.mode_3a)
                .or_default()
                .push((a.trajectory.start_s(), a.trajectory.end_s()));
        }
        let mut reused = 0;
        for v in by_code.values_mut() {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            for w in v.windows(2) {
                assert!(w[1].0 - w[0].1 > 1800.0, "{w:?}");
                reused += 1;
            }
        }
        assert!(reused > 0);
        // airborne at once, at mid-run: the preset promises a busy FIR
        let mid = s.start_s() + 2.0 * 3600.0;
        let airborne = ac
            .iter()
            .filter(|a| a.trajectory.start_s() <= mid && mid <= a.trajectory.end_s())
            .count();
        assert!(airborne >= 500, "{airborne} airborne");
        assert!(s.set_duration(f64::NAN).is_err());
    }

    const CODES_FOR_TEST: usize = 0o7000 - 0o1000;

    #[test]
    fn generation_is_deterministic() {
        let s = Scenario::load("thesis").unwrap();
        assert_eq!(s.aircraft().unwrap(), s.aircraft().unwrap());
    }
}
