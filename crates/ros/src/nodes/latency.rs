//! `adsb_latency_corrector`: track events and SensorBias in; each aircraft's UL
//! (LatencyEstimate, after each of its sections and finally at the end) and the reference
//! trajectories of each track piece (ReferenceTrajectory, both models, filter and smoother)
//! out. And, per report as it arrives, the corrected streams a tracker or a drone stack
//! downstream can use: `/surveillance/radar/plots_corrected` (each plot with its radar's
//! current biases removed) and `/surveillance/adsb/reports_corrected` (each ADS-B position
//! moved forward by v·UL of its aircraft).
//!
//! The node is the streaming core's ADS-B stage ([`survfuse_core::stream::AdsbStage`]). Each event is
//! taken with the biases of its own version (SensorBias carries the number of the last event
//! it includes), so the results are those of `survfuse eval` on the same feed. A restarted
//! node picks the latched biases up and goes on with the events that come after it.

use std::collections::{BTreeMap, VecDeque};
use std::path::PathBuf;
use std::time::Instant;

use super::params::{Positive, Seconds};
use super::runner::{Ending, Node, Pub, Setup};
use crate::convert::{
    self, ReportMessage, from_adsb_report, from_event, from_radar_plot, from_sensor_bias,
};
use crate::msg::{
    AdsbReport, AdsbReportArray, CorrectedAdsbReport, CorrectedPlot, LatencyEstimate, RadarPlot,
    RadarPlotArray, ReferenceTrajectory, Segment, SensorBias,
};
use crate::topics;
use survfuse_asterix::item::DataSourceId;
use survfuse_core::estimate::bias::BiasSet;
use survfuse_core::estimate::bias::Combine;
use survfuse_core::estimate::noise::RadarNoise;
use survfuse_core::estimate::reference::ReferenceParams;
use survfuse_core::geo::SystemPlane;
use survfuse_core::results::{References, Results, TIME_CONVENTION};
use survfuse_core::stream::correct::Corrections;
use survfuse_core::stream::stages::AdsbParams;
use survfuse_core::stream::{AdsbOutput, AdsbStage, TrackEvent};

crate::node_params! {
    /// Parameters of `adsb_latency_corrector`.
    pub struct CorrectorParams {
        /// Acceleration σ of the reference trajectories' CV model, m/s².
        reference_sigma_accel_mps2: Positive =
            Positive(ReferenceParams::default().sigma_accel_mps2),
        /// Hold an aircraft's track pieces back until its UL is known to this σ (or its
        /// track has ended), s …
        settle_sigma_s: Seconds = Seconds(AdsbParams::default().settle_sigma_s),
        /// … and the radar biases' part of that σ is below this, s …
        settle_bias_sigma_s: Seconds = Seconds(AdsbParams::default().settle_bias_sigma_s),
        /// … but at most this long after a piece's start, s.
        max_hold_s: Seconds = Seconds(AdsbParams::default().max_hold_s),
        /// Publish the corrected plots and ADS-B reports.
        corrected: bool = true,
        /// Move the ADS-B reports of an aircraft without a UL of its own by the fleet's (the
        /// mean UL of the aircraft with one, once five have one; `model` "fleet",
        /// `corrected` false); off: pass them through with the NACp model's covariance
        /// (unless they have a provisional UL).
        fleet_prior: bool = true,
        /// Move them by their provisional UL instead once they have one: learned from each
        /// bias-corrected radar plot against the aircraft's ADS-B track, with the fleet's
        /// UL as its prior (`model` "provisional"); kept after the aircraft's own UL is
        /// known when it is the more precise.
        provisional_ul: bool = true,
        /// Correct the plots of a radar without a SensorBias yet by its early biases: its
        /// plots' cross-track residuals against the aircraft's ADS-B tracks (`corrected` true,
        /// `bias_version` 0, the estimate's uncertainty in the covariance); off: pass them
        /// through until its first SensorBias.
        early_biases: bool = true,
        /// Write the final biases, UL and a digest of the reference trajectories there, as
        /// JSON (what `survfuse demo` compares with `survfuse eval`).
        results_json: Option<PathBuf> = None,
        /// An event whose biases have not come after this long is taken with the latest
        /// ones (counted), s.
        bias_wait_s: Seconds = Seconds(10.0),
        /// Where the UL comes from: `filter` (the thesis' filter per piece, radar plots
        /// corrected) or `joint` (the joint estimate; radar_bias_estimator must run with
        /// `combine:=joint`, and a SensorBias of another method is warned about).
        method: String = "filter".to_string(),
    }
}

/// What the node receives.
pub enum Input {
    /// A track event.
    Event(Segment),
    /// A version of the sensor biases.
    Bias(SensorBias),
    /// A radar plot (for the corrected stream).
    Plot(RadarPlot),
    /// An ADS-B report (for the corrected stream).
    Adsb(AdsbReport),
    /// The plots of one datagram (for the corrected stream).
    PlotArray(RadarPlotArray),
    /// The ADS-B reports of one datagram (for the corrected stream).
    AdsbArray(AdsbReportArray),
}

type Biases = (BiasSet, BTreeMap<DataSourceId, RadarNoise>);

/// The node.
pub struct Corrector {
    p: CorrectorParams,
    /// Whether the UL is the joint estimate's.
    joint: bool,
    stage: AdsbStage,
    pending: VecDeque<(TrackEvent, Instant)>,
    versions: BTreeMap<u64, Biases>,
    latest: Option<(u64, Biases, SensorBias)>,
    final_seen: bool,
    corrections: Corrections,
    /// The reports corrected lately, to leave out the copies a second ingest gives.
    seen: super::association::SeenReports,
    copies: u64,
    plane: Option<SystemPlane>,
    date_days: i64,
    lat_out: Pub<LatencyEstimate>,
    ref_out: Pub<ReferenceTrajectory>,
    plots_out: Option<Pub<CorrectedPlot>>,
    adsb_out: Option<Pub<CorrectedAdsbReport>>,
    digest: References,
    finals: Vec<LatencyEstimate>,
    inexact: u64,
    malformed: u64,
    first_version: Option<u64>,
    first_event: Option<u64>,
    end_s: f64,
    name: String,
}

impl Corrector {
    fn biases_for(&mut self, seq: u64, waited: bool) -> Option<Biases> {
        if let Some(b) = self.versions.get(&seq) {
            return Some(b.clone());
        }
        // a later version only if the exact one cannot come any more
        if let Some((_, b)) = self.versions.range(seq..).next() {
            self.inexact += 1;
            return Some(b.clone());
        }
        if waited || self.final_seen {
            self.inexact += 1;
            return Some(
                self.latest
                    .as_ref()
                    .map(|l| l.1.clone())
                    .unwrap_or_default(),
            );
        }
        None
    }

    async fn process(&mut self, force: bool) -> anyhow::Result<()> {
        let wait = self.p.bias_wait_s.duration();
        while let Some((ev, since)) = self.pending.front() {
            let seq = ev.seq();
            let waited = force || since.elapsed() >= wait;
            let Some((biases, _)) = self.biases_for(seq, waited) else {
                break;
            };
            let Some((ev, _)) = self.pending.pop_front() else {
                break;
            };
            if self.first_event.is_none() {
                self.first_event = Some(seq);
                tracing::info!(
                    "{}: first event {seq}, taken with the biases of its version; biases known since version {}",
                    self.name,
                    self.first_version.map_or("none".into(), |v| v.to_string())
                );
            }
            let mut outs = Vec::new();
            self.stage.on_event(&ev, &biases, &mut |o| outs.push(o));
            self.emit(outs).await?;
            // versions before this one are of no more use
            self.versions = self.versions.split_off(&seq);
        }
        Ok(())
    }

    async fn emit(&mut self, outs: Vec<AdsbOutput>) -> anyhow::Result<()> {
        let Some(plane) = self.plane else {
            return Ok(());
        };
        for o in outs {
            match o {
                AdsbOutput::Latency {
                    estimate,
                    final_estimate,
                } => {
                    self.corrections.set_latency(
                        estimate.key,
                        estimate.latency_s,
                        estimate.sigma_s,
                    );
                    let end = estimate.pieces.last().map_or(self.end_s, |p| p.t_end_s);
                    let m = convert::latency(&estimate, final_estimate, self.date_days, end);
                    if final_estimate {
                        self.finals.push(m.clone());
                    }
                    self.lat_out.send(m).await?;
                }
                AdsbOutput::Reference(r) => {
                    self.digest.add(&r);
                    self.ref_out
                        .send(convert::reference(&r, self.date_days, &plane))
                        .await?;
                }
            }
        }
        Ok(())
    }

    fn learn_plane(&mut self, frame: &str) -> bool {
        match (SystemPlane::from_frame_id(frame), &self.plane) {
            (Some(p), None) => {
                self.plane = Some(p);
                self.corrections.set_plane(p);
                true
            }
            (Some(p), Some(q)) => p.same_as(q),
            (None, Some(_)) => true,
            (None, None) => false,
        }
    }

    async fn correct_plot(&mut self, m: RadarPlot) -> anyhow::Result<()> {
        if !self.first_copy(&from_radar_plot(&m)) {
            return Ok(());
        }
        let out = self.plots_out.as_ref();
        correct(&mut self.corrections, out, self.plane, self.date_days, &m).await
    }

    async fn correct_adsb(&mut self, m: AdsbReport) -> anyhow::Result<()> {
        if !self.first_copy(&from_adsb_report(&m)) {
            return Ok(());
        }
        let out = self.adsb_out.as_ref();
        correct(&mut self.corrections, out, self.plane, self.date_days, &m).await
    }

    /// Whether the report is not a copy of one corrected already (another ingest of a hot
    /// standby pair gave it: see [`super::association::Standby`]).
    fn first_copy(&mut self, r: &survfuse_core::report::Report) -> bool {
        let first = self.seen.first(r);
        self.copies += u64::from(!first);
        first
    }
}

/// Corrects a report message with the estimates as they stand and publishes it on `out`, the
/// corrected topic of its kind (when the node publishes them and knows the plane).
async fn correct<M: ReportMessage>(
    corrections: &mut Corrections,
    out: Option<&Pub<M::Corrected>>,
    plane: Option<SystemPlane>,
    date_days: i64,
    m: &M,
) -> anyhow::Result<()> {
    let (Some(out), Some(plane)) = (out, plane) else {
        return Ok(());
    };
    let c = corrections.correct(&M::REPORT(m));
    out.send(M::CORRECTED(m, &c, date_days, &plane, out.count()))
        .await
}

impl Node for Corrector {
    type Params = CorrectorParams;
    type Input = Input;
    const EXEC: &'static str = "adsb_latency_corrector";
    const ABOUT: &'static str = "estimates each aircraft's ADS-B latency, builds reference trajectories, and publishes bias- and latency-corrected reports";

    fn upstream(_: &CorrectorParams) -> Vec<String> {
        vec![
            "track_association".into(),
            "radar_bias_estimator".into(),
            "asterix_ingest".into(),
        ]
    }

    async fn create(p: CorrectorParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        let ap = AdsbParams {
            reference: ReferenceParams {
                sigma_accel_mps2: p.reference_sigma_accel_mps2.0,
                ..Default::default()
            },
            settle_sigma_s: p.settle_sigma_s.0,
            settle_bias_sigma_s: p.settle_bias_sigma_s.0,
            max_hold_s: p.max_hold_s.0,
            joint: match p.method.as_str() {
                "filter" => None,
                "joint" => Some(survfuse_core::estimate::joint::JointParams::default()),
                other => {
                    return Err(super::params::ParamError::Value {
                        name: "method".into(),
                        reason: format!("'{other}' (filter or joint)"),
                    }
                    .into());
                }
            },
            ..Default::default()
        };
        s.subscribe_seq::<Segment>(topics::SEGMENTS, Input::Event, |m| m.sequence)?;
        s.subscribe_seq::<SensorBias>(topics::SENSOR_BIAS, Input::Bias, |m| m.version)?;
        let (plots_out, adsb_out) = if p.corrected {
            s.subscribe_seq::<RadarPlot>(topics::PLOTS, Input::Plot, |m| m.topic_sequence)?;
            s.subscribe_seq::<AdsbReport>(topics::ADSB, Input::Adsb, |m| m.topic_sequence)?;
            // ingest publishes one or the other (its publish_arrays)
            s.subscribe_seq::<RadarPlotArray>(topics::PLOT_ARRAYS, Input::PlotArray, |m| {
                m.sequence
            })?;
            s.subscribe_seq::<AdsbReportArray>(topics::ADSB_ARRAYS, Input::AdsbArray, |m| {
                m.sequence
            })?;
            (
                Some(s.publisher(topics::PLOTS_CORRECTED)?),
                Some(s.publisher(topics::ADSB_CORRECTED)?),
            )
        } else {
            (None, None)
        };
        Ok(Corrector {
            joint: ap.joint.is_some(),
            stage: AdsbStage::new(ap),
            pending: VecDeque::new(),
            versions: BTreeMap::new(),
            latest: None,
            final_seen: false,
            corrections: {
                let mut c = Corrections::new(s.common.plane);
                c.set_fleet_prior(p.fleet_prior);
                c.set_provisional(p.provisional_ul);
                c.set_early_biases(p.early_biases);
                c
            },
            seen: super::association::SeenReports::new(super::association::STANDBY_WINDOW_S),
            copies: 0,
            plane: s.common.plane,
            date_days: s.common.date_days,
            lat_out: s.publisher(topics::LATENCY)?,
            ref_out: s.publisher(topics::REFERENCE)?,
            plots_out,
            adsb_out,
            digest: References::default(),
            finals: Vec::new(),
            inexact: 0,
            malformed: 0,
            first_version: None,
            first_event: None,
            end_s: 0.0,
            name: s.name.clone(),
            p,
        })
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        match i {
            Input::Event(m) => {
                if !self.learn_plane(&m.header.frame_id) {
                    self.malformed += 1;
                    return Ok(());
                }
                match from_event(&m) {
                    Ok(ev) => {
                        self.end_s = self.end_s.max(m.end_s);
                        self.pending.push_back((ev, Instant::now()));
                    }
                    Err(e) => {
                        self.malformed += 1;
                        tracing::warn!("{}: skipped an event: {e}", self.name);
                    }
                }
                self.process(false).await
            }
            Input::Bias(m) => {
                let b = from_sensor_bias(&m);
                self.first_version.get_or_insert(m.version);
                if m.r#final {
                    self.final_seen = true;
                }
                if self.latest.as_ref().is_none_or(|(v, _, _)| m.version >= *v) {
                    if self.latest.is_none() {
                        if (m.method.parse() == Ok(Combine::Joint)) != self.joint {
                            tracing::warn!(
                                "{}: the sensor biases come from method '{}' but this node's UL from '{}': the UL will not be the joint estimate's",
                                self.name,
                                m.method,
                                if self.joint { "joint" } else { "filter" }
                            );
                        }
                        tracing::info!(
                            "{}: first sensor biases: {} radars, version {}",
                            self.name,
                            b.0.biases.len(),
                            m.version
                        );
                    }
                    self.corrections
                        .set_biases(m.version, b.0.clone(), b.1.clone());
                    self.latest = Some((m.version, b.clone(), m.clone()));
                }
                self.versions.insert(m.version, b);
                self.process(false).await
            }
            Input::Plot(m) => {
                if self.learn_plane(&m.header.frame_id) {
                    self.correct_plot(m).await?;
                }
                Ok(())
            }
            Input::Adsb(m) => {
                if self.learn_plane(&m.header.frame_id) {
                    self.correct_adsb(m).await?;
                }
                Ok(())
            }
            Input::PlotArray(b) => {
                for m in b.plots {
                    if self.learn_plane(&m.header.frame_id) {
                        self.correct_plot(m).await?;
                    }
                }
                Ok(())
            }
            Input::AdsbArray(b) => {
                for m in b.reports {
                    if self.learn_plane(&m.header.frame_id) {
                        self.correct_adsb(m).await?;
                    }
                }
                Ok(())
            }
        }
    }

    async fn on_tick(&mut self) -> anyhow::Result<()> {
        if !self.pending.is_empty() {
            self.process(false).await?;
        }
        Ok(())
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        self.process(true).await?;
        let biases = self.latest.as_ref().map(|l| l.1.0.clone());
        let mut outs = Vec::new();
        if let Some(b) = &biases {
            self.stage.finish(b, &mut |o| outs.push(o));
        } else {
            tracing::error!("{}: no sensor biases received; no final UL", self.name);
        }
        self.emit(outs).await?;
        if let Some(path) = &self.p.results_json {
            let doc = Results {
                convention: TIME_CONVENTION.into(),
                radar_bias: match self.latest.as_ref() {
                    Some(l) => Some(convert::radar_biases(&l.2)?),
                    None => None,
                },
                latency: self
                    .finals
                    .iter()
                    .map(convert::aircraft_latency)
                    .collect::<Result<_, _>>()?,
                references: Some(self.digest.clone()),
                ..Default::default()
            };
            std::fs::write(path, serde_json::to_string(&doc)? + "\n")
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        let lost = self.malformed + u64::from(biases.is_none());
        Ok(Ending {
            summary: format!(
                "{} aircraft with a UL, {} reference pieces ({} waited for their UL), {} corrected plots, {} corrected ADS-B reports; {} events taken with other biases than their own{}",
                self.finals.len(),
                self.stage.pieces,
                self.stage.held_pieces,
                self.plots_out.as_ref().map_or(0, Pub::count),
                self.adsb_out.as_ref().map_or(0, Pub::count),
                self.inexact,
                if self.copies > 0 {
                    format!(
                        "; {} copies of a report another ingest had given left out",
                        self.copies
                    )
                } else {
                    String::new()
                }
            ),
            lost_data: lost > 0,
            dropped: self.malformed,
            errors: 0,
        })
    }

    fn progress(&self) -> (f64, f64) {
        (-1.0, self.end_s)
    }
}
