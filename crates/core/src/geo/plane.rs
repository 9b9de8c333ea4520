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
//! Both steps are computed through isometric latitudes, which turn the Gauss step into an
//! affine map: with ψ(φ) = atanh(sin φ) − e·atanh(e sin φ) (that of the ellipsoid) and
//! ψ(χ) = atanh(sin χ) (that of the sphere), the step above is ψ(χ) = C·ψ(φ) + ln K, and
//! sin χ = tanh ψ(χ), cos χ = sech ψ(χ) — one exponential instead of a tangent, two powers
//! and an arc tangent. The inverse reverses the stereographic step in closed form (its
//! sin χ is the asin's argument) and the Gauss step from the conformal latitude's series in
//! e² (Snyder, *Map Projections — A Working Manual*, eq. 3-5, to e⁸: within 1e-10 rad) and
//! one Newton step on ψ(φ), which leaves it at the rounding of f64 — where the fixed-point
//! iteration this replaced took six to eight rounds of a sine, a power and an arc tangent.
//! The projection is on every report's path (ingest, the corrected streams, every point of
//! every reference trajectory). Heights are carried through unchanged: the plane is
//! two-dimensional, a point's height is kept beside it.

use super::{Geodetic, PlanePoint, WGS84_A_M, WGS84_E2};

/// The system stereographic plane, tangent at a reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemPlane {
    /// The system reference point (its height is ignored).
    pub reference: Geodetic,
    e: f64,
    c: f64,
    ln_k: f64,
    sinc0: f64,
    cosc0: f64,
    r2_m: f64,
}

fn srat(esinp: f64, exp: f64) -> f64 {
    ((1.0 - esinp) / (1.0 + esinp)).powf(exp)
}

/// The coefficients of the conformal latitude's inverse series in sin 2χ … sin 8χ
/// (Snyder eq. 3-5).
const INVERSE_CONFORMAL: [f64; 4] = {
    let e2 = WGS84_E2;
    let (e4, e6) = (e2 * e2, e2 * e2 * e2);
    let e8 = e4 * e4;
    [
        e2 / 2.0 + 5.0 * e4 / 24.0 + e6 / 12.0 + 13.0 * e8 / 360.0,
        7.0 * e4 / 48.0 + 29.0 * e6 / 240.0 + 811.0 * e8 / 11520.0,
        7.0 * e6 / 120.0 + 81.0 * e8 / 1120.0,
        4279.0 * e8 / 161280.0,
    ]
};

/// sin and cos of the latitude whose isometric latitude on the sphere is ψ (the
/// Gudermannian: tanh ψ and sech ψ), from one exponential; ψ is held to ±40, where they are
/// ±1 and 1e-17, so that a pole maps to its point.
fn gudermannian_sin_cos(psi: f64) -> (f64, f64) {
    let ex = psi.clamp(-40.0, 40.0).exp();
    let inv = 1.0 / ex;
    ((ex - inv) / (ex + inv), 2.0 / (ex + inv))
}

/// The isometric latitude of the ellipsoid at a latitude of sine `s`.
fn isometric(e: f64, s: f64) -> f64 {
    s.atanh() - e * (e * s).atanh()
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
            ln_k: k.ln(),
            sinc0: chi0.sin(),
            cosc0: chi0.cos(),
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
        // the Gauss step: sin χ = tanh ψ, cos χ = sech ψ
        let (sinc, cosc) =
            gudermannian_sin_cos(self.c * isometric(self.e, p.lat_rad.sin()) + self.ln_k);
        let (sinl, cosl) = (self.c * lam).sin_cos();
        let k = self.r2_m / (1.0 + self.sinc0 * sinc + self.cosc0 * cosc * cosl);
        PlanePoint {
            x_m: k * cosc * sinl,
            y_m: k * (self.cosc0 * sinc - self.sinc0 * cosc * cosl),
        }
    }

    /// The geodetic position of a plane point, at `height_m`.
    pub fn unproject(&self, p: &PlanePoint, height_m: f64) -> Geodetic {
        let rho = (p.x_m * p.x_m + p.y_m * p.y_m).sqrt();
        // sin χ and Λ on the Gauss sphere; the angle c from the centre, tan(c/2) = ρ/2R,
        // by its half-angle formulas
        let (sin_chi, lam_s) = if rho != 0.0 {
            let t = rho / self.r2_m;
            let (sinc, cosc) = (2.0 * t / (1.0 + t * t), (1.0 - t * t) / (1.0 + t * t));
            (
                (cosc * self.sinc0 + p.y_m * sinc * self.cosc0 / rho).clamp(-1.0, 1.0),
                (p.x_m * sinc).atan2(rho * self.cosc0 * cosc - p.y_m * self.sinc0 * sinc),
            )
        } else {
            (self.sinc0, 0.0)
        };
        // the ellipsoid's isometric latitude, and its conformal latitude χ' (sin = tanh ψ)
        let psi = ((sin_chi.atanh() - self.ln_k) / self.c).clamp(-40.0, 40.0);
        let (s1, c1) = gudermannian_sin_cos(psi);
        let (s2, c2) = (2.0 * s1 * c1, c1 * c1 - s1 * s1);
        let (s4, c4) = (2.0 * s2 * c2, c2 * c2 - s2 * s2);
        let s6 = s4 * c2 + c4 * s2;
        let s8 = 2.0 * s4 * c4;
        let [a2, a4, a6, a8] = INVERSE_CONFORMAL;
        let mut phi = s1.atan2(c1) + a2 * s2 + a4 * s4 + a6 * s6 + a8 * s8;
        // one Newton step on ψ(φ) = psi: dψ/dφ = (1 − e²) / (cos φ (1 − e² sin² φ))
        let (sp, cp) = phi.sin_cos();
        if cp > 1e-12 {
            let slope = (1.0 - WGS84_E2) / (cp * (1.0 - WGS84_E2 * sp * sp));
            phi -= (isometric(self.e, sp) - psi) / slope;
        }
        Geodetic {
            lat_rad: phi,
            lon_rad: super::wrap_pi(lam_s / self.c + self.reference.lon_rad),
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

    /// The double projection as the module doc writes it: powers and arc tangents forward,
    /// the Gauss step's fixed-point iteration back.
    struct Textbook {
        r: Geodetic,
        e: f64,
        c: f64,
        k: f64,
        chi0: f64,
        r2: f64,
    }

    impl Textbook {
        fn new(r: Geodetic) -> Self {
            let e = WGS84_E2.sqrt();
            let phi0 = r.lat_rad;
            let rc = (1.0 - WGS84_E2).sqrt() / (1.0 - WGS84_E2 * phi0.sin().powi(2));
            let c = (1.0 + WGS84_E2 * phi0.cos().powi(4) / (1.0 - WGS84_E2)).sqrt();
            let chi0 = (phi0.sin() / c).asin();
            let k = (0.5 * chi0 + FORTPI).tan()
                / ((0.5 * phi0 + FORTPI).tan().powf(c) * srat(e * phi0.sin(), 0.5 * c * e));
            let r2 = 2.0 * rc * WGS84_A_M;
            Textbook {
                r,
                e,
                c,
                k,
                chi0,
                r2,
            }
        }

        fn forward(&self, p: &Geodetic) -> [f64; 2] {
            let Textbook { e, c, k, chi0, .. } = *self;
            let chi = 2.0
                * (k * (0.5 * p.lat_rad + FORTPI).tan().powf(c)
                    * srat(e * p.lat_rad.sin(), 0.5 * c * e))
                .atan()
                - std::f64::consts::FRAC_PI_2;
            let l = c * (p.lon_rad - self.r.lon_rad);
            let kk = self.r2 / (1.0 + chi0.sin() * chi.sin() + chi0.cos() * chi.cos() * l.cos());
            [
                kk * chi.cos() * l.sin(),
                kk * (chi0.cos() * chi.sin() - chi0.sin() * chi.cos() * l.cos()),
            ]
        }

        fn inverse(&self, [x, y]: [f64; 2]) -> [f64; 2] {
            let Textbook { e, c, k, chi0, .. } = *self;
            let rho = x.hypot(y);
            let cc = 2.0 * rho.atan2(self.r2);
            let chi = (cc.cos() * chi0.sin() + y * cc.sin() * chi0.cos() / rho).asin();
            let l = (x * cc.sin()).atan2(rho * chi0.cos() * cc.cos() - y * chi0.sin() * cc.sin());
            let num = ((0.5 * chi + FORTPI).tan() / k).powf(1.0 / c);
            let mut phi = chi;
            for _ in 0..50 {
                phi = 2.0 * (num * srat(e * phi.sin(), -0.5 * e)).atan()
                    - std::f64::consts::FRAC_PI_2;
            }
            [phi, l / c + self.r.lon_rad]
        }
    }

    #[test]
    fn isometric_latitudes_agree_with_the_textbook_double_projection() {
        let mut worst = (0.0f64, 0.0f64);
        for (lat0, lon0) in [(44.3, 5.4), (0.5, -60.0), (-33.95, 151.18), (71.0, 25.0)] {
            let r = Geodetic::from_degrees(lat0, lon0, 0.0);
            let plane = SystemPlane::new(r);
            let textbook = Textbook::new(r);
            for i in -12..=12 {
                for j in -12..=12 {
                    // up to ±9° about the centre, and to the poles' neighbourhood
                    let g = Geodetic::from_degrees(
                        (lat0 + 0.75 * f64::from(i)).clamp(-89.9, 89.9),
                        lon0 + 0.75 * f64::from(j),
                        0.0,
                    );
                    let ours = plane.project(&g);
                    let theirs = textbook.forward(&g);
                    worst.0 = worst
                        .0
                        .max((ours.x_m - theirs[0]).hypot(ours.y_m - theirs[1]));
                    let back = plane.unproject(&ours, 0.0);
                    let exact = textbook.inverse([ours.x_m, ours.y_m]);
                    worst.1 = worst.1.max(
                        (back.lat_rad - exact[0])
                            .abs()
                            .max((back.lon_rad - wrap(exact[1])).abs()),
                    );
                }
            }
        }
        // measured: 4e-9 m on the plane, 7e-16 rad back (the series alone: 1.8e-12 rad)
        // 1 µm on the plane, 1e-14 rad (0.06 µm) back
        assert!(worst.0 < 1e-6 && worst.1 < 1e-14, "{worst:?}");
    }

    fn wrap(a: f64) -> f64 {
        crate::geo::wrap_pi(a)
    }

    #[test]
    fn the_poles_and_the_centre_map_to_points() {
        let plane = SystemPlane::new(Geodetic::from_degrees(44.3, 5.4, 0.0));
        for lat in [90.0, -90.0] {
            let p = plane.project(&Geodetic::from_degrees(lat, 5.4, 0.0));
            assert!(p.x_m.is_finite() && p.y_m.is_finite(), "{lat}: {p:?}");
            let back = plane.unproject(&p, 0.0);
            assert!((back.lat_deg() - lat).abs() < 1e-6, "{lat}: {back:?}");
        }
        let c = plane.unproject(&PlanePoint { x_m: 0.0, y_m: 0.0 }, 0.0);
        assert!((c.lat_deg() - 44.3).abs() < 1e-12 && (c.lon_deg() - 5.4).abs() < 1e-12);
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
