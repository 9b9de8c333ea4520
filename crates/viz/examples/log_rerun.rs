//! Logs data of one's own to Rerun in survfuse's entity layout, with the survfuse-viz
//! crate's [`survfuse_viz::Logger`]: the same map, system plane, UL plots and aircraft table
//! (and the same default blueprint) as `survfuse viz` gives the node set's topics.
//!
//! The data here is made up: one aircraft flying a 20 km circle around the system reference
//! point for ten minutes, an ADS-B report a second, and its UL estimate once a minute,
//! converging on 250 ms. Each is a survfuse message (`AdsbReport`, `LatencyEstimate`),
//! the type a node would have received; the logger places it at
//! `world/aircraft/{address}/adsb`, `plane/aircraft/{address}/adsb`, `latency/{address}`.
//!
//! ```sh
//! cargo run --release -p survfuse-viz --example log_rerun -- out/mine.rrd
//! rerun out/mine.rrd
//! ```
//!
//! `--connect` instead streams to a viewer already running on this machine
//! (`rerun+http://127.0.0.1:9876/proxy`); no other address is used.

use std::path::PathBuf;

use anyhow::Context;
use survfuse_core::geo::{Geodetic, PlanePoint, SystemPlane};
use survfuse_ros::msg::{AdsbReport, Header, LatencyEstimate, Time};
use survfuse_viz::{DEFAULT_VIEWER, Logger, Sink, VizOptions};

const ADDRESS: u32 = 0x3C65A1;
const DATE_DAYS: i64 = 20_514; // 2026-03-02
const START_S: f64 = 36_000.0; // 10:00 UTC

fn header(time_s: f64) -> Header {
    Header {
        stamp: Time::from_unix_s(DATE_DAYS as f64 * 86_400.0 + time_s),
        frame_id: String::new(),
    }
}

fn main() -> anyhow::Result<()> {
    let arg = std::env::args_os()
        .nth(1)
        .context("usage: log_rerun OUT.rrd | --connect")?;
    let sink = if arg == "--connect" {
        // DEFAULT_VIEWER is 127.0.0.1: a viewer on this machine, nothing else
        Sink::Connect(DEFAULT_VIEWER.to_string())
    } else {
        Sink::Rrd(PathBuf::from(arg))
    };
    let plane = SystemPlane::new(Geodetic::from_degrees(44.5, 5.0, 0.0));
    let options = VizOptions {
        plane,
        date_days: DATE_DAYS,
        trail_s: 300.0,
    };
    let mut logger = Logger::new(options, std::slice::from_ref(&sink))?;

    let (radius_m, speed_mps) = (20_000.0, 200.0);
    for k in 0..600u64 {
        let t = START_S + k as f64;
        let angle = speed_mps * k as f64 / radius_m; // counter-clockwise from east
        let p = PlanePoint {
            x_m: radius_m * angle.cos(),
            y_m: radius_m * angle.sin(),
        };
        let g = plane.unproject(&p, 10_000.0);
        logger.adsb(&AdsbReport {
            header: header(t),
            sequence: k,
            topic_sequence: k,
            sac: 20,
            sic: 5,
            target_address: ADDRESS,
            has_target_address: true,
            callsign: "EXAMPLE1".into(),
            time_s: t,
            x_m: p.x_m,
            y_m: p.y_m,
            height_m: 10_000.0,
            latitude_deg: g.lat_rad.to_degrees(),
            longitude_deg: g.lon_rad.to_degrees(),
            ground_speed_mps: speed_mps,
            // heading: the tangent of a counter-clockwise circle, clockwise from north
            track_rad: (-angle).rem_euclid(std::f64::consts::TAU),
            has_ground_vector: true,
            ..Default::default()
        })?;
        if k % 60 == 59 {
            let minutes = (k + 1) as f64 / 60.0;
            logger.latency(&LatencyEstimate {
                header: header(t),
                target: format!("{ADDRESS:06X}"),
                target_address: ADDRESS,
                has_target_address: true,
                callsign: "EXAMPLE1".into(),
                latency_s: 0.25 + 0.1 / minutes,
                sigma_s: 0.05 / minutes.sqrt(),
                pieces: minutes as u32,
                coverage_s: k as f64 + 1.0,
                r#final: k == 599,
            })?;
        }
    }
    let counts = logger.finish()?;
    println!(
        "logged {} ADS-B reports and {} UL estimates of {ADDRESS:06X} to {sink:?}",
        counts.adsb, counts.latency
    );
    Ok(())
}
