//! Flow control between node processes, from the statuses the subscribers send.
//!
//! A RustDDS reader that is acknowledged on receipt keeps what its application has not
//! taken yet in a keep-last cache; a subscriber that falls further behind than that cache
//! loses the oldest samples, and one that falls behind by more than 16 MiB of samples that
//! wait for a lost fragment's repair gives that sample up (large segments, measured on the
//! busy-FIR feed: 60–280 segments of 8 764 lost by the corrector). DDS writers block only
//! on the transport's window, not on the application. So every node holds a publication
//! while some node that subscribes to the topic has *taken* `window` fewer of its messages
//! than were published — the counts come from that node's statuses (counted when its loop
//! takes a message), so the estimate is conservative: a late status only holds longer.
//!
//! The same counts let a node that ends wait until its subscribers have everything before
//! its process (and with it the DDS writer that would repair a lost sample) goes away.
//!
//! A subscriber that sends no statuses is not waited for; one not heard from for
//! [`SILENT_AFTER`] is taken as gone (killed), one that has not taken anything yet only
//! while its statuses keep coming ([`UNSTARTED_SILENT_AFTER`]: an rclpy node that announces
//! itself for the start-up handshake and then falls quiet holds no one back), and one that
//! has ended is not waited for either. Only the DDS bus is held: the in-process bus queues
//! without limit and loses nothing.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::counters::Counters;
use crate::msg::StreamStatus;

/// A subscriber not heard from for this long holds no one back (a killed node never
/// comes back; statuses come every 200 ms, also while a node is busy).
pub const SILENT_AFTER: Duration = Duration::from_secs(30);

/// The same for a subscriber whose count has not moved since its first status: a node at
/// its start reports five times a second; a peer that only announced itself is quiet.
pub const UNSTARTED_SILENT_AFTER: Duration = Duration::from_secs(2);

/// What one subscribing node has taken of one of our topics.
#[derive(Debug, Clone, Copy)]
struct Seen {
    /// Our count when its first status came, and its count then: what it had missed
    /// before (a node that joined late, or restarted) is not in flight.
    published_at_start: u64,
    received_at_start: u64,
    received: u64,
    heard: Instant,
    ended: bool,
}

impl Seen {
    fn in_flight(&self, published: u64, now: Instant) -> Option<u64> {
        let silent_after = if self.received > self.received_at_start {
            SILENT_AFTER
        } else {
            UNSTARTED_SILENT_AFTER
        };
        (!self.ended && now.duration_since(self.heard) < silent_after).then(|| {
            let sent = published.saturating_sub(self.published_at_start);
            let got = self.received.saturating_sub(self.received_at_start);
            sent.saturating_sub(got)
        })
    }
}

#[derive(Default)]
struct State {
    /// By (subscribing node, our topic).
    seen: BTreeMap<(String, String), Seen>,
}

impl State {
    /// The most any live subscribing node has still to take of `topic`, of `published`.
    fn in_flight(&self, topic: &str, published: u64, now: Instant) -> u64 {
        self.seen
            .iter()
            .filter(|((_, t), _)| t == topic)
            .filter_map(|(_, s)| s.in_flight(published, now))
            .max()
            .unwrap_or(0)
    }
}

/// The downstream view of one node: what each subscribing node has taken of its topics.
pub struct Downstream {
    own_name: String,
    state: Mutex<State>,
    counters: Arc<Mutex<Counters>>,
    held: Mutex<Duration>,
}

impl Downstream {
    /// The view of node `own_name`, whose publication counts are in `counters`; fed by
    /// [`Downstream::on_status`] with every status the node's one status reader takes.
    pub fn new(own_name: String, counters: Arc<Mutex<Counters>>) -> Self {
        Downstream {
            own_name,
            state: Mutex::default(),
            counters,
            held: Mutex::new(Duration::ZERO),
        }
    }

    /// Takes in a status from the bus (our own are skipped).
    pub fn on_status(&self, s: &StreamStatus) {
        if s.node == self.own_name {
            return;
        }
        let Ok(published) = self.counters.lock().map(|c| c.published.clone()) else {
            return;
        };
        if let Ok(mut g) = self.state.lock() {
            on_status(&mut g, s, &published, Instant::now());
        }
    }

    fn published(&self, topic: &str) -> u64 {
        self.counters
            .lock()
            .ok()
            .and_then(|c| c.published.get(topic).copied())
            .unwrap_or(0)
    }

    /// The most any live subscribing node has still to take of `topic`.
    pub fn in_flight(&self, topic: &str) -> u64 {
        let published = self.published(topic);
        self.state
            .lock()
            .map_or(0, |g| g.in_flight(topic, published, Instant::now()))
    }

    /// Time spent holding publications so far.
    pub fn held(&self) -> Duration {
        self.held.lock().map_or(Duration::ZERO, |h| *h)
    }
}

/// One topic's publications, held at `window` messages (and `max_bytes`) in flight.
pub struct Gate {
    down: Arc<Downstream>,
    topic: String,
    window: u64,
    /// Messages this gate has let through, and the count up to which no look is needed.
    sent: AtomicU64,
    free_until: AtomicU64,
    /// With a byte limit: the sizes of the last `window` messages, newest last.
    max_bytes: u64,
    sizes: Mutex<std::collections::VecDeque<u64>>,
}

impl Gate {
    /// A gate on `topic` (resolved) of `down`'s node; `max_bytes` 0: no byte limit.
    pub fn new(down: Arc<Downstream>, topic: String, window: u64, max_bytes: u64) -> Self {
        Gate {
            down,
            topic,
            window,
            sent: AtomicU64::new(0),
            free_until: AtomicU64::new(0),
            max_bytes,
            sizes: Mutex::default(),
        }
    }

    /// Whether the gate needs each message's size.
    pub fn counts_bytes(&self) -> bool {
        self.max_bytes > 0
    }

    /// The bytes of the last `n` messages let through.
    fn bytes_of_last(&self, n: u64) -> u64 {
        self.sizes.lock().map_or(0, |s| {
            s.iter()
                .rev()
                .take(usize::try_from(n).unwrap_or(usize::MAX))
                .sum()
        })
    }

    /// Waits until one more message (of `size` bytes, when the gate counts bytes) may go
    /// out. Without a byte limit the statuses are looked at again only when half of the last
    /// allowance has been used: not two locks per message on a hot path.
    pub async fn hold(&self, size: u64) {
        let sent = self.sent.fetch_add(1, Ordering::Relaxed);
        if self.max_bytes == 0 && sent < self.free_until.load(Ordering::Relaxed) {
            return;
        }
        let mut since = None;
        loop {
            let in_flight = self.down.in_flight(&self.topic);
            // one message always may go when nothing is in flight, however large
            let bytes_ok = self.max_bytes == 0
                || in_flight == 0
                || self.bytes_of_last(in_flight) + size <= self.max_bytes;
            if in_flight < self.window && bytes_ok {
                let allowance = self.window - in_flight;
                self.free_until
                    .store(sent + (allowance / 2).max(1), Ordering::Relaxed);
                break;
            }
            since.get_or_insert_with(Instant::now);
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        if let (Some(t0), Ok(mut h)) = (since, self.down.held.lock()) {
            *h += t0.elapsed();
        }
        if self.max_bytes > 0
            && let Ok(mut s) = self.sizes.lock()
        {
            s.push_back(size);
            while s.len() as u64 > self.window {
                s.pop_front();
            }
        }
    }
}

fn on_status(g: &mut State, s: &StreamStatus, published: &BTreeMap<String, u64>, now: Instant) {
    for (topic, &ours) in published {
        let Some(i) = s.topics_in.iter().position(|t| t == topic) else {
            continue;
        };
        let received = s.counts_in.get(i).copied().unwrap_or(0);
        let key = (s.node.clone(), topic.clone());
        let seen = match g.seen.get(&key) {
            // a restarted node counts from zero again: a new baseline
            Some(b) if received >= b.received => Seen {
                received,
                heard: now,
                ended: s.end_of_stream,
                ..*b
            },
            _ => Seen {
                published_at_start: ours,
                received_at_start: received,
                received,
                heard: now,
                ended: s.end_of_stream,
            },
        };
        g.seen.insert(key, seen);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(node: &str, topic: &str, received: u64, ended: bool) -> StreamStatus {
        StreamStatus {
            node: node.into(),
            topics_in: vec![topic.into()],
            counts_in: vec![received],
            end_of_stream: ended,
            ..Default::default()
        }
    }

    fn in_flight(g: &State, topic: &str, published: u64, now: Instant) -> u64 {
        g.in_flight(topic, published, now)
    }

    #[test]
    fn the_slowest_live_subscriber_counts() {
        let mut g = State::default();
        let now = Instant::now();
        let p = |n| BTreeMap::from([("/a".to_string(), n)]);
        on_status(&mut g, &status("/x", "/a", 0, false), &p(0), now);
        on_status(&mut g, &status("/y", "/a", 0, false), &p(0), now);
        // one that has taken nothing yet holds while its statuses come, and no longer
        // once it is quiet (a peer that only announced itself)
        on_status(&mut g, &status("/z", "/a", 0, false), &p(0), now);
        on_status(&mut g, &status("/z", "/a", 0, false), &p(100), now);
        on_status(&mut g, &status("/x", "/a", 90, false), &p(100), now);
        on_status(&mut g, &status("/y", "/a", 40, false), &p(100), now);
        assert_eq!(in_flight(&g, "/a", 100, now), 100);
        let later = now + UNSTARTED_SILENT_AFTER;
        assert_eq!(in_flight(&g, "/a", 100, later), 60);
        // other topics are not theirs
        assert_eq!(in_flight(&g, "/b", 100, now), 0);
        // an ended node holds no one back, nor one that fell silent
        on_status(&mut g, &status("/y", "/a", 50, true), &p(100), now);
        assert_eq!(in_flight(&g, "/a", 100, later), 10);
        assert_eq!(in_flight(&g, "/a", 100, now + SILENT_AFTER), 0);
    }

    #[test]
    fn what_a_late_or_restarted_node_missed_is_not_in_flight() {
        let mut g = State::default();
        let now = Instant::now();
        let p = |n| BTreeMap::from([("/a".to_string(), n)]);
        // joins after 1 000 were published
        on_status(&mut g, &status("/x", "/a", 0, false), &p(1_000), now);
        on_status(&mut g, &status("/x", "/a", 5, false), &p(1_010), now);
        assert_eq!(in_flight(&g, "/a", 1_010, now), 5);
        // restarted: its count starts again from zero
        on_status(&mut g, &status("/x", "/a", 2, false), &p(1_020), now);
        on_status(&mut g, &status("/x", "/a", 4, false), &p(1_030), now);
        assert_eq!(in_flight(&g, "/a", 1_030, now), 8);
    }
}
