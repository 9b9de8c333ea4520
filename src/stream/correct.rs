//! Per-report corrections, as the estimates stand when the report arrives: a radar plot with
//! its radar's current biases removed (position and time, the thesis' eq. 3.69–3.72 applied
//! to the plot itself), an ADS-B report moved forward by v·UL of its aircraft (its new error
//! model, §3.4.2). Each comes out with the covariance a consumer should use: the radar's
//! noise projected to the plane plus the bias estimate's own uncertainty; for ADS-B the
//! latency model's R with σ_t = σ_UL once a UL is known, the NACp model's before.
//!
//! Until an aircraft's own UL is known (its first straight section has to close: minutes),
//! its reports are moved by the **fleet's** UL instead once [`FLEET_MIN_AIRCRAFT`] aircraft
//! have one: the mean of their ULs, with the latency model's covariance at the spread of
//! the fleet (the predictive σ, s·√(1 + 1/n)). ADS-B installations mostly report late, so
//! the mean takes out the common part of the lag, and the covariance says how far an
//! aircraft of the fleet may be from it — the NACp model's says nothing of latency, and a
//! tracker would take those reports as ten times better than they are. Such a report is
//! still marked uncorrected (`corrected` false, `fleet` true). On the `thesis` preset this
//! took the system tracker from 35.9 to 33.4 m RMS; [`Corrections::set_fleet_prior`] turns
//! it off (reports then pass through with the NACp covariance).
//!
//! [`Corrections`] is what `adsb_latency_corrector` publishes as the corrected streams and
//! what `survfuse eval` feeds its system tracker with, so the two agree.
//! [`Corrections::raw`] gives the same report uncorrected, with the covariance the same
//! noise estimates give: the "corrections off" baseline.

use std::collections::BTreeMap;

use crate::associate::TrackKey;
use crate::asterix::item::DataSourceId;
use crate::estimate::adsb::{LatencyModel, NacpModel};
use crate::estimate::bias::{BiasSet, SensorBias};
use crate::estimate::latency::{correct_plot, radar_bias_jacobian};
use crate::estimate::noise::RadarNoise;
use crate::geo::{Geodetic, PlanePoint, SystemPlane};
use crate::report::{Observation, Report};

/// What a plot's covariance is made of before the radar's noise has been estimated: σρ
/// 50 m, σθ 0.06°, σh 25 ft (a typical en-route Mode S radar).
pub const DEFAULT_RADAR_NOISE: RadarNoise = RadarNoise {
    sigma_range_m: 50.0,
    sigma_azimuth_rad: 0.06 * std::f64::consts::PI / 180.0,
    sigma_height_m: 7.62,
    samples: 0,
};

/// A report with the covariance to use it with, and what was applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corrected {
    /// The report (position and time corrected when `corrected`).
    pub report: Report,
    /// Position covariance in the plane, m² ([[xx, xy], [yx, yy]]).
    pub covariance_m2: [[f64; 2]; 2],
    /// Whether a correction was applied (radar: biases known; ADS-B: UL known).
    pub corrected: bool,
    /// Radar: the bias terms removed (SI; zero if none) and their version.
    pub bias: [f64; 6],
    /// Version of the biases used (0: none).
    pub bias_version: u64,
    /// ADS-B: UL and its σ used, s.
    pub latency: Option<(f64, f64)>,
    /// ADS-B: the UL used is the fleet's (no UL of the aircraft's own yet).
    pub fleet: bool,
}

/// Aircraft with a UL the fleet's UL needs before it is used.
pub const FLEET_MIN_AIRCRAFT: usize = 5;

/// The ULs of the aircraft that have one: count, sum and sum of squares.
#[derive(Debug, Clone, Copy, Default)]
struct FleetUl {
    n: usize,
    sum: f64,
    sum2: f64,
}

impl FleetUl {
    /// An aircraft's UL, in place of its `old` one if it had one.
    fn set(&mut self, old: Option<f64>, ul: f64) {
        match old {
            Some(o) => {
                self.sum -= o;
                self.sum2 -= o * o;
            }
            None => self.n += 1,
        }
        self.sum += ul;
        self.sum2 += ul * ul;
    }

    /// Mean UL and the predictive σ of a new aircraft's, s.
    fn estimate(&self) -> Option<(f64, f64)> {
        if self.n < FLEET_MIN_AIRCRAFT {
            return None;
        }
        let n = self.n as f64;
        let mean = self.sum / n;
        let var = ((self.sum2 - n * mean * mean) / (n - 1.0)).max(0.0);
        let sigma = (var * (1.0 + 1.0 / n)).sqrt();
        (mean.is_finite() && sigma.is_finite()).then_some((mean, sigma))
    }
}

/// The current estimates and what the corrections need per aircraft.
#[derive(Debug, Clone)]
pub struct Corrections {
    plane: Option<SystemPlane>,
    biases: Option<(u64, BiasSet)>,
    noise: BTreeMap<DataSourceId, RadarNoise>,
    ul: BTreeMap<TrackKey, (f64, f64)>,
    fleet: FleetUl,
    fleet_prior: bool,
    velocity: BTreeMap<u32, (f64, f64, f64)>,
    nacp: NacpModel,
    model: LatencyModel,
}

/// The plane velocity of a ground vector (speed, track angle from true north) at a
/// position: a 1 s step along the track, projected.
pub fn plane_velocity(plane: &SystemPlane, at: &PlanePoint, h: f64, gs: f64, trk: f64) -> [f64; 2] {
    let g = plane.unproject(at, h);
    let lat = g.lat_rad;
    let m = crate::geo::meridian_radius_m(lat);
    let n = crate::geo::prime_vertical_radius_m(lat);
    let ahead = Geodetic {
        lat_rad: lat + gs * trk.cos() / m,
        lon_rad: g.lon_rad + gs * trk.sin() / (n * lat.cos()),
        height_m: h,
    };
    let p = plane.project(&ahead);
    [p.x_m - at.x_m, p.y_m - at.y_m]
}

impl Corrections {
    /// No estimates yet, in `plane` (None: not known yet; ADS-B velocities then come
    /// from successive reports only).
    pub fn new(plane: Option<SystemPlane>) -> Self {
        Corrections {
            plane,
            biases: None,
            noise: BTreeMap::new(),
            ul: BTreeMap::new(),
            fleet: FleetUl::default(),
            fleet_prior: true,
            velocity: BTreeMap::new(),
            nacp: NacpModel::default(),
            model: LatencyModel::default(),
        }
    }

    /// The plane.
    pub fn plane(&self) -> Option<&SystemPlane> {
        self.plane.as_ref()
    }

    /// Sets the plane.
    pub fn set_plane(&mut self, plane: SystemPlane) {
        self.plane = Some(plane);
    }

    /// A new version of the sensor biases and the radar noise they came with (an older
    /// version than the one held is ignored).
    pub fn set_biases(
        &mut self,
        version: u64,
        biases: BiasSet,
        noise: BTreeMap<DataSourceId, RadarNoise>,
    ) {
        if self.biases.as_ref().is_none_or(|(v, _)| version >= *v) {
            self.biases = Some((version, biases));
            self.noise = noise;
        }
    }

    /// Whether any biases are known.
    pub fn has_biases(&self) -> bool {
        self.biases.is_some()
    }

    /// An aircraft's UL and σ, s (not finite: ignored).
    pub fn set_latency(&mut self, key: TrackKey, latency_s: f64, sigma_s: f64) {
        if !(latency_s.is_finite() && sigma_s.is_finite()) {
            return;
        }
        let old = self.ul.insert(key, (latency_s, sigma_s)).map(|(ul, _)| ul);
        self.fleet.set(old, latency_s);
    }

    /// Whether an aircraft without a UL of its own is corrected with the fleet's (the
    /// default) or passed through with the NACp model's covariance.
    pub fn set_fleet_prior(&mut self, on: bool) {
        self.fleet_prior = on;
    }

    /// The fleet's UL: the mean over the aircraft with one and the predictive σ of another
    /// aircraft's, s — once [`FLEET_MIN_AIRCRAFT`] have one.
    pub fn fleet_latency(&self) -> Option<(f64, f64)> {
        self.fleet.estimate()
    }

    /// Aircraft with a UL.
    pub fn latencies(&self) -> usize {
        self.ul.len()
    }

    fn noise_of(&self, sensor: DataSourceId) -> RadarNoise {
        self.noise
            .get(&sensor)
            .copied()
            .unwrap_or(DEFAULT_RADAR_NOISE)
    }

    fn bias_of(&self, sensor: DataSourceId) -> Option<(u64, &SensorBias)> {
        self.biases
            .as_ref()
            .and_then(|(v, b)| b.get(sensor).map(|x| (*v, x)))
    }

    /// The report uncorrected, with the covariance of the same noise estimates (radar) or
    /// of the NACp model (ADS-B).
    pub fn raw(&self, r: &Report) -> Corrected {
        let covariance_m2 = match &r.obs {
            Observation::Radar(o) => self.noise_of(r.sensor).plane_covariance(o),
            Observation::Adsb(o) => self.nacp.covariance(o),
        };
        Corrected {
            report: *r,
            covariance_m2,
            corrected: false,
            bias: [0.0; 6],
            bias_version: 0,
            latency: None,
            fleet: false,
        }
    }

    /// The report corrected with the estimates as they stand.
    pub fn correct(&mut self, r: &Report) -> Corrected {
        match &r.obs {
            Observation::Radar(o) => {
                let Some((version, b)) = self.bias_of(r.sensor) else {
                    return self.raw(r);
                };
                let map: BTreeMap<DataSourceId, SensorBias> = [(r.sensor, b.clone())].into();
                let c = correct_plot(r, &map).unwrap_or(*r);
                let mut cov = self.noise_of(r.sensor).plane_covariance(o);
                // the bias estimate's own uncertainty (its spatial terms) adds H_b Σ H_bᵀ
                let hb = radar_bias_jacobian(o, [0.0, 0.0]);
                for i in 0..2 {
                    for j in 0..2 {
                        for k in 0..5 {
                            let s = b.sigma[k];
                            if s.is_finite() {
                                cov[i][j] += hb[i][k] * hb[j][k] * s * s;
                            }
                        }
                    }
                }
                Corrected {
                    report: c,
                    covariance_m2: cov,
                    corrected: true,
                    bias: b.estimate,
                    bias_version: version,
                    latency: None,
                    fleet: false,
                }
            }
            Observation::Adsb(o) => {
                // velocity: the report's ground vector, else the aircraft's last two reports
                let v = match (o.ground_speed_mps, o.track_rad, &self.plane) {
                    (Some(gs), Some(trk), Some(plane)) => {
                        Some(plane_velocity(plane, &r.position, r.height_m, gs, trk))
                    }
                    _ => r.address.and_then(|a| {
                        let (t0, x0, y0) = *self.velocity.get(&a)?;
                        let dt = r.t_s - t0;
                        (1.0..=30.0)
                            .contains(&dt)
                            .then(|| [(r.position.x_m - x0) / dt, (r.position.y_m - y0) / dt])
                    }),
                };
                if let Some(a) = r.address {
                    let keep = self
                        .velocity
                        .get(&a)
                        .is_none_or(|(t0, _, _)| r.t_s - t0 >= 2.0);
                    if keep {
                        self.velocity
                            .insert(a, (r.t_s, r.position.x_m, r.position.y_m));
                    }
                }
                let own = r
                    .address
                    .and_then(|a| self.ul.get(&TrackKey::Address(a)).copied());
                let fleet = own.is_none() && self.fleet_prior;
                let ul = own.or_else(|| self.fleet_latency().filter(|_| fleet));
                match (ul, v) {
                    (Some((ul, sigma)), Some(v)) => {
                        let mut c = *r;
                        c.position = PlanePoint {
                            x_m: r.position.x_m + v[0] * ul,
                            y_m: r.position.y_m + v[1] * ul,
                        };
                        Corrected {
                            report: c,
                            // what is left along track after the shift: σ_UL·|v|
                            covariance_m2: self.model.covariance(o, v, sigma),
                            corrected: !fleet,
                            bias: [0.0; 6],
                            bias_version: 0,
                            latency: Some((ul, sigma)),
                            fleet,
                        }
                    }
                    _ => self.raw(r),
                }
            }
        }
    }

    /// Forgets the velocity of aircraft not heard for five minutes before `newest_s`.
    pub fn prune(&mut self, newest_s: f64) {
        self.velocity.retain(|_, v| v.0 >= newest_s - 300.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::AdsbObs;

    fn adsb(address: u32, x_m: f64) -> Report {
        Report {
            t_s: 30_000.0,
            sensor: DataSourceId { sac: 20, sic: 101 },
            address: Some(address),
            mode_3a: None,
            callsign: None,
            position: PlanePoint { x_m, y_m: 0.0 },
            height_m: 10_000.0,
            obs: Observation::Adsb(AdsbObs {
                nacp: Some(9),
                position_lsb_deg: 180.0 / f64::from(1u32 << 30),
                lat_rad: 44.5f64.to_radians(),
                ground_speed_mps: Some(200.0),
                // due east
                track_rad: Some(std::f64::consts::FRAC_PI_2),
            }),
        }
    }

    #[test]
    fn the_fleets_ul_moves_an_aircraft_without_its_own() {
        let plane = SystemPlane::new(Geodetic::from_degrees(44.5, 5.0, 0.0));
        let mut c = Corrections::new(Some(plane));
        let fleet = [0.1, 0.3, 0.2, 0.0, 0.4];
        for (i, &ul) in fleet.iter().enumerate() {
            assert!(c.fleet_latency().is_none(), "{i} aircraft");
            // first a wrong value, then the aircraft's final one: only the last counts
            c.set_latency(TrackKey::Address(i as u32), 9.0, 0.01);
            c.set_latency(TrackKey::Address(i as u32), ul, 0.01);
        }
        let (mean, sigma) = c.fleet_latency().expect("five aircraft");
        assert!((mean - 0.2).abs() < 1e-12, "{mean}");
        // sample variance 0.025 s², predictive × (1 + 1/5)
        assert!((sigma - (0.025f64 * 1.2).sqrt()).abs() < 1e-12, "{sigma}");

        // an aircraft of its own: moved by its UL, corrected
        let own = c.correct(&adsb(3, 0.0));
        assert!(own.corrected && !own.fleet);
        assert!(
            own.report.position.x_m.abs() < 1e-6,
            "UL 0: {}",
            own.report.position.x_m
        );

        // a new aircraft: moved east by 200 m/s × 0.2 s, not marked corrected, and its
        // covariance along track (x) carries the fleet's spread
        let new = c.correct(&adsb(99, 1_000.0));
        assert!(!new.corrected && new.fleet);
        assert_eq!(new.latency, Some((mean, sigma)));
        let dx = new.report.position.x_m - 1_000.0;
        assert!((dx - 40.0).abs() < 0.5, "moved {dx} m");
        let raw = c.raw(&adsb(99, 1_000.0));
        let along = (200.0 * sigma).powi(2);
        assert!(new.covariance_m2[0][0] > along, "{:?}", new.covariance_m2);
        assert!(new.covariance_m2[0][0] > 10.0 * raw.covariance_m2[0][0]);

        // off: passed through with the NACp model's covariance
        c.set_fleet_prior(false);
        let off = c.correct(&adsb(98, 1_000.0));
        assert!(!off.corrected && !off.fleet && off.latency.is_none());
        assert_eq!(off.report.position, adsb(98, 1_000.0).position);
        assert_eq!(off.covariance_m2, raw.covariance_m2);

        // a UL that is not a number is not taken
        c.set_latency(TrackKey::Address(7), f64::NAN, 0.01);
        assert_eq!(c.latencies(), fleet.len());
    }
}
