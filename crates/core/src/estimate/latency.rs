//! ADS-B uncompensated latency (UL) per aircraft (thesis 3.4.2.3; step 10 of the book's
//! method page, `docs/src/method.md`).
//!
//! The aircraft's radar plots and ADS-B reports of a straight section are fused in the
//! augmented filter [x y vx vy | bx by]: radar plots corrected with their radar's biases,
//! with H = [H_pos 0] and R = P_transf (3.69–3.72), ADS-B reports with H = [H_pos I₂] and the
//! new model's R. The final ADS-B bias is rotated to along/cross track with the section's
//! track angle, and UL = −bias_LT/|v| (UL > 0: the reported position is older than its time
//! stamp, so it lies behind the aircraft), σ_UL = σ_LT/|v|. Long sections are split into
//! pieces and the pieces combined by the inverse-variance weighted mean.
//!
//! Beyond the thesis, for a streaming chain: the radar correction is the linear bias model
//! of [`super::bias`] (z − H_b·b, the time offset entering as −v·δ), so the filter's final
//! state is affine in the radar biases b. Alongside the state the filter carries its
//! sensitivity S = ∂x̂/∂b (predict: S ← F S; update: S ← (I − K H) S − K H_b for the
//! reporting radar), which gives each piece's ∂UL/∂b. A piece estimated while the biases were
//! still provisional is then re-evaluated exactly with any later biases,
//! UL(b) = UL(b_used) + ∂UL/∂b · (b − b_used), so an aircraft's UL does not depend on how
//! early in the recording its sections closed ([`LatencyAccumulator`]).
//!
//! UL is relative to the radars' mean clock (their time offsets have zero mean): compare
//! with truth as UL_truth − mean of the radars' truth time offsets.

use std::collections::BTreeMap;

use super::adsb::LatencyModel;
use super::bias::{BiasSet, SensorBias};
use super::cv::{self, Sample};
use super::kalman::{AugmentedKf, Row2, Update};
use super::noise::RadarNoise;
use super::screen::{GrossErrorLimits, screen_gross_errors};
use crate::associate::{Segment, TrackKey};
use crate::geo::PlanePoint;
use crate::report::{Observation, RadarObs, Report};
use survfuse_asterix::item::DataSourceId;

/// Parameters of the UL estimation.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyParams {
    /// Acceleration σ of the trajectory model, m/s².
    pub sigma_accel_mps2: f64,
    /// Sections longer than this are split into pieces of about this length, s.
    pub piece_s: f64,
    /// Shortest piece kept, s.
    pub min_piece_s: f64,
    /// ADS-B reports a piece needs.
    pub min_adsb_reports: usize,
    /// Corrected radar plots a piece needs.
    pub min_radar_reports: usize,
    /// The new ADS-B model.
    pub model: LatencyModel,
    /// Innovation gate.
    pub gate_chi2: f64,
}

impl Default for LatencyParams {
    fn default() -> Self {
        LatencyParams {
            sigma_accel_mps2: 0.02,
            piece_s: 180.0,
            min_piece_s: 60.0,
            min_adsb_reports: 30,
            min_radar_reports: 8,
            model: LatencyModel::default(),
            gate_chi2: 25.0,
        }
    }
}

/// The UL of one piece of a section.
#[derive(Debug, Clone, PartialEq)]
pub struct PieceLatency {
    /// Start, s.
    pub t_start_s: f64,
    /// End, s.
    pub t_end_s: f64,
    /// UL with the biases the piece was estimated with, s.
    pub latency_s: f64,
    /// σ, s.
    pub sigma_s: f64,
    /// Cross-track bias, m (should be ≈ 0).
    pub cross_track_m: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Per radar: ∂UL/∂b (s per SI unit of each of the six terms) and the biases used.
    pub sensitivity: Vec<(DataSourceId, [f64; 6], [f64; 6])>,
}

impl PieceLatency {
    /// The UL re-evaluated with `biases` (radars absent from them keep the biases used).
    pub fn at(&self, biases: &BiasSet) -> f64 {
        let mut ul = self.latency_s;
        for (id, g, used) in &self.sensitivity {
            if let Some(b) = biases.get(*id) {
                for k in 0..6 {
                    ul += g[k] * (b.estimate[k] - used[k]);
                }
            }
        }
        ul
    }
}

/// One aircraft's UL.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyEstimate {
    /// The aircraft.
    pub key: TrackKey,
    /// Its Mode S address.
    pub address: Option<u32>,
    /// Its callsign.
    pub callsign: Option<String>,
    /// UL, s (relative to the radars' mean clock).
    pub latency_s: f64,
    /// σ, s: the pieces' own (their measurement noise) and the part that comes from the
    /// uncertainty of the radar biases the radar plots were corrected with.
    pub sigma_s: f64,
    /// The radar biases' part of σ, s.
    pub bias_sigma_s: f64,
    /// The pieces it combines.
    pub pieces: Vec<PieceLatency>,
    /// ADS-B sensors seen.
    pub adsb_sensors: Vec<DataSourceId>,
}

impl LatencyEstimate {
    /// Time covered by its pieces, s.
    pub fn coverage_s(&self) -> f64 {
        self.pieces.iter().map(|p| p.t_end_s - p.t_start_s).sum()
    }

    /// The UL re-evaluated with `biases`: its pieces' inverse-variance weighted mean, each
    /// piece at those biases (what [`LatencyAccumulator::estimate`] gives with them); `None`
    /// without a piece of positive σ.
    pub fn at(&self, biases: &BiasSet) -> Option<f64> {
        combine(&self.pieces, biases).map(|(ul, _)| ul)
    }
}

/// The pieces of positive σ combined at `biases`: (inverse-variance weighted mean of their
/// UL, Σ 1/σ²), `None` without such a piece.
fn combine(pieces: &[PieceLatency], biases: &BiasSet) -> Option<(f64, f64)> {
    let (num, den) = pieces
        .iter()
        .filter(|p| p.sigma_s > 0.0)
        .fold((0.0, 0.0), |(n, d), p| {
            let w = p.sigma_s.powi(-2);
            (n + w * p.at(biases), d + w)
        });
    (den > 0.0).then(|| (num / den, den))
}

/// The radar bias Jacobian H_b of a plot (2 × 6, SI terms): ∂(x, y) with respect to range
/// bias, range gain, azimuth bias, the two eccentricity terms and the time offset (−v).
pub fn radar_bias_jacobian(o: &RadarObs, v: [f64; 2]) -> [[f64; 6]; 2] {
    let (s, c) = o.azimuth_rad.sin_cos();
    let row = |k: usize| {
        [
            o.d_range[k],
            o.d_range[k] * o.range_m,
            o.d_azimuth[k],
            o.d_azimuth[k] * s,
            o.d_azimuth[k] * c,
            -v[k],
        ]
    };
    [row(0), row(1)]
}

/// A radar plot corrected with its radar's biases: position and time.
pub fn correct_plot(r: &Report, biases: &BTreeMap<DataSourceId, SensorBias>) -> Option<Report> {
    match &r.obs {
        Observation::Radar(_) => Some(correct_plot_with(r, biases.get(&r.sensor)?)),
        _ => Some(*r),
    }
}

/// A radar plot corrected with the biases `b` (its radar's): position and time; any other
/// report as it is.
pub fn correct_plot_with(r: &Report, b: &SensorBias) -> Report {
    let Observation::Radar(o) = &r.obs else {
        return *r;
    };
    let e = &b.estimate;
    let (s, c) = o.azimuth_rad.sin_cos();
    let dr = e[0] + e[1] * o.range_m;
    let da = e[2] + e[3] * s + e[4] * c;
    let mut out = *r;
    out.position = PlanePoint {
        x_m: r.position.x_m - o.d_range[0] * dr - o.d_azimuth[0] * da,
        y_m: r.position.y_m - o.d_range[1] * dr - o.d_azimuth[1] * da,
    };
    out.t_s = r.t_s - e[5];
    out
}

/// Along-track residual spread of ADS-B reports in seconds (for P_LT): the interpolation
/// residuals rotated to along track, corrected for their variance factor, over |v|.
pub fn along_track_sigma_s(adsb: &[&Report], alpha: f64, speed: f64) -> f64 {
    let s: Vec<Sample> = adsb
        .iter()
        .map(|r| Sample {
            t_s: r.t_s,
            x_m: r.position.x_m,
            y_m: r.position.y_m,
        })
        .collect();
    let res = cv::interpolation_residuals(&s);
    if res.is_empty() || speed <= 1.0 {
        return 0.0;
    }
    let var = res
        .iter()
        .map(|(a, dx, dy)| {
            let (lt, _) = cv::to_along_cross(alpha, *dx, *dy);
            lt * lt / cv::residual_factor(*a)
        })
        .sum::<f64>()
        / res.len() as f64;
    var.sqrt() / speed
}

/// The UL of one piece (raw reports; radar plots are corrected here with `biases`), or None
/// if too little data.
fn piece_latency(
    reports: &[Report],
    biases: &BTreeMap<DataSourceId, SensorBias>,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &LatencyParams,
) -> Option<PieceLatency> {
    let radar: Vec<&Report> = reports
        .iter()
        .filter(|r| r.is_radar() && noise.contains_key(&r.sensor) && biases.contains_key(&r.sensor))
        .collect();
    let adsb: Vec<&Report> = reports.iter().filter(|r| !r.is_radar()).collect();
    if radar.len() < p.min_radar_reports || adsb.len() < p.min_adsb_reports {
        return None;
    }
    // velocity and track angle: the CV filter on the ADS-B reports (their shape is precise)
    let ms: Vec<cv::Measurement> = adsb
        .iter()
        .map(|r| cv::Measurement {
            t_s: r.t_s,
            z: nalgebra::Vector2::new(r.position.x_m, r.position.y_m),
            r: nalgebra::Matrix2::identity() * p.model.nav_sigma_m.powi(2),
        })
        .collect();
    let v = cv::mean_smoothed_velocity(&ms, 0.05);
    let speed = v[0].hypot(v[1]);
    if speed.is_nan() || speed <= 10.0 {
        return None;
    }
    let alpha = v[0].atan2(v[1]);
    let sigma_t = along_track_sigma_s(&adsb, alpha, speed);
    let mut all: Vec<&Report> = radar.iter().chain(adsb.iter()).copied().collect();
    all.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let first = all.first()?;
    let mut radars: Vec<DataSourceId> = radar.iter().map(|r| r.sensor).collect();
    radars.sort();
    radars.dedup();
    // S = ∂x̂/∂b per radar: 6 states × 6 terms
    let mut sens = vec![[[0.0f64; 6]; 6]; radars.len()];
    let mut kf = AugmentedKf::new(
        vec![first.position.x_m, first.position.y_m, v[0], v[1], 0.0, 0.0],
        &[1e6, 1e6, 25.0, 25.0, 500.0f64.powi(2), 500.0f64.powi(2)],
    );
    let mut t_prev = first.t_s;
    let mut rows = Row2 {
        h: [Vec::with_capacity(2), Vec::with_capacity(2)],
    };
    for r in &all {
        let (z, cov, hb) = match &r.obs {
            Observation::Radar(o) => {
                let (Some(nz), Some(b)) = (noise.get(&r.sensor), biases.get(&r.sensor)) else {
                    continue;
                };
                let hb = radar_bias_jacobian(o, v);
                let mut z = [r.position.x_m, r.position.y_m];
                for k in 0..2 {
                    for j in 0..6 {
                        z[k] -= hb[k][j] * b.estimate[j];
                    }
                }
                rows.h[0] = vec![(0, 1.0)];
                rows.h[1] = vec![(1, 1.0)];
                let block = radars.iter().position(|id| *id == r.sensor);
                (z, nz.plane_covariance(o), block.map(|i| (i, hb)))
            }
            Observation::Adsb(o) => {
                rows.h[0] = vec![(0, 1.0), (4, 1.0)];
                rows.h[1] = vec![(1, 1.0), (5, 1.0)];
                (
                    [r.position.x_m, r.position.y_m],
                    p.model.covariance(o, v, sigma_t),
                    None,
                )
            }
        };
        let dt = r.t_s - t_prev;
        kf.predict(dt, p.sigma_accel_mps2);
        if dt > 0.0 && dt.is_finite() {
            for s in sens.iter_mut() {
                for j in 0..6 {
                    s[0][j] += dt * s[2][j];
                    s[1][j] += dt * s[3][j];
                }
            }
        }
        t_prev = t_prev.max(r.t_s);
        if let Update::Used(_) = kf.update(z, &rows, cov, p.gate_chi2) {
            let k = kf.gain();
            for (bi, s) in sens.iter_mut().enumerate() {
                // H S (2 × 6), from the sparse rows
                let mut hs = [[0.0f64; 6]; 2];
                for (row, out) in rows.h.iter().zip(hs.iter_mut()) {
                    for &(col, val) in row {
                        for j in 0..6 {
                            out[j] += val * s[col][j];
                        }
                    }
                }
                if let Some((b, hb)) = &hb
                    && *b == bi
                {
                    for c in 0..2 {
                        for j in 0..6 {
                            hs[c][j] += hb[c][j];
                        }
                    }
                }
                for i in 0..6 {
                    for j in 0..6 {
                        s[i][j] -= k[i * 2] * hs[0][j] + k[i * 2 + 1] * hs[1][j];
                    }
                }
            }
        }
    }
    let (bx, by) = (kf.x[4], kf.x[5]);
    let (lt, xt) = cv::to_along_cross(alpha, bx, by);
    let (s, c) = alpha.sin_cos();
    // Var(LT) = [s c] P_b [s c]ᵀ
    let var_lt = s * s * kf.cov(4, 4) + 2.0 * s * c * kf.cov(4, 5) + c * c * kf.cov(5, 5);
    let latency = -lt / speed;
    let sigma = var_lt.max(0.0).sqrt() / speed;
    let sensitivity = radars
        .iter()
        .zip(&sens)
        .filter_map(|(id, sm)| {
            let b = biases.get(id)?;
            let mut g = [0.0; 6];
            for j in 0..6 {
                g[j] = -(s * sm[4][j] + c * sm[5][j]) / speed;
            }
            Some((*id, g, b.estimate))
        })
        .collect();
    (latency.is_finite() && sigma.is_finite()).then_some(PieceLatency {
        t_start_s: all.first()?.t_s,
        t_end_s: all.last()?.t_s,
        latency_s: latency,
        sigma_s: sigma,
        cross_track_m: xt,
        speed_mps: speed,
        sensitivity,
    })
}

/// What is known of one aircraft while accumulating: its identity and its pieces `P` (the
/// [`PieceLatency`]s here, the joint estimate's information pieces in [`super::joint`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Aircraft<P> {
    pub(crate) pieces: Vec<P>,
    address: Option<u32>,
    callsign: Option<String>,
    adsb_sensors: Vec<DataSourceId>,
}

impl<P> Default for Aircraft<P> {
    fn default() -> Self {
        Aircraft {
            pieces: Vec::new(),
            address: None,
            callsign: None,
            adsb_sensors: Vec::new(),
        }
    }
}

impl<P> Aircraft<P> {
    /// Takes the first address and callsign `reports` give and the ADS-B sensors they
    /// come from (sorted).
    pub(crate) fn identify(&mut self, reports: &[Report]) {
        for r in reports {
            if self.address.is_none() {
                self.address = r.address;
            }
            if self.callsign.is_none() {
                self.callsign = r.callsign.map(|c| c.trimmed());
            }
            if !r.is_radar() && !self.adsb_sensors.contains(&r.sensor) {
                self.adsb_sensors.push(r.sensor);
                self.adsb_sensors.sort();
            }
        }
    }

    /// Its estimate as `key`: UL `latency_s` with its own variance `own_var_s2` (s²), and
    /// `g`, the UL's sensitivity to each radar's six terms, giving the part of σ that
    /// comes from the uncertainty of `biases`.
    pub(crate) fn estimate(
        &self,
        key: TrackKey,
        latency_s: f64,
        own_var_s2: f64,
        g: BTreeMap<DataSourceId, [f64; 6]>,
        biases: &BiasSet,
        pieces: Vec<PieceLatency>,
    ) -> LatencyEstimate {
        let g: Vec<(DataSourceId, [f64; 6])> = g.into_iter().collect();
        let bias_var = biases.variance_of(&g);
        LatencyEstimate {
            key,
            address: self.address,
            callsign: self.callsign.clone(),
            latency_s,
            sigma_s: (own_var_s2 + bias_var).sqrt(),
            bias_sigma_s: bias_var.sqrt(),
            pieces,
            adsb_sensors: self.adsb_sensors.clone(),
        }
    }
}

/// Adds `w` × a piece's ∂UL/∂b (`sens`) to the combination's sensitivity `g`.
pub(crate) fn add_sensitivity(
    g: &mut BTreeMap<DataSourceId, [f64; 6]>,
    w: f64,
    sens: &[(DataSourceId, [f64; 6], [f64; 6])],
) {
    for (id, gp, _) in sens {
        let e = g.entry(*id).or_insert([0.0; 6]);
        for k in 0..6 {
            e[k] += w * gp[k];
        }
    }
}

/// Every aircraft's UL, accumulated section by section: each section adds its pieces, and
/// [`LatencyAccumulator::estimate`] combines an aircraft's pieces, each re-evaluated with the
/// biases given (see the module doc).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LatencyAccumulator {
    params: LatencyParams,
    aircraft: BTreeMap<TrackKey, Aircraft<PieceLatency>>,
}

impl LatencyAccumulator {
    /// An empty accumulator.
    pub fn new(params: LatencyParams) -> Self {
        LatencyAccumulator {
            params,
            aircraft: BTreeMap::new(),
        }
    }

    /// Adds the pieces of a straight section, estimated with `biases` and `noise`; returns
    /// how many pieces it added.
    pub fn add_segment(
        &mut self,
        seg: &Segment,
        biases: &BiasSet,
        noise: &BTreeMap<DataSourceId, RadarNoise>,
    ) -> usize {
        let p = &self.params;
        if !seg.reports.iter().any(|r| !r.is_radar()) {
            return 0;
        }
        let by_id: BTreeMap<DataSourceId, SensorBias> = biases
            .biases
            .iter()
            .map(|b| (b.sensor, b.clone()))
            .collect();
        let dur = seg.duration_s();
        let n_pieces = ((dur / p.piece_s).round() as usize).max(1);
        let len = dur / n_pieces as f64;
        let entry = self.aircraft.entry(seg.key).or_default();
        entry.identify(&seg.reports);
        let mut added = 0;
        for k in 0..n_pieces {
            let (a, b) = (
                seg.t_start_s + len * k as f64,
                seg.t_start_s + len * (k + 1) as f64,
            );
            if b - a < p.min_piece_s {
                continue;
            }
            let mut piece: Vec<Report> = seg
                .reports
                .iter()
                .filter(|r| r.t_s >= a && r.t_s <= b)
                .copied()
                .collect();
            // gross errors (a position jump, a time stamp gone back) out before the filter,
            // whose gate cannot catch them while it is still converging
            piece.sort_by(|x, y| x.t_s.total_cmp(&y.t_s));
            let keep = screen_gross_errors(&piece, &GrossErrorLimits::default());
            let mut k = keep.iter();
            piece.retain(|_| k.next().copied().unwrap_or(true));
            if let Some(pl) = piece_latency(&piece, &by_id, noise, p) {
                entry.pieces.push(pl);
                added += 1;
            }
        }
        added
    }

    /// The UL of `key`, its pieces re-evaluated with `biases`, if it has pieces.
    pub fn estimate(&self, key: &TrackKey, biases: &BiasSet) -> Option<LatencyEstimate> {
        let a = self.aircraft.get(key)?;
        let (ul, den) = combine(&a.pieces, biases)?;
        let pieces: Vec<&PieceLatency> = a.pieces.iter().filter(|p| p.sigma_s > 0.0).collect();
        // the combination's sensitivity to the biases: the weighted mean of the pieces'
        let mut g: BTreeMap<DataSourceId, [f64; 6]> = BTreeMap::new();
        for p in &pieces {
            add_sensitivity(&mut g, 1.0 / p.sigma_s.powi(2) / den, &p.sensitivity);
        }
        Some(a.estimate(*key, ul, 1.0 / den, g, biases, a.pieces.clone()))
    }

    /// Every aircraft's UL with `biases`, by key.
    pub fn estimates(&self, biases: &BiasSet) -> Vec<LatencyEstimate> {
        self.aircraft
            .keys()
            .filter_map(|k| self.estimate(k, biases))
            .collect()
    }

    /// Whether `key` has a UL.
    pub fn has(&self, key: &TrackKey) -> bool {
        self.aircraft
            .get(key)
            .is_some_and(|a| a.pieces.iter().any(|p| p.sigma_s > 0.0))
    }

    /// Aircraft held.
    pub fn len(&self) -> usize {
        self.aircraft.len()
    }

    /// Whether none is held.
    pub fn is_empty(&self) -> bool {
        self.aircraft.is_empty()
    }

    /// Forgets `key` (its final estimate given out).
    pub fn remove(&mut self, key: &TrackKey) {
        self.aircraft.remove(key);
    }
}

/// The UL of every aircraft with ADS-B reports in `segments` (a [`LatencyAccumulator`] fed
/// with all of them, with the same biases).
pub fn estimate(
    segments: &[Segment],
    biases: &[SensorBias],
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &LatencyParams,
) -> Vec<LatencyEstimate> {
    let set = BiasSet::diagonal(biases.to_vec());
    let mut acc = LatencyAccumulator::new(p.clone());
    for s in segments {
        acc.add_segment(s, &set, noise);
    }
    acc.estimates(&set)
}
