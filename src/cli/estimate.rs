//! `survfuse estimate`: decode, associate, segment, estimate radar noise and biases; print
//! the sensor biases (with truth when given) and write them as JSON.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;

use super::Outcome;
use super::input::InputArgs;
use survfuse::estimate::bias::{self, AdsbBias, Combine};
use survfuse::eval::{TIME_CONVENTION, bias_rows, bias_table};
use survfuse::pipeline::{self, ChainParams};
use survfuse::report::ReportOptions;

/// ADS-B bias model of the referenced variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AdsbBiasArg {
    /// Two terms, x and y (the thesis' H_b = I₂).
    Offset,
    /// One term, the latency (H_b = −v).
    Latency,
}

/// Arguments of `survfuse estimate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: InputArgs,
    /// Write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// ADS-B bias model of the ADS-B-referenced variant.
    #[arg(long, value_enum, default_value_t = AdsbBiasArg::Offset)]
    pub adsb_bias: AdsbBiasArg,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let input = args.input.load()?;
    let mut options = ReportOptions::for_plane(input.plane);
    options.sensors = input.sensors.clone();
    let reps = pipeline::reports(input.datagrams.iter().map(|d| d.as_slice()), options);
    let truth = input.truth.as_ref();
    let p = ChainParams {
        combine: Combine::Information,
        ..Default::default()
    };
    let res = pipeline::radar_bias(&reps.reports, &p);
    let thesis_mean = bias::combine(&res.trajectories, Combine::Thesis);
    let mut pr = p.clone();
    pr.bias.use_adsb = true;
    pr.bias.adsb_bias = match args.adsb_bias {
        AdsbBiasArg::Offset => AdsbBias::Offset,
        AdsbBiasArg::Latency => AdsbBias::Latency,
    };
    let referenced: Vec<_> = res
        .segments
        .iter()
        .filter_map(|s| bias::estimate_trajectory(s, &res.noise, &pr.bias))
        .collect();
    let referenced_bias = bias::combine(&referenced, Combine::Information);

    let n_radar = reps.reports.iter().filter(|r| r.is_radar()).count();
    println!(
        "{}: {} reports ({} radar, {} ADS-B), {} tracks, {} straight sections, {} trajectory estimates",
        args.input.input.display(),
        reps.reports.len(),
        n_radar,
        reps.reports.len() - n_radar,
        res.tracks.len(),
        res.segments.len(),
        res.trajectories.len()
    );
    let lost: Vec<String> = reps
        .rejected
        .iter()
        .filter(|(k, _)| k.name() != "service_message")
        .map(|(k, n)| format!("{} {n}", k.name()))
        .collect();
    println!(
        "association: {} by address, {} by Mode 3/A, {} unassociated; rejected reports: {}",
        res.association.by_address,
        res.association.by_mode_3a,
        res.association.unassociated,
        if lost.is_empty() {
            "none".to_string()
        } else {
            lost.join(", ")
        }
    );
    for id in &reps.radars_without_position {
        println!(
            "radar {id}: no position known (no --sensors entry, no CAT034 I120): its plots were not used"
        );
    }
    for (id, n) in &res.noise {
        println!(
            "radar noise {id}: σ range {:.2} m, σ azimuth {:.4}°, from {} plot residuals",
            n.sigma_range_m,
            n.sigma_azimuth_rad.to_degrees(),
            n.samples
        );
    }
    let rows = bias_rows(&res.sensors, truth);
    let rows_thesis = bias_rows(&thesis_mean, truth);
    let rows_ref = bias_rows(&referenced_bias, truth);
    println!();
    print!(
        "{}",
        bias_table(
            "Radar biases — thesis filter (radars only), information-form fusion over trajectories",
            &rows
        )
    );
    println!();
    print!(
        "{}",
        bias_table(
            "Radar biases — thesis filter (radars only), the thesis' per-term weighted mean (3.46)",
            &rows_thesis
        )
    );
    println!();
    print!(
        "{}",
        bias_table(
            "Radar biases — ADS-B-referenced filter (radars + ADS-B with its own bias terms)",
            &rows_ref
        )
    );
    println!("\n{TIME_CONVENTION}");

    if let Some(path) = &args.json {
        let doc = json!({
            "input": args.input.input.display().to_string(),
            "convention": TIME_CONVENTION,
            "method": "bias-augmented Kalman filter per straight section, radars only; information-form fusion over trajectories",
            "radar_bias": rows,
            "radar_bias_thesis_weighted_mean": rows_thesis,
            "radar_bias_adsb_referenced": rows_ref,
            "radar_noise": res.noise.iter().map(|(id, n)| json!({"sensor": id.to_string(), "sigma_range_m": n.sigma_range_m, "sigma_azimuth_rad": n.sigma_azimuth_rad, "samples": n.samples})).collect::<Vec<_>>(),
            "counts": {
                "reports": reps.reports.len(),
                "radar_reports": n_radar,
                "tracks": res.tracks.len(),
                "segments": res.segments.len(),
                "trajectories": res.trajectories.len(),
                "by_address": res.association.by_address,
                "by_mode_3a": res.association.by_mode_3a,
                "unassociated": res.association.unassociated,
            },
            "rejected": reps.rejected.iter().map(|(k, n)| (k.name().to_string(), *n)).collect::<std::collections::BTreeMap<_, _>>(),
        });
        std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let lost_data = reps.decode.errors_total() > 0
        || input.source.lost_data()
        || !reps.radars_without_position.is_empty();
    Ok(if lost_data {
        Outcome::LostData
    } else {
        Outcome::Ok
    })
}
