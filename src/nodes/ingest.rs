//! `asterix_ingest`: ASTERIX from a file, a pcap, live UDP or the `/asterix/packets` topic,
//! out as RadarPlot and AdsbReport messages in the system plane.
//!
//! Parameters: `input` (a path, `udp://ADDR:PORT[?iface=NAME]`, or `topic` to read
//! `/asterix/packets`), `port` (pcap filter), `sensors`, `reference_lat_deg`,
//! `reference_lon_deg`, `date`, `mode_c_offset_m`, `publish_packets` (also publish the raw
//! datagrams), `rate` (pace a file by its report times: 1 is real time, 10 ten times as
//! fast; default as fast as the subscribers take it), `wait_for_subscribers` (subscribers of the plots to wait for before sending,
//! default 1), `startup_timeout_s`, `end_after` (topic mode: the replaying node).

use std::ops::ControlFlow;
use std::time::Duration;

use anyhow::Context;

use super::runtime::{Common, Counters, NodeContext, NodeReport, eos_watch};
use crate::report::{ReportBuilder, ReportOptions};
use crate::ros::convert::{adsb_report, radar_plot};
use crate::ros::msg::{AdsbReport, AsterixPacket, Header, RadarPlot, StreamStatus, Time};
use crate::ros::topics;
use crate::source::{self, SourceOptions};

enum Item {
    Datagram {
        data: Vec<u8>,
        source: String,
        index: u64,
        progress: f64,
        time_s: Option<f64>,
    },
    End {
        lost: bool,
        dropped: u64,
        error: Option<String>,
    },
}

/// Feeds `tx` from the `/asterix/packets` topic until the replaying node's end of stream.
async fn from_topic(ctx: NodeContext, tx: tokio::sync::mpsc::Sender<Item>) -> anyhow::Result<()> {
    let mut sub = ctx.bus.subscriber::<AsterixPacket>(topics::PACKETS)?;
    let mut status = ctx.bus.subscriber::<StreamStatus>(topics::STATUS)?;
    let mut eos = eos_watch(&ctx.args, &["replay"])?;
    let topic = sub.topic().to_string();
    let mut received = std::collections::BTreeMap::new();
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            p = sub.recv() => match p {
                Some(p) => {
                    *received.entry(topic.clone()).or_insert(0u64) += 1;
                    let item = Item::Datagram { data: p.data, source: p.source, index: p.sequence, progress: -1.0, time_s: Some(p.header.stamp.unix_s()) };
                    if tx.send(item).await.is_err() {
                        return Ok(());
                    }
                }
                None => break,
            },
            s = status.recv() => {
                if let Some(s) = s {
                    eos.on_status(s);
                }
            }
            _ = tick.tick() => {}
        }
        if let Some(missing) = eos.ready(&received, &[topic.as_str()]) {
            let dropped = missing.values().sum();
            let _ = tx
                .send(Item::End {
                    lost: dropped > 0,
                    dropped,
                    error: None,
                })
                .await;
            return Ok(());
        }
    }
    let _ = tx
        .send(Item::End {
            lost: false,
            dropped: 0,
            error: None,
        })
        .await;
    Ok(())
}

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let common = Common::from_args(a)?;
    let input = a
        .str("input")
        .context("parameter input is required (a file, udp://ADDR:PORT, or 'topic')")?;
    let mut options = ReportOptions::for_plane(common.plane);
    options.sensors = common.sensors.clone();
    options.mode_c_offset_m = a.f64("mode_c_offset_m")?.unwrap_or(0.0);
    let publish_packets = a.bool("publish_packets")?.unwrap_or(false);
    let want = a.u64("wait_for_subscribers")?.unwrap_or(1) as usize;
    let startup = Duration::from_secs_f64(a.f64("startup_timeout_s")?.unwrap_or(30.0));
    let plots = ctx.bus.publisher::<RadarPlot>(topics::PLOTS)?;
    let adsb = ctx.bus.publisher::<AdsbReport>(topics::ADSB)?;
    let status = ctx.bus.publisher::<StreamStatus>(topics::STATUS)?;
    let packets_out = if publish_packets {
        Some(ctx.bus.publisher::<AsterixPacket>(topics::PACKETS)?)
    } else {
        None
    };
    let mut counters = Counters::default();
    let node = a.name.clone();

    let (tx, mut rx) = tokio::sync::mpsc::channel::<Item>(1024);
    if input == "topic" {
        let c = ctx.clone();
        tokio::spawn(async move {
            if let Err(e) = from_topic(c, tx.clone()).await {
                let _ = tx
                    .send(Item::End {
                        lost: true,
                        dropped: 0,
                        error: Some(e.to_string()),
                    })
                    .await;
            }
        });
    } else {
        let options = SourceOptions {
            port: a.u64("port")?.map(|p| p as u16),
            idle_timeout_s: None,
        };
        let mut src = source::open(&input, &options).with_context(|| format!("opening {input}"))?;
        let stop = ctx.shutdown.clone();
        tokio::task::spawn_blocking(move || {
            let name = src.name().to_string();
            let size = src.size_hint().unwrap_or(0) as f64;
            let r = src.run(&mut |d| {
                if stop.is_cancelled() {
                    return ControlFlow::Break(());
                }
                if d.payload.is_empty() {
                    return ControlFlow::Continue(());
                }
                let progress = if size > 0.0 {
                    d.file_offset.map_or(-1.0, |o| o as f64 / size)
                } else {
                    -1.0
                };
                let item = Item::Datagram {
                    data: d.payload.to_vec(),
                    source: name.clone(),
                    index: d.index,
                    progress,
                    time_s: d.receive_time_s,
                };
                if tx.blocking_send(item).is_err() {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            });
            let end = match r {
                Ok(stats) => Item::End {
                    lost: stats.lost_data(),
                    dropped: stats.skipped.values().sum(),
                    error: None,
                },
                Err(e) => Item::End {
                    lost: true,
                    dropped: 0,
                    error: Some(e.to_string()),
                },
            };
            let _ = tx.blocking_send(end);
        });
    }

    let n = plots.wait_for_subscribers(want, startup).await;
    if n < want {
        tracing::warn!(
            "{node}: {n} of {want} subscribers of {} after {startup:?}; going on",
            plots.topic()
        );
    }
    let rate = a.f64("rate")?.filter(|r| *r > 0.0 && r.is_finite());
    let mut pace: Option<(f64, tokio::time::Instant)> = None;
    let mut builder = ReportBuilder::new(options);
    let mut last_status = tokio::time::Instant::now();
    let mut last_time = 0.0;
    let mut source_lost = false;
    let plots_topic = plots.topic().to_string();
    let adsb_topic = adsb.topic().to_string();
    let from_topic_input = input == "topic";
    loop {
        let item = tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            i = rx.recv() => match i { Some(i) => i, None => break },
        };
        match item {
            Item::Datagram {
                data,
                source,
                index,
                progress,
                time_s,
            } => {
                if from_topic_input {
                    counters.got(topics::PACKETS);
                }
                let mut reps = Vec::new();
                builder.push_datagram(&data, |r| reps.push(r));
                if let Some(po) = &packets_out {
                    // the receive time; a raw file has none: the latest record time so far
                    let stamp = match time_s {
                        Some(t) => Time::from_unix_s(t),
                        None if builder.latest_time_s.is_finite() => {
                            crate::ros::convert::header(common.date_days, builder.latest_time_s)
                                .stamp
                        }
                        None => Time::default(),
                    };
                    let pkt = AsterixPacket {
                        header: Header {
                            stamp,
                            frame_id: String::new(),
                        },
                        source,
                        sequence: index,
                        data,
                    };
                    po.publish(pkt).await?;
                    counters.sent(po.topic());
                }
                for r in reps {
                    last_time = r.t_s;
                    if let Some(rate) = rate {
                        let (t0, w0) = *pace.get_or_insert((r.t_s, tokio::time::Instant::now()));
                        let due = w0 + Duration::from_secs_f64(((r.t_s - t0) / rate).max(0.0));
                        tokio::time::sleep_until(due).await;
                    }
                    if let Some(m) = radar_plot(&r, common.date_days) {
                        plots.publish(m).await?;
                        counters.sent(&plots_topic);
                    } else if let Some(m) = adsb_report(&r, common.date_days, &common.plane) {
                        adsb.publish(m).await?;
                        counters.sent(&adsb_topic);
                    }
                }
                if last_status.elapsed() >= Duration::from_secs(1) {
                    last_status = tokio::time::Instant::now();
                    status
                        .publish(counters.status(
                            &node,
                            progress,
                            false,
                            String::new(),
                            common.date_days,
                            last_time,
                        ))
                        .await?;
                }
            }
            Item::End {
                lost,
                dropped,
                error,
            } => {
                source_lost = lost;
                counters.dropped += dropped;
                if let Some(e) = error {
                    tracing::error!("{node}: input stopped: {e}");
                    counters.errors += 1;
                }
                break;
            }
        }
    }
    builder.finish(|_| {});
    let d = builder.decoder().stats.clone();
    counters.errors += d.errors_total();
    let rejected: u64 = builder
        .rejected
        .iter()
        .filter(|(k, _)| k.name() != "service_message")
        .map(|(_, n)| *n)
        .sum();
    counters.dropped += rejected;
    let summary = format!(
        "{} datagrams, {} records, {} plots, {} ADS-B reports, {} decode errors, {} records not placed",
        d.datagrams,
        d.records_total(),
        counters.published.get(&plots_topic).copied().unwrap_or(0),
        counters.published.get(&adsb_topic).copied().unwrap_or(0),
        d.errors_total(),
        rejected
    );
    let linger = Duration::from_secs_f64(a.f64("linger_s")?.unwrap_or(2.0));
    super::runtime::publish_final(
        &ctx.bus,
        &status,
        counters.status(
            &node,
            1.0,
            true,
            summary.clone(),
            common.date_days,
            last_time,
        ),
        linger,
    )
    .await?;
    Ok(NodeReport {
        node,
        lost_data: source_lost || d.errors_total() > 0 || counters.dropped > 0,
        summary,
    })
}
