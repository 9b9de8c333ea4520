//! Straight-section segmentation: cut a track into straight, constant-velocity,
//! constant-level sections, clipped to where enough radars see the target.
//!
//! On a time grid, a velocity is fitted (weighted least squares on every sensor's reports)
//! over the window before and the window after each grid time. The grid time is straight if
//! the heading rate between the two fits, the speed change and the height spread are within
//! their thresholds (the rate threshold widened by twice its own noise, so that a
//! radar-only track is not cut by noise). Runs of straight grid times make sections, which
//! are trimmed at both ends, split at data gaps, and clipped to the interval where at least
//! `min_radars` radars each have `min_reports_per_radar` reports.

use std::collections::BTreeMap;

use super::TrackKey;
use crate::report::{Observation, Report};
use survfuse_asterix::item::DataSourceId;

/// Segmentation parameters (all with defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentParams {
    /// Half-window of the velocity fits, s.
    pub window_s: f64,
    /// Grid step, s.
    pub step_s: f64,
    /// Largest heading rate of a straight section, degrees per second.
    pub max_heading_rate_deg_s: f64,
    /// Largest speed change rate of a straight section, m/s².
    pub max_speed_change_mps2: f64,
    /// Largest height spread (about the median) of a level section, m.
    pub level_tolerance_m: f64,
    /// Trimmed from both ends of each section, s.
    pub edge_margin_s: f64,
    /// Shortest section kept, s.
    pub min_duration_s: f64,
    /// Reports each required radar must have in the section.
    pub min_reports_per_radar: usize,
    /// Radars that must see the section (the thesis' bias estimation needs 2).
    pub min_radars: usize,
    /// Slowest target kept, m/s (the along-track direction needs a speed).
    pub min_speed_mps: f64,
    /// A gap in the data longer than this splits a section, s.
    pub max_gap_s: f64,
    /// Longest section, s: a longer straight is cut into sections of this length, so that a
    /// live chain gets its material while the aircraft is still flying straight.
    pub max_duration_s: f64,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            window_s: 40.0,
            step_s: 4.0,
            max_heading_rate_deg_s: 0.1,
            max_speed_change_mps2: 0.2,
            level_tolerance_m: 60.0,
            edge_margin_s: 15.0,
            min_duration_s: 120.0,
            min_reports_per_radar: 10,
            min_radars: 2,
            min_speed_mps: 30.0,
            max_gap_s: 40.0,
            max_duration_s: 600.0,
        }
    }
}

/// A straight section of one target: every sensor's reports in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The target.
    pub key: TrackKey,
    /// Index of the section within its track.
    pub index: u32,
    /// Start, s.
    pub t_start_s: f64,
    /// End, s.
    pub t_end_s: f64,
    /// Radars seeing it (with enough reports).
    pub radars: Vec<DataSourceId>,
    /// Every report in [start, end], time-sorted.
    pub reports: Vec<Report>,
}

impl Segment {
    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.t_end_s - self.t_start_s
    }
}

/// Rough position variance for weighting the fits only (the estimators use proper models),
/// m². Kept squared: the fits run on every report of both windows at every grid time, and
/// their weights and outlier test need σ² only.
pub(crate) fn variance_m2(r: &Report) -> f64 {
    match &r.obs {
        Observation::Radar(o) => 60.0f64.powi(2) + (o.range_m * 1e-3).powi(2),
        Observation::Adsb(_) => 100.0,
    }
}

/// Weighted LS line over `rs` (skipping `skip`): (t̄, x̄, ȳ, vx, vy, Σw(t − t̄)²).
pub(crate) fn line(rs: &[Report], skip: &[bool]) -> Option<(f64, f64, f64, f64, f64, f64)> {
    let (mut sw, mut st, mut sx, mut sy) = (0.0, 0.0, 0.0, 0.0);
    for (r, s) in rs.iter().zip(skip) {
        if *s {
            continue;
        }
        let w = 1.0 / variance_m2(r);
        sw += w;
        st += w * r.t_s;
        sx += w * r.position.x_m;
        sy += w * r.position.y_m;
    }
    if sw == 0.0 {
        return None;
    }
    let (tm, xm, ym) = (st / sw, sx / sw, sy / sw);
    let (mut stt, mut stx, mut sty) = (0.0, 0.0, 0.0);
    for (r, s) in rs.iter().zip(skip) {
        if *s {
            continue;
        }
        let w = 1.0 / variance_m2(r);
        let dt = r.t_s - tm;
        stt += w * dt * dt;
        stx += w * dt * (r.position.x_m - xm);
        sty += w * dt * (r.position.y_m - ym);
    }
    (stt > 0.0).then(|| (tm, xm, ym, stx / stt, sty / stt, stt))
}

/// Weighted LS velocity over `rs`: (vx, vy, σ_v) or None if too few or too short. Reports
/// more than 5 σ off the first fit are left out of a second one, so that gross outliers do
/// not fake a turn.
pub(crate) fn fit(rs: &[Report], min_span_s: f64) -> Option<(f64, f64, f64)> {
    if rs.len() < 3 {
        return None;
    }
    let span = rs.last()?.t_s - rs.first()?.t_s;
    if span < min_span_s {
        return None;
    }
    let mut skip = vec![false; rs.len()];
    let (tm, xm, ym, vx, vy, stt) = line(rs, &skip)?;
    let mut any = false;
    for (r, s) in rs.iter().zip(skip.iter_mut()) {
        let dt = r.t_s - tm;
        let (ex, ey) = (r.position.x_m - xm - vx * dt, r.position.y_m - ym - vy * dt);
        // more than 5 σ off
        if ex * ex + ey * ey > 25.0 * variance_m2(r) {
            *s = true;
            any = true;
        }
    }
    let (_, _, _, vx, vy, stt) = if any && skip.iter().filter(|s| !**s).count() >= 3 {
        line(rs, &skip)?
    } else {
        (tm, xm, ym, vx, vy, stt)
    };
    Some((vx, vy, (1.0 / stt).sqrt()))
}

/// Whether the track is straight at grid time `t`: `rs` holds (at least) its reports in
/// [t − w, t + w], time-sorted. A velocity is fitted on each side of `t`; the heading rate
/// between the two, the speed change and the height spread must be within their
/// thresholds (rate and acceleration widened by twice their own noise).
pub fn straight_at(rs: &[Report], t: f64, p: &SegmentParams) -> bool {
    let w = p.window_s;
    let lo = rs.partition_point(|r| r.t_s < t - w);
    let mid = rs.partition_point(|r| r.t_s < t);
    let hi = rs.partition_point(|r| r.t_s <= t + w);
    let max_rate = p.max_heading_rate_deg_s.to_radians();
    let window = &rs[lo..hi];
    // heights: radar Mode C if the window has any, else what the ADS-B reports carry
    let use_radar_height = window.iter().any(Report::is_radar);
    (|| {
        let (ax, ay, asd) = fit(&rs[lo..mid], w / 3.0)?;
        let (bx, by, bsd) = fit(&rs[mid..hi], w / 3.0)?;
        let (va, vb) = (ax.hypot(ay), bx.hypot(by));
        if va < p.min_speed_mps || vb < p.min_speed_mps {
            return Some(false);
        }
        let dpsi = crate::geo::wrap_pi(bx.atan2(by) - ax.atan2(ay));
        let sigma_rate = (asd * asd + bsd * bsd).sqrt() / va.min(vb) / w;
        let rate = dpsi.abs() / w;
        let accel = (vb - va).abs() / w;
        let sigma_accel = (asd * asd + bsd * bsd).sqrt() / w;
        let (mn, mx) = window
            .iter()
            .filter(|r| r.is_radar() == use_radar_height)
            .fold((f64::MAX, f64::MIN), |(a, b), r| {
                (a.min(r.height_m), b.max(r.height_m))
            });
        let level = mn > mx || mx - mn <= 2.0 * p.level_tolerance_m;
        Some(
            rate <= max_rate + 2.0 * sigma_rate
                && accel <= p.max_speed_change_mps2 + 2.0 * sigma_accel
                && level,
        )
    })()
    .unwrap_or(false)
}

/// The sections of the straight interval [a, b] of a track (`b` excluded when
/// `end_exclusive`): `rs` holds the track's reports over it, time-sorted. The interval is
/// split at data gaps and each part clipped to where at least `min_radars` radars each have
/// `min_reports_per_radar` reports; parts shorter than `min_duration_s` are dropped.
/// Sections are numbered from `first_index`.
pub fn sections_in(
    key: TrackKey,
    rs: &[Report],
    a: f64,
    b: f64,
    end_exclusive: bool,
    first_index: u32,
    p: &SegmentParams,
) -> Vec<Segment> {
    let within = |t: f64, a: f64, b: f64| t >= a && if end_exclusive { t < b } else { t <= b };
    let mut out = Vec::new();
    // split at data gaps
    let mut pieces: Vec<(f64, f64)> = Vec::new();
    let mut piece_start = None;
    let mut prev = f64::NAN;
    for r in rs.iter().filter(|r| within(r.t_s, a, b)) {
        match piece_start {
            None => piece_start = Some(r.t_s),
            Some(s) if r.t_s - prev > p.max_gap_s => {
                pieces.push((s, prev));
                piece_start = Some(r.t_s);
            }
            _ => {}
        }
        prev = r.t_s;
    }
    if let Some(s) = piece_start {
        pieces.push((s, prev));
    }
    for (a, b) in pieces {
        // radar coverage: radars with enough reports, their common interval
        let mut per_radar: BTreeMap<DataSourceId, (usize, f64, f64)> = BTreeMap::new();
        for r in rs
            .iter()
            .filter(|r| r.is_radar() && r.t_s >= a && r.t_s <= b)
        {
            let e = per_radar.entry(r.sensor).or_insert((0, f64::MAX, f64::MIN));
            e.0 += 1;
            e.1 = e.1.min(r.t_s);
            e.2 = e.2.max(r.t_s);
        }
        let seen: Vec<(DataSourceId, f64, f64)> = per_radar
            .into_iter()
            .filter(|(_, (n, _, _))| *n >= p.min_reports_per_radar)
            .map(|(id, (_, s, e))| (id, s, e))
            .collect();
        if seen.len() < p.min_radars {
            continue;
        }
        let (ca, cb) = if p.min_radars == 0 {
            (a, b)
        } else {
            seen.iter()
                .fold((a, b), |(x, y), (_, s, e)| (x.max(*s), y.min(*e)))
        };
        if cb - ca < p.min_duration_s {
            continue;
        }
        let reports: Vec<Report> = rs
            .iter()
            .filter(|r| r.t_s >= ca && r.t_s <= cb)
            .copied()
            .collect();
        let radars: Vec<DataSourceId> = seen.iter().map(|(id, _, _)| *id).collect();
        let ok_counts = radars.iter().all(|id| {
            reports.iter().filter(|r| r.sensor == *id).count() >= p.min_reports_per_radar
        });
        if !ok_counts {
            continue;
        }
        out.push(Segment {
            key,
            index: first_index + out.len() as u32,
            t_start_s: ca,
            t_end_s: cb,
            radars,
            reports,
        });
    }
    out
}
