//! The interacting multiple model (IMM) filter of a system track: a constant-velocity (CV)
//! and a coordinated-turn (CT) model on one state [x, y, vx, vy, ω] in the system plane,
//! mixed every update (H. A. P. Blom and Y. Bar-Shalom, "The interacting multiple model
//! algorithm for systems with Markovian switching coefficients", IEEE TAC 33(8), 1988; the CT
//! model as in Y. Bar-Shalom, X. R. Li and T. Kirubarajan, *Estimation with Applications to
//! Tracking and Navigation*, 2001, §11.7).
//!
//! - CV: x' = x + vx·T, y' = y + vy·T, v' = v; the CV model says "no turn": ω' = 0 with the
//!   prior turn-rate variance, so that mixing hands the CT model a turn rate only as far as
//!   the CT model believed in one.
//! - CT (ω clockwise positive, like the track angle α = atan2(vx, vy)):
//!   vx' = cos(ωT)·vx + sin(ωT)·vy, vy' = −sin(ωT)·vx + cos(ωT)·vy, the position advanced by
//!   the integral of that velocity, ω' = ω; linearised (EKF) with the analytic Jacobian.
//! - Process noise: white-noise acceleration (Q with T³/2 off the diagonal) per model, and a
//!   random walk of ω for CT.
//! - Mode switching: a continuous-time Markov chain with mean sojourn times per model, so
//!   the switching probability follows the update interval (ADS-B at 0.5 s, radar at 12 s).
//! - Measurements are plane positions with a 2 × 2 covariance (H = [I₂ 0]), with, from
//!   Mode S EHS radars, the aircraft's own velocity and turn rate beside them
//!   ([`VelocityObs`]).
//!
//! Hand-written on nalgebra's fixed-size matrices (no allocation per update), because an
//! update must cost about a microsecond: a busy FIR gives millions of reports per hour.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// The state vector [x, y, vx, vy, ω] (m, m/s, rad/s, ω clockwise positive).
pub type State = SVector<f64, 5>;
/// Its covariance.
pub type Cov = SMatrix<f64, 5, 5>;

/// The two models.
pub const MODELS: usize = 2;
/// Index of the constant-velocity model.
pub const CV: usize = 0;
/// Index of the coordinated-turn model.
pub const CT: usize = 1;

/// Parameters of the IMM.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImmParams {
    /// Acceleration σ of the CV model, m/s².
    pub cv_sigma_accel_mps2: f64,
    /// Acceleration σ of the CT model, m/s².
    pub ct_sigma_accel_mps2: f64,
    /// Turn-rate random walk of the CT model, rad/s per √s.
    pub ct_sigma_turn_rate: f64,
    /// Prior σ of the turn rate (a new track, and what the CV model hands over), rad/s.
    pub prior_sigma_turn_rate: f64,
    /// Mean time in the CV model before a turn, s.
    pub cv_sojourn_s: f64,
    /// Mean time in the CT model, s.
    pub ct_sojourn_s: f64,
}

/// The defaults were chosen on simulated feeds against truth (the `thesis` preset with three
/// seeds, `three_radar`, one hour of `fir`): a quieter CV model (0.1 m/s²) held longer (240 s)
/// and a livelier CT model (2 m/s², 60 s) took radar-only aircraft from 64–66 m to 60–62 m RMS
/// on the thesis feeds (48 → 44 m on three_radar) and every feed's turns by 1.4–3 m against
/// 0.3 m/s², 120 s, 1 m/s², 40 s; the figures move by under 0.5 m around the chosen values.
/// A steadier turn rate (random walk 0.1°/s per √s against 0.3) took the thesis feeds' turns
/// by 1.1–1.4 m (56.5 → 55.4 m on seed 1), `three_radar`'s by 0.4 m and `fir`'s by 0.6 m;
/// 0.6 made them 2.5 m worse, a prior turn-rate σ of 3 or 4°/s instead of 2 also. The
/// simulator's turns hold their rate from roll-in to roll-out: a feed of turns that build up
/// more slowly may want more (`ct_sigma_turn_rate_deg_s` on the tracker node).
impl Default for ImmParams {
    fn default() -> Self {
        ImmParams {
            cv_sigma_accel_mps2: 0.1,
            ct_sigma_accel_mps2: 2.0,
            ct_sigma_turn_rate: 0.1f64.to_radians(),
            prior_sigma_turn_rate: 2.0f64.to_radians(),
            cv_sojourn_s: 240.0,
            ct_sojourn_s: 60.0,
        }
    }
}

/// A velocity in the plane measured beside a position (Mode S EHS: the aircraft's BDS 5,0
/// ground vector), with the turn rate if it was sent. Its errors are independent of the
/// position's, so the filter takes the three parts one after the other (exact for a linear
/// measurement with a block-diagonal covariance, and the log-likelihoods add).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityObs {
    /// [vx, vy], m/s.
    pub velocity_mps: [f64; 2],
    /// Its covariance, m²/s².
    pub covariance: [[f64; 2]; 2],
    /// Turn rate (rad/s, clockwise positive) and its variance.
    pub turn_rate: Option<(f64, f64)>,
}

/// One model's estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelState {
    /// State.
    pub x: State,
    /// Covariance.
    pub p: Cov,
}

/// The IMM's estimate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imm {
    /// Time of the estimate, s.
    pub t_s: f64,
    /// Per model.
    pub models: [ModelState; MODELS],
    /// Model probabilities.
    pub mu: [f64; MODELS],
}

/// The combined estimate (moment-matched mixture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Combined {
    /// State.
    pub x: State,
    /// Covariance.
    pub p: Cov,
    /// Probability of the CT model.
    pub turn_probability: f64,
}

fn white_accel(q: &mut Cov, t: f64, sigma: f64) {
    let s2 = sigma * sigma;
    let (a, b, c) = (t.powi(3) / 3.0 * s2, t * t / 2.0 * s2, t * s2);
    for (p, v) in [(0, 2), (1, 3)] {
        q[(p, p)] += a;
        q[(p, v)] += b;
        q[(v, p)] += b;
        q[(v, v)] += c;
    }
}

/// The CT transition and its Jacobian for an interval `t` at state `x`.
fn ct_transition(x: &State, t: f64) -> (State, Cov) {
    let (vx, vy, w) = (x[2], x[3], x[4]);
    let wt = w * t;
    let (s, c) = wt.sin_cos();
    // position increments: ∫ v dt with v rotating clockwise at ω
    // A = sin(ωT)/ω, B = (1 − cos ωT)/ω; dx = A·vx + B·vy, dy = −B·vx + A·vy
    let (a, b, da, db) = if wt.abs() < 1e-6 {
        // series: A ≈ T − ω²T³/6, B ≈ ωT²/2; derivatives in ω
        (
            t - w * w * t.powi(3) / 6.0,
            w * t * t / 2.0,
            -w * t.powi(3) / 3.0,
            t * t / 2.0,
        )
    } else {
        (
            s / w,
            (1.0 - c) / w,
            (t * c * w - s) / (w * w),
            (t * s * w - (1.0 - c)) / (w * w),
        )
    };
    let mut nx = *x;
    nx[0] = x[0] + a * vx + b * vy;
    nx[1] = x[1] - b * vx + a * vy;
    nx[2] = c * vx + s * vy;
    nx[3] = -s * vx + c * vy;
    let mut f = Cov::identity();
    f[(0, 2)] = a;
    f[(0, 3)] = b;
    f[(0, 4)] = da * vx + db * vy;
    f[(1, 2)] = -b;
    f[(1, 3)] = a;
    f[(1, 4)] = -db * vx + da * vy;
    f[(2, 2)] = c;
    f[(2, 3)] = s;
    f[(2, 4)] = t * (-s * vx + c * vy);
    f[(3, 2)] = -s;
    f[(3, 3)] = c;
    f[(3, 4)] = t * (-c * vx - s * vy);
    (nx, f)
}

impl ModelState {
    fn predict(&mut self, model: usize, t: f64, p: &ImmParams) {
        if t <= 0.0 {
            return;
        }
        match model {
            CV => {
                let x = &mut self.x;
                x[0] += x[2] * t;
                x[1] += x[3] * t;
                x[4] = 0.0;
                // F P Fᵀ for F = [I T·I 0; 0 I 0; 0 0 0] done in place on the 4×4 block
                let mut f = Cov::identity();
                f[(0, 2)] = t;
                f[(1, 3)] = t;
                f[(4, 4)] = 0.0;
                let mut q = Cov::zeros();
                white_accel(&mut q, t, p.cv_sigma_accel_mps2);
                q[(4, 4)] = p.prior_sigma_turn_rate.powi(2);
                self.p = f * self.p * f.transpose() + q;
            }
            _ => {
                let (nx, f) = ct_transition(&self.x, t);
                self.x = nx;
                let mut q = Cov::zeros();
                white_accel(&mut q, t, p.ct_sigma_accel_mps2);
                q[(4, 4)] = p.ct_sigma_turn_rate.powi(2) * t;
                self.p = f * self.p * f.transpose() + q;
            }
        }
    }

    /// Kalman update with a measurement of the state's components `at` and `at + 1` (0: the
    /// position, 2: the velocity); returns the log-likelihood of the innovation.
    fn update(&mut self, at: usize, z: &Vector2<f64>, r: &Matrix2<f64>) -> Option<f64> {
        let nu = Vector2::new(z[0] - self.x[at], z[1] - self.x[at + 1]);
        let s = self.p.fixed_view::<2, 2>(at, at).into_owned() + r;
        let det = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
        if !det.is_finite() || det <= 0.0 || det.is_nan() {
            return None;
        }
        let si = Matrix2::new(s[(1, 1)], -s[(0, 1)], -s[(1, 0)], s[(0, 0)]) / det;
        // K = P Hᵀ S⁻¹: two columns of P times S⁻¹
        let pht = self.p.fixed_view::<5, 2>(0, at).into_owned();
        let k = pht * si;
        self.x += k * nu;
        // P − K S Kᵀ = P − K (P Hᵀ)ᵀ
        self.p -= k * pht.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        let d2 = (nu.transpose() * si * nu)[0];
        Some(-0.5 * (d2 + det.ln()) - std::f64::consts::LN_2 - std::f64::consts::PI.ln())
    }

    /// Kalman update with a turn rate and its variance; the log-likelihood.
    fn update_turn_rate(&mut self, w: f64, var: f64) -> Option<f64> {
        let nu = w - self.x[4];
        let s = self.p[(4, 4)] + var;
        if !s.is_finite() || s <= 0.0 {
            return None;
        }
        let ph = self.p.column(4).into_owned();
        let k = ph / s;
        self.x += k * nu;
        self.p -= k * ph.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        Some(-0.5 * (nu * nu / s + s.ln() + std::f64::consts::TAU.ln()))
    }

    /// The position, then the velocity and turn rate if measured; the summed
    /// log-likelihood. The CV model's turn rate is 0, not a state: a measured one only
    /// weighs the model (likelihood of the rate against 0 with the measurement's variance)
    /// — with its prior variance instead, the CV model would explain a turn as well as
    /// straight flight, and lose to the CT model in straight flight.
    fn update_all(
        &mut self,
        model: usize,
        z: &Vector2<f64>,
        r: &Matrix2<f64>,
        v: Option<&VelocityObs>,
    ) -> Option<f64> {
        let mut ll = self.update(0, z, r)?;
        if let Some(v) = v {
            let zv = Vector2::new(v.velocity_mps[0], v.velocity_mps[1]);
            let c = &v.covariance;
            ll += self.update(2, &zv, &Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1]))?;
            if let Some((w, var)) = v.turn_rate {
                if model == CV {
                    if !(var.is_finite() && var > 0.0) {
                        return None;
                    }
                    ll += -0.5 * (w * w / var + var.ln() + std::f64::consts::TAU.ln());
                } else {
                    ll += self.update_turn_rate(w, var)?;
                }
            }
        }
        Some(ll)
    }
}

/// Squared Mahalanobis distance of a measurement `z` (covariance `r`) of the state's
/// components `at` and `at + 1` to a predicted estimate.
fn mahalanobis2_at(c: &Combined, at: usize, z: [f64; 2], r: &[[f64; 2]; 2]) -> f64 {
    let nu = [z[0] - c.x[at], z[1] - c.x[at + 1]];
    let s = [
        [c.p[(at, at)] + r[0][0], c.p[(at, at + 1)] + r[0][1]],
        [c.p[(at + 1, at)] + r[1][0], c.p[(at + 1, at + 1)] + r[1][1]],
    ];
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    if det.is_nan() || det <= 0.0 {
        return f64::INFINITY;
    }
    (s[1][1] * nu[0] * nu[0] - (s[0][1] + s[1][0]) * nu[0] * nu[1] + s[0][0] * nu[1] * nu[1]) / det
}

/// Squared Mahalanobis distance of a measured velocity to a predicted estimate.
pub fn velocity_mahalanobis2(c: &Combined, v: &VelocityObs) -> f64 {
    mahalanobis2_at(c, 2, v.velocity_mps, &v.covariance)
}

/// Squared Mahalanobis distance of a position to a predicted estimate.
pub fn mahalanobis2(c: &Combined, z: [f64; 2], r: &[[f64; 2]; 2]) -> f64 {
    mahalanobis2_at(c, 0, z, r)
}

impl Imm {
    /// A new estimate at a first position: velocity unknown (σ `sigma_speed_mps` per axis)
    /// unless given.
    pub fn new(
        t_s: f64,
        z: [f64; 2],
        r: &[[f64; 2]; 2],
        velocity: Option<([f64; 2], f64)>,
        sigma_speed_mps: f64,
        p: &ImmParams,
    ) -> Self {
        let (v, sv) = velocity.unwrap_or(([0.0, 0.0], sigma_speed_mps));
        let x = State::from([z[0], z[1], v[0], v[1], 0.0]);
        let mut cov = Cov::zeros();
        cov[(0, 0)] = r[0][0];
        cov[(0, 1)] = r[0][1];
        cov[(1, 0)] = r[1][0];
        cov[(1, 1)] = r[1][1];
        cov[(2, 2)] = sv * sv;
        cov[(3, 3)] = sv * sv;
        cov[(4, 4)] = p.prior_sigma_turn_rate.powi(2);
        let m = ModelState { x, p: cov };
        Imm {
            t_s,
            models: [m; MODELS],
            mu: [0.9, 0.1],
        }
    }

    fn transition_probabilities(dt: f64, p: &ImmParams) -> [[f64; MODELS]; MODELS] {
        let a = 1.0 - (-dt.max(0.0) / p.cv_sojourn_s).exp();
        let b = 1.0 - (-dt.max(0.0) / p.ct_sojourn_s).exp();
        [[1.0 - a, a], [b, 1.0 - b]]
    }

    /// The combined estimate predicted to `t_s` (not changing the filter).
    pub fn predicted(&self, t_s: f64, p: &ImmParams) -> Combined {
        let mut s = *self;
        s.predict(t_s, p);
        s.combined()
    }

    /// The combined estimate now.
    pub fn combined(&self) -> Combined {
        let mut x = State::zeros();
        for j in 0..MODELS {
            x += self.models[j].x * self.mu[j];
        }
        let mut cov = Cov::zeros();
        for j in 0..MODELS {
            let d = self.models[j].x - x;
            cov += (self.models[j].p + d * d.transpose()) * self.mu[j];
        }
        Combined {
            x,
            p: cov,
            turn_probability: self.mu[CT],
        }
    }

    /// Mixing and prediction of each model to `t_s`; the model probabilities become the
    /// predicted ones (c_j).
    fn predict(&mut self, t_s: f64, p: &ImmParams) {
        let dt = t_s - self.t_s;
        if dt <= 0.0 {
            return;
        }
        let pi = Self::transition_probabilities(dt, p);
        let mut c = [0.0; MODELS];
        for j in 0..MODELS {
            for i in 0..MODELS {
                c[j] += pi[i][j] * self.mu[i];
            }
        }
        let mut mixed = self.models;
        for j in 0..MODELS {
            if c[j] <= 0.0 {
                continue;
            }
            let w: [f64; MODELS] = std::array::from_fn(|i| pi[i][j] * self.mu[i] / c[j]);
            let mut x = State::zeros();
            for i in 0..MODELS {
                x += self.models[i].x * w[i];
            }
            let mut cov = Cov::zeros();
            for i in 0..MODELS {
                let d = self.models[i].x - x;
                cov += (self.models[i].p + d * d.transpose()) * w[i];
            }
            mixed[j] = ModelState { x, p: cov };
        }
        for j in 0..MODELS {
            mixed[j].predict(j, dt, p);
        }
        self.models = mixed;
        self.mu = c;
        self.t_s = t_s;
    }

    /// One update with a position at `t_s` (predicting to it first); false if the
    /// innovation covariance was degenerate (the estimate is then only predicted).
    pub fn update(&mut self, t_s: f64, z: [f64; 2], r: &[[f64; 2]; 2], p: &ImmParams) -> bool {
        self.update_with(t_s, z, r, None, p)
    }

    /// One update with a position and, if measured, a velocity and turn rate.
    pub fn update_with(
        &mut self,
        t_s: f64,
        z: [f64; 2],
        r: &[[f64; 2]; 2],
        v: Option<&VelocityObs>,
        p: &ImmParams,
    ) -> bool {
        self.predict(t_s, p);
        let zv = Vector2::new(z[0], z[1]);
        let rm = Matrix2::new(r[0][0], r[0][1], r[1][0], r[1][1]);
        let mut ll = [f64::NEG_INFINITY; MODELS];
        let before = self.models;
        for j in 0..MODELS {
            match self.models[j].update_all(j, &zv, &rm, v) {
                Some(l) => ll[j] = l,
                None => {
                    self.models = before;
                    return false;
                }
            }
        }
        let top = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut mu = [0.0; MODELS];
        let mut sum = 0.0;
        for j in 0..MODELS {
            mu[j] = self.mu[j] * (ll[j] - top).exp();
            sum += mu[j];
        }
        if sum > 0.0 && sum.is_finite() {
            for j in 0..MODELS {
                // a floor keeps either model recoverable
                self.mu[j] = (mu[j] / sum).max(1e-6);
            }
            let s: f64 = self.mu.iter().sum();
            for m in &mut self.mu {
                *m /= s;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_psd(p: &Cov) -> bool {
        let sym = (p - p.transpose()).abs().max() < 1e-6 * p.abs().max().max(1.0);
        sym && p.symmetric_eigenvalues().iter().all(|&e| e > -1e-6)
    }

    #[test]
    fn ct_transition_is_exact_on_a_circle_and_jacobian_matches_differences() {
        // 200 m/s east, turning right (clockwise) at 3 °/s for 10 s
        let w = 3f64.to_radians();
        let x = State::from([0.0, 0.0, 200.0, 0.0, w]);
        let (n, f) = ct_transition(&x, 10.0);
        // clockwise from east is towards south: track angle 90° + 30°
        let psi = 90f64.to_radians() + w * 10.0;
        assert!((n[2] - 200.0 * psi.sin()).abs() < 1e-9);
        assert!((n[3] - 200.0 * psi.cos()).abs() < 1e-9);
        let r = 200.0 / w;
        // centre of the circle is south of the start (right of an eastbound aircraft)
        let (cx, cy) = (0.0, -r);
        assert!(((n[0] - cx).hypot(n[1] - cy) - r).abs() < 1e-6);
        for k in 0..5 {
            let h = if k == 4 { 1e-7 } else { 1e-3 };
            let mut a = x;
            let mut b = x;
            a[k] += h;
            b[k] -= h;
            let d = (ct_transition(&a, 10.0).0 - ct_transition(&b, 10.0).0) / (2.0 * h);
            for i in 0..5 {
                assert!(
                    (d[i] - f[(i, k)]).abs() < 1e-4 * (1.0 + f[(i, k)].abs()),
                    "∂{i}/∂{k}: {} vs {}",
                    d[i],
                    f[(i, k)]
                );
            }
        }
        // the small-ω branch agrees with the exact one at its edge
        let x0 = State::from([0.0, 0.0, 200.0, 50.0, 1e-8]);
        let x1 = State::from([0.0, 0.0, 200.0, 50.0, 2e-6]);
        let (a, _) = ct_transition(&x0, 5.0);
        let (b, _) = ct_transition(&x1, 5.0);
        assert!((a - b).norm() < 0.01);
    }

    #[test]
    fn imm_follows_a_turn_and_prefers_ct_in_it() {
        use rand::SeedableRng;
        let p = ImmParams::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let sigma = 30.0;
        let r = [[sigma * sigma, 0.0], [0.0, sigma * sigma]];
        let gauss = |rng: &mut rand_chacha::ChaCha8Rng| crate::sim::noise::gaussian(rng);
        // straight east 120 s, then a 3 °/s right turn for 60 s, then straight
        let truth = |t: f64| -> (f64, f64, f64, f64) {
            let v = 220.0;
            let w = 3f64.to_radians();
            if t <= 120.0 {
                (v * t, 0.0, v, 0.0)
            } else if t <= 180.0 {
                let a = w * (t - 120.0);
                let r0 = v / w;
                (
                    v * 120.0 + r0 * a.sin(),
                    -r0 * (1.0 - a.cos()),
                    v * a.cos(),
                    -v * a.sin(),
                )
            } else {
                let a = w * 60.0;
                let r0 = v / w;
                let (x0, y0) = (v * 120.0 + r0 * a.sin(), -r0 * (1.0 - a.cos()));
                let (vx, vy) = (v * a.cos(), -v * a.sin());
                (x0 + vx * (t - 180.0), y0 + vy * (t - 180.0), vx, vy)
            }
        };
        let (x0, y0, _, _) = truth(0.0);
        let mut imm = Imm::new(0.0, [x0, y0], &r, None, 300.0, &p);
        let (mut err_turn, mut n_turn, mut mu_turn, mut mu_straight, mut n_straight) =
            (0.0, 0, 0.0, 0.0, 0);
        let mut t = 0.0;
        while t < 300.0 {
            t += 1.0;
            let (x, y, _, _) = truth(t);
            let z = [x + sigma * gauss(&mut rng), y + sigma * gauss(&mut rng)];
            assert!(imm.update(t, z, &r, &p));
            let c = imm.combined();
            assert!(is_psd(&c.p), "covariance not PSD at {t}");
            let e = (c.x[0] - x).hypot(c.x[1] - y);
            if (130.0..180.0).contains(&t) {
                err_turn += e * e;
                n_turn += 1;
                mu_turn += c.turn_probability;
            } else if (60.0..115.0).contains(&t) || t > 230.0 {
                mu_straight += c.turn_probability;
                n_straight += 1;
            }
        }
        let rms_turn = (err_turn / n_turn as f64).sqrt();
        let (mu_turn, mu_straight) = (mu_turn / n_turn as f64, mu_straight / n_straight as f64);
        assert!(rms_turn < 30.0, "RMS in the turn {rms_turn:.1} m");
        assert!(
            mu_turn > 0.6 && mu_straight < 0.3,
            "CT probability: turn {mu_turn:.2}, straight {mu_straight:.2}"
        );
        // the turn rate estimate at the end of the turn
        let mut probe = Imm::new(0.0, [x0, y0], &r, None, 300.0, &p);
        for k in 1..=175 {
            let (x, y, _, _) = truth(k as f64);
            probe.update(k as f64, [x, y], &r, &p);
        }
        let w = probe.models[CT].x[4].to_degrees();
        assert!((w - 3.0).abs() < 0.3, "turn rate {w:.2} °/s");
    }

    /// A radar-only aircraft (σ 60 m, one plot per 5 s) through a 3 °/s turn, with and
    /// without its EHS velocity and turn rate beside each plot (exact values 0.85 s old,
    /// advanced by rate × 0.85 s as `ehs_velocity` does).
    #[test]
    fn ehs_velocity_and_turn_rate_take_the_turn_error_down() {
        use rand::SeedableRng;
        let p = ImmParams::default();
        let v = 220.0;
        let w = 3f64.to_radians();
        // straight north-east 200 s, right turn 60 s, straight
        let truth = |t: f64| -> (f64, f64, f64, f64, f64) {
            let a0 = 45f64.to_radians();
            let (t1, t2) = (200.0, 260.0);
            let leg = |x0: f64, y0: f64, a: f64, dt: f64| {
                (
                    x0 + v * a.sin() * dt,
                    y0 + v * a.cos() * dt,
                    v * a.sin(),
                    v * a.cos(),
                )
            };
            if t <= t1 {
                let (x, y, vx, vy) = leg(0.0, 0.0, a0, t);
                (x, y, vx, vy, 0.0)
            } else {
                let r0 = v / w;
                let (x1, y1, _, _) = leg(0.0, 0.0, a0, t1);
                // centre to the right of the track
                let (cx, cy) = (x1 + r0 * a0.cos(), y1 - r0 * a0.sin());
                let arc = |dt: f64| {
                    let a = a0 + w * dt;
                    (
                        cx - r0 * a.cos(),
                        cy + r0 * a.sin(),
                        v * a.sin(),
                        v * a.cos(),
                    )
                };
                if t <= t2 {
                    let (x, y, vx, vy) = arc(t - t1);
                    (x, y, vx, vy, w)
                } else {
                    let (x2, y2, _, _) = arc(t2 - t1);
                    let (x, y, vx, vy) = leg(x2, y2, a0 + w * (t2 - t1), t - t2);
                    (x, y, vx, vy, 0.0)
                }
            }
        };
        let run = |ehs: bool| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let sigma = 60.0;
            let r = [[sigma * sigma, 0.0], [0.0, sigma * sigma]];
            let (x0, y0, ..) = truth(0.0);
            let mut imm = Imm::new(0.0, [x0, y0], &r, None, 300.0, &p);
            let (mut e2, mut n) = (0.0, 0);
            let mut t = 0.0;
            while t < 400.0 {
                t += 5.0;
                let (x, y, ..) = truth(t);
                let (.., vx, vy, rate) = truth(t - 0.85);
                let g = |rng: &mut rand_chacha::ChaCha8Rng| crate::sim::noise::gaussian(rng);
                let z = [x + sigma * g(&mut rng), y + sigma * g(&mut rng)];
                let a = vx.atan2(vy) + rate * 0.85;
                let obs = VelocityObs {
                    velocity_mps: [v * a.sin(), v * a.cos()],
                    covariance: [[4.0, 0.0], [0.0, 4.0]],
                    turn_rate: Some((rate, 0.1f64.to_radians().powi(2))),
                };
                assert!(imm.update_with(t, z, &r, ehs.then_some(&obs), &p));
                // the track between plots, every second, as it is put out
                for k in 0..5 {
                    let ts = t + k as f64;
                    let c = imm.predicted(ts, &p);
                    let (xt, yt, ..) = truth(ts);
                    if (200.0..280.0).contains(&ts) {
                        e2 += (c.x[0] - xt).powi(2) + (c.x[1] - yt).powi(2);
                        n += 1;
                    }
                }
            }
            (e2 / n as f64).sqrt()
        };
        let (with, without) = (run(true), run(false));
        eprintln!("RMS in and after the turn: {with:.1} m with EHS, {without:.1} m without");
        assert!(
            with < 0.5 * without,
            "RMS in and after the turn: {with:.1} m with EHS, {without:.1} m without"
        );
    }
}
