//! One evaluation run, as `survfuse eval` and the demo make it: the reports of a feed go
//! once, in their order, through the streaming chain (radar biases, ULs, references) and the
//! fusion (the system tracker on corrected and on raw reports); what comes out is scored
//! against the truth as it comes, so memory does not grow with the feed.
//!
//! The steps: [`Evaluator::new`] sets the chain, the tracker and the scorers up;
//! [`Evaluator::push`] takes each report; [`Evaluator::end`] flushes what is open (after
//! it, [`Evaluator::score_other`] may score another SDPS's tracks against the same truth);
//! [`Evaluator::finish`] makes the [`Results`] and the tables ([`super::tables`]).
//!
//! ```
//! use survfuse_core::eval::run::{EvalOptions, Evaluator};
//! use survfuse_core::geo::{Geodetic, SystemPlane};
//!
//! let plane = SystemPlane::new(Geodetic::from_degrees(44.5, 5.0, 0.0));
//! let ev = Evaluator::new(EvalOptions::default(), plane, None, Default::default());
//! let out = ev.finish(None).unwrap();
//! assert!(out.results.latency.is_empty());
//! ```

use std::io::Write;

use super::crlb::JointBoundAccumulator;
use super::plots::PlotPicker;
use super::tables;
use super::tracks::{TrackScoreParams, TrackScorer};
use super::{EvalParams, ReferenceScorer, TIME_CONVENTION};
use crate::associate::SegmentParams;
use crate::estimate::bias::{BiasParams, Combine};
use crate::estimate::latency::LatencyEstimate;
use crate::estimate::reference::ReferenceParams;
use crate::geo::{PlanePoint, SystemPlane};
use crate::report::Report;
use crate::results::{Counts, OtherTracks, Quantiles, References, Results, TrackResults, TrackRun};
use crate::sim::truth::Truth;
use crate::stream::stages::AdsbParams;
use crate::stream::{AdsbOutput, Chain, ChainOutput, StreamParams, TrackEvent};
use crate::track::cat062::Cat062Writer;
use crate::track::fusion::{Fusion, FusionOutput, Variant};
use crate::track::{TrackState, TrackerParams};
use survfuse_asterix::item::DataSourceId;

/// How to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalOptions {
    /// How radar biases and ULs are estimated.
    pub method: Combine,
    /// Acceleration σ of the reference trajectories' CV model, m/s².
    pub reference_sigma_accel_mps2: f64,
    /// Longest straight section, s.
    pub max_section_s: f64,
    /// The system tracker, if it is to run.
    pub tracker: Option<TrackerOptions>,
    /// Keep a turn and its reports for the plots.
    pub pick_plots: bool,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            method: Combine::default(),
            reference_sigma_accel_mps2: ReferenceParams::default().sigma_accel_mps2,
            max_section_s: SegmentParams::default().max_duration_s,
            tracker: Some(TrackerOptions::default()),
            pick_plots: false,
        }
    }
}

/// How the system tracker runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerOptions {
    /// Output period, s.
    pub period_s: f64,
    /// Use the velocity and turn rate Mode S EHS radars read.
    pub ehs: bool,
    /// Move the ADS-B reports of an aircraft without a UL by the fleet's.
    pub fleet_prior: bool,
    /// Learn each aircraft's provisional UL from its radar plots.
    pub provisional_ul: bool,
    /// Correct a radar's plots by early biases until its first SensorBias.
    pub early_biases: bool,
}

impl Default for TrackerOptions {
    fn default() -> Self {
        TrackerOptions {
            period_s: 1.0,
            ehs: true,
            fleet_prior: true,
            provisional_ul: true,
            early_biases: true,
        }
    }
}

/// Where the corrected tracker's tracks are written as they come.
#[derive(Default)]
pub struct TrackWriters {
    /// ASTERIX CAT062 1.20 blocks.
    pub cat062: Option<Box<dyn Write>>,
    /// One JSON line per track and output instant.
    pub jsonl: Option<Box<dyn Write>>,
}

/// What an evaluation gives.
pub struct Evaluation<'a> {
    /// The results.
    pub results: Results,
    /// Its tables 1–4 and the verdict, as printed.
    pub tables: String,
    /// The turn and the reports picked for the plots ([`EvalOptions::pick_plots`]).
    pub plots: Option<PlotPicker<'a>>,
}

/// A failure to write the tracks.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A track output.
    #[error("writing the tracks: {0}")]
    Tracks(#[from] std::io::Error),
    /// A track that could not be written as JSON.
    #[error("writing the tracks as JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A CAT062 block.
    #[error("writing CAT062: {0}")]
    Cat062(#[from] survfuse_asterix::EncodeError),
}

/// What the chain hands on, gathered.
struct ChainSink<'a> {
    truth: Option<&'a Truth>,
    scorer: Option<ReferenceScorer<'a>>,
    picker: Option<PlotPicker<'a>>,
    references: References,
    finals: Vec<LatencyEstimate>,
    bound: Option<JointBoundAccumulator>,
}

impl ChainSink<'_> {
    fn on(&mut self, o: ChainOutput<'_>) {
        match o {
            ChainOutput::Event(TrackEvent::Section { segment, .. }) => {
                if let (Some(b), Some(t)) = (self.bound.as_mut(), self.truth) {
                    b.add(t, segment);
                }
            }
            ChainOutput::Event(TrackEvent::Piece { piece, .. }) => {
                if let Some(p) = self.picker.as_mut() {
                    p.on_piece(piece);
                }
            }
            ChainOutput::Adsb(AdsbOutput::Reference(r)) => {
                self.references.add(r);
                if let Some(s) = self.scorer.as_mut() {
                    s.add(r);
                }
                if let Some(p) = self.picker.as_mut() {
                    p.on_reference(r);
                }
            }
            ChainOutput::Adsb(AdsbOutput::Latency {
                estimate,
                final_estimate: true,
            }) => self.finals.push(estimate.clone()),
            _ => {}
        }
    }
}

/// What the fusion hands on: scored (corrected, raw, and the raw reports again for another
/// SDPS's tracks), and the corrected tracks written.
struct FusionSink<'a> {
    plane: SystemPlane,
    scorers: Option<[TrackScorer<'a>; 3]>,
    writers: TrackWriters,
    writer: Cat062Writer,
    error: Option<EvalError>,
    instants: u64,
}

impl FusionSink<'_> {
    fn on(&mut self, o: FusionOutput<'_>) {
        match o {
            FusionOutput::Measurement(v, corrected, m) => {
                if let Some(s) = self.scorers.as_mut() {
                    s[v as usize].on_report(m, corrected);
                    if v == Variant::Raw {
                        s[2].on_report(m, false);
                    }
                }
            }
            FusionOutput::Tracks(v, t, tracks) => {
                self.instants += u64::from(v == Variant::Corrected);
                if let Some(s) = self.scorers.as_mut() {
                    s[v as usize].on_snapshot(t, tracks);
                }
                if v == Variant::Corrected {
                    let w = &mut self.writer;
                    let r = write_tracks(&mut self.writers, &self.plane, w, tracks);
                    if let Err(e) = r {
                        self.error.get_or_insert(e);
                    }
                }
            }
            FusionOutput::Deleted(v, t, numbers) => {
                if v == Variant::Corrected
                    && let Some(out) = self.writers.cat062.as_mut()
                {
                    let recs = self.writer.ended(numbers, t);
                    let r = Cat062Writer::blocks(&recs, 1400)
                        .map_err(EvalError::from)
                        .and_then(|blocks| {
                            blocks
                                .iter()
                                .try_for_each(|b| out.write_all(b).map_err(EvalError::from))
                        });
                    if let Err(e) = r {
                        self.error.get_or_insert(e);
                    }
                }
            }
        }
    }
}

/// Writes the tracks of one instant: CAT062 blocks and JSON lines.
fn write_tracks(
    out: &mut TrackWriters,
    plane: &SystemPlane,
    writer: &mut Cat062Writer,
    tracks: &[TrackState],
) -> Result<(), EvalError> {
    if let Some(w) = out.cat062.as_mut() {
        let recs: Vec<_> = tracks
            .iter()
            .filter_map(|s| writer.record(s, false).ok())
            .collect();
        for b in Cat062Writer::blocks(&recs, 1400)? {
            w.write_all(&b)?;
        }
    }
    if let Some(w) = out.jsonl.as_mut() {
        for t in tracks {
            let mut v = serde_json::to_value(t)?;
            let g = plane.unproject(
                &PlanePoint {
                    x_m: t.position_m[0],
                    y_m: t.position_m[1],
                },
                t.height_m.unwrap_or(0.0),
            );
            v["latitude_deg"] = serde_json::json!(g.lat_deg());
            v["longitude_deg"] = serde_json::json!(g.lon_deg());
            serde_json::to_writer(&mut *w, &v)?;
            w.write_all(b"\n")?;
        }
    }
    Ok(())
}

/// One evaluation run.
pub struct Evaluator<'a> {
    options: EvalOptions,
    truth: Option<&'a Truth>,
    chain: Chain,
    fusion: Option<Fusion>,
    on_chain: ChainSink<'a>,
    on_fusion: FusionSink<'a>,
    cost_us: Vec<f32>,
    ended: bool,
    other: OtherBatch,
}

/// Another SDPS's tracks, gathered into instants.
#[derive(Default)]
struct OtherBatch {
    instant: Option<f64>,
    batch: Vec<TrackState>,
    records: u64,
}

impl<'a> Evaluator<'a> {
    /// Step 1: the chain, the tracker and the scorers, for reports in `plane`, scored
    /// against `truth` when given; the corrected tracks written to `writers`.
    pub fn new(
        options: EvalOptions,
        plane: SystemPlane,
        truth: Option<&'a Truth>,
        writers: TrackWriters,
    ) -> Self {
        let ap = AdsbParams {
            reference: ReferenceParams {
                sigma_accel_mps2: options.reference_sigma_accel_mps2,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut sp = StreamParams::default();
        sp.segments.max_duration_s = options.max_section_s;
        let chain = Chain::new(sp, BiasParams::default(), options.method, ap);
        let fusion = options.tracker.map(|t| {
            let mut f = Fusion::new(
                plane,
                TrackerParams {
                    ehs: t.ehs,
                    ..Default::default()
                },
                t.period_s,
                true,
            );
            f.corrections.set_fleet_prior(t.fleet_prior);
            f.corrections.set_provisional(t.provisional_ul);
            f.corrections.set_early_biases(t.early_biases);
            f
        });
        let score_p = TrackScoreParams {
            period_s: options.tracker.map_or(1.0, |t| t.period_s),
            ..Default::default()
        };
        let scorers = truth.map(|t| {
            [
                TrackScorer::new(t, &plane, score_p),
                TrackScorer::new(t, &plane, score_p),
                TrackScorer::new(t, &plane, score_p),
            ]
        });
        Evaluator {
            on_chain: ChainSink {
                truth,
                scorer: truth.map(|t| ReferenceScorer::new(t, &plane, &EvalParams::default())),
                picker: truth.filter(|_| options.pick_plots).map(PlotPicker::new),
                references: References::default(),
                finals: Vec::new(),
                // the Cramér–Rao bounds at the truth, accumulated section by section
                bound: truth.and_then(JointBoundAccumulator::new),
            },
            on_fusion: FusionSink {
                plane,
                scorers,
                writers,
                writer: Cat062Writer::new(plane, DataSourceId { sac: 0, sic: 100 }, 1),
                error: None,
                instants: 0,
            },
            options,
            truth,
            chain,
            fusion,
            cost_us: Vec::new(),
            ended: false,
            other: OtherBatch::default(),
        }
    }

    /// Step 2: one report, in the feed's order, through the fusion (its cost measured) and
    /// the chain.
    pub fn push(&mut self, r: Report) {
        if let Some(f) = self.fusion.as_mut() {
            let t0 = std::time::Instant::now();
            let sink = &mut self.on_fusion;
            f.push(&r, &mut |o| sink.on(o));
            // the cost of correcting and tracking one report, both trackers (µs)
            if self.cost_us.len() < 2_000_000 {
                self.cost_us.push((t0.elapsed().as_secs_f64() * 1e6) as f32);
            }
        }
        let (fusion, sink) = (&mut self.fusion, &mut self.on_chain);
        self.chain.push(r, &mut |o| {
            if let Some(f) = fusion.as_mut() {
                f.on_chain(&o);
            }
            sink.on(o);
        });
    }

    /// Step 3: flushes what the chain and the tracker hold open (once; [`Self::finish`]
    /// calls it if it has not run).
    pub fn end(&mut self) {
        if std::mem::replace(&mut self.ended, true) {
            return;
        }
        let (fusion, sink) = (&mut self.fusion, &mut self.on_chain);
        self.chain.finish(&mut |o| {
            if let Some(f) = fusion.as_mut() {
                f.on_chain(&o);
            }
            sink.on(o);
        });
        if let Some(f) = self.fusion.as_mut() {
            let sink = &mut self.on_fusion;
            f.finish(&mut |o| sink.on(o));
        }
    }

    /// Scores one system track of another SDPS (in the order of its recording; gathered
    /// into instants of the tracker's period) with the scorer that has seen the feed's raw
    /// reports, after [`Self::end`]. Without truth it is only counted.
    pub fn score_other(&mut self, track: TrackState) {
        let period = self.options.tracker.map_or(1.0, |t| t.period_s);
        let o = &mut self.other;
        o.records += 1;
        let k = (track.t_s / period).floor() * period;
        if let Some(i) = o.instant
            && i != k
            && let Some(s) = self.on_fusion.scorers.as_mut()
        {
            s[2].on_snapshot(i, &o.batch);
            o.batch.clear();
        }
        o.instant = Some(k);
        o.batch.push(track);
    }

    /// Step 4: the results and the tables; `other` names the file [`Self::score_other`]
    /// read.
    pub fn finish(mut self, other: Option<String>) -> Result<Evaluation<'a>, EvalError> {
        self.end();
        if let (Some(k), Some(s)) = (self.other.instant.take(), self.on_fusion.scorers.as_mut()) {
            s[2].on_snapshot(k, &self.other.batch);
        }
        if let Some(e) = self.on_fusion.error.take() {
            return Err(e);
        }
        for w in [
            self.on_fusion.writers.cat062.as_mut(),
            self.on_fusion.writers.jsonl.as_mut(),
        ]
        .into_iter()
        .flatten()
        {
            w.flush()?;
        }
        let other = other.map(|name| (name, self.other.records));
        let results = self.results(other);
        let tables = self.tables(&results);
        Ok(Evaluation {
            results,
            tables,
            plots: self.on_chain.picker,
        })
    }

    /// The results of the run.
    fn results(&mut self, other: Option<(String, u64)>) -> Results {
        let truth = self.truth;
        let method = self.options.method.into();
        let mut radar_bias = super::radar_biases(method, self.chain.bias.biases(), truth);
        let mut latency = super::aircraft_latencies(&self.on_chain.finals, truth);
        if let Some(b) = self.on_chain.bound.take().and_then(|b| b.finish()) {
            super::add_bounds(&mut radar_bias, &mut latency, &b);
        }
        let mut references = std::mem::take(&mut self.on_chain.references);
        if let Some(s) = &self.on_chain.scorer {
            references.errors = s
                .errors()
                .into_iter()
                .map(|((m, smoothed), e)| (crate::results::ReferenceKind::new(m, smoothed), e))
                .collect();
            references.turn_threshold_rad_s = Some(EvalParams::default().turn_threshold_rad_s);
        }
        let stats = self.chain.track.stats();
        let counts = Counts {
            reports: 0,
            tracks: stats.tracks,
            segments: stats.sections,
            pieces: Some(stats.pieces),
            reference_trajectories: Some(references.trajectories()),
            late_reports: Some(stats.late),
            peak_reports_held: Some(stats.peak_held as u64),
            ..Default::default()
        };
        Results {
            input: None,
            convention: TIME_CONVENTION.into(),
            radar_bias: Some(radar_bias),
            latency_error: tables::latency_errors(&latency),
            latency,
            verdict: tables::verdict(&references.errors),
            references: Some(references),
            tracks: self.track_results(other),
            counts: Some(counts),
            ..Default::default()
        }
    }

    fn track_results(&mut self, other: Option<(String, u64)>) -> Option<TrackResults> {
        let f = self.fusion.as_ref()?;
        let (corrected, raw) = f.stats();
        self.cost_us.sort_by(f32::total_cmp);
        let q = |p: f64| {
            let c = &self.cost_us;
            c.get(((c.len() as f64 - 1.0) * p).round() as usize)
                .map_or(0.0, |v| f64::from(*v))
        };
        let scores = self
            .on_fusion
            .scorers
            .as_ref()
            .map(|s| [s[0].score(), s[1].score()]);
        let other = match (other, self.on_fusion.scorers.as_ref()) {
            (Some((input, records)), Some(s)) => Some(OtherTracks {
                input,
                records,
                score: s[2].score(),
            }),
            _ => None,
        };
        let [sc, sr] = scores.map_or([None, None], |[a, b]| [Some(a), Some(b)]);
        Some(TrackResults {
            period_s: f.period_s(),
            outputs: self.on_fusion.instants,
            corrected: TrackRun {
                score: sc,
                stats: corrected,
            },
            raw: raw.map(|stats| TrackRun { score: sr, stats }),
            update_cost_us: Some(Quantiles {
                p50: q(0.5),
                p99: q(0.99),
            }),
            other,
            ..Default::default()
        })
    }

    /// Tables 1–4 and the verdict.
    fn tables(&self, r: &Results) -> String {
        use std::fmt::Write as _;
        let mut text = String::new();
        if let Some(b) = &r.radar_bias {
            text += &tables::bias_table(
                match self.options.method {
                    Combine::Information => {
                        "1. Radar biases (bias-augmented filter per straight section, radars only; information-form fusion)"
                    }
                    Combine::Thesis => {
                        "1. Radar biases (bias-augmented filter per straight section, radars only; the thesis' weighted mean)"
                    }
                    Combine::Joint => {
                        "1. Radar biases (joint estimate of every radar term and every UL, radar plots and ADS-B)"
                    }
                },
                b,
            );
        }
        let _ = writeln!(text, "   {TIME_CONVENTION}");
        let _ = writeln!(text);
        let _ = writeln!(
            text,
            "2. ADS-B uncompensated latency per aircraft (UL > 0: reported position behind the aircraft; relative to the radars' mean clock)"
        );
        text += &tables::latency_table(&r.latency);
        if let Some(e) = &r.latency_error {
            text += &tables::latency_error_lines(e);
        }
        let _ = writeln!(text);
        let refs = r.references.as_ref();
        if self.on_chain.scorer.is_some() {
            text += &tables::reference_table(&refs.map(|x| x.errors.clone()).unwrap_or_default());
        } else {
            let _ = writeln!(
                text,
                "3. Reference trajectories: {} built (track pieces × NACp and latency models × filter and smoother); no truth to compare with.",
                refs.map_or(0, References::trajectories)
            );
        }
        if let Some(t) = &r.tracks {
            let scores = t
                .corrected
                .score
                .clone()
                .zip(t.raw.as_ref().and_then(|x| x.score.clone()))
                .map(|(a, b)| [a, b]);
            let cost = t.update_cost_us.unwrap_or_default();
            let _ = writeln!(text);
            text += &tables::tracks_table(
                scores.as_ref(),
                &t.corrected.stats,
                t.raw.as_ref().map(|x| &x.stats),
                t.period_s,
                cost.p50 as f32,
                cost.p99 as f32,
            );
            if let Some(o) = &t.other {
                text += &tables::other_table(&o.input, o.records, &o.score, t.period_s);
            }
        }
        if let Some(v) = &r.verdict {
            let _ = writeln!(text, "\n{v}");
        }
        text
    }
}
