//! Gross faults in the data (the simulator's `faults:` block): 1 % of radar plots jump by
//! 1 NM in range or 1° in azimuth, 0.1 % of records carry a wrong Mode S address, 1 % are
//! sent twice, 0.1 % have their time stamp 30 s back, 1 % of ADS-B reports say zero ground
//! speed — on the `thesis` preset, starting 30 min before midnight so that the feed also
//! rolls over. Nothing becomes NaN, every copy and every late report is counted, the joint
//! estimate and the reference trajectories come out as from the clean feed.

use survfuse::estimate::bias::Combine;
use survfuse::estimate::reference::ErrorModel;
use survfuse::eval::{self, EvalParams};
use survfuse::pipeline::{self, AdsbParams, ChainParams};
use survfuse::report::{Reject, ReportOptions};
use survfuse::sim::{Scenario, Simulation};

struct Run {
    biases: survfuse::results::RadarBiases,
    ul_rms: f64,
    reference_rms: f64,
    records: u64,
    duplicates: u64,
}

fn run(faulty: bool, combine: Combine) -> Run {
    let mut s = Scenario::load("thesis").unwrap();
    s.start_time_of_day_s = 86_400.0 - 1800.0;
    if faulty {
        let f = &mut s.faults;
        f.plot_jump_probability = 0.01;
        f.wrong_address_probability = 0.001;
        f.duplicate_probability = 0.01;
        f.time_back_probability = 0.001;
        f.zero_ground_speed_probability = 0.01;
    }
    let sim = Simulation::run(&s).unwrap();
    let truth = survfuse::sim::truth::Truth::of(&s, &sim.aircraft).unwrap();
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let rep = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o);
    let cp = ChainParams {
        combine,
        ..ChainParams::default()
    };
    let res = pipeline::full(&rep.reports, &cp, &AdsbParams::default());
    let biases = eval::radar_biases(combine.into(), &res.bias.sensors, Some(&truth));
    for b in biases.radars.iter().flat_map(|r| &r.terms) {
        assert!(b.estimate.is_finite() && b.sigma.is_finite(), "{b:?}");
    }
    let ul: Vec<f64> = eval::aircraft_latencies(&res.latency, Some(&truth))
        .iter()
        .filter(|r| r.coverage_s >= 600.0)
        .map(|r| {
            assert!(r.latency_s.is_finite() && r.sigma_s.is_finite(), "{r:?}");
            r.error_s.unwrap()
        })
        .collect();
    assert!(ul.len() >= 39, "{} aircraft", ul.len());
    let errs = eval::reference_errors(&res.references, &truth, &s.plane(), &EvalParams::default());
    let r = errs[&(ErrorModel::Latency, false)].all;
    assert!(r.rms_horizontal_m.is_finite() && r.n > 70_000, "{r:?}");
    Run {
        biases,
        ul_rms: (ul.iter().map(|e| e * e).sum::<f64>() / ul.len() as f64).sqrt(),
        reference_rms: r.rms_horizontal_m,
        records: rep.decode.records.iter().sum(),
        duplicates: rep.rejected.get(&Reject::Duplicate).copied().unwrap_or(0),
    }
}

#[test]
fn gross_faults_leave_the_joint_estimate_and_the_references_as_they_were() {
    let (clean, faulty) = (run(false, Combine::Joint), run(true, Combine::Joint));
    eprintln!(
        "joint: UL RMS {:.1} → {:.1} ms, reference {:.2} → {:.2} m, {} duplicates of {} records",
        1e3 * clean.ul_rms,
        1e3 * faulty.ul_rms,
        clean.reference_rms,
        faulty.reference_rms,
        faulty.duplicates,
        faulty.records
    );
    assert_eq!(clean.duplicates, 0);
    // about 1 % of the records, each counted
    let share = faulty.duplicates as f64 / faulty.records as f64;
    assert!((0.007..0.013).contains(&share), "{share}");
    assert_eq!(clean.biases.radars.len(), faulty.biases.radars.len());
    for (rc, rf) in clean.biases.radars.iter().zip(&faulty.biases.radars) {
        assert_eq!(rc.sensor, rf.sensor);
        for (c, f) in rc.terms.iter().zip(&rf.terms) {
            assert_eq!(c.term, f.term);
            assert!(
                (c.estimate - f.estimate).abs() <= 0.5 * c.sigma,
                "{} {}: {} → {} (σ {})",
                rc.sensor,
                c.term,
                c.estimate,
                f.estimate,
                c.sigma
            );
        }
    }
    assert!(faulty.ul_rms <= 1.1 * clean.ul_rms);
    assert!(faulty.reference_rms <= 1.15 * clean.reference_rms);
    // the thesis' filter chain is less robust (its UL rests on radar biases the jumps pull):
    // finite, and within 1.5× of its clean UL
    let (fc, ff) = (
        run(false, Combine::Information),
        run(true, Combine::Information),
    );
    eprintln!(
        "filter: UL RMS {:.1} → {:.1} ms",
        1e3 * fc.ul_rms,
        1e3 * ff.ul_rms
    );
    assert!(ff.ul_rms <= 1.5 * fc.ul_rms);
}
