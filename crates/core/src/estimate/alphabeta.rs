//! The α-β discounted-least-squares filter of the thesis' appendix A.
//!
//! For a chosen K, the discount θ ∈ (0, 1) solves
//! −(1+K)θ⁴ − 2(1+K)θ³ + 2θ² + (6+2K)θ + K − 5 = 0 (A.1), then α = 1 − θ² (A.2) and
//! β = (1 − θ)² (A.3). Per axis, with T the time since the previous report:
//! x̂⁻ = x̂ + v̂T, r = z − x̂⁻, x̂ = x̂⁻ + αr, v̂ = v̂ + (β/T) r.

/// θ for `k`, the root of A.1 in (0, 1), or `None` if there is none (K outside about
/// (−1, 5)).
pub fn theta(k: f64) -> Option<f64> {
    let f = |t: f64| {
        -(1.0 + k) * t.powi(4) - 2.0 * (1.0 + k) * t.powi(3) + 2.0 * t * t + (6.0 + 2.0 * k) * t + k
            - 5.0
    };
    if !k.is_finite() {
        return None;
    }
    // scan for a sign change, then bisect
    let n = 1000;
    let mut prev = (1e-9, f(1e-9));
    for i in 1..=n {
        let t = (f64::from(i) / f64::from(n)).min(1.0 - 1e-12);
        let v = f(t);
        if prev.1 == 0.0 {
            return Some(prev.0);
        }
        if prev.1 * v < 0.0 {
            let (mut a, mut b) = (prev.0, t);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if f(a) * f(m) <= 0.0 {
                    b = m;
                } else {
                    a = m;
                }
            }
            return Some(0.5 * (a + b));
        }
        prev = (t, v);
    }
    None
}

/// The gains (α, β) for `k`.
pub fn gains(k: f64) -> Option<(f64, f64)> {
    theta(k).map(|t| (1.0 - t * t, (1.0 - t) * (1.0 - t)))
}

/// Runs the filter on one axis: `(t, z)` samples in time order; returns (position,
/// velocity) estimates per sample. The first two samples initialise it.
pub fn filter(samples: &[(f64, f64)], alpha: f64, beta: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(samples.len());
    let Some(&(t0, z0)) = samples.first() else {
        return out;
    };
    let (mut x, mut v, mut t_prev) = (z0, 0.0, t0);
    out.push((x, v));
    for (i, &(t, z)) in samples.iter().enumerate().skip(1) {
        let dt = t - t_prev;
        if i == 1 {
            v = if dt > 0.0 { (z - x) / dt } else { 0.0 };
            x = z;
        } else if dt > 0.0 {
            let xp = x + v * dt;
            let r = z - xp;
            x = xp + alpha * r;
            v += beta / dt * r;
        }
        t_prev = t;
        out.push((x, v));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theta_solves_a1() {
        // K = 1: A.1 is −2θ⁴ − 4θ³ + 2θ² + 8θ − 4 = 0, i.e. θ⁴ + 2θ³ − θ² − 4θ + 2 = 0;
        // f(0.5) = 0.0625 > 0, f(0.6) = −0.198 < 0, bisection gives θ = 0.5213797068…
        let t = theta(1.0).unwrap();
        assert!((t - 0.521_379_706_804_567_4).abs() < 1e-12, "{t}");
        let (a, b) = gains(1.0).unwrap();
        assert!((a - 0.728_163_201_332_383_3).abs() < 1e-12);
        assert!((b - 0.229_077_385_058_481_9).abs() < 1e-12);
        // K = 2: θ = 0.300680891353556
        assert!((theta(2.0).unwrap() - 0.300_680_891_353_556).abs() < 1e-12);
        assert!(theta(7.0).is_none());
    }

    #[test]
    fn tracks_a_ramp_without_lag() {
        // on a noiseless constant-velocity line the filter converges to the true velocity
        let (a, b) = gains(1.0).unwrap();
        let s: Vec<(f64, f64)> = (0..50)
            .map(|i| (f64::from(i) * 4.0, 100.0 + 230.0 * f64::from(i) * 4.0))
            .collect();
        let out = filter(&s, a, b);
        let (x, v) = out[49];
        assert!((v - 230.0).abs() < 1e-9 && (x - s[49].1).abs() < 1e-6);
    }
}
