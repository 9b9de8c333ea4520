//! Deterministic random streams and noise: each sensor and aircraft draws from its own
//! ChaCha8 stream, seeded from the scenario seed and a label, so adding an aircraft does not
//! change the others' noise.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A stream for `label` under `seed` (FNV-1a of the label mixed with the seed).
pub fn stream(seed: u64, label: &str) -> ChaCha8Rng {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    ChaCha8Rng::seed_from_u64(seed ^ h.rotate_left(17))
}

/// A standard normal draw (Box–Muller; one value per call, deterministic).
pub fn gaussian(rng: &mut impl Rng) -> f64 {
    // u1 in (0, 1] so that ln is finite
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A first-order Gauss–Markov process with standard deviation `sigma` and correlation time
/// `tau_s` (white noise when `tau_s` is 0), sampled at increasing times.
#[derive(Debug, Clone)]
pub struct GaussMarkov {
    sigma: f64,
    tau_s: f64,
    last: Option<(f64, f64)>,
}

impl GaussMarkov {
    /// A process of `sigma` and `tau_s`.
    pub fn new(sigma: f64, tau_s: f64) -> Self {
        GaussMarkov {
            sigma,
            tau_s,
            last: None,
        }
    }

    /// The value at `t_s`.
    pub fn sample(&mut self, rng: &mut impl Rng, t_s: f64) -> f64 {
        let w = gaussian(rng);
        let v = match self.last {
            Some((t0, x0)) if self.tau_s > 0.0 => {
                let phi = (-(t_s - t0).max(0.0) / self.tau_s).exp();
                phi * x0 + self.sigma * (1.0 - phi * phi).sqrt() * w
            }
            _ => self.sigma * w,
        };
        self.last = Some((t_s, v));
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_moments() {
        let mut rng = stream(1, "test");
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| gaussian(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }

    #[test]
    fn gauss_markov_keeps_sigma_and_correlates() {
        let mut rng = stream(2, "gm");
        let mut gm = GaussMarkov::new(3.0, 20.0);
        let xs: Vec<f64> = (0..100_000)
            .map(|i| gm.sample(&mut rng, i as f64))
            .collect();
        let var = xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64;
        assert!((var.sqrt() - 3.0).abs() < 0.15, "{}", var.sqrt());
        let lag1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (xs.len() - 1) as f64 / var;
        assert!((lag1 - (-1.0f64 / 20.0).exp()).abs() < 0.02, "{lag1}");
    }

    #[test]
    fn streams_are_independent_and_repeatable() {
        let a: u64 = stream(5, "a").random();
        let b: u64 = stream(5, "b").random();
        assert_ne!(a, b);
        assert_eq!(a, stream(5, "a").random::<u64>());
    }
}
