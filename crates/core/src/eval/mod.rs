//! Evaluation against simulated truth, and the tables and JSON the commands print.

pub mod crlb;
pub mod montecarlo;
pub mod plots;
pub mod tracks;

use serde::Serialize;

use crate::estimate::bias::{RADAR_TERMS, SensorBias, TIME_TERM};
use crate::sim::truth::Truth;

/// One term of one radar, as printed and written to JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BiasRow {
    /// `SAC/SIC`.
    pub sensor: String,
    /// Term name (SI unit in the name).
    pub term: &'static str,
    /// Estimate, SI.
    pub estimate: f64,
    /// σ, SI.
    pub sigma: f64,
    /// Trajectories used.
    pub trajectories: usize,
    /// Truth (time offset: minus the mean over the radars), SI.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<f64>,
    /// Estimate − truth.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<f64>,
    /// Cramér–Rao bound at the truth ([`crlb::joint_bound`]), SI.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crlb: Option<f64>,
}

/// The convention the time offsets are reported in.
pub const TIME_CONVENTION: &str = "time_offset_s has zero mean over the radars: only differences of radar clocks are observable (truth is compared in the same frame: truth minus the mean truth offset over the radars)";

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

/// Rows of every term of every radar, with truth when given.
pub fn bias_rows(biases: &[SensorBias], truth: Option<&Truth>) -> Vec<BiasRow> {
    let mean_t = truth.map(|t| {
        // mean over the radars that were estimated, which is the frame of the estimates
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
    let mut out = Vec::new();
    for b in biases {
        let tr = truth.and_then(|t| t.radars.iter().find(|r| r.id() == b.sensor));
        for (k, term) in RADAR_TERMS.iter().enumerate() {
            let truth_v = tr.map(|r| {
                r.bias.terms()[k]
                    - if k == TIME_TERM {
                        mean_t.unwrap_or(0.0)
                    } else {
                        0.0
                    }
            });
            out.push(BiasRow {
                sensor: b.sensor.to_string(),
                term,
                estimate: b.estimate[k],
                sigma: b.sigma[k],
                trajectories: b.trajectories,
                truth: truth_v,
                error: truth_v.map(|t| b.estimate[k] - t),
                crlb: None,
            });
        }
    }
    out
}

/// Puts the bounds of `bound` beside the rows' σ (rows of a radar or an aircraft it does not
/// know keep none).
pub fn add_bounds(
    bias: &mut [BiasRow],
    latency: &mut [LatencyRow],
    est: &[LatencyEstimate],
    bound: &crlb::JointBound,
) {
    let b = bias_rows(&bound.radars.biases, None);
    for r in bias.iter_mut() {
        r.crlb = b
            .iter()
            .find(|x| x.sensor == r.sensor && x.term == r.term)
            .map(|x| x.sigma);
    }
    for (r, e) in latency.iter_mut().zip(est) {
        r.crlb_s = bound.ul.get(&e.key).map(|u| u.0);
    }
}

/// A term's value in the unit used for display, with the unit.
pub fn display_unit(term: &str, v: f64) -> (f64, &'static str) {
    match term {
        "range_gain" => (v * 1e6, "ppm"),
        "azimuth_bias_rad" | "eccentricity_sin_rad" | "eccentricity_cos_rad" => {
            (v.to_degrees(), "°")
        }
        "time_offset_s" => (v * 1e3, "ms"),
        _ => (v, "m"),
    }
}

/// A text table of bias rows.
pub fn bias_table(title: &str, rows: &[BiasRow]) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(t, "{title}");
    let with_truth = rows.iter().any(|r| r.truth.is_some());
    let with_crlb = rows.iter().any(|r| r.crlb.is_some());
    let _ = write!(
        t,
        "  {:<8} {:<22} {:>12} {:>10}",
        "sensor", "term", "estimate", "σ"
    );
    if with_crlb {
        let _ = write!(t, " {:>10}", "CRLB");
    }
    if with_truth {
        let _ = write!(t, " {:>12} {:>10}", "truth", "error");
    }
    let _ = writeln!(t, "  unit  trajectories");
    for r in rows {
        let (e, unit) = display_unit(r.term, r.estimate);
        let (s, _) = display_unit(r.term, r.sigma);
        let _ = write!(
            t,
            "  {:<8} {:<22} {:>12.4} {:>10.4}",
            r.sensor, r.term, e, s
        );
        if with_crlb {
            match r.crlb {
                Some(c) => {
                    let _ = write!(t, " {:>10.4}", display_unit(r.term, c).0);
                }
                None => {
                    let _ = write!(t, " {:>10}", "-");
                }
            }
        }
        if with_truth {
            match (r.truth, r.error) {
                (Some(tv), Some(ev)) => {
                    let _ = write!(
                        t,
                        " {:>12.4} {:>10.4}",
                        display_unit(r.term, tv).0,
                        display_unit(r.term, ev).0
                    );
                }
                _ => {
                    let _ = write!(t, " {:>12} {:>10}", "-", "-");
                }
            }
        }
        let _ = writeln!(t, "  {unit:<4}  {}", r.trajectories);
    }
    t
}

use std::collections::BTreeMap;

use crate::associate::TrackKey;
use crate::estimate::latency::LatencyEstimate;
use crate::estimate::reference::{ErrorModel, ReferenceTrajectory};
use crate::geo::{PlanePoint, SystemPlane};
use crate::sim::truth::TruthTarget;

/// Along, cross and horizontal error statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ErrorStats {
    /// Points.
    pub n: usize,
    /// RMS along-track error, m.
    pub rms_along_m: f64,
    /// RMS cross-track error, m.
    pub rms_cross_m: f64,
    /// RMS horizontal error, m.
    pub rms_horizontal_m: f64,
    /// Mean along-track error, m (negative: behind the aircraft, i.e. lag).
    pub mean_along_m: f64,
}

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

/// Errors of one kind of reference, split into straight and turning parts.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ReferenceErrors {
    /// Where the truth turns slower than the threshold.
    pub straight: ErrorStats,
    /// Where it turns faster.
    pub turn: ErrorStats,
    /// Everywhere.
    pub all: ErrorStats,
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

/// A digest of reference trajectories, per model and variant: how many, how many points,
/// and the sums of their coordinates — equal for two runs that built the same trajectories
/// (what `survfuse demo` compares between the nodes and `survfuse eval`, without keeping
/// the trajectories).
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct ReferenceDigest {
    /// By `nacp`, `latency`, `nacp_smoothed`, `latency_smoothed`.
    pub by_kind: BTreeMap<String, DigestEntry>,
}

/// One entry of a [`ReferenceDigest`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct DigestEntry {
    /// Trajectories (track pieces).
    pub trajectories: u64,
    /// Points.
    pub points: u64,
    /// Σ x, m.
    pub sum_x_m: f64,
    /// Σ y, m.
    pub sum_y_m: f64,
}

impl ReferenceDigest {
    /// Adds a trajectory.
    pub fn add(&mut self, r: &ReferenceTrajectory) {
        let kind = format!(
            "{}{}",
            r.model.name(),
            if r.smoothed { "_smoothed" } else { "" }
        );
        let e = self.by_kind.entry(kind).or_default();
        e.trajectories += 1;
        for p in &r.points {
            e.points += 1;
            e.sum_x_m += p.x_m;
            e.sum_y_m += p.y_m;
        }
    }

    /// Trajectories in all.
    pub fn trajectories(&self) -> u64 {
        self.by_kind.values().map(|e| e.trajectories).sum()
    }
}

/// One aircraft's UL against truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LatencyRow {
    /// Mode S address, 6 hex digits.
    pub target_address: String,
    /// Callsign.
    pub callsign: Option<String>,
    /// Estimate, s (> 0: reported position behind the aircraft).
    pub estimate_s: f64,
    /// σ, s.
    pub sigma_s: f64,
    /// Time covered by the pieces used, s.
    pub coverage_s: f64,
    /// Truth in the radars' mean-clock frame: UL_truth − mean radar truth time offset, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth_s: Option<f64>,
    /// Estimate − truth, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_s: Option<f64>,
    /// Cramér–Rao bound at the truth, radar biases unknown ([`crlb::joint_bound`]), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crlb_s: Option<f64>,
}

/// UL rows, with truth when given.
pub fn latency_rows(est: &[LatencyEstimate], truth: Option<&Truth>) -> Vec<LatencyRow> {
    let dt = truth.map_or(0.0, |t| t.mean_radar_time_offset_s());
    est.iter()
        .map(|l| {
            let tr = truth
                .and_then(|t| truth_target(t, &l.key))
                .map(|t| t.info.latency_s - dt);
            LatencyRow {
                target_address: l
                    .address
                    .map_or_else(|| l.key.to_string(), |a| format!("{a:06X}")),
                callsign: l.callsign.clone(),
                estimate_s: l.latency_s,
                sigma_s: l.sigma_s,
                coverage_s: l.pieces.iter().map(|p| p.t_end_s - p.t_start_s).sum(),
                truth_s: tr,
                error_s: tr.map(|t| l.latency_s - t),
                crlb_s: None,
            }
        })
        .collect()
}
