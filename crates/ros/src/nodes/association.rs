//! `track_association`: RadarPlot and AdsbReport in; track events out on
//! `/surveillance/segments`, numbered in the order they happen: each straight section as it
//! closes (a turn, a level change, a gap, its maximum length, or the end of its track) and
//! each piece of a track (for the reference trajectories), with every radar's noise so far.
//!
//! The node is the streaming core's track stage ([`survfuse_core::stream::TrackStage`]). Its two input
//! topics are merged back into the order ingest published the reports in (each report
//! carries its number among all reports and its index on its topic), so the events are
//! exactly those `survfuse eval` finds on the same feed, however the two topics' deliveries
//! interleave.

use std::collections::VecDeque;

use super::bus::Source;
use super::params::{Positive, Seconds};
use super::runner::{Ending, Node, Pub, Setup};
use crate::convert::{self, from_adsb_report, from_radar_plot};
use crate::msg::{AdsbReport, AdsbReportArray, Header, RadarPlot, RadarPlotArray, Segment};
use crate::topics;
use survfuse_core::associate::SegmentParams;
use survfuse_core::geo::SystemPlane;
use survfuse_core::report::Report;
use survfuse_core::stream::{StreamParams, TrackEvent, TrackStage};

crate::node_params! {
    /// Parameters of `track_association`.
    pub struct AssociationParams {
        /// A track with no report for this long (data time) is closed, s.
        track_timeout_s: Seconds = Seconds(StreamParams::default().track_timeout_s),
        /// Radars a straight section needs (the thesis' bias estimation needs 2).
        min_radars: usize = SegmentParams::default().min_radars,
        /// Shortest straight section, s.
        min_duration_s: Seconds = Seconds(SegmentParams::default().min_duration_s),
        /// Longest straight section: a longer straight is handed on in sections of this
        /// length, s.
        max_duration_s: Seconds = Seconds(SegmentParams::default().max_duration_s),
        /// Largest heading rate of a straight section, degrees per second.
        max_heading_rate_deg_s: Positive =
            Positive(SegmentParams::default().max_heading_rate_deg_s),
        /// Length of the track pieces handed on for the reference trajectories, s.
        piece_s: Seconds = Seconds(StreamParams::default().piece_s),
        /// Reports may come this much (data time) behind the newest and still be used as
        /// if on time, s.
        lateness_s: Seconds = Seconds(StreamParams::default().lateness_s),
    }
}

/// What the node receives.
pub enum Input {
    /// A radar plot.
    Plot(RadarPlot),
    /// An ADS-B report.
    Adsb(AdsbReport),
    /// The plots of one datagram.
    PlotArray(RadarPlotArray),
    /// The ADS-B reports of one datagram.
    AdsbArray(AdsbReportArray),
}

/// Puts two in-order topics back into their publisher's order: a message numbered `g`
/// overall and `i` on its own topic had `g − i` messages of the other topic before it, so
/// it is taken once those have been. A node that joins late (restarted) takes each topic
/// from its first message: those before were published before it was there. Messages that
/// never come (a loss) are given up on when the other topic has nothing queued for
/// [`GIVE_UP`]; one that comes after that (a slow repair on a loaded machine) is taken
/// then, out of order, and counted as late rather than lost.
#[derive(Debug)]
pub struct SeqMerge<T = (Report, String)> {
    queues: [VecDeque<(u64, u64, T)>; 2],
    taken: [u64; 2],
    seen: [bool; 2],
    waiting_since: Option<std::time::Instant>,
    /// Messages given up on that have not come (so far: at the end, those that never came).
    pub skipped: u64,
    /// Messages that came after they had been given up on (taken out of order).
    pub late: u64,
}

/// How long a merge waits for the other topic's messages that are due, with nothing of it
/// queued.
pub const GIVE_UP: std::time::Duration = std::time::Duration::from_secs(2);

impl<T> Default for SeqMerge<T> {
    fn default() -> Self {
        SeqMerge {
            queues: [VecDeque::new(), VecDeque::new()],
            taken: [0; 2],
            seen: [false; 2],
            waiting_since: None,
            skipped: 0,
            late: 0,
        }
    }
}

impl<T> SeqMerge<T> {
    /// Queues a message of topic `k` (0 plots, 1 ADS-B).
    pub fn push(&mut self, k: usize, seq: u64, topic_seq: u64, item: T) {
        if !self.seen[k] {
            self.seen[k] = true;
            self.taken[k] = self.taken[k].max(topic_seq);
        } else if topic_seq < self.taken[k] && self.skipped > 0 {
            // given up on before it came (each index comes once)
            self.skipped -= 1;
            self.late += 1;
        }
        self.queues[k].push_back((seq, topic_seq, item));
    }

    fn ready(&self, k: usize) -> Option<u64> {
        let &(g, i, _) = self.queues[k].front()?;
        (self.taken[1 - k] >= g.saturating_sub(i)).then_some(g)
    }

    /// Takes every message that is due, in order; `force` takes everything queued (the end).
    pub fn pop(&mut self, force: bool, out: &mut impl FnMut(T)) {
        loop {
            let k = match (self.ready(0), self.ready(1)) {
                (Some(a), Some(b)) => usize::from(b < a),
                (Some(_), None) => 0,
                (None, Some(_)) => 1,
                (None, None) => {
                    // both heads wait for messages of the other topic that have not come
                    let heads = [self.queues[0].front(), self.queues[1].front()];
                    let stuck = match heads {
                        [Some(a), Some(b)] => Some(usize::from(b.0 < a.0)),
                        [Some(_), None] | [None, Some(_)] => {
                            let k = usize::from(heads[0].is_none());
                            let since = *self
                                .waiting_since
                                .get_or_insert_with(std::time::Instant::now);
                            (force || since.elapsed() >= GIVE_UP).then_some(k)
                        }
                        [None, None] => None,
                    };
                    let Some(k) = stuck else { return };
                    // give up on what the other topic owes before this message
                    let Some(&(g, i, _)) = self.queues[k].front() else {
                        return;
                    };
                    let owed = g.saturating_sub(i);
                    self.skipped += owed.saturating_sub(self.taken[1 - k]);
                    self.taken[1 - k] = self.taken[1 - k].max(owed);
                    k
                }
            };
            self.waiting_since = None;
            let Some((_, i, item)) = self.queues[k].pop_front() else {
                return;
            };
            self.taken[k] = self.taken[k].max(i + 1);
            out(item);
        }
    }

    /// Messages queued.
    pub fn len(&self) -> usize {
        self.queues[0].len() + self.queues[1].len()
    }

    /// Whether nothing is queued.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Reports from one ingest process or several (hot standby: two hosts, each with its own
/// line, publishing into one domain): each publisher's messages are put back into its own
/// order ([`SeqMerge`]), and a report another publisher has already given is recognised by
/// its content ([`Report::fingerprint`]), not by who sent it, and dropped. So the node takes
/// each report once, and a publisher that dies takes nothing with it that the other had.
#[derive(Debug)]
pub struct Standby<T> {
    merges: Vec<(Option<Source>, SeqMerge<T>)>,
    seen: SeenReports,
    /// Reports dropped as copies of one another publisher gave.
    pub copies: u64,
}

/// The reports of the last few seconds (data time), by [`Report::fingerprint`]: whether a
/// report is the first of its kind or a copy of one taken already (from another ingest).
#[derive(Debug)]
pub struct SeenReports {
    seen: std::collections::HashSet<[u64; 4]>,
    order: VecDeque<([u64; 4], f64)>,
    newest_s: f64,
    window_s: f64,
}

impl SeenReports {
    /// Remembers the reports of the last `window_s` seconds.
    pub fn new(window_s: f64) -> Self {
        SeenReports {
            seen: Default::default(),
            order: VecDeque::new(),
            newest_s: f64::NEG_INFINITY,
            window_s,
        }
    }

    /// True for a report not seen within the window (and remembers it), false for a copy.
    pub fn first(&mut self, r: &Report) -> bool {
        let fp = r.fingerprint();
        if !self.seen.insert(fp) {
            return false;
        }
        self.order.push_back((fp, r.t_s));
        if r.t_s > self.newest_s {
            self.newest_s = r.t_s;
        }
        while let Some((f, t)) = self.order.front() {
            if self.newest_s - t <= self.window_s {
                break;
            }
            self.seen.remove(f);
            self.order.pop_front();
        }
        true
    }
}

impl<T> Standby<T> {
    /// Copies are looked for among the reports of the last `window_s` seconds (data time).
    pub fn new(window_s: f64) -> Self {
        Standby {
            merges: Vec::new(),
            seen: SeenReports::new(window_s),
            copies: 0,
        }
    }

    /// Queues a message of topic `k` from `from`.
    pub fn push(&mut self, from: Option<Source>, k: usize, seq: u64, topic_seq: u64, item: T) {
        let i = match self.merges.iter().position(|(s, _)| *s == from) {
            Some(i) => i,
            None => {
                self.merges.push((from, SeqMerge::default()));
                self.merges.len() - 1
            }
        };
        self.merges[i].1.push(k, seq, topic_seq, item);
    }

    /// Takes what is due from every publisher, in its order, without the copies; `report`
    /// gives an item's report. `force` takes everything queued (the end).
    pub fn pop(&mut self, force: bool, report: impl Fn(&T) -> &Report, out: &mut impl FnMut(T)) {
        let mut due = Vec::new();
        for (_, m) in &mut self.merges {
            m.pop(force, &mut |t| due.push(t));
        }
        // remembered from the first publisher on: a second may start at any time
        for t in due {
            if self.seen.first(report(&t)) {
                out(t);
            } else {
                self.copies += 1;
            }
        }
    }

    /// Messages given up on, over every publisher.
    pub fn skipped(&self) -> u64 {
        self.merges.iter().map(|(_, m)| m.skipped).sum()
    }

    /// Messages that came after they had been given up on, over every publisher.
    pub fn late(&self) -> u64 {
        self.merges.iter().map(|(_, m)| m.late).sum()
    }

    /// Publishers heard from.
    pub fn publishers(&self) -> usize {
        self.merges.len()
    }

    /// Whether nothing is queued.
    pub fn is_empty(&self) -> bool {
        self.merges.iter().all(|(_, m)| m.is_empty())
    }
}

/// How far back (data time) a report is compared with those another ingest gave, s: well
/// past how far two ingest processes drift apart.
pub const STANDBY_WINDOW_S: f64 = 60.0;

/// The node.
pub struct Association {
    stage: TrackStage,
    merge: Standby<(Report, String)>,
    out: Pub<Segment>,
    plane: Option<SystemPlane>,
    date_days: i64,
    other_plane: u64,
    latest_s: f64,
    name: String,
}

impl Association {
    fn take(&mut self, r: Report, frame: &str) -> Vec<TrackEvent> {
        let plane = match SystemPlane::from_frame_id(frame) {
            Some(p) => p,
            None => match self.plane {
                Some(p) => p,
                None => {
                    self.other_plane += 1;
                    return Vec::new();
                }
            },
        };
        match &self.plane {
            Some(p) if !p.same_as(&plane) => {
                self.other_plane += 1;
                if self.other_plane == 1 {
                    tracing::error!(
                        "{}: a report in plane {} while the node works in {}: skipped (and every such report)",
                        self.name,
                        plane.frame_id(),
                        p.frame_id()
                    );
                }
                return Vec::new();
            }
            Some(_) => {}
            None => self.plane = Some(plane),
        }
        self.latest_s = self.latest_s.max(r.t_s);
        let mut evs = Vec::new();
        self.stage.push(r, &mut |e| evs.push(e));
        evs
    }

    async fn publish(&mut self, evs: Vec<TrackEvent>) -> anyhow::Result<()> {
        let Some(plane) = self.plane else {
            return Ok(());
        };
        for ev in evs {
            self.out
                .send(convert::event(&ev, self.date_days, &plane))
                .await?;
        }
        Ok(())
    }

    fn push_adsb(&mut self, from: Option<Source>, m: AdsbReport) {
        let f = frame(&m.header);
        let (g, i) = (m.sequence, m.topic_sequence);
        self.merge.push(from, 1, g, i, (from_adsb_report(&m), f))
    }

    async fn drain(&mut self, force: bool) -> anyhow::Result<()> {
        let mut taken = Vec::new();
        self.merge.pop(force, |(r, _)| r, &mut |rf| taken.push(rf));
        let mut evs = Vec::new();
        for (r, f) in taken {
            evs.extend(self.take(r, &f));
        }
        self.publish(evs).await
    }
}

/// How long a starting association listens for its subscribers' statuses.
const PREDECESSOR_WAIT: std::time::Duration = std::time::Duration::from_millis(1500);

/// The number of events a predecessor of this node (killed, restarted) handed on, from the
/// statuses of the nodes that receive `topic` (each says how many it has received); `None`
/// when none has received any (a fresh start). Listens until every matched subscriber has
/// been heard from, at most [`PREDECESSOR_WAIT`] (statuses come every second).
async fn predecessor_events(
    bus: &crate::nodes::bus::Bus,
    topic: &str,
    subscribers: &(dyn Fn() -> usize + Sync),
) -> anyhow::Result<Option<u64>> {
    let mut status = bus.snapshot_subscriber::<crate::msg::StreamStatus>(topics::STATUS)?;
    let mut heard = std::collections::BTreeMap::new();
    let deadline = tokio::time::Instant::now() + PREDECESSOR_WAIT;
    while heard.len() < subscribers().max(1) {
        let Ok(Some(st)) = tokio::time::timeout_at(deadline, status.recv()).await else {
            break;
        };
        if let Some(i) = st.topics_in.iter().position(|t| t == topic) {
            heard.insert(st.node, st.counts_in.get(i).copied().unwrap_or(0));
        }
    }
    Ok(heard.into_values().max().filter(|n| *n > 0))
}

fn frame(h: &Header) -> String {
    h.frame_id.clone()
}

impl Node for Association {
    type Params = AssociationParams;
    type Input = Input;
    const EXEC: &'static str = "track_association";
    const ABOUT: &'static str = "associates radar plots and ADS-B reports into tracks and hands on each straight section as it closes and each piece of a track";

    fn upstream(_: &AssociationParams) -> Vec<String> {
        vec!["asterix_ingest".into()]
    }

    async fn create(p: AssociationParams, s: &mut Setup<Input>) -> anyhow::Result<Self> {
        let mut sp = StreamParams {
            track_timeout_s: p.track_timeout_s.0,
            piece_s: p.piece_s.0.max(1.0),
            lateness_s: p.lateness_s.0,
            ..Default::default()
        };
        if p.max_duration_s.0 < p.min_duration_s.0 {
            anyhow::bail!(
                "{}: parameter max_duration_s ({} s) is shorter than min_duration_s ({} s): every straight section would be cut shorter than the shortest one kept, and none handed on",
                Self::EXEC,
                p.max_duration_s.0,
                p.min_duration_s.0
            );
        }
        sp.segments.min_radars = p.min_radars;
        sp.segments.min_duration_s = p.min_duration_s.0;
        sp.segments.max_duration_s = p.max_duration_s.0.max(sp.segments.window_s);
        sp.segments.max_heading_rate_deg_s = p.max_heading_rate_deg_s.0;
        s.subscribe_seq::<RadarPlot>(topics::PLOTS, Input::Plot, |m| m.topic_sequence)?;
        s.subscribe_seq::<AdsbReport>(topics::ADSB, Input::Adsb, |m| m.topic_sequence)?;
        // ingest publishes one or the other (its publish_arrays)
        s.subscribe_seq::<RadarPlotArray>(topics::PLOT_ARRAYS, Input::PlotArray, |m| m.sequence)?;
        s.subscribe_seq::<AdsbReportArray>(topics::ADSB_ARRAYS, Input::AdsbArray, |m| m.sequence)?;
        let out = s.publisher::<Segment>(topics::SEGMENTS)?;
        let mut stage = TrackStage::new(sp);
        if s.bus.is_dds()
            && let Some(n) =
                predecessor_events(&s.bus, out.topic(), &|| out.subscription_count()).await?
        {
            stage.continue_after(n);
            tracing::info!(
                "{}: a predecessor handed on {n} events (the subscribers' statuses say): numbering on from {n}; the tracks it had open are lost",
                s.name
            );
        }
        Ok(Association {
            stage,
            merge: Standby::new(STANDBY_WINDOW_S),
            out,
            plane: s.common.plane,
            date_days: s.common.date_days,
            other_plane: 0,
            latest_s: 0.0,
            name: s.name.clone(),
        })
    }

    async fn on_input(&mut self, i: Input) -> anyhow::Result<()> {
        self.on_input_from(None, i).await
    }

    async fn on_input_from(&mut self, from: Option<Source>, i: Input) -> anyhow::Result<()> {
        let mut plot = |m: RadarPlot| {
            let f = frame(&m.header);
            let (g, i) = (m.sequence, m.topic_sequence);
            self.merge.push(from, 0, g, i, (from_radar_plot(&m), f))
        };
        match i {
            Input::Plot(m) => plot(m),
            Input::PlotArray(b) => b.plots.into_iter().for_each(plot),
            Input::Adsb(m) => self.push_adsb(from, m),
            Input::AdsbArray(b) => {
                for m in b.reports {
                    self.push_adsb(from, m)
                }
            }
        }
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
        let mut evs = Vec::new();
        self.stage.finish(&mut |e| evs.push(e));
        self.publish(evs).await?;
        let st = self.stage.stats();
        let a = &st.association;
        let skipped = self.merge.skipped();
        // with several publishers, what one that stopped still owed is not lost if the other
        // gave it: the association's report count says whether anything is missing
        let owed = if self.merge.publishers() > 1 {
            0
        } else {
            skipped
        };
        let lost = a.not_finite + st.dropped_late + owed + self.other_plane;
        let standby = if self.merge.publishers() > 1 || self.merge.copies > 0 {
            format!(
                "; {} ingest publishers, {} copies of a report another had given dropped",
                self.merge.publishers(),
                self.merge.copies
            )
        } else {
            String::new()
        };
        Ok(Ending {
            summary: format!(
                "{} reports by address, {} by Mode 3/A, {} unassociated; {} tracks, {} straight sections, {} track pieces; {} late ({} not usable), {} never came{}, {} in another plane; at most {} reports held{standby}",
                a.by_address,
                a.by_mode_3a,
                a.unassociated,
                st.tracks,
                st.sections,
                st.pieces,
                st.late,
                st.dropped_late,
                skipped,
                if self.merge.late() > 0 {
                    format!(
                        " ({} more came after the merge had given up on them: taken out of order)",
                        self.merge.late()
                    )
                } else {
                    String::new()
                },
                self.other_plane,
                st.peak_held
            ),
            lost_data: lost > 0,
            dropped: lost,
            errors: 0,
        })
    }

    fn progress(&self) -> (f64, f64) {
        (-1.0, self.latest_s)
    }
}

#[cfg(test)]
mod tests {
    use super::SeqMerge;

    /// Reports numbered overall (`g`) and per topic (`i`): plots at g = 0, 3, 6, …; ADS-B
    /// the others.
    fn feed() -> Vec<(usize, u64, u64)> {
        let (mut i, mut out) = ([0u64; 2], Vec::new());
        for g in 0..60 {
            let k = usize::from(g % 3 != 0);
            out.push((k, g, i[k]));
            i[k] += 1;
        }
        out
    }

    fn merged(
        from: u64,
        interleave: impl Fn(&[(usize, u64, u64)]) -> Vec<(usize, u64, u64)>,
    ) -> (Vec<u64>, u64) {
        let mut m = SeqMerge::<u64>::default();
        let msgs: Vec<_> = feed().into_iter().filter(|(_, g, _)| *g >= from).collect();
        let mut got = Vec::new();
        for (k, g, i) in interleave(&msgs) {
            m.push(k, g, i, g);
            m.pop(false, &mut |x| got.push(x));
        }
        m.pop(true, &mut |x| got.push(x));
        (got, m.skipped)
    }

    /// The two topics delivered one after the other (all plots first, then all ADS-B).
    fn plots_first(msgs: &[(usize, u64, u64)]) -> Vec<(usize, u64, u64)> {
        let mut v = msgs.to_vec();
        v.sort_by_key(|(k, g, _)| (*k, *g));
        v
    }

    #[test]
    fn the_publishers_order_is_restored() {
        let (got, skipped) = merged(0, plots_first);
        assert_eq!(got, (0..60).collect::<Vec<_>>());
        assert_eq!(skipped, 0);
    }

    #[test]
    fn a_late_joiner_takes_each_topic_from_its_first_message() {
        // a node restarted while report 31 was being published: nothing before was its
        let (got, skipped) = merged(31, plots_first);
        assert_eq!(got, (31..60).collect::<Vec<_>>());
        assert_eq!(skipped, 0, "what came before it joined is not lost");
    }

    #[test]
    fn a_message_that_comes_after_the_give_up_is_late_not_lost() {
        let mut m = SeqMerge::<u64>::default();
        let msgs = feed();
        let mut got = Vec::new();
        // ADS-B report g = 4 (index 2 on its topic) is held up; g = 5 is lost for good
        for &(k, g, i) in msgs.iter().filter(|(_, g, _)| *g != 4 && *g != 5) {
            m.push(k, g, i, g);
            m.pop(g >= 6, &mut |x| got.push(x));
        }
        assert_eq!(m.skipped, 2, "given up on 4 and 5");
        m.push(1, 4, 2, 4);
        m.pop(true, &mut |x| got.push(x));
        assert_eq!((m.skipped, m.late), (1, 1));
        assert!(got.contains(&4), "taken when it came");
        assert_eq!(got.len(), 59);
    }

    /// A report of the feed's `n`th report: one sensor, one second apart.
    fn report(n: u64) -> survfuse_core::report::Report {
        use survfuse_core::report::{AdsbObs, Observation, Report};
        Report {
            t_s: n as f64,
            sensor: survfuse_asterix::item::DataSourceId { sac: 1, sic: 2 },
            address: Some(0xABC),
            mode_3a: None,
            callsign: None,
            position: survfuse_core::geo::PlanePoint {
                x_m: n as f64 * 200.0,
                y_m: 0.0,
            },
            height_m: 10_000.0,
            obs: Observation::Adsb(AdsbObs {
                nacp: Some(9),
                position_lsb_deg: 180.0 / 8_388_608.0,
                lat_rad: 0.8,
                ground_speed_mps: None,
                track_rad: None,
            }),
        }
    }

    #[test]
    fn two_publishers_give_each_report_once_and_one_dying_loses_nothing_the_other_had() {
        use super::{Source, Standby};
        // the same 100 ADS-B reports from two ingests: the first misses 10..20 and dies
        // after 60; the second misses 40..45
        let mut st = Standby::new(60.0);
        let (a, b) = (Some(Source([1; 12])), Some(Source([2; 12])));
        let mut got = Vec::new();
        let (mut ia, mut ib) = (0u64, 0u64);
        for n in 0..100u64 {
            if !(10..20).contains(&n) && n < 60 {
                st.push(a, 1, ia, ia, report(n));
                ia += 1;
            }
            if !(40..45).contains(&n) {
                st.push(b, 1, ib, ib, report(n));
                ib += 1;
            }
            st.pop(false, |r| r, &mut |r| got.push(r.t_s as u64));
        }
        st.pop(true, |r| r, &mut |r| got.push(r.t_s as u64));
        assert_eq!(got, (0..100).collect::<Vec<_>>());
        assert_eq!(st.copies, ia + ib - 100);
        assert_eq!(st.publishers(), 2);
        assert_eq!(st.skipped(), 0);
    }
}
