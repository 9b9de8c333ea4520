//! `survfuse bench`: the project's own throughput figures on a simulated feed — typed
//! ASTERIX decode, the whole offline chain, the four nodes as separate processes over DDS on
//! loopback (with a loss check), bag recording and reading, replaying a bag of the raw
//! feed through the four processes, and (`live`, asked for by name since it is paced) the
//! per-report latency of the corrected streams and when the first estimates appear —
//! printed as a table.
//!
//! The criterion benches (`cargo bench`) measure the same kernels with statistics; this
//! command measures what a user runs, end to end, on their machine.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;
use serde_yaml_ng::Value;

use super::Outcome;
use survfuse::bench::{self, si};
use survfuse::launch::NodeSpec;
use survfuse::nodes::bus::{Bus, DdsSettings};
use survfuse::pipeline;
use survfuse::report::ReportOptions;
use survfuse::ros::convert::{adsb_report, radar_plot};
use survfuse::ros::msg::{AsterixPacket, StreamStatus, Time};
use survfuse::ros::topics;
use survfuse::sim::{Scenario, Simulation};

/// What to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, clap::ValueEnum)]
pub enum What {
    /// Typed decode of every record of the feed, in memory.
    Decode,
    /// Reports, association, segmentation, radar biases, UL and reference trajectories.
    Chain,
    /// The four processing nodes as separate processes over DDS (loopback).
    Dds,
    /// Writing and reading a bag of the feed's packets and reports.
    Bag,
    /// Replaying a bag of the raw feed, as fast as possible, through the four processes.
    Replay,
    /// A paced replay (`--rate`) through the four processes: per-report latency from ingest
    /// receiving a datagram to the corrected report being published, and the data time at
    /// which the first radar biases and the first UL appear.
    Live,
    /// The `fusion_tracker` node fed the feed's corrected streams from a bag, as fast as it
    /// takes them (how many times real time it keeps up with).
    Tracker,
}

/// Arguments of `survfuse bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Figures to measure (default: all but `live`, which takes the feed's duration / --rate).
    #[arg(value_enum)]
    pub what: Vec<What>,
    /// The scenario whose feed is measured: a preset or a scenario YAML file.
    #[arg(long, default_value = "thesis")]
    pub scenario: String,
    /// Repeat the in-memory figures for at least this long, s.
    #[arg(long, default_value_t = 2.0)]
    pub min_seconds: f64,
    /// DDS domain of the node-set figure (pick a free one if 77 is in use).
    #[arg(long, default_value_t = 77)]
    pub domain_id: u16,
    /// `live`: the pace, a factor on real time (1 = as recorded).
    #[arg(long, default_value_t = 30.0)]
    pub rate: f64,
    /// `live`: replay only the first minutes of the feed (default: all of it).
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Print the figures as one JSON document (scenario, machine, and per figure its text,
    /// `value` and `unit`) instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `survfuse bench --json`: what was measured, where, and the figures.
#[derive(Debug, serde::Serialize)]
struct BenchJson<'a> {
    scenario: &'a str,
    seed: u64,
    datagrams: usize,
    machine: String,
    lost_data: bool,
    figures: &'a [Row],
}

/// One line of the table.
type Row = survfuse::bench::Figure;

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let mut what = args.what.clone();
    if what.is_empty() {
        what = vec![
            What::Decode,
            What::Chain,
            What::Dds,
            What::Bag,
            What::Replay,
            What::Tracker,
        ];
    }
    what.sort();
    what.dedup();
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate < 1e6) {
        anyhow::bail!("--rate {}: a positive factor on real time", args.rate);
    }
    if args.minutes.is_some_and(|m| !(m.is_finite() && m > 0.0)) {
        anyhow::bail!("--minutes: a positive number of minutes");
    }
    let scenario = Scenario::load(&args.scenario)?;
    let sim = Simulation::run(&scenario)?;
    let datagrams: Vec<&[u8]> = sim.datagrams.iter().map(|d| d.bytes.as_slice()).collect();
    let mut rows = Vec::new();
    let mut lost = false;
    eprintln!(
        "survfuse bench: scenario '{}' (seed {}), {} datagrams; {}",
        scenario.name,
        scenario.seed,
        sim.datagrams.len(),
        bench::machine()
    );
    for w in what {
        match w {
            What::Decode => rows.push(bench::decode(&datagrams, args.min_seconds)),
            What::Chain => rows.push(bench::chain(
                &datagrams,
                &report_options(&scenario, &sim),
                args.min_seconds,
            )),
            What::Dds => {
                for arrays in [false, true] {
                    let (r, l) = dds(&scenario, &sim, args.domain_id, Mode::Direct { arrays })?;
                    lost |= l;
                    rows.extend(r);
                }
            }
            What::Bag => rows.extend(bag(&scenario, &sim)?),
            What::Replay => {
                let (r, l) = dds(&scenario, &sim, args.domain_id, Mode::Replay)?;
                lost |= l;
                rows.extend(r);
            }
            What::Live => {
                let mode = Mode::Live {
                    rate: args.rate,
                    minutes: args.minutes,
                };
                let (r, l) = dds(&scenario, &sim, args.domain_id, mode)?;
                lost |= l;
                rows.extend(r);
            }
            What::Tracker => {
                let (r, l) = tracker(&scenario, &sim, args.domain_id)?;
                lost |= l;
                rows.extend(r);
            }
        }
    }
    let fw = rows
        .iter()
        .map(|r| r.figure.chars().count())
        .max()
        .unwrap_or(0)
        .max(6);
    let ww = rows
        .iter()
        .map(|r| r.work.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    if args.json {
        let doc = BenchJson {
            scenario: &scenario.name,
            seed: scenario.seed,
            datagrams: sim.datagrams.len(),
            machine: bench::machine(),
            lost_data: lost,
            figures: &rows,
        };
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(if lost { Outcome::LostData } else { Outcome::Ok });
    }
    println!("{:<fw$} {:<ww$} {:>9}  rate", "figure", "work", "time (s)");
    for r in &rows {
        println!(
            "{:<fw$} {:<ww$} {:>9.3}  {}",
            r.figure, r.work, r.seconds, r.rate
        );
    }
    Ok(if lost { Outcome::LostData } else { Outcome::Ok })
}

/// How the bench reads the simulated feed: in the scenario's plane, with its sensors.
fn report_options(scenario: &Scenario, sim: &Simulation) -> ReportOptions {
    let mut o = ReportOptions::for_plane(scenario.plane());
    o.sensors = sim.sensors();
    o
}

/// What every node of a bench run is given: the scenario's reference point and date, and
/// the DDS domain.
fn node_params(scenario: &Scenario, domain: u16) -> Vec<(&'static str, Value)> {
    vec![
        (
            "reference_lat_deg",
            Value::from(scenario.system_reference.lat_deg),
        ),
        (
            "reference_lon_deg",
            Value::from(scenario.system_reference.lon_deg),
        ),
        ("date", Value::from(scenario.date.clone())),
        ("domain_id", Value::from(u64::from(domain))),
    ]
}

fn spec(exec: &str, params: &[(&str, Value)]) -> NodeSpec {
    NodeSpec::new(exec, &[], params.to_vec())
}

fn count(s: &StreamStatus, out: bool, topic: &str) -> u64 {
    let (t, c) = if out {
        (&s.topics_out, &s.counts_out)
    } else {
        (&s.topics_in, &s.counts_in)
    };
    t.iter()
        .zip(c)
        .filter(|(n, _)| *n == topic)
        .map(|(_, c)| *c)
        .sum()
}

/// A scratch directory removed on drop.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn bag(scenario: &Scenario, sim: &Simulation) -> anyhow::Result<Vec<Row>> {
    let dir =
        Scratch(std::env::temp_dir().join(format!("survfuse-bench-bag-{}", std::process::id())));
    let o = report_options(scenario, sim);
    let reps = pipeline::reports(sim.datagrams.iter().map(|d| d.bytes.as_slice()), o).reports;
    let days = survfuse::time::parse_date(&scenario.date).unwrap_or(0);
    let plane = scenario.plane();
    let plots: Vec<_> = reps
        .iter()
        .filter_map(|r| radar_plot(r, days, &plane, Default::default()))
        .collect();
    let adsb: Vec<_> = reps
        .iter()
        .filter_map(|r| adsb_report(r, days, &plane, Default::default()))
        .collect();
    survfuse::ros::bench::bag(&dir.0, &packets(scenario, sim), &plots, &adsb)
}

/// The feed's datagrams as AsterixPacket messages, stamped with their emission times.
fn packets(scenario: &Scenario, sim: &Simulation) -> Vec<AsterixPacket> {
    let days = survfuse::time::parse_date(&scenario.date).unwrap_or(0);
    let d: Vec<(f64, &[u8])> = sim
        .datagrams
        .iter()
        .map(|d| (d.t_emit_s, d.bytes.as_slice()))
        .collect();
    survfuse::ros::bench::packets(days, &d)
}

/// How the node set is fed.
#[derive(Debug, Clone, Copy)]
enum Mode {
    /// ingest reads the raw file; with `arrays`, it publishes each datagram's reports as one
    /// message (its `publish_arrays`).
    Direct { arrays: bool },
    /// replay a bag of the packets, unpaced.
    Replay,
    /// replay a bag of the packets at `rate` × real time, watching the corrected streams.
    Live { rate: f64, minutes: Option<f64> },
}

/// What a subscriber of the corrected streams and the estimates saw.
#[derive(Debug, Default)]
struct Watched {
    /// published − received (ingest), s, per corrected report.
    in_nodes_s: Vec<f64>,
    /// arrival at this subscriber − received (ingest), s.
    to_subscriber_s: Vec<f64>,
    /// Corrected reports that carried a correction.
    corrected: u64,
    /// Data time (UTC, s) of the first SensorBias with radars and of the first UL.
    first_bias_s: Option<f64>,
    first_ul_s: Option<f64>,
    /// published − received (ingest, of the report of the last update), s, per system
    /// track published on update.
    tracks_s: Vec<f64>,
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    v[k.min(v.len() - 1)]
}

fn wall_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Subscribes to the corrected streams and the estimates, recording into `w`.
fn watch_live(
    bus: &Bus,
    w: std::sync::Arc<std::sync::Mutex<Watched>>,
) -> anyhow::Result<Vec<tokio::task::JoinHandle<()>>> {
    use survfuse::ros::msg::{CorrectedAdsbReport, CorrectedPlot, LatencyEstimate, SensorBias};
    let mut plots = bus.subscriber::<CorrectedPlot>(topics::PLOTS_CORRECTED)?;
    let mut adsb = bus.subscriber::<CorrectedAdsbReport>(topics::ADSB_CORRECTED)?;
    let mut bias = bus.subscriber::<SensorBias>(topics::SENSOR_BIAS)?;
    let mut ul = bus.subscriber::<LatencyEstimate>(topics::LATENCY)?;
    let mut tracks = bus.subscriber::<survfuse::ros::msg::SystemTrack>(topics::TRACKS)?;
    let record = |w: &std::sync::Arc<std::sync::Mutex<Watched>>, rec: Time, publ: Time, c: bool| {
        let now = wall_now_s();
        if let Ok(mut w) = w.lock() {
            w.in_nodes_s.push(publ.unix_s() - rec.unix_s());
            w.to_subscriber_s.push(now - rec.unix_s());
            w.corrected += u64::from(c);
        }
    };
    let (w1, w2, w3, w4, w5) = (w.clone(), w.clone(), w.clone(), w.clone(), w);
    Ok(vec![
        tokio::spawn(async move {
            while let Some(m) = plots.recv().await {
                record(&w1, m.received, m.published, m.corrected);
            }
        }),
        tokio::spawn(async move {
            while let Some(m) = adsb.recv().await {
                record(&w2, m.received, m.published, m.corrected);
            }
        }),
        tokio::spawn(async move {
            while let Some(m) = bias.recv().await {
                if !m.radars.is_empty()
                    && m.trajectories > 0
                    && let Ok(mut w) = w3.lock()
                {
                    w.first_bias_s.get_or_insert(m.header.stamp.unix_s());
                }
            }
        }),
        tokio::spawn(async move {
            while let Some(m) = ul.recv().await {
                if m.pieces > 0
                    && let Ok(mut w) = w4.lock()
                {
                    w.first_ul_s.get_or_insert(m.header.stamp.unix_s());
                }
            }
        }),
        tokio::spawn(async move {
            while let Some(m) = tracks.recv().await {
                if m.received.unix_s() > 0.0
                    && let Ok(mut w) = w5.lock()
                {
                    w.tracks_s.push(m.published.unix_s() - m.received.unix_s());
                }
            }
        }),
    ])
}

/// What a node-set run gives: the launch's result, each node's final status by name, the
/// wall clock of the run, s, the processes' user and system CPU, s, and the UDP datagrams
/// the kernel dropped meanwhile for full receive buffers (machine-wide).
type NodeRun = (
    super::launch::LaunchResult,
    BTreeMap<String, StreamStatus>,
    f64,
    Option<(f64, f64)>,
    Option<u64>,
);

/// The kernel's count of UDP datagrams dropped for a full receive buffer (`RcvbufErrors`
/// of /proc/net/snmp; machine-wide), where there is one.
fn udp_rcvbuf_errors() -> Option<u64> {
    let t = std::fs::read_to_string("/proc/net/snmp").ok()?;
    let mut udp = t.lines().filter(|l| l.starts_with("Udp:"));
    let (names, values) = (udp.next()?, udp.next()?);
    let i = names.split_whitespace().position(|n| n == "RcvbufErrors")?;
    values.split_whitespace().nth(i)?.parse().ok()
}

/// What RustDDS asks of the kernel for each of its sockets' receive buffers, bytes.
const DDS_RECEIVE_BUFFER: u64 = 8 << 20;

/// A row on the node processes' user and system CPU, per report of `reports`, if known.
fn cpu_row(figure: &str, cpu: Option<(f64, f64)>, reports: u64) -> Option<Row> {
    let (user, system) = cpu?;
    Some(Row {
        figure: figure.into(),
        work: format!("user {user:.2} s + system {system:.2} s"),
        seconds: user + system,
        rate: format!(
            "{:.1} µs per report",
            (user + system) / reports.max(1) as f64 * 1e6
        ),
        value: Some((user + system) / reports.max(1) as f64 * 1e6),
        unit: "µs CPU per report".into(),
    })
}

/// A row on the datagrams the kernel dropped during a node-set run, and why, if it did.
fn drops_row(label: &str, drops: Option<u64>) -> Option<Row> {
    let d = drops?;
    let cap = std::fs::read_to_string("/proc/sys/net/core/rmem_max")
        .ok()
        .and_then(|t| t.trim().parse::<u64>().ok());
    let why = match cap {
        Some(c) if d > 0 && c < DDS_RECEIVE_BUFFER => format!(
            "net.core.rmem_max {} KiB < the {} KiB RustDDS asks: sysctl -w net.core.rmem_max={DDS_RECEIVE_BUFFER}",
            c >> 10,
            DDS_RECEIVE_BUFFER >> 10
        ),
        _ => String::new(),
    };
    Some(Row {
        figure: format!("{label}: UDP datagrams the kernel dropped"),
        work: format!("{d} (buffers full; DDS repairs them, later)"),
        seconds: 0.0,
        rate: why,
        value: Some(d as f64),
        unit: "datagrams dropped".into(),
    })
}

/// Runs `specs` as processes on DDS `domain` (loopback) until they end, collecting each
/// node's final status; with `live`, watching the corrected streams and the estimates too.
fn run_nodes(
    specs: &[NodeSpec],
    domain: u16,
    live: Option<std::sync::Arc<std::sync::Mutex<Watched>>>,
) -> anyhow::Result<NodeRun> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let (result, finals, wall, cpu, drops) = rt.block_on(async {
        let settings = DdsSettings {
            domain_id: domain,
            ..DdsSettings::default()
        };
        let bus = Bus::dds(&settings, "/", "survfuse_bench", BTreeMap::new())?;
        let mut status = bus.snapshot_subscriber::<StreamStatus>(topics::STATUS)?;
        let watchers = match live {
            Some(w) => watch_live(&bus, w)?,
            None => Vec::new(),
        };
        let shutdown = super::node::shutdown_on_signals();
        let t0 = Instant::now();
        let finals = std::sync::Arc::new(std::sync::Mutex::new(BTreeMap::new()));
        let f = finals.clone();
        let watch = tokio::spawn(async move {
            while let Some(s) = status.recv().await {
                if s.end_of_stream {
                    let name = s.node.rsplit('/').next().unwrap_or(&s.node).to_string();
                    if let Ok(mut f) = f.lock() {
                        f.entry(name).or_insert(s);
                    }
                }
            }
        });
        let cpu_before = super::node::children_cpu_s();
        let drops_before = udp_rcvbuf_errors();
        let result = super::launch::processes(specs, shutdown, false).await?;
        let wall = t0.elapsed().as_secs_f64();
        let drops = drops_before
            .zip(udp_rcvbuf_errors())
            .map(|(a, b)| b.saturating_sub(a));
        let cpu = cpu_before
            .zip(super::node::children_cpu_s())
            .map(|((u0, s0), (u1, s1))| (u1 - u0, s1 - s0));
        // the nodes repeat their final status until they exit; give the last one a moment
        tokio::time::sleep(Duration::from_millis(500)).await;
        watch.abort();
        for w in watchers {
            w.abort();
        }
        let finals: BTreeMap<String, StreamStatus> =
            finals.lock().map(|f| f.clone()).unwrap_or_default();
        anyhow::Ok((result, finals, wall, cpu, drops))
    })?;
    rt.shutdown_timeout(Duration::from_secs(1));
    result.outcome()?;
    Ok((result, finals, wall, cpu, drops))
}

fn dds(
    scenario: &Scenario,
    sim: &Simulation,
    domain: u16,
    mode: Mode,
) -> anyhow::Result<(Vec<Row>, bool)> {
    let replay = !matches!(mode, Mode::Direct { .. });
    let dir = Scratch(std::env::temp_dir().join(format!("survfuse-bench-{}", std::process::id())));
    std::fs::create_dir_all(&dir.0).with_context(|| format!("creating {}", dir.0.display()))?;
    let input = dir.0.join("asterix.ast");
    survfuse::sim::output::write_raw(&input, &sim.datagrams)
        .with_context(|| format!("writing {}", input.display()))?;
    let bag_dir = dir.0.join("packets");
    let mut pk = packets(scenario, sim);
    if let Mode::Live {
        minutes: Some(m), ..
    } = mode
        && let Some(t0) = pk.first().map(|p| p.header.stamp.unix_s())
    {
        pk.retain(|p| p.header.stamp.unix_s() - t0 <= m * 60.0);
    }
    let data_start_s = pk.first().map_or(0.0, |p| p.header.stamp.unix_s());
    let data_span_s = pk.last().map_or(0.0, |p| p.header.stamp.unix_s()) - data_start_s;
    if replay {
        survfuse::ros::bench::write_packets_bag(&bag_dir, &pk)?;
    }
    let common = node_params(scenario, domain);
    let mut ingest = common.to_vec();
    let mut specs = Vec::new();
    if replay {
        ingest.push(("input", Value::from("topic")));
        let mut r = common.to_vec();
        r.push(("bag", Value::from(path_str(&bag_dir))));
        let rate = match mode {
            Mode::Live { rate, .. } => rate.to_string(),
            _ => "max".to_string(),
        };
        r.push(("rate", Value::from(rate)));
        specs.push(spec("replay", &r));
    } else {
        ingest.push(("input", Value::from(path_str(&input))));
    }
    let arrays = matches!(mode, Mode::Direct { arrays: true });
    if arrays {
        ingest.push(("publish_arrays", Value::from(true)));
    }
    specs.extend([
        spec("asterix_ingest", &ingest),
        spec("track_association", &common),
        spec("radar_bias_estimator", &common),
        spec("adsb_latency_corrector", &common),
    ]);
    if matches!(mode, Mode::Live { .. }) {
        let mut t = common.to_vec();
        t.push(("on_every_update", Value::from(true)));
        // no periodic output: every track message then stands for one update
        t.push(("period_s", Value::from(0.0)));
        specs.push(spec("fusion_tracker", &t));
    }
    let names: Vec<String> = specs.iter().map(|s| s.args.name.clone()).collect();
    eprintln!(
        "  dds: starting {} node processes on DDS domain {domain} (loopback)…",
        specs.len()
    );
    let watched = std::sync::Arc::new(std::sync::Mutex::new(Watched::default()));
    let live = matches!(mode, Mode::Live { .. }).then(|| watched.clone());
    let (result, finals, wall, cpu, drops) = run_nodes(&specs, domain, live)?;
    let get = |n: &str| {
        finals
            .get(n)
            .with_context(|| format!("no final status from {n} on {}", topics::STATUS))
    };
    for n in &names {
        get(n)?;
    }
    let ing = get("asterix_ingest")?;
    let ass = get("track_association")?;
    let cor = get("adsb_latency_corrector")?;
    if let Mode::Live { rate, .. } = mode {
        let rep = get("replay")?;
        let sent = count(rep, true, topics::PACKETS);
        let got = count(ing, false, topics::PACKETS);
        let published =
            count(cor, true, topics::PLOTS_CORRECTED) + count(cor, true, topics::ADSB_CORRECTED);
        let mut w = watched
            .lock()
            .map_err(|_| anyhow::anyhow!("live watcher panicked"))?;
        let seen = w.in_nodes_s.len() as u64;
        let lossy = sent > got
            || seen < published
            || result
                .nodes
                .iter()
                .any(|(_, r)| r.as_ref().is_ok_and(|r| r.lost_data));
        let ms = |v: &mut Vec<f64>| {
            (
                percentile(v, 0.5) * 1e3,
                percentile(v, 0.99) * 1e3,
                v.iter().copied().fold(f64::NAN, f64::max) * 1e3,
            )
        };
        let (n50, n99, nmax) = ms(&mut w.in_nodes_s);
        let (s50, s99, smax) = ms(&mut w.to_subscriber_s);
        let n_tracks = w.tracks_s.len();
        let (t50, t99, tmax) = ms(&mut w.tracks_s);
        let first = |t: Option<f64>| {
            t.map_or("none".to_string(), |t| {
                format!("{:.1} min of data", (t - data_start_s) / 60.0)
            })
        };
        let label = format!("live {rate}×");
        return Ok((
            vec![
                Row {
                    figure: format!("{label}: ingest → corrected published"),
                    work: format!(
                        "{seen} of {published} reports seen ({} corrected)",
                        w.corrected
                    ),
                    seconds: data_span_s / rate,
                    rate: format!("p50 {n50:.2} ms, p99 {n99:.2} ms, max {nmax:.1} ms"),
                    value: Some(n50),
                    unit: "ms (p50)".into(),
                },
                Row {
                    figure: format!("{label}: ingest → system track published"),
                    work: format!("{n_tracks} track updates (fusion_tracker, on every update)"),
                    seconds: data_span_s / rate,
                    rate: format!("p50 {t50:.2} ms, p99 {t99:.2} ms, max {tmax:.1} ms"),
                    value: Some(t50),
                    unit: "ms (p50)".into(),
                },
                Row {
                    figure: format!("{label}: ingest → a subscriber"),
                    work: format!("{got} of {sent} packets, {data_span_s:.0} s of data"),
                    seconds: data_span_s / rate,
                    rate: format!("p50 {s50:.2} ms, p99 {s99:.2} ms, max {smax:.1} ms"),
                    value: Some(s50),
                    unit: "ms (p50)".into(),
                },
                Row {
                    figure: format!("{label}: first SensorBias / first UL"),
                    work: format!("{} / {}", first(w.first_bias_s), first(w.first_ul_s)),
                    seconds: wall,
                    rate: String::new(),
                    value: None,
                    unit: String::new(),
                },
            ],
            lossy,
        ));
    }
    if replay {
        let rep = get("replay")?;
        let sent = count(rep, true, topics::PACKETS);
        let got = count(ing, false, topics::PACKETS);
        let span_s = data_span_s;
        let e2e_s = cor.last_activity.unix_s() - rep.first_activity.unix_s();
        let lost = sent.saturating_sub(got);
        let lossy = lost > 0
            || result
                .nodes
                .iter()
                .any(|(_, r)| r.as_ref().is_ok_and(|r| r.lost_data));
        return Ok((
            vec![Row {
                figure: "replay: bag → four processes".into(),
                work: format!(
                    "{got} of {sent} packets{}, {span_s:.0} s of data",
                    if lost == 0 {
                        " (no loss)".to_string()
                    } else {
                        format!(" ({lost} LOST)")
                    }
                ),
                seconds: e2e_s,
                rate: format!("{:.0}× real time", span_s / e2e_s.max(1e-9)),
                value: Some(span_s / e2e_s.max(1e-9)),
                unit: "× real time".into(),
            }],
            lossy,
        ));
    }
    // with arrays, the counts are of arrays (one a datagram); the rates are of reports
    let (plots_t, adsb_t, unit, label) = if arrays {
        (
            topics::PLOT_ARRAYS,
            topics::ADSB_ARRAYS,
            "arrays",
            "dds, arrays",
        )
    } else {
        (topics::PLOTS, topics::ADSB, "reports", "dds")
    };
    let sent = count(ing, true, plots_t) + count(ing, true, adsb_t);
    let got = count(ass, false, plots_t) + count(ass, false, adsb_t);
    let reports = if arrays {
        pipeline::reports(
            sim.datagrams.iter().map(|d| d.bytes.as_slice()),
            report_options(scenario, sim),
        )
        .reports
        .len() as u64
    } else {
        sent
    };
    let lost = sent.saturating_sub(got);
    let span = |s: &StreamStatus| s.last_activity.unix_s() - s.first_activity.unix_s();
    let assoc_s = span(ass);
    let e2e_s = cor.last_activity.unix_s() - ing.first_activity.unix_s();
    let lossy = lost > 0
        || result
            .nodes
            .iter()
            .any(|(_, r)| r.as_ref().is_ok_and(|r| r.lost_data));
    let loss = if lost == 0 {
        "no loss".to_string()
    } else {
        format!("{lost} LOST")
    };
    let of_reports = if arrays {
        format!(", {reports} reports")
    } else {
        String::new()
    };
    let mut rows = vec![
        Row {
            figure: format!("{label}: ingest → association"),
            work: format!("{got} of {sent} {unit}{of_reports} ({loss})"),
            seconds: assoc_s,
            rate: si(reports as f64 / assoc_s.max(1e-9), "reports"),
            value: Some(reports as f64 / assoc_s.max(1e-9)),
            unit: "reports/s".into(),
        },
        Row {
            figure: format!("{label}: four processes end to end"),
            work: format!("first report → last result ({wall:.1} s wall)"),
            seconds: e2e_s,
            rate: si(reports as f64 / e2e_s.max(1e-9), "reports"),
            value: Some(reports as f64 / e2e_s.max(1e-9)),
            unit: "reports/s".into(),
        },
    ];
    // the four processes' CPU time (start-up and discovery included): steadier on a shared
    // machine than the wall clock, and what bounds the rate on a given number of cores
    rows.extend(cpu_row(
        &format!("{label}: CPU of the four processes"),
        cpu,
        reports,
    ));
    rows.extend(drops_row(label, drops));
    Ok((rows, lossy))
}

fn path_str(p: &Path) -> String {
    p.display().to_string()
}

/// The `fusion_tracker` node fed the feed's corrected streams by `replay` from a bag, as
/// fast as it takes them: how many times real time it keeps up with.
fn tracker(scenario: &Scenario, sim: &Simulation, domain: u16) -> anyhow::Result<(Vec<Row>, bool)> {
    let dir = Scratch(
        std::env::temp_dir().join(format!("survfuse-bench-tracker-{}", std::process::id())),
    );
    std::fs::create_dir_all(&dir.0).with_context(|| format!("creating {}", dir.0.display()))?;
    let bag_dir = dir.0.join("corrected");
    eprintln!("  tracker: correcting the feed into a bag…");
    let o = report_options(scenario, sim);
    let days = survfuse::time::parse_date(&scenario.date).unwrap_or(0);
    let bag = survfuse::ros::corrected::write_corrected_bag(
        &bag_dir,
        sim.datagrams.iter().map(|d| d.bytes.as_slice()),
        o,
        days,
    )?;
    let (n, span_s) = (bag.messages, bag.span_s);
    let common = node_params(scenario, domain);
    let mut r = common.to_vec();
    r.push(("bag", Value::from(path_str(&bag_dir))));
    r.push(("rate", Value::from("max")));
    let mut t = common.to_vec();
    t.push(("end_after", Value::from(vec![Value::from("replay")])));
    let specs = [spec("replay", &r), spec("fusion_tracker", &t)];
    eprintln!("  tracker: replay → fusion_tracker on DDS domain {domain} (loopback)…");
    let (result, finals, _wall, cpu, drops) = run_nodes(&specs, domain, None)?;
    let get = |n: &str| {
        finals
            .get(n)
            .with_context(|| format!("no final status from {n} on {}", topics::STATUS))
    };
    let rep = get("replay")?;
    let trk = get("fusion_tracker")?;
    let sent = count(rep, true, topics::PLOTS_CORRECTED) + count(rep, true, topics::ADSB_CORRECTED);
    let got =
        count(trk, false, topics::PLOTS_CORRECTED) + count(trk, false, topics::ADSB_CORRECTED);
    let tracks = count(trk, true, topics::TRACKS);
    let lost = n.saturating_sub(got);
    let lossy = lost > 0
        || sent < n
        || result
            .nodes
            .iter()
            .any(|(_, r)| r.as_ref().is_ok_and(|r| r.lost_data));
    let secs = trk.last_activity.unix_s() - rep.first_activity.unix_s();
    let loss = if lost == 0 {
        "no loss".to_string()
    } else {
        format!("{lost} LOST")
    };
    let mut rows = vec![Row {
        figure: "tracker: corrected streams → fusion_tracker".into(),
        work: format!(
            "{got} of {n} reports ({loss}), {tracks} track messages, {span_s:.0} s of data"
        ),
        seconds: secs,
        rate: format!(
            "{} ({:.0}× real time)",
            si(got as f64 / secs.max(1e-9), "reports"),
            span_s / secs.max(1e-9)
        ),
        value: Some(got as f64 / secs.max(1e-9)),
        unit: "reports/s".into(),
    }];
    rows.extend(cpu_row("tracker: CPU of replay and fusion_tracker", cpu, n));
    rows.extend(drops_row("tracker", drops));
    Ok((rows, lossy))
}
