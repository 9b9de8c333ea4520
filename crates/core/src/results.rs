//! survfuse's results as types: what `survfuse eval` and `survfuse estimate` write with
//! `--json`, what the `adsb_latency_corrector` and `fusion_tracker` nodes write to their
//! `results_json`, and what the demo, the tests and a user's own tools read back — serde
//! structs shared by every producer and consumer.
//!
//! One vocabulary: a quantity has one name wherever it appears (`latency_s`, `sigma_s`,
//! `coverage_s`), a radar is `"SAC/SIC"`, an aircraft its [`TrackKey`] (`"3C65A1"` for a
//! Mode S address, `"A1234#7"` for a Mode 3/A track), a reference kind
//! [`ReferenceKind`] (`"nacp"`, `"latency_smoothed"` …), a bias term its name in
//! [`crate::estimate::bias::RADAR_TERMS`]. SI units, the unit in each name.
//!
//! ```
//! use survfuse_core::results::Results;
//!
//! let text = r#"{"convention": "…", "latency": [{"target": "3C65A1", "latency_s": 0.25,
//!     "sigma_s": 0.01, "coverage_s": 900.0, "pieces": 3}]}"#;
//! let r: Results = serde_json::from_str(text).unwrap();
//! assert_eq!(r.latency[0].target.to_string(), "3C65A1");
//! assert!(r.radar_bias.is_none());
//! ```

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::associate::TrackKey;
use crate::estimate::bias::{BiasTerm, Combine};
use crate::estimate::reference::{ErrorModel, ReferenceTrajectory};
use crate::track::TrackerStats;
use survfuse_asterix::item::DataSourceId;

/// The frame the time offsets and ULs are given in.
pub const TIME_CONVENTION: &str = "time_offset_s has zero mean over the radars: only differences of radar clocks are observable (truth is compared in the same frame: truth minus the mean truth offset over the radars)";

/// The results of one run. A producer fills what it computes: the latency corrector the
/// radar biases, ULs and references; the tracker node the tracks; `eval` all of them, with
/// the truth's columns when it had a truth.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Results {
    /// The input, as given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<String>,
    /// With several inputs (redundant lines of one feed): what each line delivered.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lines: Vec<LineSummary>,
    /// The frame of time offsets and ULs ([`TIME_CONVENTION`]).
    #[serde(default)]
    pub convention: String,
    /// The radar biases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radar_bias: Option<RadarBiases>,
    /// The same radar biases by other methods, for comparison (`survfuse estimate`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub radar_bias_other_methods: Vec<RadarBiases>,
    /// The UL of each aircraft, by target.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub latency: Vec<AircraftLatency>,
    /// The UL error over the aircraft long enough in coverage (with truth).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latency_error: Option<LatencyErrors>,
    /// The reference trajectories.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub references: Option<References>,
    /// The system tracks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracks: Option<TrackResults>,
    /// What went through.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts: Option<Counts>,
    /// One sentence on what the latency model gained in turns (with truth).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<String>,
}

/// One of several redundant input lines: what it delivered.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LineSummary {
    /// The input (file or address).
    pub input: String,
    /// Records it delivered.
    pub records: u64,
    /// Of them, copies of a record another line (or itself) had delivered first: dropped.
    pub duplicates: u64,
    /// Records no other line delivered.
    pub only_here: u64,
}

impl Results {
    /// Where these results and `other` differ in their estimates: each radar's bias terms,
    /// each aircraft's UL, and the reference trajectories' digests (counts exactly,
    /// coordinate sums and estimates to a relative 1e-9), each difference in a line that
    /// names the two sides by `names`.
    pub fn differences(&self, other: &Results, names: (&str, &str)) -> Vec<String> {
        let (a, b) = names;
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-12);
        let mut diffs = Vec::new();
        let radars = self.radar_bias.as_ref().map_or(&[][..], |r| &r.radars[..]);
        if radars.is_empty() {
            diffs.push(format!("{a}: no radar biases"));
        }
        for r in radars {
            let theirs = other.radar_bias.as_ref().and_then(|o| o.radar(r.sensor));
            for t in &r.terms {
                match theirs.and_then(|o| o.term(t.term)) {
                    Some(w) if close(t.estimate, w.estimate) => {}
                    Some(w) => diffs.push(format!(
                        "radar {} {}: {a} {}, {b} {}",
                        r.sensor, t.term, t.estimate, w.estimate
                    )),
                    None => diffs.push(format!("radar {} {}: not in {b}", r.sensor, t.term)),
                }
            }
        }
        if self.latency.len() != other.latency.len() {
            diffs.push(format!(
                "UL: {a} estimated {} aircraft, {b} {}",
                self.latency.len(),
                other.latency.len()
            ));
        }
        for l in &self.latency {
            match other.latency.iter().find(|o| o.target == l.target) {
                Some(w) if close(l.latency_s, w.latency_s) => {}
                Some(w) => diffs.push(format!(
                    "UL {}: {a} {} s, {b} {} s",
                    l.target, l.latency_s, w.latency_s
                )),
                None => diffs.push(format!("UL {}: not in {b}", l.target)),
            }
        }
        // the digests: counts exactly, coordinate sums to 1e-9 (messages carry ADS-B
        // latitudes recomputed from the plane, which moves the last bits of the ADS-B
        // quantization covariance)
        match (&self.references, &other.references) {
            (Some(x), Some(y)) => {
                let kinds: std::collections::BTreeSet<_> =
                    x.digest.keys().chain(y.digest.keys()).collect();
                for k in kinds {
                    let same = match (x.digest.get(k), y.digest.get(k)) {
                        (Some(p), Some(q)) => {
                            p.trajectories == q.trajectories
                                && p.points == q.points
                                && close(p.sum_x_m, q.sum_x_m)
                                && close(p.sum_y_m, q.sum_y_m)
                        }
                        _ => false,
                    };
                    if !same {
                        let show =
                            |d: Option<&Digest>| d.map_or("none".into(), |d| format!("{d:?}"));
                        diffs.push(format!(
                            "reference trajectories {k}: {a} {}, {b} {}",
                            show(x.digest.get(k)),
                            show(y.digest.get(k))
                        ));
                    }
                }
            }
            _ => diffs.push("no reference digest to compare".into()),
        }
        diffs
    }
}

/// How the radar biases (and the ULs resting on them) were estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BiasMethod {
    /// The thesis' filter per straight section, sections fused by their covariances.
    Information,
    /// The thesis' filter per straight section, the thesis' per-term weighted mean.
    Thesis,
    /// The filter with the ADS-B reports as a reference (their own bias terms).
    AdsbReferenced,
    /// One estimate of every radar term and every UL.
    Joint,
}

impl From<Combine> for BiasMethod {
    fn from(c: Combine) -> Self {
        match c {
            Combine::Information => BiasMethod::Information,
            Combine::Thesis => BiasMethod::Thesis,
            Combine::Joint => BiasMethod::Joint,
        }
    }
}

/// Every radar's biases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadarBiases {
    /// How they were estimated.
    pub method: BiasMethod,
    /// Whether the input had ended (every trajectory is in).
    #[serde(rename = "final")]
    pub is_final: bool,
    /// Per radar, sorted by radar.
    pub radars: Vec<RadarBias>,
    /// Covariance of every term of every radar, (6·n)² row-major, radars in the order of
    /// `radars`, SI (empty where the producer has only the σ).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub covariance: Vec<f64>,
}

impl RadarBiases {
    /// The radar `sensor`'s.
    pub fn radar(&self, sensor: DataSourceId) -> Option<&RadarBias> {
        self.radars.iter().find(|r| r.sensor == sensor)
    }
}

/// One radar's biases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadarBias {
    /// The radar.
    #[serde(with = "sensor_id")]
    pub sensor: DataSourceId,
    /// Straight sections (trajectories) combined.
    pub trajectories: u64,
    /// Its six terms, in the order of [`BiasTerm::ALL`].
    pub terms: Vec<TermEstimate>,
    /// Its noise, as estimated from its plots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<RadarNoise>,
}

impl RadarBias {
    /// The term `t`.
    pub fn term(&self, t: BiasTerm) -> Option<&TermEstimate> {
        self.terms.iter().find(|e| e.term == t)
    }
}

/// One bias term of one radar, SI (the unit is in the term's name).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TermEstimate {
    /// The term.
    pub term: BiasTerm,
    /// Estimate.
    pub estimate: f64,
    /// Its σ.
    pub sigma: f64,
    /// The simulated truth (time offset: minus the mean over the radars).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<f64>,
    /// Estimate − truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<f64>,
    /// The Cramér–Rao bound at the truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crlb: Option<f64>,
}

/// A radar's noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RadarNoise {
    /// Range σ, m.
    pub sigma_range_m: f64,
    /// Azimuth σ, rad.
    pub sigma_azimuth_rad: f64,
    /// Height σ, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_height_m: Option<f64>,
    /// Plot residuals it rests on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
}

/// One aircraft's uncompensated latency (UL > 0: the reported position lies behind the
/// aircraft), relative to the radars' mean clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AircraftLatency {
    /// The aircraft.
    #[serde(with = "track_key")]
    pub target: TrackKey,
    /// Its callsign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub callsign: Option<String>,
    /// UL, s.
    pub latency_s: f64,
    /// Its σ, s.
    pub sigma_s: f64,
    /// Time covered by the track pieces it rests on, s.
    pub coverage_s: f64,
    /// Those pieces.
    pub pieces: u32,
    /// The simulated truth in the radars' mean-clock frame, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth_s: Option<f64>,
    /// UL − truth, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_s: Option<f64>,
    /// The Cramér–Rao bound at the truth, radar biases unknown, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crlb_s: Option<f64>,
}

/// The UL error over the aircraft with enough coverage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LatencyErrors {
    /// The coverage an aircraft needs to count, s.
    pub min_coverage_s: f64,
    /// Aircraft counted.
    pub aircraft: u64,
    /// RMS error, s.
    pub rms_s: f64,
    /// Mean error, s.
    pub mean_s: f64,
    /// RMS of their Cramér–Rao bounds, s (when every one has a bound).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crlb_rms_s: Option<f64>,
}

/// A kind of reference trajectory: its ADS-B error model, filtered (the thesis' filter) or
/// smoothed (RTS). Written `nacp`, `latency`, `nacp_smoothed`, `latency_smoothed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ReferenceKind {
    /// The error model.
    pub model: ErrorModel,
    /// Smoothed (RTS) rather than filtered.
    pub smoothed: bool,
}

impl ReferenceKind {
    /// The four kinds, filtered first.
    pub const ALL: [ReferenceKind; 4] = [
        ReferenceKind::new(ErrorModel::Nacp, false),
        ReferenceKind::new(ErrorModel::Latency, false),
        ReferenceKind::new(ErrorModel::Nacp, true),
        ReferenceKind::new(ErrorModel::Latency, true),
    ];

    /// The kind of `model`, `smoothed` or not.
    pub const fn new(model: ErrorModel, smoothed: bool) -> Self {
        ReferenceKind { model, smoothed }
    }
}

impl std::fmt::Display for ReferenceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}{}",
            self.model,
            if self.smoothed { "_smoothed" } else { "" }
        )
    }
}

impl std::str::FromStr for ReferenceKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (model, smoothed) = match s.strip_suffix("_smoothed") {
            Some(m) => (m, true),
            None => (s, false),
        };
        Ok(ReferenceKind::new(model.parse()?, smoothed))
    }
}

impl Serialize for ReferenceKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for ReferenceKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// The reference trajectories: a digest of every one — how many, how many points, the sums
/// of their coordinates, per kind: equal for two runs that built the same trajectories, so
/// two runs compare without keeping the trajectories — and their errors against truth.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct References {
    /// By kind.
    pub digest: BTreeMap<ReferenceKind, Digest>,
    /// Errors against truth by kind, in straight flight, in turns and overall.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub errors: BTreeMap<ReferenceKind, ReferenceErrors>,
    /// Turn rate from which a truth instant counts as in a turn, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_threshold_rad_s: Option<f64>,
}

impl References {
    /// Adds a trajectory to the digest.
    pub fn add(&mut self, r: &ReferenceTrajectory) {
        let e = self
            .digest
            .entry(ReferenceKind::new(r.model, r.smoothed))
            .or_default();
        e.trajectories += 1;
        for p in &r.points {
            e.points += 1;
            e.sum_x_m += p.x_m;
            e.sum_y_m += p.y_m;
        }
    }

    /// Reference trajectories of every kind.
    pub fn trajectories(&self) -> u64 {
        self.digest.values().map(|e| e.trajectories).sum()
    }
}

/// The digest of the reference trajectories of one kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Digest {
    /// Trajectories (track pieces).
    pub trajectories: u64,
    /// Points.
    pub points: u64,
    /// Σ x, m.
    pub sum_x_m: f64,
    /// Σ y, m.
    pub sum_y_m: f64,
}

/// The system tracks: what the tracker did, and (with truth) how good its tracks were.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrackResults {
    /// Output period, s.
    pub period_s: f64,
    /// Outputs: track instants (`eval`) or track messages published (the node).
    pub outputs: u64,
    /// The tracker fed with corrected reports.
    pub corrected: TrackRun,
    /// The tracker fed with the raw reports (`eval`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub raw: Option<TrackRun>,
    /// The cost of correcting and tracking one report, both trackers, µs (`eval`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub update_cost_us: Option<Quantiles>,
    /// From a report's receipt by ingest to its track's update, ms (the node).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ingest_to_update_ms: Option<Quantiles>,
    /// What was written as ASTERIX CAT062.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cat062: Option<Cat062Output>,
    /// Another SDPS's tracks, scored the same way (`eval --tracks`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub other: Option<OtherTracks>,
}

/// One tracker's run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrackRun {
    /// Against truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score: Option<TrackScore>,
    /// What it did.
    pub stats: TrackerStats,
}

/// Median and 99th percentile.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Quantiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
}

/// The CAT062 output.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Cat062Output {
    /// Records.
    pub records: u64,
    /// UDP datagrams.
    pub datagrams: u64,
}

/// Another SDPS's system tracks, scored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OtherTracks {
    /// Their file.
    pub input: String,
    /// CAT062 records read.
    pub records: u64,
    /// Against truth.
    pub score: TrackScore,
}

/// What went through a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Counts {
    /// Reports.
    pub reports: u64,
    /// Radar reports among them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radar_reports: Option<u64>,
    /// Tracks.
    pub tracks: u64,
    /// Straight sections.
    pub segments: u64,
    /// Track pieces.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pieces: Option<u64>,
    /// Reference trajectories.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_trajectories: Option<u64>,
    /// Reports that came after their track had moved on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub late_reports: Option<u64>,
    /// The most reports held at once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_reports_held: Option<u64>,
    /// Reports associated by Mode S address, by Mode 3/A, by Mode 3/A then address, not at
    /// all (`survfuse estimate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub association: Option<AssociationCounts>,
    /// Records rejected, by reason.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub rejected: BTreeMap<String, u64>,
}

/// How reports were associated.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct AssociationCounts {
    /// By Mode S address.
    pub by_address: u64,
    /// By Mode 3/A code and gating.
    pub by_mode_3a: u64,
    /// By Mode 3/A, then joined to an address track.
    pub by_mode_3a_to_address: u64,
    /// Not associated.
    pub unassociated: u64,
}

/// A radar as `"SAC/SIC"`.
mod sensor_id {
    use super::DataSourceId;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(id: &DataSourceId, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(id)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DataSourceId, D::Error> {
        let s = String::deserialize(d)?;
        let bad = || serde::de::Error::custom(format!("'{s}' is not a radar SAC/SIC"));
        let (sac, sic) = s.split_once('/').ok_or_else(bad)?;
        Ok(DataSourceId {
            sac: sac.trim().parse().map_err(|_| bad())?,
            sic: sic.trim().parse().map_err(|_| bad())?,
        })
    }
}

/// A target by its [`TrackKey`]'s text.
mod track_key {
    use super::TrackKey;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(k: &TrackKey, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(k)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<TrackKey, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

// The error statistics the evaluation computes, as they are written.

/// Along, cross and horizontal error statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ErrorStats {
    /// Points.
    pub n: usize,
    /// RMS along-track error, m.
    pub rms_along_m: f64,
    /// RMS cross-track error, m.
    pub rms_cross_m: f64,
    /// RMS horizontal error, m.
    pub rms_horizontal_m: f64,
    /// Mean along-track error, m (negative: behind the aircraft, i.e. lag).
    pub mean_along_m: f64,
}

/// Errors of one kind of reference, split into straight and turning parts.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ReferenceErrors {
    /// Where the truth turns slower than the threshold.
    pub straight: ErrorStats,
    /// Where it turns faster.
    pub turn: ErrorStats,
    /// Everywhere.
    pub all: ErrorStats,
}

/// Horizontal error statistics of one part.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PositionStats {
    /// Samples (track × output instant).
    pub n: u64,
    /// RMS horizontal error, m.
    pub rms_horizontal_m: f64,
    /// 95th percentile of the horizontal error, m (1 m bins).
    pub p95_horizontal_m: f64,
    /// RMS along track, m.
    pub rms_along_m: f64,
    /// RMS cross track, m.
    pub rms_cross_m: f64,
    /// Mean along track, m (negative: lag).
    pub mean_along_m: f64,
    /// RMS velocity error (vector), m/s.
    pub rms_velocity_mps: f64,
}

/// The score of one tracker run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrackScore {
    /// Straight flight (truth turn rate below the threshold).
    pub straight: PositionStats,
    /// Turns.
    pub turn: PositionStats,
    /// Everywhere.
    pub all: PositionStats,
    /// Everywhere, aircraft with ADS-B.
    pub with_adsb: PositionStats,
    /// Everywhere, aircraft seen by radar only.
    pub radar_only: PositionStats,
    /// Aircraft with ADS-B, from the first of its ADS-B reports that came corrected (its
    /// UL known) on.
    pub adsb_corrected: PositionStats,
    /// Aircraft with reports.
    pub aircraft: u64,
    /// Output instants in the aircraft's time in coverage.
    pub truth_instants: u64,
    /// Of those, held by a confirmed track.
    pub covered_instants: u64,
    /// covered / truth.
    pub coverage: f64,
    /// Distinct tracks on an aircraft, averaged over the aircraft.
    pub tracks_per_aircraft: f64,
    /// Times a track went from one aircraft to another.
    pub swaps: u64,
    /// Confirmed tracks never on any aircraft.
    pub false_tracks: u64,
    /// Output instants at which two or more confirmed tracks were on one aircraft.
    pub duplicate_instants: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_kinds_read_back_as_written() {
        for k in ReferenceKind::ALL {
            assert_eq!(k.to_string().parse::<ReferenceKind>(), Ok(k));
        }
        assert_eq!(ReferenceKind::ALL[3].to_string(), "latency_smoothed");
        assert!("gps_smoothed".parse::<ReferenceKind>().is_err());
    }

    #[test]
    fn results_read_back_as_written() {
        let r = Results {
            convention: TIME_CONVENTION.into(),
            radar_bias: Some(RadarBiases {
                method: BiasMethod::Joint,
                is_final: true,
                radars: vec![RadarBias {
                    sensor: DataSourceId { sac: 20, sic: 1 },
                    trajectories: 12,
                    terms: BiasTerm::ALL
                        .iter()
                        .map(|&term| TermEstimate {
                            term,
                            estimate: 1.5,
                            sigma: 0.25,
                            truth: Some(1.0),
                            error: Some(0.5),
                            crlb: None,
                        })
                        .collect(),
                    noise: None,
                }],
                covariance: vec![],
            }),
            latency: vec![AircraftLatency {
                target: TrackKey::Mode3A(0o1234, 7),
                callsign: None,
                latency_s: 0.25,
                sigma_s: 0.01,
                coverage_s: 900.0,
                pieces: 3,
                truth_s: None,
                error_s: None,
                crlb_s: Some(0.008),
            }],
            references: Some(References {
                digest: [(ReferenceKind::ALL[1], Digest::default())].into(),
                ..Default::default()
            }),
            ..Default::default()
        };
        let text = serde_json::to_string(&r).unwrap();
        assert!(text.contains(r#""sensor":"20/1""#), "{text}");
        assert!(text.contains(r#""target":"A1234#7""#), "{text}");
        assert!(text.contains(r#""term":"time_offset_s""#), "{text}");
        assert!(text.contains(r#""final":true"#), "{text}");
        let back: Results = serde_json::from_str(&text).unwrap();
        assert_eq!(back, r);
    }
}
