//! Radar noise estimation (thesis 3.6–3.25): each radar's range and azimuth variances from
//! the difference between each plot and the interpolation of its neighbours (same target,
//! same radar, inside straight sections), plus floor terms; then P_slant = diag(σρ², σθ², σh²)
//! and its projection to the plane with the Jacobian ("transf", 3.24–3.25).
//!
//! Two departures from the thesis, both measured against it in the tests:
//! - the neighbour residual Δ = x_u − interp(x_{u−1}, x_{u+1}) has variance
//!   σ²(1 + (1 − a)² + a²) (1.5σ² for even spacing), so each Δ² is divided by that factor
//!   ([`ResidualForm::Corrected`]; the thesis' plain mean is [`ResidualForm::Thesis`]);
//! - the mean of Δ² is taken after discarding residuals beyond 5 robust σ (from the median
//!   absolute deviation), so that a few gross outliers do not inflate the noise.
//!
//! The slant range is used directly (the thesis projects with √(ρ² − h²) first; at constant
//! level that changes nothing but the flat-earth error).

use std::collections::BTreeMap;

use super::cv::{ResidualForm, residual_factor};
use crate::associate::Segment;
use crate::asterix::item::{DataSourceId, FT_M};
use crate::report::{Observation, RadarObs};

/// Height σ of Mode C, m (thesis 3.20: 25 ft).
pub const HEIGHT_SIGMA_M: f64 = 25.0 * FT_M;

/// A radar's noise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RadarNoise {
    /// Range σ, m.
    pub sigma_range_m: f64,
    /// Azimuth σ, rad.
    pub sigma_azimuth_rad: f64,
    /// Height σ, m.
    pub sigma_height_m: f64,
    /// Residuals used.
    pub samples: usize,
}

impl RadarNoise {
    /// P_transf: the plot's covariance in the plane, [[xx, xy], [xy, yy]].
    pub fn plane_covariance(&self, o: &RadarObs) -> [[f64; 2]; 2] {
        let (sr, sa, sh) = (
            self.sigma_range_m.powi(2),
            self.sigma_azimuth_rad.powi(2),
            self.sigma_height_m.powi(2),
        );
        let c = |i: usize, j: usize| {
            o.d_range[i] * o.d_range[j] * sr
                + o.d_azimuth[i] * o.d_azimuth[j] * sa
                + o.d_height[i] * o.d_height[j] * sh
        };
        [[c(0, 0), c(0, 1)], [c(1, 0), c(1, 1)]]
    }
}

/// Options of the noise estimation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseOptions {
    /// Residual form.
    pub form: ResidualForm,
    /// Range variance added (the thesis' "Range_var"), m².
    pub range_floor_m2: f64,
    /// Azimuth variance added (the thesis' "Azim_var"), rad².
    pub azimuth_floor_rad2: f64,
    /// Neighbours further apart than this many seconds are not used.
    pub max_spacing_s: f64,
}

impl Default for NoiseOptions {
    fn default() -> Self {
        NoiseOptions {
            form: ResidualForm::Corrected,
            range_floor_m2: 1.0,
            azimuth_floor_rad2: 1e-10,
            max_spacing_s: 30.0,
        }
    }
}

fn robust_mean_square(v: &mut [f64]) -> Option<f64> {
    // v holds Δ²/factor; robust scale from the median of |Δ|
    if v.is_empty() {
        return None;
    }
    let mut abs: Vec<f64> = v.iter().map(|x| x.sqrt()).collect();
    abs.sort_by(f64::total_cmp);
    let med = abs[abs.len() / 2];
    let sigma = 1.4826 * med;
    let limit = (5.0 * sigma).powi(2);
    let kept: Vec<f64> = v
        .iter()
        .copied()
        .filter(|x| *x <= limit || sigma == 0.0)
        .collect();
    (!kept.is_empty()).then(|| kept.iter().sum::<f64>() / kept.len() as f64)
}

/// Estimates every radar's noise from the radar plots of `segments`.
pub fn estimate(segments: &[Segment], o: &NoiseOptions) -> BTreeMap<DataSourceId, RadarNoise> {
    let mut range: BTreeMap<DataSourceId, Vec<f64>> = BTreeMap::new();
    let mut azimuth: BTreeMap<DataSourceId, Vec<f64>> = BTreeMap::new();
    for seg in segments {
        let mut by_radar: BTreeMap<DataSourceId, Vec<(f64, RadarObs)>> = BTreeMap::new();
        for r in &seg.reports {
            if let Observation::Radar(obs) = r.obs {
                by_radar.entry(r.sensor).or_default().push((r.t_s, obs));
            }
        }
        for (id, plots) in by_radar {
            for w in plots.windows(3) {
                let ((tp, p), (tc, c), (tn, n)) = (w[0], w[1], w[2]);
                let span = tn - tp;
                if span <= 0.0 || span > 2.0 * o.max_spacing_s {
                    continue;
                }
                let a = (tc - tp) / span;
                let f = match o.form {
                    ResidualForm::Corrected => residual_factor(a),
                    ResidualForm::Thesis => 1.0,
                };
                let (ri, ai) = match o.form {
                    // the thesis averages the neighbours (3.12–3.13)
                    ResidualForm::Thesis => (
                        0.5 * (p.range_m + n.range_m),
                        p.azimuth_rad + 0.5 * crate::geo::wrap_pi(n.azimuth_rad - p.azimuth_rad),
                    ),
                    ResidualForm::Corrected => (
                        p.range_m + a * (n.range_m - p.range_m),
                        p.azimuth_rad + a * crate::geo::wrap_pi(n.azimuth_rad - p.azimuth_rad),
                    ),
                };
                range
                    .entry(id)
                    .or_default()
                    .push((c.range_m - ri).powi(2) / f);
                azimuth
                    .entry(id)
                    .or_default()
                    .push(crate::geo::wrap_pi(c.azimuth_rad - ai).powi(2) / f);
            }
        }
    }
    let mut out = BTreeMap::new();
    for (id, mut r) in range {
        let Some(mut a) = azimuth.remove(&id) else {
            continue;
        };
        let samples = r.len();
        let (Some(vr), Some(va)) = (robust_mean_square(&mut r), robust_mean_square(&mut a)) else {
            continue;
        };
        out.insert(
            id,
            RadarNoise {
                sigma_range_m: (vr + o.range_floor_m2).sqrt(),
                sigma_azimuth_rad: (va + o.azimuth_floor_rad2).sqrt(),
                sigma_height_m: HEIGHT_SIGMA_M,
                samples,
            },
        );
    }
    out
}
