//! Monte Carlo consistency of the estimates: one scenario simulated with many seeds, each run
//! through the streaming chain and scored against its own truth.
//!
//! One run's errors say little about a method: on the `thesis` preset's own seed the UL
//! errors of its 39 aircraft average +8.3 ms, which looks like a bias of the method but is
//! that seed's draw (see `tests/latency.rs`). Over many seeds, per method and per term, this
//! gives what a σ must be judged by: the error's mean (a bias shows here) and RMS, the mean σ
//! the method claims, the RMS of error/σ (1 for an honest σ) and the share of runs whose
//! |error| ≤ 2σ (95 % for a Gaussian error with an honest σ).
//!
//! Each run's UL is also re-evaluated with the true radar biases (through the pieces'
//! ∂UL/∂b, [`LatencyEstimate::at`]): the difference between the two rows is what the radar
//! biases' estimation error costs the UL.
//!
//! [`LatencyEstimate::at`]: crate::estimate::latency::LatencyEstimate::at

use serde::Serialize;

use super::{aircraft_latencies, radar_biases, true_biases};
use crate::estimate::bias::BiasTerm;
use crate::estimate::bias::Combine;
use crate::pipeline::{self, AdsbParams, ChainParams};
use crate::report::ReportOptions;
use crate::results::{AircraftLatency, BiasMethod, RadarBiases};
use crate::sim::truth::{Truth, TruthError};
use crate::sim::{Scenario, SimError, Simulation};
use survfuse_asterix::item::DataSourceId;

/// What a Monte Carlo run does.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloParams {
    /// Number of runs.
    pub runs: usize,
    /// Seed of the first run; run i has seed `first_seed + i`.
    pub first_seed: u64,
    /// Aircraft with less ADS-B coverage than this (s) are left out of the UL statistics
    /// (as in `survfuse eval`'s UL summary).
    pub min_coverage_s: f64,
    /// The ways of combining the per-section radar biases to compare.
    pub methods: Vec<Combine>,
    /// Worker threads (runs are independent).
    pub threads: usize,
}

impl Default for MonteCarloParams {
    fn default() -> Self {
        MonteCarloParams {
            runs: 20,
            first_seed: 1,
            min_coverage_s: 600.0,
            methods: vec![Combine::Information, Combine::Thesis, Combine::Joint],
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// Errors of a Monte Carlo run.
#[derive(Debug, thiserror::Error)]
pub enum MonteCarloError {
    /// A run's simulation failed.
    #[error("seed {seed}: {source}")]
    Sim {
        /// Seed.
        seed: u64,
        /// Cause.
        #[source]
        source: SimError,
    },
    /// A run's truth could not be built.
    #[error("seed {seed}: {source}")]
    Truth {
        /// Seed.
        seed: u64,
        /// Cause.
        #[source]
        source: TruthError,
    },
    /// Nothing to do.
    #[error("a Monte Carlo run needs at least one run and one method")]
    Empty,
}

/// Error statistics of one quantity over the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Samples (runs for a radar term; aircraft over all runs for the UL).
    pub n: usize,
    /// Mean error, SI.
    pub mean_error: f64,
    /// RMS error, SI.
    pub rms_error: f64,
    /// Mean σ the method gave, SI.
    pub mean_sigma: f64,
    /// RMS of error/σ (1 when σ is honest).
    pub rms_normalized: f64,
    /// Share of samples with |error| ≤ 2σ.
    pub within_2_sigma: f64,
}

impl ErrorStats {
    /// Statistics of (error, σ) pairs; pairs with a σ that is not positive and finite count
    /// in the error's mean and RMS but not in the normalized figures.
    pub fn of(pairs: &[(f64, f64)]) -> Self {
        let n = pairs.len();
        let nf = n.max(1) as f64;
        let z: Vec<f64> = pairs
            .iter()
            .filter(|(_, s)| s.is_finite() && *s > 0.0)
            .map(|(e, s)| e / s)
            .collect();
        let zn = z.len().max(1) as f64;
        ErrorStats {
            n,
            mean_error: pairs.iter().map(|p| p.0).sum::<f64>() / nf,
            rms_error: (pairs.iter().map(|p| p.0 * p.0).sum::<f64>() / nf).sqrt(),
            mean_sigma: pairs.iter().map(|p| p.1).sum::<f64>() / nf,
            rms_normalized: (z.iter().map(|z| z * z).sum::<f64>() / zn).sqrt(),
            within_2_sigma: z.iter().filter(|z| z.abs() <= 2.0).count() as f64 / zn,
        }
    }
}

/// One radar term over the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermStats {
    /// `SAC/SIC`.
    pub sensor: String,
    /// Term (SI unit in the name).
    pub term: BiasTerm,
    /// Its statistics.
    #[serde(flatten)]
    pub stats: ErrorStats,
    /// RMS over the runs of its Cramér–Rao bound ([`super::crlb::joint_bound`]), SI.
    pub crlb: f64,
    /// RMS error over that (1: the estimate reaches the bound).
    pub rms_error_over_crlb: f64,
}

/// The UL over every aircraft of every run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UlStats {
    /// With the estimated radar biases (what the method gives).
    pub estimated: ErrorStats,
    /// Re-evaluated with the true radar biases (σ: the method's own, so the normalized
    /// figures here are only indicative).
    pub true_radar_biases: ErrorStats,
    /// Aircraft with a Cramér–Rao bound ([`super::crlb`]; radar biases known).
    pub crlb_n: usize,
    /// RMS of those aircraft's bounds, s.
    pub crlb_rms_s: f64,
    /// Those aircraft's RMS error over their RMS bound (1: the estimate reaches the bound).
    pub rms_error_over_crlb: f64,
    /// Aircraft with a bound of the latency model, radar biases unknown
    /// ([`super::crlb::joint_bound`]; the bound for the data as simulated).
    pub crlb_joint_n: usize,
    /// RMS of those bounds, s.
    pub crlb_joint_rms_s: f64,
    /// RMS of the same model's bounds with the radar biases known, s.
    pub crlb_joint_known_biases_rms_s: f64,
    /// Those aircraft's RMS error over their RMS bound (radar biases unknown).
    pub rms_error_over_crlb_joint: f64,
    /// Each run's mean UL error (its aircraft's), s.
    pub run_means_s: Vec<f64>,
    /// Mean of the runs' mean errors, s.
    pub mean_of_run_means_s: f64,
    /// Standard error of that mean (standard deviation of the run means / √runs), s.
    pub standard_error_s: f64,
}

/// One method over the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Its name.
    pub method: &'static str,
    /// Each radar term.
    pub terms: Vec<TermStats>,
    /// The UL.
    pub latency: UlStats,
}

/// The whole Monte Carlo run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Seeds run.
    pub seeds: Vec<u64>,
    /// ADS-B coverage an aircraft needs to count in the UL statistics, s.
    pub min_coverage_s: f64,
    /// Aircraft with a UL and enough coverage, per run.
    pub aircraft_per_run: Vec<usize>,
    /// Per method.
    pub methods: Vec<MethodSummary>,
}

/// The name of a combination method in the tables.
pub fn method_name(c: Combine) -> &'static str {
    match c {
        Combine::Information => "filter + information fusion",
        Combine::Thesis => "filter + thesis' weighted mean",
        Combine::Joint => "joint estimate",
    }
}

/// One run of one method: its radar rows, and (error, σ) of each UL with the estimated and
/// with the true radar biases.
struct RunResult {
    bias: RadarBiases,
    ul: Vec<(f64, f64)>,
    ul_true: Vec<(f64, f64)>,
    /// (error, CRLB) of the aircraft whose bound could be computed.
    ul_crlb: Vec<(f64, f64)>,
    /// (error, bound with radar biases unknown, with them known) of the latency model.
    ul_crlb_joint: Vec<(f64, f64, f64)>,
    /// (sensor, term, bound) of every radar term.
    bias_crlb: Vec<(DataSourceId, BiasTerm, f64)>,
}

fn one_run(
    scenario: &Scenario,
    seed: u64,
    p: &MonteCarloParams,
) -> Result<Vec<RunResult>, MonteCarloError> {
    let mut s = scenario.clone();
    s.seed = seed;
    let sim = Simulation::run(&s).map_err(|source| MonteCarloError::Sim { seed, source })?;
    let truth =
        Truth::of(&s, &sim.aircraft).map_err(|source| MonteCarloError::Truth { seed, source })?;
    let mut o = ReportOptions::for_plane(s.plane());
    o.sensors = sim.sensors();
    let reports = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let truth_biases = true_biases(&truth);
    let mut out = Vec::new();
    // the sections do not depend on the method: one bound per run
    let mut bound: Option<Option<super::crlb::JointBound>> = None;
    for &combine in &p.methods {
        let cp = ChainParams {
            combine,
            ..ChainParams::default()
        };
        let res = pipeline::full(&reports, &cp, &AdsbParams::default());
        let bound =
            bound.get_or_insert_with(|| super::crlb::joint_bound(&truth, &res.bias.segments));
        let rows: Vec<AircraftLatency> = aircraft_latencies(&res.latency, Some(&truth));
        let mut ul = Vec::new();
        let mut ul_true = Vec::new();
        let mut ul_crlb = Vec::new();
        let mut ul_crlb_joint = Vec::new();
        for (row, est) in rows.iter().zip(&res.latency) {
            let (Some(err), Some(t)) = (row.error_s, row.truth_s) else {
                continue;
            };
            if row.coverage_s < p.min_coverage_s {
                continue;
            }
            ul.push((err, row.sigma_s));
            if let Some((u, k)) = bound.as_ref().and_then(|b| b.ul.get(&est.key)) {
                ul_crlb_joint.push((err, *u, *k));
            }
            if let Some(v) = est.at(&truth_biases) {
                ul_true.push((v - t, row.sigma_s));
            }
            let pieces: Vec<(f64, f64)> = est
                .pieces
                .iter()
                .map(|p| (p.t_start_s, p.t_end_s))
                .collect();
            if let Some(b) = super::truth_target(&truth, &est.key)
                .and_then(|t| super::crlb::ul_bound(&sim, t.info.index, &pieces))
            {
                ul_crlb.push((err, b));
            }
        }
        let bias_crlb = bound
            .as_ref()
            .map(|b| {
                b.radars
                    .biases
                    .iter()
                    .flat_map(|r| BiasTerm::ALL.map(|t| (r.sensor, t, r.sigma[t.index()])))
                    .collect()
            })
            .unwrap_or_default();
        out.push(RunResult {
            bias: radar_biases(BiasMethod::from(combine), &res.bias.sensors, Some(&truth)),
            ul,
            ul_true,
            ul_crlb,
            ul_crlb_joint,
            bias_crlb,
        });
    }
    Ok(out)
}

/// Runs `p.runs` seeds of `scenario` (on `p.threads` threads), calling `progress` with the
/// number of runs done after each.
pub fn run(
    scenario: &Scenario,
    p: &MonteCarloParams,
    progress: impl Fn(usize) + Sync,
) -> Result<Summary, MonteCarloError> {
    if p.runs == 0 || p.methods.is_empty() {
        return Err(MonteCarloError::Empty);
    }
    let seeds: Vec<u64> = (0..p.runs as u64)
        .map(|i| p.first_seed.wrapping_add(i))
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::atomic::AtomicUsize::new(0);
    type Slot = std::sync::Mutex<Option<Result<Vec<RunResult>, MonteCarloError>>>;
    let slots: Vec<Slot> = seeds.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|sc| {
        for _ in 0..p.threads.clamp(1, p.runs) {
            sc.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&seed) = seeds.get(i) else { break };
                    let r = one_run(scenario, seed, p);
                    let failed = r.is_err();
                    *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                    if failed {
                        // the others finish their run; nothing new starts
                        next.store(seeds.len(), std::sync::atomic::Ordering::Relaxed);
                    }
                }
            });
        }
    });
    let mut runs = Vec::new();
    for s in slots {
        match s.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(Ok(r)) => runs.push(r),
            Some(Err(e)) => return Err(e),
            None => {}
        }
    }
    let aircraft_per_run = runs.iter().map(|r| r[0].ul.len()).collect();
    let methods = p
        .methods
        .iter()
        .enumerate()
        .map(|(m, &c)| summarize(c, runs.iter().map(|r| &r[m])))
        .collect();
    Ok(Summary {
        scenario: scenario.name.clone(),
        seeds,
        min_coverage_s: p.min_coverage_s,
        aircraft_per_run,
        methods,
    })
}

fn summarize<'a>(c: Combine, runs: impl Iterator<Item = &'a RunResult> + Clone) -> MethodSummary {
    // terms in the order of the first run's rows; a radar a run did not estimate is absent
    // from that run's samples
    let mut keys: Vec<(DataSourceId, BiasTerm)> = Vec::new();
    for r in runs.clone() {
        for b in &r.bias.radars {
            for t in &b.terms {
                if !keys.contains(&(b.sensor, t.term)) {
                    keys.push((b.sensor, t.term));
                }
            }
        }
    }
    let terms = keys
        .into_iter()
        .map(|(sensor, term)| {
            let pairs: Vec<(f64, f64)> = runs
                .clone()
                .filter_map(|r| r.bias.radar(sensor).and_then(|b| b.term(term)))
                .filter_map(|b| b.error.map(|e| (e, b.sigma)))
                .collect();
            let bounds: Vec<f64> = runs
                .clone()
                .flat_map(|r| r.bias_crlb.iter())
                .filter(|b| b.0 == sensor && b.1 == term)
                .map(|b| b.2)
                .collect();
            let stats = ErrorStats::of(&pairs);
            let crlb =
                (bounds.iter().map(|b| b * b).sum::<f64>() / bounds.len().max(1) as f64).sqrt();
            TermStats {
                sensor: sensor.to_string(),
                term,
                rms_error_over_crlb: stats.rms_error / crlb,
                stats,
                crlb: if bounds.is_empty() { f64::NAN } else { crlb },
            }
        })
        .collect();
    let all: Vec<(f64, f64)> = runs.clone().flat_map(|r| r.ul.iter().copied()).collect();
    let all_true: Vec<(f64, f64)> = runs
        .clone()
        .flat_map(|r| r.ul_true.iter().copied())
        .collect();
    let crlb: Vec<(f64, f64)> = runs
        .clone()
        .flat_map(|r| r.ul_crlb.iter().copied())
        .collect();
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
        (s / n.max(1) as f64).sqrt()
    };
    let crlb_rms = rms(&mut crlb.iter().map(|p| p.1));
    let crlb_err_rms = rms(&mut crlb.iter().map(|p| p.0));
    let joint: Vec<(f64, f64, f64)> = runs
        .clone()
        .flat_map(|r| r.ul_crlb_joint.iter().copied())
        .collect();
    let joint_rms = rms(&mut joint.iter().map(|p| p.1));
    let run_means: Vec<f64> = runs
        .filter(|r| !r.ul.is_empty())
        .map(|r| r.ul.iter().map(|p| p.0).sum::<f64>() / r.ul.len() as f64)
        .collect();
    let k = run_means.len() as f64;
    let mean = run_means.iter().sum::<f64>() / k.max(1.0);
    let sd = if k > 1.0 {
        (run_means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    MethodSummary {
        method: method_name(c),
        terms,
        latency: UlStats {
            estimated: ErrorStats::of(&all),
            true_radar_biases: ErrorStats::of(&all_true),
            crlb_n: crlb.len(),
            crlb_rms_s: crlb_rms,
            rms_error_over_crlb: crlb_err_rms / crlb_rms,
            crlb_joint_n: joint.len(),
            crlb_joint_rms_s: joint_rms,
            crlb_joint_known_biases_rms_s: rms(&mut joint.iter().map(|p| p.2)),
            rms_error_over_crlb_joint: rms(&mut joint.iter().map(|p| p.0)) / joint_rms,
            mean_of_run_means_s: mean,
            standard_error_s: sd / k.sqrt(),
            run_means_s: run_means,
        },
    }
}

/// The tables `survfuse montecarlo` prints.
pub fn table(s: &Summary) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let (lo, hi) = (
        s.seeds.first().copied().unwrap_or(0),
        s.seeds.last().copied().unwrap_or(0),
    );
    let n_ac: usize = s.aircraft_per_run.iter().sum();
    let _ = writeln!(
        t,
        "Monte Carlo: scenario '{}', {} runs (seeds {lo}–{hi}), {n_ac} aircraft with a UL and ≥ {:.0} s of ADS-B",
        s.scenario,
        s.seeds.len(),
        s.min_coverage_s
    );
    for m in &s.methods {
        let _ = writeln!(t, "\n{}", m.method);
        let _ = writeln!(
            t,
            "  {:<8} {:<22} {:>5} {:>11} {:>10} {:>10} {:>9} {:>7} {:>10} {:>8}  unit",
            "sensor",
            "term",
            "n",
            "mean error",
            "RMS error",
            "mean σ",
            "RMS e/σ",
            "≤ 2σ",
            "CRLB",
            "RMS/CRLB"
        );
        let row = |t: &mut String,
                   sensor: &str,
                   term: &str,
                   st: &ErrorStats,
                   crlb: f64,
                   unit_of: BiasTerm| {
            let u = |v: f64| super::display_unit(unit_of, v);
            let _ = writeln!(
                t,
                "  {:<8} {:<22} {:>5} {:>11.4} {:>10.4} {:>10.4} {:>9.2} {:>6.0} % {:>10.4} {:>8.2}  {}",
                sensor,
                term,
                st.n,
                u(st.mean_error).0,
                u(st.rms_error).0,
                u(st.mean_sigma).0,
                st.rms_normalized,
                100.0 * st.within_2_sigma,
                u(crlb).0,
                st.rms_error / crlb,
                u(0.0).1
            );
        };
        for ts in &m.terms {
            row(
                &mut t,
                &ts.sensor,
                ts.term.name(),
                &ts.stats,
                ts.crlb,
                ts.term,
            );
        }
        let l = &m.latency;
        row(
            &mut t,
            "ADS-B",
            "UL",
            &l.estimated,
            l.crlb_joint_rms_s,
            BiasTerm::TimeOffset,
        );
        row(
            &mut t,
            "ADS-B",
            "UL, true radar biases",
            &l.true_radar_biases,
            l.crlb_joint_known_biases_rms_s,
            BiasTerm::TimeOffset,
        );
        let _ = writeln!(
            t,
            "  UL Cramér–Rao bound, latency model, {} aircraft: RMS {:.2} ms with the radar biases unknown, {:.2} ms with them known",
            l.crlb_joint_n,
            1e3 * l.crlb_joint_rms_s,
            1e3 * l.crlb_joint_known_biases_rms_s,
        );
        let _ = writeln!(
            t,
            "  UL Cramér–Rao bound of the filter's offset model (radar biases known), {} aircraft: RMS {:.2} ms; their RMS error is {:.2}× it",
            l.crlb_n,
            1e3 * l.crlb_rms_s,
            l.rms_error_over_crlb
        );
        let _ = writeln!(
            t,
            "  runs' mean UL error: {:+.2} ± {:.2} ms (mean ± standard error over {} runs; the runs' means range {:+.1} to {:+.1} ms)",
            1e3 * l.mean_of_run_means_s,
            1e3 * l.standard_error_s,
            l.run_means_s.len(),
            1e3 * l.run_means_s.iter().copied().fold(f64::INFINITY, f64::min),
            1e3 * l
                .run_means_s
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
        );
    }
    let _ = writeln!(
        t,
        "\nn: runs (radar terms) or aircraft over all runs (UL); RMS e/σ is 1 and ≤ 2σ about 95 % when σ is honest; CRLB: RMS of the Cramér–Rao bounds of the latency model at the truth (radar biases unknown; for the UL row with true radar biases, known); time offsets and UL relative to the radars' mean clock"
    );
    t
}
