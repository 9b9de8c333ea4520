//! `recorder`: subscribes to survfuse topics and writes them into a rosbag2 MCAP bag
//! ([`crate::bag`]).
//!
//! Parameters: `bag` (the bag folder to create; default `rosbag2_<UTC date>-<time>`),
//! `topics` (a list; default every survfuse topic), `topics_regex` (keep only topics that
//! match), `log_time` (`receive`, the default: the time the recorder took the message, as
//! `ros2 bag record` does; or `stamp`: the message's `header.stamp`, for offline recordings
//! whose replay should follow the data's own timing), `flush_interval_s` (finish a chunk at
//! least this often, default 1, so a crash loses at most that much), `chunk_size` (bytes,
//! default 1 MiB), `end_after` (nodes whose end of stream ends the recording once their
//! messages are in; default none: record until SIGINT/SIGTERM), `eos_timeout_s`.
//!
//! The publish time of every message is its `header.stamp`.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::Context;

use super::runtime::{NodeContext, NodeReport, eos_watch};
use crate::bag::{BagTopic, BagWriter, WriterOptions};
use crate::ros::msg::StreamStatus;
use crate::ros::{cdr, topics};

enum Item {
    Message {
        topic: usize,
        at_ns: u64,
        data: Vec<u8>,
    },
    Flush,
}

fn wall_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

fn default_bag_name() -> String {
    let s = wall_ns() / 1_000_000_000;
    let days = (s / 86_400) as i64;
    let (y, m, d) = crate::time::civil_from_days(days);
    let tod = s % 86_400;
    format!(
        "rosbag2_{y:04}_{m:02}_{d:02}-{:02}_{:02}_{:02}",
        tod / 3600,
        tod / 60 % 60,
        tod % 60
    )
}

/// Runs the node.
pub async fn run(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a = &ctx.args;
    let bag = a
        .path("bag")
        .unwrap_or_else(|| std::path::PathBuf::from(default_bag_name()));
    let by_stamp = match a.str("log_time").as_deref() {
        None | Some("receive") => false,
        Some("stamp") => true,
        Some(other) => anyhow::bail!("parameter log_time: '{other}' (receive or stamp)"),
    };
    let flush_every = Duration::from_secs_f64(a.f64("flush_interval_s")?.unwrap_or(1.0).max(0.01));
    let chunk_size = a.u64("chunk_size")?.unwrap_or(1 << 20);
    let wanted: Vec<String> = match a.list("topics")? {
        Some(t) => t,
        None => topics::TOPICS
            .iter()
            .map(|(t, _, _)| t.to_string())
            .collect(),
    };
    let regex = match a.str("topics_regex") {
        Some(r) => Some(regex::Regex::new(&r).with_context(|| format!("topics_regex '{r}'"))?),
        None => None,
    };
    let mut eos = eos_watch(a, &[])?;
    let mut selected: Vec<(String, &'static str)> = Vec::new();
    for t in &wanted {
        let Some((_, ty, _)) = topics::TOPICS.iter().find(|(n, _, _)| *n == t.as_str()) else {
            anyhow::bail!(
                "topic {t}: not a survfuse topic (topics: {})",
                topics::TOPICS
                    .iter()
                    .map(|(t, _, _)| *t)
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        };
        if regex.as_ref().is_none_or(|r| r.is_match(t)) {
            selected.push((t.clone(), ty));
        }
    }
    if selected.is_empty() {
        anyhow::bail!("no topic to record (topics {wanted:?}, topics_regex {regex:?})");
    }

    let mut writer = BagWriter::create(
        &bag,
        &WriterOptions {
            chunk_size,
            ..Default::default()
        },
    )?;
    let mut handles = Vec::new();
    let (tx, mut rx) = tokio::sync::mpsc::channel::<Item>(16_384);
    let received: Arc<Mutex<BTreeMap<String, u64>>> = Arc::default();
    let mut tasks = Vec::new();
    let mut recorded_names = Vec::new();
    for (i, (topic, ty)) in selected.iter().enumerate() {
        let resolved = ctx.bus.resolve(topic);
        handles.push(writer.add_topic(BagTopic::ours(&resolved, ty, topics::qos_of(topic))?)?);
        recorded_names.push(resolved.clone());
        crate::with_message_type!(ty, T => {
            let mut sub = ctx.bus.subscriber::<T>(topic)?;
            let tx = tx.clone();
            let received = received.clone();
            tasks.push(tokio::spawn(async move {
                while let Some(m) = sub.recv().await {
                    let at_ns = wall_ns();
                    let data = match cdr::encode(&m) {
                        Ok(d) => d,
                        Err(e) => {
                            tracing::warn!("{}: not recorded: {e}", sub.topic());
                            continue;
                        }
                    };
                    if let Ok(mut r) = received.lock() {
                        *r.entry(sub.topic().to_string()).or_default() += 1;
                    }
                    if tx.send(Item::Message { topic: i, at_ns, data }).await.is_err() {
                        break;
                    }
                }
            }));
        }, else => anyhow::bail!("topic {topic}: no message type {ty}"));
    }
    // end of stream comes on the status topic, recorded or not
    let mut status_in = ctx.bus.subscriber::<StreamStatus>(topics::STATUS)?;
    ctx.ready.notify_one();
    let node = a.name.clone();
    let bag_shown = bag.display().to_string();
    tracing::info!(
        "{node}: recording {} topics into {bag_shown}",
        selected.len()
    );

    let writer_task = tokio::task::spawn_blocking(move || -> anyhow::Result<_> {
        let mut last_flush = Instant::now();
        let mut errors = 0u64;
        while let Some(item) = rx.blocking_recv() {
            match item {
                Item::Message { topic, at_ns, data } => {
                    let stamp_ns = cdr::header_stamp(&data).and_then(|t| {
                        (t.sec >= 0).then(|| t.sec as u64 * 1_000_000_000 + u64::from(t.nanosec))
                    });
                    let log = if by_stamp {
                        stamp_ns.unwrap_or(at_ns)
                    } else {
                        at_ns
                    };
                    if let Err(e) =
                        writer.write(handles[topic], log, stamp_ns.unwrap_or(at_ns), &data)
                    {
                        errors += 1;
                        if errors == 1 {
                            tracing::error!("{e}");
                        }
                    }
                }
                Item::Flush => {}
            }
            if last_flush.elapsed() >= flush_every {
                last_flush = Instant::now();
                writer.flush()?;
            }
        }
        let n = writer.message_count();
        Ok((writer.finish()?, n, errors))
    });

    let mut tick = tokio::time::interval(flush_every.min(Duration::from_millis(200)));
    let subscribed: Vec<&str> = recorded_names.iter().map(String::as_str).collect();
    let mut missing_at_end = 0u64;
    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => break,
            s = status_in.recv() => match s {
                Some(s) => eos.on_status(s),
                None => break,
            },
            _ = tick.tick() => {
                let _ = tx.send(Item::Flush).await;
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
    let (summary, n, errors) = writer_task.await.context("bag writer")??;
    let size = std::fs::metadata(&summary.file).map_or(0, |m| m.len());
    Ok(NodeReport {
        node,
        lost_data: missing_at_end > 0 || errors > 0,
        summary: format!(
            "{n} messages on {} topics into {} ({:.2} MB){}",
            summary.counts.values().filter(|c| **c > 0).count(),
            summary.dir.display(),
            size as f64 / 1e6,
            if missing_at_end > 0 {
                format!("; {missing_at_end} messages missing")
            } else {
                String::new()
            }
        ),
    })
}
