//! A radar's **early biases**, for the time before its first SensorBias (its first
//! straight sections have to close: minutes). Each raw plot of an aircraft with ADS-B is set
//! against the aircraft's ADS-B track at the plot's time, and the part of the difference
//! across the track is a measurement of the radar's five spatial bias terms,
//! n̂ᵀ(z − a(t)) = n̂ᵀH_b·b + noise (n̂ the normal to the velocity; H_b the thesis' eq. 3.5
//! Jacobian). Across track the ADS-B report's latency does not show, nor the radar's time
//! offset, so neither needs to be known; plots where the ADS-B track turns between its two
//! reports are left out (the chord leaves the arc). The normal equations are summed per
//! radar with a wide prior that keeps a geometry of few aircraft well-posed, and the
//! solution stands once [`EARLY_MIN_PLOTS`] plots of [`EARLY_MIN_AIRCRAFT`] aircraft are in,
//! with the full 5×5 covariance of the spatial terms, so a consumer weighs the plots it
//! corrects by what they rest on ([`crate::stream::correct`]).

use crate::estimate::bias::SensorBias;
use survfuse_asterix::item::DataSourceId;

/// A plot's cross-track residual against the aircraft's ADS-B track, for its radar's early
/// biases: y = n̂ᵀ(z − a(t)) = n̂ᵀH_b·b + noise, n̂ the unit normal to the velocity.
#[derive(Debug, Clone, Copy)]
pub struct CrossMeasurement {
    /// The plot's radar.
    pub sensor: DataSourceId,
    /// The aircraft's Mode S address.
    pub address: u32,
    /// The residual, m.
    pub y: f64,
    /// Its variance (radar and ADS-B noise across track), m².
    pub var: f64,
    /// ∂y/∂(the five spatial bias terms).
    pub h: [f64; 5],
}

/// Plots a radar's early biases need, and aircraft among them, before they are used: few,
/// since the covariance they come with says how little they rest on; the count only keeps
/// one aircraft's wrong address from setting them alone.
pub const EARLY_MIN_PLOTS: u32 = 20;
/// See [`EARLY_MIN_PLOTS`].
pub const EARLY_MIN_AIRCRAFT: usize = 2;
/// Prior σ of the five spatial terms of the early biases (range bias m, range gain, azimuth
/// bias and the two eccentricity terms rad): wide, only to keep a geometry that does not
/// yet separate the terms well-posed.
const EARLY_PRIOR_SIGMA: [f64; 5] = [500.0, 2e-3, 0.0087, 0.0087, 0.0087];
/// A cross-track residual this far from the estimate (from zero before it stands) is a wrong
/// address or a jumped plot, m: more than a radar in service shows before (300 m of range
/// bias and 0.2° of azimuth at 100 km, with 3σ of noise). Tight, as until the estimate
/// stands there is nothing else to gate with; a radar biased further loses its largest
/// residuals only until the estimate stands, then they are taken against it.
const EARLY_GROSS_M: f64 = 600.0;
/// … and once an estimate stands, one this many σ off it.
const EARLY_GATE_SIGMA: f64 = 5.0;
/// The ADS-B track may turn by this much between the two reports around a plot, rad (in
/// turns the interpolated chord leaves the arc).
pub const EARLY_MAX_TURN_RAD: f64 = 0.01;

/// A radar's early biases (time offset zero) and the covariance of their five spatial terms.
pub type EarlyBiases = (SensorBias, [[f64; 5]; 5]);

/// A radar's early biases: normal equations of its plots' cross-track residuals against
/// ADS-B, until its first SensorBias comes.
#[derive(Debug, Clone, Default)]
pub struct EarlyBias {
    info: [[f64; 5]; 5],
    rhs: [f64; 5],
    plots: u32,
    aircraft: Vec<u32>,
    /// The solution at (plots): the radar's biases (time offset zero) and the covariance
    /// of the five spatial terms.
    cached: Option<(u32, Option<EarlyBiases>)>,
}

impl EarlyBias {
    /// Takes one residual, unless it is gross or off the estimate that stands.
    pub fn learn(&mut self, m: &CrossMeasurement) {
        let (pred, var) = match self.solve(m.sensor) {
            Some((b, cov)) => {
                let mut var = m.var;
                for i in 0..5 {
                    for j in 0..5 {
                        var += m.h[i] * cov[i][j] * m.h[j];
                    }
                }
                ((0..5).map(|k| m.h[k] * b.estimate[k]).sum(), var)
            }
            None => (0.0, f64::INFINITY),
        };
        let off = (m.y - pred).abs();
        if off > EARLY_GROSS_M || off > EARLY_GATE_SIGMA * var.sqrt() {
            return;
        }
        let w = 1.0 / m.var;
        for i in 0..5 {
            self.rhs[i] += w * m.h[i] * m.y;
            for j in 0..5 {
                self.info[i][j] += w * m.h[i] * m.h[j];
            }
        }
        self.plots += 1;
        if self.aircraft.len() < EARLY_MIN_AIRCRAFT && !self.aircraft.contains(&m.address) {
            self.aircraft.push(m.address);
        }
    }

    /// The estimate once there are enough plots of enough aircraft.
    pub fn solve(&mut self, sensor: DataSourceId) -> Option<EarlyBiases> {
        if let Some((n, e)) = &self.cached
            && *n == self.plots
        {
            return e.clone();
        }
        let e = (self.plots >= EARLY_MIN_PLOTS && self.aircraft.len() >= EARLY_MIN_AIRCRAFT)
            .then(|| {
                let mut a = nalgebra::Matrix5::from_fn(|i, j| self.info[i][j]);
                for k in 0..5 {
                    a[(k, k)] += EARLY_PRIOR_SIGMA[k].powi(-2);
                }
                let cov = a.try_inverse()?;
                let x = cov * nalgebra::Vector5::from_fn(|i, _| self.rhs[i]);
                let mut estimate = [0.0; 6];
                let mut sigma = [0.0; 6];
                for k in 0..5 {
                    estimate[k] = x[k];
                    sigma[k] = cov[(k, k)].max(0.0).sqrt();
                }
                let c = std::array::from_fn(|i| std::array::from_fn(|j| cov[(i, j)]));
                let ok = estimate.iter().chain(&sigma).all(|v| v.is_finite());
                ok.then_some((
                    SensorBias {
                        sensor,
                        estimate,
                        sigma,
                        trajectories: self.aircraft.len(),
                    },
                    c,
                ))
            })
            .flatten();
        self.cached = Some((self.plots, e.clone()));
        e
    }
}
