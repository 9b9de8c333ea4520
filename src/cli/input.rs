//! Reading an ASTERIX input for the offline commands, as a stream: the file is read once
//! (datagram by datagram, never whole) and its reports go through the streaming core as
//! they come, so memory does not grow with the file. The system plane comes from the flags,
//! the truth, the sensor table, or the start of the input ([`survfuse::report::PlaneFinder`],
//! which reads only as far as it needs).

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::PathBuf;

use anyhow::Context;

use survfuse::asterix::redundancy::LineCounts;
use survfuse::geo::{Geodetic, SystemPlane};
use survfuse::report::{PlaneFinder, Report, ReportBuilder, ReportOptions};
use survfuse::sensors::Sensors;
use survfuse::sim::truth::Truth;
use survfuse::source::{self, Framing, SourceOptions, SourceStats};

/// Flags shared by the offline commands.
#[derive(Debug, Clone, clap::Args)]
pub struct InputArgs {
    /// ASTERIX input: raw file, pcap or pcapng. Give it more than once for redundant lines
    /// (line A, line B, …): they are merged in time order and each record is passed once.
    #[arg(long, required = true)]
    pub input: Vec<PathBuf>,
    /// With several `--input` lines: a record equal byte for byte to one passed within this
    /// many seconds (its time of day) is a copy, dropped and counted against its line.
    #[arg(long, default_value_t = survfuse::asterix::redundancy::DEFAULT_WINDOW_S, value_parser = parse_window)]
    pub duplicate_window: f64,
    /// Sensor table (sensors.json); radars missing from it are learned from CAT034 I120.
    #[arg(long)]
    pub sensors: Option<PathBuf>,
    /// Truth file (truth.jsonl from `survfuse simulate`) to compare with.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// System reference point `LAT,LON` in degrees (default: the truth's, else the centroid
    /// of the sensor table, else of the radars' CAT034 I120 positions, else of the first
    /// ADS-B positions).
    #[arg(long, value_parser = parse_lat_lon)]
    pub reference: Option<(f64, f64)>,
    /// pcap: only UDP datagrams to this destination port.
    #[arg(long)]
    pub port: Option<u16>,
    /// How the input is framed (default: detected from its content).
    #[arg(long, default_value_t = Framing::Auto, value_parser = framing_parser())]
    pub framing: Framing,
    /// Edition of a category: `21=0.26`, `21@SAC/SIC=0.26` (repeatable; default auto).
    #[arg(long = "edition", value_name = "CAT[@SAC/SIC]=EDITION", value_parser = parse_edition)]
    pub editions: Vec<String>,
    /// Place radar plots at their Mode C pressure altitude taken as height, not at the
    /// aircraft's ADS-B geometric height (the default when its ADS-B reports give both).
    #[arg(long)]
    pub no_geometric_height: bool,
}

fn parse_edition(s: &str) -> Result<String, String> {
    survfuse::asterix::Editions::default().set(s)?;
    Ok(s.to_string())
}

fn parse_window(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(w) if w.is_finite() && w >= 0.0 => Ok(w),
        _ => Err("a number of seconds, 0 or more".into()),
    }
}

fn parse_lat_lon(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or("expected LAT,LON")?;
    let (lat, lon): (f64, f64) = (
        a.trim().parse().map_err(|_| "bad latitude")?,
        b.trim().parse().map_err(|_| "bad longitude")?,
    );
    if !(lat.abs() <= 89.0 && lon.abs() <= 180.0) {
        return Err("latitude within ±89°, longitude within ±180°".into());
    }
    Ok((lat, lon))
}

/// An input ready to be read.
pub struct Input {
    /// The system plane.
    pub plane: SystemPlane,
    /// How the plane was chosen.
    pub plane_from: String,
    /// Known sensors.
    pub sensors: Sensors,
    /// The truth, if given.
    pub truth: Option<Truth>,
    paths: Vec<PathBuf>,
    duplicate_window_s: f64,
    options: SourceOptions,
    editions: survfuse::asterix::Editions,
    geometric_height: bool,
}

/// What reading the input gave besides the reports.
pub struct Read {
    /// Source counters.
    pub source: SourceStats,
    /// The report builder at the end (decoder counters, rejections, sensors learned).
    pub builder: ReportBuilder,
    /// Radars whose plots could not be placed.
    pub radars_without_position: Vec<survfuse::asterix::item::DataSourceId>,
    /// Reports handed on.
    pub reports: u64,
    /// Of them, radar plots.
    pub radar_reports: u64,
    /// With several lines: each line's name and counts.
    pub lines: Vec<(String, LineCounts)>,
}

impl Read {
    /// The lines' counts for the results JSON (empty for a single input).
    pub fn line_results(&self) -> Vec<survfuse::results::LineSummary> {
        self.lines
            .iter()
            .map(|(name, c)| survfuse::results::LineSummary {
                input: name.clone(),
                records: c.records,
                duplicates: c.duplicates,
                only_here: c.only_here,
            })
            .collect()
    }

    /// One summary line per redundant line (none for a single input): what it delivered,
    /// the copies dropped, and what only it had.
    pub fn line_summary(&self) -> Vec<String> {
        self.lines
            .iter()
            .enumerate()
            .map(|(i, (name, c))| c.describe(i, name))
            .collect()
    }
}

impl InputArgs {
    /// The input's name for summaries: its path, or the lines' joined by ` + `.
    pub fn name(&self) -> String {
        self.input
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" + ")
    }

    /// Opens the input: sensor table, truth, system plane (looking at the start of the file
    /// if nothing else gives it).
    pub fn open(&self) -> anyhow::Result<Input> {
        let truth = match &self.truth {
            Some(p) => Some(Truth::load(p)?),
            None => None,
        };
        let sensors = match &self.sensors {
            Some(p) => Sensors::load(p)?,
            None => Sensors::default(),
        };
        let (reference, plane_from) = if let Some((lat, lon)) = self.reference {
            (
                Geodetic::from_degrees(lat, lon, 0.0),
                "--reference".to_string(),
            )
        } else if let Some(t) = &truth {
            (t.reference, "the truth file's reference point".to_string())
        } else {
            let mut finder = PlaneFinder::default();
            if sensors.is_empty() {
                finder.look_at(&mut *source::open_file(
                    &self.input[0],
                    &self.source_options(),
                )?)?;
            }
            finder.decide(&sensors).with_context(|| {
                format!(
                    "{}: nothing places the system plane: give --reference LAT,LON or --sensors (no radar position from CAT034 I120 and no ADS-B position in the first {} datagrams)",
                    self.input[0].display(),
                    finder.datagrams
                )
            })?
        };
        Ok(Input {
            plane: SystemPlane::new(reference),
            plane_from,
            sensors,
            truth,
            paths: self.input.clone(),
            duplicate_window_s: self.duplicate_window,
            options: self.source_options(),
            geometric_height: !self.no_geometric_height,
            editions: survfuse::asterix::Editions::parse(self.editions.iter().map(|s| s.as_str()))
                .map_err(|e| anyhow::anyhow!("--edition {e}"))?,
        })
    }

    fn source_options(&self) -> SourceOptions {
        SourceOptions {
            port: self.port,
            idle_timeout_s: None,
            framing: self.framing,
            allow_from: Vec::new(),
        }
    }
}

fn progress_bar(size: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() || size == 0 {
        return None;
    }
    let pb = indicatif::ProgressBar::new(size);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} reading {bytes}/{total_bytes} [{bar:30}] {bytes_per_sec}, {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    Some(pb)
}

impl Input {
    /// Reads the input once, handing every report to `on_report` in file order.
    pub fn read(&self, mut on_report: impl FnMut(Report)) -> anyhow::Result<Read> {
        let mut options = ReportOptions::for_plane(self.plane);
        options.sensors = self.sensors.clone();
        options.editions = self.editions.clone();
        options.geometric_height = self.geometric_height;
        let several = self.paths.len() > 1;
        if several {
            options.redundancy_window_s = Some(self.duplicate_window_s);
        }
        let mut b = ReportBuilder::new(options);
        let mut src = source::Lines::or_single(
            self.paths
                .iter()
                .map(|p| source::open_file(p, &self.options))
                .collect::<Result<Vec<_>, _>>()?,
        );
        let pb = progress_bar(src.size_hint().unwrap_or(0));
        let (mut n, mut radar) = (0u64, 0u64);
        let mut count = |r: Report| {
            n += 1;
            if r.is_radar() {
                radar += 1;
            }
            on_report(r);
        };
        let mut last_shown = 0u64;
        let source = src.run(&mut |d| {
            b.push_line_datagram(d.line, d.payload, &mut count, |_| {});
            if let (Some(pb), Some(o)) = (&pb, d.file_offset)
                && o >= last_shown + (1 << 20)
            {
                last_shown = o;
                pb.set_position(o);
            }
            ControlFlow::Continue(())
        })?;
        let radars_without_position = b.radars_without_position();
        b.finish(&mut count);
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        let lines = match b.lines() {
            Some(counts) if several => self
                .paths
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    (
                        p.display().to_string(),
                        counts.get(i).copied().unwrap_or_default(),
                    )
                })
                .collect(),
            _ => Vec::new(),
        };
        Ok(Read {
            source,
            builder: b,
            radars_without_position,
            reports: n,
            radar_reports: radar,
            lines,
        })
    }
}

/// `--framing`: one of [`Framing::NAMES`], listed in the help.
pub fn framing_parser() -> impl clap::builder::TypedValueParser<Value = Framing> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(["auto", "raw", "pcap", "final", "gps", "oradis"])
        .map(|s| s.parse::<Framing>().unwrap_or_default())
}

/// One line for the radars whose plots could not be placed for want of their position, or
/// None when every radar was placed. Their plots are counted as rejected
/// (`unknown_radar_position`), not lost: the sensor table gives what is missing.
pub fn unplaced_radars(ids: &[survfuse::asterix::item::DataSourceId]) -> Option<String> {
    if ids.is_empty() {
        return None;
    }
    let ids: Vec<String> = ids.iter().map(|id| id.to_string()).collect();
    Some(format!(
        "no position for radar(s) {}: not in a sensor table (--sensors FILE) and no CAT034 I120 in their data; their plots were not placed",
        ids.join(", ")
    ))
}
