//! Evaluation against simulated truth: the truth's columns of the [`crate::results`], the
//! reference trajectories' errors, the tables the commands print ([`tables`]).

pub mod crlb;
pub mod montecarlo;
pub mod plots;
pub mod run;
pub mod tables;
pub mod tracks;

use crate::estimate::bias::{BiasTerm, SensorBias, TIME_TERM};
use crate::results::{AircraftLatency, BiasMethod, RadarBias, RadarBiases, TermEstimate};
pub use crate::results::{ErrorStats, ReferenceErrors};
use crate::sim::truth::Truth;

pub use crate::results::TIME_CONVENTION;

/// The true radar biases of a simulation in the frame of the estimates (time offsets minus
/// their mean over the radars), σ zero: what the UL would rest on if the biases were known
/// ([`LatencyEstimate::at`]).
pub fn true_biases(truth: &Truth) -> crate::estimate::bias::BiasSet {
    let dt = truth.mean_radar_time_offset_s();
    crate::estimate::bias::BiasSet::diagonal(
        truth
            .radars
            .iter()
            .map(|r| {
                let mut estimate = r.bias.terms();
                estimate[TIME_TERM] -= dt;
                SensorBias {
                    sensor: r.id(),
                    estimate,
                    sigma: [0.0; 6],
                    trajectories: 0,
                }
            })
            .collect(),
    )
}

/// Every radar's biases as results, with the truth's columns when given.
pub fn radar_biases(
    method: BiasMethod,
    biases: &[SensorBias],
    truth: Option<&Truth>,
) -> RadarBiases {
    // the mean over the radars that were estimated: the frame of the estimates
    let mean_t = truth.map(|t| {
        let ts: Vec<f64> = biases
            .iter()
            .filter_map(|b| {
                t.radars
                    .iter()
                    .find(|r| r.id() == b.sensor)
                    .map(|r| r.bias.time_offset_s)
            })
            .collect();
        if ts.is_empty() {
            0.0
        } else {
            ts.iter().sum::<f64>() / ts.len() as f64
        }
    });
    let radars = biases
        .iter()
        .map(|b| {
            let tr = truth.and_then(|t| t.radars.iter().find(|r| r.id() == b.sensor));
            let terms = BiasTerm::ALL
                .iter()
                .map(|&term| {
                    let k = term.index();
                    let truth_v = tr.map(|r| {
                        r.bias.terms()[k]
                            - if k == TIME_TERM {
                                mean_t.unwrap_or(0.0)
                            } else {
                                0.0
                            }
                    });
                    TermEstimate {
                        term,
                        estimate: b.estimate[k],
                        sigma: b.sigma[k],
                        truth: truth_v,
                        error: truth_v.map(|t| b.estimate[k] - t),
                        crlb: None,
                    }
                })
                .collect();
            RadarBias {
                sensor: b.sensor,
                trajectories: b.trajectories as u64,
                terms,
                noise: None,
            }
        })
        .collect();
    RadarBiases {
        method,
        is_final: true,
        radars,
        covariance: Vec::new(),
    }
}

/// Puts the bounds of `bound` beside the estimates' σ (a radar or an aircraft it does not
/// know keeps none).
pub fn add_bounds(
    bias: &mut RadarBiases,
    latency: &mut [AircraftLatency],
    bound: &crlb::JointBound,
) {
    for r in &mut bias.radars {
        let b = bound.radars.biases.iter().find(|b| b.sensor == r.sensor);
        for t in &mut r.terms {
            t.crlb = b.map(|b| b.sigma[t.term.index()]);
        }
    }
    for l in latency {
        l.crlb_s = bound.ul.get(&l.target).map(|u| u.0);
    }
}

/// A term's value in the unit used for display, with the unit.
pub fn display_unit(term: BiasTerm, v: f64) -> (f64, &'static str) {
    match term {
        BiasTerm::RangeGain => (v * 1e6, "ppm"),
        BiasTerm::AzimuthBias | BiasTerm::EccentricitySin | BiasTerm::EccentricityCos => {
            (v.to_degrees(), "°")
        }
        BiasTerm::TimeOffset => (v * 1e3, "ms"),
        BiasTerm::RangeBias => (v, "m"),
    }
}

use std::collections::BTreeMap;

use crate::associate::TrackKey;
use crate::estimate::latency::LatencyEstimate;
use crate::estimate::reference::{ErrorModel, ReferenceTrajectory};
use crate::geo::{PlanePoint, SystemPlane};
use crate::sim::truth::TruthTarget;

#[derive(Debug, Clone, Copy, Default)]
struct Acc {
    n: usize,
    sa: f64,
    sc: f64,
    sh: f64,
    ma: f64,
}

impl Acc {
    fn add(&mut self, along: f64, cross: f64) {
        self.n += 1;
        self.sa += along * along;
        self.sc += cross * cross;
        self.sh += along * along + cross * cross;
        self.ma += along;
    }
    fn stats(&self) -> ErrorStats {
        if self.n == 0 {
            return ErrorStats::default();
        }
        let n = self.n as f64;
        ErrorStats {
            n: self.n,
            rms_along_m: (self.sa / n).sqrt(),
            rms_cross_m: (self.sc / n).sqrt(),
            rms_horizontal_m: (self.sh / n).sqrt(),
            mean_along_m: self.ma / n,
        }
    }
}

/// Evaluation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalParams {
    /// A truth turn rate above this is a turn, rad/s.
    pub turn_threshold_rad_s: f64,
}

impl Default for EvalParams {
    fn default() -> Self {
        EvalParams {
            turn_threshold_rad_s: 0.25f64.to_radians(),
        }
    }
}

/// The truth aircraft a track belongs to.
pub fn truth_target<'a>(truth: &'a Truth, key: &TrackKey) -> Option<&'a TruthTarget> {
    match key {
        TrackKey::Address(a) => truth.by_address(*a),
        TrackKey::Mode3A(code, _) => {
            let c = format!("{code:04o}");
            truth
                .aircraft
                .iter()
                .find(|t| t.address.is_none() && t.info.mode_3a == c)
        }
    }
}

/// Maps truth plane points into the evaluation plane (identity when they agree).
pub fn to_plane(truth_plane: &SystemPlane, plane: &SystemPlane, p: &PlanePoint) -> PlanePoint {
    if truth_plane.reference == plane.reference {
        *p
    } else {
        plane.project(&truth_plane.unproject(p, 0.0))
    }
}

/// Reference errors against truth accumulated piece by piece, by (model, smoothed), over
/// the aircraft with ADS-B (for the others both models are the same radar-only filter).
/// Reference times are on the radars' mean clock, so the truth is read at t − (mean radar
/// time offset).
#[derive(Debug, Clone)]
pub struct ReferenceScorer<'a> {
    truth: &'a Truth,
    tplane: SystemPlane,
    plane: SystemPlane,
    dt: f64,
    p: EvalParams,
    acc: BTreeMap<(ErrorModel, bool), (Acc, Acc, Acc)>,
}

impl<'a> ReferenceScorer<'a> {
    /// A scorer against `truth`, for references in `plane`.
    pub fn new(truth: &'a Truth, plane: &SystemPlane, p: &EvalParams) -> Self {
        ReferenceScorer {
            truth,
            tplane: truth.plane(),
            plane: *plane,
            dt: truth.mean_radar_time_offset_s(),
            p: *p,
            acc: BTreeMap::new(),
        }
    }

    /// Scores one reference trajectory.
    pub fn add(&mut self, r: &ReferenceTrajectory) {
        if r.adsb_reports == 0 {
            return;
        }
        let Some(t) = truth_target(self.truth, &r.key) else {
            return;
        };
        let e = self.acc.entry((r.model, r.smoothed)).or_default();
        for pt in &r.points {
            let Some(st) = t.trajectory.state(pt.t_s - self.dt) else {
                continue;
            };
            let tp = to_plane(&self.tplane, &self.plane, &st.position);
            let (ex, ey) = (pt.x_m - tp.x_m, pt.y_m - tp.y_m);
            let (along, cross) = crate::estimate::cv::to_along_cross(st.track_rad, ex, ey);
            if st.turn_rate_rad_s.abs() > self.p.turn_threshold_rad_s {
                e.1.add(along, cross);
            } else {
                e.0.add(along, cross);
            }
            e.2.add(along, cross);
        }
    }

    /// The errors so far.
    pub fn errors(&self) -> BTreeMap<(ErrorModel, bool), ReferenceErrors> {
        self.acc
            .iter()
            .map(|(k, (s, t, a))| {
                (
                    *k,
                    ReferenceErrors {
                        straight: s.stats(),
                        turn: t.stats(),
                        all: a.stats(),
                    },
                )
            })
            .collect()
    }
}

/// Reference errors against truth, by (model, smoothed) (a [`ReferenceScorer`] given every
/// reference).
pub fn reference_errors(
    refs: &[ReferenceTrajectory],
    truth: &Truth,
    plane: &SystemPlane,
    p: &EvalParams,
) -> BTreeMap<(ErrorModel, bool), ReferenceErrors> {
    let mut s = ReferenceScorer::new(truth, plane, p);
    for r in refs {
        s.add(r);
    }
    s.errors()
}

/// Every aircraft's UL as results, with the truth's columns when given.
pub fn aircraft_latencies(est: &[LatencyEstimate], truth: Option<&Truth>) -> Vec<AircraftLatency> {
    let dt = truth.map_or(0.0, |t| t.mean_radar_time_offset_s());
    est.iter()
        .map(|l| {
            let tr = truth
                .and_then(|t| truth_target(t, &l.key))
                .map(|t| t.info.latency_s - dt);
            AircraftLatency {
                target: l.key,
                callsign: l.callsign.clone(),
                latency_s: l.latency_s,
                sigma_s: l.sigma_s,
                coverage_s: l.coverage_s(),
                pieces: l.pieces.len() as u32,
                truth_s: tr,
                error_s: tr.map(|t| l.latency_s - t),
                crlb_s: None,
            }
        })
        .collect()
}
