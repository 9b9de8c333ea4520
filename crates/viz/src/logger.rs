//! The [`Logger`]: its settings, its state across messages, and the calls that are not one
//! message kind's (construction, flushing, finishing). The message kinds' calls are in
//! [`crate::log`].

use std::collections::BTreeMap;

use re_sdk_types::archetypes::TextDocument;
use survfuse_core::geo::SystemPlane;
use survfuse_core::sim::truth::Truth;

use crate::blueprint;
use crate::error::{VizError, rr};
use crate::sinks::{self, DELIVERY_TIMEOUT, Sink};
use crate::tables::{AircraftRow, TracksTable, aircraft_table};
use crate::writer::Writer;

/// Settings.
#[derive(Debug, Clone)]
pub struct VizOptions {
    /// The system plane of the messages.
    pub plane: SystemPlane,
    /// Recording date, Unix days (reference points carry seconds of the day).
    pub date_days: i64,
    /// The map and plane views show the last `trail_s` seconds.
    pub trail_s: f64,
}

/// What was logged: rows per layer.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct VizCounts {
    /// Radar plots (one row each, on the map and on the plane).
    pub plots: u64,
    /// ADS-B reports.
    pub adsb: u64,
    /// Final reference points, by entity suffix (`nacp`, `nacp_rts`, `latency`, `latency_rts`).
    pub reference_points: BTreeMap<String, u64>,
    /// Truth points (1 Hz).
    pub truth_points: u64,
    /// SensorBias messages.
    pub sensor_bias: u64,
    /// TrajectoryBias messages.
    pub trajectory_bias: u64,
    /// LatencyEstimate messages.
    pub latency: u64,
    /// Reference points compared with truth (error layer).
    pub error_points: u64,
    /// System track points (fusion_tracker).
    pub tracks: u64,
    /// Messages that could not be placed (non-finite values).
    pub skipped: u64,
}

/// Logs survfuse messages to Rerun.
pub struct Logger {
    pub(crate) w: Writer,
    pub(crate) o: VizOptions,
    /// The radars in the order their plots were first seen (their colours).
    pub(crate) radars: Vec<String>,
    pub(crate) truth: Option<Truth>,
    /// The aircraft table's lines by entity id, and whether it changed since it was logged.
    pub(crate) aircraft: BTreeMap<String, AircraftRow>,
    pub(crate) table_dirty: bool,
    pub(crate) tracks: TracksTable,
    last_flush: std::time::Instant,
    pub(crate) counts: VizCounts,
    viewer: Option<String>,
}

impl Logger {
    /// A logger writing to `sinks` (at least one), with the default blueprint.
    pub fn new(o: VizOptions, sinks: &[Sink]) -> Result<Self, VizError> {
        let (rec, viewer) = sinks::open(sinks)?;
        let l = Logger {
            w: Writer::new(rec),
            o,
            radars: Vec::new(),
            truth: None,
            aircraft: BTreeMap::new(),
            table_dirty: false,
            tracks: TracksTable::default(),
            last_flush: std::time::Instant::now(),
            counts: VizCounts::default(),
            viewer,
        };
        blueprint::send(&l.w.rec, l.o.trail_s)?;
        Ok(l)
    }

    /// Unix seconds as the timeline's nanoseconds.
    pub(crate) fn ns(&self, unix_s: f64) -> i64 {
        (unix_s * 1e9).round() as i64
    }

    /// Seconds of the recording date's day as the timeline's nanoseconds.
    pub(crate) fn day_ns(&self, time_of_day_s: f64) -> i64 {
        self.ns(self.o.date_days as f64 * 86_400.0 + time_of_day_s)
    }

    /// Sends everything buffered.
    pub fn flush(&mut self) -> Result<(), VizError> {
        self.w.flush_buffers()?;
        if self.table_dirty {
            self.table_dirty = false;
            self.w.set_time(self.w.last_time_ns);
            let doc = aircraft_table(&self.aircraft);
            self.w
                .rec
                .log("aircraft", &TextDocument::from_markdown(doc))
                .map_err(rr)?;
        }
        self.last_flush = std::time::Instant::now();
        Ok(())
    }

    /// Flushes if nothing was sent for `every`: call it on a timer when a viewer watches live.
    pub fn tick(&mut self, every: std::time::Duration) -> Result<(), VizError> {
        if self.last_flush.elapsed() >= every {
            self.flush()?;
        }
        Ok(())
    }

    /// Logs the tracks table at data time `ns`, without the stale tracks.
    pub(crate) fn log_tracks_table(&mut self, ns: i64) -> Result<(), VizError> {
        let doc = self.tracks.at(ns);
        self.w.set_time(ns);
        self.w
            .rec
            .log("tracks", &TextDocument::from_markdown(doc))
            .map_err(rr)?;
        Ok(())
    }

    /// What was logged so far.
    fn logged(&self) -> VizCounts {
        VizCounts {
            skipped: self.w.skipped,
            ..self.counts.clone()
        }
    }

    /// Sends what is buffered and waits until the sinks have it (a viewer: at most
    /// [`DELIVERY_TIMEOUT`]); returns what was logged.
    pub fn finish(mut self) -> Result<VizCounts, VizError> {
        // the tracks as they stood at the last one's time
        if let Some(ns) = self.tracks.pending(self.w.last_time_ns) {
            self.log_tracks_table(ns)?;
        }
        self.flush()?;
        let timeout = if self.viewer.is_some() {
            DELIVERY_TIMEOUT
        } else {
            std::time::Duration::from_secs(3600)
        };
        match self.w.rec.flush_with_timeout(timeout) {
            Ok(()) => Ok(self.logged()),
            Err(e) => {
                let to = self.viewer.clone().unwrap_or_else(|| "the sinks".into());
                // dropping the stream would wait for the viewer without end
                std::mem::forget(self);
                Err(VizError::Rerun(format!(
                    "{to} did not take the recording within {} s ({e}); is the viewer still running?",
                    timeout.as_secs()
                )))
            }
        }
    }
}
