//! `survfuse replay BAG`: the `replay` node in this process over DDS — publishes a bag's
//! topics with the recorded timing scaled (`--rate`), or as fast as the subscribers take
//! them (`--rate max`), then its end of stream.

use std::path::PathBuf;

use serde_yaml_ng::Value;

use super::Outcome;
use survfuse::nodes::params::NodeArgs;

/// Arguments of `survfuse replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A bag folder (rosbag2, with or without metadata.yaml) or an .mcap file.
    pub bag: PathBuf,
    /// Speed: a factor on the recorded timing (1 = as recorded), or `max`.
    #[arg(long, default_value = "1")]
    pub rate: String,
    /// Start again at the end, until Ctrl-C.
    #[arg(long = "loop")]
    pub looping: bool,
    /// Topics to replay (default: every recorded survfuse topic but the status topic).
    #[arg(long, num_args = 1..)]
    pub topics: Vec<String>,
    /// Skip the first seconds of the bag.
    #[arg(long, default_value_t = 0.0)]
    pub start_offset_secs: f64,
    /// ROS 2 parameter file(s) (domain_id, interfaces, …).
    #[arg(long)]
    pub params: Vec<PathBuf>,
    /// ROS 2 arguments (`--ros-args -r __node:=… -p domain_id:=…`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub ros_args: Vec<String>,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let mut a = NodeArgs::new("replay");
    for p in &args.params {
        a.load_params_file(p)?;
    }
    a.apply_ros_args(&args.ros_args)?;
    if let Ok(reader) = survfuse::bag::BagReader::open(&args.bag) {
        // what the bag was recorded with, unless the files or arguments say otherwise
        for (k, v) in recorded_params(&reader.custom_data) {
            a.params.entry(k).or_insert(v);
        }
    }
    a.params
        .insert("bag".into(), Value::from(args.bag.display().to_string()));
    a.params
        .insert("rate".into(), Value::from(args.rate.clone()));
    a.params.insert("loop".into(), Value::from(args.looping));
    a.params
        .insert("start_offset_s".into(), Value::from(args.start_offset_secs));
    if !args.topics.is_empty() {
        a.params.insert(
            "topics".into(),
            Value::Sequence(
                args.topics
                    .iter()
                    .map(|t| Value::from(t.as_str()))
                    .collect(),
            ),
        );
    }
    super::node::run_on_dds("replay", a)
}

/// The parameters a bag recorded by survfuse carries in its `custom_data` (reference point,
/// date), as node parameters.
pub fn recorded_params(
    custom: &std::collections::BTreeMap<String, String>,
) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    let num = |k: &str| custom.get(k).and_then(|v| v.trim().parse::<f64>().ok());
    if let (Some(lat), Some(lon)) = (
        num("survfuse.reference_lat_deg"),
        num("survfuse.reference_lon_deg"),
    ) && lat.is_finite()
        && lon.is_finite()
    {
        out.push(("reference_lat_deg".to_string(), Value::from(lat)));
        out.push(("reference_lon_deg".to_string(), Value::from(lon)));
    }
    if let Some(d) = custom.get("survfuse.date")
        && survfuse::time::parse_date(d).is_ok()
    {
        out.push(("date".to_string(), Value::from(d.clone())));
    }
    out
}
