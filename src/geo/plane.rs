//! The system plane: a conformal stereographic projection tangent at the system reference
//! point, exactly PROJ's `+proj=sterea +lat_0=φ0 +lon_0=λ0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84`
//! (the "oblique stereographic" of EPSG method 9809).
//!
//! Formula (double projection): the ellipsoid is first mapped conformally onto the Gauss
//! sphere of radius R = a·√(1 − e²)/(1 − e² sin²φ0), with
//!
//! - C = √(1 + e² cos⁴φ0/(1 − e²)), χ0 = asin(sin φ0 / C),
//! - K = tan(χ0/2 + π/4) / (tan(φ0/2 + π/4)^C · ((1 − e sin φ0)/(1 + e sin φ0))^{Ce/2}),
//! - χ = 2·atan(K · tan(φ/2 + π/4)^C · ((1 − e sin φ)/(1 + e sin φ))^{Ce/2}) − π/2,
//!   Λ = C·(λ − λ0);
//!
//! then projected stereographically from the antipode of (χ0, 0):
//!
//! - k = 2R / (1 + sin χ0 sin χ + cos χ0 cos χ cos Λ),
//! - x = k cos χ sin Λ, y = k (cos χ0 sin χ − sin χ0 cos χ cos Λ).
//!
//! The inverse reverses the stereographic step in closed form and the Gauss step by
//! fixed-point iteration (to 1e-14 rad). Heights are carried through unchanged: the plane
//! is two-dimensional, a point's height is kept beside it.

use super::{Geodetic, PlanePoint, WGS84_A_M, WGS84_E2};

/// The system stereographic plane, tangent at a reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemPlane {
    /// The system reference point (its height is ignored).
    pub reference: Geodetic,
    e: f64,
    c: f64,
    k: f64,
    ratexp: f64,
    sinc0: f64,
    cosc0: f64,
    chi0: f64,
    r2_m: f64,
}

fn srat(esinp: f64, exp: f64) -> f64 {
    ((1.0 - esinp) / (1.0 + esinp)).powf(exp)
}

thread_local! {
    /// The last plane named on this thread (its reference point's bits) and its name.
    static LAST_NAMED: std::cell::RefCell<Option<((u64, u64), String)>> =
        const { std::cell::RefCell::new(None) };
    /// The last frame_id read on this thread and the plane it names.
    static LAST_READ: std::cell::RefCell<Option<(String, Option<SystemPlane>)>> =
        const { std::cell::RefCell::new(None) };
}

const FORTPI: f64 = std::f64::consts::FRAC_PI_4;
const HALFPI: f64 = std::f64::consts::FRAC_PI_2;

impl SystemPlane {
    /// The plane tangent at `reference`.
    pub fn new(reference: Geodetic) -> Self {
        let e = WGS84_E2.sqrt();
        let phi0 = reference.lat_rad;
        let (sphi, cphi) = phi0.sin_cos();
        let cphi2 = cphi * cphi;
        let rc = (1.0 - WGS84_E2).sqrt() / (1.0 - WGS84_E2 * sphi * sphi);
        let c = (1.0 + WGS84_E2 * cphi2 * cphi2 / (1.0 - WGS84_E2)).sqrt();
        let chi0 = (sphi / c).asin();
        let ratexp = 0.5 * c * e;
        let k = (0.5 * chi0 + FORTPI).tan()
            / ((0.5 * phi0 + FORTPI).tan().powf(c) * srat(e * sphi, ratexp));
        SystemPlane {
            reference,
            e,
            c,
            k,
            ratexp,
            sinc0: chi0.sin(),
            cosc0: chi0.cos(),
            chi0,
            r2_m: 2.0 * rc * WGS84_A_M,
        }
    }

    /// The plane's name in message headers: `sterea:LAT,LON`, its reference point in degrees
    /// (9 decimals, a tenth of a millimetre).
    ///
    /// Every message of a feed names the same plane, so the last name made on a thread is
    /// kept and handed out again: formatting two numbers to nine decimals for each report
    /// was a tenth of the association node's time.
    pub fn frame_id(&self) -> String {
        let key = (
            self.reference.lat_rad.to_bits(),
            self.reference.lon_rad.to_bits(),
        );
        LAST_NAMED.with_borrow_mut(|last| {
            if let Some((k, name)) = last.as_ref()
                && *k == key
            {
                return name.clone();
            }
            let name = format!(
                "sterea:{:.9},{:.9}",
                self.reference.lat_deg(),
                self.reference.lon_deg()
            );
            *last = Some((key, name.clone()));
            name
        })
    }

    /// The plane a header's frame_id names ([`SystemPlane::frame_id`]), if it names one.
    ///
    /// The last name read on a thread and its plane are kept: parsing the name and setting
    /// up the projection for every message cost the nodes more than the rest of a report's
    /// handling.
    pub fn from_frame_id(s: &str) -> Option<Self> {
        LAST_READ.with_borrow_mut(|last| {
            if let Some((name, plane)) = last.as_ref()
                && name == s
            {
                return *plane;
            }
            let plane = Self::parse_frame_id(s);
            match last {
                Some((name, p)) => {
                    name.clear();
                    name.push_str(s);
                    *p = plane;
                }
                None => *last = Some((s.to_string(), plane)),
            }
            plane
        })
    }

    fn parse_frame_id(s: &str) -> Option<Self> {
        let (lat, lon) = s.strip_prefix("sterea:")?.split_once(',')?;
        let (lat, lon): (f64, f64) = (lat.trim().parse().ok()?, lon.trim().parse().ok()?);
        (lat.abs() <= 89.0 && lon.abs() <= 180.0)
            .then(|| SystemPlane::new(Geodetic::from_degrees(lat, lon, 0.0)))
    }

    /// Whether two planes are the same (their reference points agree to 1e-9°).
    pub fn same_as(&self, o: &SystemPlane) -> bool {
        (self.reference.lat_deg() - o.reference.lat_deg()).abs() < 1e-9
            && (self.reference.lon_deg() - o.reference.lon_deg()).abs() < 1e-9
    }

    /// Projects a geodetic position (its height is dropped).
    pub fn project(&self, p: &Geodetic) -> PlanePoint {
        let lam = super::wrap_pi(p.lon_rad - self.reference.lon_rad);
        let chi = 2.0
            * (self.k
                * (0.5 * p.lat_rad + FORTPI).tan().powf(self.c)
                * srat(self.e * p.lat_rad.sin(), self.ratexp))
            .atan()
            - HALFPI;
        let lam_s = self.c * lam;
        let (sinc, cosc) = chi.sin_cos();
        let (sinl, cosl) = lam_s.sin_cos();
        let k = self.r2_m / (1.0 + self.sinc0 * sinc + self.cosc0 * cosc * cosl);
        PlanePoint {
            x_m: k * cosc * sinl,
            y_m: k * (self.cosc0 * sinc - self.sinc0 * cosc * cosl),
        }
    }

    /// The geodetic position of a plane point, at `height_m`.
    pub fn unproject(&self, p: &PlanePoint, height_m: f64) -> Geodetic {
        let rho = p.x_m.hypot(p.y_m);
        let (phi_s, lam_s) = if rho != 0.0 {
            let c = 2.0 * rho.atan2(self.r2_m);
            let (sinc, cosc) = c.sin_cos();
            (
                (cosc * self.sinc0 + p.y_m * sinc * self.cosc0 / rho)
                    .clamp(-1.0, 1.0)
                    .asin(),
                (p.x_m * sinc).atan2(rho * self.cosc0 * cosc - p.y_m * self.sinc0 * sinc),
            )
        } else {
            (self.chi0, 0.0)
        };
        // inverse Gauss
        let lam = lam_s / self.c;
        let num = ((0.5 * phi_s + FORTPI).tan() / self.k).powf(1.0 / self.c);
        let mut phi = phi_s;
        for _ in 0..20 {
            let next = 2.0 * (num * srat(self.e * phi.sin(), -0.5 * self.e)).atan() - HALFPI;
            let done = (next - phi).abs() < 1e-14;
            phi = next;
            if done {
                break;
            }
        }
        Geodetic {
            lat_rad: phi,
            lon_rad: super::wrap_pi(lam + self.reference.lon_rad),
            height_m,
        }
    }

    /// The point scale factor at a plane point (1 at the reference, 1 + d²/4R² roughly).
    pub fn scale_factor(&self, p: &PlanePoint) -> f64 {
        let h = 1.0;
        let g = self.unproject(p, 0.0);
        let dn = h / super::meridian_radius_m(g.lat_rad);
        let north = self.project(&Geodetic {
            lat_rad: g.lat_rad + dn,
            ..g
        });
        (north.x_m - p.x_m).hypot(north.y_m - p.y_m) / h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_maps_to_origin_and_back() {
        let r = Geodetic::from_degrees(44.3, 5.4, 0.0);
        let plane = SystemPlane::new(r);
        let o = plane.project(&r);
        assert!(o.x_m.abs() < 1e-6 && o.y_m.abs() < 1e-6, "{o:?}");
        for (dlat, dlon) in [(0.0, 0.0), (3.0, 0.0), (-4.0, 5.0), (1.0, -6.0), (4.4, 4.4)] {
            let g = Geodetic::from_degrees(44.3 + dlat, 5.4 + dlon, 0.0);
            let back = plane.unproject(&plane.project(&g), 0.0);
            assert!((back.lat_rad - g.lat_rad).abs() < 1e-12, "{dlat} {dlon}");
            assert!((back.lon_rad - g.lon_rad).abs() < 1e-12);
        }
    }

    #[test]
    fn conformal_scale_grows_with_distance() {
        let plane = SystemPlane::new(Geodetic::from_degrees(44.0, 5.0, 0.0));
        let k0 = plane.scale_factor(&PlanePoint { x_m: 0.0, y_m: 0.0 });
        let k200 = plane.scale_factor(&PlanePoint {
            x_m: 200_000.0,
            y_m: 0.0,
        });
        assert!((k0 - 1.0).abs() < 1e-7, "{k0}");
        // k ≈ 1 + d²/(4R²): 200 km → ≈ 2.46e-4
        assert!((k200 - 1.0 - 2.46e-4).abs() < 1e-5, "{k200}");
    }

    #[test]
    fn frame_ids_name_and_read_each_plane_whatever_came_before() {
        let a = SystemPlane::new(Geodetic::from_degrees(44.3, 5.4, 0.0));
        let b = SystemPlane::new(Geodetic::from_degrees(-33.95, 151.18, 0.0));
        // alternating, so a kept name or plane of the other one would be handed out
        for _ in 0..3 {
            for (p, name) in [
                (a, "sterea:44.300000000,5.400000000"),
                (b, "sterea:-33.950000000,151.180000000"),
            ] {
                assert_eq!(p.frame_id(), name);
                let q = SystemPlane::from_frame_id(name).expect("a plane");
                assert!(q.same_as(&p));
                assert_eq!(q, p);
            }
            assert_eq!(SystemPlane::from_frame_id("map"), None);
            assert_eq!(SystemPlane::from_frame_id("sterea:95,0"), None);
        }
    }
}
