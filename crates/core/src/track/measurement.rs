//! One report as the tracker takes it ([`Measurement`]), and the velocity a Mode S EHS
//! radar's plot tells ([`ehs_velocity`]).

use survfuse_asterix::item::{Callsign, DataSourceId};

use super::imm::{Imm, VelocityObs};
use super::params::TrackerParams;

/// One report as the tracker takes it: a plane position with its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time of measurement, s since midnight of the recording date.
    pub t_s: f64,
    /// The sensor.
    pub sensor: DataSourceId,
    /// Mode S address.
    pub address: Option<u32>,
    /// Mode 3/A code.
    pub mode_3a: Option<u16>,
    /// Identification.
    pub callsign: Option<Callsign>,
    /// Plane position [x east, y north], m.
    pub position: [f64; 2],
    /// Its covariance, m².
    pub covariance_m2: [[f64; 2]; 2],
    /// Height, m.
    pub height_m: f64,
    /// A radar plot (else ADS-B).
    pub radar: bool,
    /// The aircraft's own velocity (and turn rate) in the plane, from Mode S EHS
    /// ([`ehs_velocity`]).
    pub velocity: Option<VelocityObs>,
}

impl Measurement {
    /// From a corrected (or raw) report.
    pub fn from_corrected(c: &crate::stream::correct::Corrected) -> Self {
        let r = &c.report;
        Measurement {
            t_s: r.t_s,
            sensor: r.sensor,
            address: r.address,
            mode_3a: r.mode_3a,
            callsign: r.callsign,
            position: [r.position.x_m, r.position.y_m],
            covariance_m2: c.covariance_m2,
            height_m: r.height_m,
            radar: r.is_radar(),
            velocity: None,
        }
    }

    /// … with the EHS velocity of a radar plot that has one, when `p.ehs` says so.
    pub fn from_corrected_in(
        c: &crate::stream::correct::Corrected,
        plane: &crate::geo::SystemPlane,
        p: &TrackerParams,
    ) -> Self {
        let mut m = Self::from_corrected(c);
        if let crate::report::Observation::Radar(o) = &c.report.obs
            && let Some([gs, trk]) = o.ground_vector
        {
            m.velocity = ehs_velocity(
                plane,
                &c.report.position,
                c.report.height_m,
                gs,
                trk,
                o.track_rate_rad_s,
                p,
            );
        }
        m
    }

    /// Updates a track's filter with it.
    pub(super) fn update(&self, imm: &mut Imm, p: &TrackerParams) {
        imm.update_with(
            self.t_s,
            self.position,
            &self.covariance_m2,
            self.velocity.as_ref(),
            &p.imm,
        );
    }

    pub(super) fn is_finite(&self) -> bool {
        self.t_s.is_finite()
            && self.position.iter().all(|v| v.is_finite())
            && self.covariance_m2.iter().flatten().all(|v| v.is_finite())
            && self.height_m.is_finite()
            && self.velocity.is_none_or(|v| {
                v.velocity_mps.iter().all(|x| x.is_finite())
                    && v.covariance.iter().flatten().all(|x| x.is_finite())
                    && v.turn_rate
                        .is_none_or(|(w, s)| w.is_finite() && s.is_finite())
            })
    }
}

/// An EHS plot starts its track with the aircraft's velocity (σ: its covariance's larger
/// axis).
pub(super) fn initial_velocity(m: &Measurement) -> Option<([f64; 2], f64)> {
    m.velocity
        .map(|v| (v.velocity_mps, major_axis2(v.covariance).sqrt()))
}

/// The larger eigenvalue of a symmetric 2 × 2 covariance.
pub(super) fn major_axis2(c: [[f64; 2]; 2]) -> f64 {
    let (a, b, d) = (c[0][0], c[0][1], c[1][1]);
    0.5 * (a + d) + (0.25 * (a - d).powi(2) + b * b).sqrt()
}

/// The velocity an EHS radar's plot tells (BDS 5,0: ground speed `gs` m/s, true track `trk`
/// rad, track angle rate `rate` rad/s) as a measurement in the plane, or None when
/// `p.ehs` is off or the values are not usable.
///
/// The register's values are older than the plot by [`TrackerParams::ehs_age_s`] on average
/// (the aircraft refreshes it at least every 1.3 s, ICAO Doc 9871, and the radar reads it at
/// a random point of that interval): the track is advanced by rate × that age, and the
/// spread of the age (σ [`TrackerParams::ehs_sigma_age_s`]) adds gs·|rate|·σ across the track.
/// Along the track σ is [`TrackerParams::ehs_sigma_speed_mps`], across it
/// gs·[`TrackerParams::ehs_sigma_track_deg`]; the turn rate has σ
/// [`TrackerParams::ehs_sigma_turn_rate_deg_s`].
pub fn ehs_velocity(
    plane: &crate::geo::SystemPlane,
    at: &crate::geo::PlanePoint,
    height_m: f64,
    gs: f64,
    trk: f64,
    rate: Option<f64>,
    p: &TrackerParams,
) -> Option<VelocityObs> {
    if !(p.ehs && gs.is_finite() && trk.is_finite() && gs >= 0.0) {
        return None;
    }
    let rate = rate.filter(|w| w.is_finite());
    let trk = trk + rate.unwrap_or(0.0) * p.ehs_age_s;
    let v = crate::stream::correct::plane_velocity(plane, at, height_m, gs, trk);
    if !(v[0].is_finite() && v[1].is_finite()) {
        return None;
    }
    let along = p.ehs_sigma_speed_mps.powi(2);
    let across = (gs * p.ehs_sigma_track_deg.to_radians()).powi(2)
        + (gs * rate.unwrap_or(0.0).abs() * p.ehs_sigma_age_s).powi(2);
    // the plane direction of the track
    let a = v[0].atan2(v[1]);
    let (s, c) = a.sin_cos();
    // R = U diag(along, across) Uᵀ, U = [[s, c], [c, −s]] (columns: along, across)
    let cov = [
        [s * s * along + c * c * across, s * c * (along - across)],
        [s * c * (along - across), c * c * along + s * s * across],
    ];
    Some(VelocityObs {
        velocity_mps: v,
        covariance: cov,
        turn_rate: rate.map(|w| (w, p.ehs_sigma_turn_rate_deg_s.to_radians().powi(2))),
    })
}
