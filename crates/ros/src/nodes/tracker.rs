//! `fusion_tracker`: the corrected streams in (`/surveillance/radar/plots_corrected`,
//! `/surveillance/adsb/reports_corrected`), the fused air picture out — one system track per
//! aircraft on `/surveillance/tracks` (SystemTrack) at a fixed period of data time (and, if
//! asked, on every update), and as ASTERIX CAT062 1.20 to a file and/or over UDP.
//!
//! The node is the core's [`survfuse_core::track::fusion::Fusion`] fed with reports that come
//! corrected already: the same tracker `survfuse eval` scores against truth.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::PathBuf;

use super::association::SeqMerge;
use super::params::{Positive, Seconds};
use super::runner::{Ending, Node, Pub, Setup};
use crate::convert;
use crate::msg::{CorrectedAdsbReport, CorrectedPlot, SystemTrack, Time};
use crate::topics;
use survfuse_asterix::item::{Callsign, DataSourceId};
use survfuse_core::geo::{PlanePoint, SystemPlane};
use survfuse_core::track::cat062::Cat062Writer;
use survfuse_core::track::fusion::{Fusion, FusionOutput, Variant};
use survfuse_core::track::imm::ImmParams;
use survfuse_core::track::{Measurement, Outcome, TrackState, TrackerParams, Turn};

crate::node_params! {
    /// Parameters of `fusion_tracker`.
    pub struct TrackerNodeParams {
        /// Output period of data time, s (at least 1 ms): every confirmed track is put out at
        /// each multiple.
        period_s: Seconds = Seconds(1.0),
        /// Publish a track on `/surveillance/tracks` on every update too.
        on_every_update: bool = false,
        /// Write the tracks as ASTERIX CAT062 1.20 to this file.
        cat062_file: Option<PathBuf> = None,
        /// Send the CAT062 data blocks over UDP to this host (a multicast group works too) …
        cat062_host: String = "127.0.0.1".to_string(),
        /// … and port (0: no UDP output).
        cat062_port: u16 = 0,
        /// Address of the interface to send multicast from (default: the host's choice).
        cat062_interface: Option<String> = None,
        /// SAC of the CAT062 records (I010).
        cat062_sac: u8 = 0,
        /// SIC of the CAT062 records (I010).
        cat062_sic: u8 = 100,
        /// Write the tracker's counters and latency figures there, as JSON.
        results_json: Option<PathBuf> = None,
        /// The IMM's constant-velocity model: acceleration σ, m/s² …
        cv_sigma_accel_mps2: Positive = Positive(ImmParams::default().cv_sigma_accel_mps2),
        /// … and its mean time before a turn, s.
        cv_sojourn_s: Positive = Positive(ImmParams::default().cv_sojourn_s),
        /// The coordinated-turn model: acceleration σ, m/s² …
        ct_sigma_accel_mps2: Positive = Positive(ImmParams::default().ct_sigma_accel_mps2),
        /// … turn-rate random walk, °/s per √s …
        ct_sigma_turn_rate_deg_s: Positive =
            Positive(ImmParams::default().ct_sigma_turn_rate.to_degrees()),
        /// … and its mean time in a turn, s.
        ct_sojourn_s: Positive = Positive(ImmParams::default().ct_sojourn_s),
        /// An established track (two updates) without an update for this long is deleted, s.
        coast_s: Seconds = Seconds(TrackerParams::default().coast_s),
        /// A track is confirmed (published) once its velocity is known to this σ, m/s.
        confirm_sigma_speed_mps: Positive = Positive(TrackerParams::default().confirm_sigma_speed_mps),
        /// Use the aircraft's own velocity and turn rate that Mode S EHS radars read (BDS 5,0) …
        ehs: bool = true,
        /// … taking the register's values as this old on average, s …
        ehs_age_s: Seconds = Seconds(TrackerParams::default().ehs_age_s),
        /// … with this spread of the age, s …
        ehs_sigma_age_s: Seconds = Seconds(TrackerParams::default().ehs_sigma_age_s),
        /// … and these σ: ground speed, m/s …
        ehs_sigma_speed_mps: Positive = Positive(TrackerParams::default().ehs_sigma_speed_mps),
        /// … track angle, degrees …
        ehs_sigma_track_deg: Positive = Positive(TrackerParams::default().ehs_sigma_track_deg),
        /// … and turn rate, degrees/s.
        ehs_sigma_turn_rate_deg_s: Positive =
            Positive(TrackerParams::default().ehs_sigma_turn_rate_deg_s),
    }
}

impl TrackerNodeParams {
    /// The tracker's parameters: the defaults with the motion models and coasting given.
    pub fn tracker(&self) -> TrackerParams {
        let d = TrackerParams::default();
        TrackerParams {
            imm: ImmParams {
                cv_sigma_accel_mps2: self.cv_sigma_accel_mps2.0,
                cv_sojourn_s: self.cv_sojourn_s.0,
                ct_sigma_accel_mps2: self.ct_sigma_accel_mps2.0,
                ct_sigma_turn_rate: self.ct_sigma_turn_rate_deg_s.0.to_radians(),
                ct_sojourn_s: self.ct_sojourn_s.0,
                ..d.imm
            },
            coast_s: self.coast_s.0,
            confirm_sigma_speed_mps: self.confirm_sigma_speed_mps.0,
            ehs: self.ehs,
            ehs_age_s: self.ehs_age_s.0,
            ehs_sigma_age_s: self.ehs_sigma_age_s.0,
            ehs_sigma_speed_mps: self.ehs_sigma_speed_mps.0,
            ehs_sigma_track_deg: self.ehs_sigma_track_deg.0,
            ehs_sigma_turn_rate_deg_s: self.ehs_sigma_turn_rate_deg_s.0,
            ..d
        }
    }
}

/// What the node receives.
pub enum Input {
    /// A corrected radar plot.
    Plot(CorrectedPlot),
    /// A corrected ADS-B report.
    Adsb(CorrectedAdsbReport),
}

/// The node.
pub struct FusionTracker {
    p: TrackerNodeParams,
    /// The tracker's parameters, from `p` once.
    tracker: TrackerParams,
    fusion: Option<Fusion>,
    plane: Option<SystemPlane>,
    date_days: i64,
    out: Pub<SystemTrack>,
    writer: Option<Cat062Writer>,
    file: Option<std::io::BufWriter<std::fs::File>>,
    udp: Option<(std::net::UdpSocket, std::net::SocketAddr)>,
    received: HashMap<u16, Time>,
    merge: SeqMerge<Input>,
    latency_s: Vec<f32>,
    published: u64,
    datagrams: u64,
    malformed: u64,
    end_s: f64,
    name: String,
}

/// What a corrected message `$m` (`CorrectedPlot` or `CorrectedAdsbReport`: the same field
/// names) gives the tracker, but the EHS velocity: `address` and `radar` are its stream's.
macro_rules! measurement {
    ($m:expr, address: $address:expr, radar: $radar:expr) => {{
        let m = $m;
        let c = m.covariance_m2;
        Measurement {
            t_s: m.time_s,
            sensor: DataSourceId {
                sac: m.sac,
                sic: m.sic,
            },
            address: $address,
            mode_3a: m.has_mode_3a.then_some(m.mode_3a),
            callsign: callsign(&m.callsign),
            position: [m.x_m, m.y_m],
            covariance_m2: [[c[0], c[1]], [c[2], c[3]]],
            height_m: m.height_m,
            radar: $radar,
            velocity: None,
        }
    }};
}

fn callsign(s: &str) -> Option<Callsign> {
    let t = s.trim();
    if t.is_empty() {
        None
    } else {
        Callsign::from_text(t)
    }
}

impl FusionTracker {
    fn learn_plane(&mut self, frame: &str) -> bool {
        match (SystemPlane::from_frame_id(frame), self.plane) {
            (Some(p), None) => {
                self.plane = Some(p);
                true
            }
            (Some(p), Some(q)) => p.same_as(&q),
            (None, Some(_)) => true,
            (None, None) => false,
        }
    }

    fn message(&self, t: &TrackState, plane: &SystemPlane) -> SystemTrack {
        let h = t.height_m.unwrap_or(0.0);
        let g = plane.unproject(
            &PlanePoint {
                x_m: t.position_m[0],
                y_m: t.position_m[1],
            },
            h,
        );
        SystemTrack {
            header: convert::header_in(self.date_days, t.t_s, plane),
            track_number: t.number,
            time_s: t.t_s,
            x_m: t.position_m[0],
            y_m: t.position_m[1],
            latitude_deg: g.lat_deg(),
            longitude_deg: g.lon_deg(),
            vx_mps: t.velocity_mps[0],
            vy_mps: t.velocity_mps[1],
            covariance: t.covariance,
            turn_rate_rad_s: t.turn_rate_rad_s,
            turn_probability: t.turn_probability,
            turn: match t.turn {
                Turn::Straight => "straight",
                Turn::Right => "right",
                Turn::Left => "left",
            }
            .into(),
            target_address: t.address.unwrap_or(0),
            has_target_address: t.address.is_some(),
            mode_3a: t.mode_3a.unwrap_or(0),
            has_mode_3a: t.mode_3a.is_some(),
            callsign: t.callsign.map(|c| c.trimmed()).unwrap_or_default(),
            height_m: h,
            flight_level: h / survfuse_asterix::item::FL_M,
            has_height: t.height_m.is_some(),
            vertical_rate_mps: t.vertical_rate_mps,
            sensors: t.sensors.iter().map(|s| s.0.to_string()).collect(),
            sensor_ages_s: t.sensors.iter().map(|s| s.1).collect(),
            sensor_is_radar: t.sensors.iter().map(|s| s.2).collect(),
            updates: t.updates,
            last_update_s: t.last_update_s,
            created_s: t.created_s,
            received: self.received.get(&t.number).copied().unwrap_or_default(),
            published: Time::now(),
        }
    }

    fn write_cat062(
        &mut self,
        recs: &[survfuse_asterix::cat062::Cat062Record],
    ) -> anyhow::Result<()> {
        if recs.is_empty() {
            return Ok(());
        }
        for b in Cat062Writer::blocks(recs, 1400)? {
            if let Some(f) = self.file.as_mut() {
                f.write_all(&b)?;
            }
            if let Some((s, to)) = &self.udp {
                // a lost datagram is the network's business, not a reason to stop
                if let Err(e) = s.send_to(&b, to) {
                    tracing::warn!("{}: CAT062 to {to}: {e}", self.name);
                } else {
                    self.datagrams += 1;
                }
            }
        }
        Ok(())
    }

    async fn take(
        &mut self,
        m: Measurement,
        corrected: bool,
        received: Time,
    ) -> anyhow::Result<()> {
        let Some(plane) = self.plane else {
            return Ok(());
        };
        self.end_s = self.end_s.max(m.t_s);
        let period = self.p.period_s.0;
        let fusion = self.fusion.get_or_insert_with(|| {
            Fusion::new(
                plane,
                self.tracker,
                if period > 0.0 { period } else { 1.0 },
                false,
            )
        });
        let mut snapshots: Vec<(f64, Vec<TrackState>)> = Vec::new();
        let mut deleted: Vec<(f64, Vec<u16>)> = Vec::new();
        let outcome = fusion.push_measurement(&m, corrected, &mut |o| match o {
            FusionOutput::Tracks(Variant::Corrected, t, s) if period > 0.0 => {
                snapshots.push((t, s.to_vec()))
            }
            FusionOutput::Deleted(Variant::Corrected, t, n) => deleted.push((t, n.to_vec())),
            _ => {}
        });
        let updated = match outcome {
            Outcome::Updated(n) | Outcome::Reprocessed(n) | Outcome::Started(n) => {
                self.received.insert(n, received);
                Some(n)
            }
            Outcome::Outlier(_) | Outcome::TooLate | Outcome::Invalid => None,
        };
        self.emit(snapshots, deleted, &plane).await?;
        if self.p.on_every_update
            && let Some(n) = updated
            && let Some(s) = self.fusion.as_ref().and_then(|f| f.corrected.track(n))
            && s.confirmed
        {
            let msg = self.message(&s, &plane);
            self.out.send(msg).await?;
            self.published += 1;
        }
        let now = Time::now().unix_s();
        let r = received.unix_s();
        if r > 0.0 && self.latency_s.len() < 5_000_000 {
            self.latency_s.push((now - r) as f32);
        }
        Ok(())
    }

    async fn emit(
        &mut self,
        snapshots: Vec<(f64, Vec<TrackState>)>,
        deleted: Vec<(f64, Vec<u16>)>,
        plane: &SystemPlane,
    ) -> anyhow::Result<()> {
        for (t, numbers) in deleted {
            let recs = match self.writer.as_mut() {
                Some(w) => w.ended(&numbers, t),
                None => Vec::new(),
            };
            self.write_cat062(&recs)?;
            for n in numbers {
                self.received.remove(&n);
            }
        }
        for (_, tracks) in snapshots {
            let recs: Vec<_> = match self.writer.as_mut() {
                Some(w) => tracks
                    .iter()
                    .filter_map(|s| w.record(s, false).ok())
                    .collect(),
                None => Vec::new(),
            };
            self.write_cat062(&recs)?;
            for s in &tracks {
                let msg = self.message(s, plane);
                self.out.send(msg).await?;
                self.published += 1;
            }
        }
        Ok(())
    }
}

impl Node for FusionTracker {
    type Params = TrackerNodeParams;
    type Input = Input;
    const EXEC: &'static str = "fusion_tracker";
    const ABOUT: &'static str = "tracks every aircraft from the corrected plots and ADS-B reports (IMM) and puts out system tracks, on a topic and as ASTERIX CAT062";

    fn upstream(_: &TrackerNodeParams) -> Vec<String> {
        vec!["adsb_latency_corrector".into()]
    }

    async fn create(p: TrackerNodeParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        s.subscribe_seq::<CorrectedPlot>(topics::PLOTS_CORRECTED, Input::Plot, |m| {
            m.topic_sequence
        })?;
        s.subscribe_seq::<CorrectedAdsbReport>(topics::ADSB_CORRECTED, Input::Adsb, |m| {
            m.topic_sequence
        })?;
        let file = match &p.cat062_file {
            Some(path) => Some(std::io::BufWriter::new(
                std::fs::File::create(path)
                    .map_err(|e| anyhow::anyhow!("cat062_file {}: {e}", path.display()))?,
            )),
            None => None,
        };
        let udp = if p.cat062_port > 0 {
            let ip: std::net::IpAddr = p.cat062_host.parse().map_err(|e| {
                anyhow::anyhow!("cat062_host '{}': {e} (an IP address)", p.cat062_host)
            })?;
            let to = std::net::SocketAddr::new(ip, p.cat062_port);
            let bind: std::net::IpAddr = match &p.cat062_interface {
                Some(i) => i
                    .parse()
                    .map_err(|e| anyhow::anyhow!("cat062_interface '{i}': {e} (an IP address)"))?,
                None if ip.is_loopback() => ip,
                None => std::net::Ipv4Addr::UNSPECIFIED.into(),
            };
            let sock = std::net::UdpSocket::bind((bind, 0))
                .map_err(|e| anyhow::anyhow!("CAT062 UDP socket on {bind}: {e}"))?;
            if let (std::net::IpAddr::V4(g), std::net::IpAddr::V4(i)) = (ip, bind)
                && g.is_multicast()
            {
                survfuse_asterix::source::set_multicast_if(&sock, i)
                    .map_err(|e| anyhow::anyhow!("cat062_interface {i}: {e}"))?;
            }
            tracing::info!("{}: CAT062 to udp://{to}", s.name);
            Some((sock, to))
        } else {
            None
        };
        let writer = match (s.common.plane, file.is_some() || udp.is_some()) {
            (Some(plane), true) => Some(Cat062Writer::new(
                plane,
                DataSourceId {
                    sac: p.cat062_sac,
                    sic: p.cat062_sic,
                },
                1,
            )),
            _ => None,
        };
        Ok(FusionTracker {
            tracker: p.tracker(),
            fusion: None,
            plane: s.common.plane,
            date_days: s.common.date_days,
            out: s.publisher(topics::TRACKS)?,
            writer,
            file,
            udp,
            received: HashMap::new(),
            merge: SeqMerge::default(),
            latency_s: Vec::new(),
            published: 0,
            datagrams: 0,
            malformed: 0,
            end_s: 0.0,
            name: s.name.clone(),
            p,
        })
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        let (k, seq, topic_seq) = match &i {
            Input::Plot(m) => (0, m.sequence, m.topic_sequence),
            Input::Adsb(m) => (1, m.sequence, m.topic_sequence),
        };
        self.merge.push(k, seq, topic_seq, i);
        self.drain(false).await
    }

    async fn on_tick(&mut self) -> anyhow::Result<()> {
        if !self.merge.is_empty() {
            self.drain(false).await?;
        }
        Ok(())
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        self.drain(true).await?;
        self.finish().await
    }

    fn progress(&self) -> (f64, f64) {
        (-1.0, self.end_s)
    }
}

impl FusionTracker {
    async fn drain(&mut self, force: bool) -> anyhow::Result<()> {
        let mut taken = Vec::new();
        self.merge.pop(force, &mut |i| taken.push(i));
        for i in taken {
            self.process(i).await?;
        }
        Ok(())
    }

    async fn process(&mut self, i: Input) -> anyhow::Result<()> {
        let (frame, mut m, corrected, received, ehs) = match i {
            Input::Plot(m) => (
                m.header.frame_id.clone(),
                measurement!(
                    &m,
                    address: m.has_target_address.then_some(m.target_address),
                    radar: true
                ),
                m.corrected,
                m.received,
                m.has_ground_vector.then_some((
                    m.ground_speed_mps,
                    m.track_angle_rad,
                    m.has_track_angle_rate.then_some(m.track_angle_rate_rad_s),
                )),
            ),
            Input::Adsb(m) => (
                m.header.frame_id.clone(),
                measurement!(&m, address: Some(m.target_address), radar: false),
                m.corrected,
                m.received,
                None,
            ),
        };
        if !self.learn_plane(&frame) {
            self.malformed += 1;
            return Ok(());
        }
        if let (Some((gs, trk, rate)), Some(plane)) = (ehs, self.plane) {
            let at = PlanePoint {
                x_m: m.position[0],
                y_m: m.position[1],
            };
            m.velocity = survfuse_core::track::ehs_velocity(
                &plane,
                &at,
                m.height_m,
                gs,
                trk,
                rate,
                &self.tracker,
            );
        }
        if let Some(plane) = self.plane
            && self.writer.is_none()
            && (self.file.is_some() || self.udp.is_some())
        {
            self.writer = Some(Cat062Writer::new(
                plane,
                DataSourceId {
                    sac: self.p.cat062_sac,
                    sic: self.p.cat062_sic,
                },
                1,
            ));
        }
        self.take(m, corrected, received).await
    }

    async fn finish(&mut self) -> anyhow::Result<Ending> {
        let mut snapshots: Vec<(f64, Vec<TrackState>)> = Vec::new();
        if let Some(f) = self.fusion.as_mut() {
            f.finish(&mut |o| {
                if let FusionOutput::Tracks(Variant::Corrected, t, s) = o {
                    snapshots.push((t, s.to_vec()));
                }
            });
        }
        if let Some(plane) = self.plane {
            self.emit(snapshots, Vec::new(), &plane).await?;
        }
        if let Some(f) = self.file.as_mut() {
            f.flush()?;
        }
        let stats = self
            .fusion
            .as_ref()
            .map(|f| f.stats().0)
            .unwrap_or_default();
        self.latency_s.sort_by(f32::total_cmp);
        let q = |p: f64| {
            self.latency_s
                .get(((self.latency_s.len() as f64 - 1.0) * p).round() as usize)
                .map_or(f64::NAN, |v| f64::from(*v) * 1e3)
        };
        let (p50, p99) = (q(0.5), q(0.99));
        // reports replayed from a bag carry no receive time of ingest's
        let latency = if self.latency_s.is_empty() {
            "no receive times".to_string()
        } else {
            format!("p50 {p50:.2} ms, p99 {p99:.2} ms")
        };
        if let Some(path) = &self.p.results_json {
            use survfuse_core::results::{
                Cat062Output, Quantiles, Results, TrackResults, TrackRun,
            };
            let doc = Results {
                tracks: Some(TrackResults {
                    period_s: self.p.period_s.0,
                    outputs: self.published,
                    corrected: TrackRun { score: None, stats },
                    ingest_to_update_ms: (!self.latency_s.is_empty())
                        .then_some(Quantiles { p50, p99 }),
                    cat062: self.writer.as_ref().map(|w| Cat062Output {
                        records: w.records,
                        datagrams: self.datagrams,
                    }),
                    ..Default::default()
                }),
                ..Default::default()
            };
            std::fs::write(path, serde_json::to_string(&doc)? + "\n")
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        Ok(Ending {
            summary: format!(
                "{} reports, {} tracks ({} confirmed, peak {} at once), {} track messages, {} CAT062 records{}; ingest received → track updated: {latency}; {} late reports reprocessed, {} too late, {} outliers not used, {} with a garbled address; {} EHS velocities used, {} left out; {} reports of one topic never came",
                stats.reports,
                stats.started,
                stats.confirmed,
                stats.peak_tracks,
                self.published,
                self.writer.as_ref().map_or(0, |w| w.records),
                if self.udp.is_some() {
                    format!(" ({} UDP datagrams)", self.datagrams)
                } else {
                    String::new()
                },
                stats.reprocessed,
                stats.too_late,
                stats.outliers,
                stats.address_mismatch,
                stats.ehs_used,
                stats.ehs_rejected,
                self.merge.skipped,
            ),
            lost_data: self.malformed + self.merge.skipped > 0,
            dropped: self.malformed + self.merge.skipped,
            errors: 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn callsigns_from_messages() {
        assert_eq!(callsign(""), None);
        assert_eq!(callsign("  "), None);
        assert_eq!(
            callsign("AFR123").map(|c| c.trimmed()),
            Some("AFR123".into())
        );
        assert_eq!(callsign("bad!"), None);
    }

    #[test]
    fn the_motion_model_parameters_reach_the_tracker() {
        // by default the node tracks as `survfuse eval` does
        assert_eq!(
            TrackerNodeParams::default().tracker(),
            TrackerParams::default()
        );
        let p = TrackerNodeParams {
            cv_sigma_accel_mps2: Positive(0.5),
            cv_sojourn_s: Positive(30.0),
            ct_sigma_accel_mps2: Positive(4.0),
            ct_sigma_turn_rate_deg_s: Positive(1.5),
            ct_sojourn_s: Positive(20.0),
            coast_s: Seconds(12.0),
            confirm_sigma_speed_mps: Positive(40.0),
            ..TrackerNodeParams::default()
        };
        let t = p.tracker();
        assert_eq!(
            (
                t.imm.cv_sigma_accel_mps2,
                t.imm.cv_sojourn_s,
                t.imm.ct_sigma_accel_mps2,
                t.imm.ct_sojourn_s,
                t.coast_s,
                t.confirm_sigma_speed_mps
            ),
            (0.5, 30.0, 4.0, 20.0, 12.0, 40.0)
        );
        assert!((t.imm.ct_sigma_turn_rate - 1.5f64.to_radians()).abs() < 1e-15);
        // the EHS model
        let e = TrackerNodeParams {
            ehs: false,
            ehs_age_s: Seconds(1.5),
            ehs_sigma_age_s: Seconds(0.7),
            ehs_sigma_speed_mps: Positive(2.0),
            ehs_sigma_track_deg: Positive(0.5),
            ehs_sigma_turn_rate_deg_s: Positive(0.25),
            ..TrackerNodeParams::default()
        }
        .tracker();
        assert_eq!(
            (
                e.ehs,
                e.ehs_age_s,
                e.ehs_sigma_age_s,
                e.ehs_sigma_speed_mps,
                e.ehs_sigma_track_deg,
                e.ehs_sigma_turn_rate_deg_s
            ),
            (false, 1.5, 0.7, 2.0, 0.5, 0.25)
        );
        // what the node does not set stays the default
        assert_eq!(t.gate_chi2, TrackerParams::default().gate_chi2);
    }
}
