//! Point layers: radar plots, ADS-B reports, system tracks and reference points on the map
//! (`world/…`) and on the system plane (`plane/…`, km, y negated), and the sensors.

use re_sdk_types::components::{Color, Radius};
use survfuse_core::geo::PlanePoint;
use survfuse_core::sensors::{SensorInfo, SensorKind, Sensors};
use survfuse_ros::msg::{AdsbReport, RadarPlot, ReferencePoint, ReferenceTrajectory, SystemTrack};

use super::*;

fn plot(sac: u8, sic: u8, t: f64, x_m: f64, y_m: f64) -> RadarPlot {
    RadarPlot {
        header: header(t),
        sac,
        sic,
        x_m,
        y_m,
        ..Default::default()
    }
}

#[test]
fn plots_are_points_on_the_map_and_the_plane_one_layer_per_radar() {
    let (c, r) = record("plots", |l| {
        l.plot(&plot(20, 2, 28_800.0, -5e3, 1e3))?;
        l.plot(&plot(20, 1, 28_801.0, 1e4, 2e4))?;
        l.plot(&plot(20, 1, 28_802.0, 1.1e4, 2.1e4))?;
        l.plot(&plot(20, 1, 28_803.0, 1.2e4, 2.2e4))?;
        l.plot(&plot(20, 2, 28_804.0, -6e3, 2e3))?;
        // not placeable: skipped and counted
        l.plot(&plot(20, 1, 28_805.0, f64::NAN, 0.0))
    });
    assert_eq!(
        listing(&r.recording),
        "plane/radar/20_1/plots rows=3 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        plane/radar/20_2/plots rows=2 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        world/radar/20_1/plots rows=3 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/radar/20_2/plots rows=2 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n"
    );
    assert_eq!(c.plots, 5);
    assert_eq!(c.skipped, 1);
    let rec = &r.recording;
    assert_eq!(
        positions_2d(rec, "plane/radar/20_1/plots"),
        [(10.0, -20.0), (11.0, -21.0), (12.0, -22.0)]
    );
    assert_eq!(
        positions_2d(rec, "plane/radar/20_2/plots"),
        [(-5.0, -1.0), (-6.0, -2.0)]
    );
    // the map points are the plane points unprojected
    let geo = lat_lons(rec, "world/radar/20_1/plots");
    assert_eq!(geo.len(), 3);
    let p = plane().project(&Geodetic::from_degrees(geo[0].0, geo[0].1, 0.0));
    assert_close(p.x_m, 1e4, 1e-3);
    assert_close(p.y_m, 2e4, 1e-3);
    assert_eq!(
        rec.times("world/radar/20_1/plots", "time"),
        [ns(28_801.0), ns(28_802.0), ns(28_803.0)]
    );
    assert_eq!(
        rec.times("plane/radar/20_2/plots", "time"),
        [ns(28_800.0), ns(28_804.0)]
    );
    // a colour per radar in the order they were first seen; the style is static
    assert_eq!(
        colors(rec, "world/radar/20_2/plots", "GeoPoints:colors"),
        [Color::from_rgb(255, 150, 20)]
    );
    assert_eq!(
        colors(rec, "plane/radar/20_1/plots", "Points2D:colors"),
        [Color::from_rgb(40, 170, 70)]
    );
    assert_eq!(
        rec.values::<Radius>("plane/radar/20_1/plots", "Points2D:radii"),
        [Radius::new_ui_points(1.5)]
    );
}

#[test]
fn many_points_are_sent_in_batches_without_losing_rows() {
    let n: u32 = 20_000;
    let (c, r) = record("batches", |l| {
        for i in 0..n {
            l.plot(&plot(20, 1, 28_800.0 + f64::from(i) * 0.001, 1e4, 2e4))?;
        }
        Ok(())
    });
    assert_eq!(c.plots, u64::from(n));
    let e = r.recording.entities();
    for path in ["world/radar/20_1/plots", "plane/radar/20_1/plots"] {
        assert_eq!(
            (e[path].rows, e[path].static_rows),
            (n as usize, 1),
            "{path}"
        );
        let chunks: Vec<usize> = r
            .recording
            .chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == format!("/{path}") && !c.is_static())
            .map(|c| c.num_rows())
            .collect();
        assert_eq!(chunks, [8192, 8192, 3616], "{path}");
    }
}

fn report(t: f64, address: Option<u32>, mode_3a: u16, callsign: &str) -> AdsbReport {
    AdsbReport {
        header: header(t),
        target_address: address.unwrap_or(0),
        has_target_address: address.is_some(),
        mode_3a,
        has_mode_3a: true,
        callsign: callsign.into(),
        x_m: 1e3,
        y_m: -2e3,
        latitude_deg: 44.48,
        longitude_deg: 5.01,
        ..Default::default()
    }
}

#[test]
fn adsb_reports_are_points_per_aircraft_by_address_or_mode_3a() {
    let (c, r) = record("adsb", |l| {
        l.adsb(&report(28_800.0, Some(0x3C_65A1), 0o1234, "AFR123"))?;
        l.adsb(&report(28_801.0, Some(0x3C_65A1), 0o1234, "AFR123"))?;
        l.adsb(&report(28_801.5, None, 0o4321, ""))?;
        let mut bad = report(28_802.0, None, 0o4321, "");
        bad.latitude_deg = f64::INFINITY;
        l.adsb(&bad)
    });
    assert_eq!(
        listing(&r.recording),
        "aircraft rows=1 static=0 [log_time,time] TextDocument:media_type TextDocument:text\n\
        plane/aircraft/3c65a1/adsb rows=2 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        plane/aircraft/a4321/adsb rows=1 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        world/aircraft/3c65a1/adsb rows=2 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/aircraft/a4321/adsb rows=1 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n"
    );
    assert_eq!((c.adsb, c.skipped), (3, 1));
    let rec = &r.recording;
    assert_eq!(
        lat_lons(rec, "world/aircraft/3c65a1/adsb"),
        [(44.48, 5.01), (44.48, 5.01)]
    );
    assert_eq!(positions_2d(rec, "plane/aircraft/a4321/adsb"), [(1.0, 2.0)]);
    assert_eq!(
        colors(rec, "world/aircraft/a4321/adsb", "GeoPoints:colors"),
        [Color::from_rgb(120, 120, 120)]
    );
}

fn track(t: f64, number: u16, address: Option<u32>) -> SystemTrack {
    SystemTrack {
        x_m: 3e3,
        y_m: 4e3,
        latitude_deg: 44.53,
        longitude_deg: 5.04,
        ..system_track(t, number, address)
    }
}

#[test]
fn system_tracks_are_points_per_aircraft_by_address_or_track_number() {
    let (c, r) = record("tracks", |l| {
        l.system_track(&track(28_800.0, 1, Some(0x3C_65A1)))?;
        l.system_track(&track(28_801.0, 7, None))?;
        l.system_track(&track(28_802.0, 1, Some(0x3C_65A1)))
    });
    assert_eq!(
        listing_under(&r.recording, "world/"),
        "world/aircraft/3c65a1/track rows=2 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/aircraft/t7/track rows=1 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n"
    );
    assert_eq!(
        listing_under(&r.recording, "plane/"),
        "plane/aircraft/3c65a1/track rows=2 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        plane/aircraft/t7/track rows=1 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n"
    );
    assert_eq!(c.tracks, 3);
    assert_eq!(
        positions_2d(&r.recording, "plane/aircraft/t7/track"),
        [(3.0, -4.0)]
    );
    assert_eq!(
        r.recording
            .values::<Radius>("world/aircraft/t7/track", "GeoPoints:radii"),
        [Radius::new_ui_points(2.5)]
    );
}

fn reference(model: &str, smoothed: bool, times: &[f64]) -> ReferenceTrajectory {
    ReferenceTrajectory {
        header: header(times[0]),
        target: "3C65A1".into(),
        model: model.into(),
        smoothed,
        points: times
            .iter()
            .map(|&t| {
                let x_m = (t - 28_800.0) * 200.0;
                let g = plane().unproject(&PlanePoint { x_m, y_m: 5e3 }, 0.0);
                ReferencePoint {
                    time_s: t,
                    x_m,
                    y_m: 5e3,
                    latitude_deg: g.lat_deg(),
                    longitude_deg: g.lon_deg(),
                    ..Default::default()
                }
            })
            .collect(),
        ..Default::default()
    }
}

#[test]
fn reference_points_per_model_and_the_latest_piece_as_a_line() {
    let (c, r) = record("reference", |l| {
        l.reference(&reference("nacp", false, &[28_800.0, 28_801.0, 28_802.0]))?;
        l.reference(&reference("nacp", false, &[28_803.0, 28_804.0]))?;
        // the smoother's points, without a line
        l.reference(&reference("nacp", true, &[28_800.0, 28_801.0]))?;
        l.reference(&reference("latency", false, &[28_805.0]))?;
        // an unknown model is taken for nacp
        l.reference(&reference("other", false, &[28_806.0]))
    });
    assert_eq!(
        listing(&r.recording),
        "plane/aircraft/3c65a1/reference/latency rows=1 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        plane/aircraft/3c65a1/reference/latency/track rows=0 static=1 [] LineStrips2D:colors LineStrips2D:radii LineStrips2D:strips\n\
        plane/aircraft/3c65a1/reference/nacp rows=6 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        plane/aircraft/3c65a1/reference/nacp/track rows=0 static=3 [] LineStrips2D:colors LineStrips2D:radii LineStrips2D:strips\n\
        plane/aircraft/3c65a1/reference/nacp_rts rows=2 static=1 [time] Points2D:colors Points2D:positions Points2D:radii\n\
        world/aircraft/3c65a1/reference/latency rows=1 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/aircraft/3c65a1/reference/latency/track rows=0 static=1 [] GeoLineStrings:colors GeoLineStrings:line_strings GeoLineStrings:radii\n\
        world/aircraft/3c65a1/reference/nacp rows=6 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/aircraft/3c65a1/reference/nacp/track rows=0 static=3 [] GeoLineStrings:colors GeoLineStrings:line_strings GeoLineStrings:radii\n\
        world/aircraft/3c65a1/reference/nacp_rts rows=2 static=1 [time] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n"
    );
    assert_eq!(
        c.reference_points.into_iter().collect::<Vec<_>>(),
        [
            ("latency".to_string(), 1),
            ("nacp".to_string(), 6),
            ("nacp_rts".to_string(), 2)
        ]
    );
    assert_eq!(c.error_points, 0, "no truth, no errors");
    let rec = &r.recording;
    assert_eq!(
        rec.times("world/aircraft/3c65a1/reference/nacp_rts", "time"),
        [ns(28_800.0), ns(28_801.0)]
    );
    assert_eq!(
        positions_2d(rec, "plane/aircraft/3c65a1/reference/latency"),
        [(1.0, -5.0)]
    );
    for (entity, component, color) in [
        (
            "world/aircraft/3c65a1/reference/nacp",
            "GeoPoints:colors",
            (220, 30, 30),
        ),
        (
            "world/aircraft/3c65a1/reference/nacp_rts",
            "GeoPoints:colors",
            (240, 130, 130),
        ),
        (
            "plane/aircraft/3c65a1/reference/latency",
            "Points2D:colors",
            (30, 80, 230),
        ),
        (
            "world/aircraft/3c65a1/reference/latency/track",
            "GeoLineStrings:colors",
            (30, 80, 230),
        ),
    ] {
        assert_eq!(
            colors(rec, entity, component),
            [Color::from_rgb(color.0, color.1, color.2)],
            "{entity}"
        );
    }
}

#[test]
fn sensors_are_static_positions_with_labels_on_the_plane() {
    let sensors = Sensors::new(vec![
        SensorInfo {
            kind: SensorKind::Radar,
            sac: 20,
            sic: 1,
            lat_deg: 44.492,
            lon_deg: 3.64846,
            height_m: 620.0,
            name: Some("R1".into()),
        },
        SensorInfo {
            kind: SensorKind::Adsb,
            sac: 20,
            sic: 101,
            lat_deg: 45.29285,
            lon_deg: 5.77377,
            height_m: 900.0,
            name: None,
        },
    ]);
    let (c, r) = record("sensors", |l| l.sensors(&sensors));
    assert_eq!(c, VizCounts::default());
    assert_eq!(
        listing(&r.recording),
        "plane/adsb_station/20_101/position rows=0 static=1 [] Points2D:colors Points2D:labels Points2D:positions Points2D:radii\n\
        plane/radar/20_1/position rows=0 static=1 [] Points2D:colors Points2D:labels Points2D:positions Points2D:radii\n\
        world/adsb_station/20_101/position rows=0 static=1 [] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/radar/20_1/position rows=0 static=1 [] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n"
    );
    let rec = &r.recording;
    assert_eq!(
        lat_lons(rec, "world/radar/20_1/position"),
        [(44.492, 3.64846)]
    );
    assert_eq!(
        rec.texts("plane/adsb_station/20_101/position", "Points2D:labels"),
        ["20/101"]
    );
    assert_eq!(
        rec.texts("plane/radar/20_1/position", "Points2D:labels"),
        ["R1"]
    );
    let p = plane().project(&Geodetic::from_degrees(44.492, 3.64846, 0.0));
    let xy = positions_2d(rec, "plane/radar/20_1/position");
    assert_close(f64::from(xy[0].0), p.x_m / 1e3, 1e-3);
    assert_close(f64::from(xy[0].1), -p.y_m / 1e3, 1e-3);
    assert_eq!(
        colors(
            rec,
            "world/adsb_station/20_101/position",
            "GeoPoints:colors"
        ),
        [Color::from_rgb(230, 0, 200)]
    );
}
