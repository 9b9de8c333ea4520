//! A node's per-topic counters, and the status message they make.

use std::collections::BTreeMap;

use crate::convert::header;
use crate::msg::{StreamStatus, Time};

/// Per-topic counters of a node.
#[derive(Debug, Clone, Default)]
pub struct Counters {
    /// Received, by topic.
    pub received: BTreeMap<String, u64>,
    /// Published, by topic.
    pub published: BTreeMap<String, u64>,
    /// Dropped (lost, skipped).
    pub dropped: u64,
    /// Errors.
    pub errors: u64,
    /// Wall-clock times (Unix s) of the first and last message received or published.
    pub activity: Option<(f64, f64)>,
}

fn wall_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Adds one to `topic`'s count; the topic's name is copied only the first time (this runs
/// once per message).
fn bump(counts: &mut BTreeMap<String, u64>, topic: &str) {
    match counts.get_mut(topic) {
        Some(n) => *n += 1,
        None => {
            counts.insert(topic.to_string(), 1);
        }
    }
}

impl Counters {
    /// Counts one message received on `topic`.
    pub fn got(&mut self, topic: &str) {
        bump(&mut self.received, topic);
        self.touch();
    }

    /// Counts one message published on `topic`.
    pub fn sent(&mut self, topic: &str) {
        bump(&mut self.published, topic);
        self.touch();
    }

    fn touch(&mut self) {
        let now = wall_now_s();
        let a = self.activity.get_or_insert((now, now));
        a.1 = now;
    }

    /// The status message.
    pub fn status(
        &self,
        node: &str,
        progress: f64,
        end_of_stream: bool,
        message: String,
        date_days: i64,
        time_s: f64,
    ) -> StreamStatus {
        StreamStatus {
            header: header(date_days, time_s),
            node: node.to_string(),
            topics_in: self.received.keys().cloned().collect(),
            counts_in: self.received.values().copied().collect(),
            topics_out: self.published.keys().cloned().collect(),
            counts_out: self.published.values().copied().collect(),
            first_activity: Time::from_unix_s(self.activity.map_or(0.0, |a| a.0)),
            last_activity: Time::from_unix_s(self.activity.map_or(0.0, |a| a.1)),
            dropped: self.dropped,
            errors: self.errors,
            progress,
            end_of_stream,
            message,
        }
    }
}
