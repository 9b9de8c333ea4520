//! The tracker's parameters and their defaults.

use super::imm::ImmParams;

/// Parameters of the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerParams {
    /// The filter.
    pub imm: ImmParams,
    /// Gate on the squared Mahalanobis distance (2 degrees of freedom; 16: 99.97 %).
    pub gate_chi2: f64,
    /// A report whose address names a track but which lies this far outside it (squared
    /// Mahalanobis distance) restarts the track's estimate at the report — once
    /// `outlier_run` such reports have come in a row (the earlier ones are outliers).
    pub restart_chi2: f64,
    /// A report associated by address or code that lies this far outside its confirmed
    /// track (squared Mahalanobis distance; 30: p = 3·10⁻⁷ with 2 degrees of freedom) is an
    /// outlier — a plot's range or azimuth jump, a garbled report — and is not used, unless
    /// it is the `outlier_run`-th in a row (then the track, not the report, is wrong).
    pub outlier_chi2: f64,
    /// Outliers in a row after which the next is used after all.
    pub outlier_run: u32,
    /// A track with fewer updates than this restarts at an outlier (by address) instead
    /// of leaving it out.
    pub young_updates: u32,
    /// σ of each velocity component of a new track, m/s.
    pub init_sigma_speed_mps: f64,
    /// Updates that establish a track (and confirm it, with
    /// [`TrackerParams::confirm_sigma_speed_mps`]).
    pub confirm_updates: u32,
    /// … and the velocity σ (the larger axis of its covariance) it must be known to, m/s.
    pub confirm_sigma_speed_mps: f64,
    /// A track not yet established not updated for this long is deleted, s.
    pub tentative_timeout_s: f64,
    /// An established track not updated for this long is deleted, s.
    pub coast_s: f64,
    /// Late reports up to this much older than a track's newest update are used in their
    /// place, s.
    pub oos_window_s: f64,
    /// Whether radar plots' Mode S EHS velocity and turn rate (BDS 5,0) are used.
    pub ehs: bool,
    /// Mean age of a BDS 5,0 register's values at the plot, s.
    pub ehs_age_s: f64,
    /// σ of that age, s.
    pub ehs_sigma_age_s: f64,
    /// σ of the EHS ground speed, m/s.
    pub ehs_sigma_speed_mps: f64,
    /// σ of the EHS track angle, degrees.
    pub ehs_sigma_track_deg: f64,
    /// σ of the EHS turn rate, degrees/s.
    pub ehs_sigma_turn_rate_deg_s: f64,
    /// An EHS velocity this far from its track (squared Mahalanobis distance, 2 degrees of
    /// freedom) is not used (a stale or wrong register; the plot's position still is).
    pub ehs_gate_chi2: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            imm: ImmParams::default(),
            gate_chi2: 16.0,
            restart_chi2: 2_500.0,
            outlier_chi2: 30.0,
            outlier_run: 3,
            young_updates: 5,
            init_sigma_speed_mps: 300.0,
            confirm_updates: 2,
            confirm_sigma_speed_mps: 25.0,
            tentative_timeout_s: 20.0,
            coast_s: 30.0,
            oos_window_s: 15.0,
            ehs: true,
            // a register refreshed every 1.3 s at most, read at a random point of it, plus
            // about 0.2 s of avionics: 0.2 + 1.3/2 on average, 1.3/√12 spread
            ehs_age_s: 0.85,
            ehs_sigma_age_s: 0.4,
            // LSBs of 2 kt and 0.18° (σ 0.3 kt, 0.05°) and the navigation system's noise
            ehs_sigma_speed_mps: 1.0,
            ehs_sigma_track_deg: 0.3,
            ehs_sigma_turn_rate_deg_s: 0.1,
            ehs_gate_chi2: 100.0,
        }
    }
}
