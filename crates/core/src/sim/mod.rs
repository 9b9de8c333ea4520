//! Scenario simulator with ground truth: what lets every estimate be checked in numbers.
//!
//! A scenario (YAML, or a preset of [`scenario::PRESETS`]: `thesis`, `smoke`, `turn`,
//! `three_radar`, `fir`) gives radars (site, rotation,
//! noise, the six biases), ADS-B stations, the ADS-B model and the traffic. The simulator
//! flies every aircraft along its analytic trajectory ([`trajectory`]), lets each radar's
//! beam detect it ([`radar`]), lets each equipped aircraft broadcast with its uncompensated
//! latency ([`adsb`]), encodes everything with the survfuse ASTERIX encoder, and writes the
//! ASTERIX (raw and pcap), the truth and the sensor table ([`output`], [`truth`]).
//!
//! Sign conventions, the same in simulator, estimators and JSON outputs:
//! - measured slant range = true range × (1 + range_gain) + range_bias_m;
//! - measured azimuth = true azimuth + azimuth_bias_rad + eccentricity_sin_rad·sin(az) +
//!   eccentricity_cos_rad·cos(az);
//! - reported time = true detection time + time_offset_s;
//! - an ADS-B position stamped t is the true position at t − UL (UL > 0: the reported
//!   position lies behind the aircraft).
//!
//! Same scenario and seed → byte-identical files: every random draw comes from a ChaCha8
//! stream seeded from the scenario seed and the sensor or aircraft it belongs to, and every
//! output is sorted.
//!
//! ```
//! use survfuse_core::sim::{Scenario, Simulation};
//! let s = Scenario::load("turn").unwrap();
//! let sim = Simulation::run(&s).unwrap();
//! assert!(!sim.radar_reports.is_empty() && !sim.adsb_reports.is_empty());
//! ```

pub mod adsb;
pub mod faults;
pub mod noise;
pub mod output;
pub mod radar;
pub mod scenario;
pub mod traffic;
pub mod trajectory;
pub mod truth;

use std::path::Path;

pub use scenario::{Scenario, ScenarioError};
pub use traffic::Aircraft;

use crate::sensors::{SensorInfo, SensorKind, Sensors};
use survfuse_asterix::{EncodeError, write_block};

/// One datagram of the simulated feed.
#[derive(Debug, Clone, PartialEq)]
pub struct Datagram {
    /// True emission time, s since midnight of the scenario date.
    pub t_emit_s: f64,
    /// Sensor index: radars first, then ADS-B stations.
    pub sensor: usize,
    /// UDP source port in the pcap.
    pub src_port: u16,
    /// UDP destination port in the pcap.
    pub dst_port: u16,
    /// The ASTERIX data block(s).
    pub bytes: Vec<u8>,
}

/// Errors of a simulation run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A value could not be encoded (out of an item's range).
    #[error("encoding {what}: {source}")]
    Encode {
        /// Which report.
        what: String,
        /// Cause.
        #[source]
        source: EncodeError,
    },
    /// Writing the outputs.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
}

/// A simulation's results, in memory.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The scenario.
    pub scenario: Scenario,
    /// The aircraft, with their trajectories.
    pub aircraft: Vec<Aircraft>,
    /// Every radar detection, exact values, by radar then time.
    pub radar_reports: Vec<radar::RadarReport>,
    /// Every north marker.
    pub north_markers: Vec<radar::NorthMarker>,
    /// Every ADS-B report, exact values, in time order.
    pub adsb_reports: Vec<adsb::AdsbReport>,
    /// The encoded feed, in emission order.
    pub datagrams: Vec<Datagram>,
    /// Beam crossings in range but in a radar's cone of silence, where it made no plot.
    pub cone_of_silence: u64,
}

/// Largest block the simulator writes (fits an Ethernet MTU with headers).
const MAX_BLOCK_BYTES: usize = 1400;
/// Radar processing delay from detection to sending, s.
const RADAR_DELAY_S: f64 = 0.05;
/// ADS-B stations send a block every this many seconds.
const ADSB_BLOCK_PERIOD_S: f64 = 0.5;

/// Groups encoded records (emission time, bytes) into blocks: a block closes when the next
/// record belongs to another `group` or the block would exceed [`MAX_BLOCK_BYTES`].
fn blocks(
    category: u8,
    records: Vec<(f64, u64, Vec<u8>)>,
    sensor: usize,
    ports: (u16, u16),
    out: &mut Vec<Datagram>,
) -> Result<(), EncodeError> {
    let mut current: Vec<Vec<u8>> = Vec::new();
    let mut size = 3;
    let mut group = None;
    let mut last_t = 0.0;
    let flush =
        |current: &mut Vec<Vec<u8>>, t: f64, out: &mut Vec<Datagram>| -> Result<(), EncodeError> {
            if current.is_empty() {
                return Ok(());
            }
            let mut bytes = Vec::new();
            write_block(category, &mut bytes, |b| {
                for r in current.iter() {
                    b.extend_from_slice(r);
                }
                Ok(())
            })?;
            out.push(Datagram {
                t_emit_s: t,
                sensor,
                src_port: ports.0,
                dst_port: ports.1,
                bytes,
            });
            current.clear();
            Ok(())
        };
    for (t, g, rec) in records {
        if (group.is_some() && group != Some(g)) || size + rec.len() > MAX_BLOCK_BYTES {
            flush(&mut current, last_t, out)?;
            size = 3;
        }
        group = Some(g);
        size += rec.len();
        last_t = t;
        current.push(rec);
    }
    flush(&mut current, last_t, out)
}

impl Simulation {
    /// Runs a scenario.
    pub fn run(scenario: &Scenario) -> Result<Self, SimError> {
        let plane = scenario.plane();
        let aircraft = scenario.aircraft()?;
        let mut radar_reports = Vec::new();
        let mut north_markers = Vec::new();
        let mut cone_of_silence = 0;
        let mut datagrams = Vec::new();
        let enc = |what: String| move |source| SimError::Encode { what, source };
        let faults = scenario.faults;
        let mut fault_rng = noise::stream(scenario.seed, "faults");
        for (i, cfg) in scenario.radars.iter().enumerate() {
            let radar::RadarRun {
                reports,
                markers,
                cone_of_silence: silent,
            } = radar::simulate_radar(scenario, i, &aircraft, &plane);
            cone_of_silence += silent;
            let ports = (40_000 + i as u16, cfg.udp_port);
            let sector_s = cfg.rotation_period_s / 16.0;
            let mut recs = Vec::with_capacity(reports.len());
            let legacy = cfg.format == scenario::RadarFormat::Cat001;
            for r in &reports {
                let mut bytes = Vec::new();
                let a = &aircraft[r.aircraft];
                // Mode C is pressure altitude
                let pressure = scenario.atmosphere.pressure_altitude_m(r.height_m);
                let fault = faults.plot(&mut fault_rng);
                if legacy {
                    let mut rec = radar::encode_legacy_report(cfg, r, a);
                    if let Some(fl) = &mut rec.i090 {
                        fl.pressure_altitude_m = pressure;
                    }
                    if let Some(p) = &mut rec.i040 {
                        fault.apply_polar(&mut p.rho_m, &mut p.theta_rad);
                    }
                    if let Some(t) = &mut rec.i141 {
                        t.truncated_s = (t.truncated_s - fault.time_back_s)
                            .rem_euclid(survfuse_asterix::cat001::TRUNCATED_TIME_PERIOD_S);
                    }
                    rec.encode(&mut bytes)
                } else {
                    let mut rec = radar::encode_report(cfg, r, a);
                    if let Some(fl) = &mut rec.i090 {
                        fl.pressure_altitude_m = pressure;
                    }
                    if let Some(p) = &mut rec.i040 {
                        fault.apply_polar(&mut p.rho_m, &mut p.theta_rad);
                    }
                    if let Some(addr) = fault.address {
                        rec.i220 = Some(survfuse_asterix::item::AircraftAddress(addr));
                    }
                    if let Some(t) = &mut rec.i140 {
                        t.time_of_day_s =
                            (t.time_of_day_s - fault.time_back_s).rem_euclid(crate::time::DAY_S);
                    }
                    rec.encode(&mut bytes)
                }
                .map_err(enc(format!(
                    "radar {} report at {:.3} s",
                    cfg.name, r.t_report_s
                )))?;
                let sector = ((r.t_detect_s - scenario.start_s()) / sector_s).floor() as u64;
                if fault.duplicate {
                    recs.push((r.t_detect_s + RADAR_DELAY_S, sector, bytes.clone()));
                }
                recs.push((r.t_detect_s + RADAR_DELAY_S, sector, bytes));
            }
            let (plots, service) = if legacy { (1, 2) } else { (48, 34) };
            blocks(plots, recs, i, ports, &mut datagrams)
                .map_err(enc(format!("radar {} blocks", cfg.name)))?;
            for (k, m) in markers.iter().enumerate() {
                let mut bytes = Vec::new();
                if legacy {
                    radar::encode_legacy_north_marker(cfg, m).encode(&mut bytes)
                } else {
                    radar::encode_north_marker(cfg, m).encode(&mut bytes)
                }
                .map_err(enc(format!("radar {} north marker", cfg.name)))?;
                blocks(
                    service,
                    vec![(m.t_true_s + RADAR_DELAY_S, k as u64, bytes)],
                    i,
                    ports,
                    &mut datagrams,
                )
                .map_err(enc(format!("radar {} north marker", cfg.name)))?;
            }
            radar_reports.extend(reports);
            north_markers.extend(markers);
        }
        let adsb_reports = adsb::simulate_adsb(scenario, &aircraft, &plane);
        let n_radars = scenario.radars.len();
        for (si, cfg) in scenario.adsb_stations.iter().enumerate() {
            let sensor = n_radars + si;
            let ports = (40_000 + sensor as u16, cfg.udp_port);
            let mut recs = Vec::new();
            for r in adsb_reports.iter().filter(|r| r.station == si) {
                let mut bytes = Vec::new();
                let mut rec = adsb::encode_report(
                    cfg,
                    r,
                    &aircraft[r.aircraft],
                    scenario.adsb.transmission_delay_s,
                );
                // I021/140 is the geometric height, I021/145 pressure altitude
                if let Some(fl) = &mut rec.i145 {
                    fl.pressure_altitude_m =
                        scenario.atmosphere.pressure_altitude_m(r.position.height_m);
                }
                let fault = faults.adsb(&mut fault_rng);
                if let Some(addr) = fault.address {
                    rec.i080 = Some(survfuse_asterix::item::AircraftAddress(addr));
                }
                if fault.time_back_s > 0.0 {
                    for t in [&mut rec.i071, &mut rec.i073, &mut rec.i075, &mut rec.i077]
                        .into_iter()
                        .flatten()
                    {
                        t.time_of_day_s =
                            (t.time_of_day_s - fault.time_back_s).rem_euclid(crate::time::DAY_S);
                    }
                }
                if fault.zero_ground_speed
                    && let Some(v) = &mut rec.i160
                {
                    v.ground_speed_mps = 0.0;
                }
                rec.encode(&mut bytes).map_err(enc(format!(
                    "ADS-B station {} report at {:.3} s",
                    cfg.name, r.t_report_s
                )))?;
                let t_tx = r.t_report_s + scenario.adsb.transmission_delay_s;
                let window = ((t_tx - scenario.start_s()) / ADSB_BLOCK_PERIOD_S).floor();
                let t_block = scenario.start_s() + (window + 1.0) * ADSB_BLOCK_PERIOD_S;
                if fault.duplicate {
                    recs.push((t_block, window as u64, bytes.clone()));
                }
                recs.push((t_block, window as u64, bytes));
            }
            recs.sort_by(|a, b| a.0.total_cmp(&b.0));
            blocks(21, recs, sensor, ports, &mut datagrams)
                .map_err(enc(format!("ADS-B station {} blocks", cfg.name)))?;
        }
        datagrams.sort_by(|a, b| {
            a.t_emit_s
                .total_cmp(&b.t_emit_s)
                .then(a.sensor.cmp(&b.sensor))
        });
        Ok(Simulation {
            scenario: scenario.clone(),
            aircraft,
            radar_reports,
            north_markers,
            adsb_reports,
            datagrams,
            cone_of_silence,
        })
    }

    /// The sensor table of the scenario.
    pub fn sensors(&self) -> Sensors {
        let mut list: Vec<SensorInfo> = self
            .scenario
            .radars
            .iter()
            .map(|r| SensorInfo {
                kind: SensorKind::Radar,
                sac: r.sac,
                sic: r.sic,
                lat_deg: r.lat_deg,
                lon_deg: r.lon_deg,
                height_m: r.height_m,
                name: Some(r.name.clone()),
            })
            .collect();
        list.extend(self.scenario.adsb_stations.iter().map(|s| SensorInfo {
            kind: SensorKind::Adsb,
            sac: s.sac,
            sic: s.sic,
            lat_deg: s.lat_deg,
            lon_deg: s.lon_deg,
            height_m: s.height_m,
            name: Some(s.name.clone()),
        }));
        Sensors::new(list)
    }

    /// The raw ASTERIX feed: every datagram concatenated.
    pub fn raw_bytes(&self) -> Vec<u8> {
        self.datagrams
            .iter()
            .flat_map(|d| d.bytes.iter().copied())
            .collect()
    }

    /// Writes `asterix.ast`, `asterix.pcap`, `truth.jsonl`, `sensors.json` and
    /// `manifest.json` into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> Result<(), SimError> {
        let io = |p: &Path| {
            let path = p.display().to_string();
            move |source| SimError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let days = crate::time::parse_date(&self.scenario.date).unwrap_or(0);
        let p = dir.join("asterix.ast");
        output::write_raw(&p, &self.datagrams).map_err(io(&p))?;
        let p = dir.join("asterix.pcap");
        output::write_pcap(&p, &self.datagrams, days).map_err(io(&p))?;
        let p = dir.join("truth.jsonl");
        truth::write(&p, &self.scenario, &self.aircraft, &self.scenario.plane()).map_err(io(&p))?;
        let p = dir.join("sensors.json");
        self.sensors().save(&p).map_err(io(&p))?;
        let p = dir.join("manifest.json");
        let manifest = serde_json::json!({
            "generator": format!("survfuse {}", env!("CARGO_PKG_VERSION")),
            "files": {
                "asterix_raw": "asterix.ast",
                "asterix_pcap": "asterix.pcap",
                "truth": "truth.jsonl",
                "sensors": "sensors.json",
            },
            "counts": {
                "aircraft": self.aircraft.len(),
                "aircraft_with_adsb": self.aircraft.iter().filter(|a| a.adsb).count(),
                "radar_reports": self.radar_reports.len(),
                "north_markers": self.north_markers.len(),
                "adsb_reports": self.adsb_reports.len(),
                "datagrams": self.datagrams.len(),
            },
            "scenario": self.scenario,
        });
        let text = serde_json::to_string_pretty(&manifest).map_err(|e| SimError::Io {
            path: p.display().to_string(),
            source: std::io::Error::other(e),
        })?;
        std::fs::write(&p, text + "\n").map_err(io(&p))?;
        Ok(())
    }
}
