//! Radar bias estimation: the bias-augmented multi-sensor Kalman filter per trajectory
//! (thesis 3.26–3.45, written as one plain augmented filter) and the sensor bias as the
//! combination over trajectories (3.46).
//!
//! The radar bias model (3.5): a plot computed from the measured range, azimuth and Mode C
//! height sits at z = p(t) + H_b·b + noise, with six terms per radar
//! b = (range bias \[m\], range gain, azimuth bias, eccentricity a₁ (× sin θ), a₂ (× cos θ)
//! \[rad\], time-stamp offset \[s\]) and the columns of H_b the derivatives of the plane
//! position: ∂p/∂ρ, ρ·∂p/∂ρ, ∂p/∂θ, sin θ·∂p/∂θ, cos θ·∂p/∂θ and −v (the reported time is
//! the true one plus the offset, so the plot shows where the aircraft was δ earlier). ∂p/∂ρ
//! and ∂p/∂θ come from the exact radar-to-plane conversion, so earth curvature and the
//! plane's convergence are in them (the thesis' R_incl/R_proj form is their flat-earth
//! approximation). Inside the filter the terms are scaled (gain in ppm, angles in mrad,
//! time in ms) for conditioning; everything outside is SI.
//!
//! Time is relative: shifting every sensor's clock by the same amount changes nothing in
//! the data, so only differences of radar time offsets are observable. Offsets are reported
//! under the convention that the radars' offsets have zero mean; compare truth in the same
//! frame (truth offset minus the mean truth offset over the radars).
//!
//! Sensor bias: the thesis' per-term inverse-variance weighted mean,
//! b = Σ(bᵢ/Pᵢ)/Σ(1/Pᵢ), σ² = 1/Σ(1/Pᵢ) ([`Combine::Thesis`]), and, beyond the thesis, the
//! information-form fusion of the full per-trajectory covariances with each trajectory's
//! prior taken out ([`Combine::Information`]), which does not shrink weakly observed terms
//! toward the prior.
//!
//! Beyond the thesis as well, the same filter can take ADS-B reports as a reference (two
//! bias terms per ADS-B sensor and trajectory), which makes the absolute radar biases
//! observable; [`BiasParams::use_adsb`].

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};

use super::adsb::LatencyModel;
use super::cv;
use super::kalman::{AugmentedKf, Row2, Update};
use super::noise::RadarNoise;
use crate::associate::{Segment, TrackKey};
use crate::report::Observation;
use survfuse_asterix::item::DataSourceId;

use super::information::RadarInformation;
pub use super::information::{BiasSet, SensorBias};
pub use super::terms::{BiasTerm, RADAR_SCALE, RADAR_TERMS, TIME_TERM};

/// Parameters of the bias filter.
#[derive(Debug, Clone, PartialEq)]
pub struct BiasParams {
    /// Acceleration σ of the trajectory model, m/s².
    pub sigma_accel_mps2: f64,
    /// Prior σ of the six radar terms, SI.
    pub prior_sigma: [f64; 6],
    /// Prior σ of an ADS-B bias term, m.
    pub adsb_prior_sigma_m: f64,
    /// Innovation gate (normalised innovation squared, 2 dof).
    pub gate_chi2: f64,
    /// Also use ADS-B reports, with a bias block per ADS-B sensor.
    pub use_adsb: bool,
    /// The ADS-B bias block: an x, y offset (the thesis' two terms, H_b = I₂) or a latency.
    pub adsb_bias: AdsbBias,
    /// The ADS-B model for the referenced variant (its P_q + P_nav).
    pub adsb_model: LatencyModel,
}

impl Default for BiasParams {
    fn default() -> Self {
        BiasParams {
            sigma_accel_mps2: 0.02,
            prior_sigma: [200.0, 3e-4, 5e-3, 2e-3, 2e-3, 0.3],
            adsb_prior_sigma_m: 300.0,
            gate_chi2: 25.0,
            use_adsb: false,
            adsb_bias: AdsbBias::Offset,
            adsb_model: LatencyModel::default(),
        }
    }
}

/// How the ADS-B bias of the referenced variant is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdsbBias {
    /// Two terms, an x and a y offset (H_b = I₂).
    #[default]
    Offset,
    /// One term, the uncompensated latency (H_b = −v): the reported position lies v·UL
    /// behind, so the cross-track position is an absolute reference.
    Latency,
}

impl AdsbBias {
    /// Terms per ADS-B sensor.
    pub fn terms(&self) -> usize {
        match self {
            AdsbBias::Offset => 2,
            AdsbBias::Latency => 1,
        }
    }
}

/// The bias estimate of one trajectory (one straight section).
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryBias {
    /// The target.
    pub key: TrackKey,
    /// Section index in its track.
    pub segment: u32,
    /// Start, s.
    pub t_start_s: f64,
    /// End, s.
    pub t_end_s: f64,
    /// Radars, in the order of their blocks (6 terms each).
    pub radars: Vec<DataSourceId>,
    /// ADS-B sensors with a bias block (see [`AdsbBias`]), after the radars.
    pub adsb: Vec<DataSourceId>,
    /// Estimates, SI.
    pub estimate: Vec<f64>,
    /// Covariance of the estimates, SI, row-major.
    pub covariance: Vec<f64>,
    /// Prior σ of each term, SI.
    pub prior_sigma: Vec<f64>,
    /// Mean velocity of the section (x, y), m/s.
    pub velocity_mps: [f64; 2],
    /// Reports used.
    pub used: usize,
    /// Reports rejected by the gate.
    pub gated: usize,
}

impl TrajectoryBias {
    /// Number of terms.
    pub fn len(&self) -> usize {
        self.estimate.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.estimate.is_empty()
    }

    /// σ of term `i`.
    pub fn sigma(&self, i: usize) -> f64 {
        self.covariance[i * self.len() + i].max(0.0).sqrt()
    }

    /// Index of radar `id`'s term `term`.
    pub fn radar_index(&self, id: DataSourceId, term: usize) -> Option<usize> {
        self.radars
            .iter()
            .position(|r| *r == id)
            .map(|b| b * 6 + term)
    }
}

/// Mean velocity of a section from the 4-state CV filter on its radar plots.
pub fn section_velocity(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
) -> Option<[f64; 2]> {
    let ms: Vec<cv::Measurement> = seg
        .reports
        .iter()
        .filter_map(|r| match &r.obs {
            Observation::Radar(o) => noise.get(&r.sensor).map(|n| {
                let c = n.plane_covariance(o);
                cv::Measurement {
                    t_s: r.t_s,
                    z: nalgebra::Vector2::new(r.position.x_m, r.position.y_m),
                    r: nalgebra::Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1]),
                }
            }),
            Observation::Adsb(_) => None,
        })
        .collect();
    if ms.len() < 4 {
        return None;
    }
    let [vx, vy] = cv::mean_smoothed_velocity(&ms, 0.05);
    (vx.is_finite() && vy.is_finite()).then_some([vx, vy])
}

/// Screens gross outliers before the filter: for each radar in turn, a straight line is
/// fitted to its plots of the section (its biases are constant there, so they do not bend
/// the line), and plots whose Mahalanobis distance to it exceeds `gate_chi2` are marked;
/// three passes. Returns, per report, whether to keep it.
pub fn screen_outliers(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    gate_chi2: f64,
) -> Vec<bool> {
    let mut keep = vec![true; seg.reports.len()];
    let mut by_radar: BTreeMap<DataSourceId, Vec<usize>> = BTreeMap::new();
    for (i, r) in seg.reports.iter().enumerate() {
        if r.is_radar() {
            by_radar.entry(r.sensor).or_default().push(i);
        }
    }
    for (id, idx) in by_radar {
        let Some(nz) = noise.get(&id) else { continue };
        let covs: Vec<[[f64; 2]; 2]> = idx
            .iter()
            .map(|&i| match &seg.reports[i].obs {
                Observation::Radar(o) => nz.plane_covariance(o),
                Observation::Adsb(_) => [[1.0, 0.0], [0.0, 1.0]],
            })
            .collect();
        for _pass in 0..3 {
            // weighted LS line per axis, weights 1/trace(R)
            let (mut sw, mut st, mut sx, mut sy) = (0.0, 0.0, 0.0, 0.0);
            for (k, &i) in idx.iter().enumerate() {
                if !keep[i] {
                    continue;
                }
                let w = 1.0 / (covs[k][0][0] + covs[k][1][1]);
                let r = &seg.reports[i];
                sw += w;
                st += w * r.t_s;
                sx += w * r.position.x_m;
                sy += w * r.position.y_m;
            }
            if sw == 0.0 {
                break;
            }
            let (tm, xm, ym) = (st / sw, sx / sw, sy / sw);
            let (mut stt, mut stx, mut sty) = (0.0, 0.0, 0.0);
            for (k, &i) in idx.iter().enumerate() {
                if !keep[i] {
                    continue;
                }
                let w = 1.0 / (covs[k][0][0] + covs[k][1][1]);
                let r = &seg.reports[i];
                let dt = r.t_s - tm;
                stt += w * dt * dt;
                stx += w * dt * (r.position.x_m - xm);
                sty += w * dt * (r.position.y_m - ym);
            }
            if stt <= 0.0 {
                break;
            }
            let (vx, vy) = (stx / stt, sty / stt);
            let mut changed = false;
            for (k, &i) in idx.iter().enumerate() {
                let r = &seg.reports[i];
                let dt = r.t_s - tm;
                let (ex, ey) = (
                    r.position.x_m - (xm + vx * dt),
                    r.position.y_m - (ym + vy * dt),
                );
                let c = covs[k];
                let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
                if det <= 0.0 {
                    continue;
                }
                let d2 = (ex * (c[1][1] * ex - c[0][1] * ey) + ey * (-c[1][0] * ex + c[0][0] * ey))
                    / det;
                let ok = d2 <= gate_chi2;
                if ok != keep[i] {
                    keep[i] = ok;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    keep
}

/// The radars of `seg` that have a noise model, in the segment's order; `None` if none has.
pub(crate) fn radars_with_noise(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
) -> Option<Vec<DataSourceId>> {
    let radars: Vec<DataSourceId> = seg
        .radars
        .iter()
        .copied()
        .filter(|r| noise.contains_key(r))
        .collect();
    (!radars.is_empty()).then_some(radars)
}

/// Runs the augmented filter over one section.
pub fn estimate_trajectory(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &BiasParams,
) -> Option<TrajectoryBias> {
    let radars = radars_with_noise(seg, noise)?;
    let adsb: Vec<DataSourceId> = if p.use_adsb {
        let mut v: Vec<DataSourceId> = seg
            .reports
            .iter()
            .filter(|r| !r.is_radar())
            .map(|r| r.sensor)
            .collect();
        v.sort();
        v.dedup();
        v
    } else {
        Vec::new()
    };
    let v = section_velocity(seg, noise)?;
    let na = p.adsb_bias.terms();
    let nb = radars.len() * 6 + adsb.len() * na;
    let n = 4 + nb;
    let first = seg
        .reports
        .iter()
        .find(|r| r.is_radar() && radars.contains(&r.sensor))?;
    let mut x0 = vec![0.0; n];
    x0[0] = first.position.x_m;
    x0[1] = first.position.y_m;
    x0[2] = v[0];
    x0[3] = v[1];
    let mut var0 = vec![0.0; n];
    var0[0] = 1000.0f64.powi(2);
    var0[1] = 1000.0f64.powi(2);
    var0[2] = 5.0f64.powi(2);
    var0[3] = 5.0f64.powi(2);
    let mut prior_sigma = Vec::with_capacity(nb);
    for b in 0..radars.len() {
        for k in 0..6 {
            let s = p.prior_sigma[k] / RADAR_SCALE[k];
            var0[4 + b * 6 + k] = s * s;
            prior_sigma.push(p.prior_sigma[k]);
        }
    }
    for a in 0..adsb.len() {
        for k in 0..na {
            let s = match p.adsb_bias {
                AdsbBias::Offset => p.adsb_prior_sigma_m,
                AdsbBias::Latency => 1.0,
            };
            var0[4 + radars.len() * 6 + a * na + k] = s * s;
            prior_sigma.push(s);
        }
    }
    let mut kf = AugmentedKf::new(x0, &var0);
    let mut t_prev = first.t_s;
    let (mut used, mut gated) = (0usize, 0usize);
    let mut rows = Row2 {
        h: [Vec::with_capacity(8), Vec::with_capacity(8)],
    };
    for r in &seg.reports {
        let (r_cov, ok) = match &r.obs {
            Observation::Radar(o) => {
                let Some(b) = radars.iter().position(|id| *id == r.sensor) else {
                    continue;
                };
                let Some(nz) = noise.get(&r.sensor) else {
                    continue;
                };
                let off = 4 + b * 6;
                let (s, c) = o.azimuth_rad.sin_cos();
                for k in 0..2 {
                    let row = &mut rows.h[k];
                    row.clear();
                    row.push((k, 1.0));
                    row.push((off, o.d_range[k] * RADAR_SCALE[0]));
                    row.push((off + 1, o.d_range[k] * o.range_m * RADAR_SCALE[1]));
                    row.push((off + 2, o.d_azimuth[k] * RADAR_SCALE[2]));
                    row.push((off + 3, o.d_azimuth[k] * s * RADAR_SCALE[3]));
                    row.push((off + 4, o.d_azimuth[k] * c * RADAR_SCALE[4]));
                    row.push((off + 5, -v[k] * RADAR_SCALE[5]));
                }
                (nz.plane_covariance(o), true)
            }
            Observation::Adsb(o) => {
                let Some(a) = adsb.iter().position(|id| *id == r.sensor) else {
                    continue;
                };
                let off = 4 + radars.len() * 6 + a * na;
                for k in 0..2 {
                    let row = &mut rows.h[k];
                    row.clear();
                    row.push((k, 1.0));
                    match p.adsb_bias {
                        AdsbBias::Offset => row.push((off + k, 1.0)),
                        AdsbBias::Latency => row.push((off, -v[k])),
                    }
                }
                (p.adsb_model.without_along_track(o), true)
            }
        };
        if !ok {
            continue;
        }
        kf.predict(r.t_s - t_prev, p.sigma_accel_mps2);
        t_prev = t_prev.max(r.t_s);
        match kf.update([r.position.x_m, r.position.y_m], &rows, r_cov, p.gate_chi2) {
            Update::Used(_) => used += 1,
            Update::Gated(_) | Update::Singular => gated += 1,
        }
    }
    let scale: Vec<f64> = (0..nb)
        .map(|i| {
            if i < radars.len() * 6 {
                RADAR_SCALE[i % 6]
            } else {
                1.0
            }
        })
        .collect();
    let estimate: Vec<f64> = (0..nb).map(|i| kf.x[4 + i] * scale[i]).collect();
    let mut covariance = vec![0.0; nb * nb];
    for i in 0..nb {
        for j in 0..nb {
            covariance[i * nb + j] = kf.cov(4 + i, 4 + j) * scale[i] * scale[j];
        }
    }
    if estimate.iter().chain(&covariance).any(|v| !v.is_finite()) {
        return None;
    }
    Some(TrajectoryBias {
        key: seg.key,
        segment: seg.index,
        t_start_s: seg.t_start_s,
        t_end_s: seg.t_end_s,
        radars,
        adsb,
        estimate,
        covariance,
        prior_sigma,
        velocity_mps: v,
        used,
        gated,
    })
}

/// How the sections become sensor biases (and, through the ADS-B stage, ULs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Combine {
    /// The filter per section, combined by the thesis' per-term inverse-variance weighted
    /// mean (3.46, corrected).
    Thesis,
    /// The filter per section, combined by the information-form fusion of the full
    /// covariances, priors removed.
    #[default]
    Information,
    /// No filter: the joint estimate of every radar term and every UL
    /// ([`super::joint`]). A [`BiasAccumulator`] given trajectory estimates under this
    /// method fuses them as [`Combine::Information`] does.
    Joint,
}

impl Combine {
    /// The three, the default first.
    pub const ALL: [Combine; 3] = [Combine::Information, Combine::Thesis, Combine::Joint];

    /// Its name in parameters, messages and results.
    pub fn name(self) -> &'static str {
        match self {
            Combine::Thesis => "thesis",
            Combine::Information => "information",
            Combine::Joint => "joint",
        }
    }
}

display_by_name!(Combine);

impl std::str::FromStr for Combine {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            // what SensorBias messages said for the thesis' mean before this name
            "thesis_weighted_mean" => Ok(Combine::Thesis),
            _ => Combine::ALL
                .into_iter()
                .find(|c| c.name() == s)
                .ok_or_else(|| format!("unknown method '{s}' (information, thesis or joint)")),
        }
    }
}

/// Re-expresses the time offsets of `tb` with zero mean over its radars (estimate and
/// covariance); returns estimate and covariance of the radar terms only.
fn radar_part_zero_mean_time(tb: &TrajectoryBias) -> (Vec<f64>, DMatrix<f64>) {
    let nr = tb.radars.len();
    let m = nr * 6;
    let n = tb.len();
    let full = DMatrix::from_row_slice(n, n, &tb.covariance);
    let mut t = DMatrix::<f64>::identity(m, n);
    for a in 0..nr {
        for b in 0..nr {
            t[(a * 6 + TIME_TERM, b * 6 + TIME_TERM)] -= 1.0 / nr as f64;
        }
    }
    let x = &t * DVector::from_column_slice(&tb.estimate);
    let c = &t * full * t.transpose();
    (x.iter().copied().collect(), c)
}

/// Sensor biases accumulated trajectory by trajectory (3.46 and its information form): each
/// [`BiasAccumulator::add`] costs O(m²) for the m = 6 × radars terms, whatever the number of
/// trajectories so far, and [`BiasAccumulator::solve`] gives the combination of every
/// trajectory added.
#[derive(Debug, Clone, PartialEq)]
pub struct BiasAccumulator {
    method: Combine,
    trajectories: usize,
    /// The radars' information form (the radars in the order first seen).
    info: RadarInformation,
    prior_set: Vec<bool>,
    // the thesis' per-term weighted mean
    num: Vec<f64>,
    den: Vec<f64>,
}

impl BiasAccumulator {
    /// An empty accumulator combining by `method`.
    pub fn new(method: Combine) -> Self {
        BiasAccumulator {
            method,
            trajectories: 0,
            info: RadarInformation::default(),
            prior_set: Vec::new(),
            num: Vec::new(),
            den: Vec::new(),
        }
    }

    /// The combination method.
    pub fn method(&self) -> Combine {
        self.method
    }

    /// Trajectories added.
    pub fn trajectories(&self) -> usize {
        self.trajectories
    }

    fn index(&mut self, id: DataSourceId) -> usize {
        let g = self.info.index(id);
        let m = self.info.terms();
        self.prior_set.resize(m, false);
        self.num.resize(m, 0.0);
        self.den.resize(m, 0.0);
        g
    }

    /// Adds one trajectory's estimate.
    pub fn add(&mut self, t: &TrajectoryBias) {
        let nr = t.radars.len();
        let k = nr * 6;
        if k == 0 || t.estimate.len() < k || t.covariance.len() != t.len() * t.len() {
            return;
        }
        let map: Vec<usize> = t.radars.iter().map(|id| self.index(*id)).collect();
        self.info.count(&map);
        self.trajectories += 1;
        match self.method {
            Combine::Thesis => {
                let (x, c) = radar_part_zero_mean_time(t);
                for (b, g) in map.iter().enumerate() {
                    for k in 0..6 {
                        let var = c[(b * 6 + k, b * 6 + k)];
                        if var > 0.0 && var.is_finite() {
                            self.num[g * 6 + k] += x[b * 6 + k] / var;
                            self.den[g * 6 + k] += 1.0 / var;
                        }
                    }
                }
            }
            Combine::Information | Combine::Joint => {
                let n = t.len();
                let full = DMatrix::from_row_slice(n, n, &t.covariance);
                let c = full.view((0, 0), (k, k)).into_owned();
                let Some(ci) = c.try_inverse() else {
                    return;
                };
                let x = DVector::from_column_slice(&t.estimate[..k]);
                let mut ti = ci.clone();
                for i in 0..k {
                    ti[(i, i)] -= 1.0 / t.prior_sigma[i].powi(2);
                }
                let yi = &ci * x;
                let gi = |i: usize| map[i / 6] * 6 + i % 6;
                for i in 0..k {
                    let a = gi(i);
                    self.info.rhs[a] += yi[i];
                    // one prior for the whole, as a single trajectory would have
                    if !self.prior_set[a] {
                        self.info.info[(a, a)] += 1.0 / t.prior_sigma[i].powi(2);
                        self.prior_set[a] = true;
                    }
                    for j in 0..k {
                        self.info.info[(a, gi(j))] += ti[(i, j)];
                    }
                }
            }
        }
    }

    /// The sensor biases of every radar seen, sorted by radar (time offsets with zero mean
    /// over all of them).
    pub fn solve(&self) -> Vec<SensorBias> {
        self.solve_set().biases
    }

    /// The sensor biases with their joint covariance (the thesis' per-term mean has none:
    /// its covariance is diagonal), time offsets with zero mean over all radars.
    pub fn solve_set(&self) -> BiasSet {
        let m = self.info.terms();
        match self.method {
            Combine::Thesis => {
                let (est, sig): (Vec<f64>, Vec<f64>) = (0..m)
                    .map(|i| {
                        if self.den[i] > 0.0 {
                            (self.num[i] / self.den[i], (1.0 / self.den[i]).sqrt())
                        } else {
                            (0.0, f64::INFINITY)
                        }
                    })
                    .unzip();
                BiasSet::diagonal(self.info.biases(&est, &sig, &[1.0; 6], true))
            }
            Combine::Information | Combine::Joint => {
                // the common time offset is unobservable: constrain Σ δ = 0
                match self.info.gauged(1e6).try_inverse() {
                    Some(cov) => {
                        let x = &cov * &self.info.rhs;
                        self.info.bias_set(&x, &cov, &[1.0; 6], true)
                    }
                    None => BiasSet::diagonal(self.info.biases(
                        &vec![0.0; m],
                        &vec![f64::INFINITY; m],
                        &[1.0; 6],
                        true,
                    )),
                }
            }
        }
    }
}

/// Combines trajectory biases into sensor biases (a [`BiasAccumulator`] fed with all of
/// them; time offsets end with zero mean over all radars).
pub fn combine(trajectories: &[TrajectoryBias], method: Combine) -> Vec<SensorBias> {
    let mut acc = BiasAccumulator::new(method);
    for t in trajectories {
        acc.add(t);
    }
    acc.solve()
}
