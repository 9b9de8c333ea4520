//! Estimation throughput on the `thesis` preset: association + segmentation + noise +
//! bias filter over all reports, one step of the 18-state augmented filter, and the system
//! tracker (IMM) over every report; the system plane's projection both ways (on every
//! report's path).
//!
//! `cargo bench --bench estimate`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use survfuse::estimate::kalman::{AugmentedKf, Row2};
use survfuse::pipeline::{self, ChainParams};
use survfuse::report::ReportOptions;
use survfuse::sim::{Scenario, Simulation};

fn bench(c: &mut Criterion) {
    let s = Scenario::load("thesis").expect("preset");
    let sim = Simulation::run(&s).expect("simulation");
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let reports = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let mut g = c.benchmark_group("chain");
    g.throughput(Throughput::Elements(reports.len() as u64));
    g.sample_size(20);
    let p = ChainParams::default();
    g.bench_function(
        format!(
            "association+segmentation+noise+bias filter ({} reports)",
            reports.len()
        ),
        |b| b.iter(|| black_box(pipeline::radar_bias(&reports, &p).sensors.len())),
    );
    let mut pr = p.clone();
    pr.bias.use_adsb = true;
    g.bench_function("same, ADS-B referenced", |b| {
        b.iter(|| black_box(pipeline::radar_bias(&reports, &pr).sensors.len()))
    });
    g.finish();

    let mut g = c.benchmark_group("augmented filter");
    g.throughput(Throughput::Elements(1));
    let n = 4 + 12 + 2;
    let rows = Row2 {
        h: [
            vec![
                (0, 1.0),
                (4, 0.7),
                (5, 0.2),
                (6, 150.0),
                (7, 20.0),
                (8, 140.0),
                (9, -0.2),
            ],
            vec![
                (1, 1.0),
                (4, 0.7),
                (5, 0.2),
                (6, -120.0),
                (7, -15.0),
                (8, -100.0),
                (9, -0.1),
            ],
        ],
    };
    g.bench_function("predict + update, 18 states", |b| {
        let mut kf = AugmentedKf::new(vec![0.0; n], &vec![100.0; n]);
        let mut t = 0.0;
        b.iter(|| {
            t += 1.0;
            kf.predict(1.0, 0.02);
            black_box(kf.update(
                [t, -t],
                &rows,
                [[1600.0, 100.0], [100.0, 9000.0]],
                f64::INFINITY,
            ))
        })
    });
    g.finish();
}

fn bench_plane(c: &mut Criterion) {
    use survfuse::geo::{Geodetic, PlanePoint, SystemPlane};
    let plane = SystemPlane::new(Geodetic::from_degrees(44.9, 5.3, 0.0));
    // a ring of points 0–300 km from the centre
    let points: Vec<PlanePoint> = (0..1000)
        .map(|i| {
            let (a, r) = (f64::from(i) * 0.37, 300.0 * f64::from(i));
            PlanePoint {
                x_m: r * a.sin(),
                y_m: r * a.cos(),
            }
        })
        .collect();
    let geodetic: Vec<Geodetic> = points.iter().map(|p| plane.unproject(p, 0.0)).collect();
    let mut g = c.benchmark_group("system plane");
    g.throughput(Throughput::Elements(points.len() as u64));
    g.bench_function("project (1000 points)", |b| {
        b.iter(|| {
            geodetic
                .iter()
                .map(|p| plane.project(black_box(p)).x_m)
                .sum::<f64>()
        })
    });
    g.bench_function("unproject (1000 points)", |b| {
        b.iter(|| {
            points
                .iter()
                .map(|p| plane.unproject(black_box(p), 0.0).lat_rad)
                .sum::<f64>()
        })
    });
    g.finish();
}

fn bench_tracker(c: &mut Criterion) {
    use survfuse::stream::correct::Corrections;
    use survfuse::track::{Measurement, Tracker, TrackerParams};
    let s = Scenario::load("thesis").expect("preset");
    let sim = Simulation::run(&s).expect("simulation");
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let reports = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let corr = Corrections::new(Some(s.plane()));
    // with the EHS velocities of the plots, as the tracker takes them
    let ms: Vec<Measurement> = reports
        .iter()
        .map(|r| {
            Measurement::from_corrected_in(&corr.raw(r), &s.plane(), &TrackerParams::default())
        })
        .collect();
    let mut g = c.benchmark_group("tracker");
    g.throughput(Throughput::Elements(ms.len() as u64));
    g.sample_size(20);
    g.bench_function(
        format!("IMM CV+CT, association, OOS, EHS ({} reports)", ms.len()),
        |b| {
            b.iter(|| {
                let mut t = Tracker::new(TrackerParams::default());
                for m in &ms {
                    t.push(m);
                }
                black_box(t.len())
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench, bench_plane, bench_tracker);
criterion_main!(benches);
