//! The chain over a batch of reports, with every intermediate result collected: the
//! streaming core ([`crate::stream`]) fed with the reports in their order, and what it
//! hands on kept in vectors. For tests, benchmarks and small inputs; the commands stream
//! instead, so that their memory does not grow with the input.

use std::collections::BTreeMap;

use crate::associate::{AssociationStats, Segment};
use crate::asterix::item::DataSourceId;
use crate::estimate::bias::{BiasParams, Combine, SensorBias, TrajectoryBias};
use crate::estimate::latency::LatencyEstimate;
use crate::estimate::noise::RadarNoise;
use crate::estimate::reference::ReferenceTrajectory;
use crate::report::{Reject, Report, ReportBuilder, ReportOptions};
use crate::sensors::Sensors;
use crate::stream::{
    AdsbOutput, BiasStage, Chain, ChainOutput, StreamParams, TrackEvent, TrackPiece, TrackStage,
};

pub use crate::stream::stages::AdsbParams;

/// Parameters of the chain's front half and of the radar biases.
#[derive(Debug, Clone, Default)]
pub struct ChainParams {
    /// Association, segmentation, noise, the stream's timing.
    pub stream: StreamParams,
    /// Bias filter.
    pub bias: BiasParams,
    /// Combination of trajectory biases.
    pub combine: Combine,
}

/// What the front half of the chain produced.
#[derive(Debug, Clone)]
pub struct Reports {
    /// The reports.
    pub reports: Vec<Report>,
    /// Rejected records by reason.
    pub rejected: BTreeMap<Reject, u64>,
    /// Sensors (given and learned).
    pub sensors: Sensors,
    /// Radars whose plots could not be placed.
    pub radars_without_position: Vec<DataSourceId>,
    /// Decoder counters.
    pub decode: crate::asterix::DecodeStats,
}

/// Decodes datagrams into reports.
pub fn reports<'a>(
    datagrams: impl IntoIterator<Item = &'a [u8]>,
    options: ReportOptions,
) -> Reports {
    let mut b = ReportBuilder::new(options);
    let mut out = Vec::new();
    for d in datagrams {
        b.push_datagram(d, |r| out.push(r));
    }
    let radars_without_position = b.radars_without_position();
    b.finish(|r| out.push(r));
    Reports {
        reports: out,
        rejected: b.rejected.clone(),
        sensors: b.sensors(),
        radars_without_position,
        decode: b.decoder().stats.clone(),
    }
}

/// Result of the radar-bias half.
#[derive(Debug, Clone)]
pub struct BiasResult {
    /// Tracks opened.
    pub tracks: u64,
    /// Association counters.
    pub association: AssociationStats,
    /// Straight sections, in the order they closed.
    pub segments: Vec<Segment>,
    /// Radar noise at the end.
    pub noise: BTreeMap<DataSourceId, RadarNoise>,
    /// Per-trajectory biases.
    pub trajectories: Vec<TrajectoryBias>,
    /// Sensor biases.
    pub sensors: Vec<SensorBias>,
}

/// Associates, segments and estimates radar biases.
pub fn radar_bias(reports: &[Report], p: &ChainParams) -> BiasResult {
    let mut track = TrackStage::new(p.stream);
    let mut bias = BiasStage::new(p.bias.clone(), p.combine);
    let mut segments = Vec::new();
    let mut trajectories = Vec::new();
    let mut on = |ev: TrackEvent| {
        if let Some(tb) = bias.on_event(&ev) {
            trajectories.push(tb);
        }
        if let TrackEvent::Section { segment, .. } = ev {
            segments.push(segment);
        }
    };
    for r in reports {
        track.push(*r, &mut on);
    }
    track.finish(&mut on);
    let stats = track.stats();
    BiasResult {
        tracks: stats.tracks,
        association: stats.association,
        segments,
        noise: track.noise(),
        trajectories,
        sensors: bias.biases().to_vec(),
    }
}

/// Everything the chain produces.
#[derive(Debug, Clone)]
pub struct FullResult {
    /// The radar-bias half.
    pub bias: BiasResult,
    /// Track pieces, in the order they were handed on.
    pub pieces: Vec<TrackPiece>,
    /// Final UL per aircraft.
    pub latency: Vec<LatencyEstimate>,
    /// Reference trajectories: per track piece, NACp and latency models, filtered and
    /// smoothed.
    pub references: Vec<ReferenceTrajectory>,
}

/// The whole chain: radar biases, UL, reference trajectories.
pub fn full(reports: &[Report], p: &ChainParams, a: &AdsbParams) -> FullResult {
    let mut chain = Chain::new(p.stream, p.bias.clone(), p.combine, a.clone());
    let mut segments = Vec::new();
    let mut pieces = Vec::new();
    let mut trajectories = Vec::new();
    let mut latency = Vec::new();
    let mut references = Vec::new();
    let mut on = |o: ChainOutput<'_>| match o {
        ChainOutput::Event(TrackEvent::Section { segment, .. }) => segments.push(segment.clone()),
        ChainOutput::Event(TrackEvent::Piece { piece, .. }) => pieces.push(piece.clone()),
        ChainOutput::TrajectoryBias(tb) => trajectories.push(tb.clone()),
        ChainOutput::SensorBias(_) => {}
        ChainOutput::Adsb(AdsbOutput::Latency {
            estimate,
            final_estimate: true,
        }) => latency.push(estimate.clone()),
        ChainOutput::Adsb(AdsbOutput::Latency { .. }) => {}
        ChainOutput::Adsb(AdsbOutput::Reference(r)) => references.push(r.clone()),
    };
    for r in reports {
        chain.push(*r, &mut on);
    }
    chain.finish(&mut on);
    let stats = chain.track.stats();
    FullResult {
        bias: BiasResult {
            tracks: stats.tracks,
            association: stats.association,
            segments,
            noise: chain.track.noise(),
            trajectories,
            sensors: chain.bias.biases().to_vec(),
        },
        pieces,
        latency,
        references,
    }
}

/// A corrected-stream message.
#[derive(Debug, Clone)]
pub enum CorrectedMessage {
    /// On `/surveillance/radar/plots_corrected`.
    Plot(crate::ros::msg::CorrectedPlot),
    /// On `/surveillance/adsb/reports_corrected`.
    Adsb(crate::ros::msg::CorrectedAdsbReport),
}

/// A feed's corrected streams, made in one process: each report corrected with the
/// estimates as they stand when it arrives, the chain run beside the corrections as in
/// `survfuse eval` (whose corrected tracker takes exactly these reports), numbered as
/// ingest and the corrector number theirs. What the `fusion_tracker` node — or another
/// tracker — can be fed from a bag without the four processing nodes.
pub struct CorrectedStreams {
    chain: Chain,
    corrections: crate::stream::correct::Corrections,
    date_days: i64,
    plane: crate::geo::SystemPlane,
    sequence: u64,
    on_topic: [u64; 2],
}

impl CorrectedStreams {
    /// With the default chain, in `plane`, dated `date_days` (days since 1970-01-01).
    pub fn new(plane: crate::geo::SystemPlane, date_days: i64) -> Self {
        CorrectedStreams {
            chain: Chain::new(
                StreamParams::default(),
                BiasParams::default(),
                Combine::Information,
                AdsbParams::default(),
            ),
            corrections: crate::stream::correct::Corrections::new(Some(plane)),
            date_days,
            plane,
            sequence: 0,
            on_topic: [0; 2],
        }
    }

    /// Takes one report (in arrival order) and gives its corrected message.
    pub fn push(&mut self, r: Report, out: &mut impl FnMut(CorrectedMessage)) {
        use crate::ros::convert::{self, Ingested};
        let c = self.corrections.correct(&r);
        let (days, plane) = (self.date_days, &self.plane);
        let ingested = |k: usize| Ingested {
            sequence: self.sequence,
            topic_sequence: self.on_topic[k],
            received: Default::default(),
        };
        if let Some(m) = convert::radar_plot(&r, days, plane, ingested(0)) {
            out(CorrectedMessage::Plot(convert::corrected_plot(
                &m,
                &c,
                days,
                plane,
                self.on_topic[0],
            )));
            self.on_topic[0] += 1;
        } else if let Some(m) = convert::adsb_report(&r, days, plane, ingested(1)) {
            out(CorrectedMessage::Adsb(convert::corrected_adsb(
                &m,
                &c,
                days,
                plane,
                self.on_topic[1],
            )));
            self.on_topic[1] += 1;
        }
        self.sequence += 1;
        let corrections = &mut self.corrections;
        self.chain.push(r, &mut |o| corrections.on_chain(&o));
    }
}

/// What [`write_corrected_bag`] wrote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedBag {
    /// Messages on both topics.
    pub messages: u64,
    /// From the first report's time to the last's, s.
    pub span_s: f64,
}

/// Writes the corrected streams ([`CorrectedStreams`]) of `datagrams` to a bag at `dir`
/// (`plots_corrected` and `reports_corrected`, stamped with the reports' times), for
/// `replay` to feed a tracker with.
pub fn write_corrected_bag<'a>(
    dir: &std::path::Path,
    datagrams: impl IntoIterator<Item = &'a [u8]>,
    options: ReportOptions,
    date_days: i64,
) -> anyhow::Result<CorrectedBag> {
    use crate::bag::{BagTopic, BagWriter, WriterOptions};
    use crate::ros::{cdr, topics};
    let mut streams = CorrectedStreams::new(options.plane, date_days);
    let mut w = BagWriter::create(dir, &WriterOptions::default())?;
    let tp = w.add_topic(BagTopic::ours(
        topics::PLOTS_CORRECTED,
        "CorrectedPlot",
        topics::qos_of(topics::PLOTS_CORRECTED),
    )?)?;
    let ta = w.add_topic(BagTopic::ours(
        topics::ADSB_CORRECTED,
        "CorrectedAdsbReport",
        topics::qos_of(topics::ADSB_CORRECTED),
    )?)?;
    let mut n = 0u64;
    let mut span: Option<(f64, f64)> = None;
    let mut err: Option<anyhow::Error> = None;
    let mut write = |m: CorrectedMessage| {
        let (topic, t_s, bytes) = match &m {
            CorrectedMessage::Plot(p) => (tp, p.time_s, cdr::encode(p)),
            CorrectedMessage::Adsb(a) => (ta, a.time_s, cdr::encode(a)),
        };
        let ns = ((date_days as f64 * crate::time::DAY_S + t_s).max(0.0) * 1e9) as u64;
        let r = bytes
            .map_err(anyhow::Error::from)
            .and_then(|b| w.write(topic, ns, ns, &b).map_err(anyhow::Error::from));
        if let Err(e) = r
            && err.is_none()
        {
            err = Some(e);
        }
        n += 1;
        let s = span.get_or_insert((t_s, t_s));
        *s = (s.0.min(t_s), s.1.max(t_s));
    };
    let mut b = ReportBuilder::new(options);
    for d in datagrams {
        b.push_datagram(d, |r| streams.push(r, &mut write));
    }
    b.finish(|r| streams.push(r, &mut write));
    if let Some(e) = err {
        return Err(e);
    }
    w.finish()?;
    Ok(CorrectedBag {
        messages: n,
        span_s: span.map_or(0.0, |(a, b)| b - a),
    })
}
