//! `asterix_ingest`: ASTERIX from a file, a pcap, live UDP or the `/asterix/packets` topic,
//! out as RadarPlot and AdsbReport messages in the system plane, numbered (their order
//! among all reports, and on their topic) and stamped with the wall-clock time the datagram
//! came in.
//!
//! The system plane: the `reference_*` parameters, else the centroid of the sensor table,
//! else what the first minute of data says ([`survfuse_core::report::PlaneFinder`]: the radars'
//! CAT034 I120, else the ADS-B positions) — logged, and named in every message's
//! `header.frame_id` so that no other node needs to be told. The recording date: `date`,
//! else the capture's or the packets' own time stamps.

use std::ops::ControlFlow;
use std::time::Duration;

use anyhow::Context;

use super::params::{Positive, Seconds};
use super::runner::{Ending, Feed, FeedEnd, Node, Pub, Setup};
use crate::convert::{Ingested, adsb_report, radar_plot};
use crate::msg::{
    AdsbReport, AdsbReportArray, AsterixPacket, Header, RadarPlot, RadarPlotArray, Time,
};
use crate::topics;
use survfuse_asterix::source::{self, SourceOptions};
use survfuse_core::geo::SystemPlane;
use survfuse_core::report::{PlaneFinder, ReportBuilder, ReportOptions};

crate::node_params! {
    /// Parameters of `asterix_ingest`.
    pub struct IngestParams {
        /// What to read: a file (raw ASTERIX, pcap, pcapng, FINAL, GPS, ORADIS),
        /// `udp://ADDR:PORT[?iface=NAME][&allow=NETS][&source=SENDER]` (see `survfuse decode --help`),
        /// or `topic` for the `/asterix/packets` topic (a replayed bag). A list names
        /// redundant lines (`[udp://239.1.1.1:8600, udp://239.1.2.1:8600]`, or two
        /// recordings): files are merged in time order, live lines taken as they come, and
        /// each record is passed once.
        input: Inputs = Inputs::default(),
        /// With several lines (or packets from several): a record equal byte for byte to one
        /// passed within this many seconds (its time of day) is a copy, dropped and counted
        /// against its line.
        duplicate_window_s: Seconds = Seconds(survfuse_asterix::redundancy::DEFAULT_WINDOW_S),
        /// pcap: only UDP datagrams to this destination port.
        port: Option<u16> = None,
        /// How the input is framed: `auto` (detected from the content: plain blocks, pcap,
        /// FINAL, GPS, ORADIS; per datagram for UDP), or one of raw, pcap, final, gps,
        /// oradis (on a capture or live UDP: ORADIS inside every payload).
        framing: survfuse_asterix::source::Framing = survfuse_asterix::source::Framing::Auto,
        /// Category editions, e.g. `[21=0.26]` or `[21@20/5=0.26]` (default: auto, per
        /// source).
        editions: Vec<String> = Vec::new(),
        /// Added to Mode C pressure altitude to get height above the ellipsoid, m.
        mode_c_offset_m: f64 = 0.0,
        /// Place a Mode S aircraft's radar plots at its ADS-B geometric height (Mode C plus
        /// its latest I021/140 − I021/145 difference, at most 60 s old) rather than at
        /// Mode C taken as height.
        geometric_height: bool = true,
        /// Also publish the raw datagrams on `/asterix/packets` (to record them in a bag).
        publish_packets: bool = false,
        /// Publish the reports of each datagram as one message (`RadarPlotArray` on
        /// `/surveillance/radar/plot_arrays`, `AdsbReportArray` on
        /// `/surveillance/adsb/report_arrays`) instead of one message per report: about
        /// a quarter less CPU for the node set at high rates. track_association and
        /// adsb_latency_corrector take either; the per-report topics then stay empty.
        publish_arrays: bool = false,
        /// Pace a file by its report times: 1 is real time, 10 ten times as fast (default:
        /// as fast as the subscribers take it).
        rate: Option<Positive> = None,
        /// Live UDP: take datagrams only from these senders, addresses or networks
        /// (`[10.1.0.0/16, 192.0.2.7]`); the others are dropped and counted (default: all).
        allow_from: Vec<String> = Vec::new(),
    }
}

/// The `input` parameter: one input, or a list of redundant lines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inputs(pub Vec<String>);

impl Inputs {
    /// Whether the input is the `/asterix/packets` topic.
    pub fn is_topic(&self) -> bool {
        self.0.iter().any(|i| i == "topic")
    }
}

impl super::params::ParamValue for Inputs {
    const KIND: &'static str = "input or list of inputs";
    fn from_value(v: &serde_yaml_ng::Value) -> Result<Self, String> {
        use serde_yaml_ng::Value;
        let one = |v: &Value| match v {
            Value::String(s) if !s.trim().is_empty() => Ok(s.trim().to_string()),
            Value::String(_) => Err("an empty input".to_string()),
            other => Err(format!(
                "{other:?} is not an input (a file, udp://… or topic)"
            )),
        };
        let list = match v {
            // one input as text: a UDP address's allow list has commas, so no splitting
            Value::String(s) if s.trim().is_empty() => Vec::new(),
            Value::String(_) => vec![one(v)?],
            Value::Sequence(items) => items.iter().map(one).collect::<Result<_, _>>()?,
            Value::Null => Vec::new(),
            other => return Err(format!("{other:?} is not an input or a list of inputs")),
        };
        if list.len() > 1 && list.iter().any(|i| i == "topic") {
            return Err(
                "`topic` is the only input when given (the packets of a bag say their own lines)"
                    .into(),
            );
        }
        Ok(Inputs(list))
    }
    fn show(&self) -> String {
        match self.0.as_slice() {
            [one] => format!("\"{one}\""),
            list => format!("[{}]", list.join(", ")),
        }
    }
}

/// A datagram with where and when it came from.
pub struct Datagram {
    data: Vec<u8>,
    source: String,
    /// Its line among the redundant inputs (0 with one).
    line: usize,
    index: u64,
    progress: f64,
    /// Receive time, Unix seconds, when the source knows it.
    time_s: Option<f64>,
    /// The plane a packet names (frame_id), if any.
    frame: Option<String>,
    /// Wall-clock arrival.
    received: Time,
}

/// What the node receives: datagrams from its reader, or packets from the topic.
pub enum Input {
    /// A datagram from the file or socket reader.
    Datagram(Datagram),
    /// A packet from `/asterix/packets`.
    Packet(AsterixPacket),
}

fn packet_input(p: AsterixPacket) -> Input {
    Input::Packet(p)
}

/// The node.
pub struct Ingest {
    p: IngestParams,
    plots: Pub<RadarPlot>,
    adsb: Pub<AdsbReport>,
    /// With `publish_arrays`: the two array publishers.
    arrays: Option<(Pub<RadarPlotArray>, Pub<AdsbReportArray>)>,
    packets: Option<Pub<AsterixPacket>>,
    options: ReportOptions,
    plane: Option<SystemPlane>,
    date_days: Option<i64>,
    finder: PlaneFinder,
    held: Vec<Datagram>,
    builder: Option<ReportBuilder>,
    sequence: u64,
    topic_sequence: [u64; 2],
    pace: Option<(f64, tokio::time::Instant)>,
    downstream: Option<std::sync::Arc<crate::nodes::flow::Downstream>>,
    last_time_s: f64,
    progress: f64,
    no_plane: bool,
    /// The lines' names (the inputs, or the packets' sources), by line.
    lines: Vec<String>,
    name: String,
    _reader: Option<tokio::task::JoinHandle<()>>,
}

impl Ingest {
    /// The line of a packet from the topic, by the input its ingest read (first seen first).
    fn line_of(&mut self, source: &str) -> usize {
        match self.lines.iter().position(|l| l == source) {
            Some(i) => i,
            None => {
                self.lines.push(source.to_string());
                self.lines.len() - 1
            }
        }
    }

    fn start(&mut self, plane: SystemPlane) {
        let mut o = self.options.clone();
        o.plane = plane;
        self.builder = Some(ReportBuilder::new(o));
        self.plane = Some(plane);
    }

    /// Decides the plane from what was held (or at the end, from whatever there is).
    fn decide(&mut self) -> bool {
        match self.finder.decide(&self.options.sensors) {
            Some((g, how)) => {
                tracing::info!(
                    "{}: system reference point {:.6}°, {:.6}° ({how}); set reference_lat_deg/reference_lon_deg to fix it",
                    self.name,
                    g.lat_deg(),
                    g.lon_deg()
                );
                self.start(SystemPlane::new(g));
                true
            }
            None => false,
        }
    }

    async fn process(&mut self, d: Datagram) -> anyhow::Result<()> {
        if self.date_days.is_none() {
            self.date_days = Some(match d.time_s {
                Some(t) if t > 0.0 => (t / survfuse_core::time::DAY_S).floor() as i64,
                _ => 0,
            });
        }
        let date = self.date_days.unwrap_or(0);
        let Some(plane) = self.plane else {
            return Ok(());
        };
        let Some(builder) = self.builder.as_mut() else {
            return Ok(());
        };
        let mut reps = Vec::new();
        builder.push_line_datagram(d.line, &d.data, |r| reps.push(r), |_| {});
        let latest = builder.latest_time_s;
        // the receive time; a raw file has none: the latest record time so far
        let stamp = match d.time_s {
            Some(t) => Time::from_unix_s(t),
            None if latest.is_finite() => crate::convert::header(date, latest).stamp,
            None => Time::default(),
        };
        if let Some(po) = &self.packets {
            po.send(AsterixPacket {
                header: Header {
                    stamp,
                    frame_id: plane.frame_id(),
                },
                source: d.source.clone(),
                sequence: d.index,
                data: d.data,
            })
            .await?;
        }
        if d.progress >= 0.0 {
            self.progress = d.progress;
        }
        // with publish_arrays, the datagram's reports go out together after the loop
        let mut arrays = self.arrays.as_ref().map(|(p, a)| {
            let header = Header {
                stamp,
                frame_id: plane.frame_id(),
            };
            (
                RadarPlotArray {
                    header: header.clone(),
                    sequence: p.count(),
                    plots: Vec::new(),
                },
                AdsbReportArray {
                    header,
                    sequence: a.count(),
                    reports: Vec::new(),
                },
            )
        });
        for r in reps {
            self.last_time_s = r.t_s;
            if let Some(rate) = self.p.rate {
                let (t0, w0) = *self
                    .pace
                    .get_or_insert((r.t_s, tokio::time::Instant::now()));
                let due = w0
                    + Duration::try_from_secs_f64(((r.t_s - t0) / rate.0).clamp(0.0, 1e9))
                        .unwrap_or_default();
                tokio::time::sleep_until(due).await;
            }
            let k = usize::from(!r.is_radar());
            let id = Ingested {
                sequence: self.sequence,
                topic_sequence: self.topic_sequence[k],
                received: d.received,
            };
            if let Some(m) = radar_plot(&r, date, &plane, id) {
                match arrays.as_mut() {
                    Some((a, _)) => a.plots.push(m),
                    None => self.plots.send(m).await?,
                }
            } else if let Some(m) = adsb_report(&r, date, &plane, id) {
                match arrays.as_mut() {
                    Some((_, a)) => a.reports.push(m),
                    None => self.adsb.send(m).await?,
                }
            } else {
                continue;
            }
            self.sequence += 1;
            self.topic_sequence[k] += 1;
        }
        if let (Some((plots, adsb)), Some((p_out, a_out))) = (arrays, &self.arrays) {
            if !plots.plots.is_empty() {
                p_out.send(plots).await?;
            }
            if !adsb.reports.is_empty() {
                a_out.send(adsb).await?;
            }
        }
        Ok(())
    }

    async fn take(&mut self, d: Datagram) -> anyhow::Result<()> {
        if self.plane.is_none() {
            if let Some(f) = &d.frame
                && let Some(p) = SystemPlane::from_frame_id(f)
            {
                // packets recorded by survfuse say which plane they were in
                tracing::info!("{}: system plane {} from the packets", self.name, f);
                self.start(p);
            } else {
                self.finder.push(&d.data);
                self.held.push(d);
                if self.finder.enough() && self.decide() {
                    for d in std::mem::take(&mut self.held) {
                        self.process(d).await?;
                    }
                }
                return Ok(());
            }
        }
        self.process(d).await
    }
}

fn spawn_reader(
    inputs: &[String],
    options: SourceOptions,
    feed: Feed<Input>,
    stop: tokio_util::sync::CancellationToken,
) -> anyhow::Result<tokio::task::JoinHandle<()>> {
    let sources = inputs
        .iter()
        .map(|i| source::open(i, &options).with_context(|| format!("opening {i}")))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let names: Vec<String> = sources.iter().map(|s| s.name().to_string()).collect();
    let mut src = source::Lines::or_single(sources);
    Ok(tokio::task::spawn_blocking(move || {
        let size = src.size_hint().unwrap_or(0) as f64;
        let r = src.run(&mut |d| {
            if stop.is_cancelled() {
                return ControlFlow::Break(());
            }
            if d.payload.is_empty() {
                return ControlFlow::Continue(());
            }
            let progress = if size > 0.0 {
                d.file_offset.map_or(-1.0, |o| o as f64 / size)
            } else {
                -1.0
            };
            let item = Input::Datagram(Datagram {
                data: d.payload.to_vec(),
                source: names.get(d.line).cloned().unwrap_or_default(),
                line: d.line,
                index: d.index,
                progress,
                time_s: d.receive_time_s,
                frame: None,
                received: Time::now(),
            });
            if feed.blocking_send(item) {
                ControlFlow::Continue(())
            } else {
                ControlFlow::Break(())
            }
        });
        feed.blocking_end(match r {
            Ok(stats) => FeedEnd {
                dropped: stats.skipped.values().sum(),
                lost: stats.lost_data(),
                error: None,
            },
            Err(e) => FeedEnd {
                dropped: 0,
                lost: true,
                error: Some(e.to_string()),
            },
        });
    }))
}

impl Node for Ingest {
    type Params = IngestParams;
    type Input = Input;
    const EXEC: &'static str = "asterix_ingest";
    const ABOUT: &'static str = "reads ASTERIX (file, pcap, live UDP, or /asterix/packets) and publishes radar plots and ADS-B reports";

    fn upstream(p: &IngestParams) -> Vec<String> {
        if p.input.is_topic() {
            vec!["replay".into()]
        } else {
            Vec::new()
        }
    }

    async fn create(p: IngestParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        if p.input.0.is_empty() {
            return Err(super::params::ParamError::Value {
                name: "input".into(),
                reason: "required: a file, udp://ADDR:PORT, or 'topic'".into(),
            }
            .into());
        }
        let plane = s.common.plane;
        let mut options = ReportOptions::for_plane(plane.unwrap_or_else(|| {
            SystemPlane::new(survfuse_core::geo::Geodetic::from_degrees(0.0, 0.0, 0.0))
        }));
        options.sensors = s.common.sensors.clone();
        options.mode_c_offset_m = p.mode_c_offset_m;
        // packets from the topic may come from several lines (a recording of two)
        if p.input.0.len() > 1 || p.input.is_topic() {
            options.redundancy_window_s = Some(p.duplicate_window_s.0);
        }
        let lines = if p.input.is_topic() {
            Vec::new()
        } else {
            p.input.0.clone()
        };
        options.geometric_height = p.geometric_height;
        options.editions = survfuse_asterix::Editions::parse(p.editions.iter().map(|s| s.as_str()))
            .map_err(|reason| super::params::ParamError::Value {
                name: "editions".into(),
                reason,
            })?;
        let plots = s.publisher(topics::PLOTS)?;
        let adsb = s.publisher(topics::ADSB)?;
        let arrays = if p.publish_arrays {
            Some((
                s.publisher(topics::PLOT_ARRAYS)?,
                s.publisher(topics::ADSB_ARRAYS)?,
            ))
        } else {
            None
        };
        let packets = if p.publish_packets {
            Some(s.publisher(topics::PACKETS)?)
        } else {
            None
        };
        let reader = if p.input.is_topic() {
            s.subscribe::<AsterixPacket>(topics::PACKETS, packet_input)?;
            None
        } else {
            let allow_from = p
                .allow_from
                .iter()
                .map(|n| survfuse_asterix::source::Ipv4Net::parse(n))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| anyhow::anyhow!("allow_from: {e}"))?;
            let feed = s.feed();
            Some(spawn_reader(
                &p.input.0,
                SourceOptions {
                    port: p.port,
                    idle_timeout_s: None,
                    framing: p.framing,
                    allow_from,
                },
                feed,
                s.shutdown.clone(),
            )?)
        };
        let downstream = s.downstream();
        let mut node = Ingest {
            plots,
            adsb,
            arrays,
            packets,
            options,
            plane: None,
            date_days: s.common.date_given.then_some(s.common.date_days),
            finder: PlaneFinder::default(),
            held: Vec::new(),
            builder: None,
            sequence: 0,
            topic_sequence: [0, 0],
            pace: None,
            downstream,
            last_time_s: 0.0,
            progress: -1.0,
            no_plane: false,
            lines,
            name: s.name.clone(),
            _reader: reader,
            p,
        };
        if let Some(pl) = plane {
            node.start(pl);
        }
        Ok(node)
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        let d = match i {
            Input::Datagram(d) => d,
            Input::Packet(p) => Datagram {
                line: self.line_of(&p.source),
                time_s: Some(p.header.stamp.unix_s()),
                frame: (!p.header.frame_id.is_empty()).then_some(p.header.frame_id),
                data: p.data,
                source: p.source,
                index: p.sequence,
                progress: -1.0,
                received: Time::now(),
            },
        };
        self.take(d).await
    }

    async fn on_end(&mut self, _stopped: bool) -> anyhow::Result<Ending> {
        if self.plane.is_none() {
            if self.decide() {
                for d in std::mem::take(&mut self.held) {
                    self.process(d).await?;
                }
            } else if self.finder.datagrams > 0 {
                self.no_plane = true;
                tracing::error!(
                    "{}: nothing places the system plane: no reference_lat_deg/reference_lon_deg, no sensor table, no radar position (CAT034 I120) and no ADS-B position in the first {} datagrams; nothing published",
                    self.name,
                    self.finder.datagrams
                );
            }
        }
        let Some(builder) = self.builder.as_mut() else {
            return Ok(Ending {
                summary: format!(
                    "{} datagrams, no system plane: nothing published",
                    self.finder.datagrams
                ),
                lost_data: self.no_plane,
                dropped: self.finder.datagrams,
                errors: 0,
            });
        };
        let unplaced = builder.radars_without_position();
        builder.finish(|_| {});
        let d = builder.decoder().stats.clone();
        let rejected: u64 = builder
            .rejected
            .iter()
            .filter(|(k, _)| !k.is_not_a_report())
            .map(|(_, n)| *n)
            .sum();
        let reasons = builder.rejections();
        if !unplaced.is_empty() {
            let ids: Vec<String> = unplaced.iter().map(|id| id.to_string()).collect();
            tracing::warn!(
                "{}: no position for radar(s) {}: not in the sensor table (the `sensors` parameter, sensors:=FILE or --params) and no CAT034 I120 in their data; their plots were not placed",
                self.name,
                ids.join(", ")
            );
        }
        let reasons = if reasons.is_empty() {
            String::new()
        } else {
            format!(" ({})", reasons.join(", "))
        };
        let lines = match builder.lines() {
            Some(counts) if counts.len() > 1 || self.lines.len() > 1 => counts
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let name = self.lines.get(i).map_or("?", |s| s.as_str());
                    format!("; {}", c.describe(i, name))
                })
                .collect::<String>(),
            _ => String::new(),
        };
        let held = self
            .downstream
            .as_ref()
            .map(|d| {
                format!(
                    "; held {:.1} s for slower subscribers",
                    d.held().as_secs_f64()
                )
            })
            .unwrap_or_default();
        let in_arrays = self
            .arrays
            .as_ref()
            .map(|(p, a)| format!(" (in {} arrays)", p.count() + a.count()))
            .unwrap_or_default();
        Ok(Ending {
            summary: format!(
                "{} datagrams, {} records, {} plots, {} ADS-B reports{in_arrays}, {} decode errors, {} records not placed{reasons}{lines}{held}",
                d.datagrams,
                d.records_total(),
                // the reports published on each topic, one by one or in arrays
                self.topic_sequence[0],
                self.topic_sequence[1],
                d.errors_total(),
                rejected
            ),
            // records rejected with a reason are counted, not lost: the data the node set
            // lost are the records it could not decode
            lost_data: d.errors_total() > 0,
            dropped: rejected,
            errors: d.errors_total(),
        })
    }

    fn progress(&self) -> (f64, f64) {
        (self.progress, self.last_time_s)
    }
}
