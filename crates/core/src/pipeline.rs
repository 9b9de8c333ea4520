//! The chain over a batch of reports, with every intermediate result collected: the
//! streaming core ([`crate::stream`]) fed with the reports in their order, and what it
//! hands on kept in vectors. For tests, benchmarks and small inputs; the commands stream
//! instead, so that their memory does not grow with the input.

use std::collections::BTreeMap;

use crate::associate::{AssociationStats, Segment};
use crate::estimate::bias::{BiasParams, Combine, SensorBias, TrajectoryBias};
use crate::estimate::latency::LatencyEstimate;
use crate::estimate::noise::RadarNoise;
use crate::estimate::reference::ReferenceTrajectory;
use crate::report::{Reject, Report, ReportBuilder, ReportOptions};
use crate::sensors::Sensors;
use crate::stream::{
    AdsbOutput, BiasStage, Chain, ChainOutput, StreamParams, TrackEvent, TrackPiece, TrackStage,
};
use survfuse_asterix::item::DataSourceId;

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
    pub decode: survfuse_asterix::DecodeStats,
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
