//! `survfuse viz INPUT --rrd OUT.rrd`: runs the node set in this process on an input and logs
//! everything to Rerun through the `viz` node — an ASTERIX file or pcap goes through the
//! four processing nodes; a bag of processed topics is replayed as it is; a bag of raw
//! packets only (`/asterix/packets`) is replayed into the four nodes.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde_yaml_ng::Value;

use super::Outcome;
use survfuse::launch::NodeSpec;
use survfuse::ros::topics;

/// Arguments of `survfuse viz`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// ASTERIX input (raw file, pcap, pcapng) or a bag (folder or .mcap). Several ASTERIX
    /// inputs are redundant lines: merged in time order, each record passed once.
    #[arg(required = true, num_args = 1..)]
    pub inputs: Vec<PathBuf>,
    /// The .rrd file to write.
    #[arg(long)]
    pub rrd: Option<PathBuf>,
    /// Stream to a running Rerun viewer (default: the viewer on this machine,
    /// rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, num_args = 0..=1, default_missing_value = "default")]
    pub connect: Option<String>,
    /// ROS 2 parameter file(s) for the nodes (system reference point, date, sensors), e.g.
    /// launch_cfg/params/thesis.yaml. A bag survfuse recorded carries its reference point
    /// and date, so it needs none; other inputs default to what the data say.
    #[arg(long)]
    pub params: Vec<PathBuf>,
    /// A survfuse truth file to show with the estimates (default: truth.jsonl beside the
    /// input, if there is one).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// A sensors.json with the sensor positions (default: sensors.json beside the input).
    #[arg(long)]
    pub sensors: Option<PathBuf>,
    /// Also write the final results (biases, UL, reference trajectories) as JSON here.
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// The map and plane views show the last this many seconds.
    #[arg(long, default_value_t = 120.0, value_parser = super::positive_seconds)]
    pub trail_secs: f64,
}

fn is_bag(p: &Path) -> bool {
    p.is_dir() || p.extension().is_some_and(|e| e == "mcap")
}

fn beside(input: &Path, name: &str) -> Option<PathBuf> {
    let dir = if input.is_dir() {
        input
    } else {
        input.parent()?
    };
    let p = dir.join(name);
    p.is_file().then_some(p)
}

fn list(v: &[&str]) -> Value {
    Value::Sequence(v.iter().map(|n| Value::from(*n)).collect())
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    if args.rrd.is_none() && args.connect.is_none() {
        anyhow::bail!("give --rrd OUT.rrd, --connect [URL], or both");
    }
    let processing = [
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
    ];
    let mut specs = Vec::new();
    let mut from_bag: Vec<(String, Value)> = Vec::new();
    let input = &args.inputs[0];
    if args.inputs.len() > 1
        && let Some(bag) = args.inputs.iter().find(|p| is_bag(p))
    {
        anyhow::bail!(
            "{}: a bag is shown alone; several inputs are redundant ASTERIX lines",
            bag.display()
        );
    }
    let upstream: Vec<&str> = if is_bag(input) {
        let reader = survfuse::bag::BagReader::open(input)
            .with_context(|| format!("opening {}", input.display()))?;
        if args.params.is_empty() {
            from_bag = super::replay::recorded_params(&reader.custom_data);
            if !from_bag.is_empty() {
                let shown: Vec<String> = from_bag
                    .iter()
                    .map(|(k, v)| format!("{k}:={}", show(v)))
                    .collect();
                eprintln!("from the bag's metadata: {}", shown.join(" "));
            }
        }
        let (recorded, _) = reader.topics(false)?;
        let has = |t: &str| recorded.iter().any(|r| r.name == t);
        if has(topics::PLOTS) || has(topics::PLOT_ARRAYS) || has(topics::REFERENCE) {
            // processed topics: show them as recorded
            specs.push(NodeSpec::new(
                "replay",
                &args.params,
                vec![
                    ("bag", Value::from(input.display().to_string())),
                    ("rate", Value::from("max")),
                    ("wait_for_subscribers", Value::from(1)),
                ],
            ));
            vec!["replay"]
        } else if has(topics::PACKETS) {
            specs.push(NodeSpec::new(
                "replay",
                &args.params,
                vec![
                    ("bag", Value::from(input.display().to_string())),
                    ("rate", Value::from("max")),
                    ("topics", list(&[topics::PACKETS])),
                ],
            ));
            specs.push(NodeSpec::new(
                "asterix_ingest",
                &args.params,
                vec![("input", Value::from("topic"))],
            ));
            processing.to_vec()
        } else {
            anyhow::bail!(
                "{}: no survfuse topic to show (neither {} nor processed topics)",
                input.display(),
                topics::PACKETS
            );
        }
    } else {
        specs.push(NodeSpec::new(
            "asterix_ingest",
            &args.params,
            vec![("input", super::inputs_value(&args.inputs))],
        ));
        processing.to_vec()
    };
    if upstream.len() > 1 {
        for n in &processing[1..] {
            let mut inline = vec![];
            if *n == "adsb_latency_corrector"
                && let Some(r) = &args.results
            {
                inline.push(("results_json", Value::from(r.display().to_string())));
            }
            specs.push(NodeSpec::new(n, &args.params, inline));
        }
    } else if args.results.is_some() {
        anyhow::bail!("--results: the bag holds processed topics; nothing is computed from it");
    }
    let truth = args.truth.clone().or_else(|| beside(input, "truth.jsonl"));
    let sensors = args
        .sensors
        .clone()
        .or_else(|| beside(input, "sensors.json"));
    let mut viz = vec![
        ("end_after", list(&upstream)),
        ("trail_s", Value::from(args.trail_secs)),
    ];
    if let Some(r) = &args.rrd {
        viz.push(("rrd", Value::from(r.display().to_string())));
    }
    if let Some(c) = &args.connect {
        viz.push(("connect", Value::from(c.as_str())));
    }
    if let Some(t) = &truth {
        eprintln!("truth: {}", t.display());
        viz.push(("truth", Value::from(t.display().to_string())));
    }
    let mut viz_spec = NodeSpec::new("viz", &args.params, viz);
    if let Some(s) = &sensors {
        // the sensor table for every node (ingest uses it for radar positions too)
        for sp in specs.iter_mut().chain(std::iter::once(&mut viz_spec)) {
            sp.params
                .push(("sensors".into(), Value::from(s.display().to_string())));
        }
    }
    specs.insert(0, viz_spec);
    for sp in &mut specs {
        for (k, v) in &from_bag {
            if !sp.params.iter().any(|(n, _)| n == k) {
                sp.params.push((k.clone(), v.clone()));
            }
        }
    }
    super::launch::run_in_process(&specs)
}

fn show(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => serde_yaml_ng::to_string(other)
            .map(|s| s.trim().to_string())
            .unwrap_or_default(),
    }
}
