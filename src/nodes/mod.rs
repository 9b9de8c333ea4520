//! The node set: thin adapters over the core, written once against [`bus::Bus`], so that
//! the same code runs as separate processes over DDS or together in one process.
//!
//! | node | in | out |
//! |---|---|---|
//! | `asterix_ingest` | a file, pcap, UDP, or `/asterix/packets` | `/surveillance/radar/plots`, `/surveillance/adsb/reports` |
//! | `track_association` | plots, ADS-B reports | `/surveillance/segments` (sections and track pieces, numbered) |
//! | `radar_bias_estimator` | segments | `/surveillance/radar/trajectory_bias`, `/surveillance/radar/bias` (latched, versioned) |
//! | `adsb_latency_corrector` | segments, biases, plots, ADS-B reports | `/surveillance/adsb/latency`, `/surveillance/reference`, `/surveillance/radar/plots_corrected`, `/surveillance/adsb/reports_corrected` |
//! | `fusion_tracker` | corrected plots and ADS-B reports | `/surveillance/tracks` (SystemTrack), ASTERIX CAT062 (file, UDP) |
//!
//! | `recorder` | any survfuse topics | a rosbag2 MCAP bag |
//! | `replay` | a bag | its recorded topics |
//! | `viz` | plots, reports, biases, UL, references, status | Rerun (.rrd file or a viewer) |
//! | `standard_outputs` | corrected ADS-B reports, references, system tracks | `/surveillance/markers` (MarkerArray), `/surveillance/adsb/fix` (NavSatFix), `/surveillance/traffic` (ADSBVehicle fields) |
//!
//! Every node publishes its progress and end of stream on `/surveillance/status`. Each node is
//! written once against [`runner::Node`]; [`runner::run`] owns the lifecycle.

pub mod association;
pub mod bus;
pub mod flow;
pub mod ingest;
pub mod latency;
pub mod outputs;
pub mod params;
pub mod radar_bias;
pub mod recorder;
pub mod replay;
pub mod runner;
pub mod runtime;
pub mod tracker;
#[cfg(feature = "rerun")]
pub mod viz;

use runtime::{NodeContext, NodeReport};

/// The processing node kinds, by executable name.
pub const NODES: &[&str] = &[
    "asterix_ingest",
    "track_association",
    "radar_bias_estimator",
    "adsb_latency_corrector",
    "fusion_tracker",
];
/// The other node kinds (recording, replay, visualization, standard message outputs).
pub const EXTRA_NODES: &[&str] = &["recorder", "replay", "viz", "standard_outputs"];

/// Runs the node `exec` in `ctx`.
pub async fn run(exec: &str, ctx: NodeContext) -> anyhow::Result<NodeReport> {
    use runner::run as r;
    match exec {
        "asterix_ingest" => r::<ingest::Ingest>(ctx).await,
        "track_association" => r::<association::Association>(ctx).await,
        "radar_bias_estimator" => r::<radar_bias::RadarBias>(ctx).await,
        "adsb_latency_corrector" => r::<latency::Corrector>(ctx).await,
        "fusion_tracker" => r::<tracker::FusionTracker>(ctx).await,
        "recorder" => r::<recorder::Recorder>(ctx).await,
        "replay" => r::<replay::Replay>(ctx).await,
        "standard_outputs" => r::<outputs::StandardOutputs>(ctx).await,
        #[cfg(feature = "rerun")]
        "viz" => r::<viz::Viz>(ctx).await,
        #[cfg(not(feature = "rerun"))]
        "viz" => anyhow::bail!(
            "node viz: this survfuse was built without the `rerun` feature (cargo build --features rerun)"
        ),
        other => anyhow::bail!(
            "unknown node '{other}' (nodes: {}, {})",
            NODES.join(", "),
            EXTRA_NODES.join(", ")
        ),
    }
}

/// The parameter help of the node `exec`.
pub fn help(exec: &str) -> Option<String> {
    use runner::help as h;
    Some(match exec {
        "asterix_ingest" => h::<ingest::Ingest>(),
        "track_association" => h::<association::Association>(),
        "radar_bias_estimator" => h::<radar_bias::RadarBias>(),
        "adsb_latency_corrector" => h::<latency::Corrector>(),
        "fusion_tracker" => h::<tracker::FusionTracker>(),
        "recorder" => h::<recorder::Recorder>(),
        "replay" => h::<replay::Replay>(),
        "standard_outputs" => h::<outputs::StandardOutputs>(),
        #[cfg(feature = "rerun")]
        "viz" => h::<viz::Viz>(),
        _ => return None,
    })
}

/// The parameters of the node `exec` (its own, then those of every node), for tools and
/// tests that go through all of them.
pub fn param_docs(exec: &str) -> Option<Vec<params::ParamDoc>> {
    use params::Params;
    fn of<N: runner::Node>() -> Vec<params::ParamDoc> {
        let mut d = N::Params::docs();
        d.extend(runner::CommonParams::docs());
        d
    }
    Some(match exec {
        "asterix_ingest" => of::<ingest::Ingest>(),
        "track_association" => of::<association::Association>(),
        "radar_bias_estimator" => of::<radar_bias::RadarBias>(),
        "adsb_latency_corrector" => of::<latency::Corrector>(),
        "fusion_tracker" => of::<tracker::FusionTracker>(),
        "recorder" => of::<recorder::Recorder>(),
        "replay" => of::<replay::Replay>(),
        "standard_outputs" => of::<outputs::StandardOutputs>(),
        #[cfg(feature = "rerun")]
        "viz" => of::<viz::Viz>(),
        _ => return None,
    })
}
