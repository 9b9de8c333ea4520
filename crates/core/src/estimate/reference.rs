//! Reference trajectories (thesis §4.2; step 11 of the book's method page,
//! `docs/src/method.md`): the bias-corrected radar plots and the ADS-B reports of one aircraft
//! fused in the 4-state CV filter, once per ADS-B error model:
//!
//! - [`ErrorModel::Nacp`], the current model: ADS-B as reported, R = σ(NACp)²·I;
//! - [`ErrorModel::Latency`], the new model: ADS-B moved forward by v·UL (the aircraft's
//!   estimated uncompensated latency), R = P_q + P_nav + P_LT.
//!
//! The thesis' filter is the baseline; an RTS smoother over the same run is the
//! improvement, and both are reported so that the gain is measured. The whole track is used,
//! turns included: turns are where the models differ.

use std::collections::BTreeMap;

use nalgebra::{Matrix2, Vector2};

use super::adsb::{LatencyModel, NacpModel};
use super::bias::SensorBias;
use super::cv::{self, Measurement};
use super::latency::{LatencyEstimate, along_track_sigma_s, correct_plot};
use super::noise::RadarNoise;
use super::screen::{GrossErrorLimits, screen_gross_errors};
use crate::associate::{Track, TrackKey};
use crate::report::{Observation, Report};
use survfuse_asterix::item::DataSourceId;

/// The ADS-B error model of a reference trajectory.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ErrorModel {
    /// The current model (NACp).
    Nacp,
    /// The new model (latency corrected).
    Latency,
}

impl ErrorModel {
    /// Its name in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            ErrorModel::Nacp => "nacp",
            ErrorModel::Latency => "latency",
        }
    }
}

display_by_name!(ErrorModel);

impl std::str::FromStr for ErrorModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "nacp" => Ok(ErrorModel::Nacp),
            "latency" => Ok(ErrorModel::Latency),
            other => Err(format!(
                "unknown ADS-B error model '{other}' (nacp or latency)"
            )),
        }
    }
}

/// One point of a reference trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// Time (the radars' mean clock), s.
    pub t_s: f64,
    /// Position.
    pub x_m: f64,
    /// Position.
    pub y_m: f64,
    /// Velocity.
    pub vx_mps: f64,
    /// Velocity.
    pub vy_mps: f64,
    /// Position σ (x), m.
    pub sigma_x_m: f64,
    /// Position σ (y), m.
    pub sigma_y_m: f64,
}

/// A reference trajectory: one piece of an aircraft's track with one model and variant.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceTrajectory {
    /// The aircraft.
    pub key: TrackKey,
    /// Its ADS-B error model.
    pub model: ErrorModel,
    /// RTS-smoothed (else the filter, the thesis' baseline).
    pub smoothed: bool,
    /// Which track of the target (see [`crate::stream::TrackPiece::instance`]).
    pub instance: u64,
    /// Index of the piece within its track (0 for a whole track).
    pub piece: u32,
    /// Whether it is the last piece of its track.
    pub last: bool,
    /// The points, one per report used.
    pub points: Vec<ReferencePoint>,
    /// UL applied (latency model), s.
    pub latency_s: f64,
    /// ADS-B reports it fused.
    pub adsb_reports: usize,
}

/// Parameters of reference reconstruction.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceParams {
    /// Acceleration σ of the CV model, m/s² (turns need room: a coordinated turn at 3°/s
    /// and 230 m/s has 12 m/s² of centripetal acceleration).
    pub sigma_accel_mps2: f64,
    /// The current model's table.
    pub nacp: NacpModel,
    /// The new model.
    pub latency: LatencyModel,
    /// Innovation gate. Off by default: with a model as confident as NACp 10 (σ 1 m), a
    /// gate rejects the reports of a turn and the filter never recovers.
    pub gate_chi2: f64,
    /// Gross errors are screened out first, whatever the model's confidence.
    pub gross_errors: GrossErrorLimits,
}

impl Default for ReferenceParams {
    fn default() -> Self {
        ReferenceParams {
            sigma_accel_mps2: 6.0,
            nacp: NacpModel::default(),
            latency: LatencyModel::default(),
            gate_chi2: f64::INFINITY,
            gross_errors: GrossErrorLimits::default(),
        }
    }
}

fn m2(c: [[f64; 2]; 2]) -> Matrix2<f64> {
    Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1])
}

/// Velocity of the ADS-B track at each ADS-B report, by central differences over ±2 reports.
fn adsb_velocities(adsb: &[&Report]) -> Vec<[f64; 2]> {
    (0..adsb.len())
        .map(|i| {
            let (a, b) = (
                i.saturating_sub(2),
                (i + 2).min(adsb.len().saturating_sub(1)),
            );
            let dt = adsb[b].t_s - adsb[a].t_s;
            if dt > 0.0 {
                [
                    (adsb[b].position.x_m - adsb[a].position.x_m) / dt,
                    (adsb[b].position.y_m - adsb[a].position.y_m) / dt,
                ]
            } else {
                [0.0, 0.0]
            }
        })
        .collect()
}

/// The state a model's filter ended a piece with.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Carry {
    t_s: f64,
    x: nalgebra::Vector4<f64>,
    p: nalgebra::Matrix4<f64>,
}

/// Reference trajectories of one track built piece by piece, as the track's reports come in:
/// each model's filter carries its state from one piece to the next (so the filter's output
/// is the one it would give on the whole track with the same corrections), and each piece is
/// smoothed on its own (the RTS smoother's future ends with the piece).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceBuilder {
    key: TrackKey,
    instance: u64,
    carry: [Option<Carry>; 2],
    /// The last ADS-B reports of the previous piece, for velocities at the piece's start.
    tail: Vec<Report>,
    pieces: u32,
    /// Reports the gross-error screen left out.
    pub screened: u64,
}

impl ReferenceBuilder {
    /// A builder for track `instance` of target `key`.
    pub fn new(key: TrackKey, instance: u64) -> Self {
        ReferenceBuilder {
            key,
            instance,
            carry: [None, None],
            tail: Vec::new(),
            pieces: 0,
            screened: 0,
        }
    }

    /// Pieces built so far.
    pub fn pieces(&self) -> u32 {
        self.pieces
    }

    /// Builds the next piece from its reports (time-sorted) for both models: filtered and
    /// smoothed, NACp then latency.
    pub fn push(
        &mut self,
        reports: &[Report],
        biases: &[SensorBias],
        noise: &BTreeMap<DataSourceId, RadarNoise>,
        latency: Option<&LatencyEstimate>,
        last: bool,
        p: &ReferenceParams,
    ) -> Vec<ReferenceTrajectory> {
        let by_id: BTreeMap<DataSourceId, SensorBias> =
            biases.iter().map(|b| (b.sensor, b.clone())).collect();
        let keep = screen_gross_errors(reports, &p.gross_errors);
        let dropped = keep.iter().filter(|k| !**k).count();
        self.screened += dropped as u64;
        let screened: Vec<Report>;
        let reports = if dropped == 0 {
            reports
        } else {
            screened = reports
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(r, _)| *r)
                .collect();
            &screened
        };
        let mut out = Vec::with_capacity(4);
        for (mi, model) in [ErrorModel::Nacp, ErrorModel::Latency]
            .into_iter()
            .enumerate()
        {
            if let Some((f, s, carry)) = self.piece(
                reports,
                &by_id,
                noise,
                latency,
                model,
                self.carry[mi],
                last,
                p,
            ) {
                self.carry[mi] = Some(carry);
                out.push(f);
                out.push(s);
            }
        }
        let adsb: Vec<&Report> = self
            .tail
            .iter()
            .chain(reports.iter().filter(|r| !r.is_radar()))
            .collect();
        self.tail = adsb[adsb.len().saturating_sub(2)..]
            .iter()
            .map(|r| **r)
            .collect();
        if !out.is_empty() {
            self.pieces += 1;
        }
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn piece(
        &self,
        reports: &[Report],
        by_id: &BTreeMap<DataSourceId, SensorBias>,
        noise: &BTreeMap<DataSourceId, RadarNoise>,
        latency: Option<&LatencyEstimate>,
        model: ErrorModel,
        carry: Option<Carry>,
        last: bool,
        p: &ReferenceParams,
    ) -> Option<(ReferenceTrajectory, ReferenceTrajectory, Carry)> {
        let ul = latency.map_or(0.0, |l| l.latency_s);
        // the previous piece's last ADS-B reports give the velocities at this one's start
        let n_tail = self.tail.len();
        let adsb: Vec<&Report> = self
            .tail
            .iter()
            .chain(reports.iter().filter(|r| !r.is_radar()))
            .collect();
        let vel = adsb_velocities(&adsb);
        let own = &vel[n_tail.min(vel.len())..];
        let own_adsb = &adsb[n_tail.min(adsb.len())..];
        let (speed, alpha) = {
            let n = own.len().max(1) as f64;
            let v = own
                .iter()
                .fold([0.0, 0.0], |a, v| [a[0] + v[0] / n, a[1] + v[1] / n]);
            (v[0].hypot(v[1]), v[0].atan2(v[1]))
        };
        let sigma_t = if model == ErrorModel::Latency {
            along_track_sigma_s(own_adsb, alpha, speed)
        } else {
            0.0
        };
        let mut ms: Vec<Measurement> = Vec::with_capacity(reports.len());
        let mut ai = 0usize;
        for r in reports {
            match &r.obs {
                Observation::Radar(o) => {
                    let (Some(c), Some(nz)) = (correct_plot(r, by_id), noise.get(&r.sensor)) else {
                        continue;
                    };
                    if !by_id.contains_key(&r.sensor) {
                        continue;
                    }
                    ms.push(Measurement {
                        t_s: c.t_s,
                        z: Vector2::new(c.position.x_m, c.position.y_m),
                        r: m2(nz.plane_covariance(o)),
                    });
                }
                Observation::Adsb(o) => {
                    let v = own.get(ai).copied().unwrap_or([0.0, 0.0]);
                    ai += 1;
                    let (z, cov) = match model {
                        ErrorModel::Nacp => (
                            Vector2::new(r.position.x_m, r.position.y_m),
                            p.nacp.covariance(o),
                        ),
                        ErrorModel::Latency => (
                            Vector2::new(r.position.x_m + v[0] * ul, r.position.y_m + v[1] * ul),
                            p.latency.covariance(o, v, sigma_t),
                        ),
                    };
                    ms.push(Measurement {
                        t_s: r.t_s,
                        z,
                        r: m2(cov),
                    });
                }
            }
        }
        ms.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        let start = match carry {
            Some(c) => {
                if ms.is_empty() {
                    return None;
                }
                cv::Start::Carry {
                    t_s: c.t_s,
                    x: c.x,
                    p: c.p,
                }
            }
            None => {
                if ms.len() < 3 {
                    return None;
                }
                // initial velocity from the first two measurements a few seconds apart
                cv::Start::First(
                    ms.iter()
                        .find(|m| m.t_s - ms[0].t_s >= 4.0)
                        .map(|m| (m.z - ms[0].z) / (m.t_s - ms[0].t_s)),
                )
            }
        };
        let run = cv::run_from(
            &ms,
            &cv::CvOptions {
                sigma_accel_mps2: p.sigma_accel_mps2,
                sigma_velocity0_mps: 30.0,
                gate_chi2: p.gate_chi2,
            },
            start,
        );
        let end = run.last()?;
        let carry = Carry {
            t_s: end.t_s.max(carry.map_or(f64::MIN, |c| c.t_s)),
            x: end.x,
            p: end.p,
        };
        let smooth = cv::smooth(&run);
        let point =
            |t: f64, x: &nalgebra::Vector4<f64>, c: &nalgebra::Matrix4<f64>| ReferencePoint {
                t_s: t,
                x_m: x[0],
                y_m: x[1],
                vx_mps: x[2],
                vy_mps: x[3],
                sigma_x_m: c[(0, 0)].max(0.0).sqrt(),
                sigma_y_m: c[(1, 1)].max(0.0).sqrt(),
            };
        let make = |smoothed: bool, points: Vec<ReferencePoint>| ReferenceTrajectory {
            key: self.key,
            model,
            smoothed,
            instance: self.instance,
            piece: self.pieces,
            last,
            points,
            latency_s: ul,
            adsb_reports: own_adsb.len(),
        };
        let filtered = make(
            false,
            run.iter().map(|s| point(s.t_s, &s.x, &s.p)).collect(),
        );
        let smoothed = make(
            true,
            run.iter()
                .zip(&smooth)
                .map(|(s, (x, c))| point(s.t_s, x, c))
                .collect(),
        );
        Some((filtered, smoothed, carry))
    }
}

/// Builds the filtered and smoothed reference trajectories of a whole `track` for `model`
/// (a [`ReferenceBuilder`] given the track as one piece).
pub fn build(
    track: &Track,
    biases: &[SensorBias],
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    latency: Option<&LatencyEstimate>,
    model: ErrorModel,
    p: &ReferenceParams,
) -> Option<(ReferenceTrajectory, ReferenceTrajectory)> {
    let b = ReferenceBuilder::new(track.key, 0);
    let by_id: BTreeMap<DataSourceId, SensorBias> =
        biases.iter().map(|b| (b.sensor, b.clone())).collect();
    b.piece(&track.reports, &by_id, noise, latency, model, None, true, p)
        .map(|(f, s, _)| (f, s))
}
