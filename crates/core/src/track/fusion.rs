//! The fused air picture as the feed runs: each report corrected with the estimates as they
//! stand when it arrives ([`Corrections`]), tracked ([`Tracker`]), and the confirmed tracks
//! put out at a fixed period of data time — with corrections, and (for the evaluation of
//! what they buy) the same tracker on the raw reports beside it.
//!
//! The output instants are the multiples of the period: when the first report at or after
//! the next instant arrives, every confirmed track is predicted to the instant and put out
//! before that report is used (what an SDPS does at each period), so an output never
//! contains a report from after its instant. Deletion runs at each instant too. "At or
//! after" is by the time the tracker takes the report at — a radar plot's corrected time
//! for the corrected tracker, its raw time for the raw one — so each tracker has its own
//! clock of instants, and the corrected one's is the `fusion_tracker` node's.

use super::{Measurement, TrackState, Tracker, TrackerParams, TrackerStats};
use crate::geo::SystemPlane;
use crate::report::Report;
use crate::stream::ChainOutput;
use crate::stream::correct::{Corrected, Corrections};

/// Which tracker an output comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub enum Variant {
    /// On bias- and latency-corrected reports.
    Corrected,
    /// On the raw reports (NACp model for ADS-B).
    Raw,
}

impl Variant {
    /// Name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Corrected => "corrected",
            Variant::Raw => "raw",
        }
    }
}

/// What the fusion gives.
#[derive(Debug)]
pub enum FusionOutput<'a> {
    /// A report as one tracker took it, and whether it came corrected.
    Measurement(Variant, bool, &'a Measurement),
    /// The confirmed tracks at an output instant.
    Tracks(Variant, f64, &'a [TrackState]),
    /// Tracks deleted at an output instant.
    Deleted(Variant, f64, &'a [u16]),
}

/// The fusion: corrections and one or two trackers.
#[derive(Debug, Clone)]
pub struct Fusion {
    /// The corrections as they stand.
    pub corrections: Corrections,
    /// The tracker on corrected reports.
    pub corrected: Tracker,
    /// The tracker on raw reports, if run.
    pub raw: Option<Tracker>,
    period_s: f64,
    /// The next output instant of each tracker, by [`Variant`].
    next_s: [Option<f64>; 2],
}

/// A corrected report as the tracker takes it, with its EHS velocity once the plane is known.
fn measurement(c: &Corrected, plane: Option<&SystemPlane>, p: &TrackerParams) -> Measurement {
    match plane {
        Some(plane) => Measurement::from_corrected_in(c, plane, p),
        None => Measurement::from_corrected(c),
    }
}

/// The shortest output period, s; a shorter one is taken as this.
pub const MIN_PERIOD_S: f64 = 1e-3;

impl Fusion {
    /// A fusion in `plane`, putting tracks out every `period_s` of data time (at least
    /// [`MIN_PERIOD_S`]); with the raw tracker beside the corrected one if `with_raw`.
    pub fn new(plane: SystemPlane, p: TrackerParams, period_s: f64, with_raw: bool) -> Self {
        Fusion {
            corrections: Corrections::new(Some(plane)),
            corrected: Tracker::new(p),
            raw: with_raw.then(|| Tracker::new(p)),
            // below a millisecond, `k += period` no longer moves k at a day's worth of
            // seconds in f64 before long (at 1e-205 s it never does): the loop would not end
            period_s: if period_s.is_finite() && period_s > 0.0 {
                period_s.max(MIN_PERIOD_S)
            } else {
                1.0
            },
            next_s: [None; 2],
        }
    }

    /// The output period, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    fn output(&mut self, v: Variant, t_s: f64, out: &mut impl FnMut(FusionOutput<'_>)) {
        let tr = match v {
            Variant::Corrected => &mut self.corrected,
            Variant::Raw => match self.raw.as_mut() {
                Some(r) => r,
                None => return,
            },
        };
        let gone = tr.prune(t_s);
        if !gone.is_empty() {
            out(FusionOutput::Deleted(v, t_s, &gone));
        }
        let s = tr.snapshot(t_s);
        out(FusionOutput::Tracks(v, t_s, &s));
    }

    /// Puts out `v`'s instants up to `t_s`, the time of the report it takes next.
    fn advance(&mut self, v: Variant, t_s: f64, out: &mut impl FnMut(FusionOutput<'_>)) {
        if !t_s.is_finite() {
            return;
        }
        let period = self.period_s;
        let next = *self.next_s[v as usize].get_or_insert_with(|| (t_s / period).ceil() * period);
        if t_s < next {
            return;
        }
        // a gap of more than 1 000 periods is not filled instant by instant
        let mut k = next;
        if (t_s - k) / period > 1_000.0 {
            k = (t_s / period).floor() * period;
        }
        while k <= t_s {
            self.output(v, k, out);
            k += period;
        }
        self.next_s[v as usize] = Some(k);
    }

    /// Takes one report (in arrival order).
    pub fn push(&mut self, r: &Report, out: &mut impl FnMut(FusionOutput<'_>)) {
        if !r.t_s.is_finite() {
            return;
        }
        let c = self.corrections.correct(r);
        let m = measurement(&c, self.corrections.plane(), self.corrected.params());
        self.advance(Variant::Corrected, m.t_s, out);
        self.corrected.push(&m);
        out(FusionOutput::Measurement(
            Variant::Corrected,
            c.corrected,
            &m,
        ));
        let raw = self.raw.as_ref().map(|raw| {
            let c: Corrected = self.corrections.raw(r);
            measurement(&c, self.corrections.plane(), raw.params())
        });
        if let Some(m) = raw {
            self.advance(Variant::Raw, m.t_s, out);
            if let Some(raw) = self.raw.as_mut() {
                raw.push(&m);
            }
            out(FusionOutput::Measurement(Variant::Raw, false, &m));
        }
    }

    /// Takes one report that comes already corrected (or not: `corrected`), for the
    /// corrected tracker only (what the `fusion_tracker` node does with the corrected
    /// streams).
    pub fn push_measurement(
        &mut self,
        m: &Measurement,
        corrected: bool,
        out: &mut impl FnMut(FusionOutput<'_>),
    ) -> super::Outcome {
        if !m.t_s.is_finite() {
            return self.corrected.push(m);
        }
        self.advance(Variant::Corrected, m.t_s, out);
        let o = self.corrected.push(m);
        out(FusionOutput::Measurement(Variant::Corrected, corrected, m));
        o
    }

    /// Takes what the estimation chain gives: new sensor biases and ULs
    /// ([`Corrections::on_chain`]).
    pub fn on_chain(&mut self, o: &ChainOutput<'_>) {
        self.corrections.on_chain(o);
    }

    /// The end of the input: one last output at the next instant.
    pub fn finish(&mut self, out: &mut impl FnMut(FusionOutput<'_>)) {
        for v in [Variant::Corrected, Variant::Raw] {
            if let Some(k) = self.next_s[v as usize] {
                self.output(v, k, out);
            }
        }
    }

    /// Counters of both trackers.
    pub fn stats(&self) -> (TrackerStats, Option<TrackerStats>) {
        (
            self.corrected.stats(),
            self.raw.as_ref().map(Tracker::stats),
        )
    }
}
