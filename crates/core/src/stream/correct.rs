//! Per-report corrections, as the estimates stand when the report arrives: a radar plot with
//! its radar's current biases removed (position and time, the thesis' eq. 3.69–3.72 applied
//! to the plot itself), an ADS-B report moved forward by v·UL of its aircraft (its new error
//! model, §3.4.2). Each comes out with the covariance a consumer should use: the radar's
//! noise projected to the plane plus the bias estimate's own uncertainty; for ADS-B the
//! latency model's R with σ_t = σ_UL once a UL is known, the NACp model's before.
//!
//! Before the chain's estimates exist, three early estimators of [`crate::estimate`] stand
//! in: an aircraft's reports are moved by the **fleet's** UL ([`crate::estimate::fleet`];
//! marked uncorrected, [`UlSource::Fleet`]; [`Corrections::set_fleet_prior`] turns it off),
//! then by its **provisional** UL learned from its own plots
//! ([`crate::estimate::provisional`]; [`Corrections::set_provisional`]); once its own UL is
//! known, whichever of the two has the smaller σ is applied — not both: they rest on the
//! same plots. A radar's plots are corrected by its **early biases**
//! ([`crate::estimate::early`]; marked corrected with bias version 0;
//! [`Corrections::set_early_biases`]) until its first SensorBias replaces them.
//!
//! [`Corrections`] is what `adsb_latency_corrector` publishes as the corrected streams and
//! what `survfuse eval` feeds its system tracker with, so the two agree.
//! [`Corrections::raw`] gives the same report uncorrected, with the covariance the same
//! noise estimates give: the "corrections off" baseline.

use std::collections::BTreeMap;

use crate::associate::TrackKey;
use crate::estimate::adsb::{LatencyModel, NacpModel};
use crate::estimate::bias::{BiasSet, SensorBias};
use crate::estimate::early::{EarlyBias, EarlyBiases};
use crate::estimate::fleet::FleetUl;
use crate::estimate::latency::{correct_plot_with, radar_bias_jacobian};
use crate::estimate::noise::RadarNoise;
use crate::estimate::provisional::{Fix, Provisional, UlVariance, Waiting, with_fleet};
use crate::geo::{Geodetic, PlanePoint, SystemPlane};
use crate::report::{Observation, Report};
use survfuse_asterix::item::DataSourceId;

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
    /// Whether a correction was applied (radar: biases known, or its early biases with
    /// `bias_version` 0; ADS-B: the aircraft's own UL
    /// known — the UL applied is it or the provisional one, see `ul`).
    pub corrected: bool,
    /// Radar: the bias terms removed (SI; zero if none) and their version.
    pub bias: [f64; 6],
    /// Version of the biases used (0: none).
    pub bias_version: u64,
    /// ADS-B: UL and its σ used, s.
    pub latency: Option<(f64, f64)>,
    /// ADS-B: where the UL used comes from.
    pub ul: UlSource,
}

/// Where the UL an ADS-B report was moved by comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UlSource {
    /// None applied (a radar plot, or an ADS-B report passed through).
    None,
    /// The fleet's UL.
    Fleet,
    /// The aircraft's provisional UL (its plots so far, the fleet's UL as the prior).
    Provisional,
    /// The aircraft's own UL from its straight sections.
    Own,
}

impl UlSource {
    /// The error model named in `CorrectedAdsbReport.model`.
    pub fn model(self) -> &'static str {
        match self {
            UlSource::None => "nacp",
            UlSource::Fleet => "fleet",
            UlSource::Provisional => "provisional",
            UlSource::Own => "latency",
        }
    }
}

/// The current estimates and what the corrections need per aircraft.
#[derive(Debug, Clone)]
pub struct Corrections {
    plane: Option<SystemPlane>,
    biases: Option<(u64, BiasSet)>,
    /// Bias sets taken so far.
    bias_epoch: u64,
    noise: BTreeMap<DataSourceId, RadarNoise>,
    ul: BTreeMap<TrackKey, (f64, f64)>,
    fleet: FleetUl,
    fleet_prior: bool,
    provisional: BTreeMap<u32, Provisional>,
    provisional_on: bool,
    early: BTreeMap<DataSourceId, EarlyBias>,
    early_on: bool,
    velocity: BTreeMap<u32, (f64, f64, f64)>,
    nacp: NacpModel,
    model: LatencyModel,
    /// Data time of the next forgetting of silent aircraft ([`Corrections::prune`]).
    next_prune_s: f64,
    /// The radar noise and event number of the chain's last event, which its next sensor
    /// biases come with ([`Corrections::on_chain`]).
    chain_noise: BTreeMap<DataSourceId, RadarNoise>,
    chain_seq: u64,
}

/// How often, in data time, [`Corrections::correct`] forgets aircraft not heard for five
/// minutes: by the reports themselves, so that every user of the corrections (the corrector
/// node, `eval`'s tracker) holds the same state for the same sequence of reports.
const PRUNE_EVERY_S: f64 = 10.0;

/// The plane velocity of a ground vector (speed, track angle from true north) at a
/// position and height: a 1 s step along the track at that height, projected (the plane
/// projects latitude and longitude: at 10 km a ground speed spans 0.16 % less of them than
/// at sea level, 0.4 m/s at 230 m/s, which a tracker given EHS velocities integrates into
/// an along-track error of ten metres).
pub fn plane_velocity(plane: &SystemPlane, at: &PlanePoint, h: f64, gs: f64, trk: f64) -> [f64; 2] {
    let g = plane.unproject(at, h);
    let lat = g.lat_rad;
    let m = crate::geo::meridian_radius_m(lat) + h;
    let n = crate::geo::prime_vertical_radius_m(lat) + h;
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
            bias_epoch: 0,
            noise: BTreeMap::new(),
            ul: BTreeMap::new(),
            fleet: FleetUl::default(),
            fleet_prior: true,
            provisional: BTreeMap::new(),
            provisional_on: true,
            early: BTreeMap::new(),
            early_on: true,
            velocity: BTreeMap::new(),
            nacp: NacpModel::default(),
            model: LatencyModel::default(),
            next_prune_s: f64::NEG_INFINITY,
            chain_noise: BTreeMap::new(),
            chain_seq: 0,
        }
    }

    /// Takes what the estimation chain ([`crate::stream::Chain`]) gives, in process: its
    /// sensor biases (versioned by the event they followed, with that event's radar noise)
    /// and its ULs — what the corrector node takes from the `SensorBias` and
    /// `LatencyEstimate` topics.
    pub fn on_chain(&mut self, o: &crate::stream::ChainOutput<'_>) {
        use crate::stream::{AdsbOutput, ChainOutput};
        match o {
            ChainOutput::Event(ev) => {
                self.chain_noise = ev.noise().clone();
                self.chain_seq = ev.seq();
            }
            ChainOutput::SensorBias(b) => self.set_biases(
                self.chain_seq,
                BiasSet::diagonal(b.to_vec()),
                self.chain_noise.clone(),
            ),
            ChainOutput::Adsb(AdsbOutput::Latency { estimate, .. }) => {
                self.set_latency(estimate.key, estimate.latency_s, estimate.sigma_s);
            }
            _ => {}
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
            self.early.retain(|id, _| biases.get(*id).is_none());
            self.biases = Some((version, biases));
            self.noise = noise;
            self.bias_epoch += 1;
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

    /// Whether an aircraft without a UL of its own gets a provisional one learned from its
    /// plots (the default), or only the fleet's.
    pub fn set_provisional(&mut self, on: bool) {
        self.provisional_on = on;
        if !on {
            self.provisional.clear();
        }
    }

    /// Whether a radar without biases yet gets early ones from its plots against ADS-B (the
    /// default), or its plots pass through uncorrected until its first SensorBias.
    pub fn set_early_biases(&mut self, on: bool) {
        self.early_on = on;
        if !on {
            self.early.clear();
        }
    }

    /// A radar's early biases (time offset zero) and the covariance of their five spatial
    /// terms, once there are enough plots of enough aircraft, until its first SensorBias.
    pub fn early_biases(&mut self, sensor: DataSourceId) -> Option<EarlyBiases> {
        self.early.get_mut(&sensor)?.solve(sensor)
    }

    /// An aircraft's provisional UL and σ, s (with the fleet's as the prior when the fleet
    /// prior is on), and the plots it rests on.
    pub fn provisional_latency(&mut self, address: u32) -> Option<(f64, f64, u32)> {
        let fleet = self.fleet_prior_latency();
        let (_, biases) = self.biases.as_ref()?;
        let p = self.provisional.get_mut(&address)?;
        let e = p.plots_estimate(self.bias_epoch, biases)?;
        with_fleet(e, fleet).map(|(ul, s)| (ul, s, p.plots()))
    }

    /// The prior a new UL measurement of `address` is gated against.
    fn gate_prior(&mut self, address: u32) -> Option<UlVariance> {
        self.provisional_latency(address)
            .map(|(m, s, _)| (m, s))
            .or_else(|| self.fleet_prior_latency())
            .map(|(m, s)| (m, s * s))
    }

    /// The fleet's UL if the fleet prior is on.
    fn fleet_prior_latency(&self) -> Option<(f64, f64)> {
        self.fleet_latency().filter(|_| self.fleet_prior)
    }

    /// Measures the plots of `address` whose ADS-B reports around them are in: a corrected
    /// plot for the aircraft's provisional UL, an uncorrected one for its radar's early biases.
    fn learn(&mut self, address: u32, ready: impl IntoIterator<Item = Waiting>) {
        for w in ready {
            let Some(p) = self.provisional.get(&address) else {
                return;
            };
            if w.early {
                let Some(m) = p.cross(&w, address) else {
                    continue;
                };
                if self.bias_of(w.sensor).is_none() {
                    self.early.entry(w.sensor).or_default().learn(&m);
                }
            } else if let Some(m) = p.measure(&w) {
                let prior = self.gate_prior(address);
                if let Some(p) = self.provisional.get_mut(&address) {
                    p.learn(&m, prior);
                }
            }
        }
    }

    /// Whether an aircraft without a UL of its own is corrected with the fleet's (the
    /// default) or passed through with the NACp model's covariance.
    pub fn set_fleet_prior(&mut self, on: bool) {
        self.fleet_prior = on;
    }

    /// The fleet's UL: the mean over the aircraft with one and the predictive σ of another
    /// aircraft's, s — once [`crate::estimate::fleet::FLEET_MIN_AIRCRAFT`] have one.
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
            ul: UlSource::None,
        }
    }

    /// The report corrected with the estimates as they stand. Every `PRUNE_EVERY_S` of
    /// data time it first forgets the aircraft not heard for five minutes.
    pub fn correct(&mut self, r: &Report) -> Corrected {
        if r.t_s >= self.next_prune_s && r.t_s.is_finite() {
            self.prune(r.t_s);
            self.next_prune_s = ((r.t_s / PRUNE_EVERY_S).floor() + 1.0) * PRUNE_EVERY_S;
        }
        match &r.obs {
            Observation::Radar(o) => {
                let Some((version, b)) = self.bias_of(r.sensor) else {
                    return self.early_correct(r, o);
                };
                let c = correct_plot_with(r, b);
                let noise = self.noise_of(r.sensor).plane_covariance(o);
                let mut cov = noise;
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
                let bias = b.estimate;
                if self.provisional_on
                    && let Some(a) = r.address
                {
                    self.hold_plot(a, &c, noise, &hb, bias, false);
                }
                Corrected {
                    report: c,
                    covariance_m2: cov,
                    corrected: true,
                    bias,
                    bias_version: version,
                    latency: None,
                    ul: UlSource::None,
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
                if (self.provisional_on || self.early_on)
                    && let (Some(a), Some(v)) = (r.address, v)
                {
                    let fix = Fix {
                        t_s: r.t_s,
                        p: [r.position.x_m, r.position.y_m],
                        v,
                        var_m2: self.model.without_along_track(o),
                    };
                    let measured = self.provisional.entry(a).or_default().add_fix(fix);
                    self.learn(a, measured);
                }
                // the aircraft's own UL or its provisional one, whichever is the more
                // precise (they rest on the same plots: one is taken, not both); the
                // fleet's until it has either
                let prov = r
                    .address
                    .and_then(|a| self.provisional_latency(a))
                    .map(|(u, s, _)| (u, s));
                let (ul, source) = match (own, prov) {
                    (Some(o), Some(p)) if p.1 < o.1 => (Some(p), UlSource::Provisional),
                    (Some(o), _) => (Some(o), UlSource::Own),
                    (None, Some(p)) => (Some(p), UlSource::Provisional),
                    (None, None) => match self.fleet_prior_latency() {
                        Some(f) => (Some(f), UlSource::Fleet),
                        None => (None, UlSource::None),
                    },
                };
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
                            corrected: own.is_some(),
                            bias: [0.0; 6],
                            bias_version: 0,
                            latency: Some((ul, sigma)),
                            ul: source,
                        }
                    }
                    _ => self.raw(r),
                }
            }
        }
    }

    /// A plot of `address` at `at`'s time and position (corrected with `bias`, or raw for
    /// the early biases), set against the aircraft's ADS-B track now or at its next report.
    fn hold_plot(
        &mut self,
        address: u32,
        at: &Report,
        noise: [[f64; 2]; 2],
        hb: &[[f64; 6]; 2],
        bias: [f64; 6],
        early: bool,
    ) {
        let spatial = |k: usize| std::array::from_fn(|j| hb[k][j]);
        let w = Waiting {
            sensor: at.sensor,
            t_s: at.t_s,
            z: [at.position.x_m, at.position.y_m],
            r: noise,
            hb: [spatial(0), spatial(1)],
            bias,
            early,
        };
        let ready = self
            .provisional
            .get_mut(&address)
            .and_then(|p| p.add_plot(w));
        self.learn(address, ready);
    }

    /// A plot of a radar without biases yet: taken for the radar's early biases, and
    /// corrected with them once they stand (`corrected`, bias version 0), else as it is.
    fn early_correct(&mut self, r: &Report, o: &crate::report::RadarObs) -> Corrected {
        if !self.early_on {
            return self.raw(r);
        }
        let noise = self.noise_of(r.sensor).plane_covariance(o);
        let hb = radar_bias_jacobian(o, [0.0, 0.0]);
        if let Some(a) = r.address {
            self.hold_plot(a, r, noise, &hb, [0.0; 6], true);
        }
        let Some((b, bc)) = self.early_biases(r.sensor) else {
            return self.raw(r);
        };
        let mut cov = noise;
        // H_b Σ H_bᵀ over the five spatial terms, with their correlations
        for i in 0..2 {
            for j in 0..2 {
                for k in 0..5 {
                    for l in 0..5 {
                        cov[i][j] += hb[i][k] * bc[k][l] * hb[j][l];
                    }
                }
            }
        }
        Corrected {
            report: correct_plot_with(r, &b),
            covariance_m2: cov,
            corrected: true,
            bias: b.estimate,
            bias_version: 0,
            latency: None,
            ul: UlSource::None,
        }
    }

    /// Forgets the velocity of aircraft not heard for five minutes before `newest_s`
    /// ([`Corrections::correct`] calls it as data time goes on).
    pub fn prune(&mut self, newest_s: f64) {
        self.velocity.retain(|_, v| v.0 >= newest_s - 300.0);
        self.provisional
            .retain(|_, p| p.newest_fix_s().is_some_and(|t| t >= newest_s - 300.0));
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
        assert!(own.corrected && own.ul == UlSource::Own);
        assert!(
            own.report.position.x_m.abs() < 1e-6,
            "UL 0: {}",
            own.report.position.x_m
        );

        // a new aircraft: moved east by 200 m/s × 0.2 s, not marked corrected, and its
        // covariance along track (x) carries the fleet's spread
        let new = c.correct(&adsb(99, 1_000.0));
        assert!(!new.corrected && new.ul == UlSource::Fleet);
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
        assert!(!off.corrected && off.ul == UlSource::None && off.latency.is_none());
        assert_eq!(off.report.position, adsb(98, 1_000.0).position);
        assert_eq!(off.covariance_m2, raw.covariance_m2);

        // a UL that is not a number is not taken
        c.set_latency(TrackKey::Address(7), f64::NAN, 0.01);
        assert_eq!(c.latencies(), fleet.len());
    }

    /// An ADS-B report of the test feeds: `address` at plane position `p`, time `t`.
    fn feed_adsb(t: f64, address: u32, p: [f64; 2]) -> Report {
        Report {
            t_s: t,
            sensor: DataSourceId { sac: 20, sic: 101 },
            address: Some(address),
            mode_3a: None,
            callsign: None,
            position: PlanePoint {
                x_m: p[0],
                y_m: p[1],
            },
            height_m: 10_000.0,
            obs: Observation::Adsb(AdsbObs {
                nacp: Some(9),
                position_lsb_deg: 180.0 / f64::from(1u32 << 30),
                lat_rad: 45.4f64.to_radians(),
                ground_speed_mps: None,
                track_rad: None,
            }),
        }
    }

    /// A plot of the test feeds' radar at the plane's origin: range and azimuth measured.
    fn feed_plot(t: f64, address: u32, rho: f64, th: f64) -> Report {
        use crate::report::RadarObs;
        let (st, ct) = th.sin_cos();
        Report {
            t_s: t,
            sensor: DataSourceId { sac: 20, sic: 1 },
            address: Some(address),
            mode_3a: None,
            callsign: None,
            position: PlanePoint {
                x_m: rho * st,
                y_m: rho * ct,
            },
            height_m: 10_000.0,
            obs: Observation::Radar(RadarObs {
                range_m: rho,
                azimuth_rad: th,
                d_range: [st, ct],
                d_azimuth: [rho * ct, -rho * st],
                d_height: [0.0, 0.0],
                ground_vector: None,
                track_rate_rad_s: None,
            }),
        }
    }

    /// A straight eastbound aircraft 100 km north of a radar at the plane's origin, UL
    /// 0.3 s; the radar's azimuth is 0.05° off and its clock 0.1 s ahead. Returns the
    /// reports in order of time of measurement (ADS-B at 1 Hz without noise, velocity from
    /// successive reports; a plot every 5 s with range and azimuth noise).
    fn provisional_feed(seconds: u32) -> Vec<Report> {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let truth = |t: f64| [-20_000.0 + 200.0 * (t - 30_000.0), 100_000.0];
        let mut out = Vec::new();
        for k in 0..seconds {
            let t = 30_000.0 + f64::from(k);
            let p = truth(t - 0.3);
            out.push(feed_adsb(t, 0xABCDEF, p));
            if k % 5 == 2 {
                let tm = t + 0.4;
                let p = truth(tm);
                let rho = p[0].hypot(p[1]) + 30.0 * crate::sim::noise::gaussian(&mut rng);
                let th = p[0].atan2(p[1])
                    + 0.05f64.to_radians()
                    + 0.02f64.to_radians() * crate::sim::noise::gaussian(&mut rng);
                out.push(feed_plot(tm + 0.1, 0xABCDEF, rho, th));
            }
        }
        out
    }

    /// The radar's biases: azimuth and clock offset as given, the clock offset's σ as
    /// given, the other terms zero and all but known.
    fn provisional_bias(azimuth_deg: f64, time_offset_s: f64, time_sigma_s: f64) -> SensorBias {
        SensorBias {
            sensor: DataSourceId { sac: 20, sic: 1 },
            estimate: [0.0, 0.0, azimuth_deg.to_radians(), 0.0, 0.0, time_offset_s],
            sigma: [1.0, 1e-6, 1e-6, 1e-6, 1e-6, time_sigma_s],
            trajectories: 10,
        }
    }

    /// Corrections with the radar's biases ([`provisional_bias`]) and noise, and a fleet of
    /// five aircraft (mean UL 0, predictive σ 0.2 s).
    fn provisional_corrections(
        azimuth_deg: f64,
        time_offset_s: f64,
        time_sigma_s: f64,
    ) -> Corrections {
        let plane = SystemPlane::new(Geodetic::from_degrees(44.5, 5.0, 0.0));
        let mut c = Corrections::new(Some(plane));
        let b = provisional_bias(azimuth_deg, time_offset_s, time_sigma_s);
        let noise = RadarNoise {
            sigma_range_m: 30.0,
            sigma_azimuth_rad: 0.02f64.to_radians(),
            sigma_height_m: 7.62,
            samples: 1000,
        };
        c.set_biases(
            1,
            BiasSet::diagonal(vec![b]),
            [(DataSourceId { sac: 20, sic: 1 }, noise)].into(),
        );
        let s = 0.2 / 1.2f64.sqrt();
        for (i, ul) in [-2.0 * s, -s, 0.0, s, 2.0 * s].into_iter().enumerate() {
            c.set_latency(TrackKey::Address(i as u32), ul / 2.5f64.sqrt(), 0.01);
        }
        c
    }

    #[test]
    fn a_provisional_ul_is_learned_from_the_plots_at_the_current_biases() {
        let feed = provisional_feed(600);
        let mut c = provisional_corrections(0.05, 0.1, 0.005);
        let (fleet, fleet_sigma) = c.fleet_latency().expect("five aircraft");
        assert!(fleet.abs() < 1e-12 && (fleet_sigma - 0.2).abs() < 1e-9);
        let mut last = None;
        for r in &feed {
            last = Some(c.correct(r)).filter(|_| !r.is_radar()).or(last);
        }
        let (ul, sigma, plots) = c.provisional_latency(0xABCDEF).expect("learned");
        // 120 plots, each σ ≈ 35 m / 200 m/s along track; the fleet prior weighs little
        assert!(plots >= 115, "{plots} plots");
        assert!(sigma < 0.025, "σ {sigma}");
        assert!((ul - 0.3).abs() < 3.0 * sigma, "UL {ul} ± {sigma}");
        let last = last.expect("an ADS-B report");
        assert_eq!(last.ul, UlSource::Provisional);
        assert!(!last.corrected, "no UL of its own yet");
        assert_eq!(last.latency, Some((ul, sigma)));

        // arrival order does not matter: every plot after the ADS-B report that follows it
        let mut late = provisional_corrections(0.05, 0.1, 0.005);
        let mut held: Vec<&Report> = Vec::new();
        for r in &feed {
            if r.is_radar() {
                held.push(r);
                continue;
            }
            late.correct(r);
            for p in held.drain(..) {
                late.correct(p);
            }
        }
        let (ul2, sigma2, plots2) = late.provisional_latency(0xABCDEF).unwrap();
        assert_eq!(plots2, plots);
        assert!((ul2 - ul).abs() < 1e-9 && (sigma2 - sigma).abs() < 1e-12);

        // new biases: the estimate is retaken at them — the same as if the plots had been
        // corrected with them from the start
        let mut again = provisional_corrections(0.06, 0.15, 0.005);
        for r in &feed {
            again.correct(r);
        }
        let (ul3, sigma3, _) = again.provisional_latency(0xABCDEF).unwrap();
        let noise = c.noise.clone();
        c.set_biases(
            2,
            BiasSet::diagonal(vec![provisional_bias(0.06, 0.15, 0.005)]),
            noise,
        );
        let (ul4, sigma4, _) = c.provisional_latency(0xABCDEF).unwrap();
        assert!((ul4 - ul3).abs() < 1e-6, "{ul4} vs {ul3}");
        assert!((sigma4 - sigma3).abs() < 1e-12);
        // 0.01° more azimuth moves the plots 17 m east at 100 km: 87 ms of UL less; 50 ms
        // more clock offset: 50 ms of UL more
        assert!((ul4 - ul + 0.087 - 0.05).abs() < 0.005, "{ul} → {ul4}");

        // the biases' uncertainty is not averaged away: a 50 ms σ of the clock offset
        // holds the provisional σ above it (with the fleet prior of 0.2 s)
        let mut unsure = provisional_corrections(0.05, 0.1, 0.05);
        for r in &feed {
            unsure.correct(r);
        }
        let (_, s5, _) = unsure.provisional_latency(0xABCDEF).unwrap();
        let expect = ((0.05f64.powi(2) + sigma.powi(2) - 0.005f64.powi(2)).recip()
            + 0.2f64.powi(-2))
        .sqrt()
        .recip();
        assert!((s5 - expect).abs() < 0.003, "σ {s5}, about {expect}");

        // its own UL, once known, is applied while it is the more precise
        c.set_latency(TrackKey::Address(0xABCDEF), 0.29, 0.5 * sigma4);
        let own = c.correct(feed.iter().rev().find(|r| !r.is_radar()).unwrap());
        assert_eq!((own.ul, own.corrected), (UlSource::Own, true));
        c.set_latency(TrackKey::Address(0xABCDEF), 0.29, 2.0 * sigma4);
        let prov = c.correct(feed.iter().rev().find(|r| !r.is_radar()).unwrap());
        assert_eq!((prov.ul, prov.corrected), (UlSource::Provisional, true));

        // off: the fleet's UL
        c.set_provisional(false);
        c.set_latency(TrackKey::Address(0xABCDEF), 0.29, 2.0 * sigma4);
        let mut fresh = provisional_corrections(0.05, 0.1, 0.005);
        fresh.set_provisional(false);
        let mut last = None;
        for r in &feed {
            last = Some(fresh.correct(r)).filter(|_| !r.is_radar()).or(last);
        }
        assert!(fresh.provisional_latency(0xABCDEF).is_none());
        assert_eq!(last.unwrap().ul, UlSource::Fleet);
    }

    /// Six aircraft around a radar at the plane's origin, each flying straight in its own
    /// direction with UL 0.3 s (ADS-B at 1 Hz, no noise); the radar's plots every 4 s with
    /// its biases and the default noise. Returns the reports in time order and the truth.
    #[allow(clippy::type_complexity)]
    fn early_feed(seconds: u32, bias: [f64; 5]) -> (Vec<Report>, Vec<(f64, [f64; 2])>) {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = &DEFAULT_RADAR_NOISE;
        let mut out = Vec::new();
        let mut truth_at_plot = Vec::new();
        let aircraft: Vec<([f64; 2], [f64; 2])> = (0..6u32)
            .map(|i| {
                let bearing = f64::from(i) * 60f64.to_radians();
                let range = 60_000.0 + 18_000.0 * f64::from(i);
                let heading = bearing + [90f64, 20.0, 135.0][i as usize % 3].to_radians();
                (
                    [range * bearing.sin(), range * bearing.cos()],
                    [220.0 * heading.sin(), 220.0 * heading.cos()],
                )
            })
            .collect();
        for k in 0..seconds {
            let t = 30_000.0 + f64::from(k);
            for (i, (p0, v)) in aircraft.iter().enumerate() {
                let at = |t: f64| {
                    let dt = t - 30_000.0;
                    [p0[0] + v[0] * dt, p0[1] + v[1] * dt]
                };
                let p = at(t - 0.3);
                out.push(feed_adsb(t, 0x100 + i as u32, p));
                if (k + i as u32).is_multiple_of(4) {
                    let tm = t + 0.5;
                    let p = at(tm);
                    let rho0 = p[0].hypot(p[1]);
                    let th0 = p[0].atan2(p[1]);
                    let rho = rho0
                        + bias[0]
                        + bias[1] * rho0
                        + n.sigma_range_m * crate::sim::noise::gaussian(&mut rng);
                    let th = th0
                        + bias[2]
                        + bias[3] * th0.sin()
                        + bias[4] * th0.cos()
                        + n.sigma_azimuth_rad * crate::sim::noise::gaussian(&mut rng);
                    out.push(feed_plot(tm, 0x100 + i as u32, rho, th));
                    truth_at_plot.push((tm, p));
                }
            }
        }
        (out, truth_at_plot)
    }

    /// Asserts that term `k` of `b` is within 3.5 σ of `truth[k]`.
    fn assert_term_near(b: &SensorBias, truth: &[f64; 5], k: usize) {
        assert!(
            (b.estimate[k] - truth[k]).abs() < 3.5 * b.sigma[k],
            "term {k}: {} ± {} vs {}",
            b.estimate[k],
            b.sigma[k],
            truth[k]
        );
    }

    #[test]
    fn a_radar_without_biases_gets_early_ones_from_its_plots_against_adsb() {
        let radar = DataSourceId { sac: 20, sic: 1 };
        let truth = [
            80.0,
            6e-5,
            0.05f64.to_radians(),
            0.02f64.to_radians(),
            -0.015f64.to_radians(),
        ];
        let (feed, at) = early_feed(600, truth);
        let plane = SystemPlane::new(Geodetic::from_degrees(44.5, 5.0, 0.0));
        let mut c = Corrections::new(Some(plane));
        let mut plots = Vec::new();
        for r in &feed {
            let k = c.correct(r);
            if r.is_radar() {
                plots.push((k, c.raw(r)));
            }
        }
        // the first plots pass through: no estimate yet
        assert!(!plots[0].0.corrected && plots[0].0.bias_version == 0);
        let (b, cov) = c.early_biases(radar).expect("early biases");
        assert_eq!(b.estimate[5], 0.0, "no time offset across track");
        for k in 0..5 {
            assert_term_near(&b, &truth, k);
            assert!((cov[k][k].sqrt() - b.sigma[k]).abs() < 1e-12 * b.sigma[k]);
        }
        // what the prior leaves aside, 900 plots of six aircraft pin the range bias and
        // the azimuth: its σ well inside the wide prior's
        assert!(b.sigma[0] < 25.0, "range bias σ {} m", b.sigma[0]);
        assert!(
            b.sigma[2].to_degrees() < 0.03,
            "azimuth σ {}°",
            b.sigma[2].to_degrees()
        );

        // the later plots come corrected by them (version 0), with their uncertainty added,
        // and the correction is near what the true biases would take off (the noise aside)
        let exact = SensorBias {
            sensor: radar,
            estimate: [truth[0], truth[1], truth[2], truth[3], truth[4], 0.0],
            sigma: [0.0; 6],
            trajectories: 6,
        };
        let (mut raw2, mut cor2, mut n) = (0.0, 0.0, 0.0);
        for ((k, r), (t, _)) in plots.iter().zip(&at).skip(plots.len() / 2) {
            assert!(k.corrected && k.bias_version == 0 && k.latency.is_none());
            assert!((k.report.t_s - t).abs() < 1e-9, "the time is not moved");
            let trace = |c: &[[f64; 2]; 2]| c[0][0] + c[1][1];
            assert!(trace(&k.covariance_m2) > trace(&r.covariance_m2));
            let p = correct_plot_with(&r.report, &exact).position;
            let d =
                |q: &Report| (q.position.x_m - p.x_m).powi(2) + (q.position.y_m - p.y_m).powi(2);
            raw2 += d(&r.report);
            cor2 += d(&k.report);
            n += 1.0;
        }
        let (raw, cor) = ((raw2 / n).sqrt(), (cor2 / n).sqrt());
        assert!(
            raw > 100.0 && cor < 0.25 * raw,
            "bias left: {raw:.1} m raw, {cor:.1} m corrected"
        );

        // a radar-only plot of the same radar is corrected by them too
        let mut lone = *feed.iter().rev().find(|r| r.is_radar()).unwrap();
        lone.address = None;
        assert!(c.correct(&lone).corrected);

        // the radar's first SensorBias replaces them
        let sb = SensorBias {
            sensor: radar,
            estimate: [truth[0], truth[1], truth[2], truth[3], truth[4], 0.1],
            sigma: [5.0, 1e-6, 1e-5, 1e-5, 1e-5, 0.01],
            trajectories: 10,
        };
        c.set_biases(1, BiasSet::diagonal(vec![sb]), BTreeMap::new());
        assert!(c.early_biases(radar).is_none());
        let k = c.correct(&lone);
        assert!(k.corrected && k.bias_version == 1 && k.bias[5] == 0.1);

        // a radar biased beyond the gross limit (about 520 m at 100 km) still gets them
        let big = [400.0, 8e-5, 0.3f64.to_radians(), 0.02f64.to_radians(), 0.0];
        let (feed_big, _) = early_feed(600, big);
        let mut c = Corrections::new(Some(plane));
        for r in &feed_big {
            c.correct(r);
        }
        let (b, _) = c
            .early_biases(radar)
            .expect("early biases of a badly biased radar");
        for k in [0, 2] {
            assert_term_near(&b, &big, k);
        }

        // off: the plots pass through until then
        let mut off = Corrections::new(Some(plane));
        off.set_early_biases(false);
        for r in &feed {
            let k = off.correct(r);
            assert!(!r.is_radar() || !k.corrected);
        }
        assert!(off.early_biases(radar).is_none());
    }
}
