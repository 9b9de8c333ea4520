//! `radar_bias_estimator`: track events in; TrajectoryBias (one per straight section) and
//! SensorBias out. SensorBias is latched and published after every event, with its version
//! (the event's number) and whether a section changed it, so that a node that takes the
//! same events can use, for each, exactly the biases that held after it.
//!
//! The node is the streaming core's bias stage ([`survfuse_core::stream::BiasStage`]): one
//! bias-augmented filter per section with the noise the section came with, and an
//! information accumulator, O(1) per section whatever the length of the recording.

use super::runner::{Ending, Node, Pub, Setup};
use crate::convert::{self, from_event};
use crate::msg::{Segment, SensorBias, TrajectoryBias};
use crate::topics;
use survfuse_core::estimate::bias::{BiasParams, Combine};
use survfuse_core::stream::BiasStage;

crate::node_params! {
    /// Parameters of `radar_bias_estimator`.
    pub struct RadarBiasParams {
        /// How sections become biases: `information` (the filter per section, fused by their
        /// full covariances), `thesis` (the filter, the thesis' per-term weighted mean, 3.46)
        /// or `joint` (one estimate of every radar term and every UL; run
        /// adsb_latency_corrector with `method:=joint` beside it).
        combine: Combine = Combine::Information,
        /// Take ADS-B as a reference in the filter (two bias terms per ADS-B sensor), which
        /// makes the absolute radar biases observable.
        use_adsb: bool = false,
    }
}

/// The node.
pub struct RadarBias {
    stage: BiasStage,
    method: &'static str,
    traj_out: Pub<TrajectoryBias>,
    bias_out: Pub<SensorBias>,
    date_days: i64,
    malformed: u64,
    end_s: f64,
    last: Option<u64>,
    name: String,
}

impl RadarBias {
    fn message(&self, changed: bool, is_final: bool) -> SensorBias {
        convert::sensor_bias(
            self.stage.bias_set(),
            self.stage.noise(),
            self.method,
            self.stage.trajectories(),
            (self.stage.version().unwrap_or(0), changed),
            is_final,
            self.date_days,
            self.end_s,
        )
    }
}

impl Node for RadarBias {
    type Params = RadarBiasParams;
    type Input = Segment;
    const EXEC: &'static str = "radar_bias_estimator";
    const ABOUT: &'static str =
        "estimates each radar's six biases section by section (bias-augmented Kalman filter)";

    fn upstream(_: &RadarBiasParams) -> Vec<String> {
        vec!["track_association".into()]
    }

    async fn create(p: RadarBiasParams, s: &mut Setup<Segment>) -> anyhow::Result<Self> {
        let (combine, method) = (p.combine, p.combine.name());
        let params = BiasParams {
            use_adsb: p.use_adsb,
            ..Default::default()
        };
        s.subscribe_seq::<Segment>(topics::SEGMENTS, |m| m, |m| m.sequence)?;
        Ok(RadarBias {
            stage: BiasStage::new(params, combine),
            method,
            traj_out: s.publisher(topics::TRAJECTORY_BIAS)?,
            bias_out: s.publisher(topics::SENSOR_BIAS)?,
            date_days: s.common.date_days,
            malformed: 0,
            end_s: 0.0,
            last: None,
            name: s.name.clone(),
        })
    }

    async fn on_input(&mut self, m: Segment) -> anyhow::Result<()> {
        let ev = match from_event(&m) {
            Ok(ev) => ev,
            Err(e) => {
                self.malformed += 1;
                tracing::warn!("{}: skipped an event: {e}", self.name);
                return Ok(());
            }
        };
        if self.last.is_some_and(|l| ev.seq() <= l) {
            tracing::warn!(
                "{}: event {} after {:?}: out of order, skipped",
                self.name,
                ev.seq(),
                self.last
            );
            self.malformed += 1;
            return Ok(());
        }
        self.last = Some(ev.seq());
        self.end_s = self.end_s.max(m.end_s);
        let tb = self.stage.on_event(&ev);
        let changed = self.stage.changed();
        if let Some(tb) = tb {
            self.traj_out
                .send(convert::trajectory_bias(&tb, self.date_days))
                .await?;
        }
        self.bias_out.send(self.message(changed, false)).await
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        self.bias_out.send(self.message(false, true)).await?;
        Ok(Ending {
            summary: format!(
                "{} straight sections, {} {}, biases of {} radars ({})",
                self.stage.sections(),
                self.stage.trajectories(),
                if self.stage.method() == Combine::Joint {
                    "of them in the joint estimate"
                } else {
                    "trajectory estimates"
                },
                self.stage.biases().len(),
                self.method
            ),
            lost_data: self.malformed > 0,
            dropped: self.malformed,
            errors: 0,
        })
    }

    fn progress(&self) -> (f64, f64) {
        (-1.0, self.end_s)
    }
}
