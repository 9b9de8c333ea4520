//! The streaming core: reports in, results out as the feed runs, with state bounded by what
//! is in flight (open tracks, per-sensor and per-aircraft accumulators), not by the length
//! of the recording. The offline commands (`survfuse estimate`, `eval`) feed it from a file;
//! the nodes feed its stages from their topics; both get the same results from the same
//! sequence of reports.
//!
//! ```text
//! reports ─▶ TrackStage: association, open tracks, straight sections as they close,
//!            radar noise (histogram accumulators), track pieces          ─▶ TrackEvent (seq)
//! TrackEvent ─▶ BiasStage: bias-augmented filter per section, information accumulator
//!               ─▶ sensor biases, version = seq of the last event
//! TrackEvent + biases of its version ─▶ AdsbStage: UL per aircraft (pieces re-evaluated
//!               with the latest biases), reference trajectories per track piece
//! ```
//!
//! Time in the stream is data time. Each sensor's latest report time is its watermark; the
//! stream's watermark is the minimum over the sensors that have reported within
//! [`StreamParams::silence_s`] of the newest one (a sensor that lags holds everything back,
//! one that went silent does not), never decreasing. A track acts on a time once the
//! watermark is [`StreamParams::lateness_s`] past it, so reports that come slightly out of
//! order (radar clocks, ADS-B blocks) are used as if they had not. Given the same sequence
//! of reports, everything downstream is the same, whatever the timing: that is what lets
//! the node set reproduce `survfuse eval` exactly (ingest numbers its reports; the
//! association node merges its two input topics back into that order).

pub mod correct;
pub mod stages;
pub mod track;

use std::collections::{BTreeMap, BTreeSet};

pub use stages::{AdsbOutput, AdsbStage, BiasStage, Chain, ChainOutput};
pub use track::{Late, OpenTrack, TrackOutput, TrackPiece};

use crate::associate::{AssociationParams, AssociationStats, Associator, Segment, TrackKey};
use crate::estimate::noise::{NoiseAccumulator, NoiseOptions, RadarNoise};
use crate::report::Report;
use survfuse_asterix::item::DataSourceId;

/// Parameters of the streaming core's front half.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamParams {
    /// Gross association.
    pub association: AssociationParams,
    /// Segmentation.
    pub segments: crate::associate::SegmentParams,
    /// Radar noise.
    pub noise: NoiseOptions,
    /// Reports may come this much behind the watermark and still be used as if on time, s.
    pub lateness_s: f64,
    /// A sensor whose latest report is this much older than the newest sensor's no longer
    /// holds the watermark back, s.
    pub silence_s: f64,
    /// A track with no report for this long (data time) is closed, s.
    pub track_timeout_s: f64,
    /// Length of the track pieces handed on for the reference trajectories, s.
    pub piece_s: f64,
}

impl Default for StreamParams {
    fn default() -> Self {
        StreamParams {
            association: AssociationParams::default(),
            segments: crate::associate::SegmentParams::default(),
            noise: NoiseOptions::default(),
            lateness_s: 3.0,
            silence_s: 30.0,
            track_timeout_s: 120.0,
            piece_s: 600.0,
        }
    }
}

/// The stream's data-time watermark (see the module doc).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Watermark {
    latest: BTreeMap<DataSourceId, f64>,
    value: f64,
    silence_s: f64,
    started: bool,
}

impl Watermark {
    /// A watermark that ignores sensors silent for `silence_s`.
    pub fn new(silence_s: f64) -> Self {
        Watermark {
            silence_s,
            value: f64::MIN,
            ..Default::default()
        }
    }

    /// Takes a report time of `sensor`; returns the watermark.
    pub fn update(&mut self, sensor: DataSourceId, t_s: f64) -> f64 {
        let e = self.latest.entry(sensor).or_insert(t_s);
        *e = e.max(t_s);
        let newest = self.latest.values().copied().fold(f64::MIN, f64::max);
        let held = self
            .latest
            .values()
            .copied()
            .filter(|t| *t >= newest - self.silence_s)
            .fold(f64::MAX, f64::min);
        if !self.started || held > self.value {
            self.value = held;
            self.started = true;
        }
        self.value
    }

    /// The watermark (`f64::MIN` before the first report).
    pub fn value(&self) -> f64 {
        self.value
    }
}

/// What the track stage hands on, numbered in the order it happened.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackEvent {
    /// A straight section closed; `noise` is every radar's noise with it included.
    Section {
        /// Sequence number.
        seq: u64,
        /// The section.
        segment: Segment,
        /// Radar noise after this section.
        noise: BTreeMap<DataSourceId, RadarNoise>,
    },
    /// A track piece.
    Piece {
        /// Sequence number.
        seq: u64,
        /// The piece.
        piece: TrackPiece,
        /// Radar noise at the time.
        noise: BTreeMap<DataSourceId, RadarNoise>,
    },
}

impl TrackEvent {
    /// Its sequence number.
    pub fn seq(&self) -> u64 {
        match self {
            TrackEvent::Section { seq, .. } | TrackEvent::Piece { seq, .. } => *seq,
        }
    }

    /// The radar noise it carries.
    pub fn noise(&self) -> &BTreeMap<DataSourceId, RadarNoise> {
        match self {
            TrackEvent::Section { noise, .. } | TrackEvent::Piece { noise, .. } => noise,
        }
    }

    /// The target.
    pub fn key(&self) -> TrackKey {
        match self {
            TrackEvent::Section { segment, .. } => segment.key,
            TrackEvent::Piece { piece, .. } => piece.key,
        }
    }
}

/// Counters of the track stage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrackStats {
    /// Association.
    pub association: AssociationStats,
    /// Reports that came more than the lateness behind the watermark (used if their track
    /// still held their time).
    pub late: u64,
    /// Late reports that could not be used.
    pub dropped_late: u64,
    /// Tracks opened.
    pub tracks: u64,
    /// Straight sections closed.
    pub sections: u64,
    /// Track pieces handed on.
    pub pieces: u64,
    /// Most reports held at once over all open tracks.
    pub peak_held: usize,
}

/// Time as an ordered key.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Due(f64);
impl Eq for Due {}
impl PartialOrd for Due {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Due {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// The front half of the chain: association, open tracks, straight sections, radar noise,
/// track pieces.
#[derive(Debug, Clone)]
pub struct TrackStage {
    p: StreamParams,
    assoc: Associator,
    tracks: BTreeMap<TrackKey, OpenTrack>,
    due: BTreeSet<(Due, TrackKey)>,
    watermark: Watermark,
    noise: NoiseAccumulator,
    next_seq: u64,
    next_instance: u64,
    swept_s: f64,
    held: usize,
    /// Counters.
    pub stats: TrackStats,
}

impl TrackStage {
    /// A stage with parameters `p`.
    pub fn new(p: StreamParams) -> Self {
        TrackStage {
            p,
            assoc: Associator::new(p.association),
            tracks: BTreeMap::new(),
            due: BTreeSet::new(),
            watermark: Watermark::new(p.silence_s),
            noise: NoiseAccumulator::new(p.noise),
            next_seq: 0,
            next_instance: 0,
            swept_s: f64::MIN,
            held: 0,
            stats: TrackStats::default(),
        }
    }

    /// Continues after a predecessor (a killed node's) that handed on `events` events: the
    /// next event is numbered `events`, and track instances start at `events × 2¹⁶`, above
    /// those of the predecessor (its tracks are its closed ones, each of which handed on at
    /// least one event, and those it had open: it would need 65 535 open per event to
    /// reach them), so that no (target, instance) of the two is the same.
    pub fn continue_after(&mut self, events: u64) {
        self.next_seq = self.next_seq.max(events);
        self.next_instance = self.next_instance.max(events.saturating_mul(1 << 16));
    }

    /// The parameters.
    pub fn params(&self) -> &StreamParams {
        &self.p
    }

    /// The watermark.
    pub fn watermark_s(&self) -> f64 {
        self.watermark.value()
    }

    /// Tracks open.
    pub fn open_tracks(&self) -> usize {
        self.tracks.len()
    }

    /// Every radar's noise so far.
    pub fn noise(&self) -> BTreeMap<DataSourceId, RadarNoise> {
        self.noise.estimate()
    }

    fn wrap(&mut self, o: TrackOutput, out: &mut impl FnMut(TrackEvent)) {
        let seq = self.next_seq;
        self.next_seq += 1;
        match o {
            TrackOutput::Section(segment) => {
                self.noise.add_segment(&segment);
                self.stats.sections += 1;
                out(TrackEvent::Section {
                    seq,
                    segment,
                    noise: self.noise.estimate(),
                })
            }
            TrackOutput::Piece(piece) => {
                self.stats.pieces += 1;
                out(TrackEvent::Piece {
                    seq,
                    piece,
                    noise: self.noise.estimate(),
                })
            }
        }
    }

    /// Takes one report.
    pub fn push(&mut self, r: Report, out: &mut impl FnMut(TrackEvent)) {
        let Some(key) = self.assoc.assign(&r) else {
            return;
        };
        let before = self.watermark.value();
        let w = self.watermark.update(r.sensor, r.t_s);
        if r.t_s < w - self.p.lateness_s {
            self.stats.late += 1;
        }
        match self.tracks.get_mut(&key) {
            Some(t) => {
                let before_held = t.held();
                if t.insert(r).is_err() {
                    self.stats.dropped_late += 1;
                }
                self.held = self.held + t.held() - before_held;
            }
            None => {
                let t = OpenTrack::new(key, self.next_instance, &r, &self.p);
                self.next_instance += 1;
                self.stats.tracks += 1;
                self.due.insert((Due(t.due_s(&self.p)), key));
                self.tracks.insert(key, t);
                self.held += 1;
            }
        }
        self.stats.peak_held = self.stats.peak_held.max(self.held);
        if w > before {
            self.advance(w, out);
        }
    }

    fn advance(&mut self, w: f64, out: &mut impl FnMut(TrackEvent)) {
        while let Some(&(Due(t), key)) = self.due.first() {
            if t > w {
                break;
            }
            self.due.pop_first();
            let Some(mut track) = self.tracks.remove(&key) else {
                continue;
            };
            let before = track.held();
            let mut outs = Vec::new();
            track.advance(w, &self.p, &mut |o| outs.push(o));
            self.held = self.held + track.held() - before;
            // advance does everything due by w, so the next due time is later
            debug_assert!(track.due_s(&self.p) > w);
            self.due.insert((Due(track.due_s(&self.p)), key));
            self.tracks.insert(key, track);
            for o in outs {
                self.wrap(o, out);
            }
        }
        // closing idle tracks is O(open tracks): once per second of data time
        if w >= self.swept_s + 1.0 {
            self.swept_s = w;
            let idle: Vec<TrackKey> = self
                .tracks
                .iter()
                .filter(|(_, t)| t.last_s < w - self.p.track_timeout_s)
                .map(|(k, _)| *k)
                .collect();
            for k in idle {
                self.close(k, out);
            }
        }
    }

    fn close(&mut self, key: TrackKey, out: &mut impl FnMut(TrackEvent)) {
        let Some(t) = self.tracks.remove(&key) else {
            return;
        };
        self.due.retain(|(_, k)| *k != key);
        self.held -= t.held();
        self.stats.dropped_late += t.dropped_late;
        let mut outs = Vec::new();
        t.close(&self.p, &mut |o| outs.push(o));
        for o in outs {
            self.wrap(o, out);
        }
    }

    /// The end of the input: every track closes, in key order.
    pub fn finish(&mut self, out: &mut impl FnMut(TrackEvent)) {
        let keys: Vec<TrackKey> = self.tracks.keys().copied().collect();
        for k in keys {
            self.close(k, out);
        }
        self.stats.association = self.assoc.stats.clone();
    }

    /// Counters, with the association's.
    pub fn stats(&self) -> TrackStats {
        let mut s = self.stats.clone();
        s.association = self.assoc.stats.clone();
        s
    }
}
