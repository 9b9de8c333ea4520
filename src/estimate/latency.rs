//! ADS-B uncompensated latency (UL) per aircraft (thesis 3.4.2.3, §4 step 9 of the design).
//!
//! Radar plots are corrected with the sensor biases (range, gain, azimuth, eccentricity
//! removed from the position; the time offset removed from the time stamp), then fused with
//! the aircraft's ADS-B reports in the augmented filter [x y vx vy | bx by]: corrected plots
//! with H = [H_pos 0] and R = P_transf (3.69–3.72), ADS-B reports with H = [H_pos I₂] and the
//! new model's R. The final ADS-B bias is rotated to along/cross track with the section's
//! track angle, and UL = −bias_LT/|v| (UL > 0: the reported position is older than its time
//! stamp, so it lies behind the aircraft), σ_UL = σ_LT/|v|. Long sections are split into
//! pieces and the pieces combined by the inverse-variance weighted mean.
//!
//! UL is relative to the radars' mean clock (their time offsets have zero mean): compare
//! with truth as UL_truth − mean of the radars' truth time offsets.

use std::collections::BTreeMap;

use super::adsb::LatencyModel;
use super::bias::SensorBias;
use super::cv::{self, Sample};
use super::kalman::{AugmentedKf, Row2, Update};
use super::noise::RadarNoise;
use crate::associate::{Segment, TrackKey};
use crate::asterix::item::DataSourceId;
use crate::geo::PlanePoint;
use crate::report::{Observation, Report};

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PieceLatency {
    /// Start, s.
    pub t_start_s: f64,
    /// End, s.
    pub t_end_s: f64,
    /// UL, s.
    pub latency_s: f64,
    /// σ, s.
    pub sigma_s: f64,
    /// Cross-track bias, m (should be ≈ 0).
    pub cross_track_m: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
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
    /// σ, s.
    pub sigma_s: f64,
    /// The pieces it combines.
    pub pieces: Vec<PieceLatency>,
    /// ADS-B sensors seen.
    pub adsb_sensors: Vec<DataSourceId>,
}

/// A radar plot corrected with its radar's biases: position and time.
pub fn correct_plot(r: &Report, biases: &BTreeMap<DataSourceId, SensorBias>) -> Option<Report> {
    let Observation::Radar(o) = &r.obs else {
        return Some(*r);
    };
    let b = biases.get(&r.sensor)?;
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
    Some(out)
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

/// The UL of one piece (its reports already bias-corrected), or None if too little data.
fn piece_latency(
    reports: &[Report],
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &LatencyParams,
) -> Option<PieceLatency> {
    let radar: Vec<&Report> = reports
        .iter()
        .filter(|r| r.is_radar() && noise.contains_key(&r.sensor))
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
    let run = cv::run(
        &ms,
        &cv::CvOptions {
            sigma_accel_mps2: 0.05,
            ..Default::default()
        },
        None,
    );
    let sm = cv::smooth(&run);
    let n = sm.len() as f64;
    let v = [
        sm.iter().map(|s| s.0[2]).sum::<f64>() / n,
        sm.iter().map(|s| s.0[3]).sum::<f64>() / n,
    ];
    let speed = v[0].hypot(v[1]);
    if speed.is_nan() || speed <= 10.0 {
        return None;
    }
    let alpha = v[0].atan2(v[1]);
    let sigma_t = along_track_sigma_s(&adsb, alpha, speed);
    let mut all: Vec<&Report> = radar.iter().chain(adsb.iter()).copied().collect();
    all.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let first = all.first()?;
    let mut kf = AugmentedKf::new(
        vec![first.position.x_m, first.position.y_m, v[0], v[1], 0.0, 0.0],
        &[1e6, 1e6, 25.0, 25.0, 500.0f64.powi(2), 500.0f64.powi(2)],
    );
    let mut t_prev = first.t_s;
    let mut rows = Row2 {
        h: [Vec::with_capacity(2), Vec::with_capacity(2)],
    };
    for r in &all {
        let cov = match &r.obs {
            Observation::Radar(o) => {
                let Some(nz) = noise.get(&r.sensor) else {
                    continue;
                };
                rows.h[0] = vec![(0, 1.0)];
                rows.h[1] = vec![(1, 1.0)];
                nz.plane_covariance(o)
            }
            Observation::Adsb(o) => {
                rows.h[0] = vec![(0, 1.0), (4, 1.0)];
                rows.h[1] = vec![(1, 1.0), (5, 1.0)];
                p.model.covariance(o, v, sigma_t)
            }
        };
        kf.predict(r.t_s - t_prev, p.sigma_accel_mps2);
        t_prev = t_prev.max(r.t_s);
        let _: Update = kf.update([r.position.x_m, r.position.y_m], &rows, cov, p.gate_chi2);
    }
    let (bx, by) = (kf.x[4], kf.x[5]);
    let (lt, xt) = cv::to_along_cross(alpha, bx, by);
    let (s, c) = alpha.sin_cos();
    // Var(LT) = [s c] P_b [s c]ᵀ
    let var_lt = s * s * kf.cov(4, 4) + 2.0 * s * c * kf.cov(4, 5) + c * c * kf.cov(5, 5);
    let latency = -lt / speed;
    let sigma = var_lt.max(0.0).sqrt() / speed;
    (latency.is_finite() && sigma.is_finite()).then_some(PieceLatency {
        t_start_s: all.first()?.t_s,
        t_end_s: all.last()?.t_s,
        latency_s: latency,
        sigma_s: sigma,
        cross_track_m: xt,
        speed_mps: speed,
    })
}

/// Pieces, address, callsign and ADS-B sensors of one aircraft, while accumulating.
type Accumulated = (
    Vec<PieceLatency>,
    Option<u32>,
    Option<String>,
    Vec<DataSourceId>,
);

/// The UL of every aircraft with ADS-B reports in `segments`.
pub fn estimate(
    segments: &[Segment],
    biases: &[SensorBias],
    noise: &BTreeMap<DataSourceId, RadarNoise>,
    p: &LatencyParams,
) -> Vec<LatencyEstimate> {
    let by_id: BTreeMap<DataSourceId, SensorBias> =
        biases.iter().map(|b| (b.sensor, b.clone())).collect();
    let mut per_key: BTreeMap<TrackKey, Accumulated> = BTreeMap::new();
    for seg in segments {
        if !seg.reports.iter().any(|r| !r.is_radar()) {
            continue;
        }
        let corrected: Vec<Report> = seg
            .reports
            .iter()
            .filter_map(|r| correct_plot(r, &by_id))
            .collect();
        let dur = seg.duration_s();
        let n_pieces = ((dur / p.piece_s).round() as usize).max(1);
        let len = dur / n_pieces as f64;
        let entry = per_key
            .entry(seg.key)
            .or_insert_with(|| (Vec::new(), None, None, Vec::new()));
        for r in &seg.reports {
            if entry.1.is_none() {
                entry.1 = r.address;
            }
            if entry.2.is_none() {
                entry.2 = r.callsign.map(|c| c.trimmed());
            }
            if !r.is_radar() && !entry.3.contains(&r.sensor) {
                entry.3.push(r.sensor);
            }
        }
        for k in 0..n_pieces {
            let (a, b) = (
                seg.t_start_s + len * k as f64,
                seg.t_start_s + len * (k + 1) as f64,
            );
            if b - a < p.min_piece_s {
                continue;
            }
            let piece: Vec<Report> = corrected
                .iter()
                .filter(|r| r.t_s >= a && r.t_s <= b)
                .copied()
                .collect();
            if let Some(pl) = piece_latency(&piece, noise, p) {
                entry.0.push(pl);
            }
        }
    }
    per_key
        .into_iter()
        .filter_map(|(key, (pieces, address, callsign, mut adsb_sensors))| {
            let (num, den) =
                pieces
                    .iter()
                    .filter(|p| p.sigma_s > 0.0)
                    .fold((0.0, 0.0), |(n, d), p| {
                        (
                            n + p.latency_s / p.sigma_s.powi(2),
                            d + 1.0 / p.sigma_s.powi(2),
                        )
                    });
            if den <= 0.0 {
                return None;
            }
            adsb_sensors.sort();
            Some(LatencyEstimate {
                key,
                address,
                callsign,
                latency_s: num / den,
                sigma_s: (1.0 / den).sqrt(),
                pieces,
                adsb_sensors,
            })
        })
        .collect()
}
