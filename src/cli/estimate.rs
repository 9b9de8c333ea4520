//! `survfuse estimate`: decode, associate, segment, estimate radar noise and biases; print
//! the sensor biases (with truth when given) and write them as JSON. The input streams
//! through the core's track stage once; four bias stages take its sections side by side
//! (the filter with two combinations, the ADS-B-referenced filter, the joint estimate).

use std::path::PathBuf;

use anyhow::Context;

use super::Outcome;
use super::input::InputArgs;
use survfuse::estimate::bias::{AdsbBias, BiasParams, Combine};
use survfuse::eval::tables::bias_table;
use survfuse::eval::{TIME_CONVENTION, radar_biases};
use survfuse::results::{AssociationCounts, BiasMethod, Counts, RadarNoise, Results};
use survfuse::stream::{BiasStage, StreamParams, TrackStage};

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
    let input = args.input.open()?;
    let truth = input.truth.as_ref();
    let mut track = TrackStage::new(StreamParams::default());
    let mut info = BiasStage::new(BiasParams::default(), Combine::Information);
    let mut thesis = BiasStage::new(BiasParams::default(), Combine::Thesis);
    let referenced_params = BiasParams {
        use_adsb: true,
        adsb_bias: match args.adsb_bias {
            AdsbBiasArg::Offset => AdsbBias::Offset,
            AdsbBiasArg::Latency => AdsbBias::Latency,
        },
        ..Default::default()
    };
    let mut referenced = BiasStage::new(referenced_params, Combine::Information);
    let mut joint = BiasStage::new(BiasParams::default(), Combine::Joint);
    // the Cramér–Rao bounds at the truth, section by section
    let mut bound = truth.and_then(survfuse::eval::crlb::JointBoundAccumulator::new);
    let mut on = |ev: survfuse::stream::TrackEvent| {
        if let (Some(b), Some(t), survfuse::stream::TrackEvent::Section { segment, .. }) =
            (bound.as_mut(), truth, &ev)
        {
            b.add(t, segment);
        }
        info.on_event(&ev);
        thesis.on_event(&ev);
        referenced.on_event(&ev);
        joint.on_event(&ev);
    };
    let read = input.read(|r| track.push(r, &mut on))?;
    track.finish(&mut on);
    let stats = track.stats();
    let noise = track.noise();
    println!(
        "{}: {} reports ({} radar, {} ADS-B), {} tracks, {} straight sections, {} trajectory estimates (system plane: {})",
        args.input.name(),
        read.reports,
        read.radar_reports,
        read.reports - read.radar_reports,
        stats.tracks,
        stats.sections,
        info.trajectories(),
        input.plane_from
    );
    let rejected = &read.builder.rejected;
    let lost = read.builder.rejections();
    let a = &stats.association;
    println!(
        "association: {} by address, {} by Mode 3/A ({} of them joined to a Mode S target), {} unassociated; rejected reports: {}",
        a.by_address,
        a.by_mode_3a,
        a.by_mode_3a_to_address,
        a.unassociated,
        if lost.is_empty() {
            "none".to_string()
        } else {
            lost.join(", ")
        }
    );
    for line in read.line_summary() {
        println!("{line}");
    }
    if let Some(line) = super::input::unplaced_radars(&read.radars_without_position) {
        println!("{line}");
    }
    let (own, regional) = read.builder.geometric_height_plots;
    if own + regional > 0 {
        println!(
            "radar plots at the geometric height: {own} from their aircraft's ADS-B, {regional} from the atmosphere learned from every ADS-B aircraft (--no-geometric-height: at Mode C)"
        );
    }
    for (id, n) in &noise {
        println!(
            "radar noise {id}: σ range {:.2} m, σ azimuth {:.4}°, from {} plot residuals",
            n.sigma_range_m,
            n.sigma_azimuth_rad.to_degrees(),
            n.samples
        );
    }
    let mut rows = radar_biases(BiasMethod::Information, info.biases(), truth);
    let mut rows_thesis = radar_biases(BiasMethod::Thesis, thesis.biases(), truth);
    let mut rows_ref = radar_biases(BiasMethod::AdsbReferenced, referenced.biases(), truth);
    let mut rows_joint = radar_biases(BiasMethod::Joint, joint.biases(), truth);
    if let Some(b) = bound.and_then(|b| b.finish()) {
        for r in [&mut rows, &mut rows_thesis, &mut rows_ref, &mut rows_joint] {
            survfuse::eval::add_bounds(r, &mut [], &b);
        }
    }
    for r in &mut rows.radars {
        r.noise = noise.get(&r.sensor).map(|n| RadarNoise {
            sigma_range_m: n.sigma_range_m,
            sigma_azimuth_rad: n.sigma_azimuth_rad,
            sigma_height_m: None,
            samples: Some(n.samples as u64),
        });
    }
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
    println!();
    print!(
        "{}",
        bias_table(
            "Radar biases — joint estimate (every radar term and every aircraft's UL at once, radar plots and ADS-B)",
            &rows_joint
        )
    );
    println!("\n{TIME_CONVENTION}");

    if let Some(path) = &args.json {
        let doc = Results {
            input: Some(args.input.name()),
            lines: read.line_results(),
            convention: TIME_CONVENTION.into(),
            radar_bias: Some(rows),
            radar_bias_other_methods: vec![rows_thesis, rows_ref, rows_joint],
            counts: Some(Counts {
                reports: read.reports,
                radar_reports: Some(read.radar_reports),
                tracks: stats.tracks,
                segments: stats.sections,
                association: Some(AssociationCounts {
                    by_address: a.by_address,
                    by_mode_3a: a.by_mode_3a,
                    by_mode_3a_to_address: a.by_mode_3a_to_address,
                    unassociated: a.unassociated,
                }),
                rejected: rejected
                    .iter()
                    .map(|(k, n)| (k.name().to_string(), *n))
                    .collect(),
                ..Default::default()
            }),
            ..Default::default()
        };
        std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let lost_data = read.builder.decoder().stats.errors_total() > 0 || read.source.lost_data();
    Ok(if lost_data {
        Outcome::LostData
    } else {
        Outcome::Ok
    })
}
