//! `survfuse eval`: the whole chain — radar biases, UL per aircraft, reference trajectories
//! with both ADS-B error models — with three tables against truth, a verdict, JSON and PNGs.
//!
//! The input is read once, as a stream, through the same streaming core the nodes run:
//! reference trajectories are scored against truth as each track piece's come out, so memory
//! does not grow with the input.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;

use super::Outcome;
use super::input::InputArgs;
use survfuse::associate::SegmentParams;
use survfuse::asterix::item::DataSourceId;
use survfuse::estimate::bias::BiasParams;
use survfuse::estimate::latency::LatencyEstimate;
use survfuse::estimate::reference::{ErrorModel, ReferenceParams};
use survfuse::eval::tracks::{TrackScore, TrackScoreParams, TrackScorer};
use survfuse::eval::{
    self, EvalParams, ReferenceDigest, ReferenceErrors, ReferenceScorer, TIME_CONVENTION,
    bias_rows, bias_table, latency_rows,
};
use survfuse::stream::stages::AdsbParams;
use survfuse::stream::{AdsbOutput, Chain, ChainOutput, StreamParams, TrackEvent};
use survfuse::track::TrackerParams;
use survfuse::track::TrackerStats;
use survfuse::track::cat062::Cat062Writer;
use survfuse::track::fusion::{Fusion, FusionOutput, Variant};

/// Arguments of `survfuse eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: InputArgs,
    /// Write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write PNG plots into this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Acceleration σ of the reference trajectories' CV model, m/s².
    #[arg(long, default_value_t = 6.0)]
    pub reference_sigma_accel: f64,
    /// Output period of the system tracker, s (its tracks are scored at each output).
    #[arg(long, default_value_t = 1.0, value_parser = tracks_period)]
    pub tracks_period: f64,
    /// How the radar biases and the ULs are estimated: `information` (the thesis' filter
    /// per section, sections fused by their covariances), `thesis` (the filter, the thesis'
    /// per-term weighted mean) or `joint` (one estimate of every radar term and every UL).
    #[arg(long, value_enum, default_value = "information")]
    pub method: super::montecarlo::Method,
    /// Longest straight section, s (the association node's `max_duration_s`; at least the
    /// shortest section kept, 120 s): a longer straight is handed on in sections of this
    /// length. Shorter sections bring the first biases and ULs sooner, which the live
    /// tracker gains from, but each section has trajectory parameters of its own, so the
    /// final estimates' Cramér–Rao bound rises a little.
    #[arg(long, default_value_t = SegmentParams::default().max_duration_s, value_parser = max_section)]
    pub max_section_s: f64,
    /// Do not run the system tracker.
    #[arg(long)]
    pub no_tracker: bool,
    /// Pass the ADS-B reports of an aircraft without a UL of its own to the tracker as they
    /// are, with the NACp model's covariance, instead of moving them by the fleet's UL.
    #[arg(long)]
    pub no_fleet_prior: bool,
    /// Do not learn each aircraft's provisional UL from its radar plots (the fleet's UL, or
    /// nothing, until its own is known).
    #[arg(long)]
    pub no_provisional_ul: bool,
    /// Pass a radar's plots to the tracker uncorrected until its first SensorBias, instead
    /// of correcting them by early biases from their cross-track residuals against ADS-B.
    #[arg(long)]
    pub no_early_biases: bool,
    /// Do not give the tracker the aircraft's own velocity and turn rate that Mode S EHS
    /// radars read (BDS 5,0 in I048/250).
    #[arg(long)]
    pub no_ehs: bool,
    /// Write the system tracks (with corrections) as ASTERIX CAT062 1.20 here.
    #[arg(long, value_name = "FILE")]
    pub cat062: Option<PathBuf>,
    /// Write the system tracks (with corrections) as JSON lines here, one per track and
    /// output instant.
    #[arg(long, value_name = "FILE")]
    pub tracks_jsonl: Option<PathBuf>,
    /// Also score another SDPS's system tracks (ASTERIX CAT062: a file or a capture) against
    /// the truth; its records are gathered into instants of --tracks-period.
    #[arg(
        long,
        value_name = "CAT062",
        requires = "truth",
        conflicts_with = "no_tracker"
    )]
    pub tracks: Option<PathBuf>,
}

/// What `eval` computed, for the demo to reuse.
pub struct Evaluation {
    pub text: String,
    pub json: serde_json::Value,
    pub plots: Vec<PathBuf>,
    pub lost_data: bool,
}

/// `--max-section-s`: from the shortest section kept to a day.
fn max_section(s: &str) -> Result<f64, String> {
    let v = super::positive_f64(s)?;
    let min = SegmentParams::default().min_duration_s;
    if v < min {
        Err(format!(
            "{v} s is shorter than the shortest section kept ({min} s): none would be kept"
        ))
    } else if v > 86_400.0 {
        Err(format!("{v} s is longer than a day"))
    } else {
        Ok(v)
    }
}

/// `--tracks-period`: from a millisecond to a day.
fn tracks_period(s: &str) -> Result<f64, String> {
    let v = super::positive_f64(s)?;
    if (survfuse::track::fusion::MIN_PERIOD_S..=86_400.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} s is not between 0.001 s and a day"))
    }
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let e = evaluate(&args)?;
    print!("{}", e.text);
    if let Some(p) = &args.json {
        std::fs::write(p, serde_json::to_string_pretty(&e.json)? + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
    }
    for p in &e.plots {
        println!("plot: {}", p.display());
    }
    Ok(if e.lost_data {
        Outcome::LostData
    } else {
        Outcome::Ok
    })
}

fn stats_json(e: &ReferenceErrors) -> serde_json::Value {
    json!({"straight": e.straight, "turn": e.turn, "all": e.all})
}

/// The table of reference errors.
pub fn reference_table(
    errs: &std::collections::BTreeMap<(ErrorModel, bool), ReferenceErrors>,
) -> String {
    use std::fmt::Write as _;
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
            let Some(e) = errs.get(&(m, smoothed)) else {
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

/// Scores the CAT062 system tracks in `path` with `scorer` (which has seen the feed's
/// reports): records gathered into instants of `period_s`. Returns the path and the records.
fn score_cat062(
    path: &std::path::Path,
    scorer: &mut TrackScorer<'_>,
    truth: &survfuse::sim::truth::Truth,
    plane: &survfuse::geo::SystemPlane,
    period_s: f64,
) -> anyhow::Result<(String, u64)> {
    use survfuse::asterix::{Decoder, Record};
    let name = path.display().to_string();
    let mut src = survfuse::source::open(&name, &survfuse::source::SourceOptions::default())
        .with_context(|| format!("--tracks {name}"))?;
    let mut dec = Decoder::with_categories(vec![62]);
    let mut instant: Option<f64> = None;
    let mut batch: Vec<survfuse::track::TrackState> = Vec::new();
    let mut n = 0u64;
    let near = truth.start_s + truth.duration_s / 2.0;
    let mut flush = |k: f64, batch: &mut Vec<survfuse::track::TrackState>| {
        scorer.on_snapshot(k, batch);
        batch.clear();
    };
    src.run(&mut |d| {
        dec.decode(
            d.payload,
            0,
            |r| {
                if let Record::Cat062(c) = r.record
                    && let Some(t) = survfuse::eval::tracks::track_from_cat062(c, plane, near)
                {
                    n += 1;
                    let k = (t.t_s / period_s).floor() * period_s;
                    if instant.is_some_and(|i| i != k) {
                        flush(instant.unwrap_or(k), &mut batch);
                    }
                    instant = Some(k);
                    batch.push(t);
                }
            },
            |_| {},
        );
        std::ops::ControlFlow::Continue(())
    })
    .with_context(|| format!("--tracks {name}"))?;
    if let Some(k) = instant {
        flush(k, &mut batch);
    }
    if dec.stats.errors_total() > 0 {
        tracing::warn!(
            "--tracks {name}: {} decode errors (the records before each were scored)",
            dec.stats.errors_total()
        );
    }
    Ok((name, n))
}

/// The score of another SDPS's tracks.
fn other_table(path: &str, records: u64, s: &TrackScore, period_s: f64) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(t, "  {path}: {records} CAT062 records scored");
    for (part, p) in [
        ("straight", &s.straight),
        ("turn", &s.turn),
        ("all", &s.all),
    ] {
        let _ = writeln!(
            t,
            "  {:<10} {:<9} {:>8} {:>9.1} {:>8.0} {:>9.1} {:>9.1} {:>10.1} {:>9.2}",
            "file",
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
    let _ = writeln!(
        t,
        "  {:<10} coverage {:.2} % of {} aircraft-seconds, {:.2} tracks per aircraft ({} aircraft), {} swaps, {} false tracks",
        "file",
        100.0 * s.coverage,
        s.truth_instants as f64 * period_s,
        s.tracks_per_aircraft,
        s.aircraft,
        s.swaps,
        s.false_tracks
    );
    t
}

/// Appends CAT062 blocks of `recs` and JSON lines of `tracks` to the outputs given.
fn write_tracks(
    cat062: &mut Option<std::io::BufWriter<std::fs::File>>,
    jsonl: &mut Option<std::io::BufWriter<std::fs::File>>,
    recs: &[survfuse::asterix::cat062::Cat062Record],
    tracks: &[survfuse::track::TrackState],
    plane: &survfuse::geo::SystemPlane,
) -> anyhow::Result<()> {
    use std::io::Write as _;
    if let Some(w) = cat062.as_mut() {
        for b in Cat062Writer::blocks(recs, 1400)? {
            w.write_all(&b)?;
        }
    }
    if let Some(w) = jsonl.as_mut() {
        for t in tracks {
            let mut v = serde_json::to_value(t)?;
            let g = plane.unproject(
                &survfuse::geo::PlanePoint {
                    x_m: t.position_m[0],
                    y_m: t.position_m[1],
                },
                t.height_m.unwrap_or(0.0),
            );
            v["latitude_deg"] = json!(g.lat_deg());
            v["longitude_deg"] = json!(g.lon_deg());
            serde_json::to_writer(&mut *w, &v)?;
            w.write_all(b"\n")?;
        }
    }
    Ok(())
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
    use std::fmt::Write as _;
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
                let _ = writeln!(
                    t,
                    "  {:<10} {:<9} {:>8} {:>9.1} {:>8.0} {:>9.1} {:>9.1} {:>10.1} {:>9.2}",
                    v.name(),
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
        }
        for (v, sc) in [(Variant::Corrected, &s[0]), (Variant::Raw, &s[1])] {
            let _ = writeln!(
                t,
                "  {:<10} coverage {:.2} % of {} aircraft-seconds, {:.2} tracks per aircraft ({} aircraft), {} swaps, {} false tracks, {} instants with duplicates",
                v.name(),
                100.0 * sc.coverage,
                sc.truth_instants as f64 * period_s,
                sc.tracks_per_aircraft,
                sc.aircraft,
                sc.swaps,
                sc.false_tracks,
                sc.duplicate_instants
            );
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

/// Runs the chain on the input and builds the report.
pub fn evaluate(args: &Args) -> anyhow::Result<Evaluation> {
    use std::fmt::Write as _;
    let input = args.input.open()?;
    let truth = input.truth.as_ref();
    let ap = AdsbParams {
        reference: ReferenceParams {
            sigma_accel_mps2: args.reference_sigma_accel,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut sp = StreamParams::default();
    sp.segments.max_duration_s = args.max_section_s;
    let mut chain = Chain::new(sp, BiasParams::default(), args.method.combine(), ap);
    let mut scorer = truth.map(|t| ReferenceScorer::new(t, &input.plane, &EvalParams::default()));
    let mut picker = match (&args.plots, truth) {
        (Some(_), Some(t)) => Some(eval::plots::PlotPicker::new(t)),
        _ => None,
    };
    let mut digest = ReferenceDigest::default();
    let mut finals: Vec<LatencyEstimate> = Vec::new();
    let fusion = std::cell::RefCell::new((!args.no_tracker).then(|| {
        let mut f = Fusion::new(
            input.plane,
            TrackerParams {
                ehs: !args.no_ehs,
                ..Default::default()
            },
            args.tracks_period,
            true,
        );
        f.corrections.set_fleet_prior(!args.no_fleet_prior);
        f.corrections.set_provisional(!args.no_provisional_ul);
        f.corrections.set_early_biases(!args.no_early_biases);
        f
    }));
    let score_p = TrackScoreParams {
        period_s: args.tracks_period,
        ..Default::default()
    };
    let mut tscore = truth.map(|t| {
        [
            TrackScorer::new(t, &input.plane, score_p),
            TrackScorer::new(t, &input.plane, score_p),
            TrackScorer::new(t, &input.plane, score_p),
        ]
    });
    let mut cost: Vec<f32> = Vec::new();
    let open = |p: &Option<PathBuf>| -> anyhow::Result<Option<std::io::BufWriter<std::fs::File>>> {
        p.as_ref()
            .map(|p| {
                std::fs::File::create(p)
                    .map(std::io::BufWriter::new)
                    .with_context(|| format!("creating {}", p.display()))
            })
            .transpose()
    };
    let mut cat062_out = open(&args.cat062)?;
    let mut jsonl_out = open(&args.tracks_jsonl)?;
    let mut writer = Cat062Writer::new(input.plane, DataSourceId { sac: 0, sic: 100 }, 1);
    let mut write_err: Option<anyhow::Error> = None;
    let mut snapshots = 0u64;
    // what the fusion puts out, while the feed runs and at its end alike: scored, and the
    // corrected tracker's tracks written
    let mut on_fusion = |o: FusionOutput<'_>| match o {
        FusionOutput::Measurement(v, corrected, m) => {
            if let Some(s) = tscore.as_mut() {
                s[v as usize].on_report(m, corrected);
                if v == Variant::Raw {
                    s[2].on_report(m, false);
                }
            }
        }
        FusionOutput::Tracks(v, t, tracks) => {
            snapshots += u64::from(v == Variant::Corrected);
            if let Some(s) = tscore.as_mut() {
                s[v as usize].on_snapshot(t, tracks);
            }
            if v == Variant::Corrected && (cat062_out.is_some() || jsonl_out.is_some()) {
                let recs: Vec<_> = tracks
                    .iter()
                    .filter_map(|s| writer.record(s, false).ok())
                    .collect();
                if let Err(e) =
                    write_tracks(&mut cat062_out, &mut jsonl_out, &recs, tracks, &input.plane)
                {
                    write_err.get_or_insert(e);
                }
            }
        }
        FusionOutput::Deleted(v, t, numbers) => {
            if v == Variant::Corrected && cat062_out.is_some() {
                let recs = writer.ended(numbers, t);
                if let Err(e) = write_tracks(&mut cat062_out, &mut None, &recs, &[], &input.plane) {
                    write_err.get_or_insert(e);
                }
            }
        }
    };
    let mut fuse = |r: &survfuse::report::Report| {
        let mut f = fusion.borrow_mut();
        let Some(f) = f.as_mut() else { return };
        let t0 = std::time::Instant::now();
        f.push(r, &mut on_fusion);
        // the cost of correcting and tracking one report, both trackers (µs)
        let us = t0.elapsed().as_secs_f64() * 1e6;
        if cost.len() < 2_000_000 {
            cost.push(us as f32);
        }
    };
    // the Cramér–Rao bounds at the truth, accumulated section by section
    let mut bound = truth.and_then(survfuse::eval::crlb::JointBoundAccumulator::new);
    let mut on = |o: ChainOutput<'_>| {
        if let Some(f) = fusion.borrow_mut().as_mut() {
            f.on_chain(&o);
        }
        match o {
            ChainOutput::Event(TrackEvent::Section { segment, .. }) => {
                if let (Some(b), Some(t)) = (bound.as_mut(), truth) {
                    b.add(t, segment);
                }
            }
            ChainOutput::Event(TrackEvent::Piece { piece, .. }) => {
                if let Some(p) = picker.as_mut() {
                    p.on_piece(piece);
                }
            }
            ChainOutput::Adsb(AdsbOutput::Reference(r)) => {
                digest.add(r);
                if let Some(s) = scorer.as_mut() {
                    s.add(r);
                }
                if let Some(p) = picker.as_mut() {
                    p.on_reference(r);
                }
            }
            ChainOutput::Adsb(AdsbOutput::Latency {
                estimate,
                final_estimate: true,
            }) => finals.push(estimate.clone()),
            _ => {}
        }
    };
    let read = input.read(|r| {
        fuse(&r);
        chain.push(r, &mut on)
    })?;
    chain.finish(&mut on);
    if let Some(f) = fusion.borrow_mut().as_mut() {
        f.finish(&mut on_fusion);
    }
    if let Some(e) = write_err {
        return Err(e);
    }
    for w in [cat062_out.as_mut(), jsonl_out.as_mut()]
        .into_iter()
        .flatten()
    {
        use std::io::Write as _;
        w.flush().context("writing the tracks")?;
    }

    let stats = chain.track.stats();
    let biases = chain.bias.biases().to_vec();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: {} reports ({} radar, {} ADS-B), {} tracks, {} straight sections, {} track pieces (system plane: {})",
        args.input.input.display(),
        read.reports,
        read.radar_reports,
        read.reports - read.radar_reports,
        stats.tracks,
        stats.sections,
        stats.pieces,
        input.plane_from
    );
    for id in &read.radars_without_position {
        let _ = writeln!(
            text,
            "radar {id}: no position known (no --sensors entry, no CAT034 I120): its plots were not used"
        );
    }
    let (own, regional) = read.builder.geometric_height_plots;
    if own + regional > 0 {
        let _ = writeln!(
            text,
            "radar plots at the geometric height: {own} from their aircraft's ADS-B, {regional} from the atmosphere learned from every ADS-B aircraft (--no-geometric-height: at Mode C)"
        );
    }
    let _ = writeln!(text);
    let mut brows = bias_rows(&biases, truth);
    let mut lrows = latency_rows(&finals, truth);
    let bound = bound.and_then(|b| b.finish());
    if let Some(b) = &bound {
        eval::add_bounds(&mut brows, &mut lrows, &finals, b);
    }
    text += &bias_table(
        match args.method {
            super::montecarlo::Method::Information => {
                "1. Radar biases (bias-augmented filter per straight section, radars only; information-form fusion)"
            }
            super::montecarlo::Method::Thesis => {
                "1. Radar biases (bias-augmented filter per straight section, radars only; the thesis' weighted mean)"
            }
            super::montecarlo::Method::Joint => {
                "1. Radar biases (joint estimate of every radar term and every UL, radar plots and ADS-B)"
            }
        },
        &brows,
    );
    let _ = writeln!(text, "   {TIME_CONVENTION}");
    let _ = writeln!(text);

    let _ = writeln!(
        text,
        "2. ADS-B uncompensated latency per aircraft (UL > 0: reported position behind the aircraft; relative to the radars' mean clock)"
    );
    let _ = write!(
        text,
        "  {:<8} {:<9} {:>10} {:>8} {:>9}",
        "address", "callsign", "UL (ms)", "σ (ms)", "cover (s)"
    );
    if truth.is_some() {
        let _ = write!(text, " {:>10} {:>10}", "truth (ms)", "error (ms)");
    }
    if bound.is_some() {
        let _ = write!(text, " {:>9}", "CRLB (ms)");
    }
    let _ = writeln!(text);
    for r in &lrows {
        let _ = write!(
            text,
            "  {:<8} {:<9} {:>10.1} {:>8.1} {:>9.0}",
            r.target_address,
            r.callsign.as_deref().unwrap_or("-"),
            r.estimate_s * 1e3,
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
    let long: Vec<&eval::LatencyRow> = lrows
        .iter()
        .filter(|r| r.coverage_s >= 600.0 && r.error_s.is_some())
        .collect();
    let ul_rms = (!long.is_empty()).then(|| {
        (long
            .iter()
            .map(|r| r.error_s.unwrap_or(0.0).powi(2))
            .sum::<f64>()
            / long.len() as f64)
            .sqrt()
    });
    let ul_mean = (!long.is_empty())
        .then(|| long.iter().map(|r| r.error_s.unwrap_or(0.0)).sum::<f64>() / long.len() as f64);
    if let (Some(rms), Some(mean)) = (ul_rms, ul_mean) {
        let _ = writeln!(
            text,
            "  UL error over the {} aircraft with ≥ 10 min of coverage: RMS {:.1} ms, mean {:+.1} ms",
            long.len(),
            rms * 1e3,
            mean * 1e3
        );
        let bounds: Vec<f64> = long.iter().filter_map(|r| r.crlb_s).collect();
        if bounds.len() == long.len() {
            let b = (bounds.iter().map(|b| b * b).sum::<f64>() / bounds.len() as f64).sqrt();
            let _ = writeln!(
                text,
                "  their Cramér–Rao bound (the data as simulated, radar biases unknown): RMS {:.1} ms — one run's RMS error scatters around it (`survfuse montecarlo` for many)",
                b * 1e3
            );
        }
    }
    let _ = writeln!(text);

    let mut verdict = String::new();
    let mut errs_json = serde_json::Value::Null;
    if let Some(s) = &scorer {
        let errs = s.errors();
        text += &reference_table(&errs);
        let get = |m, s| errs.get(&(m, s)).copied().unwrap_or_default();
        let (n, l) = (
            get(ErrorModel::Nacp, false),
            get(ErrorModel::Latency, false),
        );
        let (ns, ls) = (get(ErrorModel::Nacp, true), get(ErrorModel::Latency, true));
        if n.turn.n > 0 && l.turn.n > 0 {
            let gain = 100.0 * (1.0 - l.turn.rms_along_m / n.turn.rms_along_m);
            verdict = format!(
                "Verdict: in turns the latency model cuts the reference's RMS along-track error by {gain:.0} % ({:.1} → {:.1} m, lag {:.1} → {:.1} m) with the thesis' filter, and to {:.1} m with the RTS smoother; overall horizontal RMS {:.1} m (filter), {:.1} m (smoother).",
                n.turn.rms_along_m,
                l.turn.rms_along_m,
                n.turn.mean_along_m,
                l.turn.mean_along_m,
                ls.turn.rms_along_m,
                l.all.rms_horizontal_m,
                ls.all.rms_horizontal_m
            );
        }
        errs_json = json!({
            "nacp": stats_json(&n),
            "latency": stats_json(&l),
            "nacp_smoothed": stats_json(&ns),
            "latency_smoothed": stats_json(&ls),
            "turn_threshold_rad_s": EvalParams::default().turn_threshold_rad_s,
        });
    } else {
        let _ = writeln!(
            text,
            "3. Reference trajectories: {} built (track pieces × NACp and latency models × filter and smoother); no truth to compare with.",
            digest.trajectories()
        );
    }
    let other = match (&args.tracks, tscore.as_mut(), truth) {
        (Some(path), Some(s), Some(t)) => Some(score_cat062(
            path,
            &mut s[2],
            t,
            &input.plane,
            args.tracks_period,
        )?),
        _ => None,
    };
    let mut tracks_json = serde_json::Value::Null;
    if let Some(f) = fusion.borrow().as_ref() {
        let (sc, sr) = f.stats();
        cost.sort_by(f32::total_cmp);
        let q = |p: f64| {
            cost.get(((cost.len() as f64 - 1.0) * p).round() as usize)
                .copied()
                .unwrap_or(0.0)
        };
        let (c50, c99) = (q(0.5), q(0.99));
        let scores = tscore.as_ref().map(|s| [s[0].score(), s[1].score()]);
        let _ = writeln!(text);
        text += &tracks_table(scores.as_ref(), &sc, sr.as_ref(), f.period_s(), c50, c99);
        tracks_json = json!({
            "period_s": f.period_s(),
            "outputs": snapshots,
            "corrected": {"score": scores.as_ref().map(|s| &s[0]), "stats": sc},
            "raw": {"score": scores.as_ref().map(|s| &s[1]), "stats": sr},
            "update_cost_us": {"p50": c50, "p99": c99},
        });
        if let (Some((path, n)), Some(s)) = (&other, tscore.as_ref()) {
            let o = s[2].score();
            text += &other_table(path, *n, &o, f.period_s());
            tracks_json["other"] = json!({"input": path, "records": n, "score": o});
        }
    }
    if !verdict.is_empty() {
        let _ = writeln!(text, "\n{verdict}");
    }

    let mut plots = Vec::new();
    if let (Some(dir), Some(t), Some(p)) = (&args.plots, truth, &picker) {
        let (refs, adsb) = p.picked();
        plots = eval::plots::write_all(dir, t, &input.plane, refs, adsb, &lrows)?;
    }
    let json = json!({
        "input": args.input.input.display().to_string(),
        "convention": TIME_CONVENTION,
        "method": args.method.name(),
        "radar_bias": brows,
        "latency": lrows,
        "latency_error_rms_s": ul_rms,
        "latency_error_mean_s": ul_mean,
        "reference": errs_json,
        "reference_digest": digest,
        "tracks": tracks_json,
        "verdict": verdict,
        "counts": {
            "reports": read.reports,
            "tracks": stats.tracks,
            "segments": stats.sections,
            "pieces": stats.pieces,
            "reference_trajectories": digest.trajectories(),
            "late_reports": stats.late,
            "peak_reports_held": stats.peak_held,
        },
    });
    let lost_data = read.builder.decoder().stats.errors_total() > 0
        || read.source.lost_data()
        || !read.radars_without_position.is_empty();
    Ok(Evaluation {
        text,
        json,
        plots,
        lost_data,
    })
}
