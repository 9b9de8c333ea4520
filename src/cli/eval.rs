//! `survfuse eval`: the whole chain — radar biases, UL per aircraft, reference trajectories
//! with both ADS-B error models — with three tables against truth, a verdict, JSON and PNGs.
//!
//! The input is read once, as a stream, through the same streaming core the nodes run:
//! reference trajectories are scored against truth as each track piece's come out, so memory
//! does not grow with the input.

use std::path::PathBuf;

use anyhow::Context;

use super::Outcome;
use super::input::InputArgs;
use survfuse::associate::SegmentParams;
use survfuse::estimate::bias::Combine;
use survfuse::eval::run::{EvalOptions, Evaluator, TrackWriters, TrackerOptions};
use survfuse::results::Results;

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
    #[arg(long, default_value_t = Combine::Information, value_parser = super::method_parser())]
    pub method: Combine,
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
    /// What it prints.
    pub text: String,
    /// Its results.
    pub results: Results,
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// Whether input was skipped or could not be placed.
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
        std::fs::write(p, serde_json::to_string_pretty(&e.results)? + "\n")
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

/// A file to write into, for an optional flag.
fn create(p: &Option<PathBuf>) -> anyhow::Result<Option<Box<dyn std::io::Write>>> {
    p.as_ref()
        .map(|p| {
            std::fs::File::create(p)
                .map(|f| Box::new(std::io::BufWriter::new(f)) as Box<dyn std::io::Write>)
                .with_context(|| format!("creating {}", p.display()))
        })
        .transpose()
}

/// Feeds the CAT062 system tracks in `path` to `ev` (after its end): another SDPS's tracks,
/// scored against the same truth. Returns the file's name.
fn score_cat062(
    path: &std::path::Path,
    ev: &mut Evaluator<'_>,
    truth: &survfuse::sim::truth::Truth,
    plane: &survfuse::geo::SystemPlane,
) -> anyhow::Result<String> {
    use survfuse::asterix::{Decoder, Record};
    let name = path.display().to_string();
    let mut src = survfuse::source::open(&name, &survfuse::source::SourceOptions::default())
        .with_context(|| format!("--tracks {name}"))?;
    let mut dec = Decoder::with_categories(vec![62]);
    let near = truth.start_s + truth.duration_s / 2.0;
    src.run(&mut |d| {
        dec.decode(
            d.payload,
            0,
            |r| {
                if let Record::Cat062(c) = r.record
                    && let Some(t) = survfuse::eval::tracks::track_from_cat062(c, plane, near)
                {
                    ev.score_other(t);
                }
            },
            |_| {},
        );
        std::ops::ControlFlow::Continue(())
    })
    .with_context(|| format!("--tracks {name}"))?;
    if dec.stats.errors_total() > 0 {
        tracing::warn!(
            "--tracks {name}: {} decode errors (the records before each were scored)",
            dec.stats.errors_total()
        );
    }
    Ok(name)
}

/// Runs the chain on the input and builds the report.
pub fn evaluate(args: &Args) -> anyhow::Result<Evaluation> {
    use std::fmt::Write as _;
    let input = args.input.open()?;
    let truth = input.truth.as_ref();
    let options = EvalOptions {
        method: args.method,
        reference_sigma_accel_mps2: args.reference_sigma_accel,
        max_section_s: args.max_section_s,
        tracker: (!args.no_tracker).then_some(TrackerOptions {
            period_s: args.tracks_period,
            ehs: !args.no_ehs,
            fleet_prior: !args.no_fleet_prior,
            provisional_ul: !args.no_provisional_ul,
            early_biases: !args.no_early_biases,
        }),
        pick_plots: args.plots.is_some(),
    };
    let writers = TrackWriters {
        cat062: create(&args.cat062)?,
        jsonl: create(&args.tracks_jsonl)?,
    };
    let mut ev = Evaluator::new(options, input.plane, truth, writers);
    let read = input.read(|r| ev.push(r))?;
    ev.end();
    let other = match (&args.tracks, truth) {
        (Some(path), Some(t)) => Some(score_cat062(path, &mut ev, t, &input.plane)?),
        _ => None,
    };
    let out = ev.finish(other)?;
    let mut results = out.results;
    results.input = Some(args.input.name());
    results.lines = read.line_results();
    let counts = results.counts.get_or_insert_with(Default::default);
    counts.reports = read.reports;

    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: {} reports ({} radar, {} ADS-B), {} tracks, {} straight sections, {} track pieces (system plane: {})",
        args.input.name(),
        read.reports,
        read.radar_reports,
        read.reports - read.radar_reports,
        counts.tracks,
        counts.segments,
        counts.pieces.unwrap_or(0),
        input.plane_from
    );
    for line in read.line_summary() {
        let _ = writeln!(text, "{line}");
    }
    if let Some(line) = super::input::unplaced_radars(&read.radars_without_position) {
        let _ = writeln!(text, "{line}");
    }
    let (own, regional) = read.builder.geometric_height_plots;
    if own + regional > 0 {
        let _ = writeln!(
            text,
            "radar plots at the geometric height: {own} from their aircraft's ADS-B, {regional} from the atmosphere learned from every ADS-B aircraft (--no-geometric-height: at Mode C)"
        );
    }
    let _ = writeln!(text);
    text += &out.tables;

    let mut plots = Vec::new();
    if let (Some(dir), Some(t), Some(p)) = (&args.plots, truth, &out.plots) {
        let (refs, adsb) = p.picked();
        plots =
            survfuse::eval::plots::write_all(dir, t, &input.plane, refs, adsb, &results.latency)?;
    }
    let lost_data = read.builder.decoder().stats.errors_total() > 0 || read.source.lost_data();
    Ok(Evaluation {
        text,
        results,
        plots,
        lost_data,
    })
}
