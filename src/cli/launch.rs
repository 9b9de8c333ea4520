//! `survfuse launch FILE.yaml`: starts the nodes of a launch file, each as its own process
//! over DDS (default) or all in this process on the in-process bus (`--in-process`);
//! forwards Ctrl-C, reports which node failed, exits non-zero if any did.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::process::Stdio;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use tokio::io::{AsyncBufReadExt, BufReader};

use super::Outcome;
use survfuse::launch::{NodeSpec, parse};
use survfuse::nodes::bus::{Bus, LocalBus};
use survfuse::nodes::runtime::{NodeContext, NodeReport};

/// Arguments of `survfuse launch`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The launch file.
    pub file: PathBuf,
    /// Run every node in this process on the in-process bus (no DDS).
    #[arg(long)]
    pub in_process: bool,
    /// Launch arguments, `NAME:=VALUE`.
    #[arg(value_parser = parse_override)]
    pub overrides: Vec<(String, String)>,
}

fn parse_override(s: &str) -> Result<(String, String), String> {
    s.split_once(":=")
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .ok_or_else(|| format!("'{s}': expected NAME:=VALUE"))
}

/// How the nodes of a launch ended.
pub struct LaunchResult {
    /// One line per node: name, outcome.
    pub nodes: Vec<(String, Result<NodeReport, String>)>,
}

impl LaunchResult {
    /// The outcome: an error if a node failed, lost data if one lost data.
    pub fn outcome(&self) -> anyhow::Result<Outcome> {
        let failed: Vec<&str> = self
            .nodes
            .iter()
            .filter(|(_, r)| r.is_err())
            .map(|(n, _)| n.as_str())
            .collect();
        if !failed.is_empty() {
            anyhow::bail!("node(s) failed: {}", failed.join(", "));
        }
        Ok(
            if self
                .nodes
                .iter()
                .any(|(_, r)| r.as_ref().is_ok_and(|r| r.lost_data))
            {
                Outcome::LostData
            } else {
                Outcome::Ok
            },
        )
    }
}

/// Whether a node produces data of its own (a file, a socket, a bag) rather than from
/// topics: in one process it starts after every other node has subscribed.
fn is_source(s: &NodeSpec) -> bool {
    match s.exec.as_str() {
        "replay" => true,
        "asterix_ingest" => {
            s.node_args().ok().and_then(|a| a.str("input")).as_deref() != Some("topic")
        }
        _ => false,
    }
}

/// The specs with `peers` set to every node of the launch (unless a node sets its own), so
/// that over DDS no node sends before every other has subscribed.
pub fn with_peers(specs: &[NodeSpec]) -> Vec<NodeSpec> {
    let names: Vec<serde_yaml_ng::Value> = specs
        .iter()
        .map(|s| serde_yaml_ng::Value::String(s.args.fqn()))
        .collect();
    specs
        .iter()
        .map(|s| {
            let mut s = s.clone();
            if !s.params.iter().any(|(k, _)| k == "peers") {
                s.params.push((
                    "peers".into(),
                    serde_yaml_ng::Value::Sequence(names.clone()),
                ));
            }
            s
        })
        .collect()
}

/// Runs `specs` in this process on a runtime of its own, prints each node's summary, and
/// returns the launch's outcome (for the commands that wrap a fixed set of nodes).
pub fn run_in_process(specs: &[NodeSpec]) -> anyhow::Result<Outcome> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let result = rt.block_on(async {
        let shutdown = super::node::shutdown_on_signals();
        in_process(specs, shutdown).await
    })?;
    for (name, r) in &result.nodes {
        match r {
            Ok(rep) => eprintln!("{name}: {}", rep.summary),
            Err(e) => eprintln!("{name}: FAILED: {e}"),
        }
    }
    result.outcome()
}

/// Runs the nodes in this process.
pub async fn in_process(
    specs: &[NodeSpec],
    shutdown: tokio_util::sync::CancellationToken,
) -> anyhow::Result<LaunchResult> {
    let local = LocalBus::default();
    let mut handles = Vec::new();
    // every node but the sources first, each until it has subscribed, so that every message
    // finds its subscribers
    let mut order: Vec<&NodeSpec> = specs.iter().filter(|s| !is_source(s)).collect();
    order.extend(specs.iter().filter(|s| is_source(s)));
    for s in order {
        let args = s
            .node_args()
            .with_context(|| format!("node {}", s.args.fqn()))?;
        let bus = Bus::local(&local, args.remaps.clone());
        let ready = std::sync::Arc::new(tokio::sync::Notify::new());
        let ctx = NodeContext {
            args,
            bus,
            shutdown: shutdown.clone(),
            ready: ready.clone(),
        };
        let exec = s.exec.clone();
        let name = s.args.fqn();
        let h = tokio::spawn(async move { super::node::run_node(&exec, ctx).await });
        if !is_source(s) {
            // a node that fails before subscribing must not hold the others up for long
            let _ =
                tokio::time::timeout(std::time::Duration::from_secs(10), ready.notified()).await;
        }
        handles.push((name, h));
    }
    let mut nodes = Vec::new();
    for (name, h) in handles {
        let r = match h.await {
            Ok(Ok(r)) => Ok(r),
            Ok(Err(e)) => Err(survfuse::ros::error::said_once(&e)),
            Err(e) => Err(format!("task failed: {e}")),
        };
        if let Err(e) = &r {
            tracing::error!("{name}: {e}");
            shutdown.cancel();
        }
        nodes.push((name, r));
    }
    Ok(LaunchResult { nodes })
}

/// Runs each node as a child process of this executable; output lines are prefixed with the
/// node's name and echoed (`echo`), or kept and shown only for a node that fails.
pub async fn processes(
    specs: &[NodeSpec],
    shutdown: tokio_util::sync::CancellationToken,
    echo: bool,
) -> anyhow::Result<LaunchResult> {
    let exe = std::env::current_exe().context("finding the survfuse executable")?;
    let mut children = Vec::new();
    for s in &with_peers(specs) {
        let mut cmd = tokio::process::Command::new(&exe);
        cmd.arg("node")
            .arg(&s.exec)
            .args(s.ros_args())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .kill_on_drop(true);
        let mut child = cmd
            .spawn()
            .with_context(|| format!("starting node {}", s.args.fqn()))?;
        let name = s.args.fqn();
        let kept = Arc::new(Mutex::new(VecDeque::<String>::new()));
        for stream in [
            child
                .stdout
                .take()
                .map(|o| Box::new(o) as Box<dyn tokio::io::AsyncRead + Unpin + Send>),
            child
                .stderr
                .take()
                .map(|e| Box::new(e) as Box<dyn tokio::io::AsyncRead + Unpin + Send>),
        ]
        .into_iter()
        .flatten()
        {
            let n = name.clone();
            let kept = kept.clone();
            tokio::spawn(async move {
                let mut lines = BufReader::new(stream).lines();
                while let Ok(Some(l)) = lines.next_line().await {
                    if echo {
                        eprintln!("[{n}] {l}");
                    }
                    if let Ok(mut k) = kept.lock() {
                        k.push_back(l);
                        if k.len() > 40 {
                            k.pop_front();
                        }
                    }
                }
            });
        }
        children.push((name, child, kept));
    }
    // forward Ctrl-C / SIGTERM; a node still running STOP_GRACE later, or at a second
    // signal, is killed
    let live: Arc<Mutex<Vec<u32>>> = Arc::new(Mutex::new(
        children.iter().filter_map(|(_, c, _)| c.id()).collect(),
    ));
    let stopper = tokio::spawn(stop_children(
        live.clone(),
        shutdown.clone(),
        STOP_GRACE,
        // a second Ctrl-C or SIGTERM (the first one cancelled `shutdown`)
        super::node::stop_signal(),
    ));
    let mut nodes = Vec::new();
    for (name, mut child, kept) in children {
        let pid = child.id();
        let st = child
            .wait()
            .await
            .with_context(|| format!("waiting for {name}"))?;
        // reaped: its pid may be reused from now on, so it is no longer signalled
        if let Ok(mut l) = live.lock() {
            l.retain(|p| Some(*p) != pid);
        }
        // the node's own summary: its last line, `NAME: …`
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        let short = name.rsplit('/').next().unwrap_or(&name).to_string();
        let said = kept.lock().ok().and_then(|k| {
            k.iter()
                .rev()
                .find_map(|l| l.strip_prefix(&format!("{short}: ")).map(str::to_string))
        });
        let r = match st.code() {
            Some(0) => Ok(NodeReport {
                node: name.clone(),
                lost_data: false,
                summary: said.clone().unwrap_or_else(|| "ok".into()),
            }),
            Some(3) => Ok(NodeReport {
                node: name.clone(),
                lost_data: true,
                summary: said.unwrap_or_else(|| "lost data".into()),
            }),
            Some(c) => Err(format!("exit code {c}")),
            None => Err("killed by a signal".into()),
        };
        if let Err(e) = &r {
            tracing::error!("{name}: {e}");
        }
        if !echo && r.as_ref().map_or(true, |r| r.lost_data) {
            // give the readers a moment to take the last lines
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
            if let Ok(k) = kept.lock() {
                for l in k.iter() {
                    eprintln!("[{name}] {l}");
                }
            }
        }
        nodes.push((name, r));
    }
    stopper.abort();
    Ok(LaunchResult { nodes })
}

/// How long the nodes have to end after Ctrl-C or SIGTERM before they are killed (ROS 2's
/// launch waits 5 s for SIGINT, then 5 s for SIGTERM, then kills).
const STOP_GRACE: std::time::Duration = std::time::Duration::from_secs(10);

/// Once `shutdown` is cancelled, sends SIGINT to the processes `live` (their pids, kept up
/// to date by the caller as it reaps them); after `grace`, or as soon as `hurry` resolves,
/// kills those still there, so that a node stuck at its end cannot hold the launch forever.
/// Returns how many pids it sent SIGKILL.
async fn stop_children(
    live: Arc<Mutex<Vec<u32>>>,
    shutdown: tokio_util::sync::CancellationToken,
    grace: std::time::Duration,
    hurry: impl std::future::Future<Output = ()>,
) -> usize {
    let signal_all = |sig: i32| -> usize {
        let pids = live.lock().map(|l| l.clone()).unwrap_or_default();
        for &pid in &pids {
            // SAFETY: kill(2) with the pid of a child we started and have not reaped yet (an
            // unreaped child keeps its pid); no memory is touched.
            unsafe {
                libc::kill(pid as i32, sig);
            }
        }
        pids.len()
    };
    shutdown.cancelled().await;
    signal_all(libc::SIGINT);
    tokio::select! {
        _ = tokio::time::sleep(grace) => {}
        _ = hurry => {}
    }
    // every pid not waited for yet: those still running, and any that ended after one still
    // running (the launch waits for its children in order), which SIGKILL does not touch
    let n = signal_all(libc::SIGKILL);
    if n > 0 {
        tracing::warn!(
            "killing the node processes still running {grace:?} after the stop (or at a second signal)"
        );
    }
    n
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let specs = parse(&args.file, &args.overrides, &survfuse::registry())?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let result = rt.block_on(async {
        let shutdown = super::node::shutdown_on_signals();
        if args.in_process {
            in_process(&specs, shutdown).await
        } else {
            processes(&specs, shutdown, true).await
        }
    })?;
    for (name, r) in &result.nodes {
        match r {
            Ok(rep) => eprintln!(
                "{name}: {}{}",
                if rep.lost_data {
                    "finished, lost data: "
                } else {
                    "finished: "
                },
                rep.summary
            ),
            Err(e) => eprintln!("{name}: FAILED: {e}"),
        }
    }
    result.outcome()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Children that ignore SIGINT and SIGTERM, as a node stuck at its end would.
    fn stubborn() -> tokio::process::Child {
        tokio::process::Command::new("sh")
            .args(["-c", "trap '' INT TERM; exec sleep 30"])
            .kill_on_drop(true)
            .spawn()
            .expect("sh")
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_node_that_ignores_the_stop_is_killed_after_the_grace_period() {
        let mut a = stubborn();
        let mut cmd = tokio::process::Command::new("sleep");
        cmd.arg("30").kill_on_drop(true);
        // started from a shell without job control (a background job, CI), a process and its
        // children have SIGINT ignored; a node installs its own handler, `sleep` does not, so
        // it gets the default back
        // SAFETY: between fork and exec, only signal(2), which is async-signal-safe.
        unsafe {
            cmd.pre_exec(|| {
                libc::signal(libc::SIGINT, libc::SIG_DFL);
                Ok(())
            });
        }
        let mut polite = cmd.spawn().expect("sleep");
        let live = Arc::new(Mutex::new(vec![
            a.id().expect("pid"),
            polite.id().expect("pid"),
        ]));
        let token = tokio_util::sync::CancellationToken::new();
        let grace = std::time::Duration::from_millis(800);
        let stopper = tokio::spawn(stop_children(
            live.clone(),
            token.clone(),
            grace,
            std::future::pending(),
        ));
        // let `sh` install its trap before the stop
        tokio::time::sleep(std::time::Duration::from_millis(300)).await;
        let t0 = std::time::Instant::now();
        token.cancel();
        // `sleep` ends at SIGINT at once
        let st = polite.wait().await.expect("wait");
        assert!(t0.elapsed() < grace, "SIGINT was not sent at the stop");
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(st.signal(), Some(libc::SIGINT));
        live.lock().unwrap().retain(|p| Some(*p) != polite.id());
        // the stubborn one only at the end of the grace period, by SIGKILL
        let st = a.wait().await.expect("wait");
        let waited = t0.elapsed();
        assert!(
            waited >= grace,
            "killed before the grace period: {waited:?}"
        );
        assert!(waited < grace * 4, "not killed in time: {waited:?}");
        assert_eq!(st.signal(), Some(libc::SIGKILL));
        assert_eq!(stopper.await.expect("join"), 2);
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_second_signal_kills_at_once() {
        let mut a = stubborn();
        let live = Arc::new(Mutex::new(vec![a.id().expect("pid")]));
        let token = tokio_util::sync::CancellationToken::new();
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let stopper = tokio::spawn(stop_children(
            live,
            token.clone(),
            std::time::Duration::from_secs(60),
            async {
                let _ = rx.await;
            },
        ));
        tokio::time::sleep(std::time::Duration::from_millis(300)).await;
        token.cancel();
        tokio::time::sleep(std::time::Duration::from_millis(300)).await;
        assert!(
            a.try_wait().expect("try_wait").is_none(),
            "ended at SIGINT despite its trap"
        );
        let t0 = std::time::Instant::now();
        tx.send(()).expect("send");
        let st = a.wait().await.expect("wait");
        assert!(t0.elapsed() < std::time::Duration::from_secs(5));
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(st.signal(), Some(libc::SIGKILL));
        assert_eq!(stopper.await.expect("join"), 1);
    }
}
