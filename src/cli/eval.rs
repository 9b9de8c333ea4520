//! `survfuse eval`: the whole chain — radar biases, UL per aircraft, reference trajectories
//! with both ADS-B error models — with three tables against truth, a verdict, JSON and PNGs.
//!
//! The input is read once, as a stream, through the same streaming core the nodes run:
//! reference trajectories are scored against truth as each track piece's come out, so memory
//! does not grow with the input.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;

use super::Outcome;
use super::input::InputArgs;
use survfuse::estimate::bias::{BiasParams, Combine};
use survfuse::estimate::latency::LatencyEstimate;
use survfuse::estimate::reference::{ErrorModel, ReferenceParams};
use survfuse::eval::{
    self, EvalParams, ReferenceDigest, ReferenceErrors, ReferenceScorer, TIME_CONVENTION,
    bias_rows, bias_table, latency_rows,
};
use survfuse::stream::stages::AdsbParams;
use survfuse::stream::{AdsbOutput, Chain, ChainOutput, StreamParams, TrackEvent};

/// Arguments of `survfuse eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: InputArgs,
    /// Write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write PNG plots into this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Acceleration σ of the reference trajectories' CV model, m/s².
    #[arg(long, default_value_t = 6.0)]
    pub reference_sigma_accel: f64,
}

/// What `eval` computed, for the demo to reuse.
pub struct Evaluation {
    pub text: String,
    pub json: serde_json::Value,
    pub plots: Vec<PathBuf>,
    pub lost_data: bool,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let e = evaluate(&args)?;
    print!("{}", e.text);
    if let Some(p) = &args.json {
        std::fs::write(p, serde_json::to_string_pretty(&e.json)? + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
    }
    for p in &e.plots {
        println!("plot: {}", p.display());
    }
    Ok(if e.lost_data {
        Outcome::LostData
    } else {
        Outcome::Ok
    })
}

fn stats_json(e: &ReferenceErrors) -> serde_json::Value {
    json!({"straight": e.straight, "turn": e.turn, "all": e.all})
}

/// The table of reference errors.
pub fn reference_table(
    errs: &std::collections::BTreeMap<(ErrorModel, bool), ReferenceErrors>,
) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "3. Reference trajectories against truth (aircraft with ADS-B; m)"
    );
    let _ = writeln!(
        t,
        "  {:<10} {:<9} {:<8} {:>7} {:>10} {:>10} {:>10} {:>13}",
        "model", "variant", "part", "points", "RMS along", "RMS cross", "RMS horiz", "mean along"
    );
    for smoothed in [false, true] {
        for m in [ErrorModel::Nacp, ErrorModel::Latency] {
            let Some(e) = errs.get(&(m, smoothed)) else {
                continue;
            };
            for (part, s) in [
                ("straight", &e.straight),
                ("turn", &e.turn),
                ("all", &e.all),
            ] {
                let _ = writeln!(
                    t,
                    "  {:<10} {:<9} {:<8} {:>7} {:>10.2} {:>10.2} {:>10.2} {:>13.2}",
                    m.name(),
                    if smoothed { "smoother" } else { "filter" },
                    part,
                    s.n,
                    s.rms_along_m,
                    s.rms_cross_m,
                    s.rms_horizontal_m,
                    s.mean_along_m
                );
            }
        }
    }
    t
}

/// Runs the chain on the input and builds the report.
pub fn evaluate(args: &Args) -> anyhow::Result<Evaluation> {
    use std::fmt::Write as _;
    let input = args.input.open()?;
    let truth = input.truth.as_ref();
    let ap = AdsbParams {
        reference: ReferenceParams {
            sigma_accel_mps2: args.reference_sigma_accel,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut chain = Chain::new(
        StreamParams::default(),
        BiasParams::default(),
        Combine::Information,
        ap,
    );
    let mut scorer = truth.map(|t| ReferenceScorer::new(t, &input.plane, &EvalParams::default()));
    let mut picker = match (&args.plots, truth) {
        (Some(_), Some(t)) => Some(eval::plots::PlotPicker::new(t)),
        _ => None,
    };
    let mut digest = ReferenceDigest::default();
    let mut finals: Vec<LatencyEstimate> = Vec::new();
    let mut on = |o: ChainOutput<'_>| match o {
        ChainOutput::Event(TrackEvent::Piece { piece, .. }) => {
            if let Some(p) = picker.as_mut() {
                p.on_piece(piece);
            }
        }
        ChainOutput::Adsb(AdsbOutput::Reference(r)) => {
            digest.add(r);
            if let Some(s) = scorer.as_mut() {
                s.add(r);
            }
            if let Some(p) = picker.as_mut() {
                p.on_reference(r);
            }
        }
        ChainOutput::Adsb(AdsbOutput::Latency {
            estimate,
            final_estimate: true,
        }) => finals.push(estimate.clone()),
        _ => {}
    };
    let read = input.read(|r| chain.push(r, &mut on))?;
    chain.finish(&mut on);
    let stats = chain.track.stats();
    let biases = chain.bias.biases().to_vec();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: {} reports ({} radar, {} ADS-B), {} tracks, {} straight sections, {} track pieces (system plane: {})",
        args.input.input.display(),
        read.reports,
        read.radar_reports,
        read.reports - read.radar_reports,
        stats.tracks,
        stats.sections,
        stats.pieces,
        input.plane_from
    );
    for id in &read.radars_without_position {
        let _ = writeln!(
            text,
            "radar {id}: no position known (no --sensors entry, no CAT034 I120): its plots were not used"
        );
    }
    let _ = writeln!(text);
    let brows = bias_rows(&biases, truth);
    text += &bias_table(
        "1. Radar biases (bias-augmented filter per straight section, radars only; information-form fusion)",
        &brows,
    );
    let _ = writeln!(text, "   {TIME_CONVENTION}");
    let _ = writeln!(text);

    let lrows = latency_rows(&finals, truth);
    let _ = writeln!(
        text,
        "2. ADS-B uncompensated latency per aircraft (UL > 0: reported position behind the aircraft; relative to the radars' mean clock)"
    );
    let _ = write!(
        text,
        "  {:<8} {:<9} {:>10} {:>8} {:>9}",
        "address", "callsign", "UL (ms)", "σ (ms)", "cover (s)"
    );
    if truth.is_some() {
        let _ = write!(text, " {:>10} {:>10}", "truth (ms)", "error (ms)");
    }
    let _ = writeln!(text);
    for r in &lrows {
        let _ = write!(
            text,
            "  {:<8} {:<9} {:>10.1} {:>8.1} {:>9.0}",
            r.target_address,
            r.callsign.as_deref().unwrap_or("-"),
            r.estimate_s * 1e3,
            r.sigma_s * 1e3,
            r.coverage_s
        );
        if let (Some(t), Some(e)) = (r.truth_s, r.error_s) {
            let _ = write!(text, " {:>10.1} {:>10.1}", t * 1e3, e * 1e3);
        }
        let _ = writeln!(text);
    }
    let long: Vec<&eval::LatencyRow> = lrows
        .iter()
        .filter(|r| r.coverage_s >= 600.0 && r.error_s.is_some())
        .collect();
    let ul_rms = (!long.is_empty()).then(|| {
        (long
            .iter()
            .map(|r| r.error_s.unwrap_or(0.0).powi(2))
            .sum::<f64>()
            / long.len() as f64)
            .sqrt()
    });
    let ul_mean = (!long.is_empty())
        .then(|| long.iter().map(|r| r.error_s.unwrap_or(0.0)).sum::<f64>() / long.len() as f64);
    if let (Some(rms), Some(mean)) = (ul_rms, ul_mean) {
        let _ = writeln!(
            text,
            "  UL error over the {} aircraft with ≥ 10 min of coverage: RMS {:.1} ms, mean {:+.1} ms",
            long.len(),
            rms * 1e3,
            mean * 1e3
        );
    }
    let _ = writeln!(text);

    let mut verdict = String::new();
    let mut errs_json = serde_json::Value::Null;
    if let Some(s) = &scorer {
        let errs = s.errors();
        text += &reference_table(&errs);
        let get = |m, s| errs.get(&(m, s)).copied().unwrap_or_default();
        let (n, l) = (
            get(ErrorModel::Nacp, false),
            get(ErrorModel::Latency, false),
        );
        let (ns, ls) = (get(ErrorModel::Nacp, true), get(ErrorModel::Latency, true));
        if n.turn.n > 0 && l.turn.n > 0 {
            let gain = 100.0 * (1.0 - l.turn.rms_along_m / n.turn.rms_along_m);
            verdict = format!(
                "Verdict: in turns the latency model cuts the reference's RMS along-track error by {gain:.0} % ({:.1} → {:.1} m, lag {:.1} → {:.1} m) with the thesis' filter, and to {:.1} m with the RTS smoother; overall horizontal RMS {:.1} m (filter), {:.1} m (smoother).",
                n.turn.rms_along_m,
                l.turn.rms_along_m,
                n.turn.mean_along_m,
                l.turn.mean_along_m,
                ls.turn.rms_along_m,
                l.all.rms_horizontal_m,
                ls.all.rms_horizontal_m
            );
        }
        errs_json = json!({
            "nacp": stats_json(&n),
            "latency": stats_json(&l),
            "nacp_smoothed": stats_json(&ns),
            "latency_smoothed": stats_json(&ls),
            "turn_threshold_rad_s": EvalParams::default().turn_threshold_rad_s,
        });
    } else {
        let _ = writeln!(
            text,
            "3. Reference trajectories: {} built (track pieces × NACp and latency models × filter and smoother); no truth to compare with.",
            digest.trajectories()
        );
    }
    if !verdict.is_empty() {
        let _ = writeln!(text, "\n{verdict}");
    }

    let mut plots = Vec::new();
    if let (Some(dir), Some(t), Some(p)) = (&args.plots, truth, &picker) {
        let (refs, adsb) = p.picked();
        plots = eval::plots::write_all(dir, t, &input.plane, refs, adsb, &lrows)?;
    }
    let json = json!({
        "input": args.input.input.display().to_string(),
        "convention": TIME_CONVENTION,
        "radar_bias": brows,
        "latency": lrows,
        "latency_error_rms_s": ul_rms,
        "latency_error_mean_s": ul_mean,
        "reference": errs_json,
        "reference_digest": digest,
        "verdict": verdict,
        "counts": {
            "reports": read.reports,
            "tracks": stats.tracks,
            "segments": stats.sections,
            "pieces": stats.pieces,
            "reference_trajectories": digest.trajectories(),
            "late_reports": stats.late,
            "peak_reports_held": stats.peak_held,
        },
    });
    let lost_data = read.builder.decoder().stats.errors_total() > 0
        || read.source.lost_data()
        || !read.radars_without_position.is_empty();
    Ok(Evaluation {
        text,
        json,
        plots,
        lost_data,
    })
}
