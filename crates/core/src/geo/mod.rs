//! Geodesy: WGS-84 geodetic ⇄ ECEF ⇄ local ENU, the system stereographic plane, and radar
//! geometry (slant range and azimuth of a target, and back, with earth curvature).
//!
//! Every position type is its own type, so a point in the system plane cannot be passed
//! where a WGS-84 position is expected:
//! [`Geodetic`] (WGS-84 latitude, longitude, height above the ellipsoid), [`Ecef`],
//! [`Enu`] (east, north, up from some origin; see [`LocalFrame`]), [`PlanePoint`] (the system
//! stereographic plane, x east, y north) and [`RadarPolar`] (slant range, azimuth and
//! elevation seen from a radar).
//!
//! Hand-written because the formulas are short, must be exactly the ones the estimators
//! differentiate, and must run in the hot path without allocation.
//!
//! ```
//! use survfuse_core::geo::{Geodetic, SystemPlane};
//! let plane = SystemPlane::new(Geodetic::from_degrees(45.0, 5.0, 0.0));
//! let p = Geodetic::from_degrees(45.5, 6.0, 10_000.0);
//! let xy = plane.project(&p);
//! let back = plane.unproject(&xy, p.height_m);
//! assert!((back.lat_rad - p.lat_rad).abs() < 1e-12);
//! ```

mod plane;
mod radar;

pub use plane::SystemPlane;
pub use radar::{RadarSite, flight_level_to_height_m, thesis_ground_range_m};

/// WGS-84 semi-major axis (m) — NIMA TR8350.2.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 flattening — NIMA TR8350.2.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS-84 first eccentricity squared, f(2 − f).
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// A WGS-84 geodetic position.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Geodetic {
    /// Latitude, radians north.
    pub lat_rad: f64,
    /// Longitude, radians east.
    pub lon_rad: f64,
    /// Height above the ellipsoid, metres.
    pub height_m: f64,
}

impl Geodetic {
    /// From degrees and metres.
    pub fn from_degrees(lat_deg: f64, lon_deg: f64, height_m: f64) -> Self {
        Geodetic {
            lat_rad: lat_deg.to_radians(),
            lon_rad: lon_deg.to_radians(),
            height_m,
        }
    }

    /// Latitude in degrees.
    pub fn lat_deg(&self) -> f64 {
        self.lat_rad.to_degrees()
    }

    /// Longitude in degrees.
    pub fn lon_deg(&self) -> f64 {
        self.lon_rad.to_degrees()
    }

    /// Whether every coordinate is finite and the latitude within ±90°.
    pub fn is_valid(&self) -> bool {
        self.lat_rad.is_finite()
            && self.lon_rad.is_finite()
            && self.height_m.is_finite()
            && self.lat_rad.abs() <= std::f64::consts::FRAC_PI_2
    }

    /// Earth-centred, earth-fixed coordinates.
    pub fn to_ecef(&self) -> Ecef {
        let (s, c) = self.lat_rad.sin_cos();
        let n = prime_vertical_radius_m(self.lat_rad);
        let (sl, cl) = self.lon_rad.sin_cos();
        Ecef {
            x_m: (n + self.height_m) * c * cl,
            y_m: (n + self.height_m) * c * sl,
            z_m: (n * (1.0 - WGS84_E2) + self.height_m) * s,
        }
    }
}

/// Earth-centred, earth-fixed Cartesian coordinates (WGS-84).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ecef {
    /// X, metres (towards 0° N 0° E).
    pub x_m: f64,
    /// Y, metres (towards 0° N 90° E).
    pub y_m: f64,
    /// Z, metres (towards the north pole).
    pub z_m: f64,
}

impl Ecef {
    /// Geodetic coordinates, by Bowring's method refined by Newton iterations
    /// (sub-millimetre for any height below 10 000 km).
    pub fn to_geodetic(&self) -> Geodetic {
        let p = self.x_m.hypot(self.y_m);
        let lon = self.y_m.atan2(self.x_m);
        let b = WGS84_A_M * (1.0 - WGS84_F);
        let ep2 = WGS84_E2 / (1.0 - WGS84_E2);
        // Bowring's initial value
        let theta = (self.z_m * WGS84_A_M).atan2(p * b);
        let (st, ct) = theta.sin_cos();
        let mut lat =
            (self.z_m + ep2 * b * st.powi(3)).atan2(p - WGS84_E2 * WGS84_A_M * ct.powi(3));
        let mut h = 0.0;
        for _ in 0..3 {
            let (s, c) = lat.sin_cos();
            let n = prime_vertical_radius_m(lat);
            h = if c.abs() > 1e-9 {
                p / c - n
            } else {
                self.z_m.abs() - n * (1.0 - WGS84_E2)
            };
            lat = self.z_m.atan2(p * (1.0 - WGS84_E2 * n / (n + h)));
            let _ = s;
        }
        Geodetic {
            lat_rad: lat,
            lon_rad: lon,
            height_m: h,
        }
    }

    /// Difference `self − other`.
    pub fn sub(&self, other: &Ecef) -> [f64; 3] {
        [
            self.x_m - other.x_m,
            self.y_m - other.y_m,
            self.z_m - other.z_m,
        ]
    }
}

/// East, north, up coordinates relative to the origin of a [`LocalFrame`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Enu {
    /// East, metres.
    pub e_m: f64,
    /// North, metres.
    pub n_m: f64,
    /// Up, metres.
    pub u_m: f64,
}

/// A local tangent (ENU) frame at a geodetic origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    /// The origin.
    pub origin: Geodetic,
    origin_ecef: Ecef,
    // rows of the ECEF → ENU rotation
    east: [f64; 3],
    north: [f64; 3],
    up: [f64; 3],
}

impl LocalFrame {
    /// The ENU frame at `origin`.
    pub fn new(origin: Geodetic) -> Self {
        let (sp, cp) = origin.lat_rad.sin_cos();
        let (sl, cl) = origin.lon_rad.sin_cos();
        LocalFrame {
            origin,
            origin_ecef: origin.to_ecef(),
            east: [-sl, cl, 0.0],
            north: [-sp * cl, -sp * sl, cp],
            up: [cp * cl, cp * sl, sp],
        }
    }

    /// ECEF → ENU.
    pub fn to_enu(&self, p: &Ecef) -> Enu {
        let d = p.sub(&self.origin_ecef);
        let dot = |r: &[f64; 3]| r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
        Enu {
            e_m: dot(&self.east),
            n_m: dot(&self.north),
            u_m: dot(&self.up),
        }
    }

    /// ENU → ECEF.
    pub fn to_ecef(&self, p: &Enu) -> Ecef {
        let o = &self.origin_ecef;
        let f = |i: usize| self.east[i] * p.e_m + self.north[i] * p.n_m + self.up[i] * p.u_m;
        Ecef {
            x_m: o.x_m + f(0),
            y_m: o.y_m + f(1),
            z_m: o.z_m + f(2),
        }
    }
}

/// A point in the system stereographic plane (x east, y north, metres).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct PlanePoint {
    /// Easting, metres.
    pub x_m: f64,
    /// Northing, metres.
    pub y_m: f64,
}

/// A target as seen from a radar.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RadarPolar {
    /// Slant range, metres.
    pub range_m: f64,
    /// Azimuth from the radar's local north, clockwise, radians in `[0, 2π)`.
    pub azimuth_rad: f64,
    /// Elevation above the radar's local horizontal plane, radians.
    pub elevation_rad: f64,
}

/// Meridian radius of curvature M(φ) = a(1 − e²)/(1 − e² sin²φ)^{3/2}.
pub fn meridian_radius_m(lat_rad: f64) -> f64 {
    let s = lat_rad.sin();
    WGS84_A_M * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * s * s).powf(1.5)
}

/// Prime-vertical radius of curvature N(φ) = a/(1 − e² sin²φ)^{1/2}.
pub fn prime_vertical_radius_m(lat_rad: f64) -> f64 {
    let s = lat_rad.sin();
    WGS84_A_M / (1.0 - WGS84_E2 * s * s).sqrt()
}

/// Wraps an angle to `[0, 2π)`.
pub fn wrap_two_pi(a: f64) -> f64 {
    let r = a.rem_euclid(std::f64::consts::TAU);
    if r >= std::f64::consts::TAU { 0.0 } else { r }
}

/// Wraps an angle to `(−π, π]`.
pub fn wrap_pi(a: f64) -> f64 {
    let r = wrap_two_pi(a + std::f64::consts::PI) - std::f64::consts::PI;
    if r <= -std::f64::consts::PI {
        r + std::f64::consts::TAU
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecef_round_trip() {
        for (lat, lon, h) in [
            (0.0, 0.0, 0.0),
            (45.0, 5.0, 11_000.0),
            (-33.9, 151.2, -50.0),
            (89.9, -120.0, 300.0),
            (90.0, 0.0, 10.0),
        ] {
            let g = Geodetic::from_degrees(lat, lon, h);
            let back = g.to_ecef().to_geodetic();
            assert!((back.lat_rad - g.lat_rad).abs() < 1e-11, "{lat}");
            if lat < 90.0 {
                assert!((back.lon_rad - g.lon_rad).abs() < 1e-11);
            }
            assert!(
                (back.height_m - h).abs() < 1e-4,
                "{lat} {} {h}",
                back.height_m
            );
        }
        // known value: equator, prime meridian, height 0 → (a, 0, 0)
        let e = Geodetic::from_degrees(0.0, 0.0, 0.0).to_ecef();
        assert!((e.x_m - WGS84_A_M).abs() < 1e-6 && e.y_m.abs() < 1e-6 && e.z_m.abs() < 1e-6);
    }

    #[test]
    fn enu_round_trip_and_axes() {
        let f = LocalFrame::new(Geodetic::from_degrees(44.0, 4.0, 100.0));
        let north = Geodetic::from_degrees(44.001, 4.0, 100.0).to_ecef();
        let enu = f.to_enu(&north);
        assert!(enu.n_m > 110.0 && enu.n_m < 112.0 && enu.e_m.abs() < 1e-6);
        let p = Enu {
            e_m: 1234.5,
            n_m: -987.0,
            u_m: 42.0,
        };
        let back = f.to_enu(&f.to_ecef(&p));
        assert!(
            (back.e_m - p.e_m).abs() < 1e-8
                && (back.n_m - p.n_m).abs() < 1e-8
                && (back.u_m - p.u_m).abs() < 1e-8
        );
    }

    #[test]
    fn radii_of_curvature() {
        // at the equator M = a(1 − e²), N = a; at the pole both a/sqrt(1 − e²)
        assert!((meridian_radius_m(0.0) - WGS84_A_M * (1.0 - WGS84_E2)).abs() < 1e-6);
        assert!((prime_vertical_radius_m(0.0) - WGS84_A_M).abs() < 1e-6);
        let pole = WGS84_A_M / (1.0 - WGS84_E2).sqrt();
        assert!((meridian_radius_m(std::f64::consts::FRAC_PI_2) - pole).abs() < 1e-6);
    }

    #[test]
    fn angle_wrapping() {
        assert!((wrap_two_pi(-0.1) - (std::f64::consts::TAU - 0.1)).abs() < 1e-12);
        assert!((wrap_pi(3.5) - (3.5 - std::f64::consts::TAU)).abs() < 1e-12);
        assert_eq!(wrap_pi(std::f64::consts::PI), std::f64::consts::PI);
    }
}
