//! The two ADS-B error models (section 3.4 of the thesis named in [`crate::estimate`]).
//!
//! Current model (3.4.1): the position covariance is σ²·I with σ from the reported NACp
//! (Table 3.1, configurable).
//!
//! New model (3.4.2, with the thesis' slips corrected as listed below): H_b = I₂ (an x, y
//! bias per ADS-B sensor and trajectory), R = P_q + P_nav + P_LT with
//! - P_q = diag(Δλ², Δφ²)/12 in m² — the quantization of the position item actually
//!   decoded (I021/130: Δ = 180/2²³ °, I021/131: 180/2³⁰ °; the thesis' "94e-9 rad" is
//!   180/2²⁵ °), converted with the prime-vertical (east) and meridian (north) radii;
//! - P_nav = σ²·I with σ = 12.3 m (σ², where the thesis prints σ);
//! - P_LT = σ_t²·(v_min²·I + v vᵀ), σ_t = σ_LT/|v| the along-track residual spread in
//!   seconds.

use crate::geo::{meridian_radius_m, prime_vertical_radius_m};
use crate::report::AdsbObs;

/// Table 3.1: the standard deviation σ (m) for NACp 0–11 (95 % EPU / 2.448 for the
/// Rayleigh-distributed horizontal error, as the thesis lists it).
pub const NACP_SIGMA_M: [f64; 12] = [
    6547.8088, 6547.8088, 6547.8088, 3273.9044, 654.7809, 327.3904, 163.6952, 65.4781, 32.739,
    3.5355, 1.0607, 1.0607,
];

/// σ of the new model's navigation term, m.
pub const NAV_SIGMA_M: f64 = 12.3;

/// The current (NACp) model.
#[derive(Debug, Clone, PartialEq)]
pub struct NacpModel {
    /// σ per NACp value, m.
    pub table_m: [f64; 12],
    /// σ when no NACp was reported, m.
    pub unknown_m: f64,
}

impl Default for NacpModel {
    fn default() -> Self {
        NacpModel {
            table_m: NACP_SIGMA_M,
            unknown_m: NACP_SIGMA_M[0],
        }
    }
}

impl NacpModel {
    /// σ for a report.
    pub fn sigma_m(&self, obs: &AdsbObs) -> f64 {
        obs.nacp
            .and_then(|n| self.table_m.get(n as usize).copied())
            .unwrap_or(self.unknown_m)
    }

    /// R = σ² I.
    pub fn covariance(&self, obs: &AdsbObs) -> [[f64; 2]; 2] {
        let s2 = self.sigma_m(obs).powi(2);
        [[s2, 0.0], [0.0, s2]]
    }
}

/// The new (latency) model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyModel {
    /// σ of P_nav, m.
    pub nav_sigma_m: f64,
    /// v_min of P_LT, m/s.
    pub v_min_mps: f64,
}

impl Default for LatencyModel {
    fn default() -> Self {
        LatencyModel {
            nav_sigma_m: NAV_SIGMA_M,
            v_min_mps: 10.0,
        }
    }
}

impl LatencyModel {
    /// P_q: quantization covariance of the decoded position item, m² (x east, y north).
    pub fn quantization(obs: &AdsbObs) -> [[f64; 2]; 2] {
        let d = obs.position_lsb_deg.to_radians();
        let east = d * prime_vertical_radius_m(obs.lat_rad) * obs.lat_rad.cos();
        let north = d * meridian_radius_m(obs.lat_rad);
        [[east * east / 12.0, 0.0], [0.0, north * north / 12.0]]
    }

    /// P_q + P_nav.
    pub fn without_along_track(&self, obs: &AdsbObs) -> [[f64; 2]; 2] {
        let q = Self::quantization(obs);
        let n = self.nav_sigma_m.powi(2);
        [[q[0][0] + n, q[0][1]], [q[1][0], q[1][1] + n]]
    }

    /// R = P_q + P_nav + P_LT for velocity `v` and along-track spread `sigma_t_s` (s).
    pub fn covariance(&self, obs: &AdsbObs, v: [f64; 2], sigma_t_s: f64) -> [[f64; 2]; 2] {
        let mut r = self.without_along_track(obs);
        let st2 = sigma_t_s * sigma_t_s;
        let vm2 = self.v_min_mps * self.v_min_mps;
        r[0][0] += st2 * (vm2 + v[0] * v[0]);
        r[0][1] += st2 * v[0] * v[1];
        r[1][0] += st2 * v[0] * v[1];
        r[1][1] += st2 * (vm2 + v[1] * v[1]);
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(nacp: Option<u8>, lsb: f64) -> AdsbObs {
        AdsbObs {
            nacp,
            position_lsb_deg: lsb,
            lat_rad: 45f64.to_radians(),
            ground_speed_mps: None,
            track_rad: None,
        }
    }

    #[test]
    fn nacp_model_by_hand() {
        let m = NacpModel::default();
        assert_eq!(
            m.covariance(&obs(Some(9), 1e-9)),
            [[3.5355f64.powi(2), 0.0], [0.0, 3.5355f64.powi(2)]]
        );
        assert_eq!(m.sigma_m(&obs(Some(7), 1e-9)), 65.4781);
        assert_eq!(m.sigma_m(&obs(None, 1e-9)), 6547.8088);
        assert_eq!(m.sigma_m(&obs(Some(15), 1e-9)), 6547.8088);
    }

    #[test]
    fn latency_model_by_hand() {
        // I021/130 at 45°N: Δ = 180/2²³ ° = 3.745e-7 rad; north: Δ·M(45°) = 3.745e-7 × 6 367 381.8
        // = 2.3846 m → 2.3846²/12 = 0.4739 m²; east: Δ·N cos φ = 3.745e-7 × 6 388 838.3 × 0.70711
        // = 1.6918 m → 0.2385 m²
        let o = obs(Some(8), survfuse_asterix::cat021::POSITION_LSB_DEG);
        let q = LatencyModel::quantization(&o);
        assert!((q[1][1] - 0.4739).abs() < 1e-3, "{}", q[1][1]);
        assert!((q[0][0] - 0.2385).abs() < 1e-3, "{}", q[0][0]);
        // σ_t = 0.1 s, v = (200, 0), v_min 10: P_LT = 0.01·(100 I + diag(40000, 0)) = diag(401, 1)
        let m = LatencyModel::default();
        let r = m.covariance(&o, [200.0, 0.0], 0.1);
        assert!((r[0][0] - (q[0][0] + 151.29 + 401.0)).abs() < 1e-9);
        assert!((r[1][1] - (q[1][1] + 151.29 + 1.0)).abs() < 1e-9);
        assert_eq!(r[0][1], 0.0);
        // the thesis' 94e-9 rad is the LSB 180/2²⁵ °
        assert!(((180.0f64 / 33_554_432.0).to_radians() - 94e-9).abs() < 0.5e-9);
    }
}
