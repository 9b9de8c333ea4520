//! `survfuse demo`: the main job in one command. Simulates a scenario (default `thesis`),
//! runs the eight nodes of `launch_cfg/demo.yaml` — the five processing nodes
//! (`asterix_ingest`, `track_association`, `radar_bias_estimator`, `adsb_latency_corrector`,
//! `fusion_tracker`), `standard_outputs`, the recorder and the Rerun `viz` node — each its own
//! process over DDS on loopback, or all in one process with `--in-process`, waits for the end
//! of stream, then runs `survfuse eval` on the same feed and prints its tables against truth:
//! radar biases, UL per aircraft, reference-trajectory errors with both ADS-B error models in
//! straights and turns, and the system tracks. It checks that the nodes' own results
//! (`adsb_latency_corrector`'s `results_json`, `results.json`) equal `eval`'s
//! ([`survfuse::results::Results::differences`]).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;

use super::Outcome;
use survfuse::sim::scenario::Scenario;

/// The launch file, embedded so that the demo runs from any directory.
const DEMO_LAUNCH: &str = include_str!("../../launch_cfg/demo.yaml");

/// Arguments of `survfuse demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A preset (thesis, smoke, turn, three_radar, fir) or a scenario YAML file.
    #[arg(long, default_value = "thesis")]
    pub scenario: String,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory: sim/, bag/, survfuse.rrd, results.json, plots/, eval.json.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Run every node in this process (channels instead of DDS).
    #[arg(long)]
    pub in_process: bool,
    /// DDS domain of the nodes (loopback only).
    #[arg(long, default_value_t = 42)]
    pub domain_id: u16,
    /// Show the nodes' own log lines.
    #[arg(long)]
    pub node_logs: bool,
}

fn progress_bar(total_s: f64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new((total_s.max(1.0)) as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "  {spinner} {msg:<28} [{bar:30}] {pos}/{len} s of data ({elapsed})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

fn write_params(path: &Path, s: &Scenario, domain: u16) -> anyhow::Result<()> {
    let text = format!(
        "# Written by `survfuse demo` for scenario '{}' (seed {}).\n/**:\n  ros__parameters:\n    reference_lat_deg: {}\n    reference_lon_deg: {}\n    date: \"{}\"\n    domain_id: {domain}\n",
        s.name, s.seed, s.system_reference.lat_deg, s.system_reference.lon_deg, s.date
    );
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let t0 = Instant::now();
    let out = &args.out;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut scenario = Scenario::load(&args.scenario)
        .with_context(|| format!("loading scenario '{}'", args.scenario))?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let sim = out.join("sim");
    eprintln!(
        "1/3 simulating '{}' (seed {}) into {}",
        scenario.name,
        scenario.seed,
        sim.display()
    );
    let simulation = survfuse::sim::Simulation::run(&scenario)?;
    simulation.write(&sim)?;
    eprintln!(
        "    {} aircraft, {} radar plots, {} ADS-B reports, {} datagrams, {:.0} s of data",
        simulation.aircraft.len(),
        simulation.radar_reports.len(),
        simulation.adsb_reports.len(),
        simulation.datagrams.len(),
        scenario.duration_s
    );
    let params = out.join("params.yaml");
    write_params(&params, &scenario, args.domain_id)?;
    let launch_file = out.join("demo.yaml");
    std::fs::write(&launch_file, DEMO_LAUNCH)
        .with_context(|| format!("writing {}", launch_file.display()))?;
    for f in [
        "bag",
        "survfuse.rrd",
        "results.json",
        "tracks.ast",
        "tracks.json",
    ] {
        let p = out.join(f);
        if p.is_dir() {
            std::fs::remove_dir_all(&p)?;
        } else if p.exists() {
            std::fs::remove_file(&p)?;
        }
    }
    let s = |p: PathBuf| p.display().to_string();
    let overrides = vec![
        ("input".to_string(), s(sim.join("asterix.ast"))),
        ("truth".to_string(), s(sim.join("truth.jsonl"))),
        ("sensors".to_string(), s(sim.join("sensors.json"))),
        ("params".to_string(), s(params.clone())),
        ("out".to_string(), s(out.clone())),
    ];
    let specs = survfuse::launch::parse(&launch_file, &overrides, &survfuse::registry())?;
    eprintln!(
        "2/3 running {} nodes ({}) {}",
        specs.len(),
        specs
            .iter()
            .map(|s| s.args.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        if args.in_process {
            "in this process".to_string()
        } else {
            format!(
                "as separate processes over DDS (domain {}, loopback)",
                args.domain_id
            )
        }
    );
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let pb = progress_bar(scenario.duration_s);
    pb.set_message("starting the nodes");
    let start_s = scenario.start_time_of_day_s;
    let t_nodes = Instant::now();
    let result = rt.block_on(async {
        let shutdown = super::node::shutdown_on_signals();
        if args.in_process {
            pb.set_message("in process");
            super::launch::in_process(&specs, shutdown).await
        } else {
            // one more participant of ours, for the progress bar
            let settings = survfuse::nodes::bus::DdsSettings {
                domain_id: args.domain_id,
                ..Default::default()
            };
            let watch = match survfuse::nodes::bus::Bus::dds(
                &settings,
                "/",
                "survfuse_demo",
                Default::default(),
            ) {
                Ok(bus) => {
                    let pb = pb.clone();
                    Some(tokio::spawn(async move {
                        let Ok(mut status) = bus
                            .snapshot_subscriber::<survfuse::ros::msg::StreamStatus>(
                                survfuse::ros::topics::STATUS,
                            )
                        else {
                            return;
                        };
                        let processing = survfuse::registry().processing();
                        let mut done = std::collections::BTreeSet::new();
                        while let Some(st) = status.recv().await {
                            let day = st.header.stamp.unix_s().rem_euclid(86_400.0);
                            if st.node.ends_with("asterix_ingest") && day > 0.0 {
                                pb.set_position((day - start_s).max(0.0) as u64);
                            }
                            let short = st.node.rsplit('/').next().unwrap_or("").to_string();
                            if st.end_of_stream && processing.contains(&short.as_str()) {
                                done.insert(short);
                            }
                            pb.set_message(if done.is_empty() {
                                "ingesting".to_string()
                            } else {
                                format!("{} of {} nodes done", done.len(), processing.len())
                            });
                        }
                    }))
                }
                Err(e) => {
                    tracing::warn!("no progress display: {e}");
                    None
                }
            };
            let r = super::launch::processes(&specs, shutdown, args.node_logs).await;
            if let Some(w) = watch {
                w.abort();
            }
            r
        }
    })?;
    pb.finish_and_clear();
    rt.shutdown_timeout(Duration::from_secs(1));
    let nodes_s = t_nodes.elapsed().as_secs_f64();
    let mut clean = true;
    for (name, r) in &result.nodes {
        match r {
            Ok(rep) => {
                clean &= !rep.lost_data;
                eprintln!(
                    "    {name}: {}{}",
                    if rep.lost_data { "LOST DATA: " } else { "" },
                    rep.summary
                )
            }
            Err(e) => {
                clean = false;
                eprintln!("    {name}: FAILED: {e}")
            }
        }
    }
    eprintln!("    the nodes ran for {nodes_s:.1} s");
    result.outcome()?;

    eprintln!("3/3 evaluating against truth");
    let plots = out.join("plots");
    let eval_args = super::eval::Args {
        input: super::input::InputArgs {
            input: vec![sim.join("asterix.ast")],
            duplicate_window: survfuse::asterix::redundancy::DEFAULT_WINDOW_S,
            sensors: Some(sim.join("sensors.json")),
            truth: Some(sim.join("truth.jsonl")),
            reference: None,
            port: None,
            framing: survfuse::source::Framing::Auto,
            editions: Vec::new(),
            no_geometric_height: false,
        },
        json: Some(out.join("eval.json")),
        plots: Some(plots.clone()),
        reference_sigma_accel: 6.0,
        tracks_period: 1.0,
        method: survfuse::estimate::bias::Combine::Information,
        max_section_s: survfuse::associate::SegmentParams::default().max_duration_s,
        no_tracker: false,
        no_fleet_prior: false,
        no_provisional_ul: false,
        no_early_biases: false,
        no_ehs: false,
        cat062: None,
        tracks_jsonl: None,
        tracks: None,
    };
    let e = super::eval::evaluate(&eval_args)?;
    std::fs::write(
        out.join("eval.json"),
        serde_json::to_string_pretty(&e.results)? + "\n",
    )?;
    println!();
    print!("{}", e.text);
    println!();
    let results = out.join("results.json");
    let nodes: survfuse::results::Results = serde_json::from_str(
        &std::fs::read_to_string(&results)
            .with_context(|| format!("reading the nodes' results {}", results.display()))?,
    )
    .with_context(|| format!("parsing {}", results.display()))?;
    let diffs = nodes.differences(&e.results, ("nodes", "eval"));
    if diffs.is_empty() {
        println!(
            "The nodes' results (biases of {} radars, UL of {} aircraft, {} reference trajectories) equal `survfuse eval --input {}`'s.",
            nodes.radar_bias.as_ref().map_or(0, |b| b.radars.len()),
            nodes.latency.len(),
            e.results
                .references
                .as_ref()
                .map_or(0, |r| r.trajectories()),
            sim.join("asterix.ast").display()
        );
    } else {
        clean = false;
        println!(
            "The nodes' results DIFFER from the offline evaluation in {} places:",
            diffs.len()
        );
        for d in diffs.iter().take(20) {
            println!("  {d}");
        }
    }
    println!();
    println!("Wrote:");
    let size = |p: &Path| -> String {
        let b = if p.is_dir() {
            std::fs::read_dir(p)
                .map(|d| {
                    d.filter_map(Result::ok)
                        .filter_map(|e| e.metadata().ok())
                        .map(|m| m.len())
                        .sum()
                })
                .unwrap_or(0)
        } else {
            std::fs::metadata(p).map_or(0, |m| m.len())
        };
        format!("{:.1} MB", b as f64 / 1e6)
    };
    let bag = out.join("bag");
    let rrd = out.join("survfuse.rrd");
    println!(
        "  bag      {} ({}; `survfuse bag info {}`)",
        bag.display(),
        size(&bag),
        bag.display()
    );
    println!(
        "  rerun    {} ({}; open with `rerun {}`)",
        rrd.display(),
        size(&rrd),
        rrd.display()
    );
    println!(
        "  results  {} (the nodes' final results)",
        results.display()
    );
    let tracks = out.join("tracks.ast");
    println!(
        "  tracks   {} ({}; fusion_tracker's system tracks as ASTERIX CAT062; `survfuse decode {}`)",
        tracks.display(),
        size(&tracks),
        tracks.display()
    );
    println!("  eval     {}", out.join("eval.json").display());
    for p in &e.plots {
        println!("  plot     {}", p.display());
    }
    println!("  in {:.1} s", t0.elapsed().as_secs_f64());
    Ok(if clean && !e.lost_data {
        Outcome::Ok
    } else {
        Outcome::LostData
    })
}
