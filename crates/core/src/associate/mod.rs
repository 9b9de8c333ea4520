//! Gross association and segmentation.
//!
//! Gross association ([`Associator`]) puts every report into a target track: by Mode S
//! address when the report has one; otherwise by Mode 3/A code plus a time and position gate,
//! first against the Mode S targets last seen with that code (so that the plots of a legacy
//! radar — CAT001, or Mode 3/A-only CAT048 — join the track of the aircraft's ADS-B and
//! Mode S reports), then against the tracks already holding that code. Reports with neither
//! are counted as unassociated, not dropped silently. A track holds the reports of every
//! sensor.
//!
//! Segmentation ([`segment`]) cuts a track into straight, constant-velocity, constant-level
//! sections where enough radars see the target: the material of the bias estimators.

pub mod segment;

use std::collections::BTreeMap;

use crate::report::Report;

pub use segment::{Segment, SegmentParams};

/// How a track was formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TrackKey {
    /// By Mode S address.
    Address(u32),
    /// By Mode 3/A code and gating; the second number tells apart tracks sharing a code.
    Mode3A(u16, u32),
}

impl std::fmt::Display for TrackKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrackKey::Address(a) => write!(f, "{a:06X}"),
            TrackKey::Mode3A(c, n) => write!(f, "A{c:04o}#{n}"),
        }
    }
}

/// What [`Display`](std::fmt::Display) writes: six hex digits for a Mode S address
/// (`3C65A1`), `A`, four octal digits, `#` and a number for a Mode 3/A track (`A1234#0`).
impl std::str::FromStr for TrackKey {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("'{s}' is not a target (3C65A1 or A1234#0)");
        if let Some(rest) = s.strip_prefix('A')
            && let Some((code, n)) = rest.split_once('#')
        {
            let code = u16::from_str_radix(code, 8).map_err(|_| bad())?;
            if code > 0o7777 {
                return Err(bad());
            }
            return Ok(TrackKey::Mode3A(code, n.parse().map_err(|_| bad())?));
        }
        match u32::from_str_radix(s, 16) {
            Ok(a) if s.len() <= 6 && a <= 0xFF_FFFF => Ok(TrackKey::Address(a)),
            _ => Err(bad()),
        }
    }
}

/// A target track: all reports of one target, every sensor, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The key.
    pub key: TrackKey,
    /// The reports, sorted by time (stable for equal times).
    pub reports: Vec<Report>,
}

/// Parameters of gross association.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssociationParams {
    /// A Mode 3/A report joins a track with the same code if it is within this distance of
    /// the track's predicted position, m …
    pub gate_m: f64,
    /// … plus this much per second since the track's last report (speed uncertainty), m/s.
    pub gate_growth_mps: f64,
    /// A Mode 3/A track not updated for this long is closed, s.
    pub max_gap_s: f64,
}

impl Default for AssociationParams {
    fn default() -> Self {
        AssociationParams {
            gate_m: 3_000.0,
            gate_growth_mps: 60.0,
            max_gap_s: 60.0,
        }
    }
}

/// Counters of association.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct AssociationStats {
    /// Reports put into a track by address.
    pub by_address: u64,
    /// Reports put into a track by Mode 3/A and gating.
    pub by_mode_3a: u64,
    /// Of them, reports without an address put into a Mode S target's track (same code,
    /// within the gate).
    pub by_mode_3a_to_address: u64,
    /// Reports with neither address nor Mode 3/A.
    pub unassociated: u64,
    /// Reports with non-finite values.
    pub not_finite: u64,
}

/// Where a target was last seen and roughly how it moves: what a Mode 3/A report is gated
/// against.
#[derive(Debug, Clone)]
struct Gated {
    last_t: f64,
    last: crate::geo::PlanePoint,
    velocity: [f64; 2],
}

impl Gated {
    fn new(r: &Report) -> Self {
        Gated {
            last_t: r.t_s,
            last: r.position,
            velocity: [0.0, 0.0],
        }
    }

    /// Distance of `r` from the predicted position, if within the gate.
    fn distance(&self, r: &Report, p: &AssociationParams) -> Option<f64> {
        let dt = r.t_s - self.last_t;
        if dt.abs() > p.max_gap_s {
            return None;
        }
        let pred = (
            self.last.x_m + self.velocity[0] * dt,
            self.last.y_m + self.velocity[1] * dt,
        );
        let d = (r.position.x_m - pred.0).hypot(r.position.y_m - pred.1);
        (d <= p.gate_m + p.gate_growth_mps * dt.abs()).then_some(d)
    }

    /// Moves the gate to `r`.
    fn update(&mut self, r: &Report) {
        let dt = r.t_s - self.last_t;
        if dt > 1.0 {
            // a crude velocity for the gate only; the estimators never see it
            let v = [
                (r.position.x_m - self.last.x_m) / dt,
                (r.position.y_m - self.last.y_m) / dt,
            ];
            if v[0].hypot(v[1]) < 400.0 {
                self.velocity = [
                    0.5 * (self.velocity[0] + v[0]),
                    0.5 * (self.velocity[1] + v[1]),
                ];
            }
        }
        if dt >= 0.0 {
            self.last_t = r.t_s;
            self.last = r.position;
        }
    }
}

#[derive(Debug, Clone)]
struct Mode3ATrack {
    index: u32,
    gate: Gated,
}

/// A Mode S target last seen with a Mode 3/A code.
#[derive(Debug, Clone)]
struct AddressByCode {
    address: u32,
    gate: Gated,
}

/// Gross association, fed report by report (any order; tracks are sorted on output).
#[derive(Debug, Clone, Default)]
pub struct Associator {
    params: AssociationParams,
    tracks: BTreeMap<TrackKey, Vec<Report>>,
    last_t: BTreeMap<TrackKey, f64>,
    open_3a: BTreeMap<u16, Vec<Mode3ATrack>>,
    by_code: BTreeMap<u16, Vec<AddressByCode>>,
    next_index: u32,
    /// Counters.
    pub stats: AssociationStats,
}

impl Associator {
    /// An associator with `params`.
    pub fn new(params: AssociationParams) -> Self {
        Associator {
            params,
            ..Default::default()
        }
    }

    /// The key of the track a report joins (updating the Mode 3/A gates), or `None` if it
    /// cannot be associated; counts it either way. The report is not kept.
    pub fn assign(&mut self, r: &Report) -> Option<TrackKey> {
        if !r.is_finite() {
            self.stats.not_finite += 1;
            return None;
        }
        if let Some(a) = r.address {
            self.stats.by_address += 1;
            if let Some(code) = r.mode_3a {
                self.remember_code(a, code, r);
            }
            Some(TrackKey::Address(a))
        } else if let Some(code) = r.mode_3a {
            self.stats.by_mode_3a += 1;
            if let Some(a) = self.address_by_code(code, r) {
                self.stats.by_mode_3a_to_address += 1;
                return Some(TrackKey::Address(a));
            }
            Some(TrackKey::Mode3A(code, self.gate(code, r)))
        } else {
            self.stats.unassociated += 1;
            None
        }
    }

    /// Adds a report; returns the key of the track it joined, or `None` if unassociated.
    pub fn push(&mut self, r: Report) -> Option<TrackKey> {
        let key = self.assign(&r)?;
        self.tracks.entry(key).or_default().push(r);
        let last = self.last_t.entry(key).or_insert(r.t_s);
        *last = last.max(r.t_s);
        Some(key)
    }

    /// Notes that target `address` replies with `code` (bounded: entries idle for longer
    /// than the gap are dropped whenever the code is seen again).
    fn remember_code(&mut self, address: u32, code: u16, r: &Report) {
        let p = self.params;
        let list = self.by_code.entry(code).or_default();
        if let Some(e) = list.iter_mut().find(|e| e.address == address) {
            e.gate.update(r);
            return;
        }
        list.retain(|e| (r.t_s - e.gate.last_t).abs() <= p.max_gap_s);
        list.push(AddressByCode {
            address,
            gate: Gated::new(r),
        });
    }

    /// The Mode S target with `code` nearest to `r` within the gate, if any.
    fn address_by_code(&self, code: u16, r: &Report) -> Option<u32> {
        let p = self.params;
        self.by_code
            .get(&code)?
            .iter()
            .filter_map(|e| e.gate.distance(r, &p).map(|d| (e.address, d)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(a, _)| a)
    }

    fn gate(&mut self, code: u16, r: &Report) -> u32 {
        let p = self.params;
        let candidates = self.open_3a.entry(code).or_default();
        let mut best: Option<(usize, f64)> = None;
        for (i, t) in candidates.iter().enumerate() {
            if let Some(d) = t.gate.distance(r, &p)
                && best.is_none_or(|(_, bd)| d < bd)
            {
                best = Some((i, d));
            }
        }
        match best {
            Some((i, _)) => {
                let t = &mut candidates[i];
                t.gate.update(r);
                t.index
            }
            None => {
                let index = self.next_index;
                self.next_index += 1;
                candidates.retain(|t| (r.t_s - t.gate.last_t).abs() <= p.max_gap_s);
                candidates.push(Mode3ATrack {
                    index,
                    gate: Gated::new(r),
                });
                index
            }
        }
    }

    /// Number of tracks so far.
    pub fn track_count(&self) -> usize {
        self.tracks.len()
    }

    /// Removes and returns the tracks whose last report is older than `before_s` (for
    /// streaming use), sorted.
    pub fn take_idle(&mut self, before_s: f64) -> Vec<Track> {
        let idle: Vec<TrackKey> = self
            .last_t
            .iter()
            .filter(|(_, t)| **t < before_s)
            .map(|(k, _)| *k)
            .collect();
        idle.into_iter()
            .filter_map(|k| {
                self.last_t.remove(&k);
                self.tracks.remove(&k).map(|r| make_track(k, r))
            })
            .collect()
    }

    /// Every track, each sorted by time.
    pub fn finish(self) -> Vec<Track> {
        self.tracks
            .into_iter()
            .map(|(k, r)| make_track(k, r))
            .collect()
    }
}

fn make_track(key: TrackKey, mut reports: Vec<Report>) -> Track {
    reports.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    Track { key, reports }
}

/// Associates a batch of reports.
pub fn associate(
    reports: impl IntoIterator<Item = Report>,
    params: AssociationParams,
) -> (Vec<Track>, AssociationStats) {
    let mut a = Associator::new(params);
    for r in reports {
        a.push(r);
    }
    let stats = a.stats.clone();
    (a.finish(), stats)
}
