//! ADS-B uncompensated latency, reference trajectories and their evaluation against truth.

mod common;

use survfuse::asterix::item::DataSourceId;
use survfuse::estimate::bias::BiasTerm;
use survfuse::estimate::reference::ErrorModel;
use survfuse::eval::{self, EvalParams};
use survfuse::geo::RadarSite;
use survfuse::pipeline::{self, AdsbParams, ChainParams};
use survfuse::report::{AdsbObs, Observation, Report, ReportOptions, radar_report};
use survfuse::results::BiasMethod;
use survfuse::sim::{Scenario, Simulation};

fn quiet(mut s: Scenario) -> Scenario {
    for r in &mut s.radars {
        r.sigma_range_m = 0.0;
        r.sigma_azimuth_deg = 0.0;
        r.detection_probability = 1.0;
    }
    s.adsb.gnss_sigma_m = 0.0;
    s
}

/// Reports with the simulator's exact values (no ASTERIX quantization), identities included,
/// in time order as a feed delivers them.
fn exact_reports(sim: &Simulation) -> Vec<Report> {
    let s = &sim.scenario;
    let plane = s.plane();
    let mut out = Vec::new();
    for r in &sim.radar_reports {
        let cfg = &s.radars[r.radar];
        let site = RadarSite::new(cfg.position());
        let id = DataSourceId {
            sac: cfg.sac,
            sic: cfg.sic,
        };
        let mut rep = radar_report(
            &site,
            &plane,
            id,
            r.t_report_s,
            r.range_m,
            r.azimuth_rad,
            r.height_m,
        )
        .unwrap();
        let a = &sim.aircraft[r.aircraft];
        rep.address = a.address;
        rep.mode_3a = Some(a.mode_3a);
        out.push(rep);
    }
    for r in &sim.adsb_reports {
        let st = &s.adsb_stations[r.station];
        let a = &sim.aircraft[r.aircraft];
        out.push(Report {
            t_s: r.t_report_s,
            sensor: DataSourceId {
                sac: st.sac,
                sic: st.sic,
            },
            address: a.address,
            mode_3a: Some(a.mode_3a),
            callsign: None,
            position: r.plane,
            height_m: r.position.height_m,
            obs: Observation::Adsb(AdsbObs {
                nacp: Some(a.nacp),
                position_lsb_deg: 1e-9,
                lat_rad: r.position.lat_rad,
                ground_speed_mps: None,
                track_rad: None,
            }),
        });
    }
    out.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    out
}

#[test]
fn noiseless_latency_is_recovered_to_a_millisecond() {
    let s = quiet(Scenario::load("thesis").unwrap());
    let sim = Simulation::run(&s).unwrap();
    let reps = exact_reports(&sim);
    let res = pipeline::full(&reps, &ChainParams::default(), &AdsbParams::default());
    let mean_dt = s.radars.iter().map(|r| r.time_offset_s).sum::<f64>() / s.radars.len() as f64;
    let mut n = 0;
    let mut worst = 0.0f64;
    for l in &res.latency {
        let a = sim
            .aircraft
            .iter()
            .find(|a| a.address == l.address)
            .unwrap();
        let err = l.latency_s - (a.latency_s - mean_dt);
        worst = worst.max(err.abs());
        n += 1;
    }
    eprintln!("{n} aircraft, worst UL error {:.3} ms", worst * 1e3);
    assert!(n >= 30);
    assert!(worst < 1e-3, "worst UL error {worst} s");
}

#[test]
fn positive_latency_means_the_report_lies_behind() {
    // the turn preset's aircraft has UL = +0.35 s: its ADS-B positions trail the truth
    // along track, and the estimator reports a positive UL
    let s = Scenario::load("turn").unwrap();
    let sim = Simulation::run(&s).unwrap();
    let a = sim.aircraft.iter().find(|a| a.adsb).unwrap();
    assert!(a.latency_s > 0.0);
    let mut mean_along = 0.0;
    let mut n = 0.0;
    for r in sim.adsb_reports.iter().filter(|r| r.aircraft == a.index) {
        let st = a.trajectory.state(r.t_report_s).unwrap();
        let (along, _) = survfuse::estimate::cv::to_along_cross(
            st.track_rad,
            r.plane.x_m - st.position.x_m,
            r.plane.y_m - st.position.y_m,
        );
        mean_along += along;
        n += 1.0;
    }
    mean_along /= n;
    assert!(
        mean_along < -0.9 * a.latency_s * 200.0,
        "reports should trail the aircraft: mean along {mean_along}"
    );
    let reps = exact_reports(&sim);
    let res = pipeline::full(&reps, &ChainParams::default(), &AdsbParams::default());
    let l = res.latency.iter().find(|l| l.address == a.address).unwrap();
    assert!(l.latency_s > 0.25, "UL {}", l.latency_s);
}

#[test]
fn thesis_preset_latency_and_references_against_truth() {
    let s = Scenario::load("thesis").unwrap();
    let dir = common::scratch("latency-thesis");
    let sim = Simulation::run(&s).unwrap();
    sim.write(&dir).unwrap();
    let truth = survfuse::sim::truth::Truth::load(&dir.join("truth.jsonl")).unwrap();
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let reps = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let res = pipeline::full(&reps, &ChainParams::default(), &AdsbParams::default());
    let rows = eval::aircraft_latencies(&res.latency, Some(&truth));
    let long: Vec<_> = rows.iter().filter(|r| r.coverage_s >= 600.0).collect();
    let rms =
        (long.iter().map(|r| r.error_s.unwrap().powi(2)).sum::<f64>() / long.len() as f64).sqrt();
    let z = (long
        .iter()
        .map(|r| (r.error_s.unwrap() / r.sigma_s).powi(2))
        .sum::<f64>()
        / long.len() as f64)
        .sqrt();
    eprintln!(
        "UL: {} aircraft with ≥ 10 min, RMS error {:.1} ms, RMS of error/σ {z:.2}",
        long.len(),
        rms * 1e3
    );
    assert!(long.len() >= 30);
    // measured: 15.8 ms, above a 10 ms wish: the errors are those the data allow (the UL's
    // Cramér–Rao bound on this preset is about 12 ms RMS, `survfuse montecarlo`)
    assert!(rms < 0.020, "UL RMS {rms}");
    assert!(z < 1.6, "UL errors are {z} σ: σ is too optimistic");
    let errs = eval::reference_errors(&res.references, &truth, &s.plane(), &EvalParams::default());
    let n = errs[&(ErrorModel::Nacp, false)];
    let l = errs[&(ErrorModel::Latency, false)];
    let ls = errs[&(ErrorModel::Latency, true)];
    eprintln!(
        "turns: RMS along NACp {:.1} m, latency {:.1} m (smoother {:.1}); lag {:.1} → {:.1} m; overall horizontal RMS latency {:.1} m (smoother {:.1})",
        n.turn.rms_along_m,
        l.turn.rms_along_m,
        ls.turn.rms_along_m,
        n.turn.mean_along_m,
        l.turn.mean_along_m,
        l.all.rms_horizontal_m,
        ls.all.rms_horizontal_m
    );
    assert!(n.turn.n > 1000 && l.turn.n > 1000);
    assert!(l.turn.rms_along_m <= 0.5 * n.turn.rms_along_m);
    assert!(l.all.rms_horizontal_m <= 20.0);
    assert!(
        ls.all.rms_horizontal_m < l.all.rms_horizontal_m,
        "the smoother improves on the filter"
    );
    assert!(
        n.turn.mean_along_m < -10.0 && l.turn.mean_along_m.abs() < 5.0,
        "NACp lags in turns, latency does not"
    );
}

#[test]
fn eval_cli_tables_json_and_plots() {
    let dir = common::scratch("eval-cli");
    let sim = common::simulate(&dir, "turn");
    let out = common::run_ok(
        common::eval_cmd(&sim, "asterix.ast")
            .arg("--json")
            .arg(dir.join("eval.json"))
            .arg("--plots")
            .arg(dir.join("plots")),
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Verdict:"), "{text}");
    let v = common::read_results(&dir.join("eval.json"));
    let lat = &v.latency;
    assert_eq!(lat.len(), 1);
    assert_eq!(lat[0].target.to_string(), "3C65A1");
    assert!(lat[0].latency_s.is_finite() && lat[0].truth_s.is_some() && lat[0].error_s.is_some());
    // the bound beside σ: positive, and no larger than the σ the filter claims
    let crlb = lat[0].crlb_s.unwrap();
    assert!(crlb > 0.0 && crlb <= 1.05 * lat[0].sigma_s, "{:?}", lat[0]);
    let b = v.radar_bias.as_ref().unwrap();
    assert!(b.radars[0].terms[0].crlb.unwrap() > 0.0);
    assert_eq!(b.radars.iter().map(|r| r.terms.len()).sum::<usize>(), 12);
    let errs = &v.references.as_ref().unwrap().errors;
    for k in survfuse::results::ReferenceKind::ALL {
        let e = &errs[&k];
        for part in [&e.straight, &e.turn] {
            for x in [
                part.rms_along_m,
                part.rms_cross_m,
                part.rms_horizontal_m,
                part.mean_along_m,
            ] {
                assert!(x.is_finite(), "{k}: {part:?}");
            }
        }
    }
    // the NACp reference lags in the turn, the latency one does not
    assert!(errs[&"nacp".parse().unwrap()].turn.mean_along_m < -40.0);
    assert!(errs[&"latency".parse().unwrap()].turn.mean_along_m.abs() < 15.0);
    for f in [
        "turn_closeup.png",
        "latency_vs_truth.png",
        "along_track_error.png",
    ] {
        let p = dir.join("plots").join(f);
        let bytes = std::fs::read(&p).unwrap();
        assert!(bytes.len() > 10_000 && bytes.starts_with(b"\x89PNG"), "{f}");
    }
}

/// `eval --max-section-s` cuts long straights shorter, as the association node's
/// `max_duration_s` does: on the thesis feed more sections from the same reports, the ULs'
/// Cramér–Rao bound no lower (each section has trajectory parameters of its own; measured:
/// 131 → 187 sections, RMS bound 12.4 → 12.8 ms at 300 s), and a value below the shortest
/// section kept is refused by name.
#[test]
fn eval_cuts_straights_at_the_longest_section_asked_for() {
    let dir = common::scratch("eval-max-section");
    let sim = common::simulate(&dir, "thesis");
    let eval = |extra: &[&str], json: &str| -> survfuse::results::Results {
        common::run_ok(
            common::eval_cmd(&sim, "asterix.ast")
                .arg("--no-tracker")
                .arg("--json")
                .arg(dir.join(json))
                .args(extra),
        );
        common::read_results(&dir.join(json))
    };
    let bound = |v: &survfuse::results::Results| -> f64 {
        let l = &v.latency;
        let ms: f64 = l.iter().map(|x| x.crlb_s.unwrap().powi(2)).sum::<f64>() / l.len() as f64;
        ms.sqrt()
    };
    let (long, short) = (
        eval(&[], "600.json"),
        eval(&["--max-section-s", "300"], "300.json"),
    );
    let counts = |v: &survfuse::results::Results| v.counts.clone().unwrap();
    assert_eq!(counts(&long).reports, counts(&short).reports);
    let n = |v: &survfuse::results::Results| counts(v).segments;
    assert!(
        n(&short) > n(&long) * 5 / 4,
        "{} vs {}",
        n(&short),
        n(&long)
    );
    assert!(
        bound(&short) >= bound(&long) * 0.999,
        "{} vs {} s",
        bound(&short),
        bound(&long)
    );
    let out = std::process::Command::new(common::bin())
        .args(["eval", "--max-section-s", "100", "--input"])
        .arg(sim.join("asterix.ast"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--max-section-s") && err.contains("shortest section kept"),
        "{err}"
    );
}

/// Both methods over 12 seeds of the thesis preset, run once for the tests that judge them.
fn thesis_monte_carlo() -> &'static survfuse::eval::montecarlo::Summary {
    use survfuse::estimate::bias::Combine;
    use survfuse::eval::montecarlo::{self, MonteCarloParams, Summary};
    static RUN: std::sync::OnceLock<Summary> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let p = MonteCarloParams {
            runs: 12,
            first_seed: 101,
            methods: vec![Combine::Information, Combine::Joint],
            ..MonteCarloParams::default()
        };
        let m = montecarlo::run(&Scenario::load("thesis").unwrap(), &p, |_| {}).unwrap();
        eprintln!("{}", montecarlo::table(&m));
        m
    })
}

/// A UL over the seeds is centred (within 3 standard errors of zero and within ±2 ms) and
/// its σ honest (RMS error/σ in 0.8–1.2, 90–99 % within 2σ).
fn assert_centred_and_honest(l: &survfuse::eval::montecarlo::UlStats) {
    assert_eq!(l.run_means_s.len(), 12);
    assert!(l.estimated.n >= 12 * 30, "{} aircraft", l.estimated.n);
    assert!(
        l.mean_of_run_means_s.abs() <= (3.0 * l.standard_error_s).max(0.0005)
            && l.mean_of_run_means_s.abs() <= 0.002,
        "mean UL error {:.2} ± {:.2} ms",
        1e3 * l.mean_of_run_means_s,
        1e3 * l.standard_error_s
    );
    assert!(
        (0.8..=1.2).contains(&l.estimated.rms_normalized)
            && (0.90..=0.99).contains(&l.estimated.within_2_sigma),
        "{:?}",
        l.estimated
    );
}

/// A UL over the seeds at a Cramér–Rao bound: every aircraft has one (`bound_n` of them)
/// and the RMS error is 0.85–1.2 times it (`over_bound`; the bound's RMS `bound_rms_s`).
fn assert_at_bound(
    l: &survfuse::eval::montecarlo::UlStats,
    bound_n: usize,
    over_bound: f64,
    bound_rms_s: f64,
) {
    assert_eq!(bound_n, l.estimated.n);
    assert!(
        (0.85..=1.2).contains(&over_bound),
        "UL RMS error {:.2} ms against a bound of {:.2} ms",
        1e3 * l.estimated.rms_error,
        1e3 * bound_rms_s
    );
}

/// Over 12 seeds of the thesis preset: the UL errors are centred (the +8.3 ms mean of the
/// preset's own seed is that seed's draw, not a bias of the method), σ is honest, and the
/// RMS error is at the Cramér–Rao bound of the method's measurement model.
#[test]
fn ul_errors_are_centred_honest_and_at_the_bound_over_seeds() {
    let l = &thesis_monte_carlo().methods[0].latency;
    assert_centred_and_honest(l);
    // at the bound: every aircraft has one, and no estimator does much better than it
    assert_at_bound(l, l.crlb_n, l.rms_error_over_crlb, l.crlb_rms_s);
    // what the radar biases' estimation error costs: a little, not the bulk
    assert!(l.true_radar_biases.rms_error < l.estimated.rms_error);
    assert!(l.true_radar_biases.rms_error > 0.8 * l.estimated.rms_error);
}

/// The joint estimate over the same seeds, against the Cramér–Rao bounds of its own
/// measurement model at the truth: the UL centred, honest and at its bound; every radar term
/// within 1.3× its bound and σ honest over all terms together (per term, 12 runs are too few
/// to say more); the radar terms 1.5× closer to the truth than the filter's.
#[test]
fn the_joint_estimate_reaches_its_bounds_over_seeds() {
    let m = thesis_monte_carlo();
    let (filter, joint) = (&m.methods[0], &m.methods[1]);
    let l = &joint.latency;
    assert_centred_and_honest(l);
    assert_at_bound(
        l,
        l.crlb_joint_n,
        l.rms_error_over_crlb_joint,
        l.crlb_joint_rms_s,
    );
    // the bound with unknown radar biases is above the one with them known
    assert!(l.crlb_joint_rms_s > l.crlb_joint_known_biases_rms_s);
    assert_eq!(joint.terms.len(), 12);
    let (mut z2, mut r2, mut ratio_f, mut ratio_j) = (0.0, 0.0, 0.0, 0.0);
    for (tj, tf) in joint.terms.iter().zip(&filter.terms) {
        assert_eq!((&tj.sensor, tj.term), (&tf.sensor, tf.term));
        assert!(tj.crlb > 0.0 && tj.crlb == tf.crlb, "{tj:?} {tf:?}");
        z2 += tj.stats.rms_normalized.powi(2);
        r2 += tj.rms_error_over_crlb.powi(2);
        ratio_j += tj.rms_error_over_crlb;
        ratio_f += tf.rms_error_over_crlb;
    }
    let (z, r) = ((z2 / 12.0).sqrt(), (r2 / 12.0).sqrt());
    assert!(
        (0.75..=1.25).contains(&z),
        "RMS error/σ over the radar terms {z:.2}"
    );
    assert!(
        r <= 1.3,
        "radar terms' RMS error / CRLB, RMS over the terms {r:.2}"
    );
    assert!(
        ratio_f > 1.5 * ratio_j,
        "filter {:.2}× its bounds on average, joint {:.2}×",
        ratio_f / 12.0,
        ratio_j / 12.0
    );
}

/// The joint estimate is a sum over sections: the order they come in does not change it,
/// and an aircraft folded into the radar block for good (its UL given out) leaves the radar
/// biases as they were. On the thesis preset's own seed, against truth: its range biases
/// within 3σ, and its UL of every aircraft within 4σ.
#[test]
fn the_joint_estimate_is_order_free_and_folds_aircraft_exactly() {
    use survfuse::estimate::joint::{JointAccumulator, JointParams};
    let s = Scenario::load("thesis").unwrap();
    let sim = Simulation::run(&s).unwrap();
    let truth = survfuse::sim::truth::Truth::of(&s, &sim.aircraft).unwrap();
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let reports = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let res = pipeline::radar_bias(&reports, &ChainParams::default());
    let feed = |order: &mut dyn Iterator<Item = &survfuse::associate::Segment>| {
        let mut acc = JointAccumulator::new(JointParams::default());
        for seg in order {
            acc.add_segment(seg, &res.noise);
        }
        acc
    };
    let fwd = feed(&mut res.segments.iter());
    let rev = feed(&mut res.segments.iter().rev());
    assert_eq!(fwd.sections(), res.segments.len());
    let (a, b) = (fwd.solve_set(), rev.solve_set());
    assert_eq!(a.biases.len(), 2);
    for (x, y) in a.biases.iter().zip(&b.biases) {
        for k in 0..6 {
            let tol = 1e-6 * x.sigma[k];
            assert!((x.estimate[k] - y.estimate[k]).abs() <= tol, "{x:?} {y:?}");
        }
    }
    let uls = fwd.estimates(&a);
    assert!(uls.len() >= 39, "{} aircraft", uls.len());
    let mut folded = fwd.clone();
    for u in &uls {
        folded.remove(&u.key);
    }
    assert!(folded.estimates(&a).is_empty());
    let c = folded.solve_set();
    for (x, y) in a.biases.iter().zip(&c.biases) {
        for k in 0..6 {
            assert!(
                (x.estimate[k] - y.estimate[k]).abs() <= 1e-6 * x.sigma[k]
                    && (x.sigma[k] - y.sigma[k]).abs() <= 1e-6 * x.sigma[k],
                "{x:?} {y:?}"
            );
        }
    }
    // against truth
    let rows = eval::radar_biases(BiasMethod::Joint, &a.biases, Some(&truth));
    for r in rows
        .radars
        .iter()
        .filter_map(|r| r.term(BiasTerm::RangeBias))
    {
        assert!(r.error.unwrap().abs() <= 3.0 * r.sigma, "{r:?}");
    }
    let lrows = eval::aircraft_latencies(&uls, Some(&truth));
    let mut n = 0;
    for r in &lrows {
        if let Some(e) = r.error_s {
            assert!(e.abs() <= 4.0 * r.sigma_s, "{r:?}");
            n += 1;
        }
    }
    assert!(n >= 39, "{n} aircraft with truth");
}

/// In a warm atmosphere (ISA + 20 K: at FL350 pressure altitude is about 700 m below the
/// geometric height) radar plots placed at Mode C taken as height are tens of metres off in
/// ground range, and the radar biases and the UL with them; placed at the geometric height
/// (from each aircraft's ADS-B, else from the atmosphere learned from all of them) they give
/// what a standard atmosphere gives.
#[test]
fn geometric_height_removes_a_warm_atmosphere() {
    let run = |temperature_deviation_k: f64, geometric_height: bool| {
        let mut s = Scenario::load("thesis").unwrap();
        s.atmosphere.temperature_deviation_k = temperature_deviation_k;
        let sim = Simulation::run(&s).unwrap();
        let truth = survfuse::sim::truth::Truth::of(&s, &sim.aircraft).unwrap();
        let mut o = ReportOptions::for_plane(s.plane());
        o.sensors = sim.sensors();
        o.geometric_height = geometric_height;
        let reports =
            pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
        let res = pipeline::full(&reports, &ChainParams::default(), &AdsbParams::default());
        let rows = eval::radar_biases(BiasMethod::Information, &res.bias.sensors, Some(&truth));
        let range: Vec<(f64, f64)> = rows
            .radars
            .iter()
            .filter_map(|r| r.term(BiasTerm::RangeBias))
            .map(|r| (r.error.unwrap(), r.sigma))
            .collect();
        let ul: Vec<f64> = eval::aircraft_latencies(&res.latency, Some(&truth))
            .iter()
            .filter(|r| r.coverage_s >= 600.0)
            .filter_map(|r| r.error_s)
            .collect();
        let ul_rms = (ul.iter().map(|e| e * e).sum::<f64>() / ul.len() as f64).sqrt();
        (range, ul_rms)
    };
    let (std_range, std_ul) = run(0.0, true);
    let (warm_range, warm_ul) = run(20.0, true);
    let (mode_c_range, mode_c_ul) = run(20.0, false);
    eprintln!(
        "range bias errors (m): standard {std_range:?}, warm {warm_range:?}, warm at Mode C {mode_c_range:?}; UL RMS {:.1} / {:.1} / {:.1} ms",
        1e3 * std_ul,
        1e3 * warm_ul,
        1e3 * mode_c_ul
    );
    for (e, s) in &warm_range {
        assert!(e.abs() <= 3.0 * s, "warm, geometric height: {e} m (σ {s})");
    }
    assert!(warm_ul <= 1.1 * std_ul, "{warm_ul} against {std_ul}");
    assert!(
        mode_c_range.iter().any(|(e, s)| e.abs() > 10.0 * s),
        "at Mode C the range biases should be far off: {mode_c_range:?}"
    );
    assert!(mode_c_ul > 2.0 * std_ul, "{mode_c_ul} against {std_ul}");
}

/// The bound shrinks as it must: more ADS-B noise raises it, less lowers it; an aircraft
/// with no ADS-B has none.
#[test]
fn the_ul_bound_follows_the_noise() {
    let mut s = Scenario::load("smoke").unwrap();
    let bound = |s: &Scenario| -> Vec<f64> {
        let sim = Simulation::run(s).unwrap();
        sim.aircraft
            .iter()
            .filter_map(|a| {
                let t0 = a.trajectory.start_s().max(s.start_s());
                let t1 = a.trajectory.end_s().min(t0 + 240.0);
                survfuse::eval::crlb::ul_bound(&sim, a.index, &[(t0 + 60.0, t1)])
            })
            .collect()
    };
    let base = bound(&s);
    assert!(!base.is_empty());
    s.adsb.gnss_sigma_m *= 4.0;
    let noisy = bound(&s);
    assert_eq!(noisy.len(), base.len());
    for (b, n) in base.iter().zip(&noisy) {
        assert!(n > b, "{n} ≤ {b}");
    }
    s.adsb.gnss_correlation_s = 30.0;
    assert!(
        bound(&s).is_empty(),
        "correlated GNSS noise is not modelled"
    );
}

/// `survfuse montecarlo` as a user runs it: the table, the JSON, and clear errors for
/// nonsense.
#[test]
fn montecarlo_cli_table_and_json() {
    let dir = common::scratch("montecarlo-cli");
    let json = dir.join("mc.json");
    let out = common::run_ok(
        std::process::Command::new(common::bin())
            .args(["montecarlo", "--scenario", "thesis", "--runs", "3"])
            .args(["--first-seed", "7", "--method", "information", "--json"])
            .arg(&json),
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("3 runs (seeds 7–9)"), "{text}");
    assert!(text.contains("filter + information fusion"), "{text}");
    assert!(!text.contains("thesis' weighted mean"), "{text}");
    let v = common::read_json(&json);
    assert_eq!(v["seeds"], serde_json::json!([7, 8, 9]));
    let m = &v["methods"][0];
    // two radars × six terms, each over the three runs
    assert_eq!(m["terms"].as_array().unwrap().len(), 12);
    assert!(m["terms"].as_array().unwrap().iter().all(|t| t["n"] == 3));
    let l = &m["latency"];
    assert!(l["estimated"]["n"].as_u64().unwrap() >= 90, "{l}");
    assert!(l["crlb_rms_s"].as_f64().unwrap() > 0.005, "{l}");
    assert!(l["crlb_joint_rms_s"].as_f64().unwrap() > 0.005, "{l}");
    assert!(m["terms"][0]["crlb"].as_f64().unwrap() > 0.0, "{m}");
    for bad in [["--runs", "0"], ["--min-coverage-s", "nan"]] {
        let out = std::process::Command::new(common::bin())
            .arg("montecarlo")
            .args(bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{bad:?}: {err}");
        assert!(err.contains(bad[0]), "{bad:?}: {err}");
    }
}
