//! The 4-state constant-velocity Kalman filter of the thesis' appendix A, with the
//! measurement covariance from interpolation residuals, and its RTS smoother.
//!
//! State [x y vx vy], F = [[1 0 T 0] [0 1 0 T] [0 0 1 0] [0 0 0 1]], white-noise acceleration
//! Q = σa²·[[T⁴/4 I, T³/2 I] [T³/2 I, T² I]] (the thesis prints T³/3 off the diagonal; T³/2 is
//! the covariance of the discretised white-noise acceleration model).
//!
//! Interpolation residuals (A.4–A.9): x̂ₙ interpolates xₙ₋₁ and xₙ₊₁ linearly at tₙ, Δₙ = xₙ − x̂ₙ.
//! With a = (tₙ − tₙ₋₁)/(tₙ₊₁ − tₙ₋₁), Var Δₙ = σ²(1 + (1 − a)² + a²), not σ²; the corrected
//! estimate divides each Δₙ² by that factor ([`ResidualForm::Corrected`]); the thesis' raw
//! form ([`ResidualForm::Thesis`]) is kept for comparison.

use nalgebra::{Matrix2, Matrix4, Matrix4x2, Vector2, Vector4};

/// How interpolation residuals become a variance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ResidualForm {
    /// Each Δ² divided by (1 + (1 − a)² + a²): unbiased for white noise.
    #[default]
    Corrected,
    /// The thesis' eqs. A.6–A.8 as printed (overestimates σ² by that factor, 1.5 for even
    /// spacing).
    Thesis,
}

/// A position sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Position.
    pub x_m: f64,
    /// Position.
    pub y_m: f64,
}

/// Interpolation residuals: for each interior sample, (a, Δx, Δy).
pub fn interpolation_residuals(s: &[Sample]) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::with_capacity(s.len().saturating_sub(2));
    for w in s.windows(3) {
        let (p, c, n) = (w[0], w[1], w[2]);
        let span = n.t_s - p.t_s;
        if span <= 0.0 {
            continue;
        }
        let a = (c.t_s - p.t_s) / span;
        let xi = p.x_m + (n.x_m - p.x_m) * a;
        let yi = p.y_m + (n.y_m - p.y_m) * a;
        out.push((a, c.x_m - xi, c.y_m - yi));
    }
    out
}

/// The variance factor of an interpolation residual at fraction `a`.
pub fn residual_factor(a: f64) -> f64 {
    1.0 + (1.0 - a) * (1.0 - a) + a * a
}

/// Measurement covariance from interpolation residuals (A.6–A.9), `None` below 3 samples.
pub fn residual_covariance(s: &[Sample], form: ResidualForm) -> Option<Matrix2<f64>> {
    let res = interpolation_residuals(s);
    if res.is_empty() {
        return None;
    }
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for (a, dx, dy) in &res {
        let f = match form {
            ResidualForm::Corrected => residual_factor(*a),
            ResidualForm::Thesis => 1.0,
        };
        xx += dx * dx / f;
        yy += dy * dy / f;
        xy += dx * dy / f;
    }
    let n = res.len() as f64;
    Some(Matrix2::new(xx / n, xy / n, xy / n, yy / n))
}

/// Rotation of a plane vector into (along-track, cross-track) for track angle α (from
/// north, clockwise): LT = sin α·Δx + cos α·Δy, XT = −cos α·Δx + sin α·Δy (thesis 3.60).
pub fn to_along_cross(alpha: f64, dx: f64, dy: f64) -> (f64, f64) {
    let (s, c) = alpha.sin_cos();
    (s * dx + c * dy, -c * dx + s * dy)
}

/// F for a step of `t` seconds.
pub fn transition(t: f64) -> Matrix4<f64> {
    Matrix4::new(
        1.0, 0.0, t, 0.0, 0.0, 1.0, 0.0, t, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}

/// White-noise acceleration Q for a step of `t` seconds and acceleration σ `sa`.
pub fn process_noise(t: f64, sa: f64) -> Matrix4<f64> {
    let q = sa * sa;
    let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
    Matrix4::new(
        t4 / 4.0 * q,
        0.0,
        t3 / 2.0 * q,
        0.0,
        0.0,
        t4 / 4.0 * q,
        0.0,
        t3 / 2.0 * q,
        t3 / 2.0 * q,
        0.0,
        t2 * q,
        0.0,
        0.0,
        t3 / 2.0 * q,
        0.0,
        t2 * q,
    )
}

/// One step of a filter run, kept for smoothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Time.
    pub t_s: f64,
    /// Predicted state.
    pub x_pred: Vector4<f64>,
    /// Predicted covariance.
    pub p_pred: Matrix4<f64>,
    /// Filtered state.
    pub x: Vector4<f64>,
    /// Filtered covariance.
    pub p: Matrix4<f64>,
    /// Whether the measurement was used (not gated out).
    pub used: bool,
}

/// A measurement for the CV filter: position and its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time.
    pub t_s: f64,
    /// Position.
    pub z: Vector2<f64>,
    /// Covariance.
    pub r: Matrix2<f64>,
}

/// Options of the CV filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvOptions {
    /// Acceleration σ of the process noise, m/s².
    pub sigma_accel_mps2: f64,
    /// Initial velocity σ, m/s.
    pub sigma_velocity0_mps: f64,
    /// Mahalanobis gate (χ², 2 dof) above which a measurement is skipped; `f64::INFINITY`
    /// disables gating.
    pub gate_chi2: f64,
}

impl Default for CvOptions {
    fn default() -> Self {
        CvOptions {
            sigma_accel_mps2: 0.5,
            sigma_velocity0_mps: 300.0,
            gate_chi2: f64::INFINITY,
        }
    }
}

/// Where a filter run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// From the first measurement: its position, velocity `v0` (zero when `None`) with the
    /// options' wide velocity σ.
    First(Option<Vector2<f64>>),
    /// Carried on from an earlier run that ended at `t_s` with state `x` and covariance `p`
    /// (the previous piece of the same track).
    Carry {
        /// Time of the state.
        t_s: f64,
        /// State.
        x: Vector4<f64>,
        /// Covariance.
        p: Matrix4<f64>,
    },
}

/// Runs the 4-state CV filter over time-ordered measurements. The first measurement
/// initialises position (velocity 0 with a wide σ, or `v0` when given).
pub fn run(ms: &[Measurement], o: &CvOptions, v0: Option<Vector2<f64>>) -> Vec<Step> {
    run_from(ms, o, Start::First(v0))
}

/// Runs the CV filter from `start` over time-ordered measurements.
pub fn run_from(ms: &[Measurement], o: &CvOptions, start: Start) -> Vec<Step> {
    let mut out = Vec::with_capacity(ms.len());
    let (mut x, mut p, mut t_prev, rest) = match start {
        Start::First(v0) => {
            let Some(first) = ms.first() else { return out };
            let v = v0.unwrap_or_else(Vector2::zeros);
            let x = Vector4::new(first.z[0], first.z[1], v[0], v[1]);
            let sv = o.sigma_velocity0_mps * o.sigma_velocity0_mps;
            let mut p = Matrix4::zeros();
            p.fixed_view_mut::<2, 2>(0, 0).copy_from(&first.r);
            p[(2, 2)] = sv;
            p[(3, 3)] = sv;
            out.push(Step {
                t_s: first.t_s,
                x_pred: x,
                p_pred: p,
                x,
                p,
                used: true,
            });
            (x, p, first.t_s, &ms[1..])
        }
        Start::Carry { t_s, x, p } => (x, p, t_s, ms),
    };
    for m in rest {
        let dt = (m.t_s - t_prev).max(0.0);
        let f = transition(dt);
        let x_pred = f * x;
        let p_pred = f * p * f.transpose() + process_noise(dt, o.sigma_accel_mps2);
        let h = nalgebra::Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let nu = m.z - h * x_pred;
        let s = h * p_pred * h.transpose() + m.r;
        let (xn, pn, used) = match s.try_inverse() {
            Some(si) if (nu.transpose() * si * nu)[0] <= o.gate_chi2 => {
                let k: Matrix4x2<f64> = p_pred * h.transpose() * si;
                let ikh = Matrix4::identity() - k * h;
                let pn = ikh * p_pred * ikh.transpose() + k * m.r * k.transpose();
                (x_pred + k * nu, 0.5 * (pn + pn.transpose()), true)
            }
            _ => (x_pred, p_pred, false),
        };
        x = xn;
        p = pn;
        t_prev = m.t_s.max(t_prev);
        out.push(Step {
            t_s: m.t_s,
            x_pred,
            p_pred,
            x,
            p,
            used,
        });
    }
    out
}

/// Rauch–Tung–Striebel smoothing of a filter run: smoothed (state, covariance) per step.
pub fn smooth(steps: &[Step]) -> Vec<(Vector4<f64>, Matrix4<f64>)> {
    let n = steps.len();
    let mut out: Vec<(Vector4<f64>, Matrix4<f64>)> = steps.iter().map(|s| (s.x, s.p)).collect();
    for k in (0..n.saturating_sub(1)).rev() {
        let dt = (steps[k + 1].t_s - steps[k].t_s).max(0.0);
        let f = transition(dt);
        let Some(pinv) = steps[k + 1].p_pred.try_inverse() else {
            continue;
        };
        let c = steps[k].p * f.transpose() * pinv;
        let (xs1, ps1) = out[k + 1];
        let xs = steps[k].x + c * (xs1 - steps[k + 1].x_pred);
        let ps = steps[k].p + c * (ps1 - steps[k + 1].p_pred) * c.transpose();
        out[k] = (xs, 0.5 * (ps + ps.transpose()));
    }
    out
}

/// The smoothed velocity averaged over time-ordered measurements, m/s (east, north): the CV
/// filter with process noise `sigma_accel_mps2` run over them from a zero velocity, then
/// smoothed. The best single velocity of a section flown straight; NaN without measurements.
pub fn mean_smoothed_velocity(ms: &[Measurement], sigma_accel_mps2: f64) -> [f64; 2] {
    let run = run(
        ms,
        &CvOptions {
            sigma_accel_mps2,
            ..Default::default()
        },
        None,
    );
    let sm = smooth(&run);
    let n = sm.len() as f64;
    [
        sm.iter().map(|s| s.0[2]).sum::<f64>() / n,
        sm.iter().map(|s| s.0[3]).sum::<f64>() / n,
    ]
}

/// Track angle and speed of a straight section from a filter run (thesis A.10–A.11): the
/// mean of the track angles whose step from the previous one is below `converged_rad`
/// (1e-4 in the thesis), and the mean speed over the same steps. `None` if none converged.
pub fn track_angle_and_speed(steps: &[Step], converged_rad: f64) -> Option<(f64, f64)> {
    let mut sum_s = 0.0;
    let mut sum_c = 0.0;
    let mut speed = 0.0;
    let mut n = 0usize;
    let mut prev: Option<f64> = None;
    for s in steps {
        let a = s.x[2].atan2(s.x[3]);
        if let Some(p) = prev
            && crate::geo::wrap_pi(a - p).abs() < converged_rad
        {
            sum_s += a.sin();
            sum_c += a.cos();
            speed += s.x[2].hypot(s.x[3]);
            n += 1;
        }
        prev = Some(a);
    }
    (n > 0).then(|| {
        (
            crate::geo::wrap_two_pi(sum_s.atan2(sum_c)),
            speed / n as f64,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize, dt: f64) -> Vec<Sample> {
        (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                Sample {
                    t_s: t,
                    x_m: 1000.0 + 200.0 * t,
                    y_m: -500.0 + 100.0 * t,
                }
            })
            .collect()
    }

    #[test]
    fn noiseless_line_gives_exact_velocity_and_zero_residuals() {
        let s = line(60, 4.0);
        assert!(
            residual_covariance(&s, ResidualForm::Corrected)
                .unwrap()
                .norm()
                < 1e-9
        );
        let r = Matrix2::identity() * 100.0;
        let ms: Vec<Measurement> = s
            .iter()
            .map(|s| Measurement {
                t_s: s.t_s,
                z: Vector2::new(s.x_m, s.y_m),
                r,
            })
            .collect();
        let run = run(&ms, &CvOptions::default(), None);
        let last = run.last().unwrap();
        assert!(
            (last.x[2] - 200.0).abs() < 0.05 && (last.x[3] - 100.0).abs() < 0.05,
            "{:?}",
            last.x
        );
        let (alpha, speed) = track_angle_and_speed(&run, 1e-4).unwrap();
        assert!((alpha - 200f64.atan2(100.0)).abs() < 1e-3);
        assert!((speed - 200f64.hypot(100.0)).abs() < 0.5);
        let sm = smooth(&run);
        assert!(
            (sm[0].0[2] - 200.0).abs() < 0.05,
            "smoothed first velocity {}",
            sm[0].0[2]
        );
    }

    #[test]
    fn residual_factor_corrects_the_variance() {
        // even spacing: a = 1/2, factor 1.5; white noise σ = 10 → corrected ≈ 100, thesis ≈ 150
        assert_eq!(residual_factor(0.5), 1.5);
        let mut rng = crate::sim::noise::stream(9, "cv");
        let s: Vec<Sample> = line(40_000, 1.0)
            .into_iter()
            .map(|s| Sample {
                x_m: s.x_m + 10.0 * crate::sim::noise::gaussian(&mut rng),
                y_m: s.y_m + 10.0 * crate::sim::noise::gaussian(&mut rng),
                ..s
            })
            .collect();
        let c = residual_covariance(&s, ResidualForm::Corrected).unwrap();
        let t = residual_covariance(&s, ResidualForm::Thesis).unwrap();
        assert!((c[(0, 0)] / 100.0 - 1.0).abs() < 0.03, "{}", c[(0, 0)]);
        assert!((t[(0, 0)] / 150.0 - 1.0).abs() < 0.03, "{}", t[(0, 0)]);
    }

    #[test]
    fn along_cross_rotation() {
        // heading east (α = 90°): a step east is along-track, a step north (to the left) is +XT
        let (lt, xt) = to_along_cross(std::f64::consts::FRAC_PI_2, 10.0, 0.0);
        assert!((lt - 10.0).abs() < 1e-12 && xt.abs() < 1e-12);
        let (lt, xt) = to_along_cross(std::f64::consts::FRAC_PI_2, 0.0, 5.0);
        assert!(lt.abs() < 1e-12 && (xt - 5.0).abs() < 1e-12);
    }

    #[test]
    fn q_has_t3_over_2() {
        let q = process_noise(2.0, 1.0);
        assert_eq!(q[(0, 0)], 4.0);
        assert_eq!(q[(0, 2)], 4.0);
        assert_eq!(q[(2, 2)], 4.0);
    }
}
