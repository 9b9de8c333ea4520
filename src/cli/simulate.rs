//! `survfuse simulate`: a scenario with ground truth, written as ASTERIX (raw and pcap),
//! truth, sensor table and manifest.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;

use super::Outcome;
use survfuse::sim::{Scenario, Simulation, scenario::PRESETS};

/// Arguments of `survfuse simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A preset (thesis, smoke, turn, three_radar, fir) or a scenario YAML file.
    #[arg(long, default_value = "thesis")]
    pub scenario: String,
    /// Output directory (created).
    #[arg(long, required_unless_present = "print_scenario")]
    pub out: Option<PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the duration, s; the generated traffic's aircraft count scales with it, so
    /// the traffic density stays the same (scale measurements: `--scenario fir
    /// --duration-s 14400`).
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Print the scenario as YAML (a preset is a good start for a file) and exit.
    #[arg(long)]
    pub print_scenario: bool,
}

/// A preset or a scenario file; the error lists the presets.
pub fn load_scenario(name: &str) -> anyhow::Result<Scenario> {
    Scenario::load(name).with_context(|| {
        format!(
            "loading scenario (presets: {})",
            PRESETS
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let mut scenario = load_scenario(&args.scenario)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    if let Some(d) = args.duration_s {
        scenario.set_duration(d)?;
    }
    if args.print_scenario {
        print!("{}", serde_yaml_ng::to_string(&scenario)?);
        return Ok(Outcome::Ok);
    }
    let Some(out) = args.out else {
        anyhow::bail!("--out is required")
    };
    let t0 = Instant::now();
    let sim = Simulation::run(&scenario)?;
    let t_sim = t0.elapsed();
    sim.write(&out)?;
    let t_all = t0.elapsed();
    let with_adsb = sim.aircraft.iter().filter(|a| a.adsb).count();
    eprintln!(
        "scenario '{}' (seed {}): {} aircraft ({} with ADS-B), {} radars, {} ADS-B stations, {:.0} s",
        scenario.name,
        scenario.seed,
        sim.aircraft.len(),
        with_adsb,
        scenario.radars.len(),
        scenario.adsb_stations.len(),
        scenario.duration_s
    );
    eprintln!(
        "  {} radar reports, {} north markers, {} ADS-B reports, {} datagrams; {} beam crossings in a radar's cone of silence, no plot",
        sim.radar_reports.len(),
        sim.north_markers.len(),
        sim.adsb_reports.len(),
        sim.datagrams.len(),
        sim.cone_of_silence
    );
    eprintln!(
        "  simulated in {:.2} s, written in {:.2} s",
        t_sim.as_secs_f64(),
        (t_all - t_sim).as_secs_f64()
    );
    println!("{}", out.display());
    for f in [
        "asterix.ast",
        "asterix.pcap",
        "truth.jsonl",
        "sensors.json",
        "manifest.json",
    ] {
        println!("  {}", out.join(f).display());
    }
    Ok(Outcome::Ok)
}
