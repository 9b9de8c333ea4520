//! Radar geometry: what a radar at a known site measures of a target (slant range,
//! azimuth, elevation) and where a target is, given its slant range, azimuth and height.
//!
//! Both directions are exact on the WGS-84 ellipsoid (no flat-earth or spherical-earth
//! shortcut): [`RadarSite::observe`] is a difference of ECEF vectors in the radar's ENU
//! frame; [`RadarSite::locate`] solves for the elevation that puts the target at the given
//! height, starting from the spherical-earth solution and refining by Newton steps.
//!
//! The thesis' slant-to-ground projection, R_proj = √(R_incl² − h²) (its eq. 3.6, a flat-earth
//! form in which h is the flight height), is kept as [`thesis_ground_range_m`] for
//! comparison.
//!
//! Mode C: I048/090 carries a pressure altitude. survfuse takes it as height above the
//! WGS-84 ellipsoid plus a configurable offset ([`flight_level_to_height_m`], offset 0 by
//! default): the simulator generates heights that way, so this assumption adds no error in
//! simulation; on real data the difference (QNH, temperature, geoid; up to a few hundred
//! metres) enters the ground range as Δh·h/R_ground, a few metres at 300 km.

use super::{
    Ecef, Enu, Geodetic, LocalFrame, RadarPolar, meridian_radius_m, prime_vertical_radius_m,
    wrap_two_pi,
};

/// Height of a target from its Mode C pressure altitude: `pressure_altitude_m + offset_m`
/// (see the module documentation for the assumption).
pub fn flight_level_to_height_m(pressure_altitude_m: f64, offset_m: f64) -> f64 {
    pressure_altitude_m + offset_m
}

/// The thesis' projection of a slant range to the plane, √(ρ² − h²) (eq. 3.6), with `h` the
/// target height above the radar. Flat earth; `None` if h ≥ ρ.
pub fn thesis_ground_range_m(slant_range_m: f64, height_m: f64) -> Option<f64> {
    let g = slant_range_m * slant_range_m - height_m * height_m;
    (g >= 0.0).then(|| g.sqrt())
}

/// A radar (or any sensor) at a fixed site.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarSite {
    /// The antenna position (height above the ellipsoid).
    pub position: Geodetic,
    frame: LocalFrame,
    ecef: Ecef,
    /// Gaussian mean radius of curvature at the site, √(M·N).
    mean_radius_m: f64,
}

impl RadarSite {
    /// A site at `position`.
    pub fn new(position: Geodetic) -> Self {
        RadarSite {
            position,
            frame: LocalFrame::new(position),
            ecef: position.to_ecef(),
            mean_radius_m: (meridian_radius_m(position.lat_rad)
                * prime_vertical_radius_m(position.lat_rad))
            .sqrt(),
        }
    }

    /// The site's local ENU frame.
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }

    /// True slant range, azimuth and elevation of `target`.
    pub fn observe(&self, target: &Geodetic) -> RadarPolar {
        self.observe_ecef(&target.to_ecef())
    }

    /// As [`RadarSite::observe`], for an ECEF target.
    pub fn observe_ecef(&self, target: &Ecef) -> RadarPolar {
        let enu = self.frame.to_enu(target);
        let range = (enu.e_m * enu.e_m + enu.n_m * enu.n_m + enu.u_m * enu.u_m).sqrt();
        RadarPolar {
            range_m: range,
            azimuth_rad: wrap_two_pi(enu.e_m.atan2(enu.n_m)),
            elevation_rad: if range > 0.0 {
                (enu.u_m / range).clamp(-1.0, 1.0).asin()
            } else {
                0.0
            },
        }
    }

    /// The point at slant range, azimuth and elevation from the antenna, geodetic.
    pub fn point(&self, range_m: f64, azimuth_rad: f64, elevation_rad: f64) -> Geodetic {
        self.point_at(range_m, azimuth_rad, elevation_rad)
            .to_geodetic()
    }

    fn point_at(&self, range_m: f64, azimuth_rad: f64, elevation_rad: f64) -> Ecef {
        let (se, ce) = elevation_rad.sin_cos();
        let (sa, ca) = azimuth_rad.sin_cos();
        self.frame.to_ecef(&Enu {
            e_m: range_m * ce * sa,
            n_m: range_m * ce * ca,
            u_m: range_m * se,
        })
    }

    /// The position of a target at slant range `range_m` and azimuth `azimuth_rad` whose
    /// height above the ellipsoid is `height_m`. `None` if no such point exists (the range
    /// is shorter than the height difference, or input is not finite).
    pub fn locate(&self, range_m: f64, azimuth_rad: f64, height_m: f64) -> Option<Geodetic> {
        self.locate_elevation(range_m, azimuth_rad, height_m)
            .map(|(g, _)| g)
    }

    /// As [`RadarSite::locate`], with the elevation found.
    pub fn locate_elevation(
        &self,
        range_m: f64,
        azimuth_rad: f64,
        height_m: f64,
    ) -> Option<(Geodetic, f64)> {
        if !(range_m.is_finite() && azimuth_rad.is_finite() && height_m.is_finite())
            || range_m <= 0.0
        {
            return None;
        }
        // spherical-earth initial elevation (law of cosines)
        let r = self.mean_radius_m;
        let (rs, rt) = (r + self.position.height_m, r + height_m);
        let sin_el = (rt * rt - rs * rs - range_m * range_m) / (2.0 * rs * range_m);
        if !(-1.0..=1.0).contains(&sin_el) {
            return None;
        }
        let mut el = sin_el.asin();
        let mut g = self.point_at(range_m, azimuth_rad, el).to_geodetic();
        for _ in 0..4 {
            let dh = g.height_m - height_m;
            if dh.abs() < 1e-4 {
                break;
            }
            // d(height)/d(elevation) ≈ ρ·cos(angle between the ray and the local vertical
            // at the target), close to ρ·cos(el + central angle)
            let central = (range_m * el.cos() / rt).clamp(-1.0, 1.0).asin();
            let slope = range_m * (el + central).cos();
            if slope.abs() < 1e-6 {
                break;
            }
            el -= dh / slope;
            g = self.point_at(range_m, azimuth_rad, el).to_geodetic();
        }
        (g.is_valid() && (g.height_m - height_m).abs() < 0.01).then_some((g, el))
    }

    /// Ground range (arc on the sphere osculating the ellipsoid at the site in the direction
    /// `azimuth_rad`, Euler's radius MN/(N cos²α + M sin²α)) of a target at slant range
    /// `range_m` and height `height_m`.
    pub fn ground_range_m(&self, range_m: f64, azimuth_rad: f64, height_m: f64) -> Option<f64> {
        let (m, n) = (
            meridian_radius_m(self.position.lat_rad),
            prime_vertical_radius_m(self.position.lat_rad),
        );
        let (sa, ca) = azimuth_rad.sin_cos();
        let r = m * n / (n * ca * ca + m * sa * sa);
        let (rs, rt) = (r + self.position.height_m, r + height_m);
        let cos_c = (rs * rs + rt * rt - range_m * range_m) / (2.0 * rs * rt);
        (-1.0..=1.0).contains(&cos_c).then(|| r * cos_c.acos())
    }

    /// Whether a target at `target` is above the radio horizon (4/3-earth model) and within
    /// `max_range_m`.
    pub fn can_see(&self, target: &Geodetic, max_range_m: f64) -> bool {
        let obs = self.observe(target);
        if obs.range_m > max_range_m {
            return false;
        }
        let k = 4.0 / 3.0 * self.mean_radius_m;
        let horizon = (2.0 * k * self.position.height_m.max(0.0)).sqrt()
            + (2.0 * k * target.height_m.max(0.0)).sqrt();
        obs.range_m <= horizon
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observe_then_locate_recovers_the_target() {
        let site = RadarSite::new(Geodetic::from_degrees(44.0, 4.0, 60.0));
        for (lat, lon, h) in [
            (44.5, 4.0, 10_000.0),
            (43.0, 6.5, 11_500.0),
            (46.9, 1.0, 12_000.0),
            (44.01, 4.01, 3_000.0),
        ] {
            let t = Geodetic::from_degrees(lat, lon, h);
            let obs = site.observe(&t);
            let back = site.locate(obs.range_m, obs.azimuth_rad, h).unwrap();
            let d = site.frame().to_enu(&back.to_ecef());
            let e = site.frame().to_enu(&t.to_ecef());
            let err = ((d.e_m - e.e_m).powi(2) + (d.n_m - e.n_m).powi(2) + (d.u_m - e.u_m).powi(2))
                .sqrt();
            assert!(
                err < 1e-3,
                "{lat} {lon}: {err} m at {} km",
                obs.range_m / 1e3
            );
        }
    }

    #[test]
    fn impossible_geometry_is_none() {
        let site = RadarSite::new(Geodetic::from_degrees(44.0, 4.0, 60.0));
        assert!(site.locate(1_000.0, 0.0, 10_000.0).is_none());
        assert!(site.locate(f64::NAN, 0.0, 10_000.0).is_none());
        assert!(thesis_ground_range_m(100.0, 200.0).is_none());
        assert_eq!(thesis_ground_range_m(5.0, 3.0), Some(4.0));
    }

    #[test]
    fn curvature_matters_at_long_range() {
        // at 300 km and 10 km height, the flat-earth form is off by kilometres of height
        // budget but only metres in ground range; the curved one is consistent with locate
        let site = RadarSite::new(Geodetic::from_degrees(44.0, 4.0, 0.0));
        let t = Geodetic::from_degrees(46.7, 4.0, 10_000.0);
        let obs = site.observe(&t);
        let g = site
            .ground_range_m(obs.range_m, obs.azimuth_rad, 10_000.0)
            .unwrap();
        let mid = 0.5 * (t.lat_rad + site.position.lat_rad);
        let arc = (t.lat_rad - site.position.lat_rad) * meridian_radius_m(mid);
        assert!((g - arc).abs() < 200.0, "{g} vs {arc}");
        let flat = thesis_ground_range_m(obs.range_m, 10_000.0).unwrap();
        assert!((flat - g).abs() > 50.0);
    }
}
