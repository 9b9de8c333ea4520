//! Command-line interface: one module per verb.

mod bag;
mod bench;
mod decode;
#[cfg(feature = "rerun")]
mod demo;
mod estimate;
mod eval;
mod input;
mod launch;
mod montecarlo;
mod node;
mod record;
mod replay;
mod simulate;
#[cfg(feature = "rerun")]
mod viz;

use clap::{Parser, Subcommand};

/// survfuse: air-traffic surveillance fusion (ASTERIX, radar bias, ADS-B latency).
#[derive(Debug, Parser)]
#[command(name = "survfuse", version, long_about = None)]
pub struct Cli {
    /// More log output (-v debug, -vv trace). RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    /// Only warnings and errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job: simulate, run the nodes over DDS with recorder and viz, evaluate.
    #[cfg(feature = "rerun")]
    Demo(demo::Args),
    /// Decode ASTERIX (raw file, pcap/pcapng, or live UDP) to JSON lines or a summary.
    Decode(decode::Args),
    /// Simulate a scenario with ground truth: ASTERIX (raw, pcap), truth, sensors.
    Simulate(simulate::Args),
    /// Estimate radar noise and biases (range, gain, azimuth, eccentricity, time offset).
    Estimate(estimate::Args),
    /// The whole chain: radar biases, ADS-B latency, reference trajectories, against truth.
    Eval(eval::Args),
    /// Many seeds of one scenario: each estimate's error against the σ it claims.
    Montecarlo(montecarlo::Args),
    /// Run one node (its own process, over DDS; loopback unless parameters say otherwise).
    Node(node::Args),
    /// Start the nodes of a launch file, as processes over DDS or in one process.
    Launch(launch::Args),
    /// Record: run the nodes in this process on an input and write their topics into a bag.
    Record(record::Args),
    /// Replay a bag over DDS (its recorded topics, timing scaled or as fast as possible).
    Replay(replay::Args),
    /// Bags: info, dump, recover.
    Bag(bag::Args),
    /// Measure throughput: decode, the offline chain, the node set over DDS, replay.
    Bench(bench::Args),
    /// Visualize in Rerun: run the nodes on an input (ASTERIX or a bag) into an .rrd or a viewer.
    #[cfg(feature = "rerun")]
    Viz(viz::Args),
}

/// What a command achieved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything went through.
    Ok,
    /// Ran to the end but skipped some input (exit code 3).
    LostData,
}

/// Runs the chosen verb.
pub fn run(cli: Cli) -> anyhow::Result<Outcome> {
    match cli.command {
        #[cfg(feature = "rerun")]
        Command::Demo(args) => demo::run(args),
        Command::Decode(args) => decode::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Estimate(args) => estimate::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Montecarlo(args) => montecarlo::run(args),
        Command::Node(args) => node::run(args),
        Command::Launch(args) => launch::run(args),
        Command::Record(args) => record::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Bag(args) => bag::run(args),
        Command::Bench(args) => bench::run(args),
        #[cfg(feature = "rerun")]
        Command::Viz(args) => viz::run(args),
    }
}

/// Logs to stderr; `RUST_LOG` wins over the flags.
pub fn init_logging(verbose: u8, quiet: bool) {
    // the DDS stack logs its own housekeeping at info and warn; keep it to errors unless asked
    let default = match (quiet, verbose) {
        (true, _) => "warn,rustdds=off,ros2_client=off",
        (false, 0) => "info,rustdds=off,ros2_client=off",
        (false, 1) => "debug,rustdds=warn,ros2_client=warn",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

/// A progress bar on stderr for work of `total` units, hidden when stderr is not a terminal
/// or the work is small.
pub fn progress_bar(total: u64, min_total: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if total < min_total || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    let style = indicatif::ProgressStyle::with_template(&format!(
        "{what} {{bar:40}} {{bytes}}/{{total_bytes}} {{bytes_per_sec}} eta {{eta}}"
    ))
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// `--method`: how radar biases and ULs are estimated, one of the core's
/// [`Combine`](survfuse::estimate::bias::Combine) names, listed in the help.
pub fn method_parser()
-> impl clap::builder::TypedValueParser<Value = survfuse::estimate::bias::Combine> {
    use clap::builder::TypedValueParser;
    use survfuse::estimate::bias::Combine;
    clap::builder::PossibleValuesParser::new(Combine::ALL.map(Combine::name))
        .map(|s| s.parse::<Combine>().unwrap_or_default())
}

/// A clap value parser for a finite number > 0.
pub fn positive_f64(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number > 0")),
        Err(e) => Err(e.to_string()),
    }
}

/// A duration in seconds, finite, > 0 and at most a year (as the nodes' duration parameters).
pub fn positive_seconds(s: &str) -> Result<f64, String> {
    match positive_f64(s) {
        Ok(v) if v <= 31_557_600.0 => Ok(v),
        Ok(v) => Err(format!("{v} s is more than a year")),
        Err(e) => Err(e),
    }
}

/// The ingest node's `input` for the command's inputs: one path, or the list of lines.
pub fn inputs_value(paths: &[std::path::PathBuf]) -> serde_yaml_ng::Value {
    use serde_yaml_ng::Value;
    match paths {
        [one] => Value::from(one.display().to_string()),
        many => Value::Sequence(
            many.iter()
                .map(|p| Value::from(p.display().to_string()))
                .collect(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cli_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
