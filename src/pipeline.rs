//! The offline chain, synchronous: ASTERIX datagrams → reports → tracks → straight
//! sections → radar noise → per-trajectory radar biases → sensor biases. The commands and
//! the in-process nodes call it; each stage is also usable on its own.

use std::collections::BTreeMap;

use crate::associate::{
    AssociationParams, AssociationStats, Segment, SegmentParams, Track, associate, segment,
};
use crate::asterix::item::DataSourceId;
use crate::estimate::bias::{self, BiasParams, Combine, SensorBias, TrajectoryBias};
use crate::estimate::noise::{self, NoiseOptions, RadarNoise};
use crate::report::{Reject, Report, ReportBuilder, ReportOptions};
use crate::sensors::Sensors;

/// Parameters of the chain.
#[derive(Debug, Clone, Default)]
pub struct ChainParams {
    /// Association.
    pub association: AssociationParams,
    /// Segmentation.
    pub segments: SegmentParams,
    /// Radar noise.
    pub noise: NoiseOptions,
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
    /// Tracks.
    pub tracks: Vec<Track>,
    /// Association counters.
    pub association: AssociationStats,
    /// Straight sections.
    pub segments: Vec<Segment>,
    /// Radar noise.
    pub noise: BTreeMap<DataSourceId, RadarNoise>,
    /// Per-trajectory biases.
    pub trajectories: Vec<TrajectoryBias>,
    /// Sensor biases.
    pub sensors: Vec<SensorBias>,
}

/// Associates, segments and estimates radar biases.
pub fn radar_bias(reports: &[Report], p: &ChainParams) -> BiasResult {
    let (tracks, association) = associate(reports.iter().copied(), p.association);
    let segments: Vec<Segment> = tracks
        .iter()
        .flat_map(|t| segment(t, &p.segments))
        .collect();
    let noise = noise::estimate(&segments, &p.noise);
    let trajectories: Vec<TrajectoryBias> = segments
        .iter()
        .filter_map(|s| bias::estimate_trajectory(s, &noise, &p.bias))
        .collect();
    let sensors = bias::combine(&trajectories, p.combine);
    BiasResult {
        tracks,
        association,
        segments,
        noise,
        trajectories,
        sensors,
    }
}

/// Everything the chain produces.
#[derive(Debug, Clone)]
pub struct FullResult {
    /// The radar-bias half.
    pub bias: BiasResult,
    /// UL per aircraft.
    pub latency: Vec<crate::estimate::latency::LatencyEstimate>,
    /// Reference trajectories: per aircraft, NACp and latency models, filtered and smoothed.
    pub references: Vec<crate::estimate::reference::ReferenceTrajectory>,
}

/// Parameters of the ADS-B half.
#[derive(Debug, Clone, Default)]
pub struct AdsbParams {
    /// UL estimation.
    pub latency: crate::estimate::latency::LatencyParams,
    /// Reference trajectories.
    pub reference: crate::estimate::reference::ReferenceParams,
}

/// The whole chain: radar biases, then UL, then reference trajectories.
pub fn full(reports: &[Report], p: &ChainParams, a: &AdsbParams) -> FullResult {
    use crate::estimate::reference::{self, ErrorModel};
    let bias = radar_bias(reports, p);
    let latency =
        crate::estimate::latency::estimate(&bias.segments, &bias.sensors, &bias.noise, &a.latency);
    let by_key: BTreeMap<_, _> = latency.iter().map(|l| (l.key, l)).collect();
    let mut references = Vec::new();
    for t in &bias.tracks {
        for m in [ErrorModel::Nacp, ErrorModel::Latency] {
            if let Some((f, s)) = reference::build(
                t,
                &bias.sensors,
                &bias.noise,
                by_key.get(&t.key).copied(),
                m,
                &a.reference,
            ) {
                references.push(f);
                references.push(s);
            }
        }
    }
    FullResult {
        bias,
        latency,
        references,
    }
}
