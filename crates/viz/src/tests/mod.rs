//! What the logger writes, read back from .rrd files ([`crate::testing`]): per message kind
//! the entity paths, their temporal and static rows, components and values, the tables'
//! text, and the blueprint. These tests go through the public API only, so that they hold
//! whatever the modules behind it look like.

use survfuse_core::geo::{Geodetic, SystemPlane};
use survfuse_ros::msg::{Header, SystemTrack, Time};

use crate::testing::{Recorded, Store, TempRrd, read_rrd};
use crate::{Logger, Sink, VizCounts, VizError, VizOptions};

mod api;
mod blueprint;
mod points;
mod series;
mod text;
mod truth;

/// The recording date of the tests (2026-03-02), Unix days.
const DATE_DAYS: i64 = 20_514;

/// A time of day as Unix seconds on [`DATE_DAYS`] (whole seconds stay exact in an f64).
fn unix_s(time_of_day_s: f64) -> f64 {
    DATE_DAYS as f64 * 86_400.0 + time_of_day_s
}

/// A time of day as the timeline's nanoseconds.
fn ns(time_of_day_s: f64) -> i64 {
    (unix_s(time_of_day_s) * 1e9).round() as i64
}

fn header(time_of_day_s: f64) -> Header {
    Header {
        stamp: Time::from_unix_s(unix_s(time_of_day_s)),
        frame_id: String::new(),
    }
}

/// A system track message stamped `t`: track `number`, with its Mode S address when it
/// has one; the rest as each test sets it.
fn system_track(t: f64, number: u16, address: Option<u32>) -> SystemTrack {
    SystemTrack {
        header: header(t),
        track_number: number,
        target_address: address.unwrap_or(0),
        has_target_address: address.is_some(),
        ..Default::default()
    }
}

/// The plane of the `smoke` scenario.
fn plane() -> SystemPlane {
    SystemPlane::new(Geodetic::from_degrees(44.5, 5.0, 0.0))
}

fn options() -> VizOptions {
    VizOptions {
        plane: plane(),
        date_days: DATE_DAYS,
        trail_s: 120.0,
    }
}

/// Logs with `f` to a fresh .rrd, finishes, and reads the file back.
fn record(
    name: &str,
    f: impl FnOnce(&mut Logger) -> Result<(), VizError>,
) -> (VizCounts, Recorded) {
    let rrd = TempRrd::new(name);
    let mut l = Logger::new(options(), &[Sink::Rrd(rrd.0.clone())]).expect("a logger");
    f(&mut l).expect("logging");
    let counts = l.finish().expect("finish");
    (counts, read_rrd(&rrd.0))
}

/// One line per entity (without the store's `__properties`): path, temporal and static
/// rows, timelines, components.
fn listing(store: &Store) -> String {
    let mut s = String::new();
    for (path, e) in store.entities() {
        if path == "__properties" {
            continue;
        }
        s.push_str(&format!(
            "{path} rows={} static={} [{}] {}\n",
            e.rows,
            e.static_rows,
            e.timelines.iter().cloned().collect::<Vec<_>>().join(","),
            e.components.iter().cloned().collect::<Vec<_>>().join(" ")
        ));
    }
    s
}

/// The lines of [`listing`] whose path starts with `prefix`.
fn listing_under(store: &Store, prefix: &str) -> String {
    listing(store)
        .lines()
        .filter(|l| l.starts_with(prefix))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Plane positions as logged, (x, y) km.
fn positions_2d(store: &Store, entity: &str) -> Vec<(f32, f32)> {
    store
        .values::<re_sdk_types::components::Position2D>(entity, "Points2D:positions")
        .into_iter()
        .map(|p| (p.0.0[0], p.0.0[1]))
        .collect()
}

/// Map positions as logged, (lat, lon) degrees.
fn lat_lons(store: &Store, entity: &str) -> Vec<(f64, f64)> {
    store
        .values::<re_sdk_types::components::LatLon>(entity, "GeoPoints:positions")
        .into_iter()
        .map(|p| (p.0.0[0], p.0.0[1]))
        .collect()
}

/// The scalars of a series entity, in the order logged.
fn scalars(store: &Store, entity: &str) -> Vec<f64> {
    store
        .values::<re_sdk_types::components::Scalar>(entity, "Scalars:scalars")
        .into_iter()
        .map(|s| s.0.0)
        .collect()
}

/// The names given to a series (`SeriesLines:names` or `SeriesPoints:names`).
fn names(store: &Store, entity: &str, component: &str) -> Vec<String> {
    store
        .values::<re_sdk_types::components::Name>(entity, component)
        .into_iter()
        .map(|n| n.0.as_str().to_string())
        .collect()
}

fn colors(store: &Store, entity: &str, component: &str) -> Vec<re_sdk_types::components::Color> {
    store.values(entity, component)
}

/// Asserts each (entity, colour): the entity's style has that one colour in `component`.
fn assert_colors(
    store: &Store,
    component: &str,
    expected: &[(&str, re_sdk_types::components::Color)],
) {
    for (entity, color) in expected {
        assert_eq!(colors(store, entity, component), [*color], "{entity}");
    }
}

/// Asserts each (entity, name): the series `entity` has that one name in `component`.
fn assert_names(store: &Store, component: &str, expected: &[(&str, &str)]) {
    for (entity, name) in expected {
        assert_eq!(names(store, entity, component), [*name], "{entity}");
    }
}

fn assert_close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} is not {b} ± {tol}");
}
