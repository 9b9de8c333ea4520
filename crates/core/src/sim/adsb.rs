//! The ADS-B model: each equipped aircraft broadcasts its position every 0.5–1 s with
//! jitter; the position carried by the report stamped t is the true position at t − UL
//! (UL > 0: the reported position lies behind the aircraft), plus GNSS noise (optionally
//! time-correlated); every ground station in coverage turns it into a CAT021 report whose
//! position is quantized by the LSB of the item written (I021/130 or I021/131).
//!
//! Report times are drawn on the 1/128 s grid of the CAT021 time items, so time
//! quantization adds nothing to the latency the estimators have to find.

use rand::RngExt;

use super::noise::{GaussMarkov, gaussian, stream};
use super::scenario::{AdsbStationConfig, PositionItem, Scenario};
use super::traffic::Aircraft;
use crate::geo::{Geodetic, LocalFrame, PlanePoint, RadarSite, SystemPlane, wrap_two_pi};
use survfuse_asterix::cat021::{self, Cat021Record};
use survfuse_asterix::item::{AircraftAddress, Callsign, Mode3ACode, TimeOfDay, TrackNumber};

/// One simulated ADS-B report, before encoding (exact values).
#[derive(Debug, Clone, PartialEq)]
pub struct AdsbReport {
    /// Station index.
    pub station: usize,
    /// Aircraft index.
    pub aircraft: usize,
    /// Time stamp (I071, I073), s since midnight.
    pub t_report_s: f64,
    /// The time whose true position the report carries (t − UL).
    pub t_position_s: f64,
    /// Reported position (noise included, not yet quantized), with the true height.
    pub position: Geodetic,
    /// Reported position in the system plane.
    pub plane: PlanePoint,
    /// GNSS error added, in the plane (x, y), m.
    pub gnss_error_m: [f64; 2],
    /// Reported ground speed, m/s (noise included).
    pub ground_speed_mps: f64,
    /// Reported track angle, rad.
    pub track_rad: f64,
}

/// True ground speed and track (relative to true north at the point) of the trajectory at
/// `t`, from geodetic finite differences (the plane's scale and convergence accounted for).
pub(crate) fn ground_velocity(a: &Aircraft, plane: &SystemPlane, t: f64) -> Option<(f64, f64)> {
    let h = 0.25;
    let (t1, t2) = (
        (t - h).max(a.trajectory.start_s()),
        (t + h).min(a.trajectory.end_s()),
    );
    let (s1, s2) = (a.trajectory.state(t1)?, a.trajectory.state(t2)?);
    let g1 = plane.unproject(&s1.position, s1.height_m);
    let g2 = plane.unproject(&s2.position, s2.height_m);
    let frame = LocalFrame::new(g1);
    let d = frame.to_enu(&g2.to_ecef());
    let dt = t2 - t1;
    if dt <= 0.0 {
        return None;
    }
    Some((d.e_m.hypot(d.n_m) / dt, wrap_two_pi(d.e_m.atan2(d.n_m))))
}

/// Simulates every station's reports of every equipped aircraft, in time order.
pub fn simulate_adsb(
    scenario: &Scenario,
    aircraft: &[Aircraft],
    plane: &SystemPlane,
) -> Vec<AdsbReport> {
    let m = &scenario.adsb;
    let sites: Vec<RadarSite> = scenario
        .adsb_stations
        .iter()
        .map(|s| RadarSite::new(s.position()))
        .collect();
    let mut out = Vec::new();
    for a in aircraft.iter().filter(|a| a.adsb) {
        let mut rng = stream(
            scenario.seed,
            &format!("adsb/{:06X}", a.address.unwrap_or(0)),
        );
        let period = if m.period_max_s > m.period_min_s {
            rng.random_range(m.period_min_s..m.period_max_s)
        } else {
            m.period_min_s
        };
        let mut gx = GaussMarkov::new(m.gnss_sigma_m, m.gnss_correlation_s);
        let mut gy = GaussMarkov::new(m.gnss_sigma_m, m.gnss_correlation_s);
        let (ts, te) = (
            a.trajectory.start_s().max(scenario.start_s()),
            a.trajectory.end_s().min(scenario.end_s()),
        );
        // stamps on the 1/128 s grid; the position is that of t − UL, so start late enough
        let mut t =
            ((ts + a.latency_s.max(0.0) + rng.random_range(0.0..period)) * 128.0).ceil() / 128.0;
        while t <= te && t - a.latency_s <= a.trajectory.end_s() {
            let tp = t - a.latency_s;
            if let Some(st) = a.trajectory.state(tp) {
                let (ex, ey) = (gx.sample(&mut rng, t), gy.sample(&mut rng, t));
                let reported = PlanePoint {
                    x_m: st.position.x_m + ex,
                    y_m: st.position.y_m + ey,
                };
                let position = plane.unproject(&reported, st.height_m);
                let truth_now = a
                    .trajectory
                    .state(t)
                    .map(|s| plane.unproject(&s.position, s.height_m));
                let (gs, trk) =
                    ground_velocity(a, plane, tp).unwrap_or((st.speed_mps(), st.track_rad));
                let gs = gs + m.ground_speed_sigma_mps * gaussian(&mut rng);
                let trk = wrap_two_pi(trk + m.track_sigma_deg.to_radians() * gaussian(&mut rng));
                for (si, (site, cfg)) in sites.iter().zip(&scenario.adsb_stations).enumerate() {
                    let visible = truth_now.is_some_and(|g| site.can_see(&g, cfg.max_range_m));
                    if visible && rng.random_bool(cfg.detection_probability) {
                        out.push(AdsbReport {
                            station: si,
                            aircraft: a.index,
                            t_report_s: t,
                            t_position_s: tp,
                            position,
                            plane: reported,
                            gnss_error_m: [ex, ey],
                            ground_speed_mps: gs.max(0.0),
                            track_rad: trk,
                        });
                    }
                }
            }
            let jitter = if m.period_jitter_s > 0.0 {
                rng.random_range(-m.period_jitter_s..m.period_jitter_s)
            } else {
                0.0
            };
            t = ((t + period + jitter) * 128.0).round() / 128.0;
        }
    }
    out.sort_by(|a, b| {
        a.t_report_s
            .total_cmp(&b.t_report_s)
            .then(a.station.cmp(&b.station))
            .then(a.aircraft.cmp(&b.aircraft))
    });
    out
}

/// NUCp/NIC and SIL reported with a NACp (typical DO-260B equipage).
fn nic_for(nacp: u8) -> u8 {
    match nacp {
        10.. => 8,
        9 => 8,
        8 => 7,
        7 => 6,
        _ => 5,
    }
}

/// The CAT021 record of a report.
pub fn encode_report(
    station: &AdsbStationConfig,
    r: &AdsbReport,
    a: &Aircraft,
    transmission_delay_s: f64,
) -> Cat021Record {
    let tod = |t: f64| TimeOfDay {
        time_of_day_s: t.rem_euclid(crate::time::DAY_S),
    };
    let (lat, lon) = (r.position.lat_deg(), r.position.lon_deg());
    let (i130, i131) = match a.position_item {
        PositionItem::I130 => (
            Some(cat021::Position {
                latitude_deg: lat,
                longitude_deg: lon,
            }),
            None,
        ),
        PositionItem::I131 => (
            None,
            Some(cat021::HighResPosition {
                latitude_deg: lat,
                longitude_deg: lon,
            }),
        ),
    };
    Cat021Record {
        i010: Some(station.source_id()),
        i040: Some(cat021::TargetReportDescriptor {
            extents: 1,
            ..Default::default()
        }),
        i161: Some(TrackNumber {
            track_number: (a.index % 4096) as u16,
            spare: 0,
        }),
        i015: Some(cat021::ServiceId { service_id: 1 }),
        i071: Some(tod(r.t_report_s)),
        i130,
        i131,
        i072: Some(tod(r.t_report_s)),
        i080: a.address.map(AircraftAddress),
        i073: Some(tod(r.t_report_s)),
        i075: Some(tod(r.t_report_s)),
        i140: Some(cat021::GeometricHeight {
            height_m: r.position.height_m,
        }),
        i090: Some(cat021::QualityIndicators {
            extents: 3,
            nucr_nacv: 2,
            nucp_nic: nic_for(a.nacp),
            nic_baro: 1,
            sil: 3,
            nacp: a.nacp,
            sda: 2,
            gva: 2,
            ..Default::default()
        }),
        i210: Some(cat021::MopsVersion {
            vns: 0,
            vn: 2,
            ltt: 2,
        }),
        i070: Some(cat021::Mode3A {
            mode_3a: Mode3ACode(a.mode_3a),
        }),
        i145: Some(cat021::FlightLevel {
            pressure_altitude_m: r.position.height_m,
        }),
        i200: Some(cat021::TargetStatus::default()),
        i160: Some(cat021::GroundVector {
            re: 0,
            ground_speed_mps: r.ground_speed_mps,
            track_angle_rad: r.track_rad,
        }),
        i077: Some(tod(r.t_report_s + transmission_delay_s)),
        i170: a.callsign.as_deref().and_then(Callsign::from_text),
        ..Default::default()
    }
}
