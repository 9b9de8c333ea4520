//! `replay`: publishes the messages of a bag (ours or rosbag2's: a bag folder or a bare
//! `.mcap`) on their recorded topics, with the recorded timing scaled, or as fast as the
//! subscribers take them, then publishes its end of stream (node name `replay` by default,
//! which is what `asterix_ingest` in topic mode waits for).
//!
//! Parameters: `bag` (required), `rate` (a factor on the recorded timing, 1 = as recorded;
//! or `max`: no pacing, reliable delivery paces it; default 1), `loop` (start again at the
//! end, until SIGINT/SIGTERM; default false), `topics` (a list; default every recorded
//! topic of a survfuse type except `/surveillance/status`), `start_offset_s` (skip the
//! first seconds of the bag), `wait_for_subscribers` (per topic, default 1),
//! `startup_timeout_s` (default 30), `linger_s`.
//!
//! Topics of a type survfuse does not know are skipped and named in the log.

use std::ops::ControlFlow;
use std::time::Duration;

use anyhow::Context;

use super::runtime::{Counters, NodeContext, NodeReport};
use crate::bag::BagReader;
use crate::ros::msg::StreamStatus;
use crate::ros::{cdr, topics};

struct Routed {
    topic: usize,
    log_time_ns: u64,
    data: Vec<u8>,
}

enum Read {
    Message(Routed),
    Pass { damaged: Option<String> },
    Failed(String),
}

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let bag = a
        .path("bag")
        .context("parameter bag is required (a bag folder or an .mcap file)")?;
    let rate = match a.str("rate").as_deref() {
        None => Some(1.0),
        Some("max") => None,
        Some(_) => match a.f64("rate")? {
            Some(r) if r > 0.0 && r.is_finite() => Some(r),
            _ => anyhow::bail!("parameter rate: a positive factor or 'max'"),
        },
    };
    let looping = a.bool("loop")?.unwrap_or(false);
    let offset_ns = (a.f64("start_offset_s")?.unwrap_or(0.0).max(0.0) * 1e9) as u64;
    let want = a.u64("wait_for_subscribers")?.unwrap_or(1) as usize;
    let startup = Duration::from_secs_f64(a.f64("startup_timeout_s")?.unwrap_or(30.0));
    let linger = Duration::from_secs_f64(a.f64("linger_s")?.unwrap_or(2.0));
    let only = a.list("topics")?;
    let node = a.name.clone();

    let reader = BagReader::open(&bag)?;
    let r2 = reader.clone();
    // one pass for the topics, their counts and first log times
    let (recorded, counts, firsts) = tokio::task::spawn_blocking(move || {
        let mut topics = Vec::new();
        let mut counts: Vec<u64> = Vec::new();
        let mut firsts: Vec<u64> = Vec::new();
        r2.read(true, |t, m| {
            if topics.len() < t.len() {
                topics = t.to_vec();
                counts.resize(t.len(), 0);
                firsts.resize(t.len(), u64::MAX);
            }
            counts[m.topic] += 1;
            firsts[m.topic] = firsts[m.topic].min(m.log_time_ns);
            ControlFlow::Continue(())
        })
        .map(|_| (topics, counts, firsts))
    })
    .await
    .context("reading the bag")??;
    if let Some(only) = &only {
        for t in only {
            if !recorded.iter().any(|r| &r.name == t) {
                anyhow::bail!(
                    "topic {t} is not in {} (it has: {})",
                    bag.display(),
                    recorded
                        .iter()
                        .map(|r| r.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
    }
    // one task per replayed topic: decode, publish (typed), count
    let mut routes: Vec<Option<tokio::sync::mpsc::Sender<Vec<u8>>>> = Vec::new();
    let mut tasks = Vec::new();
    let published: std::sync::Arc<std::sync::Mutex<Counters>> = Default::default();
    let mut skipped_types = Vec::new();
    for t in &recorded {
        let selected = match &only {
            Some(o) => o.contains(&t.name),
            None => t.name != topics::STATUS,
        };
        if !selected || t.message_encoding != "cdr" {
            routes.push(None);
            continue;
        }
        let name = t.name.clone();
        let published = published.clone();
        let pushed = crate::with_message_type!(&t.type_name, T => {
            let p = ctx.bus.publisher::<T>(&name)?;
            let (tx, mut rx) = tokio::sync::mpsc::channel::<Vec<u8>>(1024);
            let node = node.clone();
            tasks.push(tokio::spawn(async move {
                let n = p.wait_for_subscribers(want, startup).await;
                if n < want {
                    tracing::warn!("{node}: {n} of {want} subscribers of {name} after {startup:?}; going on");
                }
                let mut bad = 0u64;
                while let Some(b) = rx.recv().await {
                    match cdr::decode::<T>(&b) {
                        Ok(m) => {
                            p.publish(m).await?;
                            if let Ok(mut c) = published.lock() {
                                c.sent(&name);
                            }
                        }
                        Err(e) => {
                            bad += 1;
                            if bad == 1 {
                                tracing::warn!("{node}: {name}: a message does not decode ({e}); skipped");
                            }
                        }
                    }
                }
                // the writer goes back to the node, which keeps it until it has lingered:
                // dropping it would discard what the readers have not acknowledged yet
                let keep: Box<dyn std::any::Any + Send> = Box::new(p);
                anyhow::Ok((bad, keep))
            }));
            Some(tx)
        }, else => {
            skipped_types.push(format!("{} ({})", t.name, t.type_name));
            None
        });
        routes.push(pushed);
    }
    if !skipped_types.is_empty() {
        tracing::warn!(
            "{node}: not replayed, types survfuse does not know: {}",
            skipped_types.join(", ")
        );
    }
    if routes.iter().all(Option::is_none) {
        anyhow::bail!("{}: nothing to replay", bag.display());
    }
    let total: u64 = counts
        .iter()
        .zip(&routes)
        .filter(|(_, r)| r.is_some())
        .map(|(c, _)| *c)
        .sum();
    let first_ns = firsts
        .iter()
        .zip(&routes)
        .filter(|(_, r)| r.is_some())
        .map(|(f, _)| *f)
        .min()
        .unwrap_or(0);
    let status = ctx.bus.publisher::<StreamStatus>(topics::STATUS)?;
    let mut counters = Counters::default();

    let (tx, mut rx) = tokio::sync::mpsc::channel::<Read>(4096);
    let stop = ctx.shutdown.clone();
    let start_ns = first_ns.saturating_add(offset_ns);
    let reading = tokio::task::spawn_blocking(move || {
        loop {
            let r = reader.read(true, |_, m| {
                if stop.is_cancelled() {
                    return ControlFlow::Break(());
                }
                if m.log_time_ns < start_ns {
                    return ControlFlow::Continue(());
                }
                let item = Read::Message(Routed {
                    topic: m.topic,
                    log_time_ns: m.log_time_ns,
                    data: m.data,
                });
                if tx.blocking_send(item).is_err() {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            });
            let item = match r {
                Ok(s) => Read::Pass { damaged: s.damaged },
                Err(e) => Read::Failed(e.to_string()),
            };
            let failed = matches!(item, Read::Failed(_));
            if tx.blocking_send(item).is_err() || failed || !looping || stop.is_cancelled() {
                break;
            }
        }
    });

    let mut pace: Option<(u64, tokio::time::Instant)> = None;
    let mut high_ns = 0u64;
    let mut last_status = tokio::time::Instant::now();
    let mut routed = 0u64;
    let mut damaged: Option<String> = None;
    let mut failure: Option<String> = None;
    loop {
        let item = tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            i = rx.recv() => match i { Some(i) => i, None => break },
        };
        match item {
            Read::Message(m) => {
                let Some(Some(route)) = routes.get(m.topic) else {
                    continue;
                };
                if let Some(rate) = rate {
                    high_ns = high_ns.max(m.log_time_ns);
                    let (t0, w0) = *pace.get_or_insert((high_ns, tokio::time::Instant::now()));
                    let due = w0 + Duration::from_secs_f64((high_ns - t0) as f64 / 1e9 / rate);
                    tokio::time::sleep_until(due).await;
                }
                if route.send(m.data).await.is_err() {
                    failure = Some("a publisher stopped".into());
                    break;
                }
                routed += 1;
                if last_status.elapsed() >= Duration::from_secs(1) {
                    last_status = tokio::time::Instant::now();
                    if let Ok(c) = published.lock() {
                        counters.published = c.published.clone();
                        counters.activity = c.activity;
                    }
                    let progress = if total > 0 && !looping {
                        routed as f64 / total as f64
                    } else {
                        -1.0
                    };
                    status
                        .publish(counters.status(
                            &node,
                            progress,
                            false,
                            String::new(),
                            0,
                            high_ns as f64 / 1e9,
                        ))
                        .await?;
                }
            }
            Read::Pass { damaged: d } => {
                if d.is_some() {
                    damaged = d;
                }
                pace = None;
                high_ns = 0;
                if !looping {
                    break;
                }
            }
            Read::Failed(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    drop(rx);
    let _ = reading.await;
    // let every topic's queue drain into DDS before the final count
    routes.clear();
    let mut undecodable = 0u64;
    let mut writers = Vec::new();
    for t in tasks {
        match t.await {
            Ok(Ok((bad, w))) => {
                undecodable += bad;
                writers.push(w);
            }
            Ok(Err(e)) => failure = Some(format!("{e:#}")),
            Err(e) => failure = Some(format!("publisher task: {e}")),
        }
    }
    if let Ok(c) = published.lock() {
        counters.published = c.published.clone();
        counters.activity = c.activity;
    }
    counters.dropped = undecodable;
    let sent: u64 = counters.published.values().sum();
    if let Some(d) = &damaged {
        tracing::warn!("{node}: the bag is damaged; replayed up to the damage: {d}");
    }
    let summary = format!(
        "{sent} messages on {} topics from {}{}{}",
        counters.published.len(),
        bag.display(),
        if undecodable > 0 {
            format!(", {undecodable} undecodable skipped")
        } else {
            String::new()
        },
        match &damaged {
            Some(_) => ", stopped at damage",
            None => "",
        }
    );
    super::runtime::publish_final(
        &ctx.bus,
        &status,
        counters.status(&node, 1.0, true, summary.clone(), 0, high_ns as f64 / 1e9),
        linger,
    )
    .await?;
    drop(writers);
    if let Some(f) = failure {
        anyhow::bail!("{node}: {f}");
    }
    Ok(NodeReport {
        node,
        lost_data: undecodable > 0 || damaged.is_some(),
        summary,
    })
}
