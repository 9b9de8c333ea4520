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
use crate::report::{Observation, RadarObs};
use survfuse_asterix::item::{DataSourceId, FT_M};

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

/// A log-spaced histogram of non-negative values, with a count and a sum per bin: the robust
/// mean square below needs the median and a trimmed mean of many residuals, and a histogram
/// gives both without keeping the values, in memory that does not grow with the input, and
/// independently of the order the values come in. Bins are 2 % wide, so the median is known
/// to 1 % in σ; the trimmed mean counts the bin that holds the limit pro rata.
#[derive(Debug, Clone, PartialEq)]
pub struct LogHistogram {
    min: f64,
    /// Values below `min` (zeros included): count and sum.
    low: (u64, f64),
    /// Bin i holds [min·rⁱ, min·rⁱ⁺¹).
    bins: Vec<(u64, f64)>,
    /// Values that were not finite or negative (not counted).
    pub rejected: u64,
}

const BIN_RATIO: f64 = 1.02;
const MAX_BINS: usize = 4096;

/// `BIN_RATIO.powi(i)` for every bin edge: a noise estimate walks every bin of every radar's
/// histograms at each section, and `powi` there was a quarter of the association node's time.
static EDGES: std::sync::LazyLock<[f64; MAX_BINS + 1]> = std::sync::LazyLock::new(|| {
    let mut e = [0.0; MAX_BINS + 1];
    for (i, x) in e.iter_mut().enumerate() {
        *x = BIN_RATIO.powi(i as i32);
    }
    e
});

impl LogHistogram {
    /// An empty histogram whose first bin starts at `min` (> 0).
    pub fn new(min: f64) -> Self {
        LogHistogram {
            min,
            low: (0, 0.0),
            bins: Vec::new(),
            rejected: 0,
        }
    }

    fn edge(&self, i: usize) -> f64 {
        // i ≤ MAX_BINS: bins never grow past MAX_BINS
        self.min
            * EDGES
                .get(i)
                .copied()
                .unwrap_or_else(|| BIN_RATIO.powi(i as i32))
    }

    /// Adds a value.
    pub fn add(&mut self, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.rejected += 1;
            return;
        }
        if v < self.min {
            self.low.0 += 1;
            self.low.1 += v;
            return;
        }
        let i = ((v / self.min).ln() / BIN_RATIO.ln()).floor() as usize;
        let i = i.min(MAX_BINS - 1);
        if i >= self.bins.len() {
            self.bins.resize(i + 1, (0, 0.0));
        }
        self.bins[i].0 += 1;
        self.bins[i].1 += v;
    }

    /// Values added.
    pub fn count(&self) -> u64 {
        self.low.0 + self.bins.iter().map(|b| b.0).sum::<u64>()
    }

    /// The value of rank `k` (0-based, in ascending order), interpolated within its bin.
    fn rank(&self, k: u64) -> Option<f64> {
        if k < self.low.0 {
            return Some(self.low.1 / self.low.0 as f64);
        }
        let mut before = self.low.0;
        for (i, &(n, _)) in self.bins.iter().enumerate() {
            if n > 0 && k < before + n {
                let f = ((k - before) as f64 + 0.5) / n as f64;
                return Some(self.edge(i) * BIN_RATIO.powf(f));
            }
            before += n;
        }
        None
    }

    /// The mean of the values at most `limit` (the bin holding the limit counted pro rata).
    fn mean_below(&self, limit: f64) -> Option<f64> {
        let (mut n, mut s) = (self.low.0 as f64, self.low.1);
        for (i, &(c, sum)) in self.bins.iter().enumerate() {
            let (lo, hi) = (self.edge(i), self.edge(i + 1));
            if hi <= limit {
                n += c as f64;
                s += sum;
            } else if lo < limit {
                let f = (limit / lo).ln() / BIN_RATIO.ln();
                n += f * c as f64;
                s += f * sum;
            } else {
                break;
            }
        }
        (n > 0.0).then(|| s / n)
    }

    /// The mean of the values after discarding those beyond 5 robust σ, where the values
    /// are squared residuals and σ = 1.4826 · median |residual|.
    pub fn robust_mean_square(&self) -> Option<f64> {
        let n = self.count();
        if n == 0 {
            return None;
        }
        let med = self.rank(n / 2)?;
        let sigma2 = 1.4826f64.powi(2) * med;
        if sigma2 == 0.0 {
            let all: f64 = self.low.1 + self.bins.iter().map(|b| b.1).sum::<f64>();
            return Some(all / n as f64);
        }
        self.mean_below(25.0 * sigma2)
    }
}

/// One radar's residual histograms.
#[derive(Debug, Clone, PartialEq)]
struct RadarResiduals {
    range: LogHistogram,
    azimuth: LogHistogram,
}

/// Radar noise accumulated section by section: each straight section's neighbour residuals
/// go into per-radar histograms ([`LogHistogram`]), and [`NoiseAccumulator::estimate`] gives
/// every radar's noise from all the sections so far, whatever their order, in memory that
/// does not grow with the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseAccumulator {
    options: NoiseOptions,
    radars: BTreeMap<DataSourceId, RadarResiduals>,
}

impl NoiseAccumulator {
    /// An empty accumulator.
    pub fn new(options: NoiseOptions) -> Self {
        NoiseAccumulator {
            options,
            radars: BTreeMap::new(),
        }
    }

    /// Adds the neighbour residuals of a section's radar plots.
    pub fn add_segment(&mut self, seg: &Segment) {
        let o = self.options;
        let mut by_radar: BTreeMap<DataSourceId, Vec<(f64, RadarObs)>> = BTreeMap::new();
        for r in &seg.reports {
            if let Observation::Radar(obs) = r.obs {
                by_radar.entry(r.sensor).or_default().push((r.t_s, obs));
            }
        }
        for (id, plots) in by_radar {
            let acc = self.radars.entry(id).or_insert_with(|| RadarResiduals {
                range: LogHistogram::new(1e-6),
                azimuth: LogHistogram::new(1e-18),
            });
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
                acc.range.add((c.range_m - ri).powi(2) / f);
                acc.azimuth
                    .add(crate::geo::wrap_pi(c.azimuth_rad - ai).powi(2) / f);
            }
        }
    }

    /// Every radar's noise from the residuals so far (radars with none are absent).
    pub fn estimate(&self) -> BTreeMap<DataSourceId, RadarNoise> {
        let o = self.options;
        let mut out = BTreeMap::new();
        for (id, acc) in &self.radars {
            let samples = acc.range.count() as usize;
            let (Some(vr), Some(va)) = (
                acc.range.robust_mean_square(),
                acc.azimuth.robust_mean_square(),
            ) else {
                continue;
            };
            out.insert(
                *id,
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
}

/// Estimates every radar's noise from the radar plots of `segments` (a
/// [`NoiseAccumulator`] fed with all of them).
pub fn estimate(segments: &[Segment], o: &NoiseOptions) -> BTreeMap<DataSourceId, RadarNoise> {
    let mut acc = NoiseAccumulator::new(*o);
    for s in segments {
        acc.add_segment(s);
    }
    acc.estimate()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact robust mean square the histogram approximates.
    fn exact(v: &[f64]) -> f64 {
        let mut abs: Vec<f64> = v.iter().map(|x| x.sqrt()).collect();
        abs.sort_by(f64::total_cmp);
        let sigma = 1.4826 * abs[abs.len() / 2];
        let limit = (5.0 * sigma).powi(2);
        let kept: Vec<f64> = v.iter().copied().filter(|x| *x <= limit).collect();
        kept.iter().sum::<f64>() / kept.len() as f64
    }

    #[test]
    fn histogram_matches_the_exact_robust_mean_square_in_any_order() {
        let mut rng = crate::sim::noise::stream(3, "hist");
        let mut v: Vec<f64> = (0..20_000)
            .map(|_| (40.0 * crate::sim::noise::gaussian(&mut rng)).powi(2))
            .collect();
        // 1 % gross outliers
        for x in v.iter_mut().step_by(100) {
            *x = 4.0e6;
        }
        let mut h = LogHistogram::new(1e-6);
        v.iter().for_each(|x| h.add(*x));
        let mut r = LogHistogram::new(1e-6);
        v.iter().rev().for_each(|x| r.add(*x));
        let (a, e) = (h.robust_mean_square().unwrap(), exact(&v));
        assert!((a / e - 1.0).abs() < 0.01, "histogram {a}, exact {e}");
        // the order does not matter (to the rounding of the per-bin sums)
        let counts = |h: &LogHistogram| h.bins.iter().map(|b| b.0).collect::<Vec<_>>();
        assert_eq!(counts(&h), counts(&r));
        let b = r.robust_mean_square().unwrap();
        assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
        // the outliers are out: σ ≈ 40 m
        assert!((a.sqrt() / 40.0 - 1.0).abs() < 0.03, "{}", a.sqrt());
        h.add(f64::NAN);
        assert_eq!(h.rejected, 1);
    }
}
