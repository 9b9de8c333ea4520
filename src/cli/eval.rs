//! `survfuse eval`: the whole chain — radar biases, UL per aircraft, reference trajectories
//! with both ADS-B error models — with three tables against truth, a verdict, JSON and PNGs.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;

use super::Outcome;
use super::input::InputArgs;
use survfuse::estimate::reference::ErrorModel;
use survfuse::eval::{
    self, EvalParams, ReferenceErrors, TIME_CONVENTION, bias_rows, bias_table, latency_rows,
};
use survfuse::pipeline::{self, AdsbParams, ChainParams};
use survfuse::report::ReportOptions;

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
        "Reference trajectories against truth (aircraft with ADS-B; m)"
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

/// Runs the chain and builds the report.
pub fn evaluate(args: &Args) -> anyhow::Result<Evaluation> {
    use std::fmt::Write as _;
    let input = args.input.load()?;
    let mut options = ReportOptions::for_plane(input.plane);
    options.sensors = input.sensors.clone();
    let reps = pipeline::reports(input.datagrams.iter().map(|d| d.as_slice()), options);
    let mut a = AdsbParams::default();
    a.reference.sigma_accel_mps2 = args.reference_sigma_accel;
    let res = pipeline::full(&reps.reports, &ChainParams::default(), &a);
    let truth = input.truth.as_ref();
    let mut text = String::new();
    let n_radar = reps.reports.iter().filter(|r| r.is_radar()).count();
    let _ = writeln!(
        text,
        "{}: {} reports ({} radar, {} ADS-B), {} tracks, {} straight sections",
        args.input.input.display(),
        reps.reports.len(),
        n_radar,
        reps.reports.len() - n_radar,
        res.bias.tracks.len(),
        res.bias.segments.len()
    );
    for id in &reps.radars_without_position {
        let _ = writeln!(
            text,
            "radar {id}: no position known (no --sensors entry, no CAT034 I120): its plots were not used"
        );
    }
    let _ = writeln!(text);
    let brows = bias_rows(&res.bias.sensors, truth);
    text += &bias_table(
        "1. Radar biases (bias-augmented filter per straight section, radars only; information-form fusion)",
        &brows,
    );
    let _ = writeln!(text, "   {TIME_CONVENTION}");
    let _ = writeln!(text);

    let lrows = latency_rows(&res.latency, truth);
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
    if let Some(rms) = ul_rms {
        let _ = writeln!(
            text,
            "  UL error RMS over the {} aircraft with ≥ 10 min of coverage: {:.1} ms",
            long.len(),
            rms * 1e3
        );
    }
    let _ = writeln!(text);

    let mut verdict = String::new();
    let mut errs_json = serde_json::Value::Null;
    if let Some(t) = truth {
        let errs = eval::reference_errors(&res.references, t, &input.plane, &EvalParams::default());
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
            "3. Reference trajectories: {} built (NACp and latency models, filter and smoother); no truth to compare with.",
            res.references.len()
        );
    }
    if !verdict.is_empty() {
        let _ = writeln!(text, "\n{verdict}");
    }

    let mut plots = Vec::new();
    if let (Some(dir), Some(t)) = (&args.plots, truth) {
        plots =
            eval::plots::write_all(dir, t, &input.plane, &res.references, &reps.reports, &lrows)?;
    }
    let json = json!({
        "input": args.input.input.display().to_string(),
        "convention": TIME_CONVENTION,
        "radar_bias": brows,
        "latency": lrows,
        "latency_error_rms_s": ul_rms,
        "reference": errs_json,
        "verdict": verdict,
        "counts": {
            "reports": reps.reports.len(),
            "tracks": res.bias.tracks.len(),
            "segments": res.bias.segments.len(),
            "reference_trajectories": res.references.len(),
        },
    });
    let lost_data = reps.decode.errors_total() > 0
        || input.source.lost_data()
        || !reps.radars_without_position.is_empty();
    Ok(Evaluation {
        text,
        json,
        plots,
        lost_data,
    })
}
