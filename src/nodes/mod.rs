//! The node set: thin adapters over the core, written once against [`bus::Bus`], so that
//! the same code runs as separate processes over DDS or together in one process.
//!
//! | node | in | out |
//! |---|---|---|
//! | `asterix_ingest` | a file, pcap, UDP, or `/asterix/packets` | `/surveillance/radar/plots`, `/surveillance/adsb/reports` |
//! | `track_association` | plots, ADS-B reports | `/surveillance/segments` |
//! | `radar_bias_estimator` | segments | `/surveillance/radar/trajectory_bias`, `/surveillance/radar/bias` (latched) |
//! | `adsb_latency_corrector` | segments, biases | `/surveillance/adsb/latency`, `/surveillance/reference` |
//!
//! | `recorder` | any survfuse topics | a rosbag2 MCAP bag |
//! | `replay` | a bag | its recorded topics |
//! | `viz` | plots, reports, biases, UL, references, status | Rerun (.rrd file or a viewer) |
//!
//! Every node publishes its progress and end of stream on `/surveillance/status`.

pub mod association;
pub mod bus;
pub mod ingest;
pub mod latency;
pub mod params;
pub mod radar_bias;
pub mod recorder;
pub mod replay;
pub mod runtime;
#[cfg(feature = "rerun")]
pub mod viz;

use runtime::{NodeContext, NodeReport};

/// The processing node kinds, by executable name.
pub const NODES: &[&str] = &[
    "asterix_ingest",
    "track_association",
    "radar_bias_estimator",
    "adsb_latency_corrector",
];
/// The other node kinds (recording, replay, visualization).
pub const EXTRA_NODES: &[&str] = &["recorder", "replay", "viz"];

/// Runs the node `exec` in `ctx`.
pub async fn run(exec: &str, ctx: NodeContext) -> anyhow::Result<NodeReport> {
    match exec {
        "asterix_ingest" => ingest::run(ctx).await,
        "track_association" => association::run(ctx).await,
        "radar_bias_estimator" => radar_bias::run(ctx).await,
        "adsb_latency_corrector" => latency::run(ctx).await,
        "recorder" => recorder::run(ctx).await,
        "replay" => replay::run(ctx).await,
        #[cfg(feature = "rerun")]
        "viz" => viz::run(ctx).await,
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
