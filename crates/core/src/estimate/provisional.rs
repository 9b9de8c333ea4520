//! An aircraft's **provisional** UL, learned from its own reports as they come, for the
//! time before its own UL is known (its first straight section has to close): each
//! bias-corrected radar plot of the aircraft (by Mode S address) is set against the
//! aircraft's ADS-B track at the plot's time — the two raw ADS-B reports around it,
//! interpolated — and the along-track part of the difference over the speed is a
//! measurement of the UL (z − a(t) ≈ v·UL + noise; its variance the plot's noise and the
//! ADS-B position's along track, over |v|²).
//!
//! The measurements are summed per radar so that the estimate is always taken at the
//! radar's *current* biases — each one is linear in them, y(b) = y(0) + J·b — and the
//! biases' uncertainty, common to a radar's plots, is added to the noise's (J̄ Σ_b J̄ᵀ)
//! rather than averaged away; the fleet's UL ([`super::fleet`]) is the prior (information
//! form), and without a fleet the estimate stands alone once its σ is under
//! [`PROVISIONAL_MAX_SIGMA_S`]. It is the section estimate's information (thesis §3.4.2)
//! without the wait for a section to close, cruder: interpolated ADS-B instead of a fitted
//! trajectory, no joint estimation with the biases. A plot waits for the ADS-B report after
//! it (at most [`PROVISIONAL_GAP_S`] after the one before), so what is learned does not
//! depend on how the two streams interleave. The same track gives a raw plot's cross-track
//! residual for its radar's early biases ([`super::early`]).

use std::collections::VecDeque;

use super::bias::BiasSet;
use super::early::{CrossMeasurement, EARLY_MAX_TURN_RAD};
use survfuse_asterix::item::DataSourceId;

/// Two raw ADS-B reports further apart than this do not bracket a plot, s.
pub const PROVISIONAL_GAP_S: f64 = 3.0;
/// Without the fleet's UL as a prior, a provisional UL is used once its σ is under this, s.
pub const PROVISIONAL_MAX_SIGMA_S: f64 = 0.1;
/// Below this speed a plot says little of the UL and is not used, m/s.
const PROVISIONAL_MIN_SPEED_MPS: f64 = 30.0;
/// A plot whose UL measurement lies further than this many σ from the prior is an outlier.
const PROVISIONAL_GATE_SIGMA: f64 = 4.0;
/// Plots an aircraft may have waiting for its next ADS-B report.
const PROVISIONAL_MAX_WAITING: usize = 16;
/// Raw ADS-B reports kept per aircraft (at 2 Hz, 4 s).
const PROVISIONAL_FIXES: usize = 8;

/// A raw ADS-B position with its plane velocity and the covariance of its position noise
/// without the latency's part (the latency model's P_q + P_nav).
#[derive(Debug, Clone, Copy)]
pub struct Fix {
    /// Time, s.
    pub t_s: f64,
    /// Position in the plane, m.
    pub p: [f64; 2],
    /// Velocity in the plane, m/s.
    pub v: [f64; 2],
    /// Position covariance without the latency's part, m².
    pub var_m2: [[f64; 2]; 2],
}

/// A bias-corrected plot waiting for the ADS-B report after it.
#[derive(Debug, Clone, Copy)]
pub struct Waiting {
    /// The plot's radar.
    pub sensor: DataSourceId,
    /// Its time, s.
    pub t_s: f64,
    /// Position, corrected with `bias`.
    pub z: [f64; 2],
    /// Covariance of the radar's noise alone (the biases' uncertainty is carried apart).
    pub r: [[f64; 2]; 2],
    /// ∂(x, y)/∂(the five spatial bias terms).
    pub hb: [[f64; 5]; 2],
    /// The bias terms the plot was corrected with.
    pub bias: [f64; 6],
    /// An uncorrected plot of a radar without biases yet, for its early biases (else a
    /// corrected one, for the UL).
    pub early: bool,
}

/// A UL and its variance, s and s².
pub type UlVariance = (f64, f64);

/// A plot's UL measurement: `y` at the biases it was corrected with, the variance of the
/// radar's and the ADS-B's noise in it, and ∂y/∂(bias terms).
#[derive(Debug, Clone, Copy)]
pub struct UlMeasurement {
    /// The plot's radar.
    pub sensor: DataSourceId,
    /// The UL it measures, s.
    pub y: f64,
    /// Its variance, s².
    pub var: f64,
    /// ∂y/∂(the six bias terms).
    pub dy_db: [f64; 6],
    /// The bias terms the plot was corrected with.
    pub bias: [f64; 6],
}

/// The sums of one radar's UL measurements of an aircraft, kept so that the estimate can
/// be taken at the radar's current biases: y(b) = y(0) + J·b for every plot, so
/// Σ w·y(b) = Σ w·y(0) + (Σ w·J)·b.
#[derive(Debug, Clone, Copy)]
struct RadarSums {
    sensor: DataSourceId,
    /// Σ w, s⁻².
    info: f64,
    /// Σ w·y(0), s⁻¹.
    w_y0: f64,
    /// Σ w·J, s⁻².
    w_j: [f64; 6],
}

/// What an aircraft's provisional UL is learned from, and the sums so far.
#[derive(Debug, Clone, Default)]
pub struct Provisional {
    fixes: VecDeque<Fix>,
    waiting: Vec<Waiting>,
    radars: Vec<RadarSums>,
    plots: u32,
    /// The estimate from the plots alone at (bias set, plots).
    cached: Option<(u64, u32, Option<UlVariance>)>,
}

fn quad(v: [f64; 2], r: &[[f64; 2]; 2]) -> f64 {
    v[0] * (r[0][0] * v[0] + r[0][1] * v[1]) + v[1] * (r[1][0] * v[0] + r[1][1] * v[1])
}

impl Provisional {
    /// The UL measurement of a plot from the fixes around it. With the ADS-B track a(t)
    /// (interpolated) and the corrected plot z at the corrected time t,
    /// y = vᵀ(z − a(t))/|v|²; the plot's position moves by −H_b·b with its spatial bias
    /// terms and its time by −b₆, so ∂y/∂b = (−vᵀH_b/|v|², +1).
    pub fn measure(&self, w: &Waiting) -> Option<UlMeasurement> {
        let (d, near, _) = self.against_track(w)?;
        let v = near.v;
        let v2 = v[0] * v[0] + v[1] * v[1];
        let y = (v[0] * d[0] + v[1] * d[1]) / v2;
        let var = (quad(v, &w.r) + quad(v, &near.var_m2)) / (v2 * v2);
        let mut dy_db = [0.0; 6];
        for (k, g) in dy_db.iter_mut().take(5).enumerate() {
            *g = -(v[0] * w.hb[0][k] + v[1] * w.hb[1][k]) / v2;
        }
        dy_db[5] = 1.0;
        (y.is_finite() && var.is_finite() && var > 0.0).then_some(UlMeasurement {
            sensor: w.sensor,
            y,
            var,
            dy_db,
            bias: w.bias,
        })
    }

    /// The difference z − a(t) of a plot to the ADS-B track interpolated between the two
    /// fixes around it, the fix nearer in time, and the track's turn between the two (rad).
    fn against_track(&self, w: &Waiting) -> Option<([f64; 2], &Fix, f64)> {
        let i = self.fixes.partition_point(|f| f.t_s < w.t_s);
        let (a, b) = (self.fixes.get(i.checked_sub(1)?)?, self.fixes.get(i)?);
        let dt = b.t_s - a.t_s;
        // NaN too
        if dt.is_nan() || dt > PROVISIONAL_GAP_S {
            return None;
        }
        let u = if dt > 0.0 { (w.t_s - a.t_s) / dt } else { 0.0 };
        let near = if u < 0.5 { a } else { b };
        let v2 = near.v[0] * near.v[0] + near.v[1] * near.v[1];
        if v2.is_nan() || v2 < PROVISIONAL_MIN_SPEED_MPS * PROVISIONAL_MIN_SPEED_MPS {
            return None;
        }
        let d = [
            w.z[0] - (a.p[0] + u * (b.p[0] - a.p[0])),
            w.z[1] - (a.p[1] + u * (b.p[1] - a.p[1])),
        ];
        let turn = (a.v[0] * b.v[1] - a.v[1] * b.v[0]).atan2(a.v[0] * b.v[0] + a.v[1] * b.v[1]);
        Some((d, near, turn.abs()))
    }

    /// A raw plot's cross-track residual, for its radar's early biases.
    pub fn cross(&self, w: &Waiting, address: u32) -> Option<CrossMeasurement> {
        let (d, near, turn) = self.against_track(w)?;
        if turn.is_nan() || turn > EARLY_MAX_TURN_RAD {
            return None;
        }
        let speed = near.v[0].hypot(near.v[1]);
        let n = [near.v[1] / speed, -near.v[0] / speed];
        let y = n[0] * d[0] + n[1] * d[1];
        let var = quad(n, &w.r) + quad(n, &near.var_m2);
        let h = std::array::from_fn(|k| n[0] * w.hb[0][k] + n[1] * w.hb[1][k]);
        (y.is_finite() && var.is_finite() && var > 0.0).then_some(CrossMeasurement {
            sensor: w.sensor,
            address,
            y,
            var,
            h,
        })
    }

    /// Takes one measurement, unless it lies outside the gate around `prior` (an outlier:
    /// a jumped plot, a wrong address).
    pub fn learn(&mut self, m: &UlMeasurement, prior: Option<UlVariance>) {
        let (mean, s2) = prior.unwrap_or((0.0, 1.0));
        if (m.y - mean).abs() > PROVISIONAL_GATE_SIGMA * (m.var + s2).sqrt() {
            return;
        }
        let w = 1.0 / m.var;
        let jb: f64 = (0..6).map(|k| m.dy_db[k] * m.bias[k]).sum();
        let i = match self.radars.iter().position(|r| r.sensor == m.sensor) {
            Some(i) => i,
            None => {
                self.radars.push(RadarSums {
                    sensor: m.sensor,
                    info: 0.0,
                    w_y0: 0.0,
                    w_j: [0.0; 6],
                });
                self.radars.len() - 1
            }
        };
        let r = &mut self.radars[i];
        r.info += w;
        r.w_y0 += w * (m.y - jb);
        for k in 0..6 {
            r.w_j[k] += w * m.dy_db[k];
        }
        self.plots += 1;
    }

    /// A new fix, kept time-sorted; the waiting plots it closes are returned.
    pub fn add_fix(&mut self, f: Fix) -> Vec<Waiting> {
        let i = self.fixes.partition_point(|g| g.t_s <= f.t_s);
        self.fixes.insert(i, f);
        while self.fixes.len() > PROVISIONAL_FIXES {
            self.fixes.pop_front();
        }
        let newest = self.fixes.back().map_or(f.t_s, |g| g.t_s);
        let mut out = Vec::new();
        for w in std::mem::take(&mut self.waiting) {
            if w.t_s > newest {
                self.waiting.push(w);
            } else {
                out.push(w);
            }
        }
        out
    }

    /// A plot: returned now if the fixes around it are in, else waiting for the next one
    /// (unless it is older than every fix: then no fix will come).
    pub fn add_plot(&mut self, w: Waiting) -> Option<Waiting> {
        let newest = self.fixes.back()?.t_s;
        if w.t_s <= newest {
            return Some(w);
        }
        if self.waiting.len() >= PROVISIONAL_MAX_WAITING {
            self.waiting.remove(0);
        }
        self.waiting.push(w);
        None
    }

    /// The plots taken.
    pub fn plots(&self) -> u32 {
        self.plots
    }

    /// The time of the newest ADS-B report kept, s.
    pub fn newest_fix_s(&self) -> Option<f64> {
        self.fixes.back().map(|f| f.t_s)
    }

    /// The estimate from the plots alone at the current `biases` (set `epoch`):
    /// (UL, variance), the variance the noise's (1/Σw) plus what the biases' uncertainty
    /// makes of it (ḡ Σ_b ḡᵀ, ḡ = Σ w·J/Σw: the bias errors are common to a radar's plots
    /// and do not average out). Kept until the plots or the biases change.
    pub fn plots_estimate(&mut self, epoch: u64, biases: &BiasSet) -> Option<UlVariance> {
        if let Some((v, n, e)) = self.cached
            && v == epoch
            && n == self.plots
        {
            return e;
        }
        let mut info = 0.0;
        let mut sum = 0.0;
        let mut g = Vec::with_capacity(self.radars.len());
        for r in &self.radars {
            let Some(b) = biases.get(r.sensor) else {
                continue;
            };
            let jb: f64 = (0..6).map(|k| r.w_j[k] * b.estimate[k]).sum();
            info += r.info;
            sum += r.w_y0 + jb;
            g.push((r.sensor, r.w_j));
        }
        let e = (info > 0.0).then(|| {
            for (_, gr) in &mut g {
                for x in gr.iter_mut() {
                    *x /= info;
                }
            }
            (sum / info, 1.0 / info + biases.variance_of(&g))
        });
        self.cached = Some((epoch, self.plots, e));
        e
    }
}

/// A provisional UL from the plots alone (UL, variance) with the fleet's UL as the prior,
/// or alone once precise enough: (UL, σ).
pub fn with_fleet((y, var): UlVariance, fleet: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let (ul, var) = match fleet {
        Some((m, s)) if s > 0.0 => {
            let (a, b) = (1.0 / var, 1.0 / (s * s));
            ((y * a + m * b) / (a + b), 1.0 / (a + b))
        }
        _ if var.sqrt() <= PROVISIONAL_MAX_SIGMA_S => (y, var),
        _ => return None,
    };
    let sigma = var.sqrt();
    (ul.is_finite() && sigma.is_finite()).then_some((ul, sigma))
}
