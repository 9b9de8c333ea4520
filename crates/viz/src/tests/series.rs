//! Time series: sensor biases (± σ), per-trajectory biases, UL estimates.

use re_sdk_types::components::{Color, MarkerSize, StrokeWidth};
use survfuse_ros::msg::{LatencyEstimate, RadarBias, RadarPlot, SensorBias, TrajectoryBias};

use super::*;

fn radar_bias(sac: u8, sic: u8, k: f64) -> RadarBias {
    RadarBias {
        sac,
        sic,
        estimate: [10.0 * k, 8e-5 * k, 1e-3 * k, 2e-4, -3e-4, 0.05 * k],
        sigma: [1.0, 1e-5, 1e-4, 1e-4, 1e-4, 0.01],
        ..Default::default()
    }
}

fn sensor_bias(t: f64, k: f64) -> SensorBias {
    SensorBias {
        header: header(t),
        radars: vec![radar_bias(20, 1, k), radar_bias(20, 2, -k)],
        ..Default::default()
    }
}

#[test]
fn sensor_biases_are_series_per_term_and_radar_with_sigma_bounds() {
    let (c, r) = record("sensor-bias", |l| {
        // 20/2 is the first radar seen: it has the first colour, 20/1 the next
        l.plot(&RadarPlot {
            header: header(28_799.0),
            sac: 20,
            sic: 2,
            ..Default::default()
        })?;
        l.sensor_bias(&sensor_bias(28_800.0, 1.0))?;
        l.sensor_bias(&sensor_bias(28_810.0, 2.0))
    });
    // per term and radar: the estimate and its ± σ bounds, each styled once (static)
    let mut expected = String::new();
    for term in [
        "azimuth_bias_rad",
        "eccentricity_cos_rad",
        "eccentricity_sin_rad",
        "range_bias_m",
        "range_gain",
        "time_offset_s",
    ] {
        for radar in ["20_1", "20_2"] {
            for suffix in ["", "/minus_sigma", "/plus_sigma"] {
                expected.push_str(&format!(
                    "bias/{term}/{radar}{suffix} rows=2 static=1 [time] Scalars:scalars \
                     SeriesLines:colors SeriesLines:names SeriesLines:widths\n"
                ));
            }
        }
    }
    assert_eq!(listing_under(&r.recording, "bias/"), expected);
    assert_eq!(listing_under(&r.recording, "bias/").lines().count(), 36);
    assert_eq!(c.sensor_bias, 2);
    let rec = &r.recording;
    let mdeg = 180.0 / std::f64::consts::PI * 1e3;
    assert_eq!(scalars(rec, "bias/range_bias_m/20_1"), [10.0, 20.0]);
    assert_eq!(
        scalars(rec, "bias/range_bias_m/20_2/plus_sigma"),
        [-9.0, -19.0]
    );
    assert_eq!(
        scalars(rec, "bias/range_bias_m/20_2/minus_sigma"),
        [-11.0, -21.0]
    );
    let gain = scalars(rec, "bias/range_gain/20_1");
    assert_close(gain[0], 80.0, 1e-9);
    assert_close(gain[1], 160.0, 1e-9);
    let az = scalars(rec, "bias/azimuth_bias_rad/20_1/plus_sigma");
    assert_close(az[0], 1.1e-3 * mdeg, 1e-9);
    let dt = scalars(rec, "bias/time_offset_s/20_2");
    assert_close(dt[1], -100.0, 1e-9);
    assert_eq!(
        rec.times("bias/eccentricity_cos_rad/20_1", "time"),
        [ns(28_800.0), ns(28_810.0)]
    );
    assert_names(
        rec,
        "SeriesLines:names",
        &[
            ("bias/range_gain/20_1", "range gain 20_1 [ppm]"),
            (
                "bias/eccentricity_sin_rad/20_2/minus_sigma",
                "20_2 minus_sigma",
            ),
        ],
    );
    assert_colors(
        rec,
        "SeriesLines:colors",
        &[
            ("bias/range_bias_m/20_2", Color::from_rgb(255, 150, 20)),
            ("bias/range_bias_m/20_1", Color::from_rgb(40, 170, 70)),
            (
                "bias/range_bias_m/20_1/plus_sigma",
                Color::from_unmultiplied_rgba(40, 170, 70, 110),
            ),
        ],
    );
    assert_eq!(
        rec.values::<StrokeWidth>("bias/range_bias_m/20_1", "SeriesLines:widths"),
        [StrokeWidth::from(2.0)]
    );
}

#[test]
fn trajectory_biases_are_markers_and_unusable_terms_are_skipped() {
    let m = TrajectoryBias {
        header: header(28_900.0),
        end_s: 28_890.0,
        terms: vec![
            "20/1:range_bias_m".into(),
            "20/1:no_such_term".into(),
            "no radar".into(),
            "20/2:time_offset_s".into(),
            // no estimate for it
            "20/2:range_gain".into(),
        ],
        estimate: vec![12.5, 1.0, 2.0, 0.004],
        ..Default::default()
    };
    let (c, r) = record("trajectory-bias", |l| {
        l.trajectory_bias(&m)?;
        l.trajectory_bias(&TrajectoryBias {
            end_s: 28_950.0,
            estimate: vec![13.5, 1.0, 2.0, 0.005],
            ..m.clone()
        })
    });
    assert_eq!(
        listing(&r.recording),
        "bias/range_bias_m/20_1/trajectories rows=2 static=1 [time] Scalars:scalars SeriesPoints:colors SeriesPoints:marker_sizes SeriesPoints:names\n\
        bias/time_offset_s/20_2/trajectories rows=2 static=1 [time] Scalars:scalars SeriesPoints:colors SeriesPoints:marker_sizes SeriesPoints:names\n"
    );
    assert_eq!((c.trajectory_bias, c.skipped), (2, 0));
    let rec = &r.recording;
    assert_eq!(
        scalars(rec, "bias/range_bias_m/20_1/trajectories"),
        [12.5, 13.5]
    );
    let dt = scalars(rec, "bias/time_offset_s/20_2/trajectories");
    assert_close(dt[0], 4.0, 1e-9);
    assert_close(dt[1], 5.0, 1e-9);
    // at the trajectory's end, not at the message's stamp
    assert_eq!(
        rec.times("bias/range_bias_m/20_1/trajectories", "time"),
        [ns(28_890.0), ns(28_950.0)]
    );
    assert_eq!(
        names(
            rec,
            "bias/range_bias_m/20_1/trajectories",
            "SeriesPoints:names"
        ),
        ["20_1 per trajectory"]
    );
    assert_eq!(
        colors(
            rec,
            "bias/range_bias_m/20_1/trajectories",
            "SeriesPoints:colors"
        ),
        [Color::from_unmultiplied_rgba(255, 150, 20, 150)]
    );
    assert_eq!(
        rec.values::<MarkerSize>(
            "bias/time_offset_s/20_2/trajectories",
            "SeriesPoints:marker_sizes"
        ),
        [MarkerSize::from(2.0)]
    );
}

fn latency(t: f64, target: &str, callsign: &str, ul_s: f64, fin: bool) -> LatencyEstimate {
    LatencyEstimate {
        header: header(t),
        target: target.into(),
        callsign: callsign.into(),
        latency_s: ul_s,
        sigma_s: 0.003,
        r#final: fin,
        ..Default::default()
    }
}

#[test]
fn latency_estimates_are_series_in_ms_per_aircraft() {
    let (c, r) = record("latency", |l| {
        l.latency(&latency(28_800.0, "3C65A1", "AFR123", 0.012, false))?;
        l.latency(&latency(28_860.0, "3C65A1", "AFR123", 0.0125, true))?;
        l.latency(&latency(28_860.0, "A1234#0", "", 0.2, false))?;
        l.latency(&latency(28_870.0, "A1234#0", "", f64::NAN, false))
    });
    assert_eq!(
        listing(&r.recording),
        "aircraft rows=1 static=0 [log_time,time] TextDocument:media_type TextDocument:text\n\
        latency/3c65a1 rows=2 static=1 [time] Scalars:scalars SeriesLines:colors SeriesLines:names SeriesLines:widths\n\
        latency/a1234_0 rows=1 static=1 [time] Scalars:scalars SeriesLines:colors SeriesLines:names SeriesLines:widths\n"
    );
    assert_eq!((c.latency, c.skipped), (4, 1));
    let rec = &r.recording;
    let ul = scalars(rec, "latency/3c65a1");
    assert_close(ul[0], 12.0, 1e-9);
    assert_close(ul[1], 12.5, 1e-9);
    assert_eq!(
        rec.times("latency/3c65a1", "time"),
        [ns(28_800.0), ns(28_860.0)]
    );
    assert_names(
        rec,
        "SeriesLines:names",
        &[
            ("latency/3c65a1", "3C65A1 AFR123"),
            ("latency/a1234_0", "A1234#0"),
        ],
    );
    // a hue per aircraft from its id
    assert_colors(
        rec,
        "SeriesLines:colors",
        &[
            ("latency/3c65a1", Color::from_rgb(100, 217, 54)),
            ("latency/a1234_0", Color::from_rgb(217, 54, 130)),
        ],
    );
}
