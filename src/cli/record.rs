//! `survfuse record INPUT --out BAG`: runs the four processing nodes in this process on an
//! ASTERIX input and writes their topics (and the raw datagrams on `/asterix/packets`)
//! straight into a rosbag2 MCAP bag, with the messages' own stamps as log times so that a
//! replay follows the data's timing.

use std::path::PathBuf;

use serde_yaml_ng::Value;

use super::Outcome;
use survfuse::launch::NodeSpec;
use survfuse::nodes::params::NodeArgs;

/// Arguments of `survfuse record`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// ASTERIX input: raw file, pcap or pcapng.
    pub input: PathBuf,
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

fn spec(exec: &str, params: &[PathBuf], inline: Vec<(&str, Value)>) -> NodeSpec {
    NodeSpec {
        pkg: "survfuse".into(),
        exec: exec.into(),
        param_files: params.to_vec(),
        params: inline
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        args: NodeArgs::new(exec),
    }
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let processing = [
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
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
        spec("recorder", &args.params, rec),
        spec(
            "asterix_ingest",
            &args.params,
            vec![
                ("input", Value::from(args.input.display().to_string())),
                ("publish_packets", Value::from(true)),
            ],
        ),
        spec("track_association", &args.params, vec![]),
        spec("radar_bias_estimator", &args.params, vec![]),
        spec("adsb_latency_corrector", &args.params, vec![]),
    ];
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let result = rt.block_on(async {
        let shutdown = super::node::shutdown_on_signals();
        super::launch::in_process(&specs, shutdown).await
    })?;
    for (name, r) in &result.nodes {
        match r {
            Ok(rep) => eprintln!("{name}: {}", rep.summary),
            Err(e) => eprintln!("{name}: FAILED: {e}"),
        }
    }
    result.outcome()
}
