//! System tracks against simulated truth: accuracy (horizontal RMS and 95th percentile,
//! along/cross track, straight flight and turns, velocity), continuity (share of each
//! aircraft's time in coverage held by a confirmed track, tracks per aircraft, swaps) and
//! false tracks.
//!
//! A track is given to the truth aircraft nearest its position within
//! [`TrackScoreParams::assign_m`] at each output time (first trying the aircraft whose
//! address or Mode 3/A code the track carries) — so identity mistakes show as swaps rather
//! than being hidden by the identity itself. An aircraft's time in coverage runs from its
//! first report to its last; coverage is the share of the output instants in it at which a
//! confirmed track is on the aircraft. Memory is per live aircraft and track, not per
//! output instant.

use std::collections::{BTreeSet, HashMap};

use super::{EvalParams, to_plane};
use crate::geo::SystemPlane;
pub use crate::results::{PositionStats, TrackScore};
use crate::sim::truth::Truth;
use crate::track::{Measurement, TrackState};

/// Settings of the track scoring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackScoreParams {
    /// Straight/turn split.
    pub eval: EvalParams,
    /// A track more than this far from every aircraft is on none, m.
    pub assign_m: f64,
    /// Output period the snapshots come at, s.
    pub period_s: f64,
}

impl Default for TrackScoreParams {
    fn default() -> Self {
        TrackScoreParams {
            eval: EvalParams::default(),
            assign_m: 1_000.0,
            period_s: 1.0,
        }
    }
}

#[derive(Debug, Clone, Default)]
struct Acc {
    n: u64,
    sh: f64,
    sa: f64,
    sc: f64,
    ma: f64,
    sv: f64,
    nv: u64,
    hist: Vec<u32>,
}

impl Acc {
    fn add(&mut self, along: f64, cross: f64, dv2: f64) {
        self.n += 1;
        let h2 = along * along + cross * cross;
        self.sh += h2;
        self.sa += along * along;
        self.sc += cross * cross;
        self.ma += along;
        if dv2.is_finite() {
            self.sv += dv2;
            self.nv += 1;
        }
        let bin = (h2.sqrt() as usize).min(100_000);
        if self.hist.len() <= bin {
            self.hist.resize(bin + 1, 0);
        }
        self.hist[bin] += 1;
    }

    fn stats(&self) -> PositionStats {
        if self.n == 0 {
            return PositionStats::default();
        }
        let n = self.n as f64;
        let target = (0.95 * n).ceil() as u64;
        let mut seen = 0u64;
        let mut p95 = 0.0;
        for (b, c) in self.hist.iter().enumerate() {
            seen += u64::from(*c);
            if seen >= target {
                p95 = b as f64 + 1.0;
                break;
            }
        }
        PositionStats {
            n: self.n,
            rms_horizontal_m: (self.sh / n).sqrt(),
            p95_horizontal_m: p95,
            rms_along_m: (self.sa / n).sqrt(),
            rms_cross_m: (self.sc / n).sqrt(),
            mean_along_m: self.ma / n,
            rms_velocity_mps: if self.nv > 0 {
                (self.sv / self.nv as f64).sqrt()
            } else {
                f64::NAN
            },
        }
    }
}

#[derive(Debug, Clone, Default)]
struct Aircraft {
    first_s: f64,
    last_s: f64,
    covered: u64,
    /// Covered instants after the last report seen so far (dropped if no report follows).
    tail: Vec<f64>,
    tracks: BTreeSet<(u16, u64)>,
    corrected_s: Option<f64>,
}

/// Scores system tracks snapshot by snapshot.
#[derive(Debug, Clone)]
pub struct TrackScorer<'a> {
    truth: &'a Truth,
    tplane: SystemPlane,
    plane: SystemPlane,
    dt: f64,
    p: TrackScoreParams,
    by_address: HashMap<u32, usize>,
    by_code: HashMap<u16, Vec<usize>>,
    aircraft: HashMap<usize, Aircraft>,
    /// (number, creation time bits) → aircraft last on, and whether it was ever on one
    assigned: HashMap<(u16, u64), Option<usize>>,
    swaps: u64,
    duplicates: u64,
    false_gone: u64,
    acc: [Acc; 6],
}

impl<'a> TrackScorer<'a> {
    /// A scorer against `truth` for tracks in `plane`.
    pub fn new(truth: &'a Truth, plane: &SystemPlane, p: TrackScoreParams) -> Self {
        let mut by_address = HashMap::new();
        let mut by_code: HashMap<u16, Vec<usize>> = HashMap::new();
        for (i, a) in truth.aircraft.iter().enumerate() {
            if let Some(ad) = a.address {
                by_address.insert(ad, i);
            }
            if let Ok(c) = u16::from_str_radix(&a.info.mode_3a, 8) {
                by_code.entry(c).or_default().push(i);
            }
        }
        TrackScorer {
            truth,
            tplane: truth.plane(),
            plane: *plane,
            dt: truth.mean_radar_time_offset_s(),
            p,
            by_address,
            by_code,
            aircraft: HashMap::new(),
            assigned: HashMap::new(),
            swaps: 0,
            duplicates: 0,
            false_gone: 0,
            acc: Default::default(),
        }
    }

    fn identify(&self, address: Option<u32>, code: Option<u16>, t_s: f64) -> Option<usize> {
        if let Some(a) = address {
            return self.by_address.get(&a).copied();
        }
        let c = code?;
        // the aircraft with this code flying at that time (codes are reused)
        self.by_code.get(&c)?.iter().copied().find(|&i| {
            let tr = &self.truth.aircraft[i].trajectory;
            (tr.start_s()..=tr.end_s()).contains(&(t_s - self.dt))
        })
    }

    /// A report seen: extends its aircraft's time in coverage. `corrected`: an ADS-B
    /// report that came with its UL applied.
    pub fn on_report(&mut self, m: &Measurement, corrected: bool) {
        let Some(i) = self.identify(m.address, m.mode_3a, m.t_s) else {
            return;
        };
        let a = self.aircraft.entry(i).or_insert_with(|| Aircraft {
            first_s: m.t_s,
            last_s: m.t_s,
            ..Default::default()
        });
        a.first_s = a.first_s.min(m.t_s);
        if corrected && !m.radar && a.corrected_s.is_none() {
            a.corrected_s = Some(m.t_s);
        }
        if m.t_s > a.last_s {
            a.last_s = m.t_s;
            let last = a.last_s;
            let before = a.tail.len();
            a.tail.retain(|t| *t > last);
            a.covered += (before - a.tail.len()) as u64;
        }
    }

    fn nearest(&self, t: &TrackState) -> Option<(usize, f64)> {
        let at = t.t_s - self.dt;
        let dist = |i: usize| {
            let st = self.truth.aircraft[i].trajectory.state(at)?;
            let tp = to_plane(&self.tplane, &self.plane, &st.position);
            Some((t.position_m[0] - tp.x_m).hypot(t.position_m[1] - tp.y_m))
        };
        if let Some(i) = self.identify(t.address, t.mode_3a, t.t_s) {
            match dist(i) {
                Some(d) if d <= self.p.assign_m => return Some((i, d)),
                // the aircraft the track names has no truth then (its flight has ended
                // and the track coasts): the track is on no other aircraft
                None => return None,
                Some(_) => {}
            }
        }
        let mut best: Option<(usize, f64)> = None;
        for &i in self.aircraft.keys() {
            if let Some(d) = dist(i)
                && d <= self.p.assign_m
                && best.is_none_or(|b| d < b.1)
            {
                best = Some((i, d));
            }
        }
        best
    }

    /// The confirmed tracks at one output instant (each scored at its own time `t_s`,
    /// counted for coverage at the instant).
    pub fn on_snapshot(&mut self, t_s: f64, tracks: &[TrackState]) {
        let mut on: HashMap<usize, u32> = HashMap::new();
        for t in tracks.iter().filter(|t| t.confirmed) {
            let id = (t.number, t.created_s.to_bits());
            let hit = self.nearest(t);
            let prev = self.assigned.entry(id).or_insert(None);
            let Some((i, _)) = hit else {
                continue;
            };
            if prev.is_some_and(|p| p != i) {
                self.swaps += 1;
            }
            *prev = Some(i);
            *on.entry(i).or_default() += 1;
            if let Some(a) = self.aircraft.get_mut(&i) {
                a.tracks.insert(id);
            }
            let Some(st) = self.truth.aircraft[i].trajectory.state(t.t_s - self.dt) else {
                continue;
            };
            let tp = to_plane(&self.tplane, &self.plane, &st.position);
            let (ex, ey) = (t.position_m[0] - tp.x_m, t.position_m[1] - tp.y_m);
            let (along, cross) = crate::estimate::cv::to_along_cross(st.track_rad, ex, ey);
            let dv2 =
                (t.velocity_mps[0] - st.vx_mps).powi(2) + (t.velocity_mps[1] - st.vy_mps).powi(2);
            let part = usize::from(st.turn_rate_rad_s.abs() > self.p.eval.turn_threshold_rad_s);
            self.acc[part].add(along, cross, dv2);
            self.acc[2].add(along, cross, dv2);
            let kind = if self.truth.aircraft[i].info.adsb {
                3
            } else {
                4
            };
            self.acc[kind].add(along, cross, dv2);
            if self
                .aircraft
                .get(&i)
                .and_then(|a| a.corrected_s)
                .is_some_and(|c| t_s >= c)
            {
                self.acc[5].add(along, cross, dv2);
            }
        }
        for (i, k) in on {
            if k > 1 {
                self.duplicates += 1;
            }
            if let Some(a) = self.aircraft.get_mut(&i)
                && t_s >= a.first_s
            {
                if t_s <= a.last_s {
                    a.covered += 1;
                } else {
                    a.tail.push(t_s);
                }
            }
        }
        // tracks that are gone are of no more use
        if self.assigned.len() > 4 * tracks.len().max(64) {
            let live: BTreeSet<(u16, u64)> = tracks
                .iter()
                .map(|t| (t.number, t.created_s.to_bits()))
                .collect();
            let mut gone_never = 0;
            self.assigned.retain(|k, v| {
                let keep = live.contains(k);
                if !keep && v.is_none() {
                    gone_never += 1;
                }
                keep
            });
            self.false_gone += gone_never;
        }
    }

    /// The score so far.
    pub fn score(&self) -> TrackScore {
        let period = self.p.period_s;
        let mut truth_instants = 0u64;
        let mut covered = 0u64;
        let mut tracks = 0usize;
        for a in self.aircraft.values() {
            let first = (a.first_s / period).ceil();
            let last = (a.last_s / period).floor();
            if last >= first {
                truth_instants += (last - first) as u64 + 1;
            }
            covered += a.covered;
            tracks += a.tracks.len();
        }
        let n = self.aircraft.len() as u64;
        TrackScore {
            straight: self.acc[0].stats(),
            turn: self.acc[1].stats(),
            all: self.acc[2].stats(),
            with_adsb: self.acc[3].stats(),
            radar_only: self.acc[4].stats(),
            adsb_corrected: self.acc[5].stats(),
            aircraft: n,
            truth_instants,
            covered_instants: covered.min(truth_instants),
            coverage: if truth_instants > 0 {
                covered.min(truth_instants) as f64 / truth_instants as f64
            } else {
                0.0
            },
            tracks_per_aircraft: if n > 0 { tracks as f64 / n as f64 } else { 0.0 },
            swaps: self.swaps,
            false_tracks: self.false_gone
                + self.assigned.values().filter(|v| v.is_none()).count() as u64,
            duplicate_instants: self.duplicates,
        }
    }
}

/// A system track read from a CAT062 record (another SDPS's output, to score against truth):
/// position from I105 (WGS-84) projected into `plane`, else I100 as given; velocity I185;
/// time I070 placed on the day nearest `near_s`. None without a track number, a time or a
/// position.
pub fn track_from_cat062(
    r: &survfuse_asterix::cat062::Cat062Record,
    plane: &SystemPlane,
    near_s: f64,
) -> Option<TrackState> {
    let number = r.i040?.track_number;
    let tod = r.i070?.time_of_day_s;
    let day = ((near_s - tod) / 86_400.0).round();
    let t_s = tod + day * 86_400.0;
    let position_m = match (r.i105, r.i100) {
        (Some(g), _) => {
            let p = plane.project(&crate::geo::Geodetic {
                lat_rad: g.lat_deg.to_radians(),
                lon_rad: g.lon_deg.to_radians(),
                height_m: 0.0,
            });
            [p.x_m, p.y_m]
        }
        (None, Some(c)) => [c.x_m, c.y_m],
        (None, None) => return None,
    };
    let velocity_mps = r.i185.map_or([f64::NAN; 2], |v| [v.vx_mps, v.vy_mps]);
    Some(TrackState {
        number,
        t_s,
        position_m,
        velocity_mps,
        covariance: [0.0; 16],
        turn_rate_rad_s: 0.0,
        turn_probability: 0.0,
        turn: crate::track::Turn::Straight,
        address: r.i380.as_ref().and_then(|a| a.address).map(|a| a.0),
        mode_3a: r.i060.map(|m| m.mode_3a.0),
        callsign: r.i380.as_ref().and_then(|a| a.identification),
        height_m: r.i136.map(|h| h.pressure_altitude_m),
        vertical_rate_mps: 0.0,
        sensors: Vec::new(),
        updates: 0,
        last_update_s: t_s,
        // one SDPS track number is one track for the scoring
        created_s: 0.0,
        confirmed: true,
    })
}
