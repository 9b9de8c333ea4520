//! `viz`: subscribes to the node set's topics and logs them to Rerun ([`crate`]): an
//! .rrd file, a running viewer, or both. Parameters: `survfuse node viz --help`. Without
//! `end_after` it logs until SIGINT/SIGTERM. The system plane is the one the messages name
//! (or the `reference_*` parameters).
//!
//! Needs the `rerun` cargo feature (on by default).

use std::time::Duration;

use anyhow::Context;

use crate::{DEFAULT_VIEWER, Logger, Sink, VizCounts, VizOptions};
use survfuse_core::geo::SystemPlane;
use survfuse_ros::msg::{
    AdsbReport, LatencyEstimate, RadarPlot, ReferenceTrajectory, SensorBias, StreamStatus,
    TrajectoryBias,
};
use survfuse_ros::nodes::params::Seconds;
use survfuse_ros::nodes::runner::{Ending, Node, Setup};
use survfuse_ros::topics;

survfuse_ros::node_params! {
    /// Parameters of `viz`.
    pub struct VizParams {
        /// An .rrd file to write.
        rrd: Option<std::path::PathBuf> = None,
        /// A viewer to stream to: `true` (or `default`) for the viewer on this machine
        /// (rerun+http://127.0.0.1:9876/proxy), or its address.
        connect: Option<String> = None,
        /// A survfuse truth file: true trajectories, biases and UL are shown with the
        /// estimates.
        truth: Option<std::path::PathBuf> = None,
        /// The map and plane views show the last this many seconds.
        trail_s: Seconds = Seconds(120.0),
    }
}

/// What the node receives.
pub enum Item {
    /// A radar plot.
    Plot(RadarPlot),
    /// An ADS-B report.
    Adsb(AdsbReport),
    /// The plots of one datagram (ingest's `publish_arrays`).
    PlotArray(survfuse_ros::msg::RadarPlotArray),
    /// The ADS-B reports of one datagram.
    AdsbArray(survfuse_ros::msg::AdsbReportArray),
    /// Sensor biases.
    SensorBias(SensorBias),
    /// A trajectory's biases.
    TrajectoryBias(TrajectoryBias),
    /// A UL estimate.
    Latency(LatencyEstimate),
    /// A reference trajectory.
    Reference(ReferenceTrajectory),
    /// A node's status.
    Status(StreamStatus),
    /// A system track.
    Track(survfuse_ros::msg::SystemTrack),
    /// Time to send what is buffered.
    Tick,
}

impl Item {
    fn frame(&self) -> Option<&str> {
        match self {
            Item::Plot(m) => Some(&m.header.frame_id),
            Item::Adsb(m) => Some(&m.header.frame_id),
            Item::PlotArray(m) => Some(&m.header.frame_id),
            Item::AdsbArray(m) => Some(&m.header.frame_id),
            Item::Reference(m) => Some(&m.header.frame_id),
            Item::Track(m) => Some(&m.header.frame_id),
            _ => None,
        }
    }
}

/// The sinks the parameters ask for.
pub fn sinks(p: &VizParams) -> anyhow::Result<Vec<Sink>> {
    let mut sinks = Vec::new();
    if let Some(r) = &p.rrd {
        sinks.push(Sink::Rrd(r.clone()));
    }
    match p.connect.as_deref() {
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

type Logged = (VizCounts, Duration, u64);

/// The node's entry in a [`survfuse_ros::nodes::Registry`].
pub const KIND: survfuse_ros::nodes::NodeKind = survfuse_ros::nodes::NodeKind::of::<Viz>(false);

/// The node.
pub struct Viz {
    tx: Option<tokio::sync::mpsc::Sender<Item>>,
    logger: Option<tokio::task::JoinHandle<anyhow::Result<Logged>>>,
    shown: String,
    rrd: Option<std::path::PathBuf>,
}

impl Node for Viz {
    type Params = VizParams;
    type Input = Item;
    const EXEC: &'static str = "viz";
    const ABOUT: &'static str = "logs the node set's topics to Rerun (an .rrd file or a viewer)";

    fn upstream(_: &VizParams) -> Vec<String> {
        Vec::new()
    }

    async fn create(p: VizParams, s: &mut Setup<Item>) -> anyhow::Result<Self> {
        let sinks = sinks(&p)?;
        for k in &sinks {
            if let Sink::Connect(url) = k {
                crate::probe_viewer(url)?;
            }
        }
        let truth = match &p.truth {
            Some(t) => Some(survfuse_core::sim::truth::Truth::load(t)?),
            None => None,
        };
        s.subscribe::<RadarPlot>(topics::PLOTS, Item::Plot)?;
        s.subscribe::<AdsbReport>(topics::ADSB, Item::Adsb)?;
        s.subscribe::<survfuse_ros::msg::RadarPlotArray>(topics::PLOT_ARRAYS, Item::PlotArray)?;
        s.subscribe::<survfuse_ros::msg::AdsbReportArray>(topics::ADSB_ARRAYS, Item::AdsbArray)?;
        s.subscribe::<SensorBias>(topics::SENSOR_BIAS, Item::SensorBias)?;
        s.subscribe::<TrajectoryBias>(topics::TRAJECTORY_BIAS, Item::TrajectoryBias)?;
        s.subscribe::<LatencyEstimate>(topics::LATENCY, Item::Latency)?;
        s.subscribe::<ReferenceTrajectory>(topics::REFERENCE, Item::Reference)?;
        s.subscribe::<StreamStatus>(topics::STATUS, Item::Status)?;
        s.subscribe::<survfuse_ros::msg::SystemTrack>(topics::TRACKS, Item::Track)?;
        let shown = sinks
            .iter()
            .map(|s| match s {
                Sink::Rrd(p) => p.display().to_string(),
                Sink::Connect(u) => u.clone(),
            })
            .collect::<Vec<_>>()
            .join(" and ");
        tracing::info!("{}: logging to {shown}", s.name);
        let known = s.common.plane;
        let date_days = s.common.date_days;
        let sensors = s.common.sensors.clone();
        let trail_s = p.trail_s.0.max(1.0);
        let (tx, mut rx) = tokio::sync::mpsc::channel::<Item>(16_384);
        // one thread owns the recording stream (Rerun's time is per thread); it starts once
        // the plane is known (from the parameters or the first message that names it)
        let logger = tokio::task::spawn_blocking(move || -> anyhow::Result<Logged> {
            let t0 = std::time::Instant::now();
            let mut truth = truth;
            let mut l: Option<Logger> = None;
            let mut held: Vec<Item> = Vec::new();
            let mut dropped = 0u64;
            let start = |plane: SystemPlane, truth: &mut Option<_>| -> anyhow::Result<Logger> {
                let mut l = Logger::new(
                    VizOptions {
                        plane,
                        date_days,
                        trail_s,
                    },
                    &sinks,
                )?;
                l.sensors(&sensors)?;
                if let Some(t) = truth.take() {
                    l.truth(t)?;
                }
                Ok(l)
            };
            if let Some(p) = known {
                l = Some(start(p, &mut truth)?);
            }
            let log = |l: &mut Logger, item: Item| -> anyhow::Result<()> {
                match item {
                    Item::Plot(m) => l.plot(&m)?,
                    Item::Adsb(m) => l.adsb(&m)?,
                    Item::PlotArray(a) => {
                        for m in &a.plots {
                            l.plot(m)?;
                        }
                    }
                    Item::AdsbArray(a) => {
                        for m in &a.reports {
                            l.adsb(m)?;
                        }
                    }
                    Item::SensorBias(m) => l.sensor_bias(&m)?,
                    Item::TrajectoryBias(m) => l.trajectory_bias(&m)?,
                    Item::Latency(m) => l.latency(&m)?,
                    Item::Reference(m) => l.reference(&m)?,
                    Item::Status(m) => l.status(&m)?,
                    Item::Track(m) => l.system_track(&m)?,
                    Item::Tick => l.tick(Duration::from_millis(500))?,
                }
                Ok(())
            };
            while let Some(item) = rx.blocking_recv() {
                if l.is_none() {
                    match item.frame().and_then(SystemPlane::from_frame_id) {
                        Some(p) => {
                            let mut lg = start(p, &mut truth)?;
                            for h in held.drain(..) {
                                log(&mut lg, h)?;
                            }
                            l = Some(lg);
                        }
                        None => {
                            if held.len() < 100_000 {
                                held.push(item);
                            } else {
                                dropped += 1;
                            }
                            continue;
                        }
                    }
                }
                if let Some(lg) = l.as_mut() {
                    log(lg, item)?;
                }
            }
            let Some(l) = l else {
                anyhow::bail!(
                    "viz: no message named its system plane, and no reference_lat_deg/reference_lon_deg: nothing logged"
                );
            };
            let counts = l.finish()?;
            Ok((counts, t0.elapsed(), dropped + held.len() as u64))
        });
        Ok(Viz {
            tx: Some(tx),
            logger: Some(logger),
            shown,
            rrd: p.rrd.clone(),
        })
    }

    async fn on_input(&mut self, i: Item) -> anyhow::Result<()> {
        if let Some(tx) = &self.tx
            && tx.send(i).await.is_err()
        {
            anyhow::bail!("the Rerun logger stopped");
        }
        Ok(())
    }

    async fn on_tick(&mut self) -> anyhow::Result<()> {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Item::Tick).await;
        }
        Ok(())
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        self.tx = None;
        let Some(h) = self.logger.take() else {
            anyhow::bail!("ended twice");
        };
        let (counts, took, dropped) = h.await.context("rerun logger")??;
        let refs: u64 = counts.reference_points.values().sum();
        let size = self
            .rrd
            .as_ref()
            .and_then(|p| std::fs::metadata(p).ok())
            .map_or(String::new(), |m| {
                format!(" ({:.1} MB)", m.len() as f64 / 1e6)
            });
        Ok(Ending {
            summary: format!(
                "{} plots, {} ADS-B reports, {refs} reference points, {} system track points, {} bias and {} UL updates{} to {}{size} in {:.2} s{}",
                counts.plots,
                counts.adsb,
                counts.tracks,
                counts.sensor_bias,
                counts.latency,
                if counts.truth_points > 0 {
                    format!(", {} truth points", counts.truth_points)
                } else {
                    String::new()
                },
                self.shown,
                took.as_secs_f64(),
                if counts.skipped + dropped > 0 {
                    format!(
                        "; {} non-finite values and {dropped} messages before any plane skipped",
                        counts.skipped
                    )
                } else {
                    String::new()
                }
            ),
            lost_data: counts.skipped + dropped > 0,
            dropped: counts.skipped + dropped,
            errors: 0,
        })
    }
}
