//! Cramér–Rao bounds at the truth of a simulation: the smallest error σ any unbiased
//! estimator can reach on the reports the estimates were made from.
//!
//! [`joint_bound`]: every radar term and every UL, for the measurement model of the joint
//! estimate ([`crate::estimate::joint`]: ADS-B displaced along track by v·UL only, radar
//! biases unknown), its Fisher information at the truth — true velocities, the scenario's
//! radar and GNSS noise, plus the quantization of the ASTERIX items — accumulated and
//! eliminated exactly as the estimate is. It is the bound for the data as simulated.
//!
//! [`ul_bound`], the older one, is the UL's bound under the filter's ADS-B model, the thesis'
//! two-term offset (H_b = I₂), with the radar biases known. That model leaves the cross-track
//! offset free, so it carries less information than the data do: an estimator that knows
//! the offset is along track (the joint estimate) can beat it.
//!
//! The filter's model (thesis 3.4.2.3, step 10 of the book's method page, `docs/src/method.md`)
//! with the radar biases known: over each straight piece [t₀, t₁] the aircraft flies at
//! constant velocity (exact in the simulator's straight legs), x(t) = x_m + (t − t_m)·v, t_m
//! the piece's middle; a radar plot measures x(t) with the covariance of its range and azimuth
//! noise, σ_r² u uᵀ + (ρ σ_θ)² w wᵀ (u the unit vector from the radar, w across it, ρ the
//! ground range); an ADS-B report measures x(t) + b with the GNSS noise and the quantization of
//! its position item, σ² I + diag(Δ_N², Δ_E²)/12. The unknowns of a piece are θ = [x_m, v, b]
//! (six); its Fisher information is J = Σ Hᵀ R⁻¹ H over the piece's reports, and the bound on
//! the along-track bias is aᵀ (J⁻¹)_bb a (a the unit velocity); UL = −b_LT/|v|, so its bound is
//! that σ over |v|. Pieces share only the UL, so their informations add: 1/σ² = Σ 1/σ_piece².
//!
//! It is a bound with the radar biases known: unknown biases can only raise it. A station's
//! copy of a broadcast another station also received carries the same GNSS error, so each
//! broadcast counts once. Correlated GNSS noise (`gnss_correlation_s` > 0) is not modelled:
//! the bound is then not computed. Hand-written because it is this model's information
//! matrix, which no crate knows.

use std::collections::BTreeMap;

use nalgebra::{Matrix2, Matrix2x6, Matrix6, Vector2};

use crate::associate::{Segment, TrackKey};
use crate::estimate::bias::BiasSet;
use crate::estimate::joint::{self, JointAccumulator, JointParams, KnownModel};
use crate::estimate::noise::RadarNoise;
use crate::geo::{Geodetic, PlanePoint};
use crate::sim::Simulation;
use crate::sim::scenario::PositionItem;
use crate::sim::truth::Truth;
use survfuse_asterix::item::{DataSourceId, FT_M};

/// The bounds of [`joint_bound`].
#[derive(Debug, Clone, PartialEq)]
pub struct JointBound {
    /// Each radar's six bounds in `sigma` (and the bounds' joint covariance); `estimate` is
    /// the estimate with the truth's model, of no further use.
    pub radars: BiasSet,
    /// Per aircraft: the UL's bound, and its bound were the radar biases known, s.
    pub ul: BTreeMap<TrackKey, (f64, f64)>,
}

/// Range LSB of CAT048 I040, m (1/256 NM).
const RANGE_LSB_M: f64 = 1852.0 / 256.0;
/// Azimuth LSB of CAT048 I040, rad (360°/2¹⁶).
const AZIMUTH_LSB_RAD: f64 = std::f64::consts::TAU / 65536.0;
/// Mode C LSB, m (25 ft).
const MODE_C_LSB_M: f64 = 25.0 * FT_M;

/// The Fisher information of the sections of a run at its truth, section by section (so
/// `survfuse eval` can accumulate it as it streams): [`JointBoundAccumulator::finish`]
/// gives the bounds of everything added.
#[derive(Debug, Clone)]
pub struct JointBoundAccumulator {
    noise: BTreeMap<DataSourceId, RadarNoise>,
    gnss_sigma_m: f64,
    acc: JointAccumulator,
}

impl JointBoundAccumulator {
    /// An empty accumulator for `truth`; `None` when the truth does not give a white GNSS
    /// noise (correlated noise is not in the model).
    pub fn new(truth: &Truth) -> Option<Self> {
        let gnss_sigma_m = truth.gnss_sigma_m?;
        let q = |lsb: f64| lsb * lsb / 12.0;
        let noise = truth
            .radars
            .iter()
            .map(|r| {
                (
                    r.id(),
                    RadarNoise {
                        sigma_range_m: (r.sigma_range_m.powi(2) + q(RANGE_LSB_M)).sqrt(),
                        sigma_azimuth_rad: (r.sigma_azimuth_rad.powi(2) + q(AZIMUTH_LSB_RAD))
                            .sqrt(),
                        sigma_height_m: q(MODE_C_LSB_M).sqrt(),
                        samples: 0,
                    },
                )
            })
            .collect();
        Some(JointBoundAccumulator {
            noise,
            gnss_sigma_m,
            acc: JointAccumulator::new(JointParams::default()),
        })
    }

    /// Adds a straight section (its aircraft found in `truth`).
    pub fn add(&mut self, truth: &Truth, seg: &Segment) {
        let Some(t) = super::truth_target(truth, &seg.key) else {
            return;
        };
        let Some(st) = t.trajectory.state(0.5 * (seg.t_start_s + seg.t_end_s)) else {
            return;
        };
        let known = KnownModel {
            velocity_mps: [st.vx_mps, st.vy_mps],
            gnss_sigma_m: self.gnss_sigma_m,
        };
        if let Some(si) = joint::section_fisher(seg, &self.noise, &known, self.acc.params()) {
            self.acc.add(&si);
        }
    }

    /// The bounds of the sections added; `None` before one gave information.
    pub fn finish(&self) -> Option<JointBound> {
        if self.acc.sections() == 0 {
            return None;
        }
        let radars = self.acc.solve_set();
        let ul = self
            .acc
            .estimates(&radars)
            .into_iter()
            .filter_map(|e| {
                Some((
                    e.key,
                    (e.sigma_s, self.acc.sigma_with_known_biases(&e.key)?),
                ))
            })
            .collect();
        Some(JointBound { radars, ul })
    }
}

/// The Cramér–Rao bounds of every radar term and every aircraft's UL on `segments` (the
/// straight sections an estimate was made from) at `truth`; `None` when the truth's GNSS
/// noise is correlated or unknown, or no section gives information.
pub fn joint_bound(truth: &Truth, segments: &[Segment]) -> Option<JointBound> {
    let mut acc = JointBoundAccumulator::new(truth)?;
    for seg in segments {
        acc.add(truth, seg);
    }
    acc.finish()
}

/// Earth radius for the quantization of the ADS-B position item, m (a bound needs no more).
const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// The CRLB of aircraft `aircraft`'s UL from its reports within `pieces` (start, end; s), in
/// s; `None` when no piece has enough reports to make its information invertible, the
/// aircraft has no ADS-B, or the scenario's GNSS noise is correlated.
pub fn ul_bound(sim: &Simulation, aircraft: usize, pieces: &[(f64, f64)]) -> Option<f64> {
    let s = &sim.scenario;
    let a = sim.aircraft.get(aircraft)?;
    if !a.adsb || s.adsb.gnss_correlation_s > 0.0 {
        return None;
    }
    let plane = s.plane();
    let sites: Vec<PlanePoint> = s
        .radars
        .iter()
        .map(|r| plane.project(&Geodetic::from_degrees(r.lat_deg, r.lon_deg, r.height_m)))
        .collect();
    let lsb_deg = match a.position_item {
        PositionItem::I130 => 180.0 / f64::from(1u32 << 23),
        PositionItem::I131 => 180.0 / f64::from(1u32 << 30),
    };
    let lat = s.system_reference.lat_deg.to_radians();
    let dn = lsb_deg.to_radians() * EARTH_RADIUS_M;
    let de = dn * lat.cos();
    let r_adsb = Matrix2::new(
        s.adsb.gnss_sigma_m.powi(2) + de * de / 12.0,
        0.0,
        0.0,
        s.adsb.gnss_sigma_m.powi(2) + dn * dn / 12.0,
    );
    let r_adsb_inv = r_adsb.try_inverse()?;
    let mut info = 0.0;
    for &(t0, t1) in pieces {
        let tm = 0.5 * (t0 + t1);
        let Some(mid) = a.trajectory.state(tm) else {
            continue;
        };
        let v = Vector2::new(mid.vx_mps, mid.vy_mps);
        let speed = v.norm();
        if speed.is_nan() || speed <= 1.0 {
            continue;
        }
        let mut j = Matrix6::<f64>::zeros();
        let mut add = |dt: f64, adsb: bool, r_inv: &Matrix2<f64>| {
            let mut h = Matrix2x6::<f64>::zeros();
            h[(0, 0)] = 1.0;
            h[(1, 1)] = 1.0;
            h[(0, 2)] = dt;
            h[(1, 3)] = dt;
            if adsb {
                h[(0, 4)] = 1.0;
                h[(1, 5)] = 1.0;
            }
            j += h.transpose() * r_inv * h;
        };
        for r in sim
            .radar_reports
            .iter()
            .filter(|r| r.aircraft == aircraft && r.t_detect_s >= t0 && r.t_detect_s <= t1)
        {
            let (Some(st), Some(site), Some(cfg)) = (
                a.trajectory.state(r.t_detect_s),
                sites.get(r.radar),
                s.radars.get(r.radar),
            ) else {
                continue;
            };
            let d = Vector2::new(st.position.x_m - site.x_m, st.position.y_m - site.y_m);
            let rho = d.norm();
            if rho.is_nan() || rho <= 1.0 {
                continue;
            }
            let u = d / rho;
            let w = Vector2::new(-u.y, u.x);
            let r_plot = u * u.transpose() * cfg.sigma_range_m.powi(2)
                + w * w.transpose() * (rho * cfg.sigma_azimuth_deg.to_radians()).powi(2);
            if let Some(ri) = r_plot.try_inverse() {
                add(r.t_detect_s - tm, false, &ri);
            }
        }
        let mut last_t = f64::NEG_INFINITY;
        for r in sim
            .adsb_reports
            .iter()
            .filter(|r| r.aircraft == aircraft && r.t_report_s >= t0 && r.t_report_s <= t1)
        {
            // reports are in time order; a second station's copy has the same stamp
            if r.t_report_s == last_t {
                continue;
            }
            last_t = r.t_report_s;
            add(r.t_report_s - tm, true, &r_adsb_inv);
        }
        let Some(cov) = j.try_inverse() else {
            continue;
        };
        let cb = cov.fixed_view::<2, 2>(4, 4);
        let along = v / speed;
        let var = (along.transpose() * cb * along)[(0, 0)];
        if var > 0.0 && var.is_finite() {
            info += speed * speed / var;
        }
    }
    (info > 0.0).then(|| 1.0 / info.sqrt())
}
