//! The one node lifecycle. A node says what it subscribes to and publishes, and what it does
//! with each input, on a tick and at the end ([`Node`]); [`run`] does the rest, the same way
//! for every node:
//!
//! 1. typed parameters ([`super::params::Params`]): every value checked, an error naming
//!    the parameter, unknown names named in a warning;
//! 2. the node's subscriptions and publishers; in one process, the launcher is told it is
//!    ready (so sources start after their subscribers exist);
//! 3. over DDS, start-up matching that cannot be miscounted: with `peers` (the launcher
//!    passes every node of the launch), a node waits until each peer has announced itself
//!    on `/surveillance/status` — a status lists the topics it subscribes to — and until each
//!    of its writers has matched as many readers as there are peers subscribing to that topic;
//!    without peers, a source waits for `wait_for_subscribers` readers of its first topic;
//! 4. the loop: inputs in the order they come, a tick every 200 ms; a status every 200 ms
//!    from a task of its own (so a busy node still reports what it has taken), and every
//!    publication held while a subscribing node is too far behind ([`super::flow`]);
//! 5. the end: the input of a source ends, or every node of `end_after` has ended and every
//!    message they published on this node's topics has arrived (or nothing more came for
//!    `eos_timeout_s`: the loss is counted), or SIGINT/SIGTERM;
//! 6. the node's own end, then the final status repeated for `linger_s` and until every
//!    subscribing node has taken what was published (at most `deliver_timeout_s`): reliable
//!    delivery of the last messages finishes while the writers are still there.

use std::collections::BTreeMap;
use std::future::Future;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::mpsc;

use super::bus::{Bus, Publisher, Source, Subscriber};
use super::common::{Common, CommonParams};
use super::counters::Counters;
use super::flow::{Downstream, Gate};
use super::params::{NodeArgs, Params};
use super::runtime::{EosWatch, NodeContext, NodeReport, Received};
use crate::msg::{RosMessage, StreamStatus};
use crate::topics;

/// How a node ended.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Ending {
    /// One line: what it did.
    pub summary: String,
    /// Whether input was skipped or lost.
    pub lost_data: bool,
    /// Dropped items, for the status.
    pub dropped: u64,
    /// Errors, for the status.
    pub errors: u64,
}

/// A node, written once against the runner.
pub trait Node: Sized + Send + 'static {
    /// Its typed parameters.
    type Params: Params + Send + 'static;
    /// What it receives: one variant per subscribed topic (and feed).
    type Input: Send + 'static;
    /// The executable name.
    const EXEC: &'static str;
    /// One line: what it does.
    const ABOUT: &'static str;

    /// The nodes whose end of stream ends this one, unless `end_after` says otherwise.
    fn upstream(p: &Self::Params) -> Vec<String>;

    /// Creates the node: its publishers and subscriptions, its feed if it has one.
    fn create(
        p: Self::Params,
        setup: &mut Setup<Self::Input>,
    ) -> impl Future<Output = anyhow::Result<Self>> + Send;

    /// Handles one input.
    fn on_input(&mut self, input: Self::Input) -> impl Future<Output = anyhow::Result<()>> + Send;

    /// Handles one input from `from`, the DDS participant that published it (None on the
    /// local bus and for a node's own feed). By default, [`Node::on_input`]: a node that
    /// tells publishers apart (several ingest processes, hot standby) overrides this.
    fn on_input_from(
        &mut self,
        from: Option<Source>,
        input: Self::Input,
    ) -> impl Future<Output = anyhow::Result<()>> + Send {
        let _ = from;
        self.on_input(input)
    }

    /// Called every 200 ms.
    fn on_tick(&mut self) -> impl Future<Output = anyhow::Result<()>> + Send {
        async { Ok(()) }
    }

    /// The end: flush what is open and say what was done (`stopped`: by a signal).
    fn on_end(&mut self, stopped: bool) -> impl Future<Output = anyhow::Result<Ending>> + Send;

    /// Progress 0..1 (negative if unknown) and the data time reached (s since midnight).
    fn progress(&self) -> (f64, f64) {
        (-1.0, 0.0)
    }
}

enum Msg<I> {
    /// From subscription `usize` (`usize::MAX`: the feed), published by the source.
    Input(usize, Option<Source>, I),
    End(FeedEnd),
}

/// How a feed ended.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FeedEnd {
    /// Items skipped or lost by the feed.
    pub dropped: u64,
    /// Whether the feed lost data.
    pub lost: bool,
    /// An error that stopped it.
    pub error: Option<String>,
}

/// A source's feed into its node: items from a file reader, a socket, a thread.
pub struct Feed<I> {
    tx: mpsc::Sender<Msg<I>>,
}

impl<I> Clone for Feed<I> {
    fn clone(&self) -> Self {
        Feed {
            tx: self.tx.clone(),
        }
    }
}

impl<I: Send + 'static> Feed<I> {
    /// Sends an item (waits while the node is busy); false once the node has gone.
    pub async fn send(&self, i: I) -> bool {
        self.tx.send(Msg::Input(usize::MAX, None, i)).await.is_ok()
    }

    /// Sends from a blocking thread.
    pub fn blocking_send(&self, i: I) -> bool {
        self.tx
            .blocking_send(Msg::Input(usize::MAX, None, i))
            .is_ok()
    }

    /// Ends the feed (and the node).
    pub async fn end(&self, e: FeedEnd) {
        let _ = self.tx.send(Msg::End(e)).await;
    }

    /// Ends the feed from a blocking thread.
    pub fn blocking_end(&self, e: FeedEnd) {
        let _ = self.tx.blocking_send(Msg::End(e));
    }
}

/// A publisher that counts what it publishes (for statuses and end of stream) and holds
/// while a subscribing node is `window` messages behind (DDS only; see [`super::flow`]).
pub struct Pub<T: RosMessage> {
    inner: Arc<Publisher<T>>,
    counters: Arc<Mutex<Counters>>,
    gate: Option<Gate>,
}

impl<T: RosMessage> Pub<T> {
    /// Publishes.
    pub async fn send(&self, m: T) -> anyhow::Result<()> {
        if let Some(g) = &self.gate {
            let size = if g.counts_bytes() {
                crate::cdr::encoded_len(&m) as u64
            } else {
                0
            };
            g.hold(size).await;
        }
        self.inner.publish(m).await?;
        if let Ok(mut c) = self.counters.lock() {
            c.sent(self.inner.topic());
        }
        Ok(())
    }

    /// The topic.
    pub fn topic(&self) -> &str {
        self.inner.topic()
    }

    /// Messages published so far.
    pub fn count(&self) -> u64 {
        self.counters
            .lock()
            .ok()
            .and_then(|c| c.published.get(self.inner.topic()).copied())
            .unwrap_or(0)
    }

    /// Readers matched now.
    pub fn subscription_count(&self) -> usize {
        self.inner.subscription_count()
    }
}

/// What a node gets to set itself up.
pub struct Setup<I> {
    /// The node's name (fully qualified).
    pub name: String,
    /// Common settings.
    pub common: Common,
    /// The transport.
    pub bus: Bus,
    /// Cancelled on SIGINT/SIGTERM.
    pub shutdown: tokio_util::sync::CancellationToken,
    tx: mpsc::Sender<Msg<I>>,
    topics_in: Vec<String>,
    first_seq: Vec<FirstSeq>,
    topics_out: Vec<(String, Probe)>,
    counters: Arc<Mutex<Counters>>,
    malformed: Arc<AtomicU64>,
    has_feed: bool,
    tasks: Vec<tokio::task::JoinHandle<()>>,
    downstream: Option<Arc<Downstream>>,
    max_in_flight: u64,
}

/// A subscription's first index (see [`Setup::subscribe_seq`]) from each source.
type FirstSeq = Arc<Mutex<BTreeMap<Option<Source>, u64>>>;

/// Readers a writer has matched.
type Probe = Box<dyn Fn() -> usize + Send + Sync>;

impl<I: Send + 'static> Setup<I> {
    /// Subscribes to `topic`; each message becomes an input through `map`.
    pub fn subscribe<T: RosMessage>(
        &mut self,
        topic: &str,
        map: fn(T) -> I,
    ) -> anyhow::Result<String> {
        self.subscribe_with(topic, map)
    }

    /// Subscribes to `topic` with a mapping closure.
    pub fn subscribe_with<T: RosMessage>(
        &mut self,
        topic: &str,
        map: impl Fn(T) -> I + Send + 'static,
    ) -> anyhow::Result<String> {
        self.subscribe_inner(topic, map, None)
    }

    /// Subscribes to a topic whose messages carry their index on it (`seq`): a node that
    /// joins late (restarted) then knows how many it missed before its first, and does not
    /// wait for them at the end.
    pub fn subscribe_seq<T: RosMessage>(
        &mut self,
        topic: &str,
        map: fn(T) -> I,
        seq: fn(&T) -> u64,
    ) -> anyhow::Result<String> {
        self.subscribe_inner(topic, map, Some(seq))
    }

    fn subscribe_inner<T: RosMessage>(
        &mut self,
        topic: &str,
        map: impl Fn(T) -> I + Send + 'static,
        seq: Option<fn(&T) -> u64>,
    ) -> anyhow::Result<String> {
        let mut sub: Subscriber<T> = self.bus.subscriber::<T>(topic)?;
        let resolved = sub.topic().to_string();
        let idx = self.topics_in.len();
        self.topics_in.push(resolved.clone());
        let first = FirstSeq::default();
        self.first_seq.push(first.clone());
        let tx = self.tx.clone();
        let malformed = self.malformed.clone();
        self.tasks.push(tokio::spawn(async move {
            let mut seen_bad = 0;
            // the sources seen so far (a few): the shared map is locked once per source
            let mut sources: Vec<Option<Source>> = Vec::new();
            while let Some((m, from)) = sub.recv_from().await {
                if sub.malformed > seen_bad {
                    malformed.fetch_add(sub.malformed - seen_bad, Ordering::Relaxed);
                    seen_bad = sub.malformed;
                }
                if let Some(seq) = seq
                    && !sources.contains(&from)
                    && let Ok(mut f) = first.lock()
                {
                    sources.push(from);
                    f.entry(from).or_insert_with(|| seq(&m));
                }
                if tx.send(Msg::Input(idx, from, map(m))).await.is_err() {
                    break;
                }
            }
        }));
        Ok(resolved)
    }

    /// A publisher on `topic`, held while a subscribing node is behind by the topic's
    /// window (the `max_in_flight` parameter, else the topic table's).
    pub fn publisher<T: RosMessage>(&mut self, topic: &str) -> anyhow::Result<Pub<T>> {
        let q = topics::qos_of(topic);
        let window = match self.max_in_flight {
            0 => q.in_flight,
            n => n,
        };
        self.publisher_window(topic, window, q.in_flight_bytes)
    }

    /// A publisher on `topic` held at `window` messages (0: never held) and `max_bytes`
    /// (0: no limit) in flight.
    fn publisher_window<T: RosMessage>(
        &mut self,
        topic: &str,
        window: u64,
        max_bytes: u64,
    ) -> anyhow::Result<Pub<T>> {
        let inner = Arc::new(self.bus.publisher::<T>(topic)?);
        let probe = inner.clone();
        let resolved = inner.topic().to_string();
        self.topics_out.push((
            resolved.clone(),
            Box::new(move || probe.subscription_count()),
        ));
        if let Ok(mut c) = self.counters.lock() {
            // listed at 0, so that subscribers' statuses give their baseline at once
            c.published.entry(resolved.clone()).or_default();
        }
        let gate = if window > 0 && self.bus.is_dds() {
            let d = match &self.downstream {
                Some(d) => d.clone(),
                None => {
                    let d = Arc::new(Downstream::new(self.name.clone(), self.counters.clone()));
                    self.downstream = Some(d.clone());
                    d
                }
            };
            Some(Gate::new(d, resolved.clone(), window, max_bytes))
        } else {
            None
        };
        Ok(Pub {
            inner,
            counters: self.counters.clone(),
            gate,
        })
    }

    /// What the node's subscribers have taken (for its time held); `None` without flow
    /// control.
    pub fn downstream(&self) -> Option<Arc<Downstream>> {
        self.downstream.clone()
    }

    /// The node's feed (a source: the node ends when the feed ends).
    pub fn feed(&mut self) -> Feed<I> {
        self.has_feed = true;
        Feed {
            tx: self.tx.clone(),
        }
    }
}

/// The node's status now, from its counters.
fn status_of(
    counters: &Mutex<Counters>,
    name: &str,
    date_days: i64,
    progress: f64,
    eos: bool,
    message: String,
    time_s: f64,
) -> StreamStatus {
    counters
        .lock()
        .map(|c| c.status(name, progress, eos, message, date_days, time_s))
        .unwrap_or_default()
}

/// How often a node publishes its status.
const STATUS_PERIOD: Duration = Duration::from_millis(200);

fn base_name(n: &str) -> &str {
    n.rsplit('/').next().unwrap_or(n)
}

/// The parameter `--help` of a node kind.
pub fn help<N: Node>() -> String {
    let mut t = format!("{}: {}\n\n", N::EXEC, N::ABOUT);
    t += &super::params::help_table(
        "Parameters (-p NAME:=VALUE, or a parameter file):",
        &N::Params::docs(),
    );
    t += "\n";
    t += &super::params::help_table("Parameters of every node:", &CommonParams::docs());
    t
}

/// The statuses a node's loop reads, with the participant each came from.
type StatusRx = mpsc::UnboundedReceiver<(StreamStatus, Option<Source>)>;

/// Reads the node's one status subscription in a task of its own: each status goes to the
/// flow control at once (a node whose loop waits on a held publisher still sees its
/// subscribers catch up) and on to the loop. Returns the loop's end, the task, and the
/// count of statuses that did not decode.
fn status_hub(
    mut sub: Subscriber<StreamStatus>,
    downstream: Option<Arc<Downstream>>,
) -> (StatusRx, tokio::task::JoinHandle<()>, Arc<AtomicU64>) {
    let (tx, rx) = mpsc::unbounded_channel();
    let bad = Arc::new(AtomicU64::new(0));
    let b = bad.clone();
    let task = tokio::spawn(async move {
        while let Some((s, from)) = sub.recv_from().await {
            b.store(sub.malformed, Ordering::Relaxed);
            if let Some(d) = &downstream {
                d.on_status(&s);
            }
            // the loop has ended: the flow control still listens until the node has gone
            let _ = tx.send((s, from));
        }
    });
    (rx, task, bad)
}

#[allow(clippy::too_many_arguments)]
/// Waits, over DDS, until every peer has announced itself and each of our writers has
/// matched the readers the peers have on its topic.
async fn wait_for_peers(
    name: &str,
    peers: &[String],
    bus: &Bus,
    status_in: &mut StatusRx,
    announce: &(dyn Fn() -> StreamStatus + Sync),
    status_out: &Publisher<StreamStatus>,
    writers: &[(String, Probe)],
    timeout: Duration,
) -> anyhow::Result<()> {
    let deadline = tokio::time::Instant::now() + timeout;
    let mut seen: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let me = base_name(name).to_string();
    let others: Vec<&str> = peers
        .iter()
        .map(|p| base_name(p))
        .filter(|p| *p != me)
        .collect();
    let mut announce_at = tokio::time::Instant::now();
    loop {
        if tokio::time::Instant::now() >= announce_at {
            status_out.publish(announce()).await?;
            announce_at = tokio::time::Instant::now() + Duration::from_millis(300);
        }
        let all_seen = others.iter().all(|p| seen.contains_key(*p));
        if all_seen {
            let short: Vec<(String, usize, usize)> = writers
                .iter()
                .map(|(topic, count)| {
                    let want = others
                        .iter()
                        .filter(|p| seen.get(**p).is_some_and(|t| t.contains(topic)))
                        .count();
                    (topic.clone(), count(), want)
                })
                .filter(|(_, have, want)| have < want)
                .collect();
            if short.is_empty() {
                break;
            }
            if tokio::time::Instant::now() >= deadline {
                for (t, have, want) in short {
                    tracing::warn!(
                        "{name}: {have} of {want} readers of {t} matched at start-up; going on"
                    );
                }
                break;
            }
        } else if tokio::time::Instant::now() >= deadline {
            let missing: Vec<&str> = others
                .iter()
                .copied()
                .filter(|p| !seen.contains_key(*p))
                .collect();
            tracing::warn!(
                "{name}: peers {} did not announce themselves within {timeout:?}; going on",
                missing.join(", ")
            );
            break;
        }
        tokio::select! {
            s = status_in.recv() => if let Some((s, _)) = s {
                seen.insert(base_name(&s.node).to_string(), s.topics_in.clone());
            },
            _ = tokio::time::sleep(Duration::from_millis(50)) => {}
        }
    }
    if bus.is_dds() {
        // our writers matched the readers; give the readers' side of the match time to
        // complete, or the first samples reach readers that still drop them
        tokio::time::sleep(Duration::from_millis(500)).await;
    }
    Ok(())
}

/// Runs the node `N` in `ctx` until it ends.
pub async fn run<N: Node>(ctx: NodeContext) -> anyhow::Result<NodeReport> {
    let a: &NodeArgs = &ctx.args;
    let mut taken = BTreeMap::new();
    let cp: CommonParams = a.typed(&mut taken)?;
    let np: N::Params = a.typed(&mut taken)?;
    let name = a.fqn();
    for (k, used) in &taken {
        if !used {
            tracing::warn!(
                "{name}: unknown parameter '{k}' ignored (`survfuse node {} --help` lists them)",
                N::EXEC
            );
        }
    }
    let common = Common::from_params(&cp)?;
    let upstream = cp.end_after.clone().unwrap_or_else(|| N::upstream(&np));
    let (tx, mut rx) = mpsc::channel::<Msg<N::Input>>(4096);
    let counters: Arc<Mutex<Counters>> = Arc::default();
    let mut setup = Setup {
        name: name.clone(),
        common: common.clone(),
        bus: ctx.bus.clone(),
        shutdown: ctx.shutdown.clone(),
        tx,
        topics_in: Vec::new(),
        first_seq: Vec::new(),
        topics_out: Vec::new(),
        counters: counters.clone(),
        malformed: Arc::default(),
        has_feed: false,
        tasks: Vec::new(),
        downstream: None,
        max_in_flight: cp.max_in_flight,
    };
    // the node's one status reader (see `Bus::snapshot_subscriber`)
    let status_sub = ctx
        .bus
        .snapshot_subscriber::<StreamStatus>(topics::STATUS)?;
    let status_out = ctx.bus.publisher::<StreamStatus>(topics::STATUS)?;
    let mut node = N::create(np, &mut setup).await?;
    let Setup {
        topics_in,
        first_seq,
        topics_out,
        malformed,
        has_feed,
        tasks,
        tx,
        downstream,
        ..
    } = setup;
    drop(tx);
    let (mut status_in, status_hub, status_bad) = status_hub(status_sub, downstream.clone());
    if let Ok(mut c) = counters.lock() {
        for t in &topics_in {
            c.received.entry(t.clone()).or_default();
        }
    }
    ctx.ready.notify_one();
    let date_days = common.date_days;
    let make_status = |progress: f64, eos: bool, message: String, time_s: f64| {
        status_of(&counters, &name, date_days, progress, eos, message, time_s)
    };
    if ctx.bus.is_dds() {
        let probe = &topics_out;
        if !cp.peers.is_empty() {
            wait_for_peers(
                &name,
                &cp.peers,
                &ctx.bus,
                &mut status_in,
                &|| make_status(0.0, false, "ready".into(), 0.0),
                &status_out,
                probe,
                cp.startup_timeout_s.duration(),
            )
            .await?;
        } else if has_feed
            && cp.wait_for_subscribers > 0
            && let Some((topic, count)) = probe.first()
        {
            let deadline = tokio::time::Instant::now() + cp.startup_timeout_s.duration();
            while count() < cp.wait_for_subscribers && tokio::time::Instant::now() < deadline {
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            let n = count();
            if n < cp.wait_for_subscribers {
                tracing::warn!(
                    "{name}: {n} of {} readers of {topic} after {:?}; going on",
                    cp.wait_for_subscribers,
                    cp.startup_timeout_s.duration()
                );
            } else {
                tokio::time::sleep(Duration::from_millis(500)).await;
            }
        }
    }
    // statuses from a task of their own: what a busy node has taken still reaches its
    // publishers' flow control, and only a node that is gone falls silent
    let progress = Arc::new(Mutex::new((0.0, 0.0)));
    let status_out = Arc::new(status_out);
    let status_task = {
        let (out, counters, name, progress) = (
            status_out.clone(),
            counters.clone(),
            name.clone(),
            progress.clone(),
        );
        tokio::spawn(async move {
            let mut every = tokio::time::interval(STATUS_PERIOD);
            loop {
                every.tick().await;
                let (p, t) = progress.lock().map(|g| *g).unwrap_or_default();
                let s = status_of(&counters, &name, date_days, p, false, String::new(), t);
                if out.publish(s).await.is_err() {
                    break;
                }
            }
        })
    };
    let mut eos = EosWatch::new(upstream.clone(), cp.eos_timeout_s.duration());
    let subscribed: Vec<&str> = topics_in.iter().map(String::as_str).collect();
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    let mut last_check = tokio::time::Instant::now();
    let mut stopped = false;
    let mut feed_end: Option<FeedEnd> = None;
    let mut missing_at_end = 0u64;
    // messages received by subscription and source
    let mut by_source: BTreeMap<(usize, Source), u64> = BTreeMap::new();
    loop {
        tokio::select! {
            _ = ctx.shutdown.cancelled() => { stopped = true; break; }
            m = rx.recv() => match m {
                Some(Msg::Input(idx, from, i)) => {
                    if let Some(t) = topics_in.get(idx)
                        && let Ok(mut c) = counters.lock()
                    {
                        c.got(t);
                        if let Some(src) = from {
                            *by_source.entry((idx, src)).or_default() += 1;
                        }
                    }
                    node.on_input_from(from, i).await?;
                }
                Some(Msg::End(e)) => { feed_end = Some(e); break; }
                None => break,
            },
            s = status_in.recv() => if let Some((s, from)) = s {
                eos.on_status(s, from);
            },
            _ = tick.tick() => {
                node.on_tick().await?;
                if let Ok(mut g) = progress.lock() {
                    *g = node.progress();
                }
                if last_check.elapsed() >= Duration::from_secs(1) {
                    last_check = tokio::time::Instant::now();
                    if ctx.bus.dds_alive() == Some(false) {
                        anyhow::bail!(
                            "{name}: DDS has stopped in this process (RustDDS's event or discovery loop ended: it ends on an interrupted poll, as after the process was stopped and continued, SIGSTOP or Ctrl-Z then SIGCONT); nothing more can be sent or received, so the node stops: restart it"
                        );
                    }
                }
            }
        }
        if eos.all_ended() {
            let mut received = Received {
                total: counters
                    .lock()
                    .map(|c| c.received.clone())
                    .unwrap_or_default(),
                by_source: by_source
                    .iter()
                    .filter_map(|((i, src), n)| Some(((topics_in.get(*i)?.clone(), *src), *n)))
                    .collect(),
            };
            // what was published before a late-joining node's first message counts as in
            for (t, first) in topics_in.iter().zip(&first_seq) {
                let Ok(first) = first.lock() else { continue };
                for (src, f) in first.iter() {
                    if let Some(n) = received.total.get_mut(t) {
                        *n += f;
                    }
                    if let Some(src) = src {
                        *received.by_source.entry((t.clone(), *src)).or_default() += f;
                    }
                }
            }
            if let Some(missing) = eos.ready(&received, &subscribed) {
                missing_at_end = missing.values().sum();
                for (t, n) in &missing {
                    tracing::warn!("{name}: {n} messages on {t} never arrived");
                }
                break;
            }
        }
    }
    for t in &tasks {
        t.abort();
    }
    let mut ending = node.on_end(stopped).await?;
    let bad = malformed.load(Ordering::Relaxed) + status_bad.load(Ordering::Relaxed);
    if let Some(e) = &feed_end {
        ending.dropped += e.dropped;
        ending.lost_data |= e.lost;
        if let Some(err) = &e.error {
            tracing::error!("{name}: input stopped: {err}");
            ending.errors += 1;
            ending.lost_data = true;
        }
    }
    if missing_at_end > 0 {
        ending.summary += &format!("; {missing_at_end} messages missing");
    }
    if bad > 0 {
        ending.summary += &format!("; {bad} messages that do not decode skipped");
    }
    if let Ok(mut c) = counters.lock() {
        c.dropped += ending.dropped + missing_at_end;
        c.errors += ending.errors + bad;
    }
    status_task.abort();
    let (_, t) = node.progress();
    let out_topics: Vec<String> = topics_out.iter().map(|(t, _)| t.clone()).collect();
    let left = super::runtime::publish_final(
        &ctx.bus,
        &status_out,
        make_status(1.0, true, ending.summary.clone(), t),
        cp.linger_s.duration(),
        downstream
            .as_deref()
            .map(|d| (d, out_topics.as_slice(), cp.deliver_timeout_s.duration())),
    )
    .await?;
    status_hub.abort();
    if left > 0 {
        tracing::warn!(
            "{name}: {left} messages not taken by a subscribing node, which took nothing more for deliver_timeout_s; ending anyway"
        );
    }
    Ok(NodeReport {
        node: a.name.clone(),
        lost_data: ending.lost_data || missing_at_end > 0 || bad > 0,
        summary: ending.summary,
    })
}
