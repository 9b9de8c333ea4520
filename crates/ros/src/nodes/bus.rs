//! The `Bus` the nodes are written against, with two implementations:
//!
//! - [`Bus::dds`]: ros2-client over RustDDS, one DDS participant per node process, bound to
//!   loopback unless the parameters name other interfaces (DDS discovery multicasts on every
//!   interface by default, so a node reaches no other host unless its parameters say so);
//! - [`Bus::local`]: tokio channels inside one process. RustDDS does not match readers and
//!   writers created on one shared participant, so the in-process mode does not use DDS at
//!   all.
//!
//! Topics get the QoS of [`crate::topics`]; names are remapped per node
//! (`-r from:=to`). Every receive can be raced against a timeout by the caller; a message
//! that does not deserialize is counted and skipped, never fatal.

use std::any::Any;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::net::IpAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use tokio::sync::mpsc;

use crate::msg::RosMessage;
use crate::topics::{TopicQos, qos_of};

/// Errors of the bus.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// DDS entity creation failed.
    #[error("DDS: {0}")]
    Dds(String),
    /// A bad topic or node name.
    #[error("bad name '{name}': {reason}")]
    Name {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// Publishing failed.
    #[error("publishing on {topic}: {reason}")]
    Publish {
        /// Topic.
        topic: String,
        /// Why.
        reason: String,
    },
}

type Erased = Arc<dyn Any + Send + Sync>;

#[derive(Default)]
struct LocalTopic {
    subscribers: Vec<mpsc::UnboundedSender<Erased>>,
    latched: VecDeque<Erased>,
}

/// The in-process bus: a table of topics shared by every node of the process.
#[derive(Clone, Default)]
pub struct LocalBus {
    topics: Arc<Mutex<HashMap<String, LocalTopic>>>,
}

/// The DDS side of a node: its participant and ros2-client node.
pub struct DdsNode {
    node: Mutex<ros2_client::Node>,
    node_name: NodeName,
    context: Context,
}

/// A node's view of the transport.
#[derive(Clone)]
pub struct Bus {
    kind: BusKind,
    remaps: Arc<BTreeMap<String, String>>,
}

#[derive(Clone)]
enum BusKind {
    Local(LocalBus),
    Dds(Arc<DdsNode>),
}

/// DDS settings of a node.
#[derive(Debug, Clone, PartialEq)]
pub struct DdsSettings {
    /// ROS domain id.
    pub domain_id: u16,
    /// Interfaces (their IPv4/IPv6 addresses) DDS may use; loopback by default.
    pub interfaces: Vec<IpAddr>,
}

impl Default for DdsSettings {
    fn default() -> Self {
        DdsSettings {
            domain_id: 0,
            interfaces: vec![IpAddr::from([127, 0, 0, 1])],
        }
    }
}

/// The least keep-last depth of a reader. A reader's history drops what its task has not
/// taken yet when a burst outruns it (a replay as fast as possible sends a topic's whole
/// period-by-period stream at once); a deeper history costs nothing while the task keeps
/// up. Writers keep the topic table's depth (RustDDS retains that many samples after they
/// are acknowledged, so a deep writer history of large messages costs memory).
const READER_MIN_DEPTH: usize = 1_000;

/// How long a writer waits after matching its readers before sending (see
/// [`Publisher::wait_for_subscribers`]).
const SETTLE: Duration = Duration::from_millis(1000);

fn qos_profile(q: TopicQos) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Block)
        .history(History::KeepLast { depth: q.depth })
        .durability(if q.latched {
            Durability::TransientLocal
        } else {
            Durability::Volatile
        })
}

/// Splits `/a/b/c` into (`/a/b`, `c`).
fn split_topic(topic: &str) -> Result<(String, String), BusError> {
    let bad = |reason: &str| BusError::Name {
        name: topic.to_string(),
        reason: reason.to_string(),
    };
    let t = topic
        .strip_prefix('/')
        .ok_or_else(|| bad("topics are absolute (start with /)"))?;
    match t.rsplit_once('/') {
        Some((ns, base)) => Ok((format!("/{ns}"), base.to_string())),
        None => Ok(("/".to_string(), t.to_string())),
    }
}

/// RustDDS's limit of a writer's samples when its QoS names none (`rtps::constant::
/// DEFAULT_WRITER_MAX_SAMPLES`): at most this many unacknowledged in flight, and this many
/// kept when no reader is matched.
const RUSTDDS_MAX_SAMPLES: usize = 8_192;

/// The DDS topic `name` (resolved) of message type `T` with the QoS of the topic table, and
/// a resource limit of `depth` samples, at most [`RUSTDDS_MAX_SAMPLES`] (a topic without flow
/// control keeps [`RUSTDDS_MAX_SAMPLES`], see below), which its writers
/// take from it (ros2-client's profile has no resource limits, so the topic is made on the
/// participant, under the name ros2-client gives it). RustDDS keeps a writer's samples until
/// every matched reader has acknowledged them and, with no reader matched at all, up to its
/// limit whatever the depth: without one, a topic that nobody in a launch subscribes to
/// (trajectory biases, 29 KB each; reference trajectories) grows with the recording up to
/// 8 192 samples. The limit is also the writer's window of unacknowledged samples, so the
/// per-report topics (depth 50 000) keep RustDDS's 8 192: a window of 50 000 halves the node
/// set's throughput.
fn dds_topic<T: RosMessage>(
    d: &DdsNode,
    name: &str,
    q: TopicQos,
) -> Result<rustdds::Topic, BusError> {
    let (ns, base) = split_topic(name)?;
    let ros_name = Name::new(&ns, &base).map_err(|e| BusError::Name {
        name: name.to_string(),
        reason: format!("{e:?}"),
    })?;
    // A topic without flow control (the statuses) keeps RustDDS's window: nothing bounds how
    // many of its samples are unacknowledged. Every node writes its status to every other
    // node, and a window of the statuses' depth (100) filled with samples a busy or ending
    // reader had not acknowledged yet, so the writer's next status waited: the flow control
    // upstream saw that node take nothing more, and a node hung at its end on its last status.
    let limit = if q.in_flight == 0 {
        RUSTDDS_MAX_SAMPLES
    } else {
        q.depth.min(RUSTDDS_MAX_SAMPLES)
    };
    let max_samples = i32::try_from(limit).unwrap_or(i32::MAX);
    let qos = rustdds::QosPolicies::from(&qos_profile(q)).modify_by(
        &rustdds::QosPolicyBuilder::new()
            .resource_limits(rustdds::policy::ResourceLimits {
                max_samples,
                max_instances: 1,
                max_samples_per_instance: max_samples,
            })
            .build(),
    );
    d.context
        .domain_participant()
        .create_topic(
            ros_name.to_dds_name("rt", &d.node_name, ""),
            MessageTypeName::new(T::PACKAGE, T::NAME).dds_msg_type(),
            &qos,
            rustdds::TopicKind::NoKey,
        )
        .map_err(|e| BusError::Dds(format!("{e:?}")))
}

impl Bus {
    /// An in-process bus on `local` (share one `LocalBus` between the nodes of a process).
    pub fn local(local: &LocalBus, remaps: BTreeMap<String, String>) -> Self {
        Bus {
            kind: BusKind::Local(local.clone()),
            remaps: Arc::new(remaps),
        }
    }

    /// A DDS participant and node `namespace/name`. Must be called inside a tokio runtime:
    /// the node's spinner is spawned on it.
    pub fn dds(
        settings: &DdsSettings,
        namespace: &str,
        name: &str,
        remaps: BTreeMap<String, String>,
    ) -> Result<Self, BusError> {
        let dp = rustdds::DomainParticipantBuilder::new(settings.domain_id)
            .with_only_networks(settings.interfaces.iter().copied())
            .build()
            .map_err(|e| BusError::Dds(e.to_string()))?;
        let context =
            Context::from_domain_participant(dp).map_err(|e| BusError::Dds(format!("{e:?}")))?;
        let node_name = NodeName::new(namespace, name).map_err(|e| BusError::Name {
            name: format!("{namespace}/{name}"),
            reason: format!("{e:?}"),
        })?;
        let mut node = context
            .new_node(
                node_name.clone(),
                NodeOptions::new()
                    .enable_rosout(false)
                    .start_parameter_services(false),
            )
            .map_err(|e| BusError::Dds(format!("{e:?}")))?;
        let spinner = node
            .spinner()
            .map_err(|e| BusError::Dds(format!("{e:?}")))?;
        tokio::spawn(async move {
            let _ = spinner.spin().await;
        });
        Ok(Bus {
            kind: BusKind::Dds(Arc::new(DdsNode {
                node: Mutex::new(node),
                node_name,
                context,
            })),
            remaps: Arc::new(remaps),
        })
    }

    /// The topic name after remapping.
    pub fn resolve(&self, topic: &str) -> String {
        self.remaps
            .get(topic)
            .cloned()
            .unwrap_or_else(|| topic.to_string())
    }

    /// A publisher on `topic`.
    pub fn publisher<T: RosMessage>(&self, topic: &str) -> Result<Publisher<T>, BusError> {
        let q = qos_of(topic);
        let name = self.resolve(topic);
        match &self.kind {
            BusKind::Local(l) => Ok(Publisher {
                topic: name.clone(),
                inner: PubInner::Local(l.clone(), q),
            }),
            BusKind::Dds(d) => {
                let mut node = d
                    .node
                    .lock()
                    .map_err(|_| BusError::Dds("node lock poisoned".into()))?;
                let t = dds_topic::<T>(d, &name, q)?;
                let p = node
                    .create_publisher::<T>(&t, Some(qos_profile(q)))
                    .map_err(|e| BusError::Dds(format!("{e:?}")))?;
                Ok(Publisher {
                    topic: name,
                    inner: PubInner::Dds(Box::new(p), d.clone()),
                })
            }
        }
    }

    /// A subscriber on `topic`.
    pub fn subscriber<T: RosMessage>(&self, topic: &str) -> Result<Subscriber<T>, BusError> {
        self.subscriber_with::<T>(topic, true)
    }

    /// A best-effort subscriber on `topic`, for messages each of which supersedes the last
    /// (statuses: cumulative counts, sent five times a second and the last one repeated).
    /// A lost one is replaced by the next; a reliable reader would instead hold every later
    /// message back until the lost one is repaired, and RustDDS never hands over what it
    /// held back from a writer that has gone meanwhile — a node that ended just then
    /// would never be seen to end. It matches the reliable writers all the same.
    pub fn snapshot_subscriber<T: RosMessage>(
        &self,
        topic: &str,
    ) -> Result<Subscriber<T>, BusError> {
        self.subscriber_with::<T>(topic, false)
    }

    fn subscriber_with<T: RosMessage>(
        &self,
        topic: &str,
        reliable: bool,
    ) -> Result<Subscriber<T>, BusError> {
        let q = qos_of(topic);
        let name = self.resolve(topic);
        match &self.kind {
            BusKind::Local(l) => {
                let (tx, rx) = mpsc::unbounded_channel();
                let mut topics = l
                    .topics
                    .lock()
                    .map_err(|_| BusError::Dds("bus lock poisoned".into()))?;
                let entry = topics.entry(name.clone()).or_default();
                for m in &entry.latched {
                    let _ = tx.send(m.clone());
                }
                entry.subscribers.push(tx);
                Ok(Subscriber {
                    topic: name,
                    inner: SubInner::Local(rx),
                    received: 0,
                    malformed: 0,
                })
            }
            BusKind::Dds(d) => {
                let mut node = d
                    .node
                    .lock()
                    .map_err(|_| BusError::Dds("node lock poisoned".into()))?;
                let t = dds_topic::<T>(d, &name, q)?;
                let reader_q = TopicQos {
                    // topics of large messages are held by bytes in flight: their
                    // history is all a reader needs, and more would be memory
                    depth: if q.in_flight_bytes > 0 {
                        q.depth
                    } else {
                        q.depth.max(READER_MIN_DEPTH)
                    },
                    ..q
                };
                let mut profile = qos_profile(reader_q);
                if !reliable {
                    profile = profile.reliability_best_effort();
                }
                let s = node
                    .create_subscription::<T>(&t, Some(profile))
                    .map_err(|e| BusError::Dds(format!("{e:?}")))?;
                Ok(Subscriber {
                    topic: name,
                    inner: SubInner::Dds(Box::new(s)),
                    received: 0,
                    malformed: 0,
                })
            }
        }
    }

    /// Whether this is the DDS bus.
    pub fn is_dds(&self) -> bool {
        matches!(self.kind, BusKind::Dds(_))
    }

    /// On the DDS bus, whether this process still has RustDDS's threads: its participant's
    /// event loop and its discovery loop. Both end for good on any error of their `poll`,
    /// and Linux makes `epoll_wait` fail with EINTR after a process is stopped and continued
    /// (SIGSTOP or Ctrl-Z, then SIGCONT): the node then neither sends nor receives, silently.
    /// `None` when it cannot be told (the in-process bus, no `/proc`).
    pub fn dds_alive(&self) -> Option<bool> {
        if !self.is_dds() {
            return None;
        }
        let tasks = std::fs::read_dir("/proc/self/task").ok()?;
        let (mut event_loop, mut discovery) = (false, false);
        for t in tasks.flatten() {
            let comm = std::fs::read_to_string(t.path().join("comm")).unwrap_or_default();
            // thread names, cut to 15 bytes by the kernel
            event_loop |= comm.starts_with("RustDDS Partici");
            discovery |= comm.starts_with("RustDDS discove");
        }
        Some(event_loop && discovery)
    }
}

enum PubInner<T: serde::Serialize> {
    Local(LocalBus, TopicQos),
    Dds(Box<ros2_client::Publisher<T>>, Arc<DdsNode>),
}

/// A publisher.
pub struct Publisher<T: serde::Serialize> {
    topic: String,
    inner: PubInner<T>,
}

impl<T: RosMessage> Publisher<T> {
    /// The (remapped) topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Publishes; on DDS, waits while the reliable window is full.
    pub async fn publish(&self, m: T) -> Result<(), BusError> {
        match &self.inner {
            PubInner::Local(l, q) => {
                let erased: Erased = Arc::new(m);
                let mut topics = l.topics.lock().map_err(|_| BusError::Publish {
                    topic: self.topic.clone(),
                    reason: "bus lock poisoned".into(),
                })?;
                let entry = topics.entry(self.topic.clone()).or_default();
                entry.subscribers.retain(|s| s.send(erased.clone()).is_ok());
                if q.latched {
                    entry.latched.push_back(erased);
                    while entry.latched.len() > q.depth {
                        entry.latched.pop_front();
                    }
                }
                Ok(())
            }
            PubInner::Dds(p, _) => p.async_publish(m).await.map_err(|e| BusError::Publish {
                topic: self.topic.clone(),
                reason: write_error(&e),
            }),
        }
    }

    /// Subscribers currently matched (local: subscribers registered).
    pub fn subscription_count(&self) -> usize {
        match &self.inner {
            PubInner::Local(l, _) => l
                .topics
                .lock()
                .map(|t| t.get(&self.topic).map_or(0, |e| e.subscribers.len()))
                .unwrap_or(0),
            PubInner::Dds(p, d) => d
                .node
                .lock()
                .map(|n| p.get_subscription_count(&n))
                .unwrap_or(0),
        }
    }

    /// Waits until at least `n` subscribers are matched, or `timeout`; returns the count.
    pub async fn wait_for_subscribers(&self, n: usize, timeout: Duration) -> usize {
        let start = tokio::time::Instant::now();
        loop {
            let c = self.subscription_count();
            if c >= n || start.elapsed() >= timeout {
                if c > 0 && matches!(self.inner, PubInner::Dds(..)) {
                    // our writer has matched the readers; give their side of the match
                    // (the readers' writer proxies) time to complete, or the first
                    // samples reach readers that still drop them
                    tokio::time::sleep(SETTLE).await;
                }
                return c;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

fn write_error<T>(e: &ros2_client::WriteError<T>) -> String {
    e.to_string()
}

enum SubInner<T> {
    Local(mpsc::UnboundedReceiver<Erased>),
    Dds(Box<ros2_client::Subscription<T>>),
}

/// How long a waiting reader sleeps before it looks into the cache itself (see [`take_dds`]).
const TAKE_POLL: Duration = Duration::from_millis(100);

/// The next sample of a DDS subscription. RustDDS 0.15 wakes a waiting reader when a
/// sample is added to its cache or its writer's heartbeat moves the reliable marker, but
/// not when samples already there become takeable otherwise: samples held back behind a
/// missing one are released without a wake when their writer's proxy is removed (its
/// process ended before repairing the gap; `Reader::remove_writer_proxy`) or when the
/// cache gives up on the missing sample during garbage collection. In a stream that goes
/// on, the next sample wakes the reader; at the end of one, those samples would stay in the
/// cache untaken. So a reader that has waited [`TAKE_POLL`] looks itself. Dropping the
/// pending `async_take` is safe: it takes nothing unless it completes.
async fn take_dds<T: RosMessage>(
    s: &ros2_client::Subscription<T>,
) -> ros2_client::ReadResult<(T, ros2_client::MessageInfo)> {
    loop {
        if let Ok(r) = tokio::time::timeout(TAKE_POLL, s.async_take()).await {
            return r;
        }
        if let Some(r) = s.take()? {
            return Ok(r);
        }
    }
}

/// The DDS participant (its GUID prefix) a message came from: one per node process, so a
/// node restarted under the same name is a different source, and what its predecessor
/// published is told apart from what it publishes itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Source(pub [u8; 12]);

/// A subscriber.
pub struct Subscriber<T> {
    topic: String,
    inner: SubInner<T>,
    /// Messages received.
    pub received: u64,
    /// Messages that could not be decoded (skipped).
    pub malformed: u64,
}

impl<T: RosMessage> Subscriber<T> {
    /// The (remapped) topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// The next message. Undecodable messages are counted in `malformed` and skipped.
    /// `None` when the local bus is gone.
    pub async fn recv(&mut self) -> Option<T> {
        self.recv_from().await.map(|(m, _)| m)
    }

    /// The next message and the participant that published it (`None` on the local bus).
    pub async fn recv_from(&mut self) -> Option<(T, Option<Source>)> {
        loop {
            match &mut self.inner {
                SubInner::Local(rx) => {
                    let m = rx.recv().await?;
                    match m.downcast::<T>() {
                        Ok(t) => {
                            self.received += 1;
                            let m = Arc::try_unwrap(t).unwrap_or_else(|a| (*a).clone());
                            return Some((m, None));
                        }
                        Err(_) => self.malformed += 1,
                    }
                }
                SubInner::Dds(s) => match take_dds(s).await {
                    Ok((m, info)) => {
                        self.received += 1;
                        let gid = info.publisher_gid();
                        let mut prefix = [0u8; 12];
                        prefix.copy_from_slice(&gid.as_bytes()[..12]);
                        return Some((m, Some(Source(prefix))));
                    }
                    Err(e) => {
                        self.malformed += 1;
                        tracing::warn!(
                            "{}: skipped a message that does not decode: {e:?}",
                            self.topic
                        );
                    }
                },
            }
        }
    }
}
