//! The text tables the commands print, from the typed [`crate::results`].

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::ReferenceErrors;
use super::display_unit;
use super::tracks::{PositionStats, TrackScore};
use crate::estimate::reference::ErrorModel;
use crate::results::{
    AircraftLatency, LatencyErrors, RadarBias, RadarBiases, ReferenceKind, TermEstimate,
};
use crate::track::TrackerStats;
use crate::track::fusion::Variant;

/// The table of every term of every radar.
pub fn bias_table(title: &str, biases: &RadarBiases) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "{title}");
    let rows: Vec<(&RadarBias, &TermEstimate)> = biases
        .radars
        .iter()
        .flat_map(|r| r.terms.iter().map(move |t| (r, t)))
        .collect();
    let with_truth = rows.iter().any(|(_, t)| t.truth.is_some());
    let with_crlb = rows.iter().any(|(_, t)| t.crlb.is_some());
    let _ = write!(
        t,
        "  {:<8} {:<22} {:>12} {:>10}",
        "sensor", "term", "estimate", "σ"
    );
    if with_crlb {
        let _ = write!(t, " {:>10}", "CRLB");
    }
    if with_truth {
        let _ = write!(t, " {:>12} {:>10}", "truth", "error");
    }
    let _ = writeln!(t, "  unit  trajectories");
    for (radar, r) in rows {
        let (e, unit) = display_unit(r.term, r.estimate);
        let (s, _) = display_unit(r.term, r.sigma);
        let _ = write!(
            t,
            "  {:<8} {:<22} {:>12.4} {:>10.4}",
            radar.sensor.to_string(),
            r.term.name(),
            e,
            s
        );
        if with_crlb {
            match r.crlb {
                Some(c) => {
                    let _ = write!(t, " {:>10.4}", display_unit(r.term, c).0);
                }
                None => {
                    let _ = write!(t, " {:>10}", "-");
                }
            }
        }
        if with_truth {
            match (r.truth, r.error) {
                (Some(tv), Some(ev)) => {
                    let _ = write!(
                        t,
                        " {:>12.4} {:>10.4}",
                        display_unit(r.term, tv).0,
                        display_unit(r.term, ev).0
                    );
                }
                _ => {
                    let _ = write!(t, " {:>12} {:>10}", "-", "-");
                }
            }
        }
        let _ = writeln!(t, "  {unit:<4}  {}", radar.trajectories);
    }
    t
}

/// The UL table: each aircraft's UL, σ, coverage, with truth, error and bound where known.
pub fn latency_table(rows: &[AircraftLatency]) -> String {
    let mut text = String::new();
    let truth = rows.iter().any(|r| r.truth_s.is_some());
    let bound = rows.iter().any(|r| r.crlb_s.is_some());
    let _ = write!(
        text,
        "  {:<8} {:<9} {:>10} {:>8} {:>9}",
        "address", "callsign", "UL (ms)", "σ (ms)", "cover (s)"
    );
    if truth {
        let _ = write!(text, " {:>10} {:>10}", "truth (ms)", "error (ms)");
    }
    if bound {
        let _ = write!(text, " {:>9}", "CRLB (ms)");
    }
    let _ = writeln!(text);
    for r in rows {
        let _ = write!(
            text,
            "  {:<8} {:<9} {:>10.1} {:>8.1} {:>9.0}",
            r.target.to_string(),
            r.callsign.as_deref().unwrap_or("-"),
            r.latency_s * 1e3,
            r.sigma_s * 1e3,
            r.coverage_s
        );
        if let (Some(t), Some(e)) = (r.truth_s, r.error_s) {
            let _ = write!(text, " {:>10.1} {:>10.1}", t * 1e3, e * 1e3);
        }
        if let Some(c) = r.crlb_s {
            let _ = write!(text, " {:>9.1}", c * 1e3);
        }
        let _ = writeln!(text);
    }
    text
}

/// The coverage an aircraft needs for its UL error to count in [`latency_errors`], s.
pub const MIN_COVERAGE_S: f64 = 600.0;

/// The UL error over the aircraft with a truth and at least [`MIN_COVERAGE_S`] of coverage.
pub fn latency_errors(rows: &[AircraftLatency]) -> Option<LatencyErrors> {
    let long: Vec<&AircraftLatency> = rows
        .iter()
        .filter(|r| r.coverage_s >= MIN_COVERAGE_S && r.error_s.is_some())
        .collect();
    if long.is_empty() {
        return None;
    }
    let n = long.len() as f64;
    let err = |r: &&AircraftLatency| r.error_s.unwrap_or(0.0);
    let bounds: Vec<f64> = long.iter().filter_map(|r| r.crlb_s).collect();
    Some(LatencyErrors {
        min_coverage_s: MIN_COVERAGE_S,
        aircraft: long.len() as u64,
        rms_s: (long.iter().map(|r| err(r).powi(2)).sum::<f64>() / n).sqrt(),
        mean_s: long.iter().map(err).sum::<f64>() / n,
        crlb_rms_s: (bounds.len() == long.len())
            .then(|| (bounds.iter().map(|b| b * b).sum::<f64>() / bounds.len() as f64).sqrt()),
    })
}

/// The lines under the UL table that sum the error up.
pub fn latency_error_lines(e: &LatencyErrors) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "  UL error over the {} aircraft with ≥ 10 min of coverage: RMS {:.1} ms, mean {:+.1} ms",
        e.aircraft,
        e.rms_s * 1e3,
        e.mean_s * 1e3
    );
    if let Some(b) = e.crlb_rms_s {
        let _ = writeln!(
            text,
            "  their Cramér–Rao bound (the data as simulated, radar biases unknown): RMS {:.1} ms — one run's RMS error scatters around it (`survfuse montecarlo` for many)",
            b * 1e3
        );
    }
    text
}

/// The table of reference errors.
pub fn reference_table(errs: &BTreeMap<ReferenceKind, ReferenceErrors>) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "3. Reference trajectories against truth (aircraft with ADS-B; m)"
    );
    let _ = writeln!(
        t,
        "  {:<10} {:<9} {:<8} {:>7} {:>10} {:>10} {:>10} {:>13}",
        "model", "variant", "part", "points", "RMS along", "RMS cross", "RMS horiz", "mean along"
    );
    for smoothed in [false, true] {
        for m in [ErrorModel::Nacp, ErrorModel::Latency] {
            let Some(e) = errs.get(&ReferenceKind::new(m, smoothed)) else {
                continue;
            };
            for (part, s) in [
                ("straight", &e.straight),
                ("turn", &e.turn),
                ("all", &e.all),
            ] {
                let _ = writeln!(
                    t,
                    "  {:<10} {:<9} {:<8} {:>7} {:>10.2} {:>10.2} {:>10.2} {:>13.2}",
                    m.name(),
                    if smoothed { "smoother" } else { "filter" },
                    part,
                    s.n,
                    s.rms_along_m,
                    s.rms_cross_m,
                    s.rms_horizontal_m,
                    s.mean_along_m
                );
            }
        }
    }
    t
}

/// The verdict on the reference trajectories: what the latency model gains in turns.
pub fn verdict(errs: &BTreeMap<ReferenceKind, ReferenceErrors>) -> Option<String> {
    let get = |m, s| {
        errs.get(&ReferenceKind::new(m, s))
            .copied()
            .unwrap_or_default()
    };
    let (n, l) = (
        get(ErrorModel::Nacp, false),
        get(ErrorModel::Latency, false),
    );
    let ls = get(ErrorModel::Latency, true);
    (n.turn.n > 0 && l.turn.n > 0).then(|| {
        let gain = 100.0 * (1.0 - l.turn.rms_along_m / n.turn.rms_along_m);
        format!(
            "Verdict: in turns the latency model cuts the reference's RMS along-track error by {gain:.0} % ({:.1} → {:.1} m, lag {:.1} → {:.1} m) with the thesis' filter, and to {:.1} m with the RTS smoother; overall horizontal RMS {:.1} m (filter), {:.1} m (smoother).",
            n.turn.rms_along_m,
            l.turn.rms_along_m,
            n.turn.mean_along_m,
            l.turn.mean_along_m,
            ls.turn.rms_along_m,
            l.all.rms_horizontal_m,
            ls.all.rms_horizontal_m
        )
    })
}

/// The table of system tracks: accuracy and continuity with and without corrections.
pub fn tracks_table(
    scores: Option<&[TrackScore; 2]>,
    corrected: &TrackerStats,
    raw: Option<&TrackerStats>,
    period_s: f64,
    cost_p50_us: f32,
    cost_p99_us: f32,
) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "4. System tracks (IMM CV + CT, every report; output every {period_s} s) against truth, with corrections and without (m, m/s)"
    );
    if let Some(s) = scores {
        let _ = writeln!(
            t,
            "  {:<10} {:<9} {:>8} {:>9} {:>8} {:>9} {:>9} {:>10} {:>9}",
            "reports",
            "part",
            "samples",
            "RMS horiz",
            "p95",
            "RMS along",
            "RMS cross",
            "mean along",
            "RMS vel"
        );
        for (v, sc) in [(Variant::Corrected, &s[0]), (Variant::Raw, &s[1])] {
            for (part, p) in [
                ("straight", &sc.straight),
                ("turn", &sc.turn),
                ("all", &sc.all),
                ("ADS-B", &sc.with_adsb),
                ("radar", &sc.radar_only),
                ("ADS-B UL", &sc.adsb_corrected),
            ] {
                if p.n == 0 {
                    continue;
                }
                position_row(&mut t, v.name(), part, p);
            }
        }
        for (v, sc) in [(Variant::Corrected, &s[0]), (Variant::Raw, &s[1])] {
            continuity(&mut t, v.name(), sc, period_s);
            let _ = writeln!(t, ", {} instants with duplicates", sc.duplicate_instants);
        }
    }
    for (name, st) in [("corrected", Some(corrected)), ("raw", raw)] {
        let Some(st) = st else { continue };
        let _ = writeln!(
            t,
            "  {name:<10} {} reports: {} by address, {} by Mode 3/A, {} by gate; {} tracks started, {} confirmed, {} deleted, peak {}; {} late reports reprocessed, {} too late; {} outliers not used, {} with a garbled address; {} EHS velocities used, {} left out",
            st.reports,
            st.by_address,
            st.by_mode_3a,
            st.by_gate,
            st.started,
            st.confirmed,
            st.deleted,
            st.peak_tracks,
            st.reprocessed,
            st.too_late,
            st.outliers,
            st.address_mismatch,
            st.ehs_used,
            st.ehs_rejected
        );
    }
    let _ = writeln!(
        t,
        "  cost per report, correction and both trackers: p50 {cost_p50_us:.1} µs, p99 {cost_p99_us:.1} µs"
    );
    t
}

/// The score of another SDPS's tracks.
pub fn other_table(path: &str, records: u64, s: &TrackScore, period_s: f64) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "  {path}: {records} CAT062 records scored");
    for (part, p) in [
        ("straight", &s.straight),
        ("turn", &s.turn),
        ("all", &s.all),
    ] {
        position_row(&mut t, "file", part, p);
    }
    continuity(&mut t, "file", s, period_s);
    t.push('\n');
    t
}

/// One row of a track score: whose tracks, which part of the flights, its accuracy.
fn position_row(t: &mut String, who: &str, part: &str, p: &PositionStats) {
    let _ = writeln!(
        t,
        "  {:<10} {:<9} {:>8} {:>9.1} {:>8.0} {:>9.1} {:>9.1} {:>10.1} {:>9.2}",
        who,
        part,
        p.n,
        p.rms_horizontal_m,
        p.p95_horizontal_m,
        p.rms_along_m,
        p.rms_cross_m,
        p.mean_along_m,
        p.rms_velocity_mps
    );
}

/// The continuity of `who`'s tracks (coverage, tracks per aircraft, swaps, false tracks),
/// without the line's end.
fn continuity(t: &mut String, who: &str, s: &TrackScore, period_s: f64) {
    let _ = write!(
        t,
        "  {:<10} coverage {:.2} % of {} aircraft-seconds, {:.2} tracks per aircraft ({} aircraft), {} swaps, {} false tracks",
        who,
        100.0 * s.coverage,
        s.truth_instants as f64 * period_s,
        s.tracks_per_aircraft,
        s.aircraft,
        s.swaps,
        s.false_tracks
    );
}
