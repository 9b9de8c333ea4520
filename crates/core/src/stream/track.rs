//! One open track of the streaming chain: its reports in time order while they are needed,
//! the online straight-section segmenter, and the cutting of the track into pieces for the
//! reference trajectories.
//!
//! The segmenter evaluates the grid times `first + w, first + w + step, …` of the track
//! (the straightness test of [`crate::associate::segment::straight_at`], which looks `w`
//! seconds before and after each grid time) as soon as the watermark says every report up
//! to `t + w` is in. A run of straight grid times is a candidate section; it closes at the
//! first grid time that is not straight (a turn, a level or speed change, a data gap), when
//! it reaches `max_duration_s`, or when the track closes, and is then trimmed, split at
//! gaps and clipped to the common radar coverage as
//! [`crate::associate::segment::sections_in`] says. Reports are dropped once neither the
//! segmenter nor the current piece needs them, so a track holds at most a section's length
//! of reports.

use super::StreamParams;
use crate::associate::TrackKey;
use crate::associate::segment::{Segment, sections_in, straight_at};
use crate::report::Report;

/// A piece of a track: its reports over [t_start, t_end) (the last piece up to the track's
/// last report), handed on for the reference trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackPiece {
    /// The target.
    pub key: TrackKey,
    /// Which track of this target (a target seen again after its track closed gets a new
    /// one).
    pub instance: u64,
    /// Index of the piece within its track.
    pub index: u32,
    /// Start, s.
    pub t_start_s: f64,
    /// End, s.
    pub t_end_s: f64,
    /// Whether it is the track's last piece.
    pub last: bool,
    /// Every report of the piece, time-sorted.
    pub reports: Vec<Report>,
}

/// What an open track hands on.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackOutput {
    /// A straight section, closed.
    Section(Segment),
    /// A piece of the track.
    Piece(TrackPiece),
}

/// A report that came too late to be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Late;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    /// Start of the candidate section (already trimmed by the edge margin at a real start).
    start_s: f64,
    /// Last straight grid time.
    last_s: f64,
}

/// One open track.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenTrack {
    /// The target.
    pub key: TrackKey,
    /// Which track of this target.
    pub instance: u64,
    reports: Vec<Report>,
    /// Time of the latest report, s.
    pub last_s: f64,
    next_grid_s: f64,
    run: Option<Run>,
    sections: u32,
    piece_start_s: f64,
    pieces: u32,
    /// Reports before this time are no longer held (or were never wanted).
    held_from_s: f64,
    /// Reports dropped because they came after the part of the track they belong to was
    /// handed on.
    pub dropped_late: u64,
}

/// Where in `piece_s` a target's piece boundaries lie: whole seconds in `[0, piece_s)`,
/// spread evenly over the targets by a fixed hash of the key (SplitMix64's finaliser), the
/// same in every run and on every machine. With the boundaries at the same instants for
/// every target (multiples of 10 min), each open track handed its piece on at once: on a
/// busy FIR that was every held report copied into about 700 pieces in the same moment,
/// 0.3–0.4 GB more memory in the association and a burst of references downstream.
pub fn piece_phase_s(key: TrackKey, piece_s: f64) -> f64 {
    let k = match key {
        TrackKey::Address(a) => u64::from(a),
        TrackKey::Mode3A(c, n) => (1 << 63) | (u64::from(c) << 32) | u64::from(n),
    };
    let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    let whole = piece_s.floor().max(1.0);
    // the top 53 bits as a fraction in [0, 1)
    ((z >> 11) as f64 / (1u64 << 53) as f64 * whole).floor()
}

impl OpenTrack {
    /// A track opened by its first report. Grid times and piece boundaries are multiples
    /// of the grid step and of the piece length, whatever the first report's time, so that
    /// a report of the track that comes a little after a later one changes nothing. The
    /// piece boundaries are shifted by the target's [`piece_phase_s`], so that the open
    /// tracks do not all hand on their pieces at the same instant.
    pub fn new(key: TrackKey, instance: u64, first: &Report, p: &StreamParams) -> Self {
        let step = p.segments.step_s.max(1e-3);
        let phase = piece_phase_s(key, p.piece_s);
        let piece_start_s = ((first.t_s - phase) / p.piece_s).floor() * p.piece_s + phase;
        OpenTrack {
            key,
            instance,
            reports: vec![*first],
            last_s: first.t_s,
            next_grid_s: ((first.t_s + p.segments.window_s) / step).ceil() * step,
            run: None,
            sections: 0,
            piece_start_s,
            pieces: 0,
            held_from_s: piece_start_s.min(first.t_s - p.lateness_s),
            dropped_late: 0,
        }
    }

    /// Earliest time still held.
    fn keep_from(&self, p: &StreamParams) -> f64 {
        let mut t = (self.next_grid_s - p.segments.window_s).min(self.piece_start_s);
        if let Some(r) = self.run {
            t = t.min(r.start_s);
        }
        t
    }

    /// Adds a report (kept time-sorted; equal times keep their arrival order). A report
    /// older than what the track still holds is refused.
    pub fn insert(&mut self, r: Report) -> Result<(), Late> {
        if r.t_s < self.held_from_s {
            self.dropped_late += 1;
            return Err(Late);
        }
        if self.reports.last().is_none_or(|l| l.t_s <= r.t_s) {
            self.reports.push(r);
        } else {
            let i = self.reports.partition_point(|x| x.t_s <= r.t_s);
            self.reports.insert(i, r);
        }
        self.last_s = self.last_s.max(r.t_s);
        Ok(())
    }

    /// The time the track next has something to do at: a grid time or a piece becoming
    /// ready (the watermark it waits for).
    pub fn due_s(&self, p: &StreamParams) -> f64 {
        let grid = self.next_grid_s + p.segments.window_s + p.lateness_s;
        grid.min(self.piece_due_s(p))
    }

    /// When the current piece is handed on: once the segmenter has looked past its end, so
    /// that the sections inside it come first.
    fn piece_due_s(&self, p: &StreamParams) -> f64 {
        self.piece_start_s + p.piece_s + p.segments.window_s + p.segments.step_s + p.lateness_s
    }

    fn evaluate_grid(&mut self, p: &StreamParams, out: &mut impl FnMut(TrackOutput)) {
        let sp = &p.segments;
        let t = self.next_grid_s;
        let ok = straight_at(&self.reports, t, sp);
        if ok {
            match &mut self.run {
                None => {
                    self.run = Some(Run {
                        start_s: t - sp.window_s + sp.edge_margin_s,
                        last_s: t,
                    })
                }
                Some(r) => {
                    r.last_s = t;
                    if t - r.start_s >= sp.max_duration_s {
                        let start = r.start_s;
                        r.start_s = t;
                        self.emit_sections(start, t, true, p, out);
                    }
                }
            }
        } else if let Some(r) = self.run.take() {
            self.emit_sections(
                r.start_s,
                r.last_s + sp.window_s - sp.edge_margin_s,
                false,
                p,
                out,
            );
        }
        self.next_grid_s += sp.step_s;
    }

    fn emit_sections(
        &mut self,
        a: f64,
        b: f64,
        end_exclusive: bool,
        p: &StreamParams,
        out: &mut impl FnMut(TrackOutput),
    ) {
        if b <= a {
            return;
        }
        for s in sections_in(
            self.key,
            &self.reports,
            a,
            b,
            end_exclusive,
            self.sections,
            &p.segments,
        ) {
            self.sections += 1;
            out(TrackOutput::Section(s));
        }
    }

    fn emit_piece(&mut self, end_s: f64, last: bool, out: &mut impl FnMut(TrackOutput)) {
        let start = self.piece_start_s;
        let reports: Vec<Report> = self
            .reports
            .iter()
            .filter(|r| r.t_s >= start && (last || r.t_s < end_s))
            .copied()
            .collect();
        self.piece_start_s = end_s;
        if reports.is_empty() && !last {
            return;
        }
        out(TrackOutput::Piece(TrackPiece {
            key: self.key,
            instance: self.instance,
            index: self.pieces,
            t_start_s: reports.first().map_or(start, |r| r.t_s.max(start)),
            t_end_s: if last { self.last_s } else { end_s },
            last,
            reports,
        }));
        self.pieces += 1;
    }

    fn prune(&mut self, p: &StreamParams) {
        let keep = self.keep_from(p);
        self.held_from_s = self.held_from_s.max(keep);
        let n = self.reports.partition_point(|r| r.t_s < keep);
        if n > 0 {
            self.reports.drain(..n);
        }
    }

    /// Does everything the watermark `w_s` allows: grid times whose windows are complete,
    /// pieces that are over.
    pub fn advance(&mut self, w_s: f64, p: &StreamParams, out: &mut impl FnMut(TrackOutput)) {
        let w = p.segments.window_s;
        while self.next_grid_s + w + p.lateness_s <= w_s {
            self.evaluate_grid(p, out);
        }
        while self.piece_due_s(p) <= w_s {
            let end = self.piece_start_s + p.piece_s;
            self.emit_piece(end, false, out);
        }
        self.prune(p);
    }

    /// Closes the track: the grid times its data covers, the open section, the remaining
    /// pieces.
    pub fn close(mut self, p: &StreamParams, out: &mut impl FnMut(TrackOutput)) {
        let sp = &p.segments;
        if self.reports.len() >= 2 {
            while self.next_grid_s <= self.last_s - sp.window_s {
                self.evaluate_grid(p, out);
            }
        }
        if let Some(r) = self.run.take() {
            self.emit_sections(
                r.start_s,
                r.last_s + sp.window_s - sp.edge_margin_s,
                false,
                p,
                out,
            );
        }
        while self.piece_start_s + p.piece_s <= self.last_s {
            let end = self.piece_start_s + p.piece_s;
            self.emit_piece(end, false, out);
        }
        self.emit_piece(self.last_s, true, out);
    }

    /// Reports held.
    pub fn held(&self) -> usize {
        self.reports.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piece_phases_are_fixed_whole_seconds_spread_over_the_piece() {
        let piece_s = 600.0;
        let mut bins = [0u32; 10];
        for a in 0x3C_0000u32..0x3C_0000 + 20_000 {
            let ph = piece_phase_s(TrackKey::Address(a), piece_s);
            assert!((0.0..piece_s).contains(&ph) && ph.fract() == 0.0, "{ph}");
            assert_eq!(ph, piece_phase_s(TrackKey::Address(a), piece_s));
            bins[(ph / 60.0) as usize] += 1;
        }
        // consecutive addresses (as a state allocates them) land in every tenth evenly:
        // 2 000 each, binomial σ 42
        for (i, n) in bins.iter().enumerate() {
            assert!((1_850..=2_150).contains(n), "tenth {i}: {n} of 20 000");
        }
        // Mode 3/A tracks sharing a code get phases of their own
        let a = piece_phase_s(TrackKey::Mode3A(0o7000, 0), piece_s);
        let b = piece_phase_s(TrackKey::Mode3A(0o7000, 1), piece_s);
        assert_ne!(a, b);
        // a degenerate piece length still gives a phase inside it
        assert_eq!(piece_phase_s(TrackKey::Address(1), 0.5), 0.0);
    }
}
