//! The truth file (`truth.jsonl`), one JSON object per line, by `type`:
//!
//! - `scenario`: name, seed, date, start and duration, system reference point;
//! - `radar`: SAC/SIC, position, rotation period, noise σ and the six injected biases in SI
//!   units (`range_bias_m`, `range_gain`, `azimuth_bias_rad`, `eccentricity_sin_rad`,
//!   `eccentricity_cos_rad`, `time_offset_s`);
//! - `adsb_station`: SAC/SIC and position;
//! - `aircraft`: address (hex, absent for Mode A/C-only), callsign, Mode 3/A, ADS-B
//!   equipage, `latency_s` (UL > 0: reported position behind the aircraft), NACp, position
//!   item, and the flight plan, from which the trajectory is rebuilt exactly;
//! - `state`: one per aircraft per second: time (s since midnight of the date), WGS-84
//!   position, system-plane position and velocity, flight level, turn rate.
//!
//! [`Truth::load`] reads it back, rebuilding each aircraft's analytic trajectory.

use std::io::{BufRead, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::radar::RadarBias;
use super::scenario::{Aircraft, PositionItem, Scenario};
use super::trajectory::{FlightPlan, Trajectory};
use crate::asterix::item::DataSourceId;
use crate::geo::{Geodetic, SystemPlane};

/// One line of the truth file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TruthLine {
    /// The scenario.
    Scenario {
        /// Name.
        name: String,
        /// Seed.
        seed: u64,
        /// Date, YYYY-MM-DD.
        date: String,
        /// Start, s since midnight.
        start_time_of_day_s: f64,
        /// Duration, s.
        duration_s: f64,
        /// System reference latitude.
        reference_lat_deg: f64,
        /// System reference longitude.
        reference_lon_deg: f64,
    },
    /// A radar.
    Radar(TruthRadar),
    /// An ADS-B station.
    AdsbStation {
        /// SAC.
        sac: u8,
        /// SIC.
        sic: u8,
        /// Name.
        name: String,
        /// Latitude.
        lat_deg: f64,
        /// Longitude.
        lon_deg: f64,
        /// Height.
        height_m: f64,
    },
    /// An aircraft.
    Aircraft(TruthAircraft),
    /// A sampled state.
    State(TruthState),
}

/// A radar's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthRadar {
    /// SAC.
    pub sac: u8,
    /// SIC.
    pub sic: u8,
    /// Name.
    pub name: String,
    /// Latitude.
    pub lat_deg: f64,
    /// Longitude.
    pub lon_deg: f64,
    /// Height.
    pub height_m: f64,
    /// Rotation period.
    pub rotation_period_s: f64,
    /// Range noise σ.
    pub sigma_range_m: f64,
    /// Azimuth noise σ.
    pub sigma_azimuth_rad: f64,
    /// The injected biases.
    #[serde(flatten)]
    pub bias: RadarBias,
}

impl TruthRadar {
    /// SAC/SIC.
    pub fn id(&self) -> DataSourceId {
        DataSourceId {
            sac: self.sac,
            sic: self.sic,
        }
    }
}

/// An aircraft's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthAircraft {
    /// Index in the scenario.
    pub index: usize,
    /// Mode S address, hex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub address: Option<String>,
    /// Callsign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub callsign: Option<String>,
    /// Mode 3/A, octal.
    pub mode_3a: String,
    /// ADS-B equipped.
    pub adsb: bool,
    /// Uncompensated latency, s.
    pub latency_s: f64,
    /// NACp.
    pub nacp: u8,
    /// Position item.
    pub position_item: PositionItem,
    /// The plan.
    pub plan: FlightPlan,
}

/// A sampled truth state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthState {
    /// Time, s since midnight of the date.
    pub t_s: f64,
    /// Aircraft index.
    pub aircraft: usize,
    /// Latitude.
    pub lat_deg: f64,
    /// Longitude.
    pub lon_deg: f64,
    /// Height above the ellipsoid.
    pub height_m: f64,
    /// Flight level.
    pub flight_level: f64,
    /// Plane x.
    pub x_m: f64,
    /// Plane y.
    pub y_m: f64,
    /// Plane velocity x.
    pub vx_mps: f64,
    /// Plane velocity y.
    pub vy_mps: f64,
    /// Turn rate, rad/s, positive clockwise.
    pub turn_rate_rad_s: f64,
}

/// Writes the truth file.
pub fn write(
    path: &Path,
    scenario: &Scenario,
    aircraft: &[Aircraft],
    plane: &SystemPlane,
) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut line = |l: &TruthLine| -> std::io::Result<()> {
        serde_json::to_writer(&mut w, l).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    };
    line(&TruthLine::Scenario {
        name: scenario.name.clone(),
        seed: scenario.seed,
        date: scenario.date.clone(),
        start_time_of_day_s: scenario.start_time_of_day_s,
        duration_s: scenario.duration_s,
        reference_lat_deg: scenario.system_reference.lat_deg,
        reference_lon_deg: scenario.system_reference.lon_deg,
    })?;
    for r in &scenario.radars {
        line(&TruthLine::Radar(TruthRadar {
            sac: r.sac,
            sic: r.sic,
            name: r.name.clone(),
            lat_deg: r.lat_deg,
            lon_deg: r.lon_deg,
            height_m: r.height_m,
            rotation_period_s: r.rotation_period_s,
            sigma_range_m: r.sigma_range_m,
            sigma_azimuth_rad: r.sigma_azimuth_deg.to_radians(),
            bias: RadarBias::of(r),
        }))?;
    }
    for s in &scenario.adsb_stations {
        line(&TruthLine::AdsbStation {
            sac: s.sac,
            sic: s.sic,
            name: s.name.clone(),
            lat_deg: s.lat_deg,
            lon_deg: s.lon_deg,
            height_m: s.height_m,
        })?;
    }
    for a in aircraft {
        line(&TruthLine::Aircraft(TruthAircraft {
            index: a.index,
            address: a.address.map(|x| format!("{x:06X}")),
            callsign: a.callsign.clone(),
            mode_3a: format!("{:04o}", a.mode_3a),
            adsb: a.adsb,
            latency_s: a.latency_s,
            nacp: a.nacp,
            position_item: a.position_item,
            plan: a.plan.clone(),
        }))?;
    }
    for a in aircraft {
        let (t0, t1) = (
            a.trajectory.start_s().max(scenario.start_s()).ceil(),
            a.trajectory.end_s().min(scenario.end_s()),
        );
        let mut t = t0;
        while t <= t1 {
            if let Some(s) = a.trajectory.state(t) {
                let g = plane.unproject(&s.position, s.height_m);
                line(&TruthLine::State(TruthState {
                    t_s: t,
                    aircraft: a.index,
                    lat_deg: g.lat_deg(),
                    lon_deg: g.lon_deg(),
                    height_m: s.height_m,
                    flight_level: s.height_m / crate::asterix::item::FL_M,
                    x_m: s.position.x_m,
                    y_m: s.position.y_m,
                    vx_mps: s.vx_mps,
                    vy_mps: s.vy_mps,
                    turn_rate_rad_s: s.turn_rate_rad_s,
                }))?;
            }
            t += 1.0;
        }
    }
    w.flush()
}

/// An aircraft read back from a truth file.
#[derive(Debug, Clone)]
pub struct TruthTarget {
    /// What the file says.
    pub info: TruthAircraft,
    /// Mode S address.
    pub address: Option<u32>,
    /// The rebuilt trajectory (system plane of the truth file's reference point).
    pub trajectory: Trajectory,
}

/// A truth file read back.
#[derive(Debug, Clone)]
pub struct Truth {
    /// Scenario name.
    pub name: String,
    /// Date (Unix days).
    pub date_days: i64,
    /// Start, s since midnight.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// System reference point of the truth's plane.
    pub reference: Geodetic,
    /// Radars.
    pub radars: Vec<TruthRadar>,
    /// ADS-B stations (SAC/SIC, position).
    pub adsb_stations: Vec<(DataSourceId, Geodetic)>,
    /// Aircraft.
    pub aircraft: Vec<TruthTarget>,
}

/// Errors reading a truth file.
#[derive(Debug, thiserror::Error)]
pub enum TruthError {
    /// Unreadable.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// A bad line.
    #[error("{path}:{line}: {message}")]
    Line {
        /// File.
        path: String,
        /// Line number (1-based).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// No scenario line.
    #[error("{path}: no scenario line; not a survfuse truth file")]
    NoScenario {
        /// File.
        path: String,
    },
}

impl Truth {
    /// Reads a truth file (state lines are skipped: trajectories are rebuilt from the plans).
    pub fn load(path: &Path) -> Result<Self, TruthError> {
        let p = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|source| TruthError::Io {
            path: p.clone(),
            source,
        })?;
        let mut scenario = None;
        let mut radars = Vec::new();
        let mut stations = Vec::new();
        let mut aircraft = Vec::new();
        for (i, line) in std::io::BufReader::new(f).lines().enumerate() {
            let line = line.map_err(|source| TruthError::Io {
                path: p.clone(),
                source,
            })?;
            if line.starts_with("{\"type\":\"state\"") || line.trim().is_empty() {
                continue;
            }
            let err = |message: String| TruthError::Line {
                path: p.clone(),
                line: i + 1,
                message,
            };
            match serde_json::from_str::<TruthLine>(&line).map_err(|e| err(e.to_string()))? {
                TruthLine::Scenario {
                    name,
                    date,
                    start_time_of_day_s,
                    duration_s,
                    reference_lat_deg,
                    reference_lon_deg,
                    ..
                } => {
                    let days = crate::time::parse_date(&date).map_err(err)?;
                    scenario = Some((
                        name,
                        days,
                        start_time_of_day_s,
                        duration_s,
                        Geodetic::from_degrees(reference_lat_deg, reference_lon_deg, 0.0),
                    ));
                }
                TruthLine::Radar(r) => radars.push(r),
                TruthLine::AdsbStation {
                    sac,
                    sic,
                    lat_deg,
                    lon_deg,
                    height_m,
                    ..
                } => stations.push((
                    DataSourceId { sac, sic },
                    Geodetic::from_degrees(lat_deg, lon_deg, height_m),
                )),
                TruthLine::Aircraft(a) => {
                    let start = scenario.as_ref().map_or(0.0, |s| s.2);
                    let trajectory =
                        Trajectory::from_plan(&a.plan, start).map_err(|e| err(e.to_string()))?;
                    let address = a
                        .address
                        .as_deref()
                        .and_then(|s| u32::from_str_radix(s, 16).ok());
                    aircraft.push(TruthTarget {
                        info: a,
                        address,
                        trajectory,
                    });
                }
                TruthLine::State(_) => {}
            }
        }
        let (name, date_days, start_s, duration_s, reference) =
            scenario.ok_or(TruthError::NoScenario { path: p })?;
        Ok(Truth {
            name,
            date_days,
            start_s,
            duration_s,
            reference,
            radars,
            adsb_stations: stations,
            aircraft,
        })
    }

    /// The truth's system plane.
    pub fn plane(&self) -> SystemPlane {
        SystemPlane::new(self.reference)
    }

    /// The aircraft with this Mode S address.
    pub fn by_address(&self, address: u32) -> Option<&TruthTarget> {
        self.aircraft.iter().find(|a| a.address == Some(address))
    }

    /// Mean of the radars' true time offsets (the frame in which relative times are
    /// compared: see the estimators).
    pub fn mean_radar_time_offset_s(&self) -> f64 {
        if self.radars.is_empty() {
            0.0
        } else {
            self.radars
                .iter()
                .map(|r| r.bias.time_offset_s)
                .sum::<f64>()
                / self.radars.len() as f64
        }
    }
}
