//! `recorder`: subscribes to survfuse topics and writes them into a rosbag2 MCAP bag
//! ([`crate::bag`]).
//!
//! Parameters: `survfuse node recorder --help`. Without `end_after` it records until
//! SIGINT/SIGTERM; with it, until those nodes have ended and their messages are in.
//!
//! The publish time of every message is its `header.stamp`. The bag's `custom_data` keeps
//! the system reference point the messages name (`survfuse.reference_lat_deg`,
//! `survfuse.reference_lon_deg`) and the recording date (`survfuse.date`), so that replaying
//! or viewing the bag needs no parameters.

use std::time::{Duration, Instant};

use anyhow::Context;

use super::params::Seconds;
use super::runner::{Ending, Node, Setup};
use crate::bag::{BagTopic, BagWriter, WriterOptions};
use crate::msg::{RosMessage as _, Time};
use crate::{cdr, topics};
use survfuse_core::geo::SystemPlane;

crate::node_params! {
    /// Parameters of `recorder`.
    pub struct RecorderParams {
        /// The bag folder to create (default `rosbag2_<UTC date>-<time>`).
        bag: Option<std::path::PathBuf> = None,
        /// Topics to record (default: every survfuse topic).
        topics: Option<Vec<String>> = None,
        /// Keep only the topics that match this regular expression.
        topics_regex: Option<String> = None,
        /// Log time of each message: `receive` (when the recorder took it, as `ros2 bag
        /// record` does) or `stamp` (its header.stamp: replays follow the data's own timing).
        log_time: String = "receive".to_string(),
        /// Finish a chunk at least this often (a crash loses at most that much), s.
        flush_interval_s: Seconds = Seconds(1.0),
        /// Target chunk size, bytes.
        chunk_size: u64 = 1 << 20,
    }
}

enum Item {
    Message {
        topic: usize,
        at_ns: u64,
        data: Vec<u8>,
        stamp: Option<Time>,
    },
    Flush,
}

/// A message as the recorder takes it.
pub struct Input {
    topic: usize,
    at_ns: u64,
    data: Vec<u8>,
    /// Its stamp when it has no header to read it from ([`RosMessage::stamp`]).
    stamp: Option<Time>,
}

fn wall_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

fn default_bag_name() -> String {
    let s = wall_ns() / 1_000_000_000;
    let days = (s / 86_400) as i64;
    let (y, m, d) = survfuse_core::time::civil_from_days(days);
    let tod = s % 86_400;
    format!(
        "rosbag2_{y:04}_{m:02}_{d:02}-{:02}_{:02}_{:02}",
        tod / 3600,
        tod / 60 % 60,
        tod % 60
    )
}

type Written = (crate::bag::BagSummary, u64, u64);

/// The node.
pub struct Recorder {
    tx: Option<tokio::sync::mpsc::Sender<Item>>,
    writer: Option<tokio::task::JoinHandle<anyhow::Result<Written>>>,
    custom: std::sync::Arc<std::sync::Mutex<Vec<(String, String)>>>,
    plane: Option<SystemPlane>,
    date_days: Option<i64>,
    bag: String,
    /// Per recorded topic: whether its type begins with a header.
    headed: Vec<bool>,
}

impl Node for Recorder {
    type Params = RecorderParams;
    type Input = Input;
    const EXEC: &'static str = "recorder";
    const ABOUT: &'static str = "records survfuse topics into a rosbag2 MCAP bag";

    fn upstream(_: &RecorderParams) -> Vec<String> {
        Vec::new()
    }

    async fn create(p: RecorderParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        let bag = p
            .bag
            .clone()
            .unwrap_or_else(|| std::path::PathBuf::from(default_bag_name()));
        let by_stamp = match p.log_time.as_str() {
            "receive" => false,
            "stamp" => true,
            other => {
                return Err(super::params::ParamError::Value {
                    name: "log_time".into(),
                    reason: format!("'{other}' (receive or stamp)"),
                }
                .into());
            }
        };
        let flush_every = p.flush_interval_s.duration().max(Duration::from_millis(10));
        let wanted: Vec<String> = match &p.topics {
            Some(t) => t.clone(),
            None => topics::TOPICS
                .iter()
                .map(|(t, _, _)| t.to_string())
                .collect(),
        };
        let regex = match &p.topics_regex {
            Some(r) => {
                Some(
                    regex::Regex::new(r).map_err(|e| super::params::ParamError::Value {
                        name: "topics_regex".into(),
                        reason: e.to_string(),
                    })?,
                )
            }
            None => None,
        };
        let mut selected: Vec<(String, &'static str)> = Vec::new();
        for t in &wanted {
            let Some((_, ty, _)) = topics::TOPICS.iter().find(|(n, _, _)| *n == t.as_str()) else {
                return Err(super::params::ParamError::Value {
                    name: "topics".into(),
                    reason: format!(
                        "{t} is not a survfuse topic (topics: {})",
                        topics::TOPICS
                            .iter()
                            .map(|(t, _, _)| *t)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                }
                .into());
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
                chunk_size: p.chunk_size.max(1024),
                ..Default::default()
            },
        )?;
        let mut handles = Vec::new();
        let mut headed = Vec::new();
        for (i, (topic, ty)) in selected.iter().enumerate() {
            let resolved = s.bus.resolve(topic);
            let bt = BagTopic::ours(&resolved, ty, topics::qos_of(topic))?;
            headed.push(crate::msgdef::starts_with_header(&bt.short_type()));
            handles.push(writer.add_topic(bt)?);
            crate::with_message_type!(ty, T => {
                s.subscribe_with::<T>(topic, move |m: T| {
                    let at_ns = wall_ns();
                    Input {
                        topic: i,
                        at_ns,
                        data: cdr::encode(&m).unwrap_or_default(),
                        stamp: m.stamp(),
                    }
                })?;
            }, else => anyhow::bail!("topic {topic}: no message type {ty}"));
        }
        tracing::info!(
            "{}: recording {} topics into {}",
            s.name,
            selected.len(),
            bag.display()
        );
        let custom: std::sync::Arc<std::sync::Mutex<Vec<(String, String)>>> = Default::default();
        let custom_w = custom.clone();
        let (tx, mut rx) = tokio::sync::mpsc::channel::<Item>(16_384);
        let headed_w = headed.clone();
        let writer_task = tokio::task::spawn_blocking(move || -> anyhow::Result<Written> {
            let headed = headed_w;
            let mut last_flush = Instant::now();
            let mut errors = 0u64;
            while let Some(item) = rx.blocking_recv() {
                match item {
                    Item::Message {
                        topic,
                        at_ns,
                        data,
                        stamp,
                    } => {
                        if data.is_empty() {
                            errors += 1;
                            continue;
                        }
                        let stamp = stamp.or_else(|| {
                            if headed.get(topic).copied().unwrap_or(false) {
                                cdr::header_stamp(&data)
                            } else {
                                None
                            }
                        });
                        let stamp_ns = stamp.and_then(|t| {
                            (t.sec >= 0)
                                .then(|| t.sec as u64 * 1_000_000_000 + u64::from(t.nanosec))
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
            if let Ok(c) = custom_w.lock() {
                for (k, v) in c.iter() {
                    writer.set_custom(k, v);
                }
            }
            let n = writer.message_count();
            Ok((writer.finish()?, n, errors))
        });
        Ok(Recorder {
            tx: Some(tx),
            writer: Some(writer_task),
            custom,
            plane: s.common.plane,
            date_days: s.common.date_given.then_some(s.common.date_days),
            bag: bag.display().to_string(),
            headed,
        })
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        if self.plane.is_none()
            && self.headed.get(i.topic).copied().unwrap_or(false)
            && let Some(p) = cdr::header_frame(&i.data)
                .as_deref()
                .and_then(SystemPlane::from_frame_id)
        {
            self.plane = Some(p);
            if self.date_days.is_none()
                && let Some(t) = cdr::header_stamp(&i.data)
            {
                self.date_days = Some(i64::from(t.sec).div_euclid(86_400));
            }
        }
        if let Some(tx) = &self.tx
            && tx
                .send(Item::Message {
                    topic: i.topic,
                    at_ns: i.at_ns,
                    data: i.data,
                    stamp: i.stamp,
                })
                .await
                .is_err()
        {
            anyhow::bail!("the bag writer stopped");
        }
        Ok(())
    }

    async fn on_tick(&mut self) -> anyhow::Result<()> {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Item::Flush).await;
        }
        Ok(())
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        if let Ok(mut c) = self.custom.lock() {
            if let Some(p) = &self.plane {
                c.push((
                    "survfuse.reference_lat_deg".into(),
                    format!("{:.9}", p.reference.lat_deg()),
                ));
                c.push((
                    "survfuse.reference_lon_deg".into(),
                    format!("{:.9}", p.reference.lon_deg()),
                ));
            }
            if let Some(d) = self.date_days {
                c.push(("survfuse.date".into(), survfuse_core::time::format_date(d)));
            }
        }
        self.tx = None;
        let Some(w) = self.writer.take() else {
            anyhow::bail!("{}: ended twice", self.bag);
        };
        let (summary, n, errors) = w.await.context("bag writer")??;
        let size = std::fs::metadata(&summary.file).map_or(0, |m| m.len());
        Ok(Ending {
            summary: format!(
                "{n} messages on {} topics into {} ({:.2} MB)",
                summary.counts.values().filter(|c| **c > 0).count(),
                summary.dir.display(),
                size as f64 / 1e6,
            ),
            lost_data: errors > 0,
            dropped: errors,
            errors,
        })
    }
}
