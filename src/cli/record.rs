//! `survfuse record INPUT… --out BAG`: runs the four processing nodes and standard_outputs
//! (markers, NavSatFix, traffic) in this process on an
//! ASTERIX input and writes their topics (and the raw datagrams on `/asterix/packets`)
//! straight into a rosbag2 MCAP bag, with the messages' own stamps as log times so that a
//! replay follows the data's timing.

use std::path::PathBuf;

use serde_yaml_ng::Value;

use super::Outcome;
use survfuse::launch::NodeSpec;

/// Arguments of `survfuse record`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// ASTERIX input: raw file, pcap or pcapng. Several are redundant lines: merged in time
    /// order and each record passed once; the bag keeps every line's datagrams.
    #[arg(required = true, num_args = 1..)]
    pub inputs: Vec<PathBuf>,
    /// The bag folder to create.
    #[arg(long)]
    pub out: PathBuf,
    /// ROS 2 parameter file(s) for the nodes (system reference point, date, sensors), e.g.
    /// launch_cfg/params/thesis.yaml.
    #[arg(long)]
    pub params: Vec<PathBuf>,
    /// Topics to record (default: all survfuse topics).
    #[arg(long, num_args = 1..)]
    pub topics: Vec<String>,
    /// Record only the topics matching this regular expression.
    #[arg(long)]
    pub topics_regex: Option<String>,
    /// Log time of each message: `stamp` (its header.stamp, default) or `receive`.
    #[arg(long, default_value = "stamp")]
    pub log_time: String,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let processing = [
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
        "standard_outputs",
    ];
    let mut rec: Vec<(&str, Value)> = vec![
        ("bag", Value::from(args.out.display().to_string())),
        ("log_time", Value::from(args.log_time.clone())),
        (
            "end_after",
            Value::Sequence(processing.iter().map(|n| Value::from(*n)).collect()),
        ),
    ];
    if !args.topics.is_empty() {
        rec.push((
            "topics",
            Value::Sequence(
                args.topics
                    .iter()
                    .map(|t| Value::from(t.as_str()))
                    .collect(),
            ),
        ));
    }
    if let Some(r) = &args.topics_regex {
        rec.push(("topics_regex", Value::from(r.as_str())));
    }
    let specs = vec![
        NodeSpec::new("recorder", &args.params, rec),
        NodeSpec::new(
            "asterix_ingest",
            &args.params,
            vec![
                ("input", super::inputs_value(&args.inputs)),
                ("publish_packets", Value::from(true)),
            ],
        ),
        NodeSpec::new("track_association", &args.params, vec![]),
        NodeSpec::new("radar_bias_estimator", &args.params, vec![]),
        NodeSpec::new("adsb_latency_corrector", &args.params, vec![]),
        // no fusion_tracker here, so no system tracks to wait for
        NodeSpec::new(
            "standard_outputs",
            &args.params,
            vec![("tracks", Value::from(false))],
        ),
    ];
    super::launch::run_in_process(&specs)
}
