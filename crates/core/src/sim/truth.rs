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
use super::scenario::{PositionItem, Scenario};
use super::traffic::Aircraft;
use super::trajectory::{FlightPlan, Trajectory};
use crate::geo::{Geodetic, SystemPlane};
use survfuse_asterix::item::DataSourceId;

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
        /// GNSS position noise σ of the ADS-B reports, m (absent in older files).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gnss_sigma_m: Option<f64>,
        /// Its correlation time, s (0: white).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gnss_correlation_s: Option<f64>,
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

/// The truth file's lines other than `state`: scenario, radars, stations, aircraft.
fn header_lines(scenario: &Scenario, aircraft: &[Aircraft]) -> Vec<TruthLine> {
    let mut out = vec![TruthLine::Scenario {
        name: scenario.name.clone(),
        seed: scenario.seed,
        date: scenario.date.clone(),
        start_time_of_day_s: scenario.start_time_of_day_s,
        duration_s: scenario.duration_s,
        reference_lat_deg: scenario.system_reference.lat_deg,
        reference_lon_deg: scenario.system_reference.lon_deg,
        gnss_sigma_m: Some(scenario.adsb.gnss_sigma_m),
        gnss_correlation_s: Some(scenario.adsb.gnss_correlation_s),
    }];
    for r in &scenario.radars {
        out.push(TruthLine::Radar(TruthRadar {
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
        }));
    }
    for s in &scenario.adsb_stations {
        out.push(TruthLine::AdsbStation {
            sac: s.sac,
            sic: s.sic,
            name: s.name.clone(),
            lat_deg: s.lat_deg,
            lon_deg: s.lon_deg,
            height_m: s.height_m,
        });
    }
    for a in aircraft {
        out.push(TruthLine::Aircraft(TruthAircraft {
            index: a.index,
            address: a.address.map(|x| format!("{x:06X}")),
            callsign: a.callsign.clone(),
            mode_3a: format!("{:04o}", a.mode_3a),
            adsb: a.adsb,
            latency_s: a.latency_s,
            nacp: a.nacp,
            position_item: a.position_item,
            plan: a.plan.clone(),
        }));
    }
    out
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
    for l in header_lines(scenario, aircraft) {
        line(&l)?;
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
                    flight_level: s.height_m / survfuse_asterix::item::FL_M,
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
    /// GNSS position noise σ of the ADS-B reports, m, when it is white (None: correlated,
    /// or a file that does not say).
    pub gnss_sigma_m: Option<f64>,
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

/// Gathers the lines of a truth file into a [`Truth`].
#[derive(Default)]
struct Builder {
    scenario: Option<(String, i64, f64, f64, Geodetic)>,
    gnss_sigma_m: Option<f64>,
    radars: Vec<TruthRadar>,
    stations: Vec<(DataSourceId, Geodetic)>,
    aircraft: Vec<TruthTarget>,
}

impl Builder {
    fn add(&mut self, line: TruthLine) -> Result<(), String> {
        match line {
            TruthLine::Scenario {
                name,
                date,
                start_time_of_day_s,
                duration_s,
                reference_lat_deg,
                reference_lon_deg,
                gnss_sigma_m,
                gnss_correlation_s,
                ..
            } => {
                self.gnss_sigma_m = gnss_sigma_m
                    .filter(|s| s.is_finite() && *s >= 0.0 && gnss_correlation_s == Some(0.0));
                let days = crate::time::parse_date(&date)?;
                self.scenario = Some((
                    name,
                    days,
                    start_time_of_day_s,
                    duration_s,
                    Geodetic::from_degrees(reference_lat_deg, reference_lon_deg, 0.0),
                ));
            }
            TruthLine::Radar(r) => self.radars.push(r),
            TruthLine::AdsbStation {
                sac,
                sic,
                lat_deg,
                lon_deg,
                height_m,
                ..
            } => self.stations.push((
                DataSourceId { sac, sic },
                Geodetic::from_degrees(lat_deg, lon_deg, height_m),
            )),
            TruthLine::Aircraft(a) => {
                let start = self.scenario.as_ref().map_or(0.0, |s| s.2);
                let trajectory =
                    Trajectory::from_plan(&a.plan, start).map_err(|e| e.to_string())?;
                let address = a
                    .address
                    .as_deref()
                    .and_then(|s| u32::from_str_radix(s, 16).ok());
                self.aircraft.push(TruthTarget {
                    info: a,
                    address,
                    trajectory,
                });
            }
            TruthLine::State(_) => {}
        }
        Ok(())
    }

    fn finish(self, path: String) -> Result<Truth, TruthError> {
        let (name, date_days, start_s, duration_s, reference) =
            self.scenario.ok_or(TruthError::NoScenario { path })?;
        Ok(Truth {
            name,
            date_days,
            start_s,
            duration_s,
            reference,
            radars: self.radars,
            adsb_stations: self.stations,
            aircraft: self.aircraft,
            gnss_sigma_m: self.gnss_sigma_m,
        })
    }
}

impl Truth {
    /// Reads a truth file (state lines are skipped: trajectories are rebuilt from the plans).
    pub fn load(path: &Path) -> Result<Self, TruthError> {
        let p = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|source| TruthError::Io {
            path: p.clone(),
            source,
        })?;
        let mut b = Builder::default();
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
            b.add(serde_json::from_str::<TruthLine>(&line).map_err(|e| err(e.to_string()))?)
                .map_err(err)?;
        }
        b.finish(p)
    }

    /// The truth of a simulation held in memory: what [`Truth::load`] gives for the truth file
    /// it would write (`survfuse montecarlo` scores runs without writing them).
    pub fn of(scenario: &Scenario, aircraft: &[Aircraft]) -> Result<Self, TruthError> {
        let mut b = Builder::default();
        for (i, l) in header_lines(scenario, aircraft).into_iter().enumerate() {
            b.add(l).map_err(|message| TruthError::Line {
                path: format!("scenario '{}'", scenario.name),
                line: i + 1,
                message,
            })?;
        }
        b.finish(format!("scenario '{}'", scenario.name))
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
