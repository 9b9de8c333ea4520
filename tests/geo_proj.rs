//! The system plane against PROJ (`+proj=sterea`, through pyproj in a venv this test makes):
//! forward and inverse within 1 mm for points up to 500 km from the centre.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::{Value, json};
use survfuse::geo::{Geodetic, PlanePoint, SystemPlane};

#[test]
fn system_plane_matches_proj_sterea() {
    let python = common::venv("pyproj");
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/interop/pyproj_sterea.py"
    );
    let mut worst_m = 0.0f64;
    let mut n = 0;
    for (lat0, lon0) in [
        (44.9, 5.3),
        (40.4, -3.7),
        (60.2, 24.9),
        (-33.9, 151.2),
        (0.5, -60.0),
    ] {
        let plane = SystemPlane::new(Geodetic::from_degrees(lat0, lon0, 0.0));
        // a polar grid: 0–500 km, every 30°
        let mut points = Vec::new();
        let mut xy = Vec::new();
        for r_km in [0.0, 1.0, 50.0, 150.0, 300.0, 450.0, 500.0] {
            for k in 0..12 {
                let a = f64::from(k) * 30f64.to_radians();
                let p = PlanePoint {
                    x_m: r_km * 1e3 * a.sin(),
                    y_m: r_km * 1e3 * a.cos(),
                };
                let g = plane.unproject(&p, 0.0);
                points.push([g.lat_deg(), g.lon_deg()]);
                xy.push([p.x_m, p.y_m]);
            }
        }
        let req = json!({"lat_0": lat0, "lon_0": lon0, "points": points, "plane": xy});
        let mut child = Command::new(&python)
            .arg(script)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(req.to_string().as_bytes())
            .unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success());
        let resp: Value = serde_json::from_slice(&out.stdout).unwrap();
        for (i, (g, p)) in points.iter().zip(&xy).enumerate() {
            let f = &resp["forward"][i];
            let (px, py) = (f[0].as_f64().unwrap(), f[1].as_f64().unwrap());
            let ours = plane.project(&Geodetic::from_degrees(g[0], g[1], 0.0));
            let d_fwd = (ours.x_m - px).hypot(ours.y_m - py);
            // inverse: PROJ's lat/lon of our plane point, projected back with ours
            let inv = &resp["inverse"][i];
            let theirs = plane.project(&Geodetic::from_degrees(
                inv[0].as_f64().unwrap(),
                inv[1].as_f64().unwrap(),
                0.0,
            ));
            let d_inv = (theirs.x_m - p[0]).hypot(theirs.y_m - p[1]);
            assert!(
                d_fwd <= 1e-3,
                "centre {lat0},{lon0} point {g:?}: forward differs by {d_fwd} m"
            );
            assert!(
                d_inv <= 1e-3,
                "centre {lat0},{lon0} point {p:?}: inverse differs by {d_inv} m"
            );
            worst_m = worst_m.max(d_fwd).max(d_inv);
            n += 1;
        }
    }
    eprintln!("{n} points: worst difference to PROJ {:.2e} m", worst_m);
}
