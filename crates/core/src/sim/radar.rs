//! The radar model: a rotating antenna whose beam detects each target when it crosses the
//! target's azimuth; measurements with noise and the six biases; CAT048 target reports and
//! CAT034 north markers carrying the radar's position (I034/120).
//!
//! Sign conventions (used everywhere in survfuse):
//! - measured slant range = true range × (1 + range_gain) + range_bias_m;
//! - measured azimuth = true azimuth + azimuth_bias_rad + eccentricity_sin_rad·sin(az)
//!   + eccentricity_cos_rad·cos(az);
//! - reported time = true detection time + time_offset_s.

use rand::RngExt;

use super::noise::{gaussian, stream};
use super::scenario::{RadarConfig, Scenario};
use super::traffic::Aircraft;
use crate::geo::{RadarPolar, RadarSite, SystemPlane, wrap_pi, wrap_two_pi};
use std::f64::consts::TAU;
use survfuse_asterix::bds::TrackAndTurn;
use survfuse_asterix::cat034::{AntennaRotationPeriod, Cat034Record, MessageType, Position3d};
use survfuse_asterix::cat048::{self, Cat048Record};
use survfuse_asterix::item::{AircraftAddress, Callsign, Mode3ACode, TimeOfDay, TrackNumber};

/// One simulated radar detection, before encoding (exact values).
#[derive(Debug, Clone, PartialEq)]
pub struct RadarReport {
    /// Radar index in the scenario.
    pub radar: usize,
    /// Aircraft index.
    pub aircraft: usize,
    /// Antenna scan number.
    pub scan: u64,
    /// True detection time (beam crossing), s since midnight.
    pub t_detect_s: f64,
    /// Reported time (true + offset), s since midnight.
    pub t_report_s: f64,
    /// True slant range, azimuth and elevation.
    pub truth: RadarPolar,
    /// Measured slant range (bias and noise included), m.
    pub range_m: f64,
    /// Measured azimuth (bias and noise included), rad.
    pub azimuth_rad: f64,
    /// True height above the ellipsoid, m.
    pub height_m: f64,
    /// BDS 5,0 as the radar read it from the aircraft (an EHS radar and aircraft; values
    /// before quantisation).
    pub track_and_turn: Option<TrackAndTurn>,
}

/// A north-marker crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct NorthMarker {
    /// Radar index.
    pub radar: usize,
    /// True crossing time.
    pub t_true_s: f64,
    /// Reported time.
    pub t_report_s: f64,
}

/// The radar's biases in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RadarBias {
    /// Range bias, m.
    pub range_bias_m: f64,
    /// Range gain.
    pub range_gain: f64,
    /// Azimuth bias, rad.
    pub azimuth_bias_rad: f64,
    /// Eccentricity term × sin θ, rad.
    pub eccentricity_sin_rad: f64,
    /// Eccentricity term × cos θ, rad.
    pub eccentricity_cos_rad: f64,
    /// Time-stamp offset, s.
    pub time_offset_s: f64,
}

impl RadarBias {
    /// The six terms in the estimators' order (range bias, range gain, azimuth bias, the
    /// eccentricity sin and cos terms, time offset; SI).
    pub fn terms(&self) -> [f64; 6] {
        [
            self.range_bias_m,
            self.range_gain,
            self.azimuth_bias_rad,
            self.eccentricity_sin_rad,
            self.eccentricity_cos_rad,
            self.time_offset_s,
        ]
    }

    /// From a scenario radar.
    pub fn of(r: &RadarConfig) -> Self {
        RadarBias {
            range_bias_m: r.range_bias_m,
            range_gain: r.range_gain,
            azimuth_bias_rad: r.azimuth_bias_deg.to_radians(),
            eccentricity_sin_rad: r.eccentricity_sin_deg.to_radians(),
            eccentricity_cos_rad: r.eccentricity_cos_deg.to_radians(),
            time_offset_s: r.time_offset_s,
        }
    }

    /// Measured range of a true range (no noise).
    pub fn apply_range(&self, true_range_m: f64) -> f64 {
        true_range_m * (1.0 + self.range_gain) + self.range_bias_m
    }

    /// Measured azimuth of a true azimuth (no noise).
    pub fn apply_azimuth(&self, true_azimuth_rad: f64) -> f64 {
        let (s, c) = true_azimuth_rad.sin_cos();
        wrap_two_pi(
            true_azimuth_rad
                + self.azimuth_bias_rad
                + self.eccentricity_sin_rad * s
                + self.eccentricity_cos_rad * c,
        )
    }
}

/// What one radar made over the scenario.
#[derive(Debug, Clone, Default)]
pub struct RadarRun {
    /// Its detections, in time order.
    pub reports: Vec<RadarReport>,
    /// Its north markers.
    pub markers: Vec<NorthMarker>,
    /// Beam crossings of targets in range but above its cone of silence
    /// ([`super::scenario::RadarConfig::max_elevation_deg`]): no plot.
    pub cone_of_silence: u64,
}

/// Simulates one radar over the scenario: detections and north markers, in time order.
pub fn simulate_radar(
    scenario: &Scenario,
    index: usize,
    aircraft: &[Aircraft],
    plane: &SystemPlane,
) -> RadarRun {
    let cfg = &scenario.radars[index];
    let site = RadarSite::new(cfg.position());
    let bias = RadarBias::of(cfg);
    let mut rng = stream(scenario.seed, &format!("radar/{}/{}", cfg.sac, cfg.sic));
    // a stream of its own, so that the measurements stay those of scenarios without EHS
    let mut ehs_rng = stream(scenario.seed, &format!("radar/{}/{}/ehs", cfg.sac, cfg.sic));
    let ehs_radar = cfg.ehs && cfg.format == super::scenario::RadarFormat::Cat048;
    let period = cfg.rotation_period_s;
    let omega = TAU / period;
    let (t0, t_end) = (scenario.start_s(), scenario.end_s());
    let az0 = wrap_two_pi(cfg.initial_azimuth_deg.to_radians());
    // first north crossing at or after t0
    let first_north = t0 + wrap_two_pi(TAU - az0) / omega;
    let mut reports = Vec::new();
    let mut markers = Vec::new();
    let mut cone_of_silence = 0;
    let max_elevation = cfg.max_elevation_deg.to_radians();
    let sigma_az = cfg.sigma_azimuth_deg.to_radians();
    // scans that start before t0 still sweep the part after t0
    let mut scan_start = first_north - period;
    let mut scan: u64 = 0;
    while scan_start < t_end {
        if scan_start >= t0 {
            markers.push(NorthMarker {
                radar: index,
                t_true_s: scan_start,
                t_report_s: scan_start + bias.time_offset_s,
            });
        }
        let mut this_scan = Vec::new();
        for a in aircraft {
            let (ts, te) = (
                a.trajectory.start_s().max(t0),
                a.trajectory.end_s().min(t_end),
            );
            if te < scan_start || ts > scan_start + period {
                continue;
            }
            let observe = |t: f64| -> Option<(RadarPolar, f64)> {
                let st = a.trajectory.state(t)?;
                let g = plane.unproject(&st.position, st.height_m);
                Some((site.observe(&g), st.height_m))
            };
            // beam crossing: ω (t − scan_start) = azimuth(t), by fixed-point iteration
            let Some((obs, _)) = observe(scan_start.clamp(ts, te)) else {
                continue;
            };
            let mut t = scan_start + obs.azimuth_rad / omega;
            let mut ok = true;
            for _ in 0..4 {
                match observe(t.clamp(ts, te)) {
                    Some((o, _)) => {
                        let beam = omega * (t - scan_start);
                        t += wrap_pi(o.azimuth_rad - beam) / omega;
                    }
                    None => {
                        ok = false;
                        break;
                    }
                }
            }
            if !ok || t < ts || t > te || t < scan_start || t >= scan_start + period {
                continue;
            }
            let Some((truth, height)) = observe(t) else {
                continue;
            };
            let st = a.trajectory.state(t);
            let Some(st) = st else { continue };
            let g = plane.unproject(&st.position, st.height_m);
            if !site.can_see(&g, cfg.max_range_m) {
                continue;
            }
            if truth.elevation_rad > max_elevation {
                cone_of_silence += 1;
                continue;
            }
            if !rng.random_bool(cfg.detection_probability) {
                continue;
            }
            let range = bias.apply_range(truth.range_m) + cfg.sigma_range_m * gaussian(&mut rng);
            let azimuth =
                wrap_two_pi(bias.apply_azimuth(truth.azimuth_rad) + sigma_az * gaussian(&mut rng));
            let track_and_turn = (ehs_radar && a.ehs)
                .then(|| read_track_and_turn(&scenario.ehs, a, plane, t, &mut ehs_rng))
                .flatten();
            this_scan.push(RadarReport {
                radar: index,
                aircraft: a.index,
                scan,
                t_detect_s: t,
                t_report_s: t + bias.time_offset_s,
                truth,
                range_m: range,
                azimuth_rad: azimuth,
                height_m: height,
                track_and_turn,
            });
        }
        this_scan.sort_by(|a, b| {
            a.t_detect_s
                .total_cmp(&b.t_detect_s)
                .then(a.aircraft.cmp(&b.aircraft))
        });
        reports.extend(this_scan);
        scan_start += period;
        scan += 1;
    }
    RadarRun {
        reports,
        markers,
        cone_of_silence,
    }
}

/// BDS 5,0 as a radar reads it at `t`: the aircraft's state when it last refreshed the
/// register (uniformly up to `refresh_s` before, plus the avionics delay), with its
/// navigation system's noise; true track and ground speed over the ellipsoid, roll of a
/// coordinated turn (tan φ = v·ω/g).
fn read_track_and_turn(
    m: &super::scenario::EhsModel,
    a: &Aircraft,
    plane: &SystemPlane,
    t: f64,
    rng: &mut impl rand::Rng,
) -> Option<TrackAndTurn> {
    let age = m.delay_s + m.refresh_s * rng.random::<f64>();
    let ts = (t - age).max(a.trajectory.start_s());
    let st = a.trajectory.state(ts)?;
    let (gs, trk) =
        super::adsb::ground_velocity(a, plane, ts).unwrap_or((st.speed_mps(), st.track_rad));
    let rate = st.turn_rate_rad_s;
    let roll = (gs * rate / 9.80665).atan();
    let gs = (gs + m.ground_speed_sigma_mps * gaussian(rng)).max(0.0);
    Some(TrackAndTurn {
        roll_rad: Some(roll + m.roll_sigma_deg.to_radians() * gaussian(rng)),
        track_rad: Some(wrap_two_pi(
            trk + m.track_sigma_deg.to_radians() * gaussian(rng),
        )),
        ground_speed_mps: Some(gs),
        track_rate_rad_s: Some(rate + m.track_rate_sigma_deg_s.to_radians() * gaussian(rng)),
        true_airspeed_mps: Some(gs),
    })
}

/// The time of day (I048/140, I034/030, I002/030) of `t_s`, seconds since the scenario's
/// midnight.
fn time_of_day(t_s: f64) -> TimeOfDay {
    TimeOfDay {
        time_of_day_s: t_s.rem_euclid(crate::time::DAY_S),
    }
}

/// The Mode 3/A code (I048/070, I001/070) of `a`, validated, not garbled.
fn mode_3a(a: &Aircraft) -> cat048::Mode3A {
    cat048::Mode3A {
        mode_3a: Mode3ACode(a.mode_3a),
        ..Default::default()
    }
}

/// The Mode C flight level (I048/090, I001/090) of a detection, validated, not garbled.
fn flight_level(r: &RadarReport) -> cat048::FlightLevel {
    cat048::FlightLevel {
        v: 0,
        g: 0,
        pressure_altitude_m: r.height_m,
    }
}

/// The CAT048 record of a detection.
pub fn encode_report(cfg: &RadarConfig, r: &RadarReport, a: &Aircraft) -> Cat048Record {
    let mode_s = a.address.is_some();
    Cat048Record {
        i010: Some(cfg.source_id()),
        i140: Some(time_of_day(r.t_report_s)),
        i020: Some(cat048::TargetReportDescriptor {
            extents: 1,
            typ: if mode_s { 5 } else { 2 },
            ..Default::default()
        }),
        i040: Some(cat048::MeasuredPolar {
            rho_m: r.range_m,
            theta_rad: r.azimuth_rad,
        }),
        i070: Some(mode_3a(a)),
        i090: Some(flight_level(r)),
        i220: a.address.map(AircraftAddress),
        i240: a.callsign.as_deref().and_then(Callsign::from_text),
        i161: Some(TrackNumber {
            track_number: (a.index % 4096) as u16,
            spare: 0,
        }),
        i170: Some(cat048::TrackStatus {
            extents: 1,
            rad: 2,
            ..Default::default()
        }),
        i250: r
            .track_and_turn
            .map(|t| cat048::BdsRegisters(vec![cat048::BdsRegister::from_track_and_turn(&t)])),
        ..Default::default()
    }
}

/// The CAT001 plot of a detection, as a legacy radar sends it: polar position (LSB 1/128 NM),
/// Mode 3/A, Mode C and the truncated time of day (modulo 512 s); no Mode S data.
pub fn encode_legacy_report(
    cfg: &RadarConfig,
    r: &RadarReport,
    a: &Aircraft,
) -> survfuse_asterix::cat001::Cat001PlotRecord {
    use survfuse_asterix::cat001;
    cat001::Cat001PlotRecord {
        i010: Some(cfg.source_id()),
        i020: Some(cat001::TargetReportDescriptor {
            extents: 1,
            typ: 0,
            ssr_psr: 2,
            ..Default::default()
        }),
        i040: Some(cat001::MeasuredPolar {
            rho_m: r.range_m,
            theta_rad: r.azimuth_rad,
        }),
        i070: Some(mode_3a(a)),
        i090: Some(flight_level(r)),
        i141: Some(cat001::TruncatedTime {
            truncated_s: r.t_report_s.rem_euclid(cat001::TRUNCATED_TIME_PERIOD_S),
        }),
        ..Default::default()
    }
}

/// The CAT002 north marker of a legacy radar (full time of day, rotation period; CAT002
/// carries no position: the radar's site comes from the sensor table).
pub fn encode_legacy_north_marker(
    cfg: &RadarConfig,
    m: &NorthMarker,
) -> survfuse_asterix::cat002::Cat002Record {
    use survfuse_asterix::cat002;
    cat002::Cat002Record {
        i010: Some(cfg.source_id()),
        i000: Some(cat002::MessageType {
            message_type: cat002::MessageType::NORTH_MARKER,
        }),
        i030: Some(time_of_day(m.t_report_s)),
        i041: Some(AntennaRotationPeriod {
            period_s: cfg.rotation_period_s,
        }),
        ..Default::default()
    }
}

/// The CAT034 north marker of a radar, with its position.
pub fn encode_north_marker(cfg: &RadarConfig, m: &NorthMarker) -> Cat034Record {
    Cat034Record {
        i010: Some(cfg.source_id()),
        i000: Some(MessageType {
            message_type: MessageType::NORTH_MARKER,
        }),
        i030: Some(time_of_day(m.t_report_s)),
        i041: Some(AntennaRotationPeriod {
            period_s: cfg.rotation_period_s,
        }),
        i120: Some(Position3d {
            height_m: cfg.height_m.round(),
            latitude_deg: cfg.lat_deg,
            longitude_deg: cfg.lon_deg,
        }),
        ..Default::default()
    }
}
