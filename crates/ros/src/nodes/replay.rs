//! `replay`: publishes the messages of a bag (ours or rosbag2's: a bag folder or a bare
//! `.mcap`) on their recorded topics, with the recorded timing scaled, or as fast as the
//! subscribers take them, then publishes its end of stream (node name `replay` by default,
//! which is what `asterix_ingest` in topic mode waits for).
//!
//! Parameters: `survfuse node replay --help`.
//!
//! Topics of a type survfuse does not know are skipped and named in the log.

use std::ops::ControlFlow;
use std::time::Duration;

use super::params::Seconds;
use super::runner::{Ending, Feed, FeedEnd, Node, Setup};
use crate::bag::BagReader;
use crate::{cdr, topics};

crate::node_params! {
    /// Parameters of `replay`.
    pub struct ReplayParams {
        /// The bag: a rosbag2 folder or a bare .mcap file.
        bag: Option<std::path::PathBuf> = None,
        /// A factor on the recorded timing (1 = as recorded), or `max`: no pacing, reliable
        /// delivery paces it.
        rate: String = "1".to_string(),
        /// Start again at the end, until SIGINT/SIGTERM.
        r#loop: bool = false,
        /// Topics to replay (default: every recorded topic of a survfuse type except
        /// /surveillance/status).
        topics: Option<Vec<String>> = None,
        /// Skip the first seconds of the bag.
        start_offset_s: Seconds = Seconds(0.0),
    }
}

/// One message of the bag, routed to its topic's publisher.
pub struct Routed {
    topic: usize,
    log_time_ns: u64,
    data: Vec<u8>,
}

/// What the node receives from its bag reader.
pub enum Input {
    /// A message.
    Message(Routed),
    /// The end of one pass over the bag.
    Pass(Option<String>),
}

type Keep = Box<dyn std::any::Any + Send>;

/// The node.
pub struct Replay {
    routes: Vec<Option<tokio::sync::mpsc::Sender<Vec<u8>>>>,
    tasks: Vec<tokio::task::JoinHandle<anyhow::Result<(u64, Keep)>>>,
    writers: Vec<Keep>,
    rate: Option<f64>,
    looping: bool,
    pace: Option<(u64, tokio::time::Instant)>,
    high_ns: u64,
    routed: u64,
    total: u64,
    damaged: Option<String>,
    bag: std::path::PathBuf,
    name: String,
    _reading: tokio::task::JoinHandle<()>,
}

fn spawn_reading(
    reader: BagReader,
    start_ns: u64,
    looping: bool,
    feed: Feed<Input>,
    stop: tokio_util::sync::CancellationToken,
) -> tokio::task::JoinHandle<()> {
    tokio::task::spawn_blocking(move || {
        loop {
            let r = reader.read(true, |_, m| {
                if stop.is_cancelled() {
                    return ControlFlow::Break(());
                }
                if m.log_time_ns < start_ns {
                    return ControlFlow::Continue(());
                }
                let item = Input::Message(Routed {
                    topic: m.topic,
                    log_time_ns: m.log_time_ns,
                    data: m.data,
                });
                if feed.blocking_send(item) {
                    ControlFlow::Continue(())
                } else {
                    ControlFlow::Break(())
                }
            });
            match r {
                Ok(s) => {
                    if !feed.blocking_send(Input::Pass(s.damaged)) {
                        return;
                    }
                }
                Err(e) => {
                    feed.blocking_end(FeedEnd {
                        dropped: 0,
                        lost: true,
                        error: Some(e.to_string()),
                    });
                    return;
                }
            }
            if !looping || stop.is_cancelled() {
                break;
            }
        }
        feed.blocking_end(FeedEnd::default());
    })
}

impl Node for Replay {
    type Params = ReplayParams;
    type Input = Input;
    const EXEC: &'static str = "replay";
    const ABOUT: &'static str = "publishes the messages of a bag on their recorded topics";

    fn upstream(_: &ReplayParams) -> Vec<String> {
        Vec::new()
    }

    async fn create(p: ReplayParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        let Some(bag) = p.bag.clone() else {
            return Err(super::params::ParamError::Value {
                name: "bag".into(),
                reason: "required: a bag folder or an .mcap file".into(),
            }
            .into());
        };
        let rate = match p.rate.as_str() {
            "max" => None,
            r => match r.parse::<f64>() {
                Ok(x) if x > 0.0 && x.is_finite() && x < 1e9 => Some(x),
                _ => {
                    return Err(super::params::ParamError::Value {
                        name: "rate".into(),
                        reason: format!("'{r}': a positive factor or 'max'"),
                    }
                    .into());
                }
            },
        };
        let offset_ns = (p.start_offset_s.0 * 1e9) as u64;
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
        .await??;
        if let Some(only) = &p.topics {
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
        let mut routes = Vec::new();
        let mut tasks = Vec::new();
        let mut skipped_types = Vec::new();
        for t in &recorded {
            let selected = match &p.topics {
                Some(o) => o.contains(&t.name),
                None => t.name != topics::STATUS,
            };
            if !selected || t.message_encoding != "cdr" {
                routes.push(None);
                continue;
            }
            let name = t.name.clone();
            let node = s.name.clone();
            let pushed = crate::with_message_type!(&t.type_name, T => {
                let p = s.publisher::<T>(&name)?;
                let (tx, mut rx) = tokio::sync::mpsc::channel::<Vec<u8>>(1024);
                tasks.push(tokio::spawn(async move {
                    let mut bad = 0u64;
                    while let Some(b) = rx.recv().await {
                        match cdr::decode::<T>(&b) {
                            Ok(m) => p.send(m).await?,
                            Err(e) => {
                                bad += 1;
                                if bad == 1 {
                                    tracing::warn!("{node}: {name}: a message does not decode ({e}); skipped");
                                }
                            }
                        }
                    }
                    // the writer goes back to the node, which keeps it until it has
                    // lingered: dropping it would discard what readers have not acknowledged
                    let keep: Keep = Box::new(p);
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
                "{}: not replayed, types survfuse does not know: {}",
                s.name,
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
        let feed = s.feed();
        let reading = spawn_reading(
            reader,
            first_ns.saturating_add(offset_ns),
            p.r#loop,
            feed,
            s.shutdown.clone(),
        );
        Ok(Replay {
            routes,
            tasks,
            writers: Vec::new(),
            rate,
            looping: p.r#loop,
            pace: None,
            high_ns: 0,
            routed: 0,
            total,
            damaged: None,
            bag,
            name: s.name.clone(),
            _reading: reading,
        })
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        match i {
            Input::Message(m) => {
                let Some(Some(route)) = self.routes.get(m.topic) else {
                    return Ok(());
                };
                if let Some(rate) = self.rate {
                    self.high_ns = self.high_ns.max(m.log_time_ns);
                    let (t0, w0) = *self
                        .pace
                        .get_or_insert((self.high_ns, tokio::time::Instant::now()));
                    let due = w0
                        + Duration::try_from_secs_f64(
                            ((self.high_ns - t0) as f64 / 1e9 / rate).min(1e9),
                        )
                        .unwrap_or_default();
                    tokio::time::sleep_until(due).await;
                }
                if route.send(m.data).await.is_err() {
                    anyhow::bail!("{}: a publisher stopped", self.name);
                }
                self.routed += 1;
            }
            Input::Pass(damaged) => {
                if damaged.is_some() {
                    self.damaged = damaged;
                }
                self.pace = None;
                self.high_ns = 0;
            }
        }
        Ok(())
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        // let every topic's queue drain into DDS before the final count
        self.routes.clear();
        let mut undecodable = 0u64;
        let mut failure = None;
        for t in std::mem::take(&mut self.tasks) {
            match t.await {
                Ok(Ok((bad, w))) => {
                    undecodable += bad;
                    self.writers.push(w);
                }
                Ok(Err(e)) => failure = Some(crate::error::said_once(&e)),
                Err(e) => failure = Some(format!("publisher task: {e}")),
            }
        }
        if let Some(f) = failure {
            anyhow::bail!("{}: {f}", self.name);
        }
        if let Some(d) = &self.damaged {
            tracing::warn!(
                "{}: the bag is damaged; replayed up to the damage: {d}",
                self.name
            );
        }
        Ok(Ending {
            summary: format!(
                "{} messages from {}{}{}",
                self.routed,
                self.bag.display(),
                if undecodable > 0 {
                    format!(", {undecodable} undecodable skipped")
                } else {
                    String::new()
                },
                match &self.damaged {
                    Some(_) => ", stopped at damage",
                    None => "",
                }
            ),
            lost_data: undecodable > 0 || self.damaged.is_some(),
            dropped: undecodable,
            errors: 0,
        })
    }

    fn progress(&self) -> (f64, f64) {
        let p = if self.total > 0 && !self.looping {
            self.routed as f64 / self.total as f64
        } else {
            -1.0
        };
        (p, self.high_ns as f64 / 1e9)
    }
}
