//! A feed's corrected streams made in one process, without the node set: each report
//! corrected with the estimates as they stand when it arrives (what the
//! `adsb_latency_corrector` node publishes), and a bag of them for `replay` to feed a tracker
//! with.

use survfuse_core::estimate::bias::{BiasParams, Combine};
use survfuse_core::report::{Report, ReportBuilder, ReportOptions};
use survfuse_core::stream::Chain;
use survfuse_core::stream::StreamParams;
use survfuse_core::stream::stages::AdsbParams;

/// A corrected-stream message.
#[derive(Debug, Clone)]
pub enum CorrectedMessage {
    /// On `/surveillance/radar/plots_corrected`.
    Plot(crate::msg::CorrectedPlot),
    /// On `/surveillance/adsb/reports_corrected`.
    Adsb(crate::msg::CorrectedAdsbReport),
}

/// A feed's corrected streams, made in one process: each report corrected with the
/// estimates as they stand when it arrives, the chain run beside the corrections as in
/// `survfuse eval` (whose corrected tracker takes exactly these reports), numbered as
/// ingest and the corrector number theirs. What the `fusion_tracker` node — or another
/// tracker — can be fed from a bag without the four processing nodes.
pub struct CorrectedStreams {
    chain: Chain,
    corrections: survfuse_core::stream::correct::Corrections,
    date_days: i64,
    plane: survfuse_core::geo::SystemPlane,
    sequence: u64,
    on_topic: [u64; 2],
}

impl CorrectedStreams {
    /// With the default chain, in `plane`, dated `date_days` (days since 1970-01-01).
    pub fn new(plane: survfuse_core::geo::SystemPlane, date_days: i64) -> Self {
        CorrectedStreams {
            chain: Chain::new(
                StreamParams::default(),
                BiasParams::default(),
                Combine::Information,
                AdsbParams::default(),
            ),
            corrections: survfuse_core::stream::correct::Corrections::new(Some(plane)),
            date_days,
            plane,
            sequence: 0,
            on_topic: [0; 2],
        }
    }

    /// Takes one report (in arrival order) and gives its corrected message.
    pub fn push(&mut self, r: Report, out: &mut impl FnMut(CorrectedMessage)) {
        use crate::convert::{self, Ingested};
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
    use crate::{cdr, topics};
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
        let ns = ((date_days as f64 * survfuse_core::time::DAY_S + t_s).max(0.0) * 1e9) as u64;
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
