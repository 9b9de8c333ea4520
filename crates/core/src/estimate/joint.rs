//! The joint estimate (`method: joint`): one least-squares estimate of all six terms of
//! every radar and every aircraft's UL at once, each straight section's trajectory a
//! nuisance, instead of the thesis' chain (a filter per section, a mean of the sections'
//! radar biases, then the UL with the radar plots corrected by that mean).
//!
//! Measurement model (the bias filter's, [`super::bias`], with ADS-B in it): over a straight
//! section the aircraft flies at constant velocity, p(t) = x_m + (t − t_m)·v; a radar plot
//! sits at z = p(t) + H_b·b_radar + noise (H_b the six bias columns, the time offset's being
//! −v), with the covariance of its radar's estimated range and azimuth noise; an ADS-B report
//! sits at z = p(t) − v·UL + noise, with the section's ADS-B position noise estimated from
//! its interpolation residuals (isotropic, so quantization and GNSS noise are in it). The
//! bilinear terms v·δ and v·UL are linearized at the section's own velocity (Gauss–Newton:
//! the section is solved, its velocity taken, and solved again).
//!
//! Per section (so it fits the streaming core, and the result does not depend on the order
//! the sections come in): the section alone is solved with weak priors on its radars' terms
//! and its UL, three times — each pass re-linearizes at the velocity of the last and weighs
//! each report by the Huber loss of its normalized residual (weight k/d beyond d = k), so a
//! bad plot loses its pull without a hard gate (gross outliers are screened first, as in the
//! filter). Then the section's normal equations, without the priors, have the four trajectory
//! unknowns eliminated (Schur complement) and what remains — information on its radars' terms
//! and its aircraft's UL — is added to [`JointAccumulator`]. Sections share radar terms;
//! sections of one aircraft share its UL; nothing else. So the normal equations are an arrow:
//! a dense block over the radar terms (6 per radar) and one number per aircraft, coupled to
//! the radar block by a 6·radars vector. [`JointAccumulator::solve_set`] eliminates every
//! aircraft's UL into the radar block (another Schur complement), solves for the radar terms,
//! and each UL follows from them: UL = (η − cᵀb)/λ, σ² = 1/λ + cᵀΣ_b c/λ². The cost is O(1)
//! per section and O(aircraft · radars²) per solve; the memory one vector per aircraft.
//!
//! Time is relative (see [`super::bias`]): a common shift of every radar's offset and every
//! UL is invisible, so the sum of the radar time offsets is constrained to zero; the ULs come
//! out relative to the radars' mean clock, as the filter's do. Weak priors on the radar terms
//! (the filter's) keep a radar that no section constrains finite.
//!
//! Beyond the thesis (its method is the filter chain, which stays the default). Hand-written
//! because it is this model's normal equations and their elimination; nalgebra does the
//! linear algebra.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};

use super::bias::{self, BiasSet, RADAR_SCALE};
use super::cv::{self, Sample};
use super::information::RadarInformation;
use super::latency::{Aircraft, LatencyEstimate, PieceLatency, add_sensitivity};
use super::noise::RadarNoise;
use crate::associate::{Segment, TrackKey};
use crate::report::Observation;
use survfuse_asterix::item::DataSourceId;

/// SI value of the UL = internal value (ms) × this.
const UL_SCALE: f64 = 1e-3;
/// Weight of the constraint Σ δ = 0 on the radar time offsets (internal units, ms⁻²).
const GAUGE_WEIGHT: f64 = 1e6;

/// Parameters of the joint estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct JointParams {
    /// Prior σ of the six radar terms, SI (weak: for a radar nothing constrains).
    pub prior_sigma: [f64; 6],
    /// Prior σ of a UL, s.
    pub ul_prior_sigma_s: f64,
    /// Gross-outlier gate of the straight-line screening, χ² (2 dof).
    pub gate_chi2: f64,
    /// Huber threshold on a report's normalized residual (Mahalanobis distance).
    pub huber_k: f64,
    /// Passes of each section's solve (re-linearization and re-weighting).
    pub iterations: usize,
    /// Radar plots a section needs.
    pub min_radar_reports: usize,
    /// ADS-B reports a section needs for its UL (fewer: the section's ADS-B is left out).
    pub min_adsb_reports: usize,
    /// Floor of the ADS-B position noise σ, m.
    pub min_adsb_sigma_m: f64,
}

impl Default for JointParams {
    fn default() -> Self {
        JointParams {
            prior_sigma: bias::BiasParams::default().prior_sigma,
            ul_prior_sigma_s: 1.0,
            gate_chi2: 25.0,
            huber_k: 3.0,
            iterations: 3,
            min_radar_reports: 8,
            min_adsb_reports: 30,
            min_adsb_sigma_m: 0.5,
        }
    }
}

/// What one section contributes: information on its radars' terms and its aircraft's UL,
/// the trajectory eliminated. Internal units (radar terms scaled by [`RADAR_SCALE`], UL in
/// ms).
#[derive(Debug, Clone, PartialEq)]
pub struct SectionInfo {
    /// The aircraft.
    pub key: TrackKey,
    /// Start, s.
    pub t_start_s: f64,
    /// End, s.
    pub t_end_s: f64,
    /// Its radars, in the order of their blocks.
    pub radars: Vec<DataSourceId>,
    /// Whether the last row and column are the UL.
    pub has_ul: bool,
    /// Information, (6·radars + UL)², the trajectory eliminated.
    pub info: DMatrix<f64>,
    /// Its right-hand side.
    pub rhs: DVector<f64>,
    /// Reports used.
    pub used: usize,
    /// Reports the Huber loss weighed down or the screening took out.
    pub downweighted: usize,
    /// Speed of the section, m/s.
    pub speed_mps: f64,
    /// Mean cross-track residual of its ADS-B reports, m (≈ 0).
    pub cross_track_m: f64,
    /// Estimated ADS-B position noise σ, m (NaN without ADS-B).
    pub adsb_sigma_m: f64,
}

/// One measurement of a section: time from the middle, position from the section's origin,
/// inverse covariance, and its sparse Jacobian columns beyond the trajectory's.
struct Meas {
    dt: f64,
    z: [f64; 2],
    r_inv: [[f64; 2]; 2],
    /// Radar block and the first five bias columns (rows x, y), scaled; `None`: ADS-B.
    radar: Option<(usize, [[f64; 5]; 2])>,
}

/// The columns of one measurement: (column, ∂x, ∂y); the trajectory's first.
fn columns(m: &Meas, v: [f64; 2], nr: usize, out: &mut Vec<(usize, f64, f64)>) {
    out.clear();
    out.push((0, 1.0, 0.0));
    out.push((1, 0.0, 1.0));
    out.push((2, m.dt, 0.0));
    out.push((3, 0.0, m.dt));
    match &m.radar {
        Some((b, hb)) => {
            let off = 4 + 6 * b;
            for k in 0..5 {
                out.push((off + k, hb[0][k], hb[1][k]));
            }
            out.push((off + 5, -v[0] * RADAR_SCALE[5], -v[1] * RADAR_SCALE[5]));
        }
        None => out.push((4 + 6 * nr, -v[0] * UL_SCALE, -v[1] * UL_SCALE)),
    }
}

/// Normal equations of the section's measurements at velocity `v`, weights `w`.
fn normal(
    ms: &[Meas],
    w: &[f64],
    v: [f64; 2],
    nr: usize,
    n: usize,
) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut y = DVector::<f64>::zeros(n);
    let mut cols = Vec::with_capacity(10);
    for (m, &wi) in ms.iter().zip(w) {
        if wi <= 0.0 {
            continue;
        }
        columns(m, v, nr, &mut cols);
        let ri = &m.r_inv;
        for &(ci, ax, ay) in &cols {
            // row of Hᵀ R⁻¹ for this column
            let gx = wi * (ax * ri[0][0] + ay * ri[1][0]);
            let gy = wi * (ax * ri[0][1] + ay * ri[1][1]);
            y[ci] += gx * m.z[0] + gy * m.z[1];
            for &(cj, bx, by) in &cols {
                a[(ci, cj)] += gx * bx + gy * by;
            }
        }
    }
    (a, y)
}

/// The isotropic ADS-B position noise σ from the interpolation residuals of time-ordered
/// reports (m), with the interpolation's variance factor taken out; `None` with too few.
fn adsb_sigma(s: &[Sample]) -> Option<f64> {
    let res = cv::interpolation_residuals(s);
    if res.len() < 8 {
        return None;
    }
    let mut q: Vec<f64> = res
        .iter()
        .map(|(a, dx, dy)| (dx * dx + dy * dy) / (2.0 * cv::residual_factor(*a)))
        .collect();
    // a robust mean square: the median scaled to the mean of a χ²(2)/2 (ln 2), so that a
    // few bad reports do not set the noise
    q.sort_by(f64::total_cmp);
    let med = q[q.len() / 2];
    let var = med / std::f64::consts::LN_2;
    (var.is_finite() && var > 0.0).then(|| var.sqrt())
}

/// The model of a section known from outside (a simulation's truth): its velocity and the
/// GNSS noise of its ADS-B reports. With it, [`section_fisher`] gives the section's Fisher
/// information at that truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownModel {
    /// Velocity, m/s.
    pub velocity_mps: [f64; 2],
    /// GNSS position noise σ of the ADS-B reports, m (the position item's quantization is
    /// added per report).
    pub gnss_sigma_m: f64,
}

/// The information one straight section gives (see the module doc); `None` when it has too
/// few radar plots, no radar with a noise estimate, or its equations are singular.
pub fn section_information(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &JointParams,
) -> Option<SectionInfo> {
    section(seg, noise, p, None)
}

/// The Fisher information of a section for the same measurement model with its velocity,
/// ADS-B noise and radar noise (`noise`) known: no screening, no weights, no iteration.
/// Fed to a [`JointAccumulator`], it gives the Cramér–Rao bounds of every term.
pub fn section_fisher(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    known: &KnownModel,
    p: &JointParams,
) -> Option<SectionInfo> {
    section(seg, noise, p, Some(known))
}

fn section(
    seg: &Segment,
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &JointParams,
    known: Option<&KnownModel>,
) -> Option<SectionInfo> {
    let radars = bias::radars_with_noise(seg, noise)?;
    let keep = match known {
        Some(_) => vec![true; seg.reports.len()],
        None => bias::screen_outliers(seg, noise, p.gate_chi2),
    };
    // ADS-B: each broadcast once (a copy another station also received carries the same
    // GNSS error), in time order
    let mut adsb: Vec<usize> = (0..seg.reports.len())
        .filter(|&i| !seg.reports[i].is_radar())
        .collect();
    adsb.sort_by(|&a, &b| seg.reports[a].t_s.total_cmp(&seg.reports[b].t_s));
    adsb.dedup_by(|b, a| {
        let (ra, rb) = (&seg.reports[*a], &seg.reports[*b]);
        (ra.t_s - rb.t_s).abs() < 1e-6
            && (ra.position.x_m - rb.position.x_m).abs() < 1e-3
            && (ra.position.y_m - rb.position.y_m).abs() < 1e-3
    });
    let samples: Vec<Sample> = adsb
        .iter()
        .map(|&i| {
            let r = &seg.reports[i];
            Sample {
                t_s: r.t_s,
                x_m: r.position.x_m,
                y_m: r.position.y_m,
            }
        })
        .collect();
    let adsb_sigma = if adsb.len() < p.min_adsb_reports {
        None
    } else if let Some(k) = known {
        Some(k.gnss_sigma_m)
    } else {
        adsb_sigma(&samples).map(|s| s.max(p.min_adsb_sigma_m))
    };
    let mut idx: Vec<usize> = (0..seg.reports.len())
        .filter(|&i| seg.reports[i].is_radar() && keep[i])
        .collect();
    let n_radar = idx.len();
    if n_radar < p.min_radar_reports {
        return None;
    }
    if adsb_sigma.is_some() {
        idx.extend(&adsb);
    }
    let has_ul = adsb_sigma.is_some();
    let nr = radars.len();
    let n = 4 + 6 * nr + usize::from(has_ul);
    let t_m = idx.iter().map(|&i| seg.reports[i].t_s).sum::<f64>() / idx.len() as f64;
    let (ox, oy) = {
        let k = idx.len() as f64;
        (
            idx.iter()
                .map(|&i| seg.reports[i].position.x_m)
                .sum::<f64>()
                / k,
            idx.iter()
                .map(|&i| seg.reports[i].position.y_m)
                .sum::<f64>()
                / k,
        )
    };
    let mut ms = Vec::with_capacity(idx.len());
    for &i in &idx {
        let r = &seg.reports[i];
        let (cov, radar) = match &r.obs {
            Observation::Radar(o) => {
                let b = radars.iter().position(|id| *id == r.sensor)?;
                let nz = noise.get(&r.sensor)?;
                let (s, c) = o.azimuth_rad.sin_cos();
                let mut hb = [[0.0; 5]; 2];
                for k in 0..2 {
                    hb[k] = [
                        o.d_range[k] * RADAR_SCALE[0],
                        o.d_range[k] * o.range_m * RADAR_SCALE[1],
                        o.d_azimuth[k] * RADAR_SCALE[2],
                        o.d_azimuth[k] * s * RADAR_SCALE[3],
                        o.d_azimuth[k] * c * RADAR_SCALE[4],
                    ];
                }
                (nz.plane_covariance(o), Some((b, hb)))
            }
            Observation::Adsb(o) => {
                let s2 = adsb_sigma?.powi(2);
                let q = match known {
                    Some(_) => super::adsb::LatencyModel::quantization(o),
                    None => [[0.0; 2]; 2],
                };
                ([[s2 + q[0][0], q[0][1]], [q[1][0], s2 + q[1][1]]], None)
            }
        };
        let det = cov[0][0] * cov[1][1] - cov[0][1] * cov[1][0];
        if !(det > 0.0 && det.is_finite()) {
            continue;
        }
        ms.push(Meas {
            dt: r.t_s - t_m,
            z: [r.position.x_m - ox, r.position.y_m - oy],
            r_inv: [
                [cov[1][1] / det, -cov[0][1] / det],
                [-cov[1][0] / det, cov[0][0] / det],
            ],
            radar,
        });
    }
    let mut v = match known {
        Some(k) => k.velocity_mps,
        None => bias::section_velocity(seg, noise)?,
    };
    let mut w = vec![1.0; ms.len()];
    // weak priors for the section's own solve
    let mut prior = DVector::<f64>::zeros(n);
    for b in 0..nr {
        for k in 0..6 {
            prior[4 + 6 * b + k] = (p.prior_sigma[k] / RADAR_SCALE[k]).powi(-2);
        }
    }
    if has_ul {
        prior[n - 1] = (p.ul_prior_sigma_s / UL_SCALE).powi(-2);
    }
    let mut cols = Vec::with_capacity(10);
    let mut downweighted = 0;
    let mut cross = f64::NAN;
    let passes = if known.is_some() {
        0
    } else {
        p.iterations.max(1)
    };
    for _ in 0..passes {
        let (mut a, y) = normal(&ms, &w, v, nr, n);
        for i in 0..n {
            a[(i, i)] += prior[i];
        }
        let x = a.cholesky()?.solve(&y);
        let vn = [x[2], x[3]];
        if !(vn[0].is_finite() && vn[1].is_finite()) {
            return None;
        }
        v = vn;
        // Huber weights from the normalized residuals
        downweighted = 0;
        let (mut cs, mut cn) = (0.0, 0usize);
        let alpha = v[0].atan2(v[1]);
        for (m, wi) in ms.iter().zip(w.iter_mut()) {
            columns(m, v, nr, &mut cols);
            let (mut ex, mut ey) = (m.z[0], m.z[1]);
            for &(c, hx, hy) in &cols {
                ex -= hx * x[c];
                ey -= hy * x[c];
            }
            let ri = &m.r_inv;
            let d2 = ex * (ri[0][0] * ex + ri[0][1] * ey) + ey * (ri[1][0] * ex + ri[1][1] * ey);
            let d = d2.max(0.0).sqrt();
            *wi = if d <= p.huber_k { 1.0 } else { p.huber_k / d };
            if d > p.huber_k {
                downweighted += 1;
            }
            if m.radar.is_none() {
                cs += cv::to_along_cross(alpha, ex, ey).1;
                cn += 1;
            }
        }
        cross = if cn > 0 { cs / cn as f64 } else { f64::NAN };
    }
    // the section's information, priors left out, trajectory eliminated
    let (a, y) = normal(&ms, &w, v, nr, n);
    let g = n - 4;
    let all = a.view((0, 0), (4, 4)).into_owned();
    let alg = a.view((0, 4), (4, g)).into_owned();
    let agg = a.view((4, 4), (g, g)).into_owned();
    let ch = all.cholesky()?;
    let sol = ch.solve(&alg);
    let info = &agg - alg.transpose() * &sol;
    let yl = y.rows(0, 4).into_owned();
    let rhs = y.rows(4, g).into_owned() - sol.transpose() * yl;
    let info = (&info + info.transpose()) * 0.5;
    if info.iter().chain(rhs.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    Some(SectionInfo {
        key: seg.key,
        t_start_s: seg.t_start_s,
        t_end_s: seg.t_end_s,
        radars,
        has_ul,
        info,
        rhs,
        used: ms.len(),
        downweighted: downweighted + keep.iter().filter(|k| !**k).count(),
        speed_mps: v[0].hypot(v[1]),
        cross_track_m: if has_ul { cross } else { f64::NAN },
        adsb_sigma_m: adsb_sigma.unwrap_or(f64::NAN),
    })
}

/// Per radar: ∂UL/∂b and the biases used (as in [`PieceLatency::sensitivity`]).
type Sensitivity = Vec<(DataSourceId, [f64; 6], [f64; 6])>;

/// One section's UL, as it enters its aircraft's.
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    t_start_s: f64,
    t_end_s: f64,
    lam: f64,
    eta: f64,
    /// Coupling to each of its radars' six terms (internal units).
    c: Vec<(DataSourceId, [f64; 6])>,
    speed_mps: f64,
    cross_track_m: f64,
}

impl Piece {
    /// Its UL (s) and ∂UL/∂b (s per SI unit) with biases `b`.
    fn at(&self, b: &BiasSet) -> (f64, Sensitivity) {
        let mut num = self.eta;
        let mut sens = Vec::with_capacity(self.c.len());
        for (id, c) in &self.c {
            let used = b.get(*id).map_or([0.0; 6], |s| s.estimate);
            let mut g = [0.0; 6];
            for k in 0..6 {
                num -= c[k] * used[k] / RADAR_SCALE[k];
                g[k] = -c[k] / self.lam / RADAR_SCALE[k] * UL_SCALE;
            }
            sens.push((*id, g, used));
        }
        (num / self.lam * UL_SCALE, sens)
    }
}

impl Aircraft<Piece> {
    /// λ, η and the coupling c over the radars of `order` (internal units).
    fn totals(&self, order: &[DataSourceId]) -> (f64, f64, DVector<f64>) {
        let mut c = DVector::<f64>::zeros(order.len() * 6);
        let (mut lam, mut eta) = (0.0, 0.0);
        for p in &self.pieces {
            lam += p.lam;
            eta += p.eta;
            for (id, cp) in &p.c {
                if let Some(g) = order.iter().position(|o| o == id) {
                    for k in 0..6 {
                        c[g * 6 + k] += cp[k];
                    }
                }
            }
        }
        (lam, eta, c)
    }
}

/// The joint estimate, accumulated section by section (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct JointAccumulator {
    params: JointParams,
    /// Radar-term information and right-hand side (internal units), radars in the order
    /// first seen.
    info: RadarInformation,
    aircraft: BTreeMap<TrackKey, Aircraft<Piece>>,
    sections: usize,
}

impl JointAccumulator {
    /// An empty accumulator.
    pub fn new(params: JointParams) -> Self {
        JointAccumulator {
            params,
            info: RadarInformation::default(),
            aircraft: BTreeMap::new(),
            sections: 0,
        }
    }

    /// Its parameters.
    pub fn params(&self) -> &JointParams {
        &self.params
    }

    /// Sections added.
    pub fn sections(&self) -> usize {
        self.sections
    }

    /// Computes and adds a section's information; returns it, if the section gave one.
    pub fn add_segment(
        &mut self,
        seg: &Segment,
        noise: &BTreeMap<DataSourceId, RadarNoise>,
    ) -> Option<SectionInfo> {
        let si = section_information(seg, noise, &self.params)?;
        self.add(&si);
        self.aircraft
            .entry(seg.key)
            .or_default()
            .identify(&seg.reports);
        Some(si)
    }

    /// Adds a section's information.
    pub fn add(&mut self, si: &SectionInfo) {
        let map: Vec<usize> = si.radars.iter().map(|id| self.info.index(*id)).collect();
        self.info.count(&map);
        self.sections += 1;
        let gi = |i: usize| map[i / 6] * 6 + i % 6;
        let m = si.radars.len() * 6;
        for i in 0..m {
            self.info.rhs[gi(i)] += si.rhs[i];
            for j in 0..m {
                self.info.info[(gi(i), gi(j))] += si.info[(i, j)];
            }
        }
        if si.has_ul && si.info[(m, m)] > 0.0 {
            let c = si
                .radars
                .iter()
                .enumerate()
                .map(|(b, id)| {
                    let mut c = [0.0; 6];
                    for (k, ck) in c.iter_mut().enumerate() {
                        *ck = si.info[(b * 6 + k, m)];
                    }
                    (*id, c)
                })
                .collect();
            self.aircraft.entry(si.key).or_default().pieces.push(Piece {
                t_start_s: si.t_start_s,
                t_end_s: si.t_end_s,
                lam: si.info[(m, m)],
                eta: si.rhs[m],
                c,
                speed_mps: si.speed_mps,
                cross_track_m: si.cross_track_m,
            });
        }
    }

    /// The radar terms' reduced information and right-hand side: every aircraft's UL
    /// eliminated, the priors and the time constraint added.
    fn reduced(&self) -> (DMatrix<f64>, DVector<f64>) {
        let mut reduced = self.info.clone();
        let ul_prior = (self.params.ul_prior_sigma_s / UL_SCALE).powi(-2);
        for ac in self.aircraft.values() {
            let (lam, eta, c) = ac.totals(self.info.radars());
            let lam = lam + ul_prior;
            if lam > 0.0 {
                reduced.info -= &c * c.transpose() / lam;
                reduced.rhs -= &c * (eta / lam);
            }
        }
        for g in 0..reduced.radars().len() {
            for k in 0..6 {
                reduced.info[(g * 6 + k, g * 6 + k)] +=
                    (self.params.prior_sigma[k] / RADAR_SCALE[k]).powi(-2);
            }
        }
        (reduced.gauged(GAUGE_WEIGHT), reduced.rhs)
    }

    /// The radar biases of every radar seen, sorted by radar, with their joint covariance;
    /// an empty set before the first section.
    pub fn solve_set(&self) -> BiasSet {
        if self.info.terms() == 0 {
            return BiasSet::default();
        }
        let (a, y) = self.reduced();
        let a = (&a + a.transpose()) * 0.5;
        let Some(cov) = a.cholesky().map(|c| c.inverse()) else {
            return BiasSet::default();
        };
        let x = &cov * y;
        self.info.bias_set(&x, &cov, &RADAR_SCALE, false)
    }

    /// The UL of `key` given the radar biases `biases` (with the accumulator's own
    /// [`Self::solve_set`], the joint estimate), if it has a section with ADS-B.
    pub fn estimate(&self, key: &TrackKey, biases: &BiasSet) -> Option<LatencyEstimate> {
        let a = self.aircraft.get(key)?;
        if a.pieces.is_empty() {
            return None;
        }
        let ul_prior = (self.params.ul_prior_sigma_s / UL_SCALE).powi(-2);
        let lam: f64 = a.pieces.iter().map(|p| p.lam).sum::<f64>() + ul_prior;
        let mut ul = 0.0;
        let mut g: BTreeMap<DataSourceId, [f64; 6]> = BTreeMap::new();
        let mut pieces = Vec::with_capacity(a.pieces.len());
        for p in &a.pieces {
            let (ulp, sens) = p.at(biases);
            let w = p.lam / lam;
            ul += w * ulp;
            add_sensitivity(&mut g, w, &sens);
            pieces.push(PieceLatency {
                t_start_s: p.t_start_s,
                t_end_s: p.t_end_s,
                latency_s: ulp,
                sigma_s: p.lam.powf(-0.5) * UL_SCALE,
                cross_track_m: p.cross_track_m,
                speed_mps: p.speed_mps,
                sensitivity: sens,
            });
        }
        let own = UL_SCALE * UL_SCALE / lam;
        (ul.is_finite() && own.is_finite()).then(|| a.estimate(*key, ul, own, g, biases, pieces))
    }

    /// The σ of `key`'s UL were the radar biases known exactly (its own information only),
    /// s.
    pub fn sigma_with_known_biases(&self, key: &TrackKey) -> Option<f64> {
        let a = self.aircraft.get(key)?;
        let lam: f64 = a.pieces.iter().map(|p| p.lam).sum();
        (lam > 0.0).then(|| UL_SCALE / lam.sqrt())
    }

    /// Every aircraft's UL given `biases`, by key.
    pub fn estimates(&self, biases: &BiasSet) -> Vec<LatencyEstimate> {
        self.aircraft
            .keys()
            .filter_map(|k| self.estimate(k, biases))
            .collect()
    }

    /// Whether `key` has a UL.
    pub fn has(&self, key: &TrackKey) -> bool {
        self.aircraft.get(key).is_some_and(|a| !a.pieces.is_empty())
    }

    /// Aircraft held.
    pub fn len(&self) -> usize {
        self.aircraft.len()
    }

    /// Whether none is held.
    pub fn is_empty(&self) -> bool {
        self.aircraft.is_empty()
    }

    /// Forgets `key`'s UL (its final estimate given out) but keeps what it says of the
    /// radars: its UL is eliminated into the radar block for good, so memory stays bounded by
    /// the aircraft in flight.
    pub fn remove(&mut self, key: &TrackKey) {
        let Some(ac) = self.aircraft.remove(key) else {
            return;
        };
        let (lam, eta, c) = ac.totals(self.info.radars());
        let lam = lam + (self.params.ul_prior_sigma_s / UL_SCALE).powi(-2);
        if lam > 0.0 && !ac.pieces.is_empty() {
            self.info.info -= &c * c.transpose() / lam;
            self.info.rhs -= &c * (eta / lam);
        }
    }
}

/// The joint estimate of `segments` with the noise `noise`: the radar biases and every
/// aircraft's UL.
pub fn estimate(
    segments: &[Segment],
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &JointParams,
) -> (BiasSet, Vec<LatencyEstimate>) {
    let mut acc = JointAccumulator::new(p.clone());
    for s in segments {
        acc.add_segment(s, noise);
    }
    let set = acc.solve_set();
    let ul = acc.estimates(&set);
    (set, ul)
}
