//! `survfuse node NAME`: one node as its own process, over DDS (loopback unless the
//! parameters name interfaces). Accepts the ROS 2 argument forms so that a ROS 2 launcher
//! could start it: `--ros-args -r __node:=N -r __ns:=/ns -r from:=to -p k:=v --params-file F`.

use std::path::PathBuf;

use super::Outcome;
use survfuse::nodes::bus::Bus;
use survfuse::nodes::params::NodeArgs;
use survfuse::nodes::runtime::NodeContext;

/// Arguments of `survfuse node`.
#[derive(Debug, clap::Args)]
#[command(disable_help_flag = true)]
pub struct Args {
    /// The node: asterix_ingest, track_association, radar_bias_estimator, adsb_latency_corrector,
    /// recorder, replay, viz. `survfuse node NAME --help` lists its parameters.
    #[arg(allow_hyphen_values = true)]
    pub name: String,
    /// ROS 2 parameter file(s) (`node_name: {ros__parameters: …}`).
    #[arg(long)]
    pub params: Vec<PathBuf>,
    /// ROS 2 arguments (`--ros-args …`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    pub ros_args: Vec<String>,
}

/// Runs one node of any kind this build has.
pub async fn run_node(
    exec: &str,
    ctx: NodeContext,
) -> anyhow::Result<survfuse::nodes::runtime::NodeReport> {
    survfuse::registry().get(exec)?.run(ctx).await
}

/// A cancellation token cancelled by SIGINT or SIGTERM.
pub fn shutdown_on_signals() -> tokio_util::sync::CancellationToken {
    let token = tokio_util::sync::CancellationToken::new();
    let t = token.clone();
    tokio::spawn(async move {
        stop_signal().await;
        tracing::info!("signal received: shutting down");
        t.cancel();
    });
    token
}

/// Resolves at the next SIGINT (Ctrl-C) or SIGTERM after its first poll.
pub async fn stop_signal() {
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
    tokio::select! {
        _ = tokio::signal::ctrl_c() => {}
        _ = async { match term.as_mut() { Some(s) => { s.recv().await; } None => std::future::pending::<()>().await } } => {}
    }
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let wants_help = |v: &str| v == "--help" || v == "-h";
    if wants_help(&args.name) {
        println!(
            "survfuse node NAME [--params FILE]... [--ros-args -p NAME:=VALUE -r FROM:=TO ...]\n\nRuns one node as its own process over DDS (loopback unless `interfaces` names others).\nNodes: {}.\n`survfuse node NAME --help` lists a node's parameters with their defaults.",
            survfuse::registry().execs().join(", ")
        );
        return Ok(Outcome::Ok);
    }
    if args.ros_args.iter().any(|a| wants_help(a)) {
        print!("{}", survfuse::registry().get(&args.name)?.help());
        return Ok(Outcome::Ok);
    }
    let mut a = NodeArgs::new(&args.name);
    for p in &args.params {
        a.load_params_file(p)?;
    }
    a.apply_ros_args(&args.ros_args)?;
    run_on_dds(&args.name, a)
}

/// Runs the node `exec` with arguments `a` in this process, on its own DDS participant, until
/// it ends or a signal stops it; prints its summary.
pub fn run_on_dds(exec: &str, a: NodeArgs) -> anyhow::Result<Outcome> {
    let exec = exec.to_string();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let report = rt.block_on(async move {
        let shutdown = shutdown_on_signals();
        let dds = a.dds()?;
        let bus = Bus::dds(&dds, &a.namespace, &a.name, a.remaps.clone())?;
        tracing::info!(
            "{}: DDS domain {} on {:?}",
            a.fqn(),
            dds.domain_id,
            dds.interfaces
        );
        let ctx = NodeContext {
            args: a,
            bus,
            shutdown,
            ready: Default::default(),
        };
        let r = run_node(&exec, ctx).await;
        // let DDS send its last acknowledgements before the participant goes
        tokio::time::sleep(std::time::Duration::from_millis(300)).await;
        r
    })?;
    match peak_rss_bytes() {
        Some(b) => eprintln!(
            "{}: {}; peak memory {:.0} MB",
            report.node,
            report.summary,
            b as f64 / 1e6
        ),
        None => eprintln!("{}: {}", report.node, report.summary),
    }
    rt.shutdown_timeout(std::time::Duration::from_secs(2));
    Ok(if report.lost_data {
        Outcome::LostData
    } else {
        Outcome::Ok
    })
}

/// The CPU time, user and system, s, of this process's children that have ended and been
/// waited for (getrusage): what a set of node processes cost, whatever the wall clock of a
/// shared machine says.
pub fn children_cpu_s() -> Option<(f64, f64)> {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut u) };
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    (rc == 0).then(|| (s(u.ru_utime), s(u.ru_stime)))
}

/// This process's peak resident memory (getrusage), for the node summaries.
pub fn peak_rss_bytes() -> Option<u64> {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    // ru_maxrss is in kilobytes on Linux
    (rc == 0 && u.ru_maxrss > 0).then(|| u.ru_maxrss as u64 * 1024)
}
