//! `survfuse montecarlo`: a scenario simulated with many seeds, each run through the chain and
//! scored against its truth; per method and term, the error's mean and RMS against the σ the
//! method claims ([`survfuse::eval::montecarlo`]).

use std::path::PathBuf;

use anyhow::Context;

use super::Outcome;
use survfuse::estimate::bias::Combine;
use survfuse::eval::montecarlo::{self, MonteCarloParams};

/// Arguments of `survfuse montecarlo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A preset (thesis, three_radar, smoke, turn, fir) or a scenario YAML file.
    #[arg(long, default_value = "thesis")]
    pub scenario: String,
    /// Number of runs (seeds).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub runs: u32,
    /// Seed of the first run (run i has seed FIRST_SEED + i).
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// Aircraft with less ADS-B coverage than this are left out of the UL statistics, s.
    #[arg(long, default_value_t = 600.0, value_parser = non_negative_f64)]
    pub min_coverage_s: f64,
    /// Only this method (default: all three).
    #[arg(long, value_parser = super::method_parser())]
    pub method: Option<Combine>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Write the summary as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

fn non_negative_f64(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number ≥ 0")),
        Err(e) => Err(e.to_string()),
    }
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let scenario = super::simulate::load_scenario(&args.scenario)?;
    let mut p = MonteCarloParams {
        runs: args.runs as usize,
        first_seed: args.first_seed,
        min_coverage_s: args.min_coverage_s,
        ..MonteCarloParams::default()
    };
    if let Some(m) = args.method {
        p.methods = vec![m];
    }
    if let Some(t) = args.threads {
        p.threads = t as usize;
    }
    let bar = progress(p.runs as u64);
    let t0 = std::time::Instant::now();
    let summary = montecarlo::run(&scenario, &p, |done| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    print!("{}", montecarlo::table(&summary));
    eprintln!(
        "{} runs in {:.1} s on {} threads",
        p.runs,
        t0.elapsed().as_secs_f64(),
        p.threads.clamp(1, p.runs)
    );
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&summary)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(Outcome::Ok)
}

fn progress(runs: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(runs);
    bar.set_style(
        indicatif::ProgressStyle::with_template("runs {bar:40} {pos}/{len} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}
