//! Radar bias estimation against simulated truth, and its robustness.
#![allow(clippy::needless_range_loop)]

mod common;

use survfuse::associate::TrackKey;
use survfuse::asterix::item::DataSourceId;
use survfuse::estimate::bias::BiasTerm;
use survfuse::estimate::bias::{self, Combine, SensorBias, TrajectoryBias};
use survfuse::pipeline::{self, ChainParams};
use survfuse::report::{Report, ReportOptions};
use survfuse::results::BiasMethod;
use survfuse::sim::{Scenario, Simulation};

fn reports_of(s: &Scenario) -> Vec<Report> {
    let sim = Simulation::run(s).unwrap();
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports
}

fn truth_of(s: &Scenario, id: DataSourceId) -> [f64; 6] {
    let mean_t = s.radars.iter().map(|r| r.time_offset_s).sum::<f64>() / s.radars.len() as f64;
    let r = s
        .radars
        .iter()
        .find(|r| (r.sac, r.sic) == (id.sac, id.sic))
        .unwrap();
    let b = survfuse::sim::radar::RadarBias::of(r);
    [
        b.range_bias_m,
        b.range_gain,
        b.azimuth_bias_rad,
        b.eccentricity_sin_rad,
        b.eccentricity_cos_rad,
        b.time_offset_s - mean_t,
    ]
}

fn report(label: &str, s: &Scenario, est: &[SensorBias]) {
    for b in est {
        let t = truth_of(s, b.sensor);
        eprintln!(
            "{label} {}: range {:+.2} m (σ {:.2}), gain {:+.1} ppm (σ {:.1}), azimuth {:+.4}° (σ {:.4}), time {:+.1} ms (σ {:.1})",
            b.sensor,
            b.estimate[0] - t[0],
            b.sigma[0],
            (b.estimate[1] - t[1]) * 1e6,
            b.sigma[1] * 1e6,
            (b.estimate[2] - t[2]).to_degrees(),
            b.sigma[2].to_degrees(),
            (b.estimate[5] - t[5]) * 1e3,
            b.sigma[5] * 1e3
        );
    }
}

#[test]
fn thesis_preset_biases_against_truth() {
    let s = Scenario::load("thesis").unwrap();
    let reps = reports_of(&s);
    let res = pipeline::radar_bias(&reps, &ChainParams::default());
    assert!(res.segments.len() >= 40, "{} sections", res.segments.len());
    report("radars only, information fusion:", &s, &res.sensors);
    let thesis = bias::combine(&res.trajectories, Combine::Thesis);
    report("radars only, thesis weighted mean:", &s, &thesis);
    let mut pr = ChainParams::default();
    pr.bias.use_adsb = true;
    let referenced = pipeline::radar_bias(&reps, &pr);
    report("ADS-B referenced:", &s, &referenced.sensors);
    for (label, est) in [
        ("information", &res.sensors),
        ("referenced", &referenced.sensors),
    ] {
        for b in est.iter() {
            let t = truth_of(&s, b.sensor);
            let err: Vec<f64> = (0..6).map(|k| b.estimate[k] - t[k]).collect();
            // (term, what, its unit, the error allowed in it)
            for (k, what, unit, limit) in [
                (0, "range bias", " m", 5.0),
                (2, "azimuth", "°", 0.005),
                (5, "time offset", " s", 0.020),
            ] {
                let e = if k == 2 { err[k].to_degrees() } else { err[k] };
                assert!(
                    e.abs() <= limit,
                    "{label} {}: {what} error {e}{unit}",
                    b.sensor
                );
            }
            // two radars carry little gain information (its σ is about 19 ppm): within 3σ
            assert!(
                err[1].abs() <= 3.0 * b.sigma[1],
                "{label} {}: gain error {} ppm, σ {}",
                b.sensor,
                err[1] * 1e6,
                b.sigma[1] * 1e6
            );
            for k in 0..6 {
                assert!(
                    err[k].abs() <= 3.5 * b.sigma[k],
                    "{label} {} term {k}: error {} vs σ {}",
                    b.sensor,
                    err[k],
                    b.sigma[k]
                );
            }
        }
    }
    // the thesis' weighted mean of per-trajectory posteriors shrinks weakly observed terms
    // toward the prior: its time offsets are far from the truth, the information form's not
    let t_thesis = thesis[0].estimate[5] - truth_of(&s, thesis[0].sensor)[5];
    let t_info = res.sensors[0].estimate[5] - truth_of(&s, res.sensors[0].sensor)[5];
    assert!(
        t_thesis.abs() > 5.0 * t_info.abs(),
        "thesis {t_thesis}, information {t_info}"
    );
}

fn estimates(reps: &[Report]) -> Vec<SensorBias> {
    pipeline::radar_bias(reps, &ChainParams::default()).sensors
}

fn moved(a: &[SensorBias], b: &[SensorBias]) -> Vec<[f64; 6]> {
    a.iter()
        .zip(b)
        .map(|(x, y)| std::array::from_fn(|k| y.estimate[k] - x.estimate[k]))
        .collect()
}

#[test]
fn one_percent_gross_outliers_move_estimates_little() {
    let s = Scenario::load("thesis").unwrap();
    let clean = reports_of(&s);
    let base = estimates(&clean);
    let mut rng = survfuse::sim::noise::stream(99, "outliers");
    let mut dirty = clean.clone();
    let mut n = 0;
    for r in dirty.iter_mut().filter(|r| r.is_radar()) {
        if rand::RngExt::random_bool(&mut rng, 0.01) {
            let a = rand::RngExt::random_range(&mut rng, 0.0..std::f64::consts::TAU);
            r.position.x_m += 3000.0 * a.sin();
            r.position.y_m += 3000.0 * a.cos();
            n += 1;
        }
    }
    assert!(n > 150);
    let est = estimates(&dirty);
    for (b, d) in base.iter().zip(moved(&base, &est)) {
        let t = truth_of(&s, b.sensor);
        for k in 0..6 {
            eprintln!(
                "{} {}: moved {:+.3e} ({:.1} % of the bias, {:.2} σ)",
                b.sensor,
                bias::RADAR_TERMS[k],
                d[k],
                100.0 * d[k].abs() / t[k].abs(),
                d[k].abs() / b.sigma[k]
            );
        }
        // the large terms move by less than 10 % of the bias
        for k in [0, 2, 5] {
            assert!(
                d[k].abs() < 0.1 * t[k].abs(),
                "{} term {k}: moved {} of {}",
                b.sensor,
                d[k],
                t[k]
            );
        }
        // gain and eccentricities are smaller than their own σ in places: less than 10 % or 1 σ
        for k in [1, 3, 4] {
            assert!(
                d[k].abs() < (0.1 * t[k].abs()).max(b.sigma[k]),
                "{} term {k}: moved {} (truth {}, σ {})",
                b.sensor,
                d[k],
                t[k],
                b.sigma[k]
            );
        }
    }
}

#[test]
fn duplicates_and_disorder_are_harmless() {
    let s = Scenario::load("smoke").unwrap();
    let reps = reports_of(&s);
    let base = estimates(&reps);
    assert!(!base.is_empty());
    // reports in reverse order (time going backwards) give the same result
    let mut rev = reps.clone();
    rev.reverse();
    let r = estimates(&rev);
    for d in moved(&base, &r) {
        for v in d {
            assert!(v.abs() < 1e-9, "reversed input moved an estimate by {v}");
        }
    }
    // every tenth report duplicated (same time stamp twice)
    let mut dup = Vec::new();
    for (i, r) in reps.iter().enumerate() {
        dup.push(*r);
        if i % 10 == 0 {
            dup.push(*r);
        }
    }
    let d = estimates(&dup);
    assert_eq!(d.len(), base.len());
    for (b, m) in base.iter().zip(moved(&base, &d)) {
        for k in 0..6 {
            assert!(
                m[k].abs() <= 1.0 * b.sigma[k],
                "duplicates moved term {k} by {} (σ {})",
                m[k],
                b.sigma[k]
            );
        }
    }
}

#[test]
fn midnight_roll_over_changes_nothing() {
    let noon = Scenario::load("smoke").unwrap();
    let mut late = noon.clone();
    late.start_time_of_day_s = 86_400.0 - 200.0; // the 420 s run crosses midnight
    let (a, b) = (estimates(&reports_of(&noon)), estimates(&reports_of(&late)));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        for k in 0..6 {
            assert!(
                (x.estimate[k] - y.estimate[k]).abs() <= 0.2 * x.sigma[k] + 1e-9,
                "term {k}: {} vs {}",
                x.estimate[k],
                y.estimate[k]
            );
        }
    }
}

#[test]
fn non_finite_and_stationary_input_is_rejected_not_fatal() {
    let s = Scenario::load("smoke").unwrap();
    let mut reps = reports_of(&s);
    let base = estimates(&reps);
    let mut bad = reps[5];
    bad.position.x_m = f64::NAN;
    reps.push(bad);
    let mut inf = reps[7];
    inf.t_s = f64::INFINITY;
    reps.push(inf);
    // a stationary target: no straight section (it has no direction), no panic
    let mut still = reps[3];
    still.address = Some(0xABCDEF);
    for i in 0..200 {
        let mut r = still;
        r.t_s = 30_000.0 + f64::from(i) * 4.8;
        reps.push(r);
    }
    let res = pipeline::radar_bias(&reps, &ChainParams::default());
    assert_eq!(res.association.not_finite, 2);
    assert!(
        res.segments
            .iter()
            .all(|s| s.key != TrackKey::Address(0xABCDEF))
    );
    assert_eq!(res.sensors.len(), base.len());
}

#[test]
fn weighted_mean_by_hand() {
    // two one-radar trajectories; the thesis' mean: b = Σ(b/P)/Σ(1/P), σ² = 1/Σ(1/P)
    let id = DataSourceId { sac: 1, sic: 1 };
    let traj = |b0: f64, var0: f64| {
        let mut cov = vec![0.0; 36];
        for k in 0..6 {
            cov[k * 6 + k] = if k == 0 { var0 } else { 1.0 };
        }
        TrajectoryBias {
            key: TrackKey::Address(1),
            segment: 0,
            t_start_s: 0.0,
            t_end_s: 1.0,
            radars: vec![id],
            adsb: vec![],
            estimate: vec![b0, 0.0, 0.0, 0.0, 0.0, 0.0],
            covariance: cov,
            prior_sigma: vec![1e6; 6],
            velocity_mps: [200.0, 0.0],
            used: 10,
            gated: 0,
        }
    };
    let t = [traj(10.0, 4.0), traj(20.0, 1.0)];
    let m = bias::combine(&t, Combine::Thesis);
    // (10/4 + 20/1) / (1/4 + 1) = 22.5 / 1.25 = 18; σ² = 1/1.25 = 0.8
    assert!((m[0].estimate[0] - 18.0).abs() < 1e-12);
    assert!((m[0].sigma[0] - 0.8f64.sqrt()).abs() < 1e-12);
    // with negligible priors the information form agrees
    let i = bias::combine(&t, Combine::Information);
    assert!(
        (i[0].estimate[0] - 18.0).abs() < 1e-6,
        "{}",
        i[0].estimate[0]
    );
    assert_eq!(m[0].trajectories, 2);
}

#[test]
fn estimate_cli_writes_json_with_truth() {
    let dir = common::scratch("estimate-cli");
    let sim = common::simulate(&dir, "smoke");
    let json = dir.join("est.json");
    let out = common::run_ok(
        std::process::Command::new(common::bin())
            .args(["estimate", "--input"])
            .arg(sim.join("asterix.pcap"))
            .arg("--truth")
            .arg(sim.join("truth.jsonl"))
            .arg("--json")
            .arg(&json),
    );
    let v = common::read_results(&json);
    let info = v.radar_bias.as_ref().unwrap();
    assert_eq!(info.method, BiasMethod::Information);
    assert_eq!(info.radars.len(), 2);
    let rows: Vec<_> = info.radars.iter().flat_map(|r| &r.terms).collect();
    assert_eq!(rows.len(), 12);
    for t in BiasTerm::ALL {
        assert!(info.radars.iter().all(|r| r.term(t).is_some()), "{t}");
    }
    for r in &rows {
        assert!(
            r.error.is_some() && r.truth.is_some() && r.sigma.is_finite(),
            "{r:?}"
        );
    }
    // every table carries the Cramér–Rao bound at the truth; the filter, which leaves ADS-B
    // out, claims no σ below it, and the joint estimate's error stays within a few of it
    let joint = v
        .radar_bias_other_methods
        .iter()
        .find(|b| b.method == BiasMethod::Joint)
        .unwrap();
    let joint: Vec<_> = joint.radars.iter().flat_map(|r| &r.terms).collect();
    assert_eq!(joint.len(), 12);
    for (f, j) in rows.iter().zip(&joint) {
        let c = j.crlb.unwrap();
        assert!(c > 0.0 && f.crlb == Some(c), "{f:?} {j:?}");
        assert!(f.sigma >= 0.95 * c, "{f:?}");
        assert!(j.error.unwrap().abs() <= 4.0 * c, "{j:?}");
    }
    // positions learned from CAT034 when no sensor file is given
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("zero mean over the radars"), "{text}");
}

/// A legacy radar end to end: the thesis scenario with its second radar sending CAT001
/// plots (truncated times, no Mode S) and CAT002 north markers, through `survfuse simulate`
/// and `survfuse estimate` as a user runs them. Its plots must join the Mode S targets'
/// tracks by Mode 3/A and gating, and its biases come out as well as when it sends CAT048.
#[test]
fn cat001_radar_end_to_end() {
    let dir = common::scratch("cat001-radar");
    let mut s = Scenario::load("thesis").unwrap();
    s.radars[1].format = survfuse::sim::scenario::RadarFormat::Cat001;
    let yaml = dir.join("scenario.yaml");
    std::fs::write(&yaml, serde_yaml_ng::to_string(&s).unwrap()).unwrap();
    let run = |args: &[&std::ffi::OsStr]| {
        let out = common::run_ok(std::process::Command::new(common::bin()).args(args));
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    let sim = dir.join("sim");
    run(&[
        "simulate".as_ref(),
        "--scenario".as_ref(),
        yaml.as_os_str(),
        "--out".as_ref(),
        sim.as_os_str(),
    ]);
    let input = sim.join("asterix.pcap");
    let summary = run(&[
        "decode".as_ref(),
        input.as_os_str(),
        "--format".as_ref(),
        "summary".as_ref(),
    ]);
    assert!(
        summary.contains("CAT001:") && summary.contains("CAT002:"),
        "{summary}"
    );
    let json = dir.join("est.json");
    let text = run(&[
        "estimate".as_ref(),
        "--input".as_ref(),
        input.as_os_str(),
        "--sensors".as_ref(),
        sim.join("sensors.json").as_os_str(),
        "--truth".as_ref(),
        sim.join("truth.jsonl").as_os_str(),
        "--json".as_ref(),
        json.as_os_str(),
    ]);
    let v = common::read_results(&json);
    let a = v.counts.as_ref().unwrap().association.unwrap();
    let (joined, by_3a) = (a.by_mode_3a_to_address, a.by_mode_3a);
    eprintln!("{text}");
    assert!(
        joined > 5_000 && joined * 10 > by_3a * 8,
        "{joined} of {by_3a} Mode 3/A plots joined a Mode S target"
    );
    let second = survfuse::asterix::item::DataSourceId { sac: 20, sic: 2 };
    let rows: Vec<_> = std::iter::once(v.radar_bias.as_ref().unwrap())
        .chain(
            v.radar_bias_other_methods
                .iter()
                .filter(|b| b.method == BiasMethod::AdsbReferenced),
        )
        .filter_map(|b| b.radar(second))
        .flat_map(|r| &r.terms)
        .collect();
    assert_eq!(rows.len(), 12);
    for r in rows {
        let (term, err, sigma) = (r.term, r.error.unwrap(), r.sigma);
        assert!(
            err.abs() <= 3.5 * sigma,
            "20/2 {term}: error {err}, σ {sigma}"
        );
        if term == BiasTerm::RangeBias {
            assert!(err.abs() <= 5.0, "20/2 range bias error {err} m");
        }
    }
}
