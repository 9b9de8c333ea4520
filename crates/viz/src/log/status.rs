//! The nodes' statuses: their messages and ends of stream in the `log` text log.

use re_sdk_types::archetypes::TextLog;
use survfuse_ros::msg::StreamStatus;

use crate::error::{VizError, rr};
use crate::logger::Logger;

impl Logger {
    /// A node's status: end of stream and messages go to the text log.
    pub fn status(&mut self, m: &StreamStatus) -> Result<(), VizError> {
        if !m.end_of_stream && m.message.is_empty() {
            return Ok(());
        }
        let ns = self.ns(m.header.stamp.unix_s());
        if ns > 0 {
            self.w.set_time(ns);
        }
        let text = if m.end_of_stream {
            format!("{}: end of stream. {}", m.node, m.message)
        } else {
            format!("{}: {}", m.node, m.message)
        };
        self.w.rec.log("log", &TextLog::new(text)).map_err(rr)?;
        Ok(())
    }
}
