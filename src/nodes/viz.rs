//! `viz`: subscribes to the node set's topics and logs them to Rerun ([`crate::viz`]): an
//! .rrd file, a running viewer, or both.
//!
//! Parameters: `rrd` (an .rrd file to write), `connect` (a viewer to stream to: `true` or
//! `default` for the viewer on this machine, `rerun+http://127.0.0.1:9876/proxy`, or an
//! address), `truth` (a survfuse truth file: trajectories, true biases and UL are shown with
//! the estimates), `trail_s` (the map and plane show the last seconds; default 120),
//! `end_after` (nodes whose end of stream ends the recording once their messages are in;
//! default none: until SIGINT/SIGTERM), `eos_timeout_s`, and the common ones (`sensors` for
//! sensor positions, `reference_lat_deg`, `reference_lon_deg`, `date`).
//!
//! Needs the `rerun` cargo feature (on by default).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::Context;

use super::runtime::{Common, NodeContext, NodeReport, eos_watch};
use crate::ros::msg::{
    AdsbReport, LatencyEstimate, RadarPlot, ReferenceTrajectory, SensorBias, StreamStatus,
    TrajectoryBias,
};
use crate::ros::topics;
use crate::viz::{DEFAULT_VIEWER, Logger, Sink, VizOptions};

enum Item {
    Plot(RadarPlot),
    Adsb(AdsbReport),
    SensorBias(SensorBias),
    TrajectoryBias(TrajectoryBias),
    Latency(LatencyEstimate),
    Reference(ReferenceTrajectory),
    Status(StreamStatus),
    Tick,
}

/// The sinks the parameters ask for.
pub fn sinks(a: &super::params::NodeArgs) -> anyhow::Result<Vec<Sink>> {
    let mut sinks = Vec::new();
    if let Some(p) = a.path("rrd").filter(|p| !p.as_os_str().is_empty()) {
        sinks.push(Sink::Rrd(p));
    }
    match a.str("connect").as_deref() {
        None | Some("") | Some("false") => {}
        Some("true") | Some("default") => sinks.push(Sink::Connect(DEFAULT_VIEWER.into())),
        Some(url) => sinks.push(Sink::Connect(url.into())),
    }
    if sinks.is_empty() {
        anyhow::bail!(
            "viz: give parameter rrd (an .rrd file to write) or connect (a viewer, e.g. connect:=true)"
        );
    }
    Ok(sinks)
}

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let common = Common::from_args(a)?;
    let sinks = sinks(a)?;
    for s in &sinks {
        if let Sink::Connect(url) = s {
            crate::viz::probe_viewer(url)?;
        }
    }
    let truth = match a.path("truth").filter(|p| !p.as_os_str().is_empty()) {
        Some(p) => Some(crate::sim::truth::Truth::load(&p)?),
        None => None,
    };
    let options = VizOptions {
        plane: common.plane,
        date_days: common.date_days,
        trail_s: a.f64("trail_s")?.unwrap_or(120.0).max(1.0),
    };
    let mut eos = eos_watch(a, &[])?;
    let node = a.name.clone();

    let (tx, mut rx) = tokio::sync::mpsc::channel::<Item>(16_384);
    let received: Arc<Mutex<BTreeMap<String, u64>>> = Arc::default();
    let mut tasks = Vec::new();
    let mut names = Vec::new();
    macro_rules! forward {
        ($topic:expr, $ty:ty, $variant:ident) => {{
            let mut sub = ctx.bus.subscriber::<$ty>($topic)?;
            names.push(sub.topic().to_string());
            let tx = tx.clone();
            let received = received.clone();
            tasks.push(tokio::spawn(async move {
                while let Some(m) = sub.recv().await {
                    if let Ok(mut r) = received.lock() {
                        *r.entry(sub.topic().to_string()).or_default() += 1;
                    }
                    if tx.send(Item::$variant(m)).await.is_err() {
                        break;
                    }
                }
            }));
        }};
    }
    forward!(topics::PLOTS, RadarPlot, Plot);
    forward!(topics::ADSB, AdsbReport, Adsb);
    forward!(topics::SENSOR_BIAS, SensorBias, SensorBias);
    forward!(topics::TRAJECTORY_BIAS, TrajectoryBias, TrajectoryBias);
    forward!(topics::LATENCY, LatencyEstimate, Latency);
    forward!(topics::REFERENCE, ReferenceTrajectory, Reference);
    let mut status_in = ctx.bus.subscriber::<StreamStatus>(topics::STATUS)?;
    ctx.ready.notify_one();
    let shown = sinks
        .iter()
        .map(|s| match s {
            Sink::Rrd(p) => p.display().to_string(),
            Sink::Connect(u) => u.clone(),
        })
        .collect::<Vec<_>>()
        .join(" and ");
    tracing::info!("{node}: logging to {shown}");

    let sensors = common.sensors.clone();
    // one thread owns the recording stream (Rerun's time is per thread)
    let logger = tokio::task::spawn_blocking(move || -> anyhow::Result<_> {
        let t0 = std::time::Instant::now();
        let mut l = Logger::new(options, &sinks)?;
        l.sensors(&sensors)?;
        if let Some(t) = truth {
            l.truth(t)?;
        }
        while let Some(item) = rx.blocking_recv() {
            match item {
                Item::Plot(m) => l.plot(&m)?,
                Item::Adsb(m) => l.adsb(&m)?,
                Item::SensorBias(m) => l.sensor_bias(&m)?,
                Item::TrajectoryBias(m) => l.trajectory_bias(&m)?,
                Item::Latency(m) => l.latency(&m)?,
                Item::Reference(m) => l.reference(&m)?,
                Item::Status(m) => l.status(&m)?,
                Item::Tick => l.tick(Duration::from_millis(500))?,
            }
        }
        let counts = l.finish()?;
        Ok((counts, t0.elapsed()))
    });

    let mut tick = tokio::time::interval(Duration::from_millis(250));
    let subscribed: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut missing_at_end = 0u64;
    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            s = status_in.recv() => match s {
                Some(s) => {
                    let _ = tx.send(Item::Status(s.clone())).await;
                    eos.on_status(s);
                }
                None => break,
            },
            _ = tick.tick() => {
                let _ = tx.send(Item::Tick).await;
            }
        }
        let counts = received.lock().map(|r| r.clone()).unwrap_or_default();
        if let Some(missing) = eos.ready(&counts, &subscribed) {
            missing_at_end = missing.values().sum();
            for (t, n) in &missing {
                tracing::warn!("{node}: {n} messages on {t} never arrived");
            }
            break;
        }
    }
    for t in &tasks {
        t.abort();
    }
    for t in tasks {
        let _ = t.await;
    }
    drop(tx);
    let (counts, took) = logger.await.context("rerun logger")??;
    let refs: u64 = counts.reference_points.values().sum();
    let size = sinks_size(a);
    Ok(NodeReport {
        node,
        lost_data: missing_at_end > 0 || counts.skipped > 0,
        summary: format!(
            "{} plots, {} ADS-B reports, {refs} reference points, {} bias and {} UL updates{} to {shown}{size} in {:.2} s{}",
            counts.plots,
            counts.adsb,
            counts.sensor_bias,
            counts.latency,
            if counts.truth_points > 0 {
                format!(", {} truth points", counts.truth_points)
            } else {
                String::new()
            },
            took.as_secs_f64(),
            if missing_at_end > 0 || counts.skipped > 0 {
                format!(
                    "; {missing_at_end} messages missing, {} non-finite values skipped",
                    counts.skipped
                )
            } else {
                String::new()
            }
        ),
    })
}

fn sinks_size(a: &super::params::NodeArgs) -> String {
    a.path("rrd")
        .and_then(|p| std::fs::metadata(p).ok())
        .map_or(String::new(), |m| {
            format!(" ({:.1} MB)", m.len() as f64 / 1e6)
        })
}
