//! What every node shares: its context (arguments, bus, shutdown signal), its status
//! counters, and the end-of-stream protocol.
//!
//! End of stream: a node that has published everything publishes a StreamStatus with
//! `end_of_stream` and its per-topic publication counts. A downstream node finalises when
//! every node it depends on (`end_after`) has ended and it has received as many messages on
//! each of their topics as they published (messages of different topics are not ordered
//! against each other, so the counts, not the arrival of the status, tell that the data is
//! in). If the counts are not met within `eos_timeout_s` it finalises anyway and reports the
//! loss.

use std::collections::BTreeMap;
use std::time::Duration;

use tokio_util::sync::CancellationToken;

use super::bus::{Bus, Source};
use super::params::NodeArgs;
use crate::msg::StreamStatus;

/// A node's context.
#[derive(Clone)]
pub struct NodeContext {
    /// Name, namespace, remaps, parameters.
    pub args: NodeArgs,
    /// The transport.
    pub bus: Bus,
    /// Cancelled on SIGINT/SIGTERM (or by the in-process launcher).
    pub shutdown: CancellationToken,
    /// Notified by sink nodes (recorder, viz) once they are subscribed, so that the
    /// in-process launcher can start the sources after them.
    pub ready: std::sync::Arc<tokio::sync::Notify>,
}

/// How a node ended.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NodeReport {
    /// Node name.
    pub node: String,
    /// Whether messages were lost or input was skipped.
    pub lost_data: bool,
    /// A one-line summary.
    pub summary: String,
}

/// Publishes a node's final status. On DDS it is published again every half second for
/// `linger` (the writer goes away with the process; the repeats and the wait let reliable
/// delivery finish), downstream nodes take the first one.
///
/// With `downstream` (the node's subscribers, its topics, a time limit) it goes on until
/// every subscribing node has taken all of those topics, or they have taken nothing more
/// for the limit: a writer whose process has gone cannot repair a lost sample, and the
/// samples behind it in a reader's cache would stay there. Returns the messages still in
/// flight (0: all delivered).
pub async fn publish_final(
    bus: &Bus,
    status: &super::bus::Publisher<StreamStatus>,
    msg: StreamStatus,
    linger: Duration,
    downstream: Option<(&super::flow::Downstream, &[String], Duration)>,
) -> Result<u64, super::bus::BusError> {
    status.publish(msg.clone()).await?;
    let mut left = 0;
    if bus.is_dds() {
        let start = tokio::time::Instant::now();
        let mut moved = (u64::MAX, start);
        loop {
            left = downstream.map_or(0, |(d, topics, _)| {
                topics.iter().map(|t| d.in_flight(t)).sum()
            });
            let now = tokio::time::Instant::now();
            if left != moved.0 {
                moved = (left, now);
            }
            let stalled = downstream.is_none_or(|(_, _, max)| now.duration_since(moved.1) >= max);
            if start.elapsed() >= linger && (left == 0 || stalled) {
                break;
            }
            tokio::time::sleep(Duration::from_millis(500)).await;
            status.publish(msg.clone()).await?;
        }
    }
    Ok(left)
}

/// What a node has received on its topics: in all, and per publishing participant.
#[derive(Debug, Clone, Default)]
pub struct Received {
    /// By topic.
    pub total: BTreeMap<String, u64>,
    /// By topic and source (DDS only).
    pub by_source: BTreeMap<(String, Source), u64>,
}

/// Watches the upstream nodes' end of stream.
#[derive(Debug, Clone)]
pub struct EosWatch {
    wait_for: Vec<String>,
    /// By node name: its end-of-stream status and the participant that sent it (a restarted
    /// node's replaces its predecessor's).
    ended: BTreeMap<String, (StreamStatus, Option<Source>)>,
    /// Since when nothing more has arrived, once every upstream node has ended.
    stalled_since: Option<(tokio::time::Instant, u64)>,
    timeout: Duration,
}

impl EosWatch {
    /// Waits for the nodes `wait_for` (names); once they have all ended, gives up on what
    /// is still missing when nothing more has arrived for `timeout` (a slow consumer with a
    /// backlog is not cut short).
    pub fn new(wait_for: Vec<String>, timeout: Duration) -> Self {
        EosWatch {
            wait_for,
            ended: BTreeMap::new(),
            stalled_since: None,
            timeout,
        }
    }

    /// Takes a status message, sent by `from`.
    pub fn on_status(&mut self, s: StreamStatus, from: Option<Source>) {
        let name = s.node.rsplit('/').next().unwrap_or(&s.node).to_string();
        if s.end_of_stream && self.wait_for.iter().any(|w| *w == name || *w == s.node) {
            self.ended.insert(name, (s, from));
        }
    }

    /// Whether there are upstream nodes and they have all ended.
    pub fn all_ended(&self) -> bool {
        !self.wait_for.is_empty()
            && self
                .wait_for
                .iter()
                .all(|w| self.ended.contains_key(w.rsplit('/').next().unwrap_or(w)))
    }

    /// Messages still missing on the topics we receive, by topic (empty when complete). Over
    /// DDS an ended node's counts are compared with what came from its own participant, so
    /// that what a killed predecessor published does not stand in for what its successor
    /// has not delivered yet; on the local bus, with the topic's total.
    pub fn missing(&self, received: &Received, subscribed: &[&str]) -> BTreeMap<String, u64> {
        let mut missing: BTreeMap<String, u64> = BTreeMap::new();
        let mut expected: BTreeMap<String, u64> = BTreeMap::new();
        for (s, from) in self.ended.values() {
            for (t, n) in s.topics_out.iter().zip(&s.counts_out) {
                if !subscribed.contains(&t.as_str()) {
                    continue;
                }
                match from {
                    Some(src) => {
                        let got = received
                            .by_source
                            .get(&(t.clone(), *src))
                            .copied()
                            .unwrap_or(0);
                        if got < *n {
                            *missing.entry(t.clone()).or_default() += n - got;
                        }
                    }
                    None => *expected.entry(t.clone()).or_default() += n,
                }
            }
        }
        for (t, n) in expected {
            let got = received.total.get(&t).copied().unwrap_or(0);
            if got < n {
                *missing.entry(t).or_default() += n - got;
            }
        }
        missing
    }

    /// `Some(missing)` when it is time to finalise: every upstream node ended and either
    /// nothing is missing or the timeout passed.
    pub fn ready(
        &mut self,
        received: &Received,
        subscribed: &[&str],
    ) -> Option<BTreeMap<String, u64>> {
        if self.wait_for.is_empty() || !self.all_ended() {
            return None;
        }
        let missing = self.missing(received, subscribed);
        if missing.is_empty() {
            return Some(missing);
        }
        let got: u64 = subscribed
            .iter()
            .map(|t| received.total.get(*t).copied().unwrap_or(0))
            .sum();
        let now = tokio::time::Instant::now();
        match self.stalled_since {
            Some((since, n)) if n == got => {
                (now.duration_since(since) >= self.timeout).then_some(missing)
            }
            _ => {
                self.stalled_since = Some((now, got));
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ended(node: &str, topic: &str, n: u64) -> StreamStatus {
        StreamStatus {
            node: format!("/survfuse/{node}"),
            topics_out: vec![topic.into()],
            counts_out: vec![n],
            end_of_stream: true,
            ..Default::default()
        }
    }

    #[test]
    fn a_restarted_node_is_complete_once_its_own_messages_are_in() {
        let (old, new) = (Source([1; 12]), Source([2; 12]));
        let mut w = EosWatch::new(vec!["radar_bias_estimator".into()], Duration::from_secs(1));
        w.on_status(ended("radar_bias_estimator", "/b", 50), Some(new));
        let t = |n| ("/b".to_string(), n);
        // its killed predecessor's 100 do not stand in for the successor's 50
        let mut r = Received {
            total: BTreeMap::from([t(130)]),
            by_source: BTreeMap::from([(("/b".into(), old), 100), (("/b".into(), new), 30)]),
        };
        assert_eq!(w.missing(&r, &["/b"]), BTreeMap::from([t(20)]));
        r.by_source.insert(("/b".into(), new), 50);
        assert_eq!(w.missing(&r, &["/b"]), BTreeMap::new());
        // other topics are not waited for
        assert_eq!(w.missing(&r, &["/c"]), BTreeMap::new());
    }

    #[test]
    fn on_the_local_bus_totals_are_compared() {
        let mut w = EosWatch::new(vec!["radar_bias_estimator".into()], Duration::from_secs(1));
        w.on_status(ended("radar_bias_estimator", "/b", 10), None);
        let r = |n| Received {
            total: BTreeMap::from([("/b".to_string(), n)]),
            ..Default::default()
        };
        assert_eq!(w.missing(&r(25), &["/b"]), BTreeMap::new());
        assert_eq!(
            w.missing(&r(4), &["/b"]),
            BTreeMap::from([("/b".to_string(), 6u64)])
        );
    }
}
