//! The system tracker: one live track per aircraft from every sensor's reports — the fused
//! air picture an SDPS gives (ASTERIX CAT062) and a ROS 2 stack subscribes to.
//!
//! A short loop over swappable parts, in the manner of Stone Soup:
//! - **association**: by Mode S address; else by Mode 3/A code with a gate on the
//!   Mahalanobis distance to the track's prediction (Mode S tracks included, so a legacy
//!   radar's plots join the aircraft's track); else by the gate alone, nearest first
//!   (primary-only plots). A report with an address that has no track yet first takes over
//!   a gated track without an address that carries its Mode 3/A code.
//! - **filter**: an IMM of a constant-velocity and a coordinated-turn model ([`imm`]),
//!   updated with each report's position and, for a plot of a Mode S EHS radar, the
//!   aircraft's own velocity and turn rate (BDS 5,0, [`ehs_velocity`]).
//! - **initiation, confirmation, deletion**: a report no track takes starts a tentative
//!   track; after [`TrackerParams::confirm_updates`] updates it is established (it takes
//!   part in the outlier tests, and coasts), and it is confirmed — published — once its
//!   velocity is also known to [`TrackerParams::confirm_sigma_speed_mps`] (a radar track's
//!   first two plots, one scan apart, give its velocity only to tens of m/s); a track not yet
//!   established not updated for [`TrackerParams::tentative_timeout_s`], an established one
//!   not updated for [`TrackerParams::coast_s`] is deleted. A report far outside its track
//!   is an outlier and left out, unless the track is young
//!   ([`TrackerParams::young_updates`]): then the track restarts at it.
//! - **out-of-sequence reports**: radar time offsets and ADS-B latency make arrivals
//!   non-monotonic in time of measurement. Each track keeps the updates of the last
//!   [`TrackerParams::oos_window_s`] with the estimate before each; a late report is put in
//!   its place and the updates after it are run again (exact reprocessing, not an
//!   approximate retrodiction). Reports older than the window are counted and skipped.
//!
//! Track numbers are stable for a track's life and unique among live tracks, 1–65535
//! (CAT062 I040 is 16 bits), reused only after a wrap-around.
//!
//! ```
//! use survfuse_core::track::{Tracker, TrackerParams, Measurement};
//! use survfuse_asterix::item::DataSourceId;
//! let mut t = Tracker::new(TrackerParams::default());
//! let r = [[900.0, 0.0], [0.0, 900.0]];
//! for k in 0..5 {
//!     let m = Measurement {
//!         t_s: k as f64,
//!         sensor: DataSourceId { sac: 0, sic: 1 },
//!         address: Some(0x4CA123),
//!         mode_3a: None,
//!         callsign: None,
//!         position: [200.0 * k as f64, 0.0],
//!         covariance_m2: r,
//!         height_m: 11_000.0,
//!         radar: true,
//!         velocity: None,
//!     };
//!     t.push(&m);
//! }
//! let out = t.snapshot(5.0);
//! assert_eq!(out.len(), 1);
//! assert!((out[0].velocity_mps[0] - 200.0).abs() < 20.0);
//! ```

pub mod cat062;
pub mod fusion;
pub mod imm;
mod measurement;
mod params;

use std::collections::{BTreeMap, HashMap, VecDeque};

use imm::Imm;
pub use measurement::{Measurement, ehs_velocity};
use measurement::{initial_velocity, major_axis2};
pub use params::TrackerParams;
use survfuse_asterix::item::{Callsign, DataSourceId};

#[derive(Debug, Clone, Copy)]
struct Update {
    m: Measurement,
    before: Option<Imm>,
}

/// A live system track.
#[derive(Debug, Clone)]
pub struct SystemTrack {
    number: u16,
    imm: Imm,
    history: VecDeque<Update>,
    address: Option<u32>,
    mode_3a: Option<u16>,
    callsign: Option<Callsign>,
    height: Option<(f64, f64)>,
    vertical_rate_mps: f64,
    sensors: BTreeMap<DataSourceId, (f64, bool)>,
    /// Outliers in a row (see [`TrackerParams::outlier_chi2`]).
    outliers_in_row: u32,
    updates: u64,
    /// Confirmed (see [`SystemTrack::ready`]); once so, for good.
    confirmed: bool,
    created_s: f64,
    last_update_s: f64,
}

/// How a track moves (CAT062 I200).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Turn {
    /// Constant course.
    Straight,
    /// Turning right (clockwise).
    Right,
    /// Turning left.
    Left,
}

/// A track's state at an output time.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrackState {
    /// Track number.
    pub number: u16,
    /// Time of the estimate (the output time), s.
    pub t_s: f64,
    /// Position [x, y] in the system plane, m.
    pub position_m: [f64; 2],
    /// Velocity [vx, vy], m/s.
    pub velocity_mps: [f64; 2],
    /// Covariance of [x, y, vx, vy], row-major, SI.
    pub covariance: [f64; 16],
    /// Turn rate, rad/s (clockwise positive).
    pub turn_rate_rad_s: f64,
    /// Probability of the coordinated-turn model.
    pub turn_probability: f64,
    /// Mode of movement, horizontal.
    pub turn: Turn,
    /// Mode S address.
    pub address: Option<u32>,
    /// Mode 3/A code.
    pub mode_3a: Option<u16>,
    /// Callsign.
    pub callsign: Option<Callsign>,
    /// Last height, m.
    pub height_m: Option<f64>,
    /// Vertical rate, m/s.
    pub vertical_rate_mps: f64,
    /// Contributing sensors: id, age of its last update (s), radar or not.
    pub sensors: Vec<(DataSourceId, f64, bool)>,
    /// Updates so far.
    pub updates: u64,
    /// Time of the last update, s.
    pub last_update_s: f64,
    /// Creation time, s.
    pub created_s: f64,
    /// Whether it is confirmed.
    pub confirmed: bool,
}

/// What the tracker did with a report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Updated track `n`.
    Updated(u16),
    /// Updated track `n` out of sequence (later updates run again).
    Reprocessed(u16),
    /// Started tentative track `n`.
    Started(u16),
    /// Far outside the confirmed track `n` it belongs to (see
    /// [`TrackerParams::outlier_chi2`]): not used.
    Outlier(u16),
    /// Older than the out-of-sequence window of the track it belongs to: skipped.
    TooLate,
    /// Not finite: skipped.
    Invalid,
}

/// Counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct TrackerStats {
    /// Reports taken.
    pub reports: u64,
    /// By address.
    pub by_address: u64,
    /// By Mode 3/A and gate.
    pub by_mode_3a: u64,
    /// By gate alone.
    pub by_gate: u64,
    /// Out of sequence, reprocessed.
    pub reprocessed: u64,
    /// Out of sequence beyond the window, skipped.
    pub too_late: u64,
    /// Not finite, skipped.
    pub invalid: u64,
    /// Tracks started.
    pub started: u64,
    /// Tracks confirmed.
    pub confirmed: u64,
    /// Tracks deleted (tentative ones included).
    pub deleted: u64,
    /// Track estimates restarted (address report far outside its track).
    pub restarts: u64,
    /// Reports far outside their track, not used.
    pub outliers: u64,
    /// Reports whose Mode S address has no track but whose Mode 3/A code and position
    /// are those of a track with another address (a garbled address): taken by that track.
    pub address_mismatch: u64,
    /// Most tracks alive at once.
    pub peak_tracks: u64,
    /// Reports with an EHS velocity that was used.
    pub ehs_used: u64,
    /// EHS velocities left out, too far from their track.
    pub ehs_rejected: u64,
}

/// The tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    p: TrackerParams,
    tracks: BTreeMap<u16, SystemTrack>,
    by_address: HashMap<u32, u16>,
    by_mode_3a: HashMap<u16, Vec<u16>>,
    next_number: u16,
    newest_s: f64,
    stats: TrackerStats,
}

impl SystemTrack {
    /// Confirmed: published (see [`SystemTrack::ready`]).
    fn confirmed(&self) -> bool {
        self.confirmed
    }

    /// Updated often enough to be trusted in association, outlier tests and deletion — the
    /// velocity condition only holds back its publication: a radar track of three plots
    /// takes a second radar's plots of the aircraft (else they would start a second track).
    fn established(&self, p: &TrackerParams) -> bool {
        self.updates >= u64::from(p.confirm_updates)
    }

    /// Whether the track is now good enough to be confirmed (it stays so).
    fn ready(&self, p: &TrackerParams) -> bool {
        if !self.established(p) {
            return false;
        }
        if p.confirm_sigma_speed_mps.is_infinite() {
            return true;
        }
        let c = self.imm.combined();
        major_axis2([[c.p[(2, 2)], c.p[(2, 3)]], [c.p[(3, 2)], c.p[(3, 3)]]])
            <= p.confirm_sigma_speed_mps.powi(2)
    }

    fn apply(&mut self, m: &Measurement, p: &TrackerParams) -> Result<bool, ()> {
        let late = m.t_s < self.imm.t_s;
        if !late {
            let before = self.imm;
            m.update(&mut self.imm, p);
            self.history.push_back(Update {
                m: *m,
                before: Some(before),
            });
        } else {
            if m.t_s < self.imm.t_s - p.oos_window_s {
                return Err(());
            }
            let i = self.history.partition_point(|u| u.m.t_s <= m.t_s);
            let Some(before) = self.history.get(i).and_then(|u| u.before) else {
                return Err(());
            };
            self.imm = before;
            m.update(&mut self.imm, p);
            self.history.insert(
                i,
                Update {
                    m: *m,
                    before: Some(before),
                },
            );
            for k in i + 1..self.history.len() {
                let u = self.history[k].m;
                self.history[k].before = Some(self.imm);
                u.update(&mut self.imm, p);
            }
        }
        let newest = self.imm.t_s;
        while self
            .history
            .front()
            .is_some_and(|u| u.m.t_s < newest - p.oos_window_s)
            || self.history.len() > 256
        {
            self.history.pop_front();
        }
        self.updates += 1;
        self.last_update_s = self.last_update_s.max(m.t_s);
        let e = self.sensors.entry(m.sensor).or_insert((m.t_s, m.radar));
        e.0 = e.0.max(m.t_s);
        if m.callsign.is_some() {
            self.callsign = m.callsign;
        }
        if m.mode_3a.is_some() {
            self.mode_3a = m.mode_3a;
        }
        // vertical rate from heights at least 4 s apart, smoothed
        match self.height {
            Some((t0, h0)) if m.t_s - t0 >= 4.0 => {
                let rate = (m.height_m - h0) / (m.t_s - t0);
                self.vertical_rate_mps = 0.7 * self.vertical_rate_mps + 0.3 * rate;
                self.height = Some((m.t_s, m.height_m));
            }
            None => self.height = Some((m.t_s, m.height_m)),
            _ => {}
        }
        Ok(late)
    }

    fn state(&self, t_s: f64, p: &TrackerParams) -> TrackState {
        let c = self.imm.predicted(t_s.max(self.imm.t_s), &p.imm);
        let mut cov = [0.0; 16];
        for i in 0..4 {
            for j in 0..4 {
                cov[i * 4 + j] = c.p[(i, j)];
            }
        }
        let w = c.x[4];
        let turn = if c.turn_probability < 0.5 || w.abs() < 0.3f64.to_radians() {
            Turn::Straight
        } else if w > 0.0 {
            Turn::Right
        } else {
            Turn::Left
        };
        TrackState {
            number: self.number,
            t_s,
            position_m: [c.x[0], c.x[1]],
            velocity_mps: [c.x[2], c.x[3]],
            covariance: cov,
            turn_rate_rad_s: w,
            turn_probability: c.turn_probability,
            turn,
            address: self.address,
            mode_3a: self.mode_3a,
            callsign: self.callsign,
            height_m: self.height.map(|h| h.1),
            vertical_rate_mps: self.vertical_rate_mps,
            sensors: self
                .sensors
                .iter()
                .map(|(id, (t, radar))| (*id, (t_s - t).max(0.0), *radar))
                .collect(),
            updates: self.updates,
            last_update_s: self.last_update_s,
            created_s: self.created_s,
            confirmed: self.confirmed(),
        }
    }
}

impl Tracker {
    /// An empty tracker.
    pub fn new(p: TrackerParams) -> Self {
        Tracker {
            p,
            tracks: BTreeMap::new(),
            by_address: HashMap::new(),
            by_mode_3a: HashMap::new(),
            next_number: 1,
            newest_s: f64::NEG_INFINITY,
            stats: TrackerStats::default(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &TrackerParams {
        &self.p
    }

    /// Counters so far.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// Tracks alive (tentative included).
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    /// Whether there is no track.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// Newest time of measurement seen, s.
    pub fn newest_s(&self) -> f64 {
        self.newest_s
    }

    fn distance2(&self, n: u16, m: &Measurement) -> f64 {
        self.tracks.get(&n).map_or(f64::INFINITY, |t| {
            let c = t.imm.predicted(m.t_s, &self.p.imm);
            imm::mahalanobis2(&c, m.position, &m.covariance_m2)
        })
    }

    /// The candidate nearest to `m` within `limit` (squared Mahalanobis distance).
    fn nearest(&self, candidates: &[u16], m: &Measurement, limit: f64) -> Option<u16> {
        let mut best: Option<(f64, u16)> = None;
        for &n in candidates {
            let d = self.distance2(n, m);
            if d <= limit && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, n));
            }
        }
        best.map(|b| b.1)
    }

    /// The tracks with Mode 3/A `code` that `keep` keeps.
    fn with_code(&self, code: u16, keep: impl Fn(&SystemTrack) -> bool) -> Vec<u16> {
        self.by_mode_3a
            .get(&code)
            .into_iter()
            .flatten()
            .copied()
            .filter(|n| self.tracks.get(n).is_some_and(&keep))
            .collect()
    }

    fn assign(&mut self, m: &Measurement) -> Option<u16> {
        let (p, gate) = (self.p, self.p.gate_chi2);
        if let Some(a) = m.address {
            if let Some(&n) = self.by_address.get(&a) {
                self.stats.by_address += 1;
                return Some(n);
            }
            // a track without an address that has this aircraft's code
            let code = m.mode_3a?;
            let cands = self.with_code(code, |t| t.address.is_none());
            if let Some(n) = self.nearest(&cands, m, gate) {
                if let Some(t) = self.tracks.get_mut(&n) {
                    t.address = Some(a);
                }
                self.by_address.insert(a, n);
                self.stats.by_mode_3a += 1;
                return Some(n);
            }
            // an established track with another address, this code and this position: the
            // address is garbled (two aircraft with one code inside one gate are rarer)
            let cands = self.with_code(code, |t| t.established(&p));
            let n = self.nearest(&cands, m, gate)?;
            self.stats.address_mismatch += 1;
            return Some(n);
        }
        if let Some(code) = m.mode_3a {
            let n = self
                .nearest(&self.with_code(code, |_| true), m, gate)
                .or_else(|| {
                    // outside every gate, but within the restart distance of an established track
                    // with its code: that track's (an outlier, or the track is wrong), not a new
                    // aircraft — a jumped plot would otherwise start a track that takes the
                    // aircraft's next plots
                    self.nearest(
                        &self.with_code(code, |t| t.established(&p)),
                        m,
                        p.restart_chi2,
                    )
                });
            if n.is_some() {
                self.stats.by_mode_3a += 1;
            }
            return n;
        }
        let cands: Vec<u16> = self.tracks.keys().copied().collect();
        let n = self.nearest(&cands, m, gate);
        if n.is_some() {
            self.stats.by_gate += 1;
        }
        n
    }

    fn new_number(&mut self) -> u16 {
        // unique among live tracks; 65 535 live tracks cannot happen before memory does
        loop {
            let n = self.next_number;
            self.next_number = if n == u16::MAX { 1 } else { n + 1 };
            if !self.tracks.contains_key(&n) {
                return n;
            }
        }
    }

    fn index_code(&mut self, n: u16, old: Option<u16>, new: Option<u16>) {
        if old == new {
            return;
        }
        if let Some(o) = old
            && let Some(v) = self.by_mode_3a.get_mut(&o)
        {
            v.retain(|x| *x != n);
            if v.is_empty() {
                self.by_mode_3a.remove(&o);
            }
        }
        if let Some(c) = new {
            self.by_mode_3a.entry(c).or_default().push(n);
        }
    }

    /// Takes one report.
    pub fn push(&mut self, m: &Measurement) -> Outcome {
        if !m.is_finite() {
            self.stats.invalid += 1;
            return Outcome::Invalid;
        }
        self.stats.reports += 1;
        self.newest_s = self.newest_s.max(m.t_s);
        let Some(n) = self.assign(m) else {
            return self.start(m);
        };
        let p = self.p;
        let Some(t) = self.tracks.get_mut(&n) else {
            return self.start(m);
        };
        // one prediction for the position's and the velocity's tests
        let predicted = t.imm.predicted(m.t_s, &p.imm);
        let d2 = imm::mahalanobis2(&predicted, m.position, &m.covariance_m2);
        // a report far outside its track by address restarts the track's estimate there;
        // so does an outlier of a young track (fewer than `young_updates` updates): one of
        // its few reports is wrong, and it would otherwise carry that error — an EHS track
        // knows its velocity from its first plot, so a plot jumped by 1 NM among its first
        // held it 1.7 km off for five minutes, its radar's good plots left out as outliers.
        // If the report was the wrong one, the next restarts it again.
        let young = m.address.is_some()
            && d2 > p.outlier_chi2
            && t.updates < u64::from(p.young_updates)
            && m.t_s >= t.imm.t_s;
        let restart = young || (m.address.is_some() && d2 > p.restart_chi2);
        // (in sequence only: a late report is not compared with the newest estimate)
        if !young
            && d2 > p.outlier_chi2
            && m.t_s >= t.imm.t_s
            && t.established(&p)
            && t.outliers_in_row + 1 < p.outlier_run
        {
            t.outliers_in_row += 1;
            self.stats.outliers += 1;
            return Outcome::Outlier(n);
        }
        t.outliers_in_row = 0;
        let mut m = *m;
        if let Some(v) = &m.velocity {
            if imm::velocity_mahalanobis2(&predicted, v) > p.ehs_gate_chi2 {
                m.velocity = None;
                self.stats.ehs_rejected += 1;
            } else {
                self.stats.ehs_used += 1;
            }
        }
        let m = &m;
        if restart && m.t_s >= t.imm.t_s {
            t.imm = Imm::new(
                m.t_s,
                m.position,
                &m.covariance_m2,
                initial_velocity(m),
                p.init_sigma_speed_mps,
                &p.imm,
            );
            t.history.clear();
            t.history.push_back(Update {
                m: *m,
                before: None,
            });
            t.last_update_s = m.t_s;
            if young {
                t.updates = 1;
            }
            self.stats.restarts += 1;
            return Outcome::Updated(n);
        }
        let was_confirmed = t.confirmed();
        let old_code = t.mode_3a;
        let r = t.apply(m, &p);
        if !t.confirmed() && t.ready(&p) {
            t.confirmed = true;
        }
        let now_confirmed = t.confirmed();
        let new_code = t.mode_3a;
        self.index_code(n, old_code, new_code);
        if now_confirmed && !was_confirmed {
            self.stats.confirmed += 1;
        }
        match r {
            Ok(false) => Outcome::Updated(n),
            Ok(true) => {
                self.stats.reprocessed += 1;
                Outcome::Reprocessed(n)
            }
            Err(()) => {
                self.stats.too_late += 1;
                Outcome::TooLate
            }
        }
    }

    fn start(&mut self, m: &Measurement) -> Outcome {
        let n = self.new_number();
        let velocity = initial_velocity(m);
        if velocity.is_some() {
            self.stats.ehs_used += 1;
        }
        let imm = Imm::new(
            m.t_s,
            m.position,
            &m.covariance_m2,
            velocity,
            self.p.init_sigma_speed_mps,
            &self.p.imm,
        );
        let mut history = VecDeque::new();
        history.push_back(Update {
            m: *m,
            before: None,
        });
        let mut t = SystemTrack {
            number: n,
            imm,
            history,
            address: m.address,
            mode_3a: m.mode_3a,
            callsign: m.callsign,
            height: Some((m.t_s, m.height_m)),
            vertical_rate_mps: 0.0,
            sensors: [(m.sensor, (m.t_s, m.radar))].into(),
            updates: 1,
            confirmed: false,
            created_s: m.t_s,
            last_update_s: m.t_s,
            outliers_in_row: 0,
        };
        if let Some(a) = m.address {
            self.by_address.insert(a, n);
        }
        if t.ready(&self.p) {
            t.confirmed = true;
            self.stats.confirmed += 1;
        }
        self.tracks.insert(n, t);
        self.index_code(n, None, m.mode_3a);
        self.stats.started += 1;
        self.stats.peak_tracks = self.stats.peak_tracks.max(self.tracks.len() as u64);
        Outcome::Started(n)
    }

    /// Deletes the tracks that have not been updated for their timeout before `now_s`;
    /// returns their numbers.
    pub fn prune(&mut self, now_s: f64) -> Vec<u16> {
        let p = self.p;
        let gone: Vec<u16> = self
            .tracks
            .values()
            .filter(|t| {
                let limit = if t.established(&p) {
                    p.coast_s
                } else {
                    p.tentative_timeout_s
                };
                now_s - t.last_update_s > limit
            })
            .map(|t| t.number)
            .collect();
        for n in &gone {
            if let Some(t) = self.tracks.remove(n) {
                if let Some(a) = t.address
                    && self.by_address.get(&a) == Some(n)
                {
                    self.by_address.remove(&a);
                }
                self.index_code(*n, t.mode_3a, None);
                self.stats.deleted += 1;
            }
        }
        gone
    }

    /// Every confirmed track, predicted to `t_s`, by track number.
    pub fn snapshot(&self, t_s: f64) -> Vec<TrackState> {
        self.tracks
            .values()
            .filter(|t| t.confirmed())
            .map(|t| t.state(t_s, &self.p))
            .collect()
    }

    /// One track's state at its last update.
    pub fn track(&self, n: u16) -> Option<TrackState> {
        self.tracks.get(&n).map(|t| t.state(t.imm.t_s, &self.p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::imm::VelocityObs;

    fn m(t: f64, x: f64, y: f64, address: Option<u32>, code: Option<u16>) -> Measurement {
        Measurement {
            t_s: t,
            sensor: DataSourceId { sac: 0, sic: 1 },
            address,
            mode_3a: code,
            callsign: None,
            position: [x, y],
            covariance_m2: [[2500.0, 0.0], [0.0, 2500.0]],
            height_m: 10_000.0,
            radar: true,
            velocity: None,
        }
    }

    /// A tracker that has seen one aircraft fly east at 200 m/s along y = 0, a plot every
    /// 4 s for 36 s, with `address` and `code`.
    fn flying_east(address: Option<u32>, code: Option<u16>) -> Tracker {
        let mut t = Tracker::new(TrackerParams::default());
        for k in 0..10 {
            let s = k as f64 * 4.0;
            t.push(&m(s, 200.0 * s, 0.0, address, code));
        }
        t
    }

    #[test]
    fn an_ehs_ground_vector_becomes_a_plane_velocity_with_its_age_and_errors() {
        use crate::geo::{Geodetic, PlanePoint, SystemPlane};
        let plane = SystemPlane::new(Geodetic::from_degrees(44.3, 5.4, 0.0));
        let at = PlanePoint { x_m: 0.0, y_m: 0.0 };
        let p = TrackerParams::default();
        let (gs, trk, h) = (230.0, 60f64.to_radians(), 10_000.0);
        // straight: the plane velocity at the reference point is the ground vector scaled to
        // the ellipsoid (the plane projects latitude and longitude)
        let v = ehs_velocity(&plane, &at, h, gs, trk, Some(0.0), &p).unwrap();
        let speed = v.velocity_mps[0].hypot(v.velocity_mps[1]);
        let r = crate::geo::meridian_radius_m(44.3f64.to_radians());
        assert!((speed - gs * r / (r + h)).abs() < 0.05, "{speed}");
        let dir = v.velocity_mps[0].atan2(v.velocity_mps[1]);
        assert!((dir - trk).abs() < 1e-4, "{}", dir.to_degrees());
        // along track σ 1 m/s, across gs · 0.3° = 1.2 m/s: the covariance's axes
        let c = v.covariance;
        let along = [trk.sin(), trk.cos()];
        let across = [trk.cos(), -trk.sin()];
        let q = |u: [f64; 2]| {
            u[0] * (c[0][0] * u[0] + c[0][1] * u[1]) + u[1] * (c[1][0] * u[0] + c[1][1] * u[1])
        };
        assert!((q(along) - 1.0).abs() < 1e-9);
        assert!((q(across) - (gs * 0.3f64.to_radians()).powi(2)).abs() < 1e-9);
        assert_eq!(v.turn_rate, Some((0.0, 0.1f64.to_radians().powi(2))));
        // turning right at 3 °/s: the register is 0.85 s old, the track has moved on by
        // 2.55°, and the age's spread widens the covariance across track
        let w = 3f64.to_radians();
        let t = ehs_velocity(&plane, &at, h, gs, trk, Some(w), &p).unwrap();
        let dir = t.velocity_mps[0].atan2(t.velocity_mps[1]);
        assert!((dir - trk - w * 0.85).abs() < 1e-4, "{}", dir.to_degrees());
        let c = t.covariance;
        assert!(c[0][0] + c[1][1] > 1.0 + (gs * w * 0.4).powi(2));
        // off, or not numbers: none
        let off = TrackerParams { ehs: false, ..p };
        assert!(ehs_velocity(&plane, &at, h, gs, trk, None, &off).is_none());
        assert!(ehs_velocity(&plane, &at, h, f64::NAN, trk, None, &p).is_none());
        assert!(ehs_velocity(&plane, &at, h, -1.0, trk, None, &p).is_none());
    }

    /// An EHS track of two radars — a far one (σ 300 m, a plot every 4 s) and a near one
    /// (σ 30 m, every 8 s) whose first plot jumped by 1 NM: that plot, the track's second,
    /// pulls the young track to itself, the near radar's good plots are then outliers and
    /// the far radar's plots, inside the gate, reset the outlier run, so the track stays off
    /// (1.7 km on the faulty thesis feed). Restarted at the outlier it is on the aircraft.
    #[test]
    fn a_young_track_restarts_at_an_outlier_instead_of_carrying_it() {
        let run = |young_updates: u32| {
            let p = TrackerParams {
                young_updates,
                ..TrackerParams::default()
            };
            let mut t = Tracker::new(p);
            let v = VelocityObs {
                velocity_mps: [200.0, 0.0],
                covariance: [[1.0, 0.0], [0.0, 1.5]],
                turn_rate: Some((0.0, 0.1f64.to_radians().powi(2))),
            };
            let mut plots = Vec::new();
            for k in 0..40 {
                plots.push((4.0 * k as f64, 300.0, 1, 0.0));
            }
            for k in 0..20 {
                let jump = if k == 0 { 1852.0 } else { 0.0 };
                plots.push((2.5 + 8.0 * k as f64, 30.0, 2, jump));
            }
            plots.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (ts, sigma, sic, jump) in plots {
                let mut r = m(ts, 200.0 * ts, jump, Some(0xABC), Some(0o1234));
                r.sensor = DataSourceId { sac: 0, sic };
                r.covariance_m2 = [[sigma * sigma, 0.0], [0.0, sigma * sigma]];
                r.velocity = Some(v);
                t.push(&r);
            }
            let s = t.snapshot(156.0);
            assert_eq!(s.len(), 1);
            (s[0].position_m[0] - 200.0 * 156.0).hypot(s[0].position_m[1])
        };
        let (with, without) = (run(5), run(0));
        eprintln!("{with:.0} m off with young restarts, {without:.0} m without");
        assert!(with < 30.0, "{with:.0} m off after a young restart");
        assert!(without > 300.0, "{without:.0} m off without it");
    }

    #[test]
    fn association_by_address_code_and_gate() {
        let mut t = Tracker::new(TrackerParams::default());
        // two aircraft 20 km apart flying east at 200 m/s: one Mode S, one Mode 3/A only
        for k in 0..10 {
            let s = k as f64 * 4.0;
            t.push(&m(s, 200.0 * s, 0.0, Some(0xABCDEF), Some(0o1234)));
            t.push(&m(s + 0.1, 200.0 * s, 20_000.0, None, Some(0o4321)));
        }
        assert_eq!(t.len(), 2);
        // a primary-only plot near the second one joins it by gate
        let o = t.push(&m(40.0, 8_000.0, 20_050.0, None, None));
        assert!(matches!(o, Outcome::Updated(2)), "{o:?}");
        // a Mode 3/A-only plot with the first one's code joins the Mode S track
        let o = t.push(&m(41.0, 8_200.0, 30.0, None, Some(0o1234)));
        assert!(matches!(o, Outcome::Updated(1)), "{o:?}");
        // a primary plot far from both starts a tentative track, deleted after its timeout
        let o = t.push(&m(42.0, 100_000.0, 100_000.0, None, None));
        assert_eq!(o, Outcome::Started(3));
        assert_eq!(t.snapshot(42.0).len(), 2, "tentative track not output");
        assert_eq!(t.prune(42.0 + 21.0), vec![3]);
        // the Mode 3/A track takes an address when one comes with its code
        let o = t.push(&m(44.0, 8_800.0, 20_000.0, Some(0x111111), Some(0o4321)));
        assert_eq!(o, Outcome::Updated(2));
        let s = t.track(2).unwrap();
        assert_eq!(s.address, Some(0x111111));
        let st = t.stats();
        assert_eq!((st.by_gate, st.started), (1, 3));
    }

    #[test]
    fn an_isolated_jump_is_not_used_and_a_lasting_one_is() {
        // a Mode S aircraft flying east at 200 m/s, a plot every 4 s
        let mut t = flying_east(Some(0xABCDEF), None);
        let before = t.track(1).unwrap();
        // one plot 1 NM off in range: an outlier, the track keeps its estimate
        let o = t.push(&m(40.0, 8_000.0, 1_852.0, Some(0xABCDEF), None));
        assert_eq!(o, Outcome::Outlier(1));
        let after = t.track(1).unwrap();
        assert_eq!(before.position_m, after.position_m);
        // the next good plot is used
        let o = t.push(&m(44.0, 8_800.0, 0.0, Some(0xABCDEF), None));
        assert_eq!(o, Outcome::Updated(1));
        // the aircraft is really elsewhere: two outliers, then the third report is used
        for (k, want) in [(0, Outcome::Outlier(1)), (1, Outcome::Outlier(1))] {
            let s = 48.0 + 4.0 * k as f64;
            assert_eq!(
                t.push(&m(s, 200.0 * s, 5_000.0, Some(0xABCDEF), None)),
                want
            );
        }
        assert_eq!(
            t.push(&m(56.0, 11_200.0, 5_000.0, Some(0xABCDEF), None)),
            Outcome::Updated(1)
        );
        assert_eq!(t.stats().outliers, 3);
        // the track has gone over to where the aircraft now is
        let y = t.track(1).unwrap().position_m[1];
        assert!(y > 2_500.0, "{y}");
    }

    #[test]
    fn a_jumped_mode_3a_plot_is_an_outlier_not_a_new_track() {
        // a radar-only aircraft (Mode 3/A, no address)
        let mut t = flying_east(None, Some(0o1541));
        // 1 NM off: outside the gate, inside the restart distance of its code's track
        let o = t.push(&m(40.0, 8_000.0, 1_852.0, None, Some(0o1541)));
        assert_eq!(o, Outcome::Outlier(1));
        assert_eq!(t.len(), 1);
        // another code there is another aircraft
        let o = t.push(&m(40.5, 8_100.0, 1_852.0, None, Some(0o7000)));
        assert_eq!(o, Outcome::Started(2));
    }

    #[test]
    fn a_garbled_address_joins_the_track_of_its_code_and_position() {
        let mut t = flying_east(Some(0xABCDEF), Some(0o1234));
        // an address no aircraft has, with the aircraft's code and position
        let o = t.push(&m(40.0, 8_000.0, 20.0, Some(0x123456), Some(0o1234)));
        assert_eq!(o, Outcome::Updated(1));
        assert_eq!(t.len(), 1);
        assert_eq!(t.track(1).unwrap().address, Some(0xABCDEF));
        assert_eq!(t.stats().address_mismatch, 1);
        // far from it, the same report starts a track of its own
        let o = t.push(&m(44.0, 8_800.0, 50_000.0, Some(0x123456), Some(0o1234)));
        assert_eq!(o, Outcome::Started(2));
    }

    #[test]
    fn late_reports_are_reprocessed_to_the_same_estimate() {
        let p = TrackerParams::default();
        let mut in_order = Tracker::new(p);
        let mut shuffled = Tracker::new(p);
        let ms: Vec<Measurement> = (0..60)
            .map(|k| {
                let s = k as f64 * 0.7;
                m(s, 220.0 * s + (k % 3) as f64 * 20.0, 5.0 * s, Some(1), None)
            })
            .collect();
        for x in &ms {
            in_order.push(x);
        }
        // swap neighbours pairwise: every second report arrives late
        let mut order: Vec<usize> = (0..60).collect();
        for k in (1..59).step_by(2) {
            order.swap(k, k + 1);
        }
        let mut reprocessed = 0;
        for &k in &order {
            if let Outcome::Reprocessed(_) = shuffled.push(&ms[k]) {
                reprocessed += 1;
            }
        }
        assert!(reprocessed >= 29);
        let (a, b) = (in_order.track(1).unwrap(), shuffled.track(1).unwrap());
        for i in 0..2 {
            assert!((a.position_m[i] - b.position_m[i]).abs() < 1e-6);
            assert!((a.velocity_mps[i] - b.velocity_mps[i]).abs() < 1e-6);
        }
        // older than the window: skipped and counted
        let o = shuffled.push(&m(1.0, 220.0, 5.0, Some(1), None));
        assert_eq!(o, Outcome::TooLate);
        assert_eq!(shuffled.stats().too_late, 1);
    }

    #[test]
    fn a_track_is_confirmed_once_its_velocity_is_known() {
        // a radar-only aircraft seen every 4 s with σ 100 m, flying east at 200 m/s
        let mut t = Tracker::new(TrackerParams::default());
        let radar = |k: u32| Measurement {
            covariance_m2: [[1e4, 0.0], [0.0, 1e4]],
            ..m(
                f64::from(k) * 4.0,
                800.0 * f64::from(k),
                0.0,
                None,
                Some(0o1234),
            )
        };
        t.push(&radar(0));
        t.push(&radar(1));
        // two plots give a velocity to ±35 m/s: not a track to publish yet
        assert_eq!(t.snapshot(4.0).len(), 0);
        assert_eq!(t.stats().confirmed, 0);
        let mut at = None;
        for k in 2..10 {
            t.push(&radar(k));
            if at.is_none() && t.stats().confirmed == 1 {
                at = Some(k + 1);
            }
        }
        let plots = at.expect("confirmed within ten plots");
        assert!((3..=6).contains(&plots), "confirmed after {plots} plots");
        // it stays confirmed however its velocity σ moves after
        assert_eq!(t.snapshot(40.0).len(), 1);
        // an ADS-B track (σ 10 m, 1 s) is confirmed at its second report, as before; and
        // without the velocity condition the radar track is too
        for (sigma_m, dt, p) in [
            (10.0, 1.0, TrackerParams::default()),
            (
                100.0,
                4.0,
                TrackerParams {
                    confirm_sigma_speed_mps: f64::INFINITY,
                    ..TrackerParams::default()
                },
            ),
        ] {
            let mut t = Tracker::new(p);
            for k in 0..2 {
                let s = f64::from(k) * dt;
                t.push(&Measurement {
                    covariance_m2: [[sigma_m * sigma_m, 0.0], [0.0, sigma_m * sigma_m]],
                    ..m(s, 200.0 * s, 0.0, Some(0xABCDEF), None)
                });
            }
            assert_eq!(t.stats().confirmed, 1, "σ {sigma_m} m every {dt} s");
        }
    }

    #[test]
    fn numbers_wrap_and_stay_unique() {
        let mut t = Tracker::new(TrackerParams::default());
        t.next_number = u16::MAX;
        t.push(&m(0.0, 0.0, 0.0, Some(1), None));
        t.push(&m(0.0, 1e6, 0.0, Some(2), None));
        let mut ns: Vec<u16> = t.tracks.keys().copied().collect();
        ns.sort();
        assert_eq!(ns, vec![1, u16::MAX]);
        let bad = m(f64::NAN, 0.0, 0.0, Some(3), None);
        assert_eq!(t.push(&bad), Outcome::Invalid);
    }
}
