//! The back half of the streaming chain: radar biases from the closed sections, then each
//! aircraft's UL and its reference trajectories, and [`Chain`], the whole chain in one
//! process for the offline commands.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use super::{StreamParams, TrackEvent, TrackPiece, TrackStage};
use crate::associate::TrackKey;
use crate::estimate::bias::{
    self, BiasAccumulator, BiasParams, BiasSet, Combine, SensorBias, TrajectoryBias,
};
use crate::estimate::joint::{JointAccumulator, JointParams};
use crate::estimate::latency::{LatencyAccumulator, LatencyEstimate, LatencyParams};
use crate::estimate::noise::RadarNoise;
use crate::estimate::reference::{ReferenceBuilder, ReferenceParams, ReferenceTrajectory};
use crate::report::Report;
use survfuse_asterix::item::DataSourceId;

/// Radar biases, section by section: the bias-augmented filter on each closed section with
/// the noise it carries, its estimate added to the information accumulator — or, with
/// [`Combine::Joint`], the section's information added to the joint estimate. After every
/// event the sensor biases are those of every section so far, and their version is the
/// event's sequence number. They are solved for when first asked after a change, not at every
/// section: a consumer that reads them once at the end pays for one solve.
#[derive(Debug, Clone)]
pub struct BiasStage {
    params: BiasParams,
    acc: BiasAccumulator,
    joint: Option<JointAccumulator>,
    /// The biases of the accumulator as it is; empty after a change until asked for.
    set: OnceLock<BiasSet>,
    noise: BTreeMap<DataSourceId, RadarNoise>,
    version: Option<u64>,
    sections: u64,
    changed: bool,
}

impl BiasStage {
    /// A stage with the filter's parameters and the combination method (with
    /// [`Combine::Joint`], the joint estimate's default parameters).
    pub fn new(params: BiasParams, combine: Combine) -> Self {
        BiasStage {
            params,
            acc: BiasAccumulator::new(combine),
            joint: (combine == Combine::Joint)
                .then(|| JointAccumulator::new(JointParams::default())),
            set: OnceLock::from(BiasSet::default()),
            noise: BTreeMap::new(),
            version: None,
            sections: 0,
            changed: false,
        }
    }

    /// Takes an event; returns the section's trajectory estimate, if it gave one (never
    /// with the joint estimate: see [`Self::changed`]).
    pub fn on_event(&mut self, ev: &TrackEvent) -> Option<TrajectoryBias> {
        self.version = Some(ev.seq());
        self.noise = ev.noise().clone();
        self.changed = false;
        let TrackEvent::Section { segment, noise, .. } = ev else {
            return None;
        };
        self.sections += 1;
        if let Some(j) = &mut self.joint {
            if j.add_segment(segment, noise).is_some() {
                self.set = OnceLock::new();
                self.changed = true;
            }
            return None;
        }
        let tb = bias::estimate_trajectory(segment, noise, &self.params)?;
        self.acc.add(&tb);
        self.set = OnceLock::new();
        self.changed = true;
        Some(tb)
    }

    /// Whether the last event changed the biases.
    pub fn changed(&self) -> bool {
        self.changed
    }

    /// The current sensor biases.
    pub fn biases(&self) -> &[SensorBias] {
        &self.bias_set().biases
    }

    /// The current sensor biases with their joint covariance.
    pub fn bias_set(&self) -> &BiasSet {
        self.set.get_or_init(|| match &self.joint {
            Some(j) => j.solve_set(),
            None => self.acc.solve_set(),
        })
    }

    /// The radar noise they were estimated with.
    pub fn noise(&self) -> &BTreeMap<DataSourceId, RadarNoise> {
        &self.noise
    }

    /// Sequence number of the last event taken.
    pub fn version(&self) -> Option<u64> {
        self.version
    }

    /// Trajectories combined (with the joint estimate: sections that gave information).
    pub fn trajectories(&self) -> usize {
        match &self.joint {
            Some(j) => j.sections(),
            None => self.acc.trajectories(),
        }
    }

    /// Sections seen.
    pub fn sections(&self) -> u64 {
        self.sections
    }

    /// The combination method.
    pub fn method(&self) -> Combine {
        self.acc.method()
    }
}

/// What the ADS-B stage gives.
#[derive(Debug, Clone, PartialEq)]
pub enum AdsbOutput {
    /// An aircraft's UL after one more of its sections (provisional), or at the end of the
    /// input with the final biases (`final_estimate`).
    Latency {
        /// The estimate.
        estimate: LatencyEstimate,
        /// Whether it is final.
        final_estimate: bool,
    },
    /// A reference trajectory of one track piece (model and variant).
    Reference(ReferenceTrajectory),
}

#[derive(Debug, Clone)]
struct RefTrack {
    builder: ReferenceBuilder,
    held: Vec<(TrackPiece, BTreeMap<DataSourceId, RadarNoise>)>,
    has_adsb: bool,
    ended: bool,
}

/// Parameters of the ADS-B stage.
#[derive(Debug, Clone, PartialEq)]
pub struct AdsbParams {
    /// UL estimation by the filter.
    pub latency: LatencyParams,
    /// UL from the joint estimate instead ([`crate::estimate::joint`]; give the stage the
    /// joint estimate's radar biases, [`Combine::Joint`]).
    pub joint: Option<JointParams>,
    /// Reference trajectories.
    pub reference: ReferenceParams,
    /// A track piece of an aircraft with ADS-B is held back until the aircraft's UL will not
    /// change much any more, so that its latency-model reference is built with the UL it
    /// would have at the end: until the UL is known to this σ, s (or the track has ended:
    /// no more of its sections will come) …
    pub settle_sigma_s: f64,
    /// … and the part of that σ that comes from the radar biases is below this, s (early
    /// in a recording the biases are not known yet, and the UL rests on them) …
    pub settle_bias_sigma_s: f64,
    /// … but for at most this long after the piece's start, s.
    pub max_hold_s: f64,
}

impl Default for AdsbParams {
    fn default() -> Self {
        AdsbParams {
            latency: LatencyParams::default(),
            joint: None,
            reference: ReferenceParams::default(),
            settle_sigma_s: 0.010,
            settle_bias_sigma_s: 0.0015,
            max_hold_s: 2400.0,
        }
    }
}

/// Each aircraft's UL and reference trajectories, event by event, with the biases of the
/// event's version: a section adds the aircraft's UL pieces (re-evaluated with the latest
/// biases whenever an estimate is given out); a track piece becomes reference trajectories
/// with the aircraft's UL at the time — held back, for an aircraft with ADS-B, until its UL
/// has settled (see [`AdsbParams::settle_sigma_s`]), for at most [`AdsbParams::max_hold_s`].
#[derive(Debug, Clone)]
pub struct AdsbStage {
    p: AdsbParams,
    ul: UlSource,
    refs: BTreeMap<(TrackKey, u64), RefTrack>,
    /// Pieces built.
    pub pieces: u64,
    /// Pieces that waited for their aircraft's UL.
    pub held_pieces: u64,
}

impl AdsbStage {
    /// A stage with parameters `p`.
    pub fn new(p: AdsbParams) -> Self {
        AdsbStage {
            ul: match &p.joint {
                Some(j) => UlSource::Joint(JointAccumulator::new(j.clone())),
                None => UlSource::Filter(LatencyAccumulator::new(p.latency.clone())),
            },
            p,
            refs: BTreeMap::new(),
            pieces: 0,
            held_pieces: 0,
        }
    }

    /// Every aircraft's UL with `biases`, by key.
    pub fn estimates(&self, biases: &BiasSet) -> Vec<LatencyEstimate> {
        self.ul.estimates(biases)
    }

    /// Aircraft whose UL is held.
    pub fn aircraft(&self) -> usize {
        self.ul.len()
    }

    /// Pieces held back now.
    pub fn held(&self) -> usize {
        self.refs.values().map(|r| r.held.len()).sum()
    }

    fn build(
        &mut self,
        slot: (TrackKey, u64),
        piece: &TrackPiece,
        noise: &BTreeMap<DataSourceId, RadarNoise>,
        biases: &BiasSet,
        out: &mut impl FnMut(AdsbOutput),
    ) {
        let ul = self.ul.estimate(&piece.key, biases);
        let Some(rt) = self.refs.get_mut(&slot) else {
            return;
        };
        for r in rt.builder.push(
            &piece.reports,
            &biases.biases,
            noise,
            ul.as_ref(),
            piece.last,
            &self.p.reference,
        ) {
            out(AdsbOutput::Reference(r));
        }
        self.pieces += 1;
    }

    fn release(
        &mut self,
        slot: (TrackKey, u64),
        biases: &BiasSet,
        out: &mut impl FnMut(AdsbOutput),
    ) {
        let held = self
            .refs
            .get_mut(&slot)
            .map(|r| std::mem::take(&mut r.held))
            .unwrap_or_default();
        let mut last = false;
        for (piece, noise) in held {
            last |= piece.last;
            self.build(slot, &piece, &noise, biases, out);
        }
        if last {
            self.refs.remove(&slot);
        }
    }

    /// Whether a track's held pieces can be built now (data time `now_s`).
    fn ready(&self, slot: &(TrackKey, u64), rt: &RefTrack, biases: &BiasSet, now_s: f64) -> bool {
        if !rt.has_adsb {
            return true;
        }
        if rt
            .held
            .first()
            .is_some_and(|(p, _)| now_s - p.t_start_s >= self.p.max_hold_s)
        {
            return true;
        }
        self.ul.estimate(&slot.0, biases).is_some_and(|l| {
            (rt.ended || l.sigma_s <= self.p.settle_sigma_s)
                && l.bias_sigma_s <= self.p.settle_bias_sigma_s
        })
    }

    /// Builds the held pieces that are ready.
    fn release_ready(&mut self, biases: &BiasSet, now_s: f64, out: &mut impl FnMut(AdsbOutput)) {
        let slots: Vec<(TrackKey, u64)> = self
            .refs
            .iter()
            .filter(|(k, r)| !r.held.is_empty() && self.ready(k, r, biases, now_s))
            .map(|(k, _)| *k)
            .collect();
        for s in slots {
            self.release(s, biases, out);
        }
    }

    /// Takes an event with the biases of its version.
    pub fn on_event(
        &mut self,
        ev: &TrackEvent,
        biases: &BiasSet,
        out: &mut impl FnMut(AdsbOutput),
    ) {
        let now_s = match ev {
            TrackEvent::Section { segment, noise, .. } => {
                if self.ul.add_segment(segment, biases, noise) > 0
                    && let Some(estimate) = self.ul.estimate(&segment.key, biases)
                {
                    out(AdsbOutput::Latency {
                        estimate,
                        final_estimate: false,
                    });
                }
                segment.t_end_s
            }
            TrackEvent::Piece { piece, noise, .. } => {
                let slot = (piece.key, piece.instance);
                let rt = self.refs.entry(slot).or_insert_with(|| RefTrack {
                    builder: ReferenceBuilder::new(piece.key, piece.instance),
                    held: Vec::new(),
                    has_adsb: false,
                    ended: false,
                });
                rt.has_adsb |= piece.reports.iter().any(|r| !r.is_radar());
                rt.ended |= piece.last;
                rt.held.push((piece.clone(), noise.clone()));
                self.held_pieces += 1;
                piece.t_end_s
            }
        };
        self.release_ready(biases, now_s, out);
    }

    /// The end of the input: held pieces built, and every aircraft's final UL with `biases`.
    pub fn finish(&mut self, biases: &BiasSet, out: &mut impl FnMut(AdsbOutput)) {
        let slots: Vec<(TrackKey, u64)> = self.refs.keys().copied().collect();
        for s in slots {
            self.release(s, biases, out);
        }
        self.refs.clear();
        for estimate in self.ul.estimates(biases) {
            out(AdsbOutput::Latency {
                estimate,
                final_estimate: true,
            });
        }
    }
}

/// Where the ADS-B stage's UL comes from.
#[derive(Debug, Clone)]
enum UlSource {
    /// The filter per piece, radar plots corrected.
    Filter(LatencyAccumulator),
    /// The joint estimate, given its radar biases.
    Joint(JointAccumulator),
}

impl UlSource {
    fn add_segment(
        &mut self,
        seg: &crate::associate::Segment,
        biases: &BiasSet,
        noise: &BTreeMap<DataSourceId, RadarNoise>,
    ) -> usize {
        match self {
            UlSource::Filter(a) => a.add_segment(seg, biases, noise),
            UlSource::Joint(a) => a
                .add_segment(seg, noise)
                .map_or(0, |si| usize::from(si.has_ul)),
        }
    }

    fn estimate(&self, key: &TrackKey, biases: &BiasSet) -> Option<LatencyEstimate> {
        match self {
            UlSource::Filter(a) => a.estimate(key, biases),
            UlSource::Joint(a) => a.estimate(key, biases),
        }
    }

    fn estimates(&self, biases: &BiasSet) -> Vec<LatencyEstimate> {
        match self {
            UlSource::Filter(a) => a.estimates(biases),
            UlSource::Joint(a) => a.estimates(biases),
        }
    }

    fn len(&self) -> usize {
        match self {
            UlSource::Filter(a) => a.len(),
            UlSource::Joint(a) => a.len(),
        }
    }
}

/// Everything the chain gives, in the order it happens.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainOutput<'a> {
    /// A track event (a closed section or a track piece).
    Event(&'a TrackEvent),
    /// A section's trajectory bias estimate.
    TrajectoryBias(&'a TrajectoryBias),
    /// The sensor biases after an event that changed them.
    SensorBias(&'a [SensorBias]),
    /// From the ADS-B stage.
    Adsb(&'a AdsbOutput),
}

/// The whole chain in one process: the three stages in sequence, each event passed on with
/// the biases of its version — exactly what the node set does across processes.
#[derive(Debug, Clone)]
pub struct Chain {
    /// Association, sections, noise, pieces.
    pub track: TrackStage,
    /// Radar biases.
    pub bias: BiasStage,
    /// UL and references.
    pub adsb: AdsbStage,
}

impl Chain {
    /// A chain with the given parameters.
    /// With [`Combine::Joint`] the ADS-B stage takes its UL from the joint estimate too
    /// (with the joint's default parameters unless `ap.joint` names others).
    pub fn new(sp: StreamParams, bp: BiasParams, combine: Combine, mut ap: AdsbParams) -> Self {
        if combine == Combine::Joint && ap.joint.is_none() {
            ap.joint = Some(JointParams::default());
        }
        Chain {
            track: TrackStage::new(sp),
            bias: BiasStage::new(bp, combine),
            adsb: AdsbStage::new(ap),
        }
    }

    fn on_event(&mut self, ev: &TrackEvent, out: &mut impl FnMut(ChainOutput<'_>)) {
        out(ChainOutput::Event(ev));
        if let Some(tb) = self.bias.on_event(ev) {
            out(ChainOutput::TrajectoryBias(&tb));
        }
        if self.bias.changed() {
            out(ChainOutput::SensorBias(self.bias.biases()));
        }
        let biases = self.bias.bias_set().clone();
        self.adsb
            .on_event(ev, &biases, &mut |o| out(ChainOutput::Adsb(&o)));
    }

    /// Takes one report.
    pub fn push(&mut self, r: Report, out: &mut impl FnMut(ChainOutput<'_>)) {
        let mut events = Vec::new();
        self.track.push(r, &mut |e| events.push(e));
        for ev in &events {
            self.on_event(ev, out);
        }
    }

    /// The end of the input: open tracks close, held pieces are built, final UL.
    pub fn finish(&mut self, out: &mut impl FnMut(ChainOutput<'_>)) {
        let mut events = Vec::new();
        self.track.finish(&mut |e| events.push(e));
        for ev in &events {
            self.on_event(ev, out);
        }
        let biases = self.bias.bias_set().clone();
        self.adsb
            .finish(&biases, &mut |o| out(ChainOutput::Adsb(&o)));
    }
}
