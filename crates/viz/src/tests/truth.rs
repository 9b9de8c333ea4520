//! With the scenario's truth (the `smoke` preset): true trajectories, sensors, true biases
//! and UL next to the estimates, and the reference points' errors against the truth.

use survfuse_core::estimate::cv::to_along_cross;
use survfuse_core::sim::scenario::Scenario;
use survfuse_core::sim::truth::Truth;
use survfuse_ros::msg::{
    LatencyEstimate, RadarBias, ReferencePoint, ReferenceTrajectory, SensorBias,
};

use super::*;

fn smoke() -> Truth {
    let s = Scenario::load("smoke").expect("the smoke preset");
    Truth::of(&s, &s.aircraft().expect("its aircraft")).expect("its truth")
}

#[test]
fn truth_adds_trajectories_sensors_true_biases_ul_and_reference_errors() {
    let truth = smoke();
    assert_eq!(truth.date_days, DATE_DAYS);
    assert_eq!(truth.plane().reference, plane().reference);
    let dt = truth.mean_radar_time_offset_s();
    assert_close(dt, 0.03, 1e-12);
    let adsb = truth
        .aircraft
        .iter()
        .find(|a| a.info.adsb && a.address.is_some())
        .expect("an ADS-B aircraft")
        .clone();
    let address = adsb.address.unwrap_or_default();
    let key = format!("{address:06X}");
    let id = key.to_ascii_lowercase();
    // a reference on the true path, at the radars' mean clock: ahead of the truth by dt
    let t0 = adsb.trajectory.start_s().ceil() + 10.0;
    let points: Vec<ReferencePoint> = (0..5)
        .map(|i| {
            let t = t0 + f64::from(i);
            let st = adsb.trajectory.state(t).expect("in the trajectory");
            let g = plane().unproject(&st.position, 0.0);
            ReferencePoint {
                time_s: t,
                x_m: st.position.x_m,
                y_m: st.position.y_m,
                latitude_deg: g.lat_deg(),
                longitude_deg: g.lon_deg(),
                ..Default::default()
            }
        })
        .collect();
    let (c, r) = record("truth", |l| {
        l.truth(truth.clone())?;
        l.sensor_bias(&SensorBias {
            header: header(28_900.0),
            radars: vec![RadarBias {
                sac: 20,
                sic: 1,
                ..Default::default()
            }],
            ..Default::default()
        })?;
        l.latency(&LatencyEstimate {
            header: header(28_900.0),
            target: key.clone(),
            latency_s: 0.1,
            sigma_s: 0.01,
            ..Default::default()
        })?;
        l.reference(&ReferenceTrajectory {
            header: header(t0),
            target: key.clone(),
            model: "latency".into(),
            points: points.clone(),
            ..Default::default()
        })
    });
    let rec = &r.recording;

    // truth at 1 Hz over each trajectory, and as a line, for the aircraft with an address
    let mut expected_points = 0;
    for a in &truth.aircraft {
        let Some(address) = a.address else {
            continue;
        };
        let (t0, t1) = (a.trajectory.start_s(), a.trajectory.end_s());
        let n = (t0.ceil() as i64..=t1.floor() as i64)
            .filter(|&s| a.trajectory.state(s as f64).is_some())
            .count();
        expected_points += n as u64;
        let e = rec.entities();
        for layer in ["world", "plane"] {
            let p = format!("{layer}/aircraft/{address:06x}/truth");
            assert_eq!((e[&p].rows, e[&p].static_rows), (n, 1), "{p}");
            assert_eq!(e[&format!("{p}/track")].static_rows, 1, "{p}/track");
        }
    }
    assert!(expected_points > 1000, "{expected_points}");
    assert_eq!(c.truth_points, expected_points);
    assert_eq!(
        listing_under(rec, "world/radar"),
        "world/radar/20_1/position rows=0 static=1 [] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n\
        world/radar/20_2/position rows=0 static=1 [] GeoPoints:colors GeoPoints:positions GeoPoints:radii\n"
    );
    assert_eq!(
        listing_under(rec, "plane/adsb_station"),
        "plane/adsb_station/20_101/position rows=0 static=1 [] Points2D:colors Points2D:labels Points2D:positions Points2D:radii\n"
    );
    assert_eq!(
        rec.texts("plane/radar/20_2/position", "Points2D:labels"),
        ["R2"]
    );

    // true biases next to the estimates (in the radars' mean clock for the time offset)
    assert_eq!(
        listing_under(rec, "bias/range_bias_m/"),
        "bias/range_bias_m/20_1 rows=1 static=1 [time] Scalars:scalars SeriesLines:colors SeriesLines:names SeriesLines:widths\n\
        bias/range_bias_m/20_1/minus_sigma rows=1 static=1 [time] Scalars:scalars SeriesLines:colors SeriesLines:names SeriesLines:widths\n\
        bias/range_bias_m/20_1/plus_sigma rows=1 static=1 [time] Scalars:scalars SeriesLines:colors SeriesLines:names SeriesLines:widths\n\
        bias/range_bias_m/20_1/truth rows=1 static=1 [time] Scalars:scalars SeriesLines:colors SeriesLines:names SeriesLines:widths\n"
    );
    assert_eq!(scalars(rec, "bias/range_bias_m/20_1/truth"), [60.0]);
    assert_close(scalars(rec, "bias/time_offset_s/20_1/truth")[0], 90.0, 1e-9);
    assert_eq!(
        names(rec, "bias/range_gain/20_1/truth", "SeriesLines:names"),
        ["20_1 truth"]
    );

    // the true UL next to the estimate
    let ul = scalars(rec, &format!("latency/{id}/truth"));
    assert_eq!(ul.len(), 1);
    assert_close(ul[0], (adsb.info.latency_s - dt) * 1e3, 1e-9);

    // the reference's along-track error against the truth read at t − dt
    assert_eq!(c.error_points, 5);
    assert_eq!(
        listing_under(rec, "errors/"),
        "errors/along_track/latency rows=5 static=1 [time] Scalars:scalars SeriesPoints:colors SeriesPoints:marker_sizes SeriesPoints:names\n"
    );
    let errors = scalars(rec, "errors/along_track/latency");
    assert_eq!(errors.len(), 5);
    for (e, p) in errors.iter().zip(&points) {
        let st = adsb.trajectory.state(p.time_s - dt).expect("truth");
        let (along, _) = to_along_cross(
            st.track_rad,
            p.x_m - st.position.x_m,
            p.y_m - st.position.y_m,
        );
        assert_close(*e, along, 1e-9);
        assert_close(*e, st.vx_mps.hypot(st.vy_mps) * dt, 0.1);
    }
    assert_eq!(
        names(rec, "errors/along_track/latency", "SeriesPoints:names"),
        ["latency along-track error [m]"]
    );

    // the table: every aircraft with an address, the true UL of the ADS-B ones
    let docs = rec.texts("aircraft", "TextDocument:text");
    let last = docs.last().expect("a table");
    assert!(
        last.contains(&format!("| {key} | ")) && last.contains("| 100.0 (provisional) | 10.0 |"),
        "{last}"
    );
    assert_eq!(
        last.lines().count(),
        2 + truth
            .aircraft
            .iter()
            .filter(|a| a.address.is_some())
            .count(),
        "{last}"
    );
}
