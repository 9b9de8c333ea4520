//! Estimates each radar's biases and each aircraft's ADS-B uncompensated latency (UL) from an
//! ASTERIX file, with survfuse's core as a library (no command line, no nodes).
//!
//! The file is decoded into reports ([`survfuse_core::report::ReportBuilder`]), the whole
//! chain runs over them ([`survfuse_core::pipeline::full`]: association, straight sections,
//! bias filter, UL, reference trajectories), and the estimates become the typed results of
//! [`survfuse_core::results`], printed as a table and, with `--json`, written as the same
//! JSON that `survfuse eval --json` and the nodes write. With `--truth` (a simulation's
//! truth.jsonl) the results carry the truth and the error of each estimate.
//!
//! ```sh
//! survfuse simulate --scenario smoke --out out/sim
//! cargo run --release -p survfuse-core --example estimate -- out/sim/asterix.pcap \
//!     --sensors out/sim/sensors.json --truth out/sim/truth.jsonl --json out/results.json
//! ```
//!
//! Without `--sensors`, radars are placed by their CAT034 I120 and the system plane by the
//! first positions in the file.

use std::ops::ControlFlow;
use std::path::PathBuf;

use anyhow::{Context, bail};
use survfuse_asterix::source;
use survfuse_core::eval;
use survfuse_core::geo::{Geodetic, SystemPlane};
use survfuse_core::pipeline::{self, AdsbParams, ChainParams};
use survfuse_core::report::{PlaneFinder, ReportBuilder, ReportOptions};
use survfuse_core::results::{BiasMethod, Results};
use survfuse_core::sensors::Sensors;
use survfuse_core::sim::truth::Truth;

fn main() -> anyhow::Result<()> {
    let (mut input, mut sensors, mut truth, mut json) = (None, None, None, None);
    let mut args = std::env::args_os().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .map(PathBuf::from)
                .context("a flag without its value")
        };
        match a.to_str() {
            Some("--sensors") => sensors = Some(value()?),
            Some("--truth") => truth = Some(value()?),
            Some("--json") => json = Some(value()?),
            _ if input.is_none() => input = Some(PathBuf::from(a)),
            _ => bail!("usage: estimate FILE [--sensors S.json] [--truth T.jsonl] [--json OUT]"),
        }
    }
    let input =
        input.context("usage: estimate FILE [--sensors S.json] [--truth T.jsonl] [--json OUT]")?;
    let sensors = sensors
        .map(|p| Sensors::load(&p))
        .transpose()?
        .unwrap_or_default();
    let truth = truth.map(|p| Truth::load(&p)).transpose()?;
    let options = source::SourceOptions::default();

    // the system plane: the truth's, else the sensors' or the file's first positions
    let reference: Geodetic = match &truth {
        Some(t) => t.reference,
        None => {
            let mut finder = PlaneFinder::default();
            finder.look_at(&mut *source::open_file(&input, &options)?)?;
            finder
                .decide(&sensors)
                .context("nothing places the system plane")?
                .0
        }
    };
    let mut report_options = ReportOptions::for_plane(SystemPlane::new(reference));
    report_options.sensors = sensors;
    let mut builder = ReportBuilder::new(report_options);
    let mut reports = Vec::new();
    source::open_file(&input, &options)?.run(&mut |d| {
        builder.push_datagram(d.payload, |r| reports.push(r));
        ControlFlow::Continue(())
    })?;
    builder.finish(|r| reports.push(r));
    println!("{}: {} reports", input.display(), reports.len());

    let params = ChainParams::default();
    let out = pipeline::full(&reports, &params, &AdsbParams::default());
    let results = Results {
        input: Some(input.display().to_string()),
        radar_bias: Some(eval::radar_biases(
            BiasMethod::from(params.combine),
            &out.bias.sensors,
            truth.as_ref(),
        )),
        latency: eval::aircraft_latencies(&out.latency, truth.as_ref()),
        ..Default::default()
    };
    for r in results.radar_bias.iter().flat_map(|b| &b.radars) {
        println!("radar {} ({} trajectories):", r.sensor, r.trajectories);
        for t in &r.terms {
            let truth = t
                .truth
                .map(|v| format!(", truth {v:+.6e}"))
                .unwrap_or_default();
            println!(
                "  {:<24} {:+.6e} ± {:.2e}{truth}",
                format!("{:?}", t.term),
                t.estimate,
                t.sigma
            );
        }
    }
    for l in &results.latency {
        let truth = l
            .truth_s
            .map(|v| format!(", truth {:.1} ms", v * 1e3))
            .unwrap_or_default();
        println!(
            "UL {}: {:.1} ± {:.1} ms over {:.0} s{truth}",
            l.target,
            l.latency_s * 1e3,
            l.sigma_s * 1e3,
            l.coverage_s
        );
    }
    if let Some(p) = json {
        std::fs::write(&p, serde_json::to_string_pretty(&results)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}
